# rotors-relative-n4 as a real flight would see it: the controller believes the load
# is 20 % lighter than it is, runs at 200 Hz on noisy state estimates, and the air
# moves: a 3 m/s mean wind with MIL-F-8785C moderate turbulence at 10 m (sigma_u =
# sigma_v = 2.9 m/s, sigma_w = 1.5 m/s), acting through drag on the load and the
# vehicles. The load hangs on cables (restitution 0): they go slack instead of pushing.
#
# The recommended settings, and why, measured on the starts of
# sweeps/realistic-monte-carlo.yaml (500 in light turbulence, or the first 100 or 200;
# settled: within 0.25 m of y_d to the end; lost: more than 5 m off at 10 s):
# - k_q = 7, k_omega = 3 (the paper's 16 and 5): a link loop of 2.6 rad/s, damping
#   0.57, that the attitude loop (11.6 rad/s behind a 0.03 s motor lag) can outrun.
#   With the paper's 16 and 5 the rotors saturate and 119 of the 500 end more than
#   5 m off (117 on rigid links; without noise and turbulence 14 of 100, and 2 of 100
#   with the motor lag cut to 1 ms); with k_q = 12, 2-8 of 100 (k_omega = 2.5-7).
#   k_q = 9, k_omega = 2.5 loses 3 of 500 with the paper's law and 7 with the integral
#   terms; k_q = 7, k_omega = 3 loses 2 and none.
# - controller.integral {h_y: 0.15, h_q: 1}, c_y = c_q = 1.5 (docs/model.md §17): the
#   estimates take up the mean drag and the mass error. The defaults (h_y = 3.6,
#   h_q = 24, sized for the 0.6 kg triangle) diverge here: every case ends more than
#   5 m off, the cables slack for seconds. h_y = 0.6 settles 173 of 200 where 0.15
#   settles 196; h_q = 2 settles more (494 of 500) but loses 2 that h_q = 1 holds,
#   h_q = 3 loses 5.
# - k_R = 0.74, k_Omega = 0.4: an attitude loop of 11.6 rad/s, damping 0.63, about
#   J_max (the hand rule of rotors-relative-n4). Less damping (k_Omega = 0.3) loses 64
#   of 200; gains.attitude {natural_frequency: auto} sizes the loop to 3.8 rad/s (a
#   30 deg error about roll or pitch, the rotors' strongest directions, at their limit
#   at every thrust from that error's to hover); sized at the hover thrust alone, 4.1
#   rad/s, it lost 89 of 100.
# With these, 493 of the 500 starts settle (median final |e_y| 0.10 m), none lost;
# the paper's law (controller.integral: null) settles 267 (median 0.23 m), loses 2.
#
# What happens here: over the seeds 1-10 (the same for sensing.seed and
# environment.seed) the load stays within 1.13 m of y_d and ends 0.15-0.60 m off it; a
# rotor is at a limit for 2.6-5.2 s of the 10 s, and a cable goes slack in seeds 8 and
# 9 (for at most 2.3 s). The paper's law with the same gains (--set
# controller.integral=null) loses the load in seeds 4, 9 and 10 (5-41 m off at 10 s; with
# `termination: {load_error: 2}` these end `lost`, exit status 4) and ends 0.19-0.96 m
# off in the others. Moderate turbulence is near what these settings ride out: the
# Monte Carlo's 500 randomized starts with this scenario as its base
# settle in 329, end more than 5 m off in 23 (the paper's law: 128 and 46),
# those with a rotor at a limit for most of the 10 s.
# realistic-relative-n4-light is the same in light turbulence.
name: realistic-relative-n4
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
    turbulence: {model: dryden, intensity: moderate, altitude: 10}
  drag:                      # ~0.5 rho C_d A for a 5 cm sphere and a small quadrotor
    payload: {linear: 0.0, quadratic: 0.01}
    vehicles: {linear: 0.1, quadratic: 0.03}
  seed: 1
