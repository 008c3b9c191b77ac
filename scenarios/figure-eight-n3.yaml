# Three vehicles fly the load along a figure-eight (Gerono's lemniscate, 1.5 m from its
# centre to either end, one figure every 2π/0.8 = 7.9 s), reached from rest: the phase
# rate ramps up over 3 s with the rest-to-rest law, so y_d is smooth to order 6 at t = 0
# (docs/references.md). The formation of the tossed-load example, links 1 m at 30°.
name: figure-eight-n3
duration: 20.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}
payload: {mass: 0.4, position: [0, 0, 0], velocity: [0, 0, 0]}
reference: {type: lemniscate, size: 1.5, angular_rate: 0.8, ramp: 3}
vehicles:
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 0, phi: 30}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 120, phi: 30}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 240, phi: 30}
controller:
  type: relative
  model: full
  feedforward: exact
  gains: {k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3, epsilon: 0.2}
  formation:
    - {theta: 0, phi: 30}
    - {theta: 120, phi: 30}
    - {theta: 240, phi: 30}
