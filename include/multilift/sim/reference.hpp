#pragma once
// Desired load trajectory y_d(t) with its time derivatives.
#include <memory>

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

}  // namespace multilift
