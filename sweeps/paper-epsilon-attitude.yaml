# Where does the full-model controller of the paper converge? The paper's n = 4 relative
# formation (scenarios/paper-relative-n4.yaml) over the time-scale separation epsilon and
# an initial attitude error: each vehicle's R_i(0) turned by the given angle about an
# axis drawn at random per vehicle, three draws of the axes per grid point. The success
# map (report.html) is this controller's region of attraction in (epsilon, angle).
name: paper-epsilon-attitude
base: ../scenarios/paper-relative-n4.yaml
grid:
  controller.gains.epsilon: [0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 0.9]
  initial_attitude_error: {linspace: [0, 180, 7]}   # degrees, added to R_i(0) = I
random:
  samples: 3      # random rotation axes per grid point
  seed: 2013
settling: {threshold: 0.01}   # |e_y| within 1 cm
