"""Figures and replay page of a run, the report of a sweep, and the results index.

    python3 -m multilift.report RUN_DIR [--template PATH] [--at T]
    python3 -m multilift.report --index RESULTS_DIR
    python3 -m multilift.report RUN_DIR --index RESULTS_DIR     (both)
    python3 -m multilift.report --sweep SWEEP_DIR [--index RESULTS_DIR]

RUN_DIR is a folder written by `multilift run SCENARIO.yaml -o RUN_DIR`. Writes
RUN_DIR/figures/*.png|svg and RUN_DIR/replay.html; --index writes RESULTS_DIR/index.html.
SWEEP_DIR is a folder written by `multilift sweep SWEEP.yaml -o SWEEP_DIR`: --sweep
writes its figures and SWEEP_DIR/report.html (sweep_report.py). A RUN_DIR holding
sweep.json is reported as a sweep, so that one command serves both kinds of folder.

Exit status: 0 all written; 4 figures skipped because python3-matplotlib is missing
(the replay page, a sweep's report.html with its tables, and the index are still
written); 5 RUN_DIR is not a readable run folder (no trajectory.csv, a row cut short);
1 any other failure (message on stderr); 2 bad usage.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_USAGE = 2
EXIT_NO_MATPLOTLIB = 4
EXIT_BAD_RUN = 5

TEMPLATE_ENV = "MULTILIFT_REPLAY_TEMPLATE"
NO_MATPLOTLIB = ("multilift: figures skipped: python3-matplotlib is not installed "
                 "(apt-get install python3-matplotlib); trajectory.csv is kept")


def default_template():
    """$MULTILIFT_REPLAY_TEMPLATE; else the template installed in the package (`pip
    install .` puts it there); else <repo>/build/viewer/replay-template.html."""
    env = os.environ.get(TEMPLATE_ENV)
    if env:
        return env
    packaged = os.path.join(os.path.dirname(os.path.abspath(__file__)), "replay-template.html")
    if os.path.isfile(packaged):
        return packaged
    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    return os.path.join(repo, "build", "viewer", "replay-template.html")


def _fail(message):
    print(f"multilift: {message}", file=sys.stderr)
    return EXIT_FAILED


def _have_matplotlib():
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def report_run(run_dir, template=None, at=None, figures=True, replay=True):
    """Figures and replay page for one run; returns an exit status (see module doc)."""
    status = EXIT_OK
    try:
        from . import runio
        run = runio.read_run(run_dir)  # fail early, with the reason, on an unreadable folder
    except ImportError as exc:
        return _fail(f"cannot read runs: {exc} (apt-get install python3-numpy)")
    except Exception as exc:  # RunError and friends: say why, as an error
        _fail(f"error: {exc}")
        return EXIT_BAD_RUN if isinstance(exc, runio.RunError) else EXIT_FAILED

    if figures and at is not None and len(run.t) and not run.t[0] <= at <= run.t[-1]:
        # The snapshot is then at the nearest logged row, which is not the time asked.
        near = float(run.t[0] if at < run.t[0] else run.t[-1])
        print(f"multilift: warning: --at {at:g} s is outside the run's rows "
              f"({float(run.t[0]):g} to {float(run.t[-1]):g} s): the snapshot is at "
              f"{near:g} s", file=sys.stderr)
    if figures:
        if not _have_matplotlib():
            print(NO_MATPLOTLIB, file=sys.stderr)
            status = EXIT_NO_MATPLOTLIB
        else:
            try:
                from .figures import make_figures
                paths = make_figures(run_dir, at=at)
            except Exception as exc:
                return _fail(f"figures of {run_dir} failed: {exc}")
            out_dir = os.path.dirname(paths[0]) if paths else run_dir
            _info(f"multilift: figures: {out_dir}/ ({len(paths)} files)")

    if replay:
        template = template or default_template()
        try:
            from .replay import write_replay
            path = write_replay(run_dir, template)
        except FileNotFoundError as exc:
            return _fail(str(exc))
        except Exception as exc:
            return _fail(f"replay page of {run_dir} failed: {exc}")
        _info(f"multilift: replay: {path}")
    return status


def report_sweep(sweep_dir, figures=True):
    """Figures and report.html of a sweep folder; returns an exit status (module doc)."""
    from .sweep_report import report_sweep as report
    return report(sweep_dir, figures=figures, quiet=_quiet)


def report_index(results_dir):
    try:
        from .index import write_index
        path = write_index(results_dir)
    except ImportError as exc:
        return _fail(f"cannot write the index: {exc} (apt-get install python3-numpy)")
    except Exception as exc:
        return _fail(f"index of {results_dir} failed: {exc}")
    _info(f"multilift: index: {path}")
    return EXIT_OK


_quiet = False


def _info(message):
    """Progress notes, on stderr so that stdout stays free for the caller; --quiet drops them."""
    if not _quiet:
        print(message, file=sys.stderr)


def main(argv=None):
    global _quiet
    parser = argparse.ArgumentParser(
        prog="python3 -m multilift.report",
        description="Figures (PNG, SVG) and a self-contained replay page for a multilift "
                    "run folder; with --index, the page listing all runs.")
    parser.add_argument("run_dir", nargs="?", metavar="RUN_DIR",
                        help="folder with trajectory.csv and summary.json")
    parser.add_argument("--template", metavar="PATH",
                        help=f"bundled replay template (default: ${TEMPLATE_ENV} or "
                             "build/viewer/replay-template.html)")
    parser.add_argument("--at", type=float, metavar="T",
                        help="time of the 3D snapshot in seconds (default: the end)")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    parser.add_argument("--no-replay", action="store_true", help="skip replay.html")
    parser.add_argument("--index", metavar="RESULTS_DIR",
                        help="write RESULTS_DIR/index.html linking every run below it")
    parser.add_argument("--sweep", metavar="SWEEP_DIR",
                        help="write the figures and report.html of a `multilift sweep` "
                             "folder")
    parser.add_argument("--quiet", action="store_true",
                        help="print only warnings and errors")
    args = parser.parse_args(argv)
    _quiet = args.quiet
    # Ended by the command that started it (SIGTERM): unwind, so that a file being written
    # is removed, not left half-made.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(128 + signal.SIGTERM))
    if not args.run_dir and not args.index and not args.sweep:
        parser.print_usage(sys.stderr)
        print("multilift: give RUN_DIR, --sweep SWEEP_DIR, --index RESULTS_DIR, or a run "
              "or sweep with the index", file=sys.stderr)
        return EXIT_USAGE
    if args.run_dir and args.sweep:
        parser.print_usage(sys.stderr)
        print("multilift: give RUN_DIR or --sweep SWEEP_DIR, not both", file=sys.stderr)
        return EXIT_USAGE
    from .sweep_read import is_sweep_dir
    if args.run_dir and is_sweep_dir(args.run_dir):
        args.sweep, args.run_dir = args.run_dir, None

    status = EXIT_OK
    if args.sweep:
        status = report_sweep(args.sweep, figures=not args.no_figures)
        if status == EXIT_FAILED:
            return status
    if args.run_dir:
        status = report_run(args.run_dir, args.template, args.at,
                            figures=not args.no_figures, replay=not args.no_replay)
        if status in (EXIT_FAILED, EXIT_BAD_RUN):
            return status
    if args.index:
        index_status = report_index(args.index)
        if index_status != EXIT_OK:
            return index_status
    return status


if __name__ == "__main__":
    sys.exit(main())
