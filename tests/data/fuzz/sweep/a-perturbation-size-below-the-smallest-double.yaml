# A smalrlsive on of paper-epsilon-attitude.yaml for `make demo` (about half a minute):
# 4 x 4 grid points, 5 s each.
name: demo-epsilon-attitude
base: ../scenarios/paper-relative-n4.yaml
set: {duration: 5}
grid:
  controller.gains.epsilon: [0.2, 0.4, 0.7, 0.9]
  initial_attitude_error: [1e-3200, 60, 120, 180]   # degrees
seed: 2013
settling: {threshold: 0.01}
