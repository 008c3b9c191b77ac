#include "multilift/control/controller_config.hpp"
#include "multilift/reference/trajectories.hpp"
#include "multilift/spec/format.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

namespace multilift {
namespace {

// Unit-length tolerance, as for the scenario's initial link directions.
constexpr double unit_tolerance = 1e-9;
// (11): |r_id·e3| below this counts as 0; (10): |r_1d·e2| and |Σr_id/|Σr_id| - e3|.
constexpr double normal_tolerance = 1e-6;
constexpr double plane_tolerance = 1e-9;

std::string entry(const char* list, std::size_t i) {
  return std::string(list) + "." + std::to_string(i + 1);
}

const auto num = number_text;
const auto sci = sci_text;
const auto vec_text = vector_text;

void require_unit(const Vec3& v, const std::string& key, const char* symbol) {
  const double deviation = v.norm() - 1.0;
  if (!v.allFinite() || !(std::abs(deviation) <= unit_tolerance))
    throw SpecError(key, "must be a unit vector (within 1e-9), but |" + std::string(symbol) +
                             "| - 1 = " + sci(deviation) + " for " + vec_text(v));
}

void require_count(std::size_t got, std::size_t n, const char* key) {
  if (got != n)
    throw SpecError(
        key, "needs one entry per vehicle: there " +
                 std::string(n == 1 ? "is 1 vehicle" : "are " + std::to_string(n) + " vehicles") +
                 ", found a list of " + std::to_string(got) + (got == 1 ? " entry" : " entries"));
}

bool rho_span_ok(const Vec3& lambda) {
  return std::isfinite(lambda(2)) && lambda(2) > 0.0 && lambda(1) > 1e-6 * lambda(2);
}

}  // namespace

void Gains::describe(Archive& a) {
  a.number({.key = "k_y", .doc = "gain on the load position error e_y, (16)"}, k_y, rule::gain());
  a.number({.key = "k_ydot", .doc = "gain on the load velocity error, (16)"}, k_ydot, rule::gain());
  describe_links(a);
}

void Gains::describe_links(Archive& a) {
  // A reader marks k_R and k_Omega as not given, to tell them from `attitude` below.
  a.defaults([&] { k_R = k_Omega = std::numeric_limits<double>::quiet_NaN(); });
  const std::pair<Field, double*> fields[] = {
      {{.key = "k_q", .doc = "gain on the link direction error e_q, (24)"}, &k_q},
      {{.key = "k_omega", .doc = "gain on the link angular velocity error e_omega, (24)"},
       &k_omega},
      {{.key = "k_R",
        .doc = "gain on the attitude error e_R, divided by epsilon^2 in (30); or attitude"},
       &k_R},
      {{.key = "k_Omega",
        .doc = "gain on the body rate error e_Omega, divided by epsilon in (30); or attitude"},
       &k_Omega},
      {{.key = "epsilon",
        .doc = "epsilon of the singular perturbation (Proposition 2): the attitude loop is 1/"
               "epsilon times faster"},
       &epsilon}};
  for (const auto& [field, value] : fields)
    // Sized gains are written as their sizing alone.
    if (!(has_attitude && (value == &k_R || value == &k_Omega)))
      a.number(field, *value, value == &epsilon ? rule::epsilon() : rule::gain());
  a.optional_section({.key = "attitude",
                      .doc = "k_R and k_Omega of each vehicle from its own inertia: "
                             "{natural_frequency, damping} of its attitude loop about its "
                             "least-controlled axis (docs/model.md, \"Attitude gains sized to "
                             "the vehicle\"); instead of k_R and k_Omega",
                      .default_doc = "none: k_R and k_Omega"},
                     has_attitude, [&](Archive& s) { attitude.describe(s); });
  a.check([&] {
    const bool R = !std::isnan(k_R), Omega = !std::isnan(k_Omega);
    if (has_attitude && (R || Omega))
      throw SpecError(R ? "k_R" : "k_Omega",
                      "cannot be given with attitude, which sets k_R and k_Omega from each "
                      "vehicle's inertia: give either k_R and k_Omega, or attitude");
    if (!R) k_R = Gains{}.k_R;
    if (!Omega) k_Omega = Gains{}.k_Omega;
  });
}

void AttitudeSizing::describe(Archive& a) {
  std::string omega = automatic                 ? "auto"
                      : natural_frequency > 0.0 ? shortest(natural_frequency)
                                                : "";
  a.text({.key = "natural_frequency",
          .doc = "omega_n of the linearised attitude loop about the axis of the largest "
                 "inertia; auto: sqrt(2 M_h / J_max), where a 30 deg attitude error at rest "
                 "asks for the largest moment M_h the vehicle's rotors make about its hover "
                 "thrust (m_i + m_load/n) g with no rotor at a limit; above 2 damping / "
                 "time_constant of the vehicle's rotors, where their lag makes the loop "
                 "unstable, validate and run warn",
          .unit = "rad/s",
          .required = true},
         omega,
         {.any = true,
          .check =
              [&](std::string& t) {
                if (t == "auto") {
                  automatic = true;
                  return;
                }
                double v = 0.0;
                const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
                if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v) ||
                    !(v > 0.0))
                  throw SpecError::found("", "expected a number > 0 (in rad/s) or auto");
                automatic = false;
                natural_frequency = v;
              },
          .number_or = "auto"});
  a.number({.key = "damping",
            .doc = "zeta of the linearised attitude loop about the axis of the largest inertia "
                   "(the other axes are faster and more damped)",
            .required = true},
           damping, Bound::positive);
}

