"""`python3 -m multilift run SCENARIO` and `validate SCENARIO`: the command line's two
commands for a scenario, with the installed package alone (no C++ command line needed).

    python3 -m multilift run SCENARIO [-o DIR] [--set KEY.PATH=VALUE ...] [--no-report]
    python3 -m multilift validate SCENARIO [--set KEY.PATH=VALUE ...]

They read, run and write as `multilift run` and `multilift validate` do (the same C++
loader, Simulator and writers: trajectory.csv and summary.json are byte-identical),
print the same messages and exit with the same statuses: 0 done, 1 the run failed, 2 bad
input, 3 an output could not be written, 4 the flight was lost, 5 it crashed, 130
interrupted. docs/python.md.
"""

import argparse
import os
import sys

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_OUTPUT, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
# A flight the scenario's termination criteria ended: its outcome, not an error of the run.
EXIT_FLIGHT = {"lost": 4, "crashed": 5}

# What a run writes besides trajectory.csv: nothing of an earlier run in the folder may
# pass for part of this one (as `multilift run`).
def _say(kind, message):
    print(f"multilift: {kind}: {message}", file=sys.stderr)


def _parser():
    p = argparse.ArgumentParser(prog="python3 -m multilift",
                                description="Simulate a scenario as `multilift run` does.")
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="simulate a scenario into a run folder")
    run.add_argument("scenario", help="scenario file (YAML)")
    run.add_argument("-o", "--output", metavar="DIR",
                     help="output folder, created if needed (default: results/<scenario name>/)")
    run.add_argument("--no-report", action="store_true",
                     help="skip the figures (DIR/figures/) and the replay page (DIR/replay.html)")
    validate = sub.add_parser("validate", help="check a scenario; print it resolved, as JSON")
    validate.add_argument("scenario", help="scenario file (YAML)")
    for cmd in (run, validate):
        cmd.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                         help="override a scenario key before validation (repeatable)")
    return p


def _run(args, multilift):
    s = multilift.load_scenario(args.scenario, args.set)
    # The folder is made by the run, once the scenario and its cost have passed (as the
    # command line's): a refused run leaves none, and a folder that cannot be made is
    # said in the command line's words.
    out_dir = args.output or os.path.join("results", s.name)
    try:
        result = multilift.run(s, out_dir)
    except KeyboardInterrupt:
        _say("error", "interrupted: the rows so far and summary.json are kept")
        print(out_dir)
        return EXIT_INTERRUPTED
    except MemoryError as exc:  # refused before anything was written: too many rows to keep
        _say("error", str(exc))
        return EXIT_USAGE
    except (OSError, RuntimeError) as exc:
        _say("error", str(exc))
        return EXIT_OUTPUT
    for w in result.summary.get("warnings", []):
        _say("warning", w)
    status = EXIT_OK
    flight = result.outcome
    if flight.result in EXIT_FLIGHT:
        went_on = ""
        termination = result.summary.get("scenario", {}).get("termination") or {}
        if termination.get("stop", True) is False:
            went_on = (" (termination.stop: false: the run went on to t = "
                       f"{result.summary['t_final']:.6g} s)")
        _say(flight.result, flight.reason + went_on)
        status = EXIT_FLIGHT[flight.result]
    elif not result.ok:
        _say("error", f"the run failed: {result.error}")
        status = EXIT_FAILED
    if not args.no_report:
        from . import report
        report._quiet = not sys.stderr.isatty()  # as the command line: notes on a terminal
        if report.report_run(out_dir) not in (report.EXIT_OK, report.EXIT_NO_MATPLOTLIB):
            _say("error", f"the figures or the replay page of {out_dir} could not be made "
                 "(see above)")
            status = status or EXIT_OUTPUT
    print(out_dir)
    return status


def main(argv=None):
    args = _parser().parse_args(argv)
    import multilift
    try:
        if args.command == "validate":
            sys.stdout.write(multilift.load_scenario(args.scenario, args.set).to_json())
            return EXIT_OK
        return _run(args, multilift)
    except multilift.ScenarioError as exc:
        _say("error", str(exc))
        return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
