// Loads a scenario and takes 100 steps with the installed library; prints the load
// height so the test can check that something ran.
#include <cstdio>

#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/scenario_inputs.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const multilift::Scenario s = multilift::load_scenario_file(argv[1]);
  const multilift::Model model(multilift::model_parameters(s));
  multilift::State x = multilift::initial_state(s);
  auto inputs = multilift::make_input_source(s, model);
  auto stepper = multilift::make_integrator("rkmk4", model);
  for (int k = 0; k < 100; ++k) stepper->step(k * 1e-3, 1e-3, x, *inputs);
  std::printf("%.6f\n", x.y.z());
  return 0;
}
