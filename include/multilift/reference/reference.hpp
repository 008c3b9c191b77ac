#pragma once
// Desired load trajectories y_d(t) with exact time derivatives up to order 6, the
// order the exact feedforward of the controllers needs (docs/model.md, "Feedforward").
#include <array>
#include <memory>
#include <vector>

#include "multilift/geometry/types.hpp"

namespace multilift {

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
