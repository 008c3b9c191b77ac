# A triangular plate (side 1.2 m, 0.6 kg) hung at its corners from three hovering
# vehicles on cables, tossed upward at 1.5 m/s while it turns at 1.4 rad/s: the cables
# start slack (span 0.8 of 1 m), the plate rises, stops and falls back, and the cables
# snap taut one after another, each impulse acting at its corner on the 6-DoF load
# (docs/model.md §15, (15.6)). Open loop: each vehicle's thrust is its own weight and a
# third of the plate's, so after the snaps the team moves on with the momentum it has.
name: rigid-body-toss-n3-cables
duration: 3.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.005}
payload:
  type: rigid-body
  mass: 0.6
  shape: {triangle: 1.2}          # inertia of a uniform plate: m s² diag(1/24, 1/24, 1/12)
  position: [0, 0, 0]
  velocity: [0, 0, -1.5]          # e3 points down: 1.5 m/s up
  body_rate: [0.8, 0.4, 1.0]
vehicles:
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    attachment: [0.69282032, 0, 0]        # the corners, s/√3 from the centre
    link: {type: cable, distance: 0.8, distance_rate: -1.5}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    attachment: [-0.34641016, 0.6, 0]
    link: {type: cable, distance: 0.8, distance_rate: -1.5}
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    attachment: [-0.34641016, -0.6, 0]
    link: {type: cable, distance: 0.8, distance_rate: -1.5}
controller:
  type: open-loop
  thrust: [9.36855, 9.36855, 9.36855]     # (m_i + m_0/3) g
