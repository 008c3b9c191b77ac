#pragma once
// The `reference:` and `controller:` sections of a scenario file (keys, defaults and
// checks are listed at the top of scenario_yaml.cpp).
#include <yaml-cpp/yaml.h>

#include "multilift/io/scenario.hpp"
#include "yaml_reader.hpp"

namespace multilift::detail {

// Fills s.reference; needs s.payload (the default hover point).
void read_reference(const Reader& r, const YAML::Node& root, Scenario& s);

// Fills s.controller; needs s.vehicles and s.integrator (a sampled controller's period
// must be a whole number of steps).
void read_controller(const Reader& r, const YAML::Node& root, Scenario& s);

}  // namespace multilift::detail
