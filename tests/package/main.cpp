// Runs a scenario with the installed library, as the README's library example does:
// builds its Simulator, steps 0.1 s, and prints the load height so the test can check
// that something ran.
#include <cstdio>

#include "multilift/io/scenario_yaml.hpp"
#include "multilift/sim/simulator.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  multilift::Simulator sim(multilift::load_scenario_file(argv[1]));
  sim.advance_to(0.1);
  std::printf("%.6f\n", sim.state().y().z());
  return sim.status() == multilift::Status::failed ? 1 : 0;
}
