// The core, rotor and link columns: each group's channels (LogSchema::core_groups,
// rotor_groups, link_groups) declared beside the code that writes them.
#include "multilift/sim/sample_channels.hpp"

#include "multilift/model/dynamics.hpp"
#include "multilift/sim/log_schema.hpp"

namespace multilift {
namespace {

void put3(double*& p, const Vec3& v) {
  *p++ = v.x();
  *p++ = v.y();
  *p++ = v.z();
}

class CoreChannels final : public SampleChannels {
 public:
  const std::vector<ChannelGroup>& groups() const override { return LogSchema::core_groups(); }
  void write(const Instant& s, double* p) override {
    const Model& model = s.model;
    const State& x = s.x;
    const Inputs& ua = *s.e.acting;
    *p++ = s.t;
    put3(p, x.y());
    put3(p, x.y_dot());
    put3(p, s.reference.position(s.t));
    for (std::size_t i = 0; i < model.n(); ++i) {
      const VehicleInput& ui = ua.vehicles[i];
      put3(p, s.seen.q(i));
      put3(p, s.seen.omega(i));
      const auto R = x.R(i);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) *p++ = R(r, c);
      put3(p, x.Omega(i));
      *p++ = ui.f;
      put3(p, ui.M);
      *p++ = s.e.accelerations.tension[i];
    }
    *p++ = energy(model, x).total();
    *p++ = internal_kinetic_energy(model, x);
    *p++ = input_power(model, x, ua, s.e.forces);
    for (std::size_t i = 0; i < model.n(); ++i) put3(p, vehicle_position(model, x, i));
  }
};

// A rigid-body load's attitude and body rate (docs/model.md §15).
class PayloadChannels final : public SampleChannels {
 public:
  const std::vector<ChannelGroup>& groups() const override { return LogSchema::payload_groups(); }
  void write(const Instant& s, double* p) override {
    const auto R0 = s.x.R0();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) *p++ = R0(r, c);
    put3(p, s.x.Omega0());
  }
};

class RotorChannels final : public SampleChannels {
 public:
  explicit RotorChannels(std::vector<std::size_t> vehicles)
      : vehicles_(std::move(vehicles)), groups_(LogSchema::rotor_groups(vehicles_)) {}
  const std::vector<ChannelGroup>& groups() const override { return groups_; }
  void write(const Instant& s, double* p) override {
    const Inputs& u = s.e.command;
    for (const std::size_t i : vehicles_) {
      for (int k = 0; k < 4; ++k) *p++ = s.e.actuation.thrusts[i][k];
      *p++ = u.vehicles[i].thrust_is_vector ? u.vehicles[i].u.norm() : u.vehicles[i].f;
      put3(p, u.vehicles[i].M);
      *p++ = s.e.actuation.saturated[i] ? 1.0 : 0.0;
    }
  }

 private:
  std::vector<std::size_t> vehicles_;
  std::vector<ChannelGroup> groups_;
};

// A link kind's channels for the vehicles of that kind (link.hpp, Link::log).
class LinkChannels final : public SampleChannels {
 public:
  LinkChannels(const LinkKind& kind, std::vector<std::size_t> vehicles)
      : vehicles_(std::move(vehicles)), groups_(LogSchema::link_groups(kind, vehicles_)) {
    for (const Channel& c : groups_.front().channels) width_ += c.rows * c.cols;
  }
  const std::vector<ChannelGroup>& groups() const override { return groups_; }
  void write(const Instant& s, double* p) override {
    for (const std::size_t i : vehicles_) {
      s.model.link(i).log(link_sense(s.model, s.x, i, s.e.accelerations.tension[i]),
                          vehicle_velocity(s.model, s.x, i), p);
      p += width_;
    }
  }

 private:
  std::vector<std::size_t> vehicles_;
  std::vector<ChannelGroup> groups_;
  std::size_t width_ = 0;
};

class SourceChannels final : public SampleChannels {
 public:
  SourceChannels(ChannelSource& source, bool as_seen) : source_(source), as_seen_(as_seen) {}
  const std::vector<ChannelGroup>& groups() const override { return source_.groups(); }
  void write(const Instant& s, double* p) override {
    source_.evaluate(s.t, as_seen_ ? s.seen : s.x, p);
  }

 private:
  ChannelSource& source_;
  bool as_seen_;
};

}  // namespace

