# The paper's four vehicles, links and start (scenarios/paper-relative-n4.yaml: links at
# φ = 80° from the vertical, y(0) = (1, 0, 0) m, y_d(t) = 0.8 (sin 2t, 0.1 t, 0.5 cos t))
# carrying a square plate (0.8 × 0.8 m) of the paper's load mass, 0.4 kg, by its corners,
# on the paper's rods, with the rigid-body controller (docs/model.md §16) and R_0d = I.
# From links that start nearly level the transient tilts the plate and turns it once
# about the vertical before it settles on the reference; its yaw, the slowest mode
# with these gains, is the last to converge.
name: rigid-plate-paper-n4
duration: 10.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}
payload:
  type: rigid-body
  mass: 0.4
  shape: {box: [0.8, 0.8, 0.01]}
  position: [1, 0, 0]
reference: {type: paper}
vehicles:                  # m_i = 0.755 kg, J_i = diag(0.0820, 0.0845, 0.1377) kg m²
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 0, phi: 80}   # θ_i = (i-1)·90°, φ = 80°
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    attachment: [0.4, 0.4, 0]
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 90, phi: 80}   # θ_i = (i-1)·90°, φ = 80°
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    attachment: [-0.4, 0.4, 0]
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 180, phi: 80}   # θ_i = (i-1)·90°, φ = 80°
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    attachment: [-0.4, -0.4, 0]
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 270, phi: 80}   # θ_i = (i-1)·90°, φ = 80°
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    attachment: [0.4, -0.4, 0]
controller:
  type: rigid-body
  model: full
  feedforward: exact
  gains: {k_x: 12, k_v: 5, k_R0: 0.2, k_Omega0: 0.1, k_q: 16, k_omega: 5, k_R: 9, k_Omega: 3, epsilon: 0.2}
