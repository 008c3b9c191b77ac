# random.samples 1e8: its table alone needed about 15 GB, and adding the costs of its
# cases took hours before a word was said.
base: ../scenarios/paper-relative-n4.yaml
set: {duration: 0.001}
random:
  samples: 1e8
  axes:
    payload.mass: {uniform: [0.3, 0.5]}
