# Carry the load 5 m and back: four vehicles of the paper's relative formation, from rest
# at their formation (R_i(0) = I, so the first second settles the attitudes), along the
# rest-to-rest transfer of degree 13 (docs/references.md): 5 s out, 3 s at the far point,
# 5 s back, then at rest. Every derivative of y_d to order 6 is continuous, so the exact
# feedforward never jumps.
name: transfer-n4
duration: 20.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}
payload: {mass: 0.4, position: [0, 0, 0], velocity: [0, 0, 0]}
reference: {type: transfer, to: [5, 0, 0], duration: 5, back: true, hold: 3}
vehicles:
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 0, phi: 30}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 90, phi: 30}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 180, phi: 30}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 270, phi: 30}
controller:
  type: relative
  model: full
  feedforward: exact
  gains: {k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3, epsilon: 0.2}
  formation:               # θ_id = (i-1)·90°, φ_d = 30°: the initial link directions
    - {theta: 0, phi: 30}
    - {theta: 90, phi: 30}
    - {theta: 180, phi: 30}
    - {theta: 270, phi: 30}
  heading: [0, -1, 0]
  b1: [-1, 0, 0]
