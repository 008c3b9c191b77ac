# Three vehicles carry an equilateral plate (side 0.6 m, 0.6 kg) by its corners and bring
# it from 0.6 m off and 0.4 rad tilted, turning, to hover level at the origin: the
# rigid-body controller (docs/model.md §16) tracks the load's position and attitude
# (R_0d = I), the links' directions set by the minimum-norm distribution of the desired
# force and moment over the corners. The links start leaning out by 20°.
name: rigid-triangle-n3
duration: 20.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}
payload:
  type: rigid-body
  mass: 0.6
  shape: {triangle: 0.6}
  position: [0.5, -0.3, 0.2]
  velocity: [0, 0, 0]
  attitude:
    - [0.9642382341558189, -0.13430851711130756, -0.22848599524572566]
    - [0.06031865674403638, 0.9506734264218192, -0.3042724041775611]
    - [0.25808193939263413, 0.2796091173884707, 0.9247769752932743]
  body_rate: [0.2, -0.1, 0.3]
reference: {type: hover, point: [0, 0, 0]}
vehicles:
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 180, phi: 20}
    attachment: [0.34641016151377546, 0, 0]
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 300, phi: 20}
    attachment: [-0.17320508075688773, 0.3, 0]
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 60, phi: 20}
    attachment: [-0.17320508075688773, -0.3, 0]
controller:
  type: rigid-body
  model: full
  feedforward: exact
  gains: {k_x: 12, k_v: 5, k_R0: 0.1, k_Omega0: 0.05, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3,
          epsilon: 0.2}
