# rotors-relative-n4 as a real flight would see it: the controller believes the load
# is 20 % lighter than it is, runs at 200 Hz on noisy state estimates, and the air
# moves: a 3 m/s mean wind with MIL-F-8785C moderate turbulence at 10 m (sigma_u =
# sigma_v = 2.9 m/s, sigma_w = 1.5 m/s), acting through drag on the load and the
# vehicles.
#
# What happens: the controller does not hold the load. Over the seeds 1-10 (the same
# for sensing.seed and environment.seed) the load is lost (|e_y| > 10 m at 10 s) in 6
# and ends 7 m off in seed 1; seeds 5, 7 and 10 stay within 1.3 m (with
# `termination: {load_error: 2}` the others end `lost`, exit status 4). Each part
# alone is survivable (moderate
# turbulence without noise: 2 of 3 seeds; noise with the mass error: |e_y| = 8e-3 m);
# together a rotor is at a limit for 4-10 s of the 10 s. The law has no integral
# action and no disturbance rejection beyond its gains. realistic-relative-n4-light
# is the same in light turbulence, which it rides out.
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
  rate: 200                # Hz, zero-order hold
  estimates: {payload_mass: 0.32}   # believed 20 % lighter than the true 0.4 kg
  gains: {k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5, k_R: 0.74, k_Omega: 0.4, epsilon: 0.2}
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