const std::vector<ChannelGroup>& LogSchema::core_groups() {
  static const std::vector<ChannelGroup> groups = {
      {false,
       {{"t", "t", 1, 1, "s", "time"},
        {"y", "y", 3, 1, "m", "load position y"},
        {"y_dot", "v", 3, 1, "m/s", "load velocity ẏ"},
        {"y_d", "yd", 3, 1, "m", "desired load position y_d (open loop: hover at y(0))"}}},
      {true,
       {{"q", "q", 3, 1, "", "link direction q_i, from the vehicle to the load"},
        {"omega", "w", 3, 1, "rad/s", "link angular velocity ω_i"},
        {"R", "R", 3, 3, "", "attitude R_i, row by row"},
        {"Omega", "W", 3, 1, "rad/s", "body angular velocity Ω_i"},
        {"f", "f", 1, 1, "N", "thrust magnitude f_i acting at t"},
        {"M", "M", 3, 1, "N m", "moment M_i acting at t, body frame"},
        {"tension", "tension", 1, 1, "N", "link tension, positive when the link pulls",
         Summary::range}}},
      {false,
       {{"energy", "energy", 1, 1, "J", "total energy T + U, (3)-(4)", Summary::initial_final},
        {"kinetic_internal", "kinetic_internal", 1, 1, "J",
         "kinetic energy about the centre of mass"},
        {"power", "power", 1, 1, "W",
         "power of the inputs and external forces, Σ u_i·ẋ_i + M_i·Ω_i + …"}}},
      {true,
       {{"x", "x", 3, 1, "m",
         "vehicle position x_i = p_i - l_i q_i, p_i its link's end on the load (y for a point "
         "load, y + R_0 ρ_i for a rigid body)"}}},
  };
  return groups;
}

const std::vector<ChannelGroup>& LogSchema::payload_groups() {
  static const std::vector<ChannelGroup> groups = {
      {false,
       {{"R0", "R0", 3, 3, "", "attitude R_0 of a rigid-body load, row by row"},
        {"Omega0", "W0", 3, 1, "rad/s", "body angular velocity Ω_0 of a rigid-body load"}}}};
  return groups;
}

std::vector<ChannelGroup> LogSchema::rotor_groups(const std::vector<std::size_t>& vehicles) {
  if (vehicles.empty()) return {};
  return {{true,
           {{"rotor_thrust", "rotor", 4, 1, "N",
             "thrust of rotors 1-4 that acts (after the limits and the motor lag)"},
            {"f_c", "fc", 1, 1, "N", "thrust magnitude f_i the controller commanded"},
            {"M_c", "Mc", 3, 1, "N m", "moment M_i the controller commanded, body frame"},
            {"saturated", "saturated", 1, 1, "",
             "1 when the command had to be cut to fit the rotors' limits, else 0"}},
           vehicles}};
}

std::vector<ChannelGroup> LogSchema::link_groups(const LinkKind& kind,
                                                 const std::vector<std::size_t>& vehicles) {
  if (vehicles.empty() || !kind.channels) return {};
  return {{true, kind.channels(), vehicles}};
}

std::vector<std::unique_ptr<SampleChannels>> model_channels(const Model& model) {
  std::vector<std::unique_ptr<SampleChannels>> out;
  out.push_back(std::make_unique<CoreChannels>());
  if (model.rigid_body()) out.push_back(std::make_unique<PayloadChannels>());
  std::vector<std::size_t> with_rotors;
  for (std::size_t i = 0; i < model.n(); ++i)
    if (model.rotors(i)) with_rotors.push_back(i);
  if (!with_rotors.empty()) out.push_back(std::make_unique<RotorChannels>(with_rotors));
  for (const LinkKind& kind : link_kinds()) {
    if (!kind.channels) continue;
    std::vector<std::size_t> with_kind;
    for (std::size_t i = 0; i < model.n(); ++i)
      if (model.link(i).type() == std::string_view(kind.type)) with_kind.push_back(i);
    if (!with_kind.empty()) out.push_back(std::make_unique<LinkChannels>(kind, with_kind));
  }
  return out;
}

std::unique_ptr<SampleChannels> source_channels(ChannelSource& source, bool as_seen) {
  return std::make_unique<SourceChannels>(source, as_seen);
}

}  // namespace multilift
