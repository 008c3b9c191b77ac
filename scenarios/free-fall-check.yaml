# One vehicle on a tilted link with constant thrust that does not balance gravity:
# the load swings and the pair sinks. A quick look at the open-loop dynamics; the
# energy column of trajectory.csv changes exactly by the work of the thrust.
name: free-fall-check
gravity: 9.81
duration: 2.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}            # seconds between rows of trajectory.csv
payload: {mass: 0.4, position: [1, 0, 0], velocity: [0, 0, 0]}
vehicles:
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]          # diagonal, or a 3x3 list of rows
    link_length: 0.6
    link_direction: [0.6, 0.0, 0.8]             # q_i(0), unit
    link_rate: [0, 0, 0]                       # ω_i(0), orthogonal to q_i
    attitude: [[1,0,0],[0,1,0],[0,0,1]]        # R_i(0), rows
    body_rate: [0, 0, 0]                       # Ω_i(0)
controller:
  type: open-loop                              # constant inputs, for checks and drop tests
  thrust: [7.4]                                # f_i, one per vehicle
  moment: [[0, 0, 0]]                          # M_i, one per vehicle
