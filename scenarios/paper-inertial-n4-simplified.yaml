# Simplified model (Section III-B: u_i applied directly, attitude not controlled).
# Paper, Section IV, Fig. 3: inertial formation control, n = 4. The desired
# directions are turned by 90° from the initial ones (θ_id = (i-2)·90° against
# θ_i(0) = (i-1)·90°), as in the paper (docs/model.md §5).
# Gains: the paper gives none. k_y, k_ydot, k_q, k_omega, k_R, k_Omega are those of a
# public re-implementation of this system (docs/model.md §5). Its epsilon = 0.9 lets this
# example diverge from the ~180° initial attitude errors (the attitude loop is then
# too slow for the singular-perturbation argument of Proposition 2); epsilon = 0.2
# converges, and is used here.
name: paper-inertial-n4-simplified
duration: 10.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}
payload: {mass: 0.4, position: [1, 0, 0], velocity: [0, 0, 0]}   # y(0) = (1, 0, 0) m
reference: {type: paper}   # y_d(t) = 0.8 (sin 2t, 0.1 t, 0.5 cos t) m
vehicles:                  # m_i = 0.755 kg, J_i = diag(0.0820, 0.0845, 0.1377) kg m²
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 0, phi: 80}   # θ_i = (i-1)·90°, φ = 80°
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 90, phi: 80}   # θ_i = (i-1)·90°, φ = 80°
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 180, phi: 80}   # θ_i = (i-1)·90°, φ = 80°
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 270, phi: 80}   # θ_i = (i-1)·90°, φ = 80°
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
controller:
  type: inertial
  model: simplified
  feedforward: exact
  gains: {k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3, epsilon: 0.2}
  formation:               # q_id: θ_id = (i-2)·90°, φ_d = 30°, constant
    - {theta: -90, phi: 30}
    - {theta: 0, phi: 30}
    - {theta: 90, phi: 30}
    - {theta: 180, phi: 30}
  b1: [-1, 0, 0]           # b_1i = -e1
