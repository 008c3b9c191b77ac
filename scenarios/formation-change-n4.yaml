# A formation change while moving: four vehicles carry the load 4 m in 6 s (a transfer)
# and meanwhile draw their links from a wide formation (45° from the vertical) to a
# narrow one (20°) between t = 1 s and t = 5 s, each link along its geodesic with the
# rest-to-rest law, so that r_id(t) is smooth to order 6 and (10)-(11) hold at every
# instant (docs/references.md, "Formations in time").
name: formation-change-n4
duration: 12.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}
payload: {mass: 0.4, position: [0, 0, 0], velocity: [0, 0, 0]}
reference: {type: transfer, to: [4, 0, 0], duration: 6}
vehicles:
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 0, phi: 45}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 90, phi: 45}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 180, phi: 45}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 270, phi: 45}
controller:
  type: relative
  model: full
  feedforward: exact
  gains: {k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3, epsilon: 0.2}
  formation:
    - time: 0              # wide, held to t = 1 s
      directions: [{theta: 0, phi: 45}, {theta: 90, phi: 45}, {theta: 180, phi: 45}, {theta: 270, phi: 45}]
    - time: 1
      directions: [{theta: 0, phi: 45}, {theta: 90, phi: 45}, {theta: 180, phi: 45}, {theta: 270, phi: 45}]
    - time: 5              # narrow from t = 5 s on
      directions: [{theta: 0, phi: 20}, {theta: 90, phi: 20}, {theta: 180, phi: 20}, {theta: 270, phi: 20}]
  heading: [0, -1, 0]
  b1: [-1, 0, 0]
