# Three light vehicles (J = 0.012 kg m² about each axis) on rotors of 0.2 to 9 N with
# 0.03 s lag and the default gains (k_R = 9, k_Omega = 3, epsilon = 0.2: k_R/epsilon² =
# 225 N m/rad), carrying the load 1 m from links tilted 70°. The law asks for up to
# ~60 N m of the 1.87 N m that arms of 0.15 m make, and a rotor is at a limit for 11 to
# 24 % of the run: the warnings must say both (tests/test_simulator.cpp, RunWarnings;
# tests/test_cli.cpp).
name: light-rotors-n3
duration: 5.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.05}
payload: {mass: 0.3, position: [0, 0, 0], velocity: [0, 0, 0]}
reference: {type: transfer, to: [1, 0, 0], duration: 4}
vehicles:
  - mass: 0.6
    inertia: [0.012, 0.012, 0.012]
    link_length: 1.0
    link_direction: {theta: 0, phi: 70}
    rotors: {layout: x, arm_length: 0.15, thrust_min: 0.2, thrust_max: 9.0, torque_coefficient: 0.016, time_constant: 0.03}
  - mass: 0.6
    inertia: [0.012, 0.012, 0.012]
    link_length: 1.0
    link_direction: {theta: 120, phi: 70}
    rotors: {layout: x, arm_length: 0.15, thrust_min: 0.2, thrust_max: 9.0, torque_coefficient: 0.016, time_constant: 0.03}
  - mass: 0.6
    inertia: [0.012, 0.012, 0.012]
    link_length: 1.0
    link_direction: {theta: 240, phi: 70}
    rotors: {layout: x, arm_length: 0.15, thrust_min: 0.2, thrust_max: 9.0, torque_coefficient: 0.016, time_constant: 0.03}
controller:
  type: relative
  formation:
    - {theta: 0, phi: 30}
    - {theta: 120, phi: 30}
    - {theta: 240, phi: 30}
