#pragma once
// The environment's forces, apart from what the vehicles command: each Disturbance
// adds its forces at (t, x) to ExternalForces, which the model adds to the forcing of
// (5) and of each vehicle (docs/architecture.md). The disturbance registry maps a
// name to the factory that builds it from a scenario (null when the scenario does not
// ask for it).
#include <memory>
#include <string>
#include <vector>

#include "multilift/control/input_source.hpp"
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"

namespace multilift {

struct Scenario;

// The files the force profiles of `s` read (environment.forces[i].file, relative to the
// scenario's folder), in order; empty without any.
std::vector<std::string> force_profile_files(const Scenario& s);

class Disturbance {
 public:
  virtual ~Disturbance() = default;
  // Adds this disturbance's forces at (t, x) to F. Called at every integrator stage.
  virtual void add(double t, const State& x, ExternalForces& F) = 0;
  // The channels it logs, if any.
  virtual ChannelSource* channels() { return nullptr; }
};

// The sum of the disturbances, in the order added.
class DisturbancePipeline {
 public:
  explicit DisturbancePipeline(std::size_t n) : n_(n) {}
  void add(std::unique_ptr<Disturbance> d) { stages_.push_back(std::move(d)); }
  bool empty() const { return stages_.empty(); }
  // F = Σ disturbances at (t, x); zero when there are none.
  void evaluate(double t, const State& x, ExternalForces& F);
  const std::vector<std::unique_ptr<Disturbance>>& stages() const { return stages_; }

 private:
  std::size_t n_;
  std::vector<std::unique_ptr<Disturbance>> stages_;
};

// Constant forces: `payload.external_force` and `vehicles[i].external_force`; and
// `payload.external_moment` on a rigid-body load.
class ConstantForces final : public Disturbance {
 public:
  ConstantForces(const Vec3& load, std::vector<Vec3> vehicles,
                 const Vec3& load_moment = Vec3::Zero())
      : load_(load), load_moment_(load_moment), vehicles_(std::move(vehicles)) {}
  void add(double t, const State& x, ExternalForces& F) override;

 private:
  Vec3 load_, load_moment_;
  std::vector<Vec3> vehicles_;
};

// Forces set from outside between steps (Python's Simulator.set_external_force), held
// until changed; inactive until first set.
class AppliedForces final : public Disturbance {
 public:
  explicit AppliedForces(std::size_t n) : vehicles_(n, Vec3::Zero()) {}
  // Throws std::invalid_argument if `vehicles` is not empty and not one per vehicle.
  void set(const Vec3& load, const std::vector<Vec3>& vehicles);
  void clear();
  void add(double t, const State& x, ExternalForces& F) override;

 private:
  bool active_ = false;
  Vec3 load_ = Vec3::Zero();
  std::vector<Vec3> vehicles_;
};

// The disturbance registry: one entry per model. A new model is its file in
// src/sim/disturbances/ (the model, its factory and the fields of its spec), a line in
// this table (src/sim/disturbances.cpp), and its spec as a member of Scenario
// (sim/scenario.hpp); `describe` lists its keys, which appear under `environment:`.
class Archive;
struct DisturbanceType {
  const char* name;
  const char* doc;
  std::unique_ptr<Disturbance> (*make)(const Scenario& s, const Model& model);
  // The fields of its spec in the `environment` section; null when its keys are
  // elsewhere (the constant forces are keys of the payload and of each vehicle).
  void (*describe)(Scenario& s, Archive& environment) = nullptr;
  // Every channel it can log, for the column reference, and when ("with
  // environment.wind"); null when it logs none.
  std::vector<ChannelGroup> (*channel_groups)() = nullptr;
  const char* logged_with = "";
};
const std::vector<DisturbanceType>& disturbance_types();

// Every disturbance the scenario asks for, in registry order.
DisturbancePipeline make_disturbances(const Scenario& s, const Model& model);

}  // namespace multilift
