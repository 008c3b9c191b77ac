#include "multilift/model/dynamics.hpp"

#include <stdexcept>
#include <string>

#include "dynamics_out.hpp"
#include "inverse_times.hpp"

namespace multilift {
namespace {

[[noreturn]] void wrong_size(const char* what, std::size_t got, std::size_t n) {
  throw std::invalid_argument(std::string("forward_dynamics: ") + what + " is sized for " +
                              std::to_string(got) + " vehicles, the model has " +
                              std::to_string(n));
}

// A vehicle's kinematics reads the state at i with the model's lengths: a state of
// another size, or an i beyond the team, read past both (a crash, or zeros).
void check_vehicle(const char* f, const Model& model, const State& x, std::size_t i) {
  if (x.n() != model.n() || i >= model.n())
    throw std::invalid_argument(std::string(f) + ": vehicle " + std::to_string(i) +
                                " (from 0) of a state of " + std::to_string(x.n()) +
                                " vehicles, the model has " + std::to_string(model.n()));
}

void check_sizes(const Model& model, const State& x, const Inputs& u, const ExternalForces& F) {
  const std::size_t n = model.n();
  if (x.n() != n) wrong_size("the state", x.n(), n);
  if (u.vehicles.size() != n) wrong_size("the inputs", u.vehicles.size(), n);
  if (F.vehicles.size() != n) wrong_size("the external forces", F.vehicles.size(), n);
}

// (5)–(7), written once for both outputs: the accelerations with the tensions
// (forward_dynamics), or the vector field in the integrators' layout (vector_field). The
// force u_i of each vehicle (thrust plus external) is needed in both passes; it is kept
// in the slot of ω̇_i between them, to spare a scratch buffer.
template <class Out>
[[gnu::always_inline]] inline void dynamics(const Model& model, const State& x, const Inputs& u,
                                            const ExternalForces& F, Out& out) {
  const std::size_t n = model.n();
  const double g = model.g();
  Mat3 M_q = model.m_y() * Mat3::Identity();  // (5) M_q = m_y I + Σ m_i q_i q_iᵀ
  Vec3 rhs = F.load;
  // The state's parts are copied to locals: the compiler then need not reload them
  // after every store into the output, which it could not prove apart.
  const bool free_links = model.any_free_flight();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 q = x.q(i), w = x.omega(i);
    Vec3 u_i = thrust_vector(x, i, u.vehicles[i]) + F.vehicles[i];
    if (free_links && link_free(model, x, i)) {
      // A free link carries nothing to the load but its pull: -T q on the load, +T q on
      // the vehicle, q = r/|r| (docs/model.md §14).
      Vec3 q_r;
      bool acts;
      const double T = detail::free_link_pull(model, x, i, q_r, acts);
      if (acts) {
        rhs -= T * q_r;
        u_i += T * q_r;
      }
      out.omega_dot(i) = u_i;
      if constexpr (Out::with_tension) out.tension(i) = T;
      continue;
    }
    out.omega_dot(i) = u_i;
    const double m_i = model.m(i);
    M_q.noalias() += m_i * q * q.transpose();
    rhs += (-m_i * model.l(i) * w.squaredNorm() + q.dot(u_i)) * q;  // (5), (8)
  }
  const Vec3 a_rel = detail::inverse_times(M_q, rhs);  // ÿ - g e3 from (5)
  out.y_ddot() = a_rel + g * e3;
  out.y_dot(x);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 q = x.q(i), w = x.omega(i), Omega = x.Omega(i);
    out.Omega(i, Omega);
    const Vec3 u_i = out.omega_dot(i);
    const double m_i = model.m(i), l_i = model.l(i);
    const Vec3 JOmega = model.J(i) * Omega;
    out.Omega_dot(i).noalias() = model.J_inv(i) * (u.vehicles[i].M - Omega.cross(JOmega));  // (7)
    if (free_links && link_free(model, x, i)) {
      // The free vehicle, ẍ_i = g e3 + u_i/m_i (u_i with the pull), relative to the load:
      // r̈ = ÿ - ẍ_i. Its link direction is not integrated (ω̇ = 0 with ω = 0 held):
      // link_view() derives it.
      const Vec3 r_ddot = a_rel - u_i / m_i;
      out.omega_dot(i).setZero();
      out.free(i, free_r(model, x, i), free_r_dot(model, x, i), r_ddot);
      continue;
    }
    // (6); q̂ u⊥ = q × u since q × u∥ = 0
    out.omega_dot(i) = q.cross(model.inv_l(i) * a_rel - model.inv_ml(i) * u_i);
    if (free_links && model.free_flight(i)) out.free(i, Vec3::Zero(), Vec3::Zero(), Vec3::Zero());
    // Link tension from vehicle i's Newton equation projected on q_i (docs/model.md).
    if constexpr (Out::with_tension)
      out.tension(i) = m_i * q.dot(a_rel) + m_i * l_i * w.squaredNorm() - q.dot(u_i);
  }
}


}  // namespace

