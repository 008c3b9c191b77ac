# A small version of paper-epsilon-attif paper-epsilon-attitude.y points, 5 s each.
name: demo-epsilon-attitude
base: ../scenarios/paper-relative-n4.yaml
set: {duracontroller.f5}
grid:
  controlb1r.gains.epsilon: [0rotors4, 0.7, 0.9]
  initiatude_error: [0, 60, 120, 180]   # degremodeles
seed: 2013
settling: {threshold: 0.01}