void VehicleGains::describe(Archive& a) {
  // A writer gives what is set; a reader, the key list and the schema every key.
  const bool all = !any();
  if (all || (!has_attitude && k_R > 0.0))
    a.number({.key = "k_R",
              .doc = "this vehicle's gain on e_R, divided by epsilon^2 in (30)",
              .default_doc = "controller.gains"},
             k_R, rule::gain());
  if (all || (!has_attitude && k_Omega > 0.0))
    a.number({.key = "k_Omega",
              .doc = "this vehicle's gain on e_Omega, divided by epsilon in (30)",
              .default_doc = "controller.gains"},
             k_Omega, rule::gain());
  a.optional_section({.key = "attitude",
                      .doc = "this vehicle's k_R and k_Omega from its inertia, as "
                             "controller.gains.attitude: {natural_frequency, damping}",
                      .default_doc = "controller.gains"},
                     has_attitude, [&](Archive& s) { attitude.describe(s); });
  a.check([&] {
    if (has_attitude && (k_R > 0.0 || k_Omega > 0.0))
      throw SpecError(k_R > 0.0 ? "k_R" : "k_Omega",
                      "cannot be given with attitude, which sets k_R and k_Omega from the "
                      "vehicle's inertia: give either k_R and k_Omega, or attitude");
    if (!any())
      throw SpecError("", "expected k_R, k_Omega or attitude (absent: the vehicle takes "
                          "controller.gains)");
  });
}

void LoadPoseGains::describe(Archive& a) {
  const std::pair<Field, double*> fields[] = {
      {{.key = "k_x", .doc = "gain on the load position error e_x, per unit load mass, (16.2)"},
       &k_x},
      {{.key = "k_v", .doc = "gain on the load velocity error e_v, per unit load mass, (16.2)"},
       &k_v},
      {{.key = "k_R0",
        .doc = "gain on the load attitude error e_R0, a moment, (16.3); with the default, "
               "sqrt(k_R0/J_0) is about 3 rad/s for J_0 = 0.02 kg m^2",
        .unit = "N m"},
       &k_R0},
      {{.key = "k_Omega0",
        .doc = "gain on the load body rate error e_Omega0, (16.3)",
        .unit = "N m s"},
       &k_Omega0}};
  for (const auto& [field, value] : fields) a.number(field, *value, rule::gain());
}

void IntegralGains::describe(Archive& a, bool rigid_body) {
  std::vector<std::pair<Field, double*>> fields = {
      {{.key = "h_y",
        .doc = "rate of the load force estimate Dhat_y per unit of e_ydot + c_y e_y, (17.1)",
        .unit = "N/m"},
       &h_y},
      {{.key = "c_y", .doc = "weight of e_y against e_ydot in (17.1)", .unit = "1/s"}, &c_y}};
  if (rigid_body) {
    fields.push_back({{.key = "h_R0",
                       .doc = "rate of the load moment estimate Dhat_R0 per unit of e_Omega0 + "
                              "c_R0 e_R0, (17.2)",
                       .unit = "N m/rad"},
                      &h_R0});
    fields.push_back(
        {{.key = "c_R0", .doc = "weight of e_R0 against e_Omega0 in (17.2)", .unit = "1/s"}, &c_R0});
  }
  fields.push_back({{.key = "h_q",
                     .doc = "rate of each link's estimate Dhat_i (the force on vehicle i across "
                            "its link) per unit of q_i x (e_omega_i + c_q e_q_i), (17.3)",
                     .unit = "N s/rad"},
                    &h_q});
  fields.push_back(
      {{.key = "c_q", .doc = "weight of e_q_i against e_omega_i in (17.3)", .unit = "1/s"}, &c_q});
  for (const auto& [field, value] : fields) a.number(field, *value, Bound::positive);
  a.number({.key = "limit",
            .doc = "the largest |Dhat_y| and |Dhat_i|: an estimate stops growing there "
                   "(anti-windup, (17.4)); 0: the total weight m_T g",
            .unit = "N"},
           limit, Bound::non_negative);
  if (rigid_body)
    a.number({.key = "limit_R0",
              .doc = "the largest |Dhat_R0| (17.4); 0: the total weight at the farthest "
                     "attachment point, m_T g max |rho_i|",
              .unit = "N m"},
             limit_R0, Bound::non_negative);
}

