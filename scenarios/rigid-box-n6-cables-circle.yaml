# Six vehicles carry a box (1.2 × 0.8 × 0.3 m, 1.5 kg) on cables from six points of its
# top face around a circle of 1.5 m at 0.5 rad/s, turning it about e3 at the same rate
# so that it keeps its heading to the path: the largest team of the rigid-body
# controller's shipped scenarios (docs/model.md §16). The turn starts at once while the
# circle's phase rate ramps up over 3 s, so the box's attitude error first grows.
name: rigid-box-n6-cables-circle
duration: 16.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}
payload:
  type: rigid-body
  mass: 1.5
  shape: {box: [1.2, 0.8, 0.3]}
  position: [0, 0, 0]
reference:
  type: circle
  radius: 1.5
  angular_rate: 0.5
  ramp: 3
  attitude: {type: heading, yaw_rate: 0.5}
vehicles:
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [0.6, 0.4, -0.15], link: {type: cable}}
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [0, 0.4, -0.15], link: {type: cable}}
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [-0.6, 0.4, -0.15], link: {type: cable}}
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [-0.6, -0.4, -0.15], link: {type: cable}}
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [0, -0.4, -0.15], link: {type: cable}}
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [0.6, -0.4, -0.15], link: {type: cable}}
controller:
  type: rigid-body
  model: full
  feedforward: exact
  gains: {k_x: 12, k_v: 5, k_R0: 0.6, k_Omega0: 0.5, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3, epsilon: 0.2}
