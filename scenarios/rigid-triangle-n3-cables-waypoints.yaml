# Three vehicles carry a triangular plate (side 0.9 m, 0.6 kg) on cables from its corners
# along minimum-snap waypoints at up to 0.8 m/s, level and turning to a yaw given at each
# point (R_0d = Rz(psi(t)), psi through the points' spline): the rigid-body controller's
# exact feedforward (docs/model.md §16), the yaw's angular acceleration included, flies
# the path with the load on it from the start, every cable taut, and holds it at the
# last point (the path takes 15.8 s at that speed).
name: rigid-triangle-n3-cables-waypoints
duration: 17.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}
payload:
  type: rigid-body
  mass: 0.6
  shape: {triangle: 0.9}
  position: [0, 0, 0]
reference:
  type: waypoints
  points: [[0, 0, 0], [2, 1, -0.5], [4, -0.5, -0.8], [6, 0, -0.5]]
  speed: 0.8
  yaw: [0, 0.8, 0.2, 0.5]
vehicles:
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [0.51961524, 0, 0], link: {type: cable}}
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [-0.25980762, 0.45, 0], link: {type: cable}}
  - {mass: 0.755, inertia: [0.0820, 0.0845, 0.1377], link_length: 1.0, attachment: [-0.25980762, -0.45, 0], link: {type: cable}}
controller:
  type: rigid-body
  model: full
  feedforward: exact
  gains: {k_x: 12, k_v: 5, k_R0: 0.2, k_Omega0: 0.15, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3, epsilon: 0.2}
