#include "multilift/control/controller_config.hpp"
#include "multilift/reference/trajectories.hpp"
#include "multilift/spec/format.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>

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
    throw SpecError(key, "needs one entry per vehicle: there are " + std::to_string(n) +
                             (n == 1 ? " vehicle" : " vehicles") + ", found a list of " +
                             std::to_string(got) + (got == 1 ? " entry" : " entries"));
}

bool rho_span_ok(const Vec3& lambda) {
  return std::isfinite(lambda(2)) && lambda(2) > 0.0 && lambda(1) > 1e-6 * lambda(2);
}

}  // namespace

void Gains::describe(Archive& a) {
  a.number({.key = "k_y", .doc = "gain on the load position error e_y, (16)"}, k_y,
           Bound::positive);
  a.number({.key = "k_ydot", .doc = "gain on the load velocity error, (16)"}, k_ydot,
           Bound::positive);
  describe_links(a);
}

void Gains::describe_links(Archive& a) {
  const std::pair<Field, double*> fields[] = {
      {{.key = "k_q", .doc = "gain on the link direction error e_q, (24)"}, &k_q},
      {{.key = "k_omega", .doc = "gain on the link angular velocity error e_omega, (24)"},
       &k_omega},
      {{.key = "k_R", .doc = "gain on the attitude error e_R, divided by epsilon^2 in (30)"}, &k_R},
      {{.key = "k_Omega", .doc = "gain on the body rate error e_Omega, divided by epsilon in (30)"},
       &k_Omega},
      {{.key = "epsilon",
        .doc = "epsilon of the singular perturbation (Proposition 2): the attitude loop is 1/"
               "epsilon times faster"},
       &epsilon}};
  for (const auto& [field, value] : fields) a.number(field, *value, Bound::positive);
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
  for (const auto& [field, value] : fields) a.number(field, *value, Bound::positive);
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

std::vector<FactorBlock> controller_blocks(const ControllerConfig& c, std::size_t n) {
  if (!c.has_integral) return {};
  std::vector<FactorBlock> blocks;
  if (c.formation == Formation::rigid_body)
    blocks.push_back({"integral", euclidean_factor(6), 1, false, {}, {{"Dhat_y", 3, 1, 0}, {"Dhat_R0", 3, 1, 3}}});
  else
    blocks.push_back({"integral", euclidean_factor(3), 1, false, {}, {{"Dhat_y", 3, 1, 0}}});
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  blocks.push_back({"integral_links", euclidean_factor(3), n, true, all, {{"Dhat", 3, 1, 0}}});
  for (FactorBlock& b : blocks) b.controller = true;
  return blocks;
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
    throw SpecError("type",
                    "the inertial formation needs at least 3 vehicles, so that three "
                    "independent links can produce any force (Section III-A); there are " +
                        std::to_string(n) + (n == 1 ? " vehicle" : " vehicles"));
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

void validate(const ControllerConfig& c, std::size_t n) {
  const Gains& g = c.gains;
  const std::pair<const char*, double> gains[] = {
      {"k_y", g.k_y}, {"k_ydot", g.k_ydot},   {"k_q", g.k_q},        {"k_omega", g.k_omega},
      {"k_R", g.k_R}, {"k_Omega", g.k_Omega}, {"epsilon", g.epsilon}};
  for (const auto& [name, v] : gains)
    if (!(std::isfinite(v) && v > 0.0))
      throw SpecError(std::string("gains.") + name, "a gain must be positive, found " + num(v));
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
  if (c.formation == Formation::rigid_body) {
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
