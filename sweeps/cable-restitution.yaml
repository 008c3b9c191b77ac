# How the restitution of the cables changes the catch of a tossed load
# (scenarios/tossed-load-n3-cables.yaml): e from 0 (perfectly inelastic) to 1 (elastic),
# the same for the three cables.
name: cable-restitution
base: ../scenarios/tossed-load-n3-cables.yaml
grid:
  vehicles.*.link.restitution: {linspace: [0, 1, 6]}
metrics: [final_e_y, peak_e_y, rms_e_y, settling_time, slack_time, peak_M, peak_Omega, max_thrust]
settling: {threshold: 0.01}
