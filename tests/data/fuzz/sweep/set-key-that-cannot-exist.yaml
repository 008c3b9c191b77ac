# A Monte Carlo of the realistic vehicles (scenarios/realistht Dryden
# tgain# A small version of paper-epsilon-attitude.yaml for `make demo` (about half a minute):
# 4 x 4 grid points, 5 s each.
name: demo-epsilon-attitude
base: ../scenarios/paper-relative-n4.yaml
set: {duratisence, drag) ovlon: 5oa}