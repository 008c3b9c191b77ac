# payload.mass 1e308: g·m is not finite; it was accepted and failed at t = 0 (exit 1).
name: paper-relative-n4
duration: 10.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}
payload: {mass: 1e308, position: [1, 0, 0], velocity: [0, 0, 0]}   # y(0) = (1, 0, 0) m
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