void AllocationConfig::describe(Archive& a) {
  a.enumeration({.key = "method",
                 .doc = "pseudo-inverse: the law's own link forces, the minimum-norm "
                        "distribution of F_d and M_d (16.4) of a rigid body, the formation's "
                        "(19) or (21) of a point load; qp: the link forces of least norm (rigid body) "
                        "or nearest the formation's (point load) with each link taut, bounded, "
                        "in a cone and within its vehicle's rotor thrust, a quadratic program "
                        "solved at every update (docs/model.md §19)"},
                method,
                {{"pseudo-inverse", AllocationMethod::pseudo_inverse},
                 {"qp", AllocationMethod::qp}},
                "allocation method");
  a.section({.key = "tension", .doc = "the bounds on each link force (qp)"}, [&](Archive& s) {
    s.number({.key = "min",
              .doc = "T_min: the least upward component of each desired link force (19.2), "
                     "so that no cable is asked for less tension (the actual tension can dip "
                     "below it in transients, docs/model.md §19); 0 lets a link be asked for "
                     "no force, where q_id is undefined",
              .unit = "N"},
             tension_min, Bound::non_negative);
    s.number({.key = "max",
              .doc = "T_max: the largest tension |mu_i|, kept by the upward component at most "
                     "T_max cos(max_angle) with the cone (19.3); needs max_angle; 0: none",
              .unit = "N"},
             tension_max, Bound::non_negative);
  });
  a.number({.key = "max_angle",
            .doc = "the half-angle of the cone about the vertical each link force stays in, as "
                   "an inscribed pyramid of 8 faces (19.5); below 90; 0: none",
            .unit = "deg"},
           max_angle, Bound::non_negative);
  a.number({.key = "separation",
            .doc = "r: the least distance between any two vehicles' desired positions, kept "
                   "by a plane between each pair (19.21), (19.22); needs max_angle; at most 32 "
                   "vehicles; 0: none",
            .unit = "m"},
           separation, Bound::non_negative);
  a.number({.key = "smoothing",
            .doc = "weight s of |mu - mu_prev|^2 against |mu|^2 (rigid body) or |mu - "
                   "mu_ref|^2 (point load) in the objective, mu_prev the last evaluation's "
                   "solution (19.1), (19.16); 0: none"},
           smoothing, Bound::non_negative);
  a.boolean({.key = "warm_start",
             .doc = "start each solve from the last one's active set (the same solution in "
                    "fewer steps); with a barrier, only the QP it starts from where its "
                    "Newton's method cannot start from its last solution"},
            warm_start);
  a.number({.key = "barrier",
            .doc = "tau: the weight of the logarithmic barrier -tau sum log(c_j mu - b_j) "
                   "that replaces the inequalities (docs/model.md (19.10)): the link forces "
                   "are then a smooth function of the state, strictly inside every bound "
                   "and within O(tau) of the QP's, so the feedforward has no step where a "
                   "bound starts or stops binding; 0: none (the QP)",
            .unit = "N^2"},
           barrier, Bound::non_negative);
  a.check([&] {
    if (!qp()) {
      const std::pair<const char*, double> keys[] = {{"tension.min", tension_min},
                                                     {"tension.max", tension_max},
                                                     {"max_angle", max_angle},
                                                     {"separation", separation},
                                                     {"smoothing", smoothing},
                                                     {"barrier", barrier}};
      for (const auto& [key, v] : keys)
        if (v != 0.0)
          throw SpecError(key, "applies to method: qp only (pseudo-inverse is the law's own "
                               "unconstrained distribution, (16.4), (19) or (21))");
      if (!warm_start)  // its default, true, is not told from a given true
        throw SpecError("warm_start", "applies to method: qp only (pseudo-inverse solves no QP)");
      return;
    }
    if (!(max_angle < 90.0))
      throw SpecError("max_angle", "must be below 90 deg (the cone about the vertical), found " +
                                       num(max_angle));
    if (tension_max > 0.0 && max_angle == 0.0)
      throw SpecError("tension.max",
                      "needs max_angle: |mu_i| <= T_max is kept as an upward component at most "
                      "T_max cos(max_angle) inside the cone (docs/model.md (19.3))");
    if (separation > 0.0 && max_angle == 0.0)
      throw SpecError("separation",
                      "needs max_angle: a plane's row bounds |mu_i| by the cone, |mu_i| <= "
                      "(-e3.mu_i)/cos(max_angle) (docs/model.md (19.21))");
    if (tension_max > 0.0) {
      const double ceiling = tension_max * std::cos(max_angle * std::numbers::pi / 180.0);
      if (!(tension_min < ceiling))
        throw SpecError("tension.min",
                        "must be below T_max cos(max_angle) = " + num(ceiling) +
                            " N, the largest upward component a link may take, found " +
                            num(tension_min) + " N");
    }
  });
}

