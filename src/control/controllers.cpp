#include "multilift/control/controllers.hpp"

#include <cmath>
#include <tuple>
#include <utility>

#include "multilift/control/geometric_controller.hpp"
#include "multilift/control/open_loop.hpp"
#include "multilift/control/zero_order_hold.hpp"
#include "multilift/spec/format.hpp"

#include "load_observer.hpp"

namespace multilift {

std::unique_ptr<ChannelSource> make_control_channels(const Model& model, const ControllerConfig& c,
                                                     std::shared_ptr<const Reference> reference,
                                                     std::shared_ptr<const Model> keep,
                                                     const GeometricController* flying);
const std::vector<ChannelGroup>& control_channel_groups();
const std::vector<ChannelGroup>& rigid_body_channel_groups();
std::vector<ChannelGroup> integral_channel_groups(bool rigid);
std::vector<ChannelGroup> observer_channel_groups();
std::vector<ChannelGroup> allocation_channel_groups(bool barrier);

OpenLoopSpec OpenLoopSpec::defaults(const SpecContext& c) {
  OpenLoopSpec s;
  s.moment.assign(c.vehicles, Vec3::Zero());
  return s;
}

OpenLoopSpec OpenLoopSpec::example(std::size_t n) {
  OpenLoopSpec s;
  s.thrust.assign(n, 7.4);
  for (std::size_t i = 0; i < n; ++i) s.moment.push_back(Vec3(1e-3, -2e-3, 5e-4 * i));
  return s;
}

void OpenLoopSpec::describe(Archive& a, const SpecContext& c) {
  a.numbers({.key = "thrust", .doc = "f_i, one per vehicle", .unit = "N", .required = true}, thrust,
            per_vehicle(c.vehicles, "thrusts f_i in N"));
  a.vectors({.key = "moment",
             .doc = "M_i in the body frame, one per vehicle",
             .unit = "N m",
             .default_doc = "zeros"},
            moment, per_vehicle(c.vehicles, "moments [x, y, z] in N m"));
}

ControllerParts OpenLoopSpec::make(const Model& model, std::shared_ptr<const Reference>,
                                   bool) const {
  Inputs u(model.n());
  for (std::size_t i = 0; i < model.n(); ++i) {
    u.vehicles[i].f = i < thrust.size() ? thrust[i] : 0.0;
    u.vehicles[i].M = i < moment.size() ? moment[i] : Vec3::Zero();
  }
  return {std::make_unique<OpenLoop>(std::move(u)), nullptr};
}

namespace {
// What every geometric law takes before its gains: the attitude model, the feedforward
// and the rate of its zero-order hold.
void describe_evaluation(Archive& a, ControllerConfig& g, double& rate, const SpecContext& c) {
  a.enumeration({.key = "model",
                 .doc = "full: attitude on SO(3), (27)-(30); simplified: u_i applied directly as "
                        "the thrust vector, attitude not controlled"},
                g.model, {{"full", AttitudeModel::full}, {"simplified", AttitudeModel::simplified}},
                "attitude model");
  a.enumeration({.key = "feedforward",
                 .doc = "exact: omega_d_dot, Omega_c, Omega_c_dot exact; none: dropped, for "
                        "comparison"},
                g.feedforward, {{"exact", Feedforward::exact}, {"none", Feedforward::none}},
                "feedforward");
  a.number({.key = "rate",
            .doc = "0: the law is evaluated at every integrator stage; > 0: zero-order hold at "
                   "this rate, 1/rate a whole number of integrator steps: sampled at t_k = "
                   "k/rate at the state of that step boundary, held on every stage until t_k+1",
            .unit = "Hz"},
           rate, Bound::non_negative);
  a.check([&] { check_rate(rate, c.step); });
}
}  // namespace

void GeometricSpec::describe_law(Archive& a, const SpecContext& c) {
  ControllerConfig& g = config;
  describe_evaluation(a, g, rate, c);
  a.section({.key = "gains", .doc = "the gains of (16), (24) and (30), each > 0"},
            [&](Archive& s) { g.gains.describe(s); });
  a.optional_section({.key = "integral",
                      .doc = "integral terms (docs/model.md §17): estimates of a constant force "
                             "on the load and of a force on each vehicle across its link, "
                             "integrated with the plant, logged as Dhat_y, Dhat<i>",
                      .default_doc = "none: the law of (16)"},
                     g.has_integral, [&](Archive& s) { g.integral.describe(s, false); });
  a.optional_section({.key = "disturbance_observer",
                      .doc = "an estimate of the net external force on the load from the "
                             "measured state and the commanded thrusts, fed forward in F_d "
                             "(docs/model.md §18), logged as Fhat_y; needs the load's velocity "
                             "and the links' directions and rates measured",
                      .default_doc = "none: no estimate"},
                     g.has_observer, [&](Archive& s) { g.observer.describe(s); });
  a.check([&] {  // docs/model.md §18, "Under a zero-order hold"
    if (g.has_observer && rate > 0.0 && !(g.observer.bandwidth / rate < 2.0))
      throw SpecError("disturbance_observer.bandwidth",
                      "K T = " + number_text(g.observer.bandwidth / rate) +
                          " at rate = " + number_text(rate) +
                          " Hz: the sampled observer shrinks its error by 1 - K T per period, "
                          "so it diverges unless K T < 2 (keep it well below 1)");
  });
  a.number({.key = "error_bound",
            .doc = "b > 0: e_y enters (16) as e_y / sqrt(1 + |e_y|^2/b^2), below b in size, so "
                   "that a large step asks for a bounded force (this leaves the paper's law); "
                   "0: off, the paper's (16)",
            .unit = "m"},
           g.error_bound, Bound::non_negative);
  a.optional_section({.key = "estimates",
                      .doc = "the parameters the controller uses where the plant uses the true "
                             "ones: payload_mass, and per vehicle mass, inertia, link_length",
                      .default_doc = "none: the true values"},
                     has_estimates, [&](Archive& e) { estimates.describe(e, c); });
}

void EstimatesSpec::describe(Archive& a, const SpecContext& c) {
  a.defaults([&] {
    payload_mass = c.payload_mass;
    vehicles.resize(c.vehicles);
    for (std::size_t i = 0; i < c.vehicles && i < c.masses.size(); ++i)
      vehicles[i] = {c.masses[i], c.inertias[i], c.link_lengths[i]};
  });
  a.number({.key = "payload_mass",
            .doc = "m̂_y, the load mass the controller believes",
            .unit = "kg",
            .default_doc = "payload.mass"},
           payload_mass, Bound::positive);
  SectionList list = section_list(vehicles, [](Vehicle& v, Archive& e) {
    e.number({.key = "mass",
              .doc = "m̂_i, the vehicle mass the controller believes",
              .unit = "kg",
              .default_doc = "vehicles[i].mass"},
             v.mass, Bound::positive);
    e.matrix({.key = "inertia",
              .doc = "Ĵ_i, the inertia the controller believes",
              .unit = "kg m²",
              .default_doc = "vehicles[i].inertia"},
             v.inertia, rule::inertia());
    e.number({.key = "link_length",
              .doc = "l̂_i, the link length the controller believes",
              .unit = "m",
              .default_doc = "vehicles[i].link_length"},
             v.link_length, Bound::positive);
  });
  list.entries = "of estimates, one per vehicle";
  list.entry_doc =
      "a map with a vehicle's mass, inertia and link_length as the controller "
      "believes them (each absent: the true value)";
  a.sections({.key = "vehicles",
              .doc = "one entry per vehicle, numbered from 1",
              .default_doc = "the true values"},
             list);
  a.check([&] {
    if (c.vehicles > 0 && vehicles.size() != c.vehicles)
      throw SpecError("vehicles", "needs one entry per vehicle (" + std::to_string(c.vehicles) +
                                      "), found " + std::to_string(vehicles.size()));
  });
}

ModelParameters EstimatesSpec::believed(const ModelParameters& truth) const {
  ModelParameters p = truth;
  if (payload_mass > 0.0) p.m_y = payload_mass;
  for (std::size_t i = 0; i < vehicles.size() && i < p.vehicles.size(); ++i) {
    const Vehicle& v = vehicles[i];
    if (v.mass > 0.0) p.vehicles[i].m = v.mass;
    if (!v.inertia.isZero(0.0)) p.vehicles[i].J = v.inertia;
    if (v.link_length > 0.0) p.vehicles[i].l = v.link_length;
  }
  return p;
}

void GeometricSpec::describe_attitude(Archive& a, const SpecContext& c) {
  ControllerConfig& g = config;
  a.booleans({.key = "inverted",
              .doc = "per vehicle: below the load, q_id -> -q_id (Remark 2); the "
                     "link then carries compression, so it must be rigid (not a cable)",
              .default_doc = "all false"},
             g.inverted, per_vehicle(c.vehicles, "true or false (vehicle below the load)"));
  a.vectors({.key = "b1",
             .doc = "the desired first body axis b_1i(0): one unit vector for "
                    "all vehicles, or a list with one per vehicle",
             .default_doc = "e1 for all"},
            g.b1, one_or_per_vehicle(c.vehicles), rule::unit_vector("b_1"));
  a.number({.key = "b1_rate", .doc = "b_1i(t) turns about e3 at this rate", .unit = "rad/s"},
           g.b1_rate);
}

ControllerParts GeometricSpec::make(const Model& model, std::shared_ptr<const Reference> reference,
                                    bool hold) const {
  ControllerParts parts;
  // With estimates the law runs on a model of its own, which the parts keep alive.
  std::shared_ptr<const Model> believed;
  if (has_estimates) {
    try {
      believed = std::make_shared<Model>(estimates.believed(model.parameters()));
    } catch (const std::invalid_argument& e) {
      throw SpecError("estimates", e.what());
    }
  }
  const Model& law_model = believed ? *believed : model;
  auto law = std::make_unique<GeometricController>(law_model, config, reference, believed);
  const GeometricController* flying = law.get();
  parts.inputs = std::move(law);
  if (hold && rate > 0.0)
    parts.inputs = std::make_unique<ZeroOrderHold>(std::move(parts.inputs), rate, model.n());
  // The channels use a controller of their own, so that logging never disturbs the
  // workspace or the hold of the one in the loop; their allocation starts each row from
  // the memory of the one in the loop (docs/model.md §19, "What the log shows").
  parts.channels = make_control_channels(law_model, config, std::move(reference), believed, flying);
  parts.law = flying;
  return parts;
}

RelativeSpec RelativeSpec::defaults(const SpecContext& c) {
  RelativeSpec s;
  s.config.formation = Formation::relative;
  if (c.vehicles == 1) s.config.r_d = {e3};  // one vehicle straight above the load
  s.config.inverted.assign(c.vehicles, false);
  s.config.b1.assign(c.vehicles, e1);
  return s;
}

namespace {

// n directions φ from e3, evenly spread in azimuth from θ = 0.
std::vector<Vec3> spread(std::size_t n, double phi) {
  std::vector<Vec3> v;
  for (std::size_t i = 0; i < n; ++i) {
    const double theta = 2.0 * 3.141592653589793 * static_cast<double>(i) / static_cast<double>(n);
    v.push_back(
        Vec3(std::cos(theta) * std::sin(phi), std::sin(theta) * std::sin(phi), std::cos(phi)));
  }
  return v;
}

}  // namespace

RelativeSpec RelativeSpec::example(std::size_t n) {
  SpecContext c;
  c.vehicles = n;
  c.step = 1e-3;
  RelativeSpec s = defaults(c);
  s.config.r_d = n == 1 ? std::vector<Vec3>{e3} : spread(n, 0.5);
  if (n > 1) s.config.r_d[0].y() = 0.0;  // exactly in the plane of e1 and e3 (10)
  s.config.s_d = -e2;
  s.config.b1.assign(n, -e1);
  return s;
}

InertialSpec InertialSpec::example(std::size_t n) {
  SpecContext c;
  c.vehicles = n;
  c.step = 1e-3;
  InertialSpec s = defaults(c);
  s.config.q_d = spread(n, 0.5);
  s.config.q_d_rate = 0.2;
  s.config.b1.assign(n, -e1);
  return s;
}

void RelativeSpec::describe(Archive& a, const SpecContext& c) {
  describe_law(a, c);
  timed_directions(
      a,
      {.key = "formation",
       .doc = "r_id, one per vehicle, with r_1d.e2 = 0, the sum of r_id along +e3 (10) and "
              "r_id.e3 != 0 (11); required for 2 or more vehicles. Or formations in time, "
              "[{time: 0, directions: [...]}, {time: T, directions: [...]}, ...]: r_id(t) "
              "moves between them along each link's geodesic with the rest-to-rest law, "
              "(10)-(11) holding at every instant",
       .required = c.vehicles >= 2,
       .default_doc = "[e3] for one vehicle"},
      config.r_d, config.r_d_schedule, c.vehicles, "r_id");
  a.check([&] {
    if (config.r_d_schedule.empty())
      check_relative_formation(config.r_d);
    else
      check_formation_schedule(config.r_d_schedule);
  });
  a.vector({.key = "heading", .doc = "s_d, the heading of link 1 in (17)", .default_doc = "e1"},
           config.s_d, rule::unit_vector("s_d"));
  a.number({.key = "heading_rate",
            .doc = "s_d(t) turns about e3 at this rate, and the formation with it (0: constant)",
            .unit = "rad/s"},
           config.s_d_rate);
  a.optional_section({.key = "allocation",
                      .doc = "how F_d is shared among the links: the formation's link forces "
                             "(19), or those nearest them that keep each link taut, bounded and "
                             "in a cone, a quadratic program whose link forces set q_id "
                             "(docs/model.md §19, \"The point load\"), logged as "
                             "alloc_iterations, alloc_active, alloc_slack",
                      .default_doc = "none: the formation's (18), (19)"},
                     config.has_allocation, [&](Archive& s) { config.allocation.describe(s); });
  describe_attitude(a, c);
  a.check([&] { check_point_allocation(config); });
}

InertialSpec InertialSpec::defaults(const SpecContext& c) {
  InertialSpec s;
  s.config.formation = Formation::inertial;
  s.config.inverted.assign(c.vehicles, false);
  s.config.b1.assign(c.vehicles, e1);
  return s;
}

void InertialSpec::describe(Archive& a, const SpecContext& c) {
  a.check([&] { check_inertial_size(c.vehicles); });
  describe_law(a, c);
  a.vectors({.key = "formation",
             .doc = "q_id(0), one per vehicle, at least three linearly independent",
             .required = true},
            config.q_d, per_vehicle(c.vehicles), rule::direction("q_id"));
  a.check([&] { check_inertial_formation(config.q_d); });
  a.number({.key = "formation_rate", .doc = "q_id(t) turns about e3 at this rate", .unit = "rad/s"},
           config.q_d_rate);
  a.optional_section({.key = "allocation",
                      .doc = "how F_d is shared among the links: the formation's link forces "
                             "(21), or those nearest them that keep each link taut, bounded and "
                             "in a cone, a quadratic program whose link forces set q_id "
                             "(docs/model.md §19, \"The point load\"), logged as "
                             "alloc_iterations, alloc_active, alloc_slack",
                      .default_doc = "none: the formation's (21)"},
                     config.has_allocation, [&](Archive& s) { config.allocation.describe(s); });
  describe_attitude(a, c);
  a.check([&] { check_point_allocation(config); });
}

RigidBodySpec RigidBodySpec::defaults(const SpecContext& c) {
  RigidBodySpec s;
  s.config.formation = Formation::rigid_body;
  s.config.b1.assign(c.vehicles, e1);
  return s;
}

RigidBodySpec RigidBodySpec::example(std::size_t n) {
  SpecContext c;
  c.vehicles = n;
  c.step = 1e-3;
  RigidBodySpec s = defaults(c);
  s.config.b1.assign(n, -e1);
  s.config.b1_rate = 0.2;
  return s;
}

void RigidBodySpec::describe(Archive& a, const SpecContext& c) {
  ControllerConfig& g = config;
  describe_evaluation(a, g, rate, c);
  a.section({.key = "gains",
             .doc = "the gains of (16.2), (16.3), (24) and (30), each > 0 (docs/model.md §16)"},
            [&](Archive& s) {
              g.load_gains.describe(s);
              g.gains.describe_links(s);
            });
  a.optional_section({.key = "integral",
                      .doc = "integral terms (docs/model.md §17): estimates of a constant force "
                             "and moment on the load and of a force on each vehicle across its "
                             "link, integrated with the plant, logged as Dhat_y, Dhat_R0, Dhat<i>",
                      .default_doc = "none: the law of (16.2), (16.3)"},
                     g.has_integral, [&](Archive& s) { g.integral.describe(s, true); });
  a.optional_section({.key = "allocation",
                      .doc = "how F_d and M_d are distributed over the links: the minimum-norm "
                             "distribution (16.4), or a quadratic program keeping each link "
                             "taut, bounded and in a cone (docs/model.md §19), logged as "
                             "alloc_iterations, alloc_active, alloc_slack",
                      .default_doc = "none: pseudo-inverse (16.4)"},
                     g.has_allocation, [&](Archive& s) { g.allocation.describe(s); });
  a.optional_section({.key = "estimates",
                      .doc = "the parameters the controller uses where the plant uses the true "
                             "ones: payload_mass, and per vehicle mass, inertia, link_length "
                             "(J_0 and the attachments are the true ones)",
                      .default_doc = "none: the true values"},
                     has_estimates, [&](Archive& e) { estimates.describe(e, c); });
  a.vectors({.key = "b1",
             .doc = "the desired first body axis b_1i(0): one unit vector for "
                    "all vehicles, or a list with one per vehicle",
             .default_doc = "e1 for all"},
            g.b1, one_or_per_vehicle(c.vehicles), rule::unit_vector("b_1"));
  a.number({.key = "b1_rate", .doc = "b_1i(t) turns about e3 at this rate", .unit = "rad/s"},
           g.b1_rate);
}

ControllerParts make_controller(const ControllerSpec& spec, const Model& model,
                                std::shared_ptr<const Reference> reference, bool hold) {
  return std::visit([&](const auto& s) { return s.make(model, reference, hold); }, spec);
}

namespace {

// The fields both geometric controllers share, or null for another type.
const GeometricSpec* geometric_spec(const ControllerSpec& spec) {
  if (const auto* r = std::get_if<RelativeSpec>(&spec)) return r;
  if (const auto* i = std::get_if<InertialSpec>(&spec)) return i;
  if (const auto* b = std::get_if<RigidBodySpec>(&spec)) return b;
  return nullptr;
}

}  // namespace

const ControllerConfig* geometric_config(const ControllerSpec& spec) {
  const GeometricSpec* g = geometric_spec(spec);
  return g ? &g->config : nullptr;
}

const EstimatesSpec* controller_estimates(const ControllerSpec& spec) {
  const GeometricSpec* g = geometric_spec(spec);
  return g && g->has_estimates ? &g->estimates : nullptr;
}

ControllerConfig* geometric_config(ControllerSpec& spec) {
  return const_cast<ControllerConfig*>(geometric_config(std::as_const(spec)));
}

std::vector<AttitudeGains> vehicle_attitude_gains(const ControllerSpec& spec, const Model& model) {
  return vehicle_attitude_gains(spec, model.parameters());
}

std::vector<AttitudeGains> vehicle_attitude_gains(const ControllerSpec& spec,
                                                  const ModelParameters& truth) {
  const GeometricSpec* g = geometric_spec(spec);
  if (!g || g->config.model != AttitudeModel::full) return {};
  // As make() does: the law sizes the gains from the inertias it believes.
  const ModelParameters p = g->has_estimates ? g->estimates.believed(truth) : truth;
  std::vector<Mat3> J;
  std::vector<VehicleAuthority> can;
  for (const auto& v : p.vehicles) {
    J.push_back(v.J);
    can.push_back(authority(v.rotors ? &*v.rotors : nullptr, v.m, p.m_y, p.vehicles.size(), p.g));
  }
  return attitude_gains(g->config, J, can);
}

void start_controller_states(const ControllerSpec& spec, const Model& model, State& x) {
  const GeometricSpec* g = geometric_spec(spec);
  if (!g || !g->config.has_observer) return;
  const FactorBlock* observer = x.space().find("observer");
  if (!observer) throw SpecError("disturbance_observer", "the state has no room for the observer");
  const Vec3 p = g->has_estimates
                     ? detail::load_momentum(Model(g->estimates.believed(model.parameters())), x)
                     : detail::load_momentum(model, x);
  Eigen::Map<Vec3>{x.data() + observer->x} = p;  // (18.5) p̂(0) = p(0)
}

std::vector<std::string> attitude_gain_warnings(const ControllerSpec& spec, const Model& model) {
  std::vector<std::string> out;
  const GeometricSpec* geometric = geometric_spec(spec);
  // The simplified model takes u_i as the thrust vector, so (27)-(30) are not evaluated and
  // k_R, k_Omega, epsilon change nothing. Their defaults are written back into every
  // resolved scenario, so only values other than those are said.
  if (const GeometricSpec* g = geometric; g && g->config.model == AttitudeModel::simplified) {
    const Gains& k = g->config.gains;
    const Gains defaults;
    std::string unused;
    for (const auto& [key, v, d] : {std::tuple{"k_R", k.k_R, defaults.k_R},
                                    std::tuple{"k_Omega", k.k_Omega, defaults.k_Omega},
                                    std::tuple{"epsilon", k.epsilon, defaults.epsilon}})
      if (v != d)
        unused += (unused.empty() ? "" : ", ") + std::string(key) + " = " + number_text(v);
    if (!unused.empty())
      out.push_back("controller.gains: " + unused +
                    ": not used by controller.model: simplified, which applies u_i as the "
                    "thrust and has no attitude loop (27)-(30) (model: full uses them)");
  }
  const std::vector<AttitudeGains> gains = vehicle_attitude_gains(spec, model);
  const auto& vehicles = model.parameters().vehicles;
  for (std::size_t i = 0; i < gains.size() && i < vehicles.size(); ++i) {
    const AttitudeGains& g = gains[i];
    // `auto` sizes from the moment the rotors have left at the thrusts from a 30° error
    // to hover, which vanishes as those near a rotor's limit: a loop slower than the
    // links' own, sqrt(k_q), leaves the attitude no faster than what it steers
    // (Proposition 2).
    if (g.automatic && geometric) {
      const double link = std::sqrt(geometric->config.gains.k_q);
      if (g.natural_frequency < link)
        out.push_back("vehicle " + std::to_string(i + 1) + ": " + g.source +
                      " natural_frequency auto gives an attitude loop of " +
                      number_text(g.natural_frequency) +
                      " rad/s, slower than the link loop, sqrt(k_q) = " + number_text(link) +
                      " rad/s: its rotors make at most " + number_text(g.largest_moment) +
                      " N m at the thrusts from a 30 deg error to hover (f_h cos 30 deg to "
                      "f_h = " +
                      number_text(g.hover_thrust) +
                      " N) without reaching a limit (docs/model.md, \"Attitude gains sized to "
                      "the vehicle\"); give it rotors with more margin, or a natural_frequency");
    }
    // The lag is the rotors' own, not what the controller believes of the vehicle.
    const auto& rotors = vehicles[i].rotors;
    if (!g.sized || !rotors || !(rotors->time_constant > 0.0)) continue;
    const double tau = rotors->time_constant, bound = 2.0 * g.damping / tau;
    if (!(g.natural_frequency > bound)) continue;
    const std::string v = std::to_string(i + 1);
    out.push_back("vehicle " + v + ": " + g.source +
                  " asks for an attitude loop of natural_frequency " +
                  number_text(g.natural_frequency) +
                  " rad/s, above the 2 damping / time_constant = " + number_text(bound) +
                  " rad/s that its rotors' lag (vehicles." + v +
                  ".rotors.time_constant = " + number_text(tau) +
                  " s) can follow: the lagged loop is unstable (docs/model.md, \"Attitude gains "
                  "sized to the vehicle\"); lower natural_frequency or raise damping");
  }
  return out;
}

double controller_rate(const ControllerSpec& spec) {
  const GeometricSpec* g = geometric_spec(spec);
  return g ? g->rate : 0.0;
}

std::vector<ChannelGroup> controller_channel_groups() {
  std::vector<ChannelGroup> g = rigid_body_channel_groups();  // the point load's and the rigid body's
  for (ChannelGroup& i : integral_channel_groups(true)) g.push_back(std::move(i));
  for (ChannelGroup& i : observer_channel_groups()) g.push_back(std::move(i));
  for (ChannelGroup& i : allocation_channel_groups(false)) g.push_back(std::move(i));
  return g;
}

}  // namespace multilift
