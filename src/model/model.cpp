#include "multilift/model/model.hpp"
#include "multilift/spec/format.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>

namespace multilift {
namespace {

// r_i and ṙ_i of a link whose vehicle can fly free.
constexpr std::size_t free_link_coordinates = 6;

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
  if (p_.rigid_body) {
    const Mat3& J_0 = p_.J_0;
    if (!J_0.allFinite() || (J_0 - J_0.transpose()).norm() > 1e-12 * J_0.norm())
      throw std::invalid_argument("load inertia J_0 must be symmetric");
    Eigen::LLT<Mat3> llt(J_0);
    if (llt.info() != Eigen::Success)
      throw std::invalid_argument("load inertia J_0 must be positive-definite");
    J_0_inv_ = llt.solve(Mat3::Identity());
  }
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
    if (!v.rho.allFinite())
      throw std::invalid_argument(who + " attachment must be finite");
    if (!p_.rigid_body && !v.rho.isZero(0.0))
      throw std::invalid_argument(who + " attachment must be 0 on a point load");
    Vehicle vehicle{v.m, v.l, 1.0 / v.l, 1.0 / (v.m * v.l), v.J, llt.solve(Mat3::Identity()),
                    v.rho, {}, npos, npos, {}};
    if (v.rotors) {
      try {
        vehicle.rotors.emplace(*v.rotors);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(who + " " + e.what());
      }
      any_rotors_ = true;
    }
    try {
      vehicle.link = link_kind(v.link.type).make(v.link, v.l);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(who + " " + e.what());
    }
    any_pulls_ = any_pulls_ || vehicle.link->pulls();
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
    } else if (b.name == "links") {
      any_free_flight_ = b.count > 0;
      for (std::size_t e = 0; e < b.count; ++e) {
        Vehicle& v = vehicles_[b.vehicles[e]];
        v.link_x = b.x + free_link_coordinates * e;
        v.link_a = b.a + free_link_coordinates * e;
        v.link_m = b.m + e;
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
  std::vector<std::size_t> free;
  for (std::size_t i = 0; i < p.vehicles.size(); ++i)
    if (link_kind(p.vehicles[i].link.type).free_flight) free.push_back(i);
  // A free vehicle (a slack cable's, an elastic cable's): its position and velocity
  // relative to the load, r = y - x_i and ṙ, in Cartesian coordinates (no chart
  // singularity when it passes the load). The link's mode ("slack": 0 held at l_i, 1
  // slack, 2 pulling) is a mode of the state, copied and restored with it.
  if (!free.empty())
    space->add({"links",
                euclidean_factor(free_link_coordinates),
                free.size(),
                true,
                free,
                {{"r", 3, 1, 0}, {"r_dot", 3, 1, 3}},
                0,
                0,
                {"slack"}});
  // A rigid-body load: R_0 and Ω_0 (docs/model.md §15), after every block of the paper's
  // space, so that the point load's layout is the same with or without this kind.
  if (p.rigid_body)
    space->add({"payload", rigid_body_factor(), 1, false, {}, {{"R0", 3, 3, 0}, {"Omega0", 3, 1, 9}}});
  for (FactorBlock b : p.controller_blocks) {
    b.controller = true;
    space->add(std::move(b));
  }
  return space;
}

}  // namespace multilift
