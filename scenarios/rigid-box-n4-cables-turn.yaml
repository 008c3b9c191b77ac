# The box of rigid-box-n4-cables-tilt (1 × 0.6 × 0.2 m, 1 kg, four vehicles on cables
# from the corners of its top face), started tilted by 0.8 rad about e1, through a turn:
# its centre follows a circle of 1 m whose phase rate ramps to 2 rad/s in 1.5 s
# (4 m/s² toward the centre) while its desired attitude turns about e3 at 1 rad/s, with
# stiffer attitude gains than the tilt's. The minimum-norm distribution (16.4) asks the
# raised corners' cables for little during the recovery; they go slack and the run fails
# within a second. The twin rigid-box-n4-cables-turn-qp flies the same start with the
# barrier allocation (docs/model.md §19, (19.10)).
name: rigid-box-n4-cables-turn
duration: 8.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}
payload:
  type: rigid-body
  mass: 1.0
  shape: {box: [1.0, 0.6, 0.2]}
  position: [0, 0, 0]
  attitude: [[1, 0, 0], [0, 0.696706709347, -0.717356090900], [0, 0.717356090900, 0.696706709347]]
reference:
  type: circle
  radius: 1.0
  angular_rate: 2.0
  ramp: 1.5
  attitude: {type: heading, yaw_rate: 1.0}
vehicles:
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [0.5, 0.3, -0.1], link: {type: cable}}
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [-0.5, 0.3, -0.1], link: {type: cable}}
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [-0.5, -0.3, -0.1], link: {type: cable}}
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [0.5, -0.3, -0.1], link: {type: cable}}
controller:
  type: rigid-body
  model: full
  feedforward: exact
  gains: {k_x: 12, k_v: 5, k_R0: 0.9, k_Omega0: 0.55, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3, epsilon: 0.2}
