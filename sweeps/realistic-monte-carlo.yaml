# A Monte Carlo of the realistic vehicles (scenarios/realistic-relative-n4-light.yaml:
# rotors with limits and lag, a 200 Hz zero-order hold, noisy estimates, light Dryden
# turbulence, drag, the load on cables) over 500 randomized starts: the payload mass the
# controller believes, the mean wind along e1, and an offset and velocity of the load at
# t = 0. Every case has its own noise and turbulence (seeds: per_case, the default).
#
# The starts are flown by two laws (the grid axis, 500 cases each): the paper's law
# (controller.integral: null) and the scenario's recommended law, the same gains with the
# integral terms of docs/model.md §17 (h_y = 0.15, h_q = 1). The two grid points draw
# their starts apart (a case's draws follow its index), from the same distributions.
#
# What happens: with the integral terms 487 of the 500 settle within 0.25 m (median
# final |e_y| 0.10 m), none ends more than 5 m off and the largest |e_y| is 1.14 m; the
# 13 that do not are still closing in at 10 s (0.25-0.40 m), 9 of them in winds above
# 3.8 m/s. The paper's law settles 267 (median 0.23 m): the mean drag and the
# mass error leave an offset that grows with the wind, and 2 end more than 5 m off.
# Flown with the integral terms from the paper's law's own 500 starts (the first 500
# cases, as a sweep without the grid axis draws them), 488 settle and none ends more
# than 5 m off, the 2 the paper's law loses included.
name: realistic-monte-carlo
base: ../scenarios/realistic-relative-n4-light.yaml
grid:
  controller.integral: [null, {h_y: 0.15, h_q: 1}]   # the paper's law; with integral terms
random:
  samples: 500
  seed: 8785
  axes:
    controller.estimates.payload_mass: {normal: {mean: 0.4, std: 0.06}, min: 0.2, max: 0.6}   # true: 0.4 kg
    environment.wind.mean.1: {uniform: [0, 5]}      # m/s along e1
    initial_load_offset: {uniform: [0, 0.3]}        # m, in a random direction
    initial_load_velocity: {uniform: [0, 0.5]}      # m/s, in a random direction
settling: {threshold: 0.25}   # |e_y| within 25 cm
