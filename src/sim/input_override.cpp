#include "multilift/sim/input_override.hpp"

#include <stdexcept>
#include <string>

namespace multilift {

InputOverride::InputOverride(std::unique_ptr<InputSource> inner, std::size_t n)
    : inner_(std::move(inner)), f_(n, 0.0), M_(n, Vec3::Zero()) {}

void InputOverride::set(Mode mode, const std::vector<double>& f, const std::vector<Vec3>& M) {
  if (mode != Mode::none && (f.size() != f_.size() || M.size() != M_.size()))
    throw std::invalid_argument("inputs: expected one thrust and one moment per vehicle (" +
                                std::to_string(f_.size()) + "), got " + std::to_string(f.size()) +
                                " and " + std::to_string(M.size()));
  mode_ = mode;
  if (mode == Mode::none) return;
  f_ = f;
  M_ = M;
}

void InputOverride::keep(const Inputs* u) {
  keep_ = true;
  inner_kept_ = u != nullptr && mode_ == Mode::none;  // none: u is the inner's
  if (inner_kept_) inner_u_ = *u;
}

void InputOverride::take_settings(const InputOverride& other) {
  mode_ = other.mode_;
  keep_ = other.keep_;
  f_ = other.f_;
  M_ = other.M_;
}

bool InputOverride::start_step(double t, const State& x) {
  return mode_ != Mode::replace && inner_->start_step(t, x);
}

void InputOverride::evaluate(double t, const State& x, Inputs& u) {
  const std::size_t n = f_.size();
  if (mode_ == Mode::replace) {
    inner_kept_ = false;  // the inner source is not asked at this instant
    if (u.vehicles.size() != n) u.vehicles.resize(n);
    u.rates.clear();  // no law runs: its integral terms are held
    for (std::size_t i = 0; i < n; ++i) {
      VehicleInput& v = u.vehicles[i];
      v.thrust_is_vector = false;
      v.f = f_[i];
      v.M = M_[i];
    }
    return;
  }
  if (!keep_) {
    inner_->evaluate(t, x, u);
  } else {
    inner_kept_ = false;  // until made whole: the inner source may throw
    inner_->evaluate(t, x, inner_u_);
    inner_kept_ = true;
    u = inner_u_;
  }
  apply(x, u);
}

bool InputOverride::reapply(const State& x, Inputs& u) {
  if (mode_ == Mode::replace) {
    evaluate(0.0, x, u);  // the inputs given, whatever the instant
    return true;
  }
  if (!inner_kept_) return false;
  u = inner_u_;
  apply(x, u);
  return true;
}

void InputOverride::apply(const State& x, Inputs& u) const {
  const std::size_t n = f_.size();
  if (mode_ != Mode::add) return;
  for (std::size_t i = 0; i < n; ++i) {
    VehicleInput& v = u.vehicles[i];
    if (v.thrust_is_vector) {
      const double norm = v.u.norm();
      const Vec3 axis = norm > 0.0 ? Vec3(v.u / norm) : Vec3(-x.R(i).col(2));
      v.u += f_[i] * axis;
      v.f = v.u.norm();
    } else {
      v.f += f_[i];
    }
    v.M += M_[i];
  }
}

}  // namespace multilift
