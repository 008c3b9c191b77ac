#pragma once
// `multilift sweep SWEEP.yaml [-o DIR] [--jobs N] [--scheduler ADDRESS] [--restart]`.
#include <string>

#include "multilift/sim/run_cost.hpp"

namespace multilift::cli {

struct SweepArgs {
  std::string path, output, scheduler;
  bool scheduler_given = false;  // --scheduler on the command line, even as ""
  unsigned jobs = 0;  // 0: every core
  bool restart = false, write_cases = false, report = true;
  CostLimits limits;  // of the cases together (--max-steps, --max-output)
};

// Exit status as `run`'s: 0 done, 2 a bad sweep file (or a journal of another sweep),
// 3 the output could not be written, 130 interrupted (the same command resumes).
int sweep_command(const SweepArgs& args);

}  // namespace multilift::cli