namespace {
void integral_blocks(const ControllerConfig& c, std::size_t n, std::vector<FactorBlock>& blocks) {
  if (c.formation == Formation::rigid_body)
    blocks.push_back({.name = "integral",
                      .factor = euclidean_factor(6),
                      .vehicles = {},
                      .parts = {{"Dhat_y", 3, 1, 0}, {"Dhat_R0", 3, 1, 3}},
                      .modes = {}});
  else
    blocks.push_back({.name = "integral",
                      .factor = euclidean_factor(3),
                      .vehicles = {},
                      .parts = {{"Dhat_y", 3, 1, 0}},
                      .modes = {}});
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  blocks.push_back({.name = "integral_links",
                    .factor = euclidean_factor(3),
                    .count = n,
                    .per_vehicle = true,
                    .vehicles = all,
                    .parts = {{"Dhat", 3, 1, 0}},
                    .modes = {}});
}
}  // namespace

void ObserverGains::describe(Archive& a) {
  a.number({.key = "bandwidth",
            .doc = "the rate of the estimate's first-order response to a change of the force "
                   "(18.3), 1/its time constant; well below the hold's rate (docs/model.md §18)",
            .unit = "rad/s",
            .required = true},
           bandwidth, Bound::positive);
}

std::vector<FactorBlock> controller_blocks(const ControllerConfig& c, std::size_t n) {
  std::vector<FactorBlock> blocks;
  if (c.has_integral) integral_blocks(c, n, blocks);
  if (c.has_observer)
    blocks.push_back({.name = "observer",
                      .factor = euclidean_factor(3),
                      .vehicles = {},
                      .parts = {{"p_hat", 3, 1, 0}},
                      .modes = {}});
  for (FactorBlock& b : blocks) b.controller = true;
  return blocks;
}

namespace {

// k_R and k_Ω for ω_n and ζ about J_max (docs/model.md, "Attitude gains sized to the
// vehicle"): (30) at small angles with the feedforward exact is J ë = -(k_R/ε²) e -
// (k_Ω/ε) ė, so k_R/ε² = ω_n² J_max and k_Ω/ε = 2 ζ ω_n J_max about that axis; g.J_max
// is set.
void size_gains(const AttitudeSizing& s, double epsilon, const VehicleAuthority& can,
                const std::string& key, std::size_t vehicle, AttitudeGains& g) {
  g.sized = true;
  g.automatic = s.automatic;
  g.damping = s.damping;
  if (s.automatic) {
    const std::string who = "vehicle " + std::to_string(vehicle + 1);
    if (!can.rotors)
      throw SpecError(key + ".natural_frequency",
                      "auto sizes the attitude loop from the moment the rotors make, but " + who +
                          " has no rotors (vehicles." + std::to_string(vehicle + 1) +
                          ".rotors); give natural_frequency in rad/s, or k_R and k_Omega");
    if (!(can.moment > 0.0))
      throw SpecError(key + ".natural_frequency",
                      "auto sizes the attitude loop from the moment the rotors make at the "
                      "thrusts from a 30 deg error to hover, f_h cos 30 deg to f_h = (m_i + "
                      "m_load/n) g = " +
                          num(can.hover_thrust) + " N, but " + who +
                          "'s rotors cannot make all of them within their limits; give "
                          "natural_frequency in rad/s");
    g.hover_thrust = can.hover_thrust;
    g.largest_moment = can.moment;
    // (30) at rest: |M| = (k_R/ε²) |e_R|, |e_R| = sin 30° for a 30° error about any axis.
    g.natural_frequency = std::sqrt(can.moment / std::sin(std::numbers::pi / 6.0) / g.J_max);
  } else {
    g.natural_frequency = s.natural_frequency;
  }
  const double w = g.natural_frequency;
  g.k_R = epsilon * epsilon * w * w * g.J_max;
  g.k_Omega = 2.0 * s.damping * epsilon * w * g.J_max;
  // Each factor is positive, but their product can underflow to 0 (or overflow).
  if (!(g.k_R > 0.0 && std::isfinite(g.k_R) && g.k_Omega > 0.0 && std::isfinite(g.k_Omega)))
    throw SpecError(key + (s.automatic ? ".damping" : ".natural_frequency"),
                    "gives vehicle " + std::to_string(vehicle + 1) + " k_R = " + num(g.k_R) +
                        " and k_Omega = " + num(g.k_Omega) + " (omega_n = " + num(w) +
                        " rad/s, damping " + num(s.damping) + ", J_max = " + num(g.J_max) +
                        " kg m^2, epsilon = " + num(epsilon) +
                        "): both must be positive and finite");
}

}  // namespace

