# The paper's formation and trajectory carried by vehicles with real rotors (the rotors
# of paper-relative-n4-rotors: 6 N each, motor lag 0.03 s), from a start the rotors
# can recover from: the load at y_d(0) with velocity ẏ_d(0), each link on its desired
# direction q_id(0) (the relative formation turned by the heading s_d = -e2), no yaw
# error, attitudes level (|psi_i| = 15-27 degrees from R_ci).
#
# The attitude gains are sized for the rotors: k_R/epsilon² = 18.5 N m/rad and
# k_Omega/epsilon = 2 N m s/rad give an attitude loop of ~15 rad/s, damping 0.8, that
# the 0.03 s lag can follow (the paper's 225 and 15 saturate the 1.7 N m the rotors
# give, and with the lag the loop goes unstable). About J_max = 0.1377 kg m² this is
# gains.attitude: {natural_frequency: 11.6, damping: 0.63} (docs/model.md, "Attitude gains
# sized to the vehicle"). Load and link gains are the paper's.
#
# What happens: the rotors saturate in the first 0.3 s (the initial attitude errors),
# then stay inside their limits; the load converges to |e_y| = 2.6e-3 m at 10 s, still
# decreasing (the softer attitude loop slows the convergence the paper run shows).
name: rotors-relative-n4
duration: 10.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}
payload: {mass: 0.4, position: [0, 0, 0.4], velocity: [1.6, 0.08, 0]}   # y_d(0), ẏ_d(0)
reference: {type: paper}   # y_d(t) = 0.8 (sin 2t, 0.1 t, 0.5 cos t) m
vehicles:                  # m_i = 0.755 kg, J_i = diag(0.0820, 0.0845, 0.1377) kg m²
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 270, phi: 30}   # on q_id(0) = Q r_id
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    rotors: {layout: x, arm_length: 0.2, thrust_min: 0.0, thrust_max: 6.0, torque_coefficient: 0.016, time_constant: 0.03}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 0, phi: 30}   # on q_id(0) = Q r_id
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    rotors: {layout: x, arm_length: 0.2, thrust_min: 0.0, thrust_max: 6.0, torque_coefficient: 0.016, time_constant: 0.03}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 90, phi: 30}   # on q_id(0) = Q r_id
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    rotors: {layout: x, arm_length: 0.2, thrust_min: 0.0, thrust_max: 6.0, torque_coefficient: 0.016, time_constant: 0.03}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 180, phi: 30}   # on q_id(0) = Q r_id
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    rotors: {layout: x, arm_length: 0.2, thrust_min: 0.0, thrust_max: 6.0, torque_coefficient: 0.016, time_constant: 0.03}
controller:
  type: relative
  model: full
  feedforward: exact
  gains: {k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5, k_R: 0.74, k_Omega: 0.4, epsilon: 0.2}
  formation:               # r_id: θ_id = (i-1)·90°, φ_d = 30°
    - {theta: 0, phi: 30}
    - {theta: 90, phi: 30}
    - {theta: 180, phi: 30}
    - {theta: 270, phi: 30}
  heading: [0, -1, 0]      # s_d = -e2
  b1: [1, 0, 0]            # b_1i = e1: no initial yaw error
