# A Monte Carlo of the realistic vehicles (scenarios/realistic-relative-n4-light.yaml:
# rotors with limits and lag, a 200 Hz zero-order hold, noisy estimates, light Dryden
# turbulence, drag, the load on cables) over 500 randomized starts: the payload mass the
# controller believes, the mean wind along e1, and an offset and velocity of the load at
# t = 0. Every case has its own noise and turbulence (seeds: per_case, the default).
#
# The starts are flown by four controller options (two grid axes, 500 cases each): the
# paper's law (controller.integral and controller.disturbance_observer null), the
# scenario's recommended law, the same gains with the integral terms of docs/model.md §17
# (h_y = 0.15, h_q = 1), the disturbance observer of §18 (bandwidth 5 rad/s), and both.
# Each grid point draws its starts apart (a case's draws follow its index), from the same
# distributions. What each settles, and how many it loses, is the README's table of
# controller options (tests/python/test_doc_numbers.py checks it against this sweep).
name: realistic-monte-carlo
base: ../scenarios/realistic-relative-n4-light.yaml
grid:
  controller.integral: [null, {h_y: 0.15, h_q: 1}]   # the paper's law; with integral terms
  controller.disturbance_observer: [null, {bandwidth: 5}]   # without; with the observer of §18
random:
  samples: 500
  seed: 8785
  axes:
    controller.estimates.payload_mass: {normal: {mean: 0.4, std: 0.06}, min: 0.2, max: 0.6}   # true: 0.4 kg
    environment.wind.mean.1: {uniform: [0, 5]}      # m/s along e1
    initial_load_offset: {uniform: [0, 0.3]}        # m, in a random direction
    initial_load_velocity: {uniform: [0, 0.5]}      # m/s, in a random direction
settling: {threshold: 0.25}   # |e_y| within 25 cm