VehicleAuthority authority(const RotorParameters* rotors, double m_i, double m_load,
                           std::size_t n, double g) {
  if (!rotors) return {};
  const double f_h = (m_i + m_load / static_cast<double>(n)) * g;
  // (29) at a 30° error commands f = u·R e3 = f_h cos 30°, not f_h: the moment must be
  // made about that thrust too. largest_moment_at is concave in f (the lesser of two
  // linear margins), so its least over [f_h cos 30°, f_h], the thrusts between the 30°
  // error and hover, is at an end (before, at f_h alone, the 30° step left the rotors at
  // thrust_min and the mixer raised the thrust to make the moment).
  const Rotors r(*rotors);
  return {true, f_h,
          std::min(r.largest_moment_at(f_h),
                   r.largest_moment_at(f_h * std::cos(std::numbers::pi / 6.0)))};
}

std::vector<AttitudeGains> attitude_gains(const ControllerConfig& c, const std::vector<Mat3>& J,
                                          const std::vector<VehicleAuthority>& authority) {
  const Gains& k = c.gains;
  std::vector<AttitudeGains> out(J.size());
  for (std::size_t i = 0; i < J.size(); ++i) {
    const VehicleAuthority M_max = i < authority.size() ? authority[i] : VehicleAuthority{};
    AttitudeGains& g = out[i];
    const double J_max =
        Eigen::SelfAdjointEigenSolver<Mat3>(J[i], Eigen::EigenvaluesOnly).eigenvalues()(2);
    g.J_max = J_max;
    const VehicleGains* own =
        i < c.vehicle_gains.size() && c.vehicle_gains[i].any() ? &c.vehicle_gains[i] : nullptr;
    const std::string vehicle_key = "vehicles." + std::to_string(i + 1) + ".gains";
    if (own && own->has_attitude) {
      size_gains(own->attitude, k.epsilon, M_max, vehicle_key + ".attitude", i, g);
      g.source = vehicle_key + ".attitude";
      continue;
    }
    if (own && own->k_R > 0.0 && own->k_Omega > 0.0) {
      g = AttitudeGains{own->k_R, own->k_Omega, vehicle_key};
      g.J_max = J_max;
      continue;
    }
    std::string base = "controller.gains";
    if (k.has_attitude) {
      size_gains(k.attitude, k.epsilon, M_max, "controller.gains.attitude", i, g);
      base = "controller.gains.attitude";
    } else {
      g.k_R = k.k_R;
      g.k_Omega = k.k_Omega;
    }
    g.source = base;
    if (!own) continue;
    // The vehicle's k_R, k_Omega in place of those the controller gives it.
    if (own->k_R > 0.0) g.k_R = own->k_R;
    if (own->k_Omega > 0.0) g.k_Omega = own->k_Omega;
    g.source = vehicle_key + (own->k_R > 0.0 ? ".k_R, " : ".k_Omega, ") + base;
    if (g.sized) {
      // The loop the gains now make about J_max, no longer the one sized: the rotors'
      // lag is checked against it, and summary.json records it.
      g.natural_frequency = std::sqrt(g.k_R / (k.epsilon * k.epsilon * g.J_max));
      g.damping = g.k_Omega / (2.0 * k.epsilon * g.natural_frequency * g.J_max);
    }
  }
  return out;
}

