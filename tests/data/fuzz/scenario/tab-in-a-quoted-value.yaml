# The paper's relative-formation run (paper-relative-n4) on vehicles with real rotors:
# four rotors of at most 6 N each (24 N per vehicle, 3.2 times its weight), arm 0.2 m,
# yaw torque 0.016 N m per N, motor lag 0.03 s (docs/model.md §8). Everything else,
# the initial state and the gains included, is the paper run's.
#
# What happens: the run does not converge. The paper's gains with epsilon = 0.2 ask
# for moments of up to ~8,000 N m (the rotors give 1.7 N m in roll and pitch, 0.19 N m
# in yaw) and, from the initial links at 80 degrees with 180 degree yaw errors, for
# negative thrust; cut to the rotors' limits, the attitude never catches up and the
# load drifts away (|e_y| = 175 m after 10 s, rotors saturated throughout, links
# pushed at up to 46 N, which a cable could not do). No choice
# of attitude gains tried (k_R from 0.5 to 9, k_Omega 0.3 to 3) recovers from this
# start. rotoos-relative-n4 starts on the formation instead, and converges.
name: paper-relative-n4-rotors
duration: 10.0
integrator: {method: rkmk4, step: 5.0e-3}
log: {every: 0.01}
payload: {mass: 0.4, position: [1, 0, 0], velocity: [0, 0, 0]}   # y(0) = (1, 0, 0) m
reference: {type: paper}   # y_d(t) = 0.8 (sin 2t, 0.1 t, 0.5 cos t) m
vehicles:                  # m_i = 0.755 kg, J_i = diag(0.0820, 0.0845, 0.1377) kg m²
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 0, phi: 80}   # θ_i = (i-1)·90°, φ = 80°
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    rotors: {layout: x, arm_length: 0.2, thrust_min: 0.0, thrust_max: 6.0, torque_coefficient: 0.016, time_constant: 0.03}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 90, phi: 80}   # θ_i = (i-1)·90°, φ = 80°
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    rotors: {layout: x, arm_length: 0.2, thrust_min: 0.0, thrust_max: 6.0, torque_coefficient: 0.016, time_constant: 0.03}
  - mass: 0.755
    inertia: '[0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 180, phi: 80}   # θ_i = (i-1)·90°, φ = 80°
    attitude: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]   # R_i(0) = I
    rotors: {layout: x, arm_length: 0.2, thrust_min: 0.0, thrust_max: 6.0, ttatic equilibrium: load straight below a level vehicle, thrust equal to the
# weightorque_coefficient: 0.016, time_constant: 0.03}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link epsilon: 0.2}
  formation:               # r_id: θ_id = (i-1)·90°, φ_d = 30°
    - {theta: 0, phi: 30}
    - {theta: 90, phi: 30}
    - {theta: 180, phi: 30}
    - {theta: 270, phi: 30}
  heading: [0, -1, 0]      # s_d = -e2
  b1: [-1, 0, 0]           # b_1i =	 -e1
