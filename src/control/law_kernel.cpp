// The law's evaluation for one lane width (jet.hpp, MULTILIFT_LANES), behind LawKernel;
// law_avx.cpp builds it a second time for four lanes.
#include "law_kernel.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "attitude_law.hpp"
#include "formation_law.hpp"

namespace multilift::detail {
inline namespace MULTILIFT_LANE_NS {
namespace {

class Kernel final : public LawKernel {
 public:
  Kernel(const Model& model, const ControllerConfig& config, const Reference& reference)
      : model_(model),
        config_(config),
        reference_(reference),
        jets_(model.n()),
        attitude_((model.n() + detail::lanes - 1) / detail::lanes) {
    set_b1(0.0);
    set_constants(model_, config_, jets_);
    set_inertia(model_, attitude_);
    set_gains(model_, config_, attitude_);
  }

  std::size_t lanes() const override { return detail::lanes; }
  const SolveTimes* allocation_times() const override {
    if (jets_.barrier) return &jets_.barrier->times();
    return jets_.allocation ? &jets_.allocation->times() : nullptr;
  }

  void recall_allocation(const LawKernel& flying, bool before_last) override {
    if (!jets_.allocating()) return;
    const Kernel& f = same_kernel(*this, flying);
    recall_allocations(jets_.allocation, jets_.barrier, f.jets_.allocation, f.jets_.barrier,
                       before_last);
  }

  bool bound_estimates(State& x) const override {
    const FormationJets& J = jets_;
    bool bounded = bound_estimate(x.data() + J.integral_x, J.limit);  // Δ̄_y
    for (std::size_t i = 0; i < model_.n(); ++i)
      bounded |= bound_estimate(x.data() + J.integral_links_x + 3 * i, J.limit);  // Δ̄_i
    return bounded;
  }

  double* integral_rates(double* r) const override {
    const FormationJets& J = jets_;
    r = put_vec(r, J.D_y.coefficient(1));  // (17.1), the rate at t
    // Each vehicle's rate (17.3), Δ̄_i's coefficient 1 at t, from its lane: whole groups
    // lane by lane as constants (a lane chosen at run time goes through memory), the
    // last group's vehicles after them. The rates go where no jet is (restrict): without
    // that, GCC checks at run time whether they overlap, which costs more than the copy.
    const std::size_t n = model_.n();
    double* __restrict out = r;
    const auto rates = [&](const LJVec& D, std::size_t l) {
      *out++ = D.x.c[1][l], *out++ = D.y.c[1][l], *out++ = D.z.c[1][l];
    };
    const std::size_t whole = n / detail::lanes;
    for (std::size_t p = 0; p < whole; ++p) [&]<std::size_t... l>(std::index_sequence<l...>) {
        (rates(J.link_integrals[p].D, l), ...);
      }
    (std::make_index_sequence<detail::lanes>{});
    for (std::size_t i = detail::lanes * whole; i < n; ++i)
      rates(J.link_integrals[whole].D, i - detail::lanes * whole);
    return out;
  }

  MULTILIFT_HOT void solve(double t, const State& x, ControlOutput& out, bool everything) override {
    const std::size_t n = model_.n();
    FormationJets& J = jets_;
    const auto t_bits = std::bit_cast<std::uint64_t>(t);
    if (!has_reference_ || t_bits != reference_t_) {
      has_reference_ = false;  // until made whole: set_reference_jets may throw
      set_reference_jets(config_, reference_, t, J);
      reference_t_ = t_bits;
      has_reference_ = true;
    }
    solve_closed_loop(model_, config_, x, J);
    const bool exact = config_.feedforward == Feedforward::exact;
    if (everything) {
      out.y_d = J.Yd.value();
      out.e_y = x.y() - out.y_d;
      out.e_ydot = x.y_dot() - J.Yd_dot.value();
      out.F_d = J.load.F_d.value();
    }
    if (config_.has_integral) {
      out.Dhat_y = J.D_y.value();
      out.Dhat_y_rate = J.D_y.coefficient(1);
    }
    if (config_.has_observer) out.Fhat_y = J.F_hat;
    if (J.allocation)
      report_allocation(*J.allocation, out);
    else if (J.barrier)
      report_allocation(*J.barrier, out);
    for_each_vehicle(n, [&](std::size_t i, auto l) {
      VehicleControl& v = out.vehicles[i];
      if (everything) {
        v.q_d = value_of(J, &LinkTerms::q_d, i, l);
        v.omega_d = value_of(J, &LinkTerms::omega_d, i, l);
        v.omega_d_dot = exact ? value_of(J, &LinkTerms::omega_d_dot, i, l) : Vec3::Zero();
        v.e_q = value_of(J, &LinkTerms::e_q, i, l);
        v.e_omega = value_of(J, &LinkTerms::e_omega, i, l);
        v.mu = value_of(J, &LinkTerms::mu, i, l);
      }
      v.u = lane(J.u[i / detail::lanes].coefficient(0), l);
      if (config_.has_integral && everything) {
        const LinkIntegral& G = J.link_integrals[i / detail::lanes];
        v.Dhat = lane(G.D.coefficient(0), l);
        v.Dhat_rate = lane(G.D.coefficient(1), l);
      }
      if (config_.model != AttitudeModel::full) without_attitude(v);
    });
    if (config_.model == AttitudeModel::full) {
      if (config_.b1_rate != 0.0) set_b1(t);  // without turning it is set once, a constant
      attitude_laws(x, J.u, config_.b1_rate == 0.0, exact, everything, attitude_,
                    out.vehicles);
    }
  }

 private:
  // b_1i(t) of every vehicle into the attitude jets; a repeated lane repeats the last.
  void set_b1(double t) {
    const std::size_t n = model_.n();
    if (config_.b1.size() < n) return;  // the simplified model has none
    for (std::size_t p = 0; p < attitude_.size(); ++p)
      for (std::size_t l = 0; l < detail::lanes; ++l)
        attitude_[p].b1.set_lane(
            l, turning_about_e3(config_.b1[std::min(detail::lanes * p + l, n - 1)], config_.b1_rate,
                                t));
  }

  const Model& model_;
  const ControllerConfig& config_;
  const Reference& reference_;
  FormationJets jets_;
  std::vector<AttitudeJets> attitude_;
  // The time of the reference jets in jets_: they depend on t alone, and the stages of a
  // step share times (t + h/2 twice, t + h with the next step's first), so half of the
  // evaluations find them made. Compared bit for bit (-0 is not 0 to sin).
  std::uint64_t reference_t_ = 0;
  bool has_reference_ = false;
};

}  // namespace
}  // namespace MULTILIFT_LANE_NS

#if MULTILIFT_LANES == 2
std::unique_ptr<LawKernel> make_pair_kernel(const Model& model, const ControllerConfig& config,
                                            const Reference& reference) {
  return std::make_unique<Kernel>(model, config, reference);
}
#else
std::unique_ptr<LawKernel> make_quad_kernel_on_avx(const Model& model,
                                                   const ControllerConfig& config,
                                                   const Reference& reference) {
  return std::make_unique<Kernel>(model, config, reference);
}
#endif

}  // namespace multilift::detail