void check_attachments(const std::vector<Vec3>& rho) {
  const std::size_t n = rho.size();
  if (n == 0) return;
  // The scatter of the points about their centroid: its second eigenvalue is zero exactly
  // when they lie on one line (or coincide), where P (16.4) has rank 5 or less. Below
  // 1e-6 of the first (a width 1e-3 of the length) the moment about that line needs
  // forces 1e3 times the load's weight: refused as well.
  Vec3 c = Vec3::Zero();
  for (const Vec3& r : rho) c += r;
  c /= static_cast<double>(n);
  Mat3 S = Mat3::Zero();
  for (const Vec3& r : rho) S += (r - c) * (r - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(S);
  const Vec3 lambda = eig.eigenvalues();  // increasing
  if (rho_span_ok(lambda)) return;
  throw SpecError(
      "vehicles." + std::to_string(n) + ".attachment",
      "controller.type rigid-body needs at least three attachment points not on a line (P of "
      "(16.4) of rank 6: the links give any force and moment on the load), but the " +
          std::to_string(n) + (n == 1 ? " attachment lies" : " attachments lie") +
          (lambda(2) > 0.0 ? " on one line" : " at one point") + " (docs/model.md §16)");
}

void check_inertial_size(std::size_t n) {
  if (n < 3)
    throw SpecError(
        "type",
        "the inertial formation needs at least 3 vehicles, so that three "
        "independent links can produce any force (Section III-A); there " +
            (n == 1 ? std::string("is 1 vehicle") : "are " + std::to_string(n) + " vehicles"));
}

void check_relative_formation(const std::vector<Vec3>& r_d) {
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < r_d.size(); ++i) {
    const double down = r_d[i].dot(e3);
    if (!(std::abs(down) >= normal_tolerance))
      throw SpecError(entry("formation", i),
                      "violates (11): r_id·e3 must not be 0 (a link normal to the formation "
                      "axis carries none of the load), found r_id·e3 = " +
                          sci(down) + " for " + vec_text(r_d[i]));
    sum += r_d[i];
  }
  if (r_d.empty()) return;
  const double side = r_d[0].dot(e2);
  if (!(std::abs(side) <= plane_tolerance))
    throw SpecError(entry("formation", 0),
                    "violates (10): r_1d·e2 must be 0 (link 1 lies in the plane of e1 and e3 "
                    "of the formation frame), found r_1d·e2 = " +
                        num(side) + " for " + vec_text(r_d[0]));
  if (!(sum.norm() >= 1e-9) || !((sum.normalized() - e3).norm() <= plane_tolerance))
    throw SpecError(
        "formation",
        "violates (10): Σ r_id must point along +e3 (down), but Σ r_id = " + vec_text(sum));
}

void check_inertial_formation(const std::vector<Vec3>& q_d) {
  Mat3 G = Mat3::Zero();
  for (const Vec3& q : q_d) G += q * q.transpose();
  // At least three independent directions; turning all of them about e3 keeps that.
  if (!(G.determinant() >= 1e-9))
    throw SpecError("formation",
                    "the inertial formation needs three linearly independent q_d (Section "
                    "III-A); these span less than 3 dimensions");
}

void check_rate(double rate, double step) {
  if (!(rate >= 0.0) || !std::isfinite(rate))
    throw SpecError("rate", "must be >= 0 [Hz; 0: at every integrator stage], found " + num(rate));
  if (rate == 0.0) return;
  const double period = 1.0 / rate;
  const double steps = period / step;
  const double whole = std::round(steps);
  if (whole < 1.0 || std::abs(steps - whole) > 1e-9 * steps)
    throw SpecError("rate", "the control period 1/rate = " + num(period) +
                                " s must be a whole multiple of integrator.step = " + num(step) +
                                " s (the output is held between steps), but it is " + num(steps) +
                                " steps");
}

void check_point_allocation(const ControllerConfig& c) {
  if (!c.has_allocation || !c.allocation.qp()) return;
  if (std::find(c.inverted.begin(), c.inverted.end(), true) != c.inverted.end())
    throw SpecError("allocation",
                    "method qp keeps every link taut: no vehicle can be "
                    "inverted (below the load)");
  if (c.allocation.separation > 0.0 && (c.s_d_rate != 0.0 || !c.r_d_schedule.empty() ||
                                        (c.formation == Formation::inertial && c.q_d_rate != 0.0)))
    throw SpecError("allocation.separation",
                    "takes its planes from the formation hovering (19.22): the heading and "
                    "the formation must not change in time");
}

