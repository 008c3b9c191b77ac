# A load tossed upward on three cables: at t = 0 the cables are slack (span 0.8 of 1 m)
# and the load rises at 1 m/s toward the hovering vehicles, stops, falls back and snaps
# the cables taut (perfectly inelastic, restitution 0); the relative-formation controller
# then holds it at y_d. docs/model.md §13.
name: tossed-load-n3-cables
duration: 6.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.005}
payload: {mass: 0.4, position: [0, 0, 0], velocity: [0, 0, -1]}   # e3 points down: 1 m/s up
reference: {type: hover, point: [0, 0, 0]}
vehicles:
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 0, phi: 30}
    link: {type: cable, distance: 0.8, distance_rate: -1}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 120, phi: 30}
    link: {type: cable, distance: 0.8, distance_rate: -1}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 240, phi: 30}
    link: {type: cable, distance: 0.8, distance_rate: -1}
controller:
  type: relative
  model: full
  feedforward: exact
  gains: {k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3, epsilon: 0.2}
  formation:
    - {theta: 0, phi: 30}
    - {theta: 120, phi: 30}
    - {theta: 240, phi: 30}
