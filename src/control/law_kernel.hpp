#pragma once
// The evaluation of the geometric law (15)–(30), built for two lane widths (jet.hpp): pairs
// of vehicles in SSE2 lanes, on any x86-64, and four vehicles in AVX lanes (law_avx.cpp).
// Both do the same operations in the same order on each vehicle's numbers, and every sum
// over vehicles goes vehicle by vehicle, so they give the same numbers to the last bit
// (test: Controller.BothLaneWidthsGiveTheSameNumbers); AVX without FMA rounds as SSE2.
#include <cmath>
#include <cstddef>
#include <memory>
#include <optional>
#include <stdexcept>

#include "multilift/control/controller_config.hpp"
#include "multilift/control/geometric_controller.hpp"
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"
#include "multilift/reference/reference.hpp"

namespace multilift::detail {

class LawKernel {
 public:
  virtual ~LawKernel() = default;
  // GeometricController::solve at (t, x): f_i, M_i and u_i in `out`, and everything else
  // the law computes if `everything` (the rates of the estimates, integral_rates, then
  // too). `out` holds n vehicles.
  virtual void solve(double t, const State& x, ControlOutput& out, bool everything) = 0;
  virtual std::size_t lanes() const = 0;
  // Those of the force allocation (§19) with method qp; null without it.
  virtual const SolveTimes* allocation_times() const { return nullptr; }
  // The force allocation's memory (§19, "What the log shows") made what `flying`'s was
  // before its last solve (before_last: the next solve here at that solve's (t, x)
  // repeats it to the bit), or what it is now (the next solve here is the one `flying`
  // makes next at the same (t, x)). `flying` is a kernel of the same law (model and
  // configuration); nothing to do without an allocation.
  virtual void recall_allocation(const LawKernel& flying, bool before_last) {
    (void)flying, (void)before_last;
  }
  // (17.4) With integral terms: each estimate in x beyond its bound scaled back onto
  // it; true if one was (GeometricController::constrain).
  virtual bool bound_estimates(State& x) const = 0;
  // With integral terms: the rates of the estimates at the last solve, in the order of
  // controller_blocks() (Δ̄_y, Δ̄_R0 of a rigid body, each Δ̄_i), written from r on;
  // returns past the last. GeometricController::evaluate takes them from here, without
  // the copy into ControlOutput that a solve without `everything` leaves out.
  virtual double* integral_rates(double* r) const = 0;
};

// The 3-vector v at r; past it.
inline double* put_vec(double* r, const Vec3& v) {
  r[0] = v.x(), r[1] = v.y(), r[2] = v.z();
  return r + 3;
}

// (17.4) The 3-vector at z scaled back onto |z| = limit if beyond it; true if it was.
inline bool bound_estimate(double* z, double limit) {
  const double s = z[0] * z[0] + z[1] * z[1] + z[2] * z[2];
  if (!(s > limit * limit)) return false;
  const double scale = limit / std::sqrt(s);
  for (int k = 0; k < 3; ++k) z[k] *= scale;
  return true;
}

// `flying` as a kernel of the type of `self` (recall_allocation), or std::logic_error.
template <class K>
const K& same_kernel(const K& self, const LawKernel& flying) {
  const K* k = dynamic_cast<const K*>(&flying);
  if (k == nullptr || k == &self)
    throw std::logic_error("recall_allocation: not a twin kernel of the same law");
  return *k;
}

// recall_allocation of a kernel's allocation, a QP or a barrier (at most one is made),
// from those of `flying`'s, which must be made alike.
template <class Qp, class Barrier>
void recall_allocations(std::optional<Qp>& qp, std::optional<Barrier>& barrier,
                        const std::optional<Qp>& flying_qp,
                        const std::optional<Barrier>& flying_barrier, bool before_last) {
  if (qp.has_value() != flying_qp.has_value() || barrier.has_value() != flying_barrier.has_value())
    throw std::logic_error("recall_allocation: the two laws allocate differently");
  if (qp) qp->recall(*flying_qp, before_last);
  if (barrier) barrier->recall(*flying_barrier, before_last);
}

// The last solve of a force allocation (ForceAllocation or a Barrier, docs/model.md §19)
// into the log columns alloc_iterations, alloc_active and alloc_slack.
template <class Allocation>
void report_allocation(const Allocation& a, ControlOutput& out) {
  out.alloc_iterations = a.iterations();
  out.alloc_active = a.active_count();
  out.alloc_slack = a.slack();
}

// The kernels keep references to their arguments, which must outlive them.
std::unique_ptr<LawKernel> make_pair_kernel(const Model& model, const ControllerConfig& config,
                                            const Reference& reference);
// Null where this build has no AVX kernel (it needs GCC on x86-64) or the CPU no AVX.
std::unique_ptr<LawKernel> make_quad_kernel(const Model& model, const ControllerConfig& config,
                                            const Reference& reference);
// The full-pose law of a rigid-body load (rigid_body_law.cpp, docs/model.md §16). Throws
// SpecError unless the model's load is a rigid body with attachments that span a plane.
std::unique_ptr<LawKernel> make_rigid_body_kernel(const Model& model,
                                                  const ControllerConfig& config,
                                                  const Reference& reference);
// The law of config.formation: the rigid-body law, or for a point load the faster of the
// two lane widths for n vehicles on this CPU: four lanes from n = 3 where there is AVX,
// else pairs.
std::unique_ptr<LawKernel> make_law_kernel(const Model& model, const ControllerConfig& config,
                                           const Reference& reference);

}  // namespace multilift::detail