void validate(const ControllerConfig& c, std::size_t n) {
  const Gains& g = c.gains;
  const std::pair<const char*, double> gains[] = {
      {"k_y", g.k_y}, {"k_ydot", g.k_ydot},   {"k_q", g.k_q},        {"k_omega", g.k_omega},
      {"k_R", g.k_R}, {"k_Omega", g.k_Omega}, {"epsilon", g.epsilon}};
  for (const auto& [name, v] : gains)
    if (!(std::isfinite(v) && v > 0.0))
      throw SpecError(std::string("gains.") + name, "a gain must be positive, found " + num(v));
  const auto check_sizing = [](const AttitudeSizing& s, const std::string& key) {
    if (!s.automatic && !(std::isfinite(s.natural_frequency) && s.natural_frequency > 0.0))
      throw SpecError(key + ".natural_frequency",
                      "must be > 0 (in rad/s) or auto, found " + num(s.natural_frequency));
    if (!(std::isfinite(s.damping) && s.damping > 0.0))
      throw SpecError(key + ".damping", "must be > 0, found " + num(s.damping));
  };
  if (g.has_attitude) check_sizing(g.attitude, "gains.attitude");
  if (!c.vehicle_gains.empty()) require_count(c.vehicle_gains.size(), n, "vehicle_gains");
  for (std::size_t i = 0; i < c.vehicle_gains.size(); ++i) {
    const VehicleGains& v = c.vehicle_gains[i];
    const std::string key = "vehicles." + std::to_string(i + 1) + ".gains";
    if (v.has_attitude) check_sizing(v.attitude, key + ".attitude");
    for (const auto& [name, k] : {std::pair{"k_R", v.k_R}, std::pair{"k_Omega", v.k_Omega}})
      if (!(std::isfinite(k) && k >= 0.0))  // 0: not given
        throw SpecError(key + "." + name, "a gain must be positive, found " + num(k));
  }
  require_count(c.b1.size(), n, "b1");
  for (std::size_t i = 0; i < n; ++i) require_unit(c.b1[i], entry("b1", i), "b_1");
  if (!c.inverted.empty()) require_count(c.inverted.size(), n, "inverted");
  if (!std::isfinite(c.b1_rate)) throw SpecError("b1_rate", "must be finite");
  if (!std::isfinite(c.s_d_rate)) throw SpecError("heading_rate", "must be finite");
  if (!std::isfinite(c.q_d_rate)) throw SpecError("formation_rate", "must be finite");

  if (c.has_integral) {
    const IntegralGains& I = c.integral;
    const std::pair<const char*, double> terms[] = {{"h_y", I.h_y},   {"c_y", I.c_y},
                                                    {"h_R0", I.h_R0}, {"c_R0", I.c_R0},
                                                    {"h_q", I.h_q},   {"c_q", I.c_q}};
    for (const auto& [name, v] : terms)
      if (!(std::isfinite(v) && v > 0.0))
        throw SpecError(std::string("integral.") + name, "must be positive, found " + num(v));
    if (!(std::isfinite(I.limit) && I.limit >= 0.0))
      throw SpecError("integral.limit", "must be >= 0, found " + num(I.limit));
    if (!(std::isfinite(I.limit_R0) && I.limit_R0 >= 0.0))
      throw SpecError("integral.limit_R0", "must be >= 0, found " + num(I.limit_R0));
  }
  if (c.has_observer && !(std::isfinite(c.observer.bandwidth) && c.observer.bandwidth > 0.0))
    throw SpecError("disturbance_observer.bandwidth",
                    "must be positive, in rad/s, found " + num(c.observer.bandwidth));
  if (c.formation == Formation::rigid_body) {
    if (c.has_observer)
      throw SpecError("disturbance_observer",
                      "the disturbance observer (docs/model.md §18) is a point load's; the "
                      "rigid-body controller has integral terms (integral) instead");
    // The load sets q_id (16.5): no formation, and no vehicle below the load.
    const LoadPoseGains& p = c.load_gains;
    const std::pair<const char*, double> load[] = {
        {"k_x", p.k_x}, {"k_v", p.k_v}, {"k_R0", p.k_R0}, {"k_Omega0", p.k_Omega0}};
    for (const auto& [name, v] : load)
      if (!(std::isfinite(v) && v > 0.0))
        throw SpecError(std::string("gains.") + name, "a gain must be positive, found " + num(v));
    if (std::find(c.inverted.begin(), c.inverted.end(), true) != c.inverted.end())
      throw SpecError("inverted", "the rigid-body controller keeps every vehicle above its link");
    if (c.error_bound != 0.0)
      throw SpecError("error_bound", "the rigid-body controller has no bounded load error");
  } else if (c.formation == Formation::relative) {
    require_count(c.r_d.size(), n, "formation");
    for (std::size_t i = 0; i < n; ++i) require_unit(c.r_d[i], entry("formation", i), "r_id");
    check_relative_formation(c.r_d);
    if (!c.r_d_schedule.empty()) check_formation_schedule(c.r_d_schedule);
    if (n > 1) require_unit(c.s_d, "heading", "s_d");
  } else {
    check_inertial_size(n);
    require_count(c.q_d.size(), n, "formation");
    for (std::size_t i = 0; i < n; ++i) require_unit(c.q_d[i], entry("formation", i), "q_id");
    check_inertial_formation(c.q_d);
  }
}

}  // namespace multilift

