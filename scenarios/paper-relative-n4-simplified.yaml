# Simplified model (Section III-B: u_i applied directly, attitude not controlled).
# Paper, Section IV, Fig. 2: relative formation control, n = 4.
# Gains: the paper gives none. k_y, k_ydot, k_q, k_omega are those of a public
# re-implementation of this system (docs/model.md §5). This model has no attitude loop,
# so k_R, k_Omega and epsilon, which the full-model twin sets, do not act here.
name: paper-relative-n4-simplified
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
  type: relative
  model: simplified
  feedforward: exact
  gains: {k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5}
  formation:               # r_id: θ_id = (i-1)·90°, φ_d = 30°
    - {theta: 0, phi: 30}
    - {theta: 90, phi: 30}
    - {theta: 180, phi: 30}
    - {theta: 270, phi: 30}
  heading: [0, -1, 0]      # s_d = -e2
  b1: [-1, 0, 0]           # b_1i = -e1
