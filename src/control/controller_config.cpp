#include <Eigen/LU>
#include <cmath>
#include <sstream>

#include "multilift/control/controller_config.hpp"

namespace multilift {
namespace {

// Unit-length tolerance, as for the scenario's initial link directions.
constexpr double unit_tolerance = 1e-9;

std::string vehicle(std::size_t i) {
  return "vehicle " + std::to_string(i + 1);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(3);
  os << std::scientific << v;
  return os.str();
}

void require_unit(const Vec3& v, const std::string& what) {
  if (!v.allFinite() || std::abs(v.norm() - 1.0) > unit_tolerance)
    throw std::invalid_argument(what + " must be a unit vector (|v| - 1 = " + num(v.norm() - 1.0) +
                                ")");
}

}  // namespace

void validate(const ControllerConfig& c, std::size_t n) {
  const Gains& g = c.gains;
  const std::pair<const char*, double> gains[] = {
      {"k_y", g.k_y}, {"k_ydot", g.k_ydot},   {"k_q", g.k_q},        {"k_omega", g.k_omega},
      {"k_R", g.k_R}, {"k_Omega", g.k_Omega}, {"epsilon", g.epsilon}};
  for (const auto& [name, v] : gains)
    if (!(std::isfinite(v) && v > 0.0))
      throw std::invalid_argument(std::string("gain ") + name + " must be positive, got " + num(v));
  if (c.b1.size() != n)
    throw std::invalid_argument("b1 needs one direction per vehicle (" + std::to_string(n) +
                                "), got " + std::to_string(c.b1.size()));
  for (std::size_t i = 0; i < n; ++i) require_unit(c.b1[i], "b1 of " + vehicle(i));
  if (!c.inverted.empty() && c.inverted.size() != n)
    throw std::invalid_argument("inverted needs one flag per vehicle (" + std::to_string(n) +
                                "), got " + std::to_string(c.inverted.size()));
  if (!std::isfinite(c.b1_rate) || !std::isfinite(c.q_d_rate))
    throw std::invalid_argument("rotation rates must be finite");

  if (c.formation == Formation::relative) {
    if (c.r_d.size() != n)
      throw std::invalid_argument("the relative formation needs one r_d per vehicle (" +
                                  std::to_string(n) + "), got " + std::to_string(c.r_d.size()));
    Vec3 sum = Vec3::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      require_unit(c.r_d[i], "r_d of " + vehicle(i));
      // (11): a link normal to c3 cannot contribute to the resultant force.
      if (std::abs(c.r_d[i].dot(e3)) < 1e-6)
        throw std::invalid_argument("r_d of " + vehicle(i) + " violates (11): r_d·e3 = " +
                                    num(c.r_d[i].dot(e3)) + " (must not be 0)");
      sum += c.r_d[i];
    }
    if (std::abs(c.r_d[0].dot(e2)) > unit_tolerance)
      throw std::invalid_argument(
          "r_d of vehicle 1 violates (10): r_1d·e2 = " + num(c.r_d[0].dot(e2)) + " (must be 0)");
    if (sum.norm() < 1e-9 || (sum.normalized() - e3).norm() > unit_tolerance)
      throw std::invalid_argument(
          "the formation violates (10): Σ r_id must point along +e3, but "
          "Σ r_id = [" +
          num(sum.x()) + ", " + num(sum.y()) + ", " + num(sum.z()) + "]");
    if (n > 1) require_unit(c.s_d, "heading s_d");
  } else {
    if (n < 3)
      throw std::invalid_argument("the inertial formation needs at least 3 vehicles, got " +
                                  std::to_string(n));
    if (c.q_d.size() != n)
      throw std::invalid_argument("the inertial formation needs one q_d per vehicle (" +
                                  std::to_string(n) + "), got " + std::to_string(c.q_d.size()));
    Mat3 G = Mat3::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      require_unit(c.q_d[i], "q_d of " + vehicle(i));
      G += c.q_d[i] * c.q_d[i].transpose();
    }
    // At least three independent directions; turning all of them about e3 keeps that.
    if (G.determinant() < 1e-9)
      throw std::invalid_argument(
          "the inertial formation needs three linearly independent q_d "
          "(Section III-A); these span less than 3 dimensions");
  }
}

}  // namespace multilift
