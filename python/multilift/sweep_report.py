"""The report of a parameter sweep: figures and one page over every case.

    write_sweep_report(sweep_dir, figures=True) -> list of written paths
    python3 -m multilift.sweep_report SWEEP_DIR [--no-figures] [--quiet]

SWEEP_DIR is a folder written by `multilift sweep SWEEP.yaml -o DIR`: cases.csv (one row
per case: case, seed, the varied keys, status, the metrics) and sweep.json (what was
varied, how many cases ended how, timing). Writes

    figures/success_map.{png,svg}      fraction of cases that ended ok at each point of the
                                       first two grid axes (the region of attraction),
                                       over the random samples and the other axes
    figures/final_e_y_map.{png,svg}    median final |e_y| of the ok cases at each point
                                       (log colours); only when final_e_y is a metric
    figures/metrics_vs_<axis>.{png,svg}  every metric against one numeric axis, a panel
                                       per metric: ok cases filled, each failure kind
                                       with its own marker; the scale is the ok cases',
                                       failed ones far beyond it sit on the frame, and
                                       cases without a finite value in a strip above
    figures/metric_histograms.{png,svg}  the distribution of each metric over ok cases
    report.html                        summary, the cases by grid value (per grid axis,
                                       numeric or not, a row per value: cases, share ok,
                                       share settled, median final_e_y, RMS and median
                                       of rms_e_y), axes, metrics, figures, failed cases

One module per job: sweep_read.py reads the folder (cases, axes, counts, the success
grid, the cases by grid value), sweep_figures.py draws the figures, sweep_page.py writes
the page; this one puts them together and is the command line. Reading and the page need only the standard
library, so that the page with its tables is written even where matplotlib (and numpy)
are missing; only the figures need them.

Exit status: 0 all written; 4 figures skipped because python3-matplotlib is missing
(report.html is still written, with the tables); 1 any other failure (message on
stderr); 2 bad usage.
"""

from __future__ import annotations

import argparse
import os
import sys

# The report by job: reading the folder, drawing the figures, writing the page. Their
# names are also here, where the command line, index.py and older scripts find them.
from ._whole_file import write_whole
from .sweep_figures import (LOG_DECADES, MAX_ANNOTATED_CELLS, OK_STYLE,  # noqa: F401
                            OTHER_STYLE, STATUS_STYLES, _view, make_sweep_figures)
from .sweep_page import MAX_FAILED_ROWS, MAX_LISTED_VALUES, PAGE_CSS, render_page  # noqa: F401
from .sweep_read import (CASES, FAILURE_KINDS, FIGURES, OK, REPORT, SWEEP,  # noqa: F401
                         AxisValues, Cases, SuccessGrid, SweepError, ValueRow,
                         by_grid_value, is_sweep_dir, median_grid,
                         metric_meta, read_cases, read_sweep, read_sweep_dir, success_grid,
                         sweep_axes, sweep_counts, sweep_name)

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_USAGE = 2
EXIT_NO_MATPLOTLIB = 4
NO_MATPLOTLIB = ("multilift: sweep figures skipped: python3-matplotlib is not installed "
                 "(apt-get install python3-matplotlib); report.html has the tables")



def _have_matplotlib():
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
    except ImportError:
        return False
    return True


def write_sweep_report(sweep_dir, figures=True):
    """Write SWEEP_DIR/figures/* and SWEEP_DIR/report.html; return the written paths.

    Without matplotlib (or with figures=False) the page is written with its tables
    alone, and says why there are no figures.
    """
    cases, sweep = read_sweep_dir(sweep_dir)
    title = sweep_name(sweep_dir, sweep)
    made, note = [], None
    if not figures:
        note = "Figures were not made for this page."
    elif not _have_matplotlib():
        note = "No figures: python3-matplotlib is not installed."
    else:
        made = make_sweep_figures(cases, sweep, os.path.join(sweep_dir, FIGURES), title)
        if not made:
            note = "Nothing to draw: no numeric axis, no metric and no grid."
    out = os.path.join(sweep_dir, REPORT)
    page = render_page(sweep_dir, cases, sweep, made, note)
    write_whole(out, lambda fh: fh.write(page))
    return [p for _, _, paths in made for p in paths] + [out]


def report_sweep(sweep_dir, figures=True, quiet=False):
    """The sweep's figures and page; returns an exit status (see module doc). Progress
    notes go to stderr, so that stdout stays free for the caller; `quiet` drops them."""
    def info(message):
        if not quiet:
            print(message, file=sys.stderr)

    status = EXIT_OK
    if figures and not _have_matplotlib():
        print(NO_MATPLOTLIB, file=sys.stderr)
        status = EXIT_NO_MATPLOTLIB
    try:
        paths = write_sweep_report(sweep_dir, figures=figures)
    except SweepError as exc:
        print(f"multilift: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except Exception as exc:
        print(f"multilift: report of sweep {sweep_dir} failed: {exc}", file=sys.stderr)
        return EXIT_FAILED
    figures_written = len(paths) - 1
    if figures_written:
        info(f"multilift: sweep figures: {os.path.join(sweep_dir, FIGURES)}/ "
              f"({figures_written} files)")
    info(f"multilift: sweep report: {paths[-1]}")
    return status


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python3 -m multilift.sweep_report",
        description="Figures (PNG, SVG) and a self-contained page (report.html) for a "
                    "folder written by `multilift sweep`.")
    parser.add_argument("sweep_dir", metavar="SWEEP_DIR",
                        help="folder with cases.csv and sweep.json")
    parser.add_argument("--no-figures", action="store_true",
                        help="write report.html with the tables alone")
    parser.add_argument("--quiet", action="store_true",
                        help="print only warnings and errors")
    args = parser.parse_args(argv)
    return report_sweep(args.sweep_dir, figures=not args.no_figures, quiet=args.quiet)


if __name__ == "__main__":
    sys.exit(main())
