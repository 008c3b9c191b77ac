# The controller's options against what the paper's law cannot reject: a mean wind along
# e1 of 0-8 m/s (with the drag of the base) and a payload mass the controller believes
# 30 % lighter to 30 % heavier than the true 0.4 kg, on the realistic vehicles of
# scenarios/realistic-relative-n4-light.yaml (rotor limits and lag, 200 Hz hold, noisy
# estimates, light turbulence, cables, its gains), each combination flown with the
# paper's law, with its integral terms (docs/model.md §17), with the disturbance
# observer (§18), and with both.
# A flight is lost when the load is 2 m from y_d. The turbulence has the same intensity
# and scales at every mean wind (it passes at 5 m/s); each case draws its own gusts and
# sensor noise (seeds: per_case, the default), so the options meet other draws of the
# same conditions. Its outcome per option is in the README's table of controller
# options; report.html has it per grid value ("By grid value").
name: controllers-under-wind
base: ../scenarios/realistic-relative-n4-light.yaml
set:
  termination: {load_error: 2}
  environment.wind.turbulence.airspeed: 5   # the gusts pass at 5 m/s at every mean wind
grid:
  environment.wind.mean.1: {linspace: [0, 8, 5]}                  # m/s along e1
  controller.estimates.payload_mass: [0.28, 0.34, 0.4, 0.46, 0.52]  # kg; true 0.4
  controller.integral: [null, {h_y: 0.15, h_q: 1}]                  # off, the base's
  controller.disturbance_observer: [null, {bandwidth: 5}]           # off, 5 rad/s
settling: {threshold: 0.25}
