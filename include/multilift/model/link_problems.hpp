#pragma once
// The problems of links coupled through the load, assembled from what each link kind
// declares (link.hpp: bilateral, unilateral or no contact; docs/model.md §13): the
// impulse when cables snap taut, the tensions that decide which held cables stay held,
// and the maps between a link held at l_i and its free vehicle.
//
// The impulse: impulses Λ_j ≥ 0 act along the unilateral links that are held or snapping
// taut at the instant (and Λ_j of either sign along the bilateral ones): Δ(m_y ẏ) = -Σ Λ_j q_j,
// Δ(m_j ẋ_j) = Λ_j q_j, so the lengthening rates change by -A Λ with A_jk = (q_j·q_k)/m_y +
// δ_jk/m_j (symmetric positive-definite). With w_j = ℓ̇_j⁺ + e_j ℓ̇_j⁻: Λ_j ≥ 0, w_j ≤ 0, Λ_j w_j = 0
// for a cable, w_j = 0 for a rigid link — a linear complementarity problem with a unique solution;
// a cable left with w_j < 0 (or bouncing, e_j > 0) is slack after the instant.
#include <Eigen/Core>
#include <vector>

#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"

namespace multilift {

// Solves: find z with z_j ≥ 0, w_j = b_j - (A z)_j ≤ 0, z_j w_j = 0 for the unilateral
// j, and w_j = 0 (z_j free) for the bilateral j, A symmetric positive-definite. Murty's
// least-index principal pivoting (Murty 1974), finite for a P-matrix; `pivots` returns
// the number of pivots. Throws std::runtime_error if A is not positive-definite.
Eigen::VectorXd solve_impulse_lcp(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                  const std::vector<char>& bilateral, int* pivots = nullptr);

// A cable that the impulse leaves with a lengthening rate above -separation_speed stays
// taut. A bounce this slow (0.1 mm/s) rises 5e-10 m and lasts 2e-5 s under a pull of
// 10 m/s², below anything the model resolves; treated as contact it ends a Zeno
// sequence of ever smaller bounces, and the limit cycle of rate ~sqrt(2 a δ) that the
// snap margin δ (1e-13 l_i, src/model/links/cable_link.cpp) would otherwise feed.
inline constexpr double separation_speed = 1e-4;  // [m/s]

struct Tautening {
  std::vector<double> impulse;  // Λ_i per vehicle [N s], 0 for a link not involved
  std::vector<char> slack;      // per free-flight link: free after the instant
  int pivots = 0;
};

// Held -> free, for a unilateral link: the free vehicle at y - l_i q_i moving at
// ẏ - l_i ω_i × q_i, relative to the load r = l_i q_i, ṙ = l_i ω_i × q_i; the direction
// is held in (q_i, 0), the mode set to slack_mode.
void let_go(const Model& model, State& x, std::size_t i);
// Free at its length with no lengthening rate -> held: q_i = r/|r|, ω_i from ṙ across.
void take_up(const Model& model, State& x, std::size_t i);

// The tensions t_j of the unilateral links `at` of `trial` (each free there, at its
// length with no lengthening rate) under the inputs u and forces F: the
// acceleration-level complementarity problem t_j >= 0, ℓ̈_j <= 0, t_j ℓ̈_j = 0 with
// ℓ̈ = ℓ̈_free - A t, A the response of ℓ̈ to unit tension pairs (bilateral links keep
// their constraint in every evaluation). `tolerance` gets the level below which a
// tension counts as none. `a` is scratch.
Eigen::VectorXd held_tensions(const Model& model, const State& trial, const Inputs& u,
                              const ExternalForces& F, const std::vector<std::size_t>& at,
                              Accelerations& a, double& tolerance);

// Applies the impulse at x for the cables in `snapping` (per vehicle: reaching l_i
// while lengthening; their distance is set to l_i exactly). Every link's (ω_i, ℓ̇_i) is
// rewritten from the new velocities, slack ones included (their coordinates are
// relative to the load, whose velocity jumps).
Tautening apply_tautening(const Model& model, State& x, const std::vector<char>& snapping);

}  // namespace multilift