using detail::AccelerationsOut;
using detail::FieldOut;
using detail::FieldOutOf;

void forward_dynamics(const Model& model, const State& x, const Inputs& u, const ExternalForces& F,
                      Accelerations& a) {
  check_sizes(model, x, u, F);
  const std::size_t n = model.n();
  if (a.omega_dot.size() != n || a.Omega_dot.size() != n || a.tension.size() != n ||
      a.distance_ddot.size() != n)
    wrong_size("the accelerations", a.omega_dot.size(), n);
  AccelerationsOut out{a};
  if (model.rigid_body()) return detail::rigid_body_dynamics(model, x, u, F, out);
  dynamics(model, x, u, F, out);
}

void vector_field(const Model& model, const State& x, const Inputs& u, const ExternalForces& F,
                  double* f) {
  check_sizes(model, x, u, F);
  FieldOut out{model, nullptr, f};
  if (model.rigid_body()) return detail::rigid_body_dynamics(model, x, u, F, out);
  dynamics(model, x, u, F, out);
}

void vector_field(const Model& model, const State& x, const Inputs& u, const ExternalForces& F,
                  double* f, double* tension) {
  check_sizes(model, x, u, F);
  FieldOutOf<true> out{model, tension, f};
  if (model.rigid_body()) return detail::rigid_body_dynamics(model, x, u, F, out);
  dynamics(model, x, u, F, out);
}

Vec3 attachment_position(const Model& model, const State& x, std::size_t i) {
  check_vehicle("attachment_position", model, x, i);
  if (!model.rigid_body()) return x.y();
  return x.y() + x.R0() * model.rho(i);  // p_i = x_0 + R_0 ρ_i (§15)
}

Vec3 attachment_velocity(const Model& model, const State& x, std::size_t i) {
  check_vehicle("attachment_velocity", model, x, i);
  if (!model.rigid_body()) return x.y_dot();
  return x.y_dot() + x.R0() * x.Omega0().cross(model.rho(i));  // ṗ_i = ẋ_0 + R_0 Ω̂_0 ρ_i
}

Vec3 vehicle_position(const Model& model, const State& x, std::size_t i) {
  check_vehicle("vehicle_position", model, x, i);
  if (model.rigid_body()) {
    const Vec3 p = attachment_position(model, x, i);
    return link_free(model, x, i) ? Vec3(p - free_r(model, x, i)) : Vec3(p - model.l(i) * x.q(i));
  }
  if (link_free(model, x, i)) return x.y() - free_r(model, x, i);
  return x.y() - model.l(i) * x.q(i);
}

Vec3 vehicle_velocity(const Model& model, const State& x, std::size_t i) {
  check_vehicle("vehicle_velocity", model, x, i);
  if (model.rigid_body()) {
    const Vec3 v = attachment_velocity(model, x, i);
    return link_free(model, x, i) ? Vec3(v - free_r_dot(model, x, i))
                                  : Vec3(v - model.l(i) * x.omega(i).cross(x.q(i)));
  }
  if (link_free(model, x, i)) return x.y_dot() - free_r_dot(model, x, i);
  return x.y_dot() - model.l(i) * x.omega(i).cross(x.q(i));  // ẋ_i = ẏ - l_i q̇_i, (1)
}

const State& link_view(const Model& model, const State& x, State& view) {
  if (!model.any_free_flight()) return x;
  bool any = false;
  for (std::size_t i = 0; i < model.n() && !any; ++i) any = link_free(model, x, i);
  if (!any) return x;
  view = x;
  for (std::size_t i = 0; i < model.n(); ++i) {
    if (!link_free(model, x, i)) continue;
    const Vec3 r = free_r(model, x, i), r_dot = free_r_dot(model, x, i);
    const double d = r.norm();
    if (!(d > 1e-12 * model.l(i))) {
      view.omega(i).setZero();  // at the load: the last direction, held
      continue;
    }
    const Vec3 q = r / d;
    view.q(i) = q;
    view.omega(i) = q.cross(r_dot) / d;  // q̇ = ω × q for the part of ṙ across q
  }
  return view;
}

}  // namespace multilift
