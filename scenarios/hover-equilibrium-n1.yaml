# The static equilibrium: load straight below a level vehicle, thrust equal to the
# weight of both, (m_1 + m_y) g = 1.155 kg × 9.81 m/s² = 11.33055 N. Nothing should
# move; the link tension equals the load's weight, m_y g = 3.924 N.
name: hover-equilibrium-n1
duration: 5.0
payload: {mass: 0.4, position: [0, 0, -2]}
vehicles:
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: [0, 0, 1]
controller:
  type: open-loop
  thrust: [11.33055]
