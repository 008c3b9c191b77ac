#pragma once
// The outputs of a run folder (docs/architecture.md): a new run into a folder first
// removes what an earlier run left there, so that no figure or replay page of another
// run sits beside the new trajectory.csv.
#include <string>

namespace multilift {

// Removes DIR/summary.json, replay.html (and their .tmp), and DIR/figures/; "" when
// done, else a message saying what could not be removed and why. A figures/ that holds
// anything but the report's figure files (or is not a folder) is not an earlier run's:
// then nothing is removed and the message says which entry is foreign
// (docs/hardening.md, "Nothing stale").
std::string remove_run_outputs(const std::string& dir);

}  // namespace multilift
