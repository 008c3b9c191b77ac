#pragma once
// Figures and replay page of a run folder, made by the Python package multilift
// (python/multilift/report.py) in a child process.
#include <string>
#include <vector>

namespace multilift::cli {

// bad_run: the folder is no readable run (a CSV cut mid-row): bad input for `plot`.
enum class ReportStatus { ok, skipped_figures, failed, bad_run };
// No report was made: a failure, or a folder that holds no readable run.
inline bool report_failed(ReportStatus s) {
  return s == ReportStatus::failed || s == ReportStatus::bad_run;
}

// Runs `python3 -m multilift.report DIR --template T [--at AT]`. The package folder and
// the template are found next to the executable (an installed tree: P/bin/multilift uses
// P/share/multilift and P/lib/python3/dist-packages; the build tree: build/viewer and
// build/python-package), unless MULTILIFT_PYTHON, MULTILIFT_PYTHON_DIR or
// MULTILIFT_REPLAY_TEMPLATE are set. Its messages go to stderr; `skipped_figures` means
// matplotlib is missing (the replay is still written).
// `at`: time of the 3D snapshot in seconds; negative for the end of the run.
ReportStatus make_report(const std::string& run_dir, double at = -1.0);

// `python3 -m multilift.report --index RESULTS_DIR`: RESULTS_DIR/index.html.
ReportStatus make_index(const std::string& results_dir);

// `python3 -m multilift.sweep_report DIR`: DIR/report.html and DIR/figures/.
ReportStatus make_sweep_report(const std::string& sweep_dir);

// `python3 -m MODULE ARGS...` with the package on PYTHONPATH, its stdout on stderr
// (`quiet`: and --quiet appended when stderr is no terminal). Returns its exit status,
// 128 + the signal that ended it, or -1 if it could not be started.
int run_python_module(const std::string& module, std::vector<std::string> args, bool quiet);

}  // namespace multilift::cli
