# The paper's four vehicles and load (Section IV) dropped with no thrust, links
# swinging and bodies tumbling. The system falls freely; about its centre of mass it
# is isolated, so the column kinetic_internal stays constant (an integrator check).
name: spinning-drop-n4
duration: 10.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.02}
payload: {mass: 0.4, position: [1, 0, 0], velocity: [0, 0, 0]}
vehicles:
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 0, phi: 80}       # degrees: (cos θ sin φ, sin θ sin φ, cos φ)
    link_rate: [0, 1.5, 0]
    body_rate: [0.5, -1.0, 2.0]
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.8
    link_direction: {theta: 90, phi: 80}
    link_rate: [-1.0, 0, 0]
    body_rate: [0, 1.5, 0.3]
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 180, phi: 80}
    link_rate: [0, -0.8, 0]
    body_rate: [-2.0, 0, 1.0]
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 1.0
    link_direction: {theta: 270, phi: 80}
    link_rate: [0.5, 0, 0]
    body_rate: [1.0, 1.0, -1.0]
controller:
  type: open-loop
  thrust: [0, 0, 0, 0]
