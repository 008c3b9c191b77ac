#include "multilift/model/dynamics.hpp"

#include <stdexcept>
#include <string>

namespace multilift {

namespace {

// A state of another team or kind of load was read with the model's masses (energy(Model
// of 4, State of 1) gave 4.905 J).
void check_state(const char* f, const Model& model, const State& x) {
  if (x.n() != model.n() || x.space().coordinates() != model.space().coordinates())
    throw std::invalid_argument(std::string(f) + ": the state has " + std::to_string(x.n()) +
                                " vehicles and " + std::to_string(x.space().coordinates()) +
                                " coordinates, the model's " + std::to_string(model.n()) + " and " +
                                std::to_string(model.space().coordinates()));
}

}  // namespace

Energy energy(const Model& model, const State& x) {
  check_state("energy", model, x);
  const double g = model.g();
  Energy E;
  E.kinetic = 0.5 * model.m_y() * x.y_dot().squaredNorm();  // (3)
  E.potential = -model.m_y() * g * e3.dot(x.y());           // (4)
  if (model.rigid_body()) E.kinetic += 0.5 * x.Omega0().dot(model.J_0() * x.Omega0());  // (15.1)
  for (std::size_t i = 0; i < model.n(); ++i) {
    const double m_i = model.m(i);
    const auto Omega = x.Omega(i);
    E.kinetic += 0.5 * m_i * vehicle_velocity(model, x, i).squaredNorm() +
                 0.5 * Omega.dot(model.J(i) * Omega);                // (3)
    E.potential -= m_i * g * e3.dot(vehicle_position(model, x, i));  // (4)
    // The energy an elastic link stores (docs/model.md §14); inextensible links store none.
    if (model.any_pulls() && model.link(i).pulls())
      E.potential += model.link(i).potential(link_distance(model, x, i));
  }
  return E;
}

Vec3 centre_of_mass(const Model& model, const State& x) {
  Vec3 s = model.m_y() * x.y();
  for (std::size_t i = 0; i < model.n(); ++i) s += model.m(i) * vehicle_position(model, x, i);
  return s / model.total_mass();
}

Vec3 centre_of_mass_velocity(const Model& model, const State& x) {
  Vec3 s = model.m_y() * x.y_dot();
  for (std::size_t i = 0; i < model.n(); ++i) s += model.m(i) * vehicle_velocity(model, x, i);
  return s / model.total_mass();
}

double internal_kinetic_energy(const Model& model, const State& x) {
  check_state("internal_kinetic_energy", model, x);
  // König: T = ½ M |v_cm|² + T_internal; the difference is formed term by term to
  // avoid subtracting two large numbers when the whole system moves fast.
  const Vec3 v_cm = centre_of_mass_velocity(model, x);
  double T = 0.5 * model.m_y() * (x.y_dot() - v_cm).squaredNorm();
  if (model.rigid_body()) T += 0.5 * x.Omega0().dot(model.J_0() * x.Omega0());
  for (std::size_t i = 0; i < model.n(); ++i) {
    const auto Omega = x.Omega(i);
    T += 0.5 * model.m(i) * (vehicle_velocity(model, x, i) - v_cm).squaredNorm() +
         0.5 * Omega.dot(model.J(i) * Omega);
  }
  return T;
}

double input_power(const Model& model, const State& x, const Inputs& u, const ExternalForces& F) {
  double P = F.load.dot(x.y_dot());
  if (model.rigid_body()) P += F.load_moment.dot(x.Omega0());  // both in the body frame
  for (std::size_t i = 0; i < model.n(); ++i) {
    const VehicleInput& ui = u.vehicles[i];
    P += (thrust_vector(x, i, ui) + F.vehicles[i]).dot(vehicle_velocity(model, x, i)) +
         ui.M.dot(x.Omega(i));  // Ė = Σ u_i·ẋ_i + M_i·Ω_i
  }
  return P;
}

Vec3 angular_momentum_about_com(const Model& model, const State& x) {
  const Vec3 r_cm = centre_of_mass(model, x), v_cm = centre_of_mass_velocity(model, x);
  Vec3 H = model.m_y() * (x.y() - r_cm).cross(x.y_dot() - v_cm);
  if (model.rigid_body()) H += x.R0() * (model.J_0() * x.Omega0());  // the load's spin
  for (std::size_t i = 0; i < model.n(); ++i) {
    H += model.m(i) *
             (vehicle_position(model, x, i) - r_cm).cross(vehicle_velocity(model, x, i) - v_cm) +
         x.R(i) * (model.J(i) * x.Omega(i));
  }
  return H;
}

}  // namespace multilift
