#pragma once
// Desired load trajectories y_d(t) with exact time derivatives up to order 6, the
// order the exact feedforward of the controllers needs (docs/model.md, "Feedforward").
#include <array>
#include <memory>
#include <vector>

#include "multilift/geometry/types.hpp"

namespace multilift {

class Reference;

// The desired attitude of a rigid-body load (docs/model.md §16, (16.8)): a base attitude
// R turned about the inertial e3 by the yaw ψ(t), R_0d(t) = Rz(ψ(t)) R, so that
// R_0d Ω_0d = ψ̇ e3 and R_0d Ω̇_0d = ψ̈ e3. ψ is 0 (reference.attitude type fixed), w t
// (type heading), or a spline through a yaw per waypoint (reference.waypoints.yaw).
class LoadAttitude {
 public:
  LoadAttitude() = default;
  // ψ(t) = yaw_rate t (0: a constant attitude R).
  explicit LoadAttitude(const Mat3& R, double yaw_rate = 0.0) : R_(R), rate_(yaw_rate) {}
  // ψ(t) = the first component of `yaw` (a spline through the waypoints' yaws).
  LoadAttitude(const Mat3& R, std::shared_ptr<const Reference> yaw)
      : R_(R), yaw_(std::move(yaw)) {}
  const Mat3& base() const { return R_; }
  // ψ linear in t, ψ = yaw_rate() t: the law turns R's columns about e3 directly.
  bool linear() const { return !yaw_; }
  double yaw_rate() const { return rate_; }
  // psi[k] = ψ^(k)(t), k = 0..order ≤ Reference::max_order.
  void yaw(double t, int order, double* psi) const;
  // R_0d(t).
  Mat3 at(double t) const;

 private:
  Mat3 R_ = Mat3::Identity();
  double rate_ = 0.0;
  std::shared_ptr<const Reference> yaw_;
};

class Reference {
 public:
  static constexpr int max_order = 6;
  virtual ~Reference() = default;
  // d[k] = y_d^(k)(t) for k = 0..order, order ≤ max_order.
  virtual void evaluate(double t, int order, Vec3* d) const = 0;
  Vec3 position(double t) const {
    Vec3 p;
    evaluate(t, 0, &p);
    return p;
  }
  // The load's desired attitude, read by the rigid-body controller (identity unless set).
  const LoadAttitude& attitude() const { return attitude_; }
  void set_attitude(LoadAttitude a) { attitude_ = std::move(a); }

 private:
  LoadAttitude attitude_;
};

// y_d(t) = point: hover.
class HoverReference final : public Reference {
 public:
  explicit HoverReference(const Vec3& point) : point_(point) {}
  void evaluate(double t, int order, Vec3* d) const override;

 private:
  Vec3 point_;
};

// a sin(ω t + φ) on one axis.
struct SinusoidTerm {
  double amplitude = 0.0;          // [m]
  double angular_frequency = 0.0;  // ω [rad/s]
  double phase = 0.0;              // φ [rad]
};

// y_d(t) = offset + velocity t + Σ_axis Σ_terms a sin(ω t + φ) e_axis.
class SinusoidReference final : public Reference {
 public:
  SinusoidReference(const Vec3& offset, const Vec3& velocity,
                    std::array<std::vector<SinusoidTerm>, 3> terms);
  void evaluate(double t, int order, Vec3* d) const override;

 private:
  Vec3 offset_, velocity_;
  std::array<std::vector<SinusoidTerm>, 3> terms_;
};

// The paper's Section IV trajectory, y_d(t) = 0.8 (sin 2t, 0.1 t, 0.5 cos t) [m].
std::unique_ptr<Reference> paper_reference();

}  // namespace multilift
