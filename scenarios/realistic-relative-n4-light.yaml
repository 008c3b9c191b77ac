# realistic-relative-n4 in MIL-F-8785C light turbulence at 10 m (sigma_u = sigma_v =
# 1.5 m/s, sigma_w = 0.8 m/s): the same 20 % payload-mass error, noisy estimates at
# 200 Hz, 3 m/s mean wind and drag, the load on cables, and the same recommended
# settings (their reasons are in realistic-relative-n4's header).
#
# What happens: over the seeds 1-10 the load stays within 0.60 m of y_d and ends
# within 0.05-0.27 m of it; no cable goes slack (tension >= 0.24 N); a rotor is at a
# limit for 2.5-3.3 s of the 10 s, much of it in the first 0.5 s (the attitudes start
# level) and then in short bursts. The paper's law with the same gains (--set
# controller.integral=null) ends 0.13-0.64 m off: the mean drag and the mass error
# leave an offset that the integral terms take out. sweeps/realistic-monte-carlo.yaml
# flies both over 500 randomized starts.
name: realistic-relative-n4-light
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
    link: {type: cable}   # slack when it would push; taut again with an inelastic impulse
    rotors: {layout: x, arm_length: 0.2, thrust_min: 0.0, thrust_max: 6.0, torque_coefficient: 0.016, time_constant: 0.03}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 0, phi: 30}   # on q_id(0) = Q r_id
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    link: {type: cable}   # slack when it would push; taut again with an inelastic impulse
    rotors: {layout: x, arm_length: 0.2, thrust_min: 0.0, thrust_max: 6.0, torque_coefficient: 0.016, time_constant: 0.03}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 90, phi: 30}   # on q_id(0) = Q r_id
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    link: {type: cable}   # slack when it would push; taut again with an inelastic impulse
    rotors: {layout: x, arm_length: 0.2, thrust_min: 0.0, thrust_max: 6.0, torque_coefficient: 0.016, time_constant: 0.03}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 180, phi: 30}   # on q_id(0) = Q r_id
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    link: {type: cable}   # slack when it would push; taut again with an inelastic impulse
    rotors: {layout: x, arm_length: 0.2, thrust_min: 0.0, thrust_max: 6.0, torque_coefficient: 0.016, time_constant: 0.03}
controller:
  type: relative
  model: full
  feedforward: exact
  rate: 200                # Hz, zero-order hold
  estimates: {payload_mass: 0.32}   # believed 20 % lighter than the true 0.4 kg
  gains: {k_y: 12, k_ydot: 5, k_q: 7, k_omega: 3, k_R: 0.74, k_Omega: 0.4, epsilon: 0.2}
  integral: {h_y: 0.15, h_q: 1}   # c_y = c_q = 1.5, limit m_T g (the defaults)
  formation:               # r_id: θ_id = (i-1)·90°, φ_d = 30°
    - {theta: 0, phi: 30}
    - {theta: 90, phi: 30}
    - {theta: 180, phi: 30}
    - {theta: 270, phi: 30}
  heading: [0, -1, 0]      # s_d = -e2
  b1: [1, 0, 0]            # b_1i = e1: no initial yaw error
sensing:                   # a state estimate of motion-capture / VIO quality
  noise: {y: 0.005, y_dot: 0.02, q: 0.01, omega: 0.02, R: 0.005, Omega: 0.01}
  seed: 1
environment:
  wind:
    mean: [3, 0, 0]          # m/s
    turbulence: {model: dryden, intensity: light, altitude: 10}
  drag:                      # ~0.5 rho C_d A for a 5 cm sphere and a small quadrotor
    payload: {linear: 0.0, quadratic: 0.01}
    vehicles: {linear: 0.1, quadratic: 0.03}
  seed: 1
