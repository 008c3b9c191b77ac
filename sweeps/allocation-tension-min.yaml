# Where tautness costs tracking (docs/model.md §19): the box of
# scenarios/rigid-box-n4-cables-turn-qp.yaml through its turn with the barrier allocation,
# tension.min from 0.2 N (no bound binds after the start) to 2.2 N (within 0.25 N of the
# hover share, 2.45 N), with the vehicles' attitude controlled (full) and with the
# thrust vector applied directly (simplified, Section III-B). The table holds the load's
# tracking error, the cables' least tension and their slack time for each bound.
name: allocation-tension-min
base: ../scenarios/rigid-box-n4-cables-turn-qp.yaml
grid:
  controller.model: [full, simplified]
  controller.allocation.tension.min: [0.2, 0.6, 1.0, 1.4, 1.6, 1.8, 2.0, 2.2]
metrics: [rms_e_y, peak_e_y, final_e_y, min_tension, slack_time, min_thrust, max_thrust]
save: summary
