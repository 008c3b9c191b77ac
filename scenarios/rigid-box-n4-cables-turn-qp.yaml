# rigid-box-n4-cables-turn with the barrier allocation (docs/model.md §19, (19.10)): the
# desired link forces keep an upward component above tension.min = 1.8 N (the hover
# share is 2.45 N), strictly, through a barrier of weight 0.03 N², so that they and their
# derivatives are smooth where the bound starts and stops binding. Where the minimum-
# norm twin loses the load within a second and the QP without the barrier by 1.9 s, this run
# flies the whole turn with every cable taut; the cables' actual tension still dips
# below T_min while the links and vehicles recover from the tilted start, and that
# recovery asks one vehicle for negative thrust and moments no rotors make (§19, and the
# run's warnings).
name: rigid-box-n4-cables-turn-qp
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
  allocation: {method: qp, tension: {min: 1.8}, barrier: 0.03}
