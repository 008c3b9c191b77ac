#pragma once
// Figures and replay page of a run folder, made by the Python package multilift
// (python/multilift/report.py) in a child process.
#include <string>

namespace multilift::cli {

enum class ReportStatus { ok, skipped_figures, failed };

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

}  // namespace multilift::cli
