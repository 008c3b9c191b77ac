#pragma once
// The metrics a sweep records per case (docs/sweeps.md): the built-in ones, and
// final_/peak_/rms_ of any log channel or column by name.
#include <string>
#include <vector>

namespace multilift::sweep {

struct MetricInfo {
  const char* name;
  const char* unit;
  const char* meaning;
};

// Every built-in metric; wall_time last (not in the default list: it depends on the
// machine, and the table would then differ from run to run).
const std::vector<MetricInfo>& builtin_metrics();
std::vector<std::string> builtin_metric_names(bool with_wall_time);
bool is_builtin_metric(const std::string& name);
// final_X, peak_X or rms_X with a non-empty X (checked against a run's log later).
bool is_channel_metric(const std::string& name);

}  // namespace multilift::sweep
