# Simplified model (Section III-B: u_i applied directly, attitude not controlled).
# Paper, Section IV, Fig. 4: flying inverted spherical pendulum, n = 1 (vehicle 1
# of the n = 4 examples). The paper gives no initial condition for this case; this one
# has large link and attitude errors: the load starts above the vehicle but 30° off
# the vertical (q_1(0) at φ = 150° from e3, i.e. q_1·e3 = -0.866), and the vehicle is
# rolled by 2.5 rad (143°) about e1. With y(0) = (1, 0, 0) the initial attitude error
# to R_c1 is about 155° and the link direction error |e_q1| about 0.92.
# Gains: the paper gives none. k_y, k_ydot, k_q, k_omega are those of a public
# re-implementation of this system (docs/model.md §5). This model has no attitude loop,
# so k_R, k_Omega and epsilon, which the full-model twin sets, do not act here.
name: paper-inverted-pendulum-n1-simplified
duration: 10.0
integrator: {method: rkmk4, step: 1.0e-3}
log: {every: 0.01}
payload: {mass: 0.4, position: [1, 0, 0], velocity: [0, 0, 0]}   # y(0) = (1, 0, 0) m
reference: {type: paper}   # y_d(t) = 0.8 (sin 2t, 0.1 t, 0.5 cos t) m
vehicles:
  - mass: 0.755
    inertia: [0.0820, 0.0845, 0.1377]
    link_length: 0.6
    link_direction: {theta: 0, phi: 150}
    attitude:                # exp(2.5 ê1)
      - [1, 0, 0]
      - [0, -0.8011436155469337, -0.5984721441039564]
      - [0, 0.5984721441039564, -0.8011436155469337]
controller:
  type: relative
  model: simplified
  feedforward: exact
  gains: {k_y: 12, k_ydot: 5, k_q: 16, k_omega: 5}
  formation: [[0, 0, 1]]   # r_1d = e3, the only choice for n = 1 (10)
  inverted: [true]          # q_1d = +F_d/|F_d|: the load above the vehicle (Remark 2)
  b1: [-1, 0, 0]
