#include "multilift/model/model.hpp"
#include "multilift/spec/format.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>

namespace multilift {
namespace {

void require_positive(double v, const std::string& what) {
  if (!(std::isfinite(v) && v > 0.0))
    throw std::invalid_argument(what + " must be positive and finite, got " + number_text(v));
}

}  // namespace

Model::Model(ModelParameters p) : p_(std::move(p)) {
  if (p_.vehicles.empty()) throw std::invalid_argument("a model needs at least one vehicle");
  require_positive(p_.m_y, "load mass m_y");
  if (!std::isfinite(p_.g)) throw std::invalid_argument("gravity g must be finite");
  total_mass_ = p_.m_y;
  vehicles_.reserve(p_.vehicles.size());
  for (std::size_t i = 0; i < p_.vehicles.size(); ++i) {
    const auto& v = p_.vehicles[i];
    const std::string who = "vehicle " + std::to_string(i + 1);
    require_positive(v.m, who + " mass");
    require_positive(v.l, who + " link length");
    if (!v.J.allFinite() || (v.J - v.J.transpose()).norm() > 1e-12 * v.J.norm())
      throw std::invalid_argument(who + " inertia must be symmetric");
    Eigen::LLT<Mat3> llt(v.J);
    if (llt.info() != Eigen::Success)
      throw std::invalid_argument(who + " inertia must be positive-definite");
    Vehicle vehicle{v.m, v.l, 1.0 / v.l, 1.0 / (v.m * v.l), v.J, llt.solve(Mat3::Identity()), {}};
    if (v.rotors) {
      try {
        vehicle.rotors.emplace(*v.rotors);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(who + " " + e.what());
      }
      any_rotors_ = true;
    }
    if (v.cable) {
      const double e = v.cable->restitution;
      if (!(e >= 0.0 && e <= 1.0))
        throw std::invalid_argument(who + " cable restitution must be in [0, 1], got " +
                                    number_text(e));
      vehicle.restitution = e;
    }
    vehicles_.push_back(std::move(vehicle));
    total_mass_ += v.m;
  }
  space_ = state_space(p_);
  for (const FactorBlock& b : space_->blocks()) {
    if (b.name == "rotors") {
      any_lagged_ = b.count > 0;
      for (std::size_t e = 0; e < b.count; ++e) {
        vehicles_[b.vehicles[e]].rotor_x = b.x + 4 * e;
        vehicles_[b.vehicles[e]].rotor_a = b.a + 4 * e;
      }
    } else if (b.name == "cables") {
      any_cables_ = b.count > 0;
      for (std::size_t e = 0; e < b.count; ++e) {
        vehicles_[b.vehicles[e]].cable_x = b.x + 7 * e;
        vehicles_[b.vehicles[e]].cable_a = b.a + 7 * e;
      }
    }
  }
}

std::shared_ptr<const StateSpace> state_space(const ModelParameters& p) {
  auto space = StateSpace::standard(p.vehicles.size());
  std::vector<std::size_t> lagged;
  for (std::size_t i = 0; i < p.vehicles.size(); ++i)
    if (p.vehicles[i].rotors && p.vehicles[i].rotors->time_constant > 0.0) lagged.push_back(i);
  if (!lagged.empty())
    space->add(
        {"rotors", euclidean_factor(4), lagged.size(), true, lagged, {{"rotor_thrust", 4, 1, 0}}});
  std::vector<std::size_t> cables;
  for (std::size_t i = 0; i < p.vehicles.size(); ++i)
    if (p.vehicles[i].cable) cables.push_back(i);
  // A slack cable's vehicle is free: its position and velocity relative to the load,
  // r = y - x_i and ṙ, in Cartesian coordinates (no chart singularity when it passes the
  // load). The slack flag rides along as a coordinate whose rate is zero, so that the
  // state (and a step restored after a failure) carries the mode of every link.
  if (!cables.empty())
    space->add({"cables",
                euclidean_factor(7),
                cables.size(),
                true,
                cables,
                {{"r", 3, 1, 0}, {"r_dot", 3, 1, 3}, {"slack", 1, 1, 6}}});
  return space;
}

}  // namespace multilift