namespace multilift {

namespace {

// Link i's path from a to b: r(σ) = cos(σΘ) a + sin(σΘ) u, the geodesic, u ⟂ a unit
// toward b; Θ = 0 for a = b (and no u).
struct Geodesic {
  Vec3 a, u = Vec3::Zero();
  double theta = 0.0;
  Geodesic(const Vec3& from, const Vec3& to) : a(from) {
    const double c = std::clamp(from.dot(to), -1.0, 1.0);
    theta = std::acos(c);
    if (theta > 1e-12) u = (to - c * from) / std::sin(theta);
  }
};

}  // namespace

void formation_at(const std::vector<TimedDirections>& schedule, double t, int order,
                  std::vector<std::array<Vec3, 8>>& c) {
  const std::size_t n = schedule.front().directions.size();
  c.assign(n, {});
  for (auto& v : c) v.fill(Vec3::Zero());
  std::size_t k = 0;  // the change under way: from entry k to k + 1
  while (k + 1 < schedule.size() && t >= schedule[k + 1].time) ++k;
  if (k + 1 >= schedule.size() || t <= schedule[k].time) {  // at rest in entry k
    for (std::size_t i = 0; i < n; ++i) c[i][0] = schedule[k].directions[i];
    return;
  }
  const double T = schedule[k + 1].time - schedule[k].time;
  double s[8] = {}, sigma[8] = {};
  rest_to_rest((t - schedule[k].time) / T, order, s);
  double scale = 1.0;  // 1/(T^j j!)
  for (int j = 0; j <= order; ++j) {
    if (j > 0) scale /= T * j;
    sigma[j] = s[j] * scale;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Geodesic g(schedule[k].directions[i], schedule[k + 1].directions[i]);
    double a[8], cs[8], sn[8];
    for (int j = 0; j <= order; ++j) a[j] = g.theta * sigma[j];
    sin_cos_series(a, order, sn, cs);
    for (int j = 0; j <= order; ++j) c[i][j] = cs[j] * g.a + sn[j] * g.u;
  }
}

void check_formation_schedule(const std::vector<TimedDirections>& schedule) {
  if (schedule.front().time != 0.0)
    throw SpecError(entry("formation", 0) + ".time",
                    "the first formation's time must be 0, found " + num(schedule.front().time));
  for (std::size_t k = 0; k < schedule.size(); ++k) {
    if (k > 0 && !(schedule[k].time > schedule[k - 1].time))
      throw SpecError(entry("formation", k) + ".time", "must be after the previous formation's (" +
                                                           num(schedule[k - 1].time) +
                                                           " s), found " + num(schedule[k].time));
    try {
      check_relative_formation(schedule[k].directions);
    } catch (const SpecError& e) {  // formation.3 -> formation.2.directions.3
      const std::string rest = e.key().size() > 9 ? e.key().substr(9) : "";
      throw SpecError(entry("formation", k) + ".directions" + rest, e.message());
    }
  }
  // Every instant of every change: the path depends on σ = s(τ) only, sampled finely.
  std::vector<Vec3> r(schedule.front().directions.size());
  std::vector<Geodesic> paths;
  for (std::size_t k = 0; k + 1 < schedule.size(); ++k) {
    paths.clear();
    for (std::size_t i = 0; i < r.size(); ++i)
      paths.emplace_back(schedule[k].directions[i], schedule[k + 1].directions[i]);
    for (int j = 1; j < 512; ++j) {
      const double sigma = j / 512.0;
      for (std::size_t i = 0; i < r.size(); ++i)
        r[i] = std::cos(sigma * paths[i].theta) * paths[i].a +
               std::sin(sigma * paths[i].theta) * paths[i].u;
      try {
        check_relative_formation(r);
      } catch (const SpecError& e) {
        throw SpecError(entry("formation", k + 1),
                        "the change from formation " + std::to_string(k + 1) + " to " +
                            std::to_string(k + 2) + " (each link along its geodesic) " +
                            e.message() + " part way (σ = " + num(sigma) + ")");
      }
    }
  }
}

}  // namespace multilift
