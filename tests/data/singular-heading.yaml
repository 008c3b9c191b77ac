# A run that meets the singularity of (17) on its way: everything stays in the x-z
# plane, and as the load swings, the desired force F_d turns through the heading s_d,
# which points where F_d points when the desired acceleration is -1 m/s² along e1
# (t = π/12 s on the reference). Used by the command-line tests.
name: singular-heading
duration: 2.0
payload: {mass: 0.4, position: [0, 0, 0], velocity: [1, 0, 0]}
reference:
  type: sinusoids
  x: [{amplitude: 0.5, angular_frequency: 2.0, phase: 0.0}]
vehicles:
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 180, phi: 30}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 0, phi: 30}
controller:
  type: relative
  model: simplified
  formation:
    - {theta: 0, phi: 30}
    - {theta: 180, phi: 30}
  heading: [-0.10141127295826774, 0, -0.9948445877206066]
