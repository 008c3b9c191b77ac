# paper-relative-n4 with the force allocation as a QP (docs/model.md §19, "The point
# load"): the link forces are those nearest the formation's (19) that keep an upward
# component of at least 0.8 N and lean at most 45° from the vertical. Along the paper's
# trajectory the formation's own forces dip below that on the links away from the
# turn, so the bound binds and lets go again and again; each change of the active set
# steps the derivatives of q_id fed forward, and the load keeps a small error where the
# paper's law converges (§19 gives both).
name: paper-relative-n4-qp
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
  model: full
  feedforward: exact
  gains: {k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3, epsilon: 0.2}
  formation:               # r_id: θ_id = (i-1)·90°, φ_d = 30°
    - {theta: 0, phi: 30}
    - {theta: 90, phi: 30}
    - {theta: 180, phi: 30}
    - {theta: 270, phi: 30}
  heading: [0, -1, 0]      # s_d = -e2
  b1: [-1, 0, 0]           # b_1i = -e1
  allocation: {method: qp, tension: {min: 0.8}, max_angle: 45}
