#include <stdexcept>
#include <string>

#include "multilift/sim/disturbance.hpp"
#include "multilift/sim/scenario.hpp"

namespace multilift {

std::unique_ptr<Disturbance> make_constant_forces(const Scenario& s, const Model& model);
std::unique_ptr<Disturbance> make_air(const Scenario& s, const Model& model);
void describe_air(Scenario& s, Archive& a);
std::vector<ChannelGroup> air_channel_groups();
std::unique_ptr<Disturbance> make_force_profiles(const Scenario& s, const Model& model);
void describe_force_profiles(Scenario& s, Archive& a);

const std::vector<DisturbanceType>& disturbance_types() {
  static const std::vector<DisturbanceType> types{
      {"external-forces",
       "constant forces on the load and the vehicles: payload.external_force and "
       "vehicles[i].external_force",
       make_constant_forces, nullptr},
      {"wind-and-drag",
       "the wind (mean, Dryden turbulence, gusts) and the drag of the load and the vehicles "
       "against it: environment.wind, environment.drag, environment.seed",
       make_air, describe_air, air_channel_groups, "with `environment.wind`"},
      {"force-profiles", "measured forces from CSV files: environment.forces", make_force_profiles,
       describe_force_profiles},
  };
  return types;
}

DisturbancePipeline make_disturbances(const Scenario& s, const Model& model) {
  DisturbancePipeline p(model.n());
  for (const DisturbanceType& t : disturbance_types())
    if (auto d = t.make(s, model)) p.add(std::move(d));
  return p;
}

void DisturbancePipeline::evaluate(double t, const State& x, ExternalForces& F) {
  if (F.vehicles.size() != n_) F.vehicles.resize(n_);
  F.clear();
  for (const auto& d : stages_) d->add(t, x, F);
}

void AppliedForces::set(const Vec3& load, const std::vector<Vec3>& vehicles) {
  if (!vehicles.empty() && vehicles.size() != vehicles_.size())
    throw std::invalid_argument("applied forces: expected one force per vehicle (" +
                                std::to_string(vehicles_.size()) + "), got " +
                                std::to_string(vehicles.size()));
  load_ = load;
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
    vehicles_[i] = vehicles.empty() ? Vec3::Zero() : vehicles[i];
  active_ = true;
}

void AppliedForces::clear() {
  active_ = false;
  load_.setZero();
  for (Vec3& f : vehicles_) f.setZero();
}

void AppliedForces::add(double, const State&, ExternalForces& F) {
  if (!active_) return;
  F.load += load_;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) F.vehicles[i] += vehicles_[i];
}

}  // namespace multilift
