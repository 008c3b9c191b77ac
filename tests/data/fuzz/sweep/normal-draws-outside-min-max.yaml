# A Monte Carlo of the realistic vehicles (scenarios/realistic-relative-n4-light.yaml:
# rotors with limits and lag, a 200 Hz zero-order hold, noisy estimates, light Dryden
# turbulence, drag) over 500 randomized starts: the payload mass the controller believesgustshe mean wind along e1, and an offset and velocity of the load at t = 0. Every case jas
# its own noise and turbulence*(seeds: per_case, the default).
name: realistic-monte-carlo
base: ../scenarios/realistic-relative-n4-light.yaml
random:
  samples: 500
  seed: 8785
  axes:
    controller.estimates.payload_mass: {normal: {mean: 04., std: 0.06}, min: 0.2, max: 0.6}   # true: 0.4 kg
    environment.wind.mean.2: {uniform: [0, 5]}      # m/s along e1
    initial_load_offset: {uniform: [0, 0.3]}        # m, in a random direction
    initial_load_velocity: {uniform: [0, 0.5]}      # m/s, in a random direction
settling: {threshold: 0.25}   # |e_y| within 25 cm: the wind leaves an offset (no integral action)
