"""Parameter sweeps from Python: the table of a sweep file's cases as a pandas DataFrame,
run on this machine's cores or on a Dask cluster.

    import multilift
    t = multilift.sweep("sweeps/demo-epsilon-attitude.yaml")           # every core, no files
    t = multilift.sweep("sweeps/demo-epsilon-attitude.yaml", output="results/sweeps/demo")
    t = multilift.sweep({"base": "scenarios/paper-relative-n4.yaml",
                         "grid": {"controller.gains.epsilon": [0.2, 0.9]}}, jobs=2)

    from distributed import Client
    t = multilift.sweep("sweeps/realistic-monte-carlo.yaml", client=Client("tcp://host:8786"),
                        output="results/sweeps/realistic-monte-carlo")

The frame has exactly the columns and the values of the cases.csv that `multilift sweep`
writes (it is read from that text), one row per case in case order: a case's result
depends on the sweep file alone, never on where or in which order the cases ran.

With `output`, the sweep goes into that folder as the CLI's does (journal.csv, cases.csv,
sweep.json): every finished case is in the journal, so a sweep that was stopped (Ctrl-C, a
killed process, a lost cluster) and started again on the same folder runs only the cases
that are missing.

On a Dask cluster, cases go to the workers in chunks; each worker rebuilds the sweep from
its self-contained text (SweepPlan.blob), so the workers need the multilift package (and
its compiled module) but none of the files. A chunk lost with a worker is run again on
another one, and each case is counted once.

This module is also the command that `multilift sweep --scheduler ADDRESS` runs:

    python3 -m multilift.sweep SWEEP.yaml --output DIR --scheduler ADDRESS [--restart] [--write-cases]
    python3 -m multilift.sweep SWEEP.yaml --scheduler ADDRESS --check-address   # exit 0, or 2 and why

The module is callable: `multilift.sweep(...)` is `multilift.sweep.sweep(...)`, so the
name works both as the function and, for `import multilift.sweep`, as the module.
"""

import argparse
import collections
import collections.abc
import hashlib
import io
import math
import os
import signal
import sys
import threading
import time
import types
import uuid

__all__ = ["sweep", "main"]

# Cases per Dask task at most: a chunk lost with its worker is run again whole, and its
# cases reach the journal only when it ends.
MAX_CHUNK = 50
# Chunks per worker thread when the chunk size is not given: enough to keep every thread
# busy to the end when cases take unequal times.
CHUNKS_PER_THREAD = 4
# While the cluster has no worker, the command says so this often (seconds): a sweep on
# a scheduler without workers waits for them, which looked like a hang.
WAITING_MESSAGE_SECONDS = 10.0
# How many times a chunk is submitted again after its workers were lost (KilledWorker: the
# scheduler's own retries, distributed.scheduler.allowed-failures, are used up).
RESUBMITS = 3


class SweepOutputError(RuntimeError):
    """The output folder could not be written (the journal or the tables)."""


class SweepClusterError(RuntimeError):
    """The Dask cluster could not run the cases: the scheduler was lost, the workers cannot
    import multilift, or a chunk kept losing its workers."""


def _core():
    from . import _multilift
    return _multilift


def _pandas():
    try:
        import pandas
    except ImportError as e:
        raise ImportError("multilift.sweep needs python3-pandas "
                          "(apt-get install python3-pandas)") from e
    return pandas


def _distributed():
    try:
        import distributed
    except ImportError as e:
        raise ImportError("multilift.sweep needs python3-distributed for a Dask cluster "
                          "(apt-get install python3-distributed)") from e
    return distributed


# ---------------------------------------------------------------------------------------
# The plan of a sweep


def _plain(value):
    """A dict spec's values as YAML can write them: paths as text, tuples as lists, numpy
    scalars and arrays as Python numbers and lists."""
    if isinstance(value, collections.abc.Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, (str, bytes, bool)) or value is None:
        return value
    if hasattr(value, "tolist"):  # numpy arrays and scalars (np.float64 is a float too)
        return _plain(value.tolist())
    if isinstance(value, (int, float)):  # and their other subclasses, as the plain type
        return int(value) if isinstance(value, int) else float(value)
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _spec_text(spec):
    plain = _plain(spec)
    try:
        import yaml
    except ImportError:
        import json
        return json.dumps(plain, indent=2) + "\n"
    # Block style: one key a line, so that an error's line number points at its key.
    return yaml.safe_dump(plain, sort_keys=False, default_flow_style=False, allow_unicode=True)


def plan_of(spec_or_path):
    """The SweepPlan of a sweep file's path, of a dict (the content of a sweep file, its
    `base` relative to the current folder), or a SweepPlan itself. Raises ScenarioError
    (a ValueError naming file, line and key) for a sweep the core rejects."""
    core = _core()
    if isinstance(spec_or_path, core.SweepPlan):
        return spec_or_path
    if isinstance(spec_or_path, collections.abc.Mapping):
        # Named "<dict>" in messages, as a scenario's dict is: no file of it exists. So
        # the core has no folder to take `base` from, nor a file name for the sweep's:
        # `base` is made absolute against the current folder, and the name is "sweep"
        # unless the dict gives one.
        spec = dict(spec_or_path)
        if "name" not in spec:
            spec = {"name": "sweep", **spec}
        if isinstance(spec.get("base"), (str, os.PathLike)):
            spec["base"] = os.path.abspath(os.fspath(spec["base"]))
        from .scenario import DICT_SOURCE
        return core.SweepPlan.parse(_spec_text(spec), DICT_SOURCE)
    if isinstance(spec_or_path, (str, bytes, os.PathLike)):
        return core.SweepPlan.load(os.fsdecode(spec_or_path))
    raise TypeError("multilift.sweep: expected the path of a sweep file, a dict or a "
                    f"SweepPlan, not {type(spec_or_path).__name__}")


def _read_cases(source):
    """pandas.read_csv of a cases.csv, its numbers read back exactly: the file's are the
    shortest that round-trip, which pandas' default parser can miss by an ulp."""
    return _pandas().read_csv(source, float_precision="round_trip")


def _frame(plan, rows):
    """The DataFrame of cases.csv rows: read from the very text of the file, so that it is
    equal (values and dtypes) to _read_cases of a cases.csv."""
    return _read_cases(io.StringIO(plan.header + "\n" + "\n".join(rows) + "\n"))


# ---------------------------------------------------------------------------------------
# On a Dask worker

_PLANS = collections.OrderedDict()
_PLANS_LOCK = threading.Lock()


def _plan_from_blob(blob):
    """The plan of a blob, built once per worker process (a sweep sends the same blob with
    every chunk); the last few are kept."""
    key = hashlib.sha256(blob.encode("utf-8")).hexdigest()
    with _PLANS_LOCK:
        plan = _PLANS.get(key)
        if plan is not None:
            _PLANS.move_to_end(key)
            return plan
    plan = _core().SweepPlan.from_blob(blob)
    with _PLANS_LOCK:
        plan = _PLANS.setdefault(key, plan)
        while len(_PLANS) > 4:
            _PLANS.popitem(last=False)
    return plan


def _run_chunk(blob, indices):
    """The task of a Dask worker: the cases `indices` of the sweep `blob`, in that order.
    One thread a task: the worker runs as many tasks at once as it has threads."""
    return _plan_from_blob(blob).run_cases(list(indices), 1)


# ---------------------------------------------------------------------------------------
# Running the cases


def _run_local(plan, jobs, progress):
    """Every case on `jobs` threads, in memory; Ctrl-C ends the wait (cases running finish)."""
    from concurrent.futures import ThreadPoolExecutor, as_completed
    n = len(plan)
    start = time.monotonic()
    rows = [None] * n
    failed = 0
    pool = ThreadPoolExecutor(max_workers=max(1, min(jobs, n)),
                              thread_name_prefix="multilift-sweep")
    try:
        futures = [pool.submit(plan.run_case, i) for i in range(n)]
        for done, future in enumerate(as_completed(futures), 1):
            r = future.result()
            rows[r.index] = r.row()
            failed += r.status != "ok"
            if progress is not None:
                progress(done, n, failed, time.monotonic() - start)
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
    return rows


def _chunk_size(cases, threads):
    return max(1, min(MAX_CHUNK, math.ceil(cases / (CHUNKS_PER_THREAD * max(threads, 1)))))


def _write_case_files(plan, output, cases):
    """DIR/cases/<case>.yaml: the resolved scenario of each case (as `multilift sweep
    --write-cases` writes them), which `multilift run` reads."""
    folder = os.path.join(output, "cases")
    try:
        os.makedirs(folder, exist_ok=True)
        for i in cases:
            try:
                text = plan.scenario_json(i)
            except Exception as e:  # a drawn value the scenario rejects: the case says why
                text = f"# case {i} has no valid scenario: {e}\n"
            with open(os.path.join(folder, f"{i}.yaml"), "w", encoding="utf-8") as f:
                f.write(text)
    except OSError as e:
        raise SweepOutputError(f"cannot write {folder}: {e}") from e


def _run_on_client(plan, client, journal=None, chunk_size=None, progress=None):
    """The cases not in `journal` (all of them without one) on the cluster of `client`.
    Each chunk's results go to the journal as the chunk ends. Returns (rows in memory or
    None, threads of the cluster, wall seconds); on KeyboardInterrupt the chunks left are
    cancelled and the tables written from the journal before it is raised again."""
    distributed = _distributed()
    from distributed.comm import CommClosedError
    lost = (distributed.KilledWorker, CommClosedError, distributed.CancelledError)
    start = time.monotonic()
    total = len(plan)
    todo = journal.pending() if journal is not None else list(range(total))
    rows = None if journal is not None else [None] * total
    threads = sum(client.nthreads().values())
    size = chunk_size if chunk_size else _chunk_size(len(todo), threads)
    if size < 1:
        raise ValueError(f"multilift.sweep: chunk_size must be at least 1, not {size}")
    blob = plan.blob
    tag = f"multilift-sweep-{plan.hash}-{uuid.uuid4().hex[:8]}"
    running = {}  # key -> (future, chunk, attempt)

    def submit(chunk, attempt):
        key = f"{tag}-{chunk[0]}-{attempt}"
        future = client.submit(_run_chunk, blob, chunk, pure=False, key=key)
        running[key] = (future, chunk, attempt)
        return future

    def record(r):
        if rows is not None:
            rows[r.index] = r.row()
            return True
        try:
            return journal.append(r)
        except RuntimeError as e:
            raise SweepOutputError(str(e)) from e

    done = total - len(todo)
    failed = 0
    try:
        queue = distributed.as_completed(
            [submit(todo[k:k + size], 0) for k in range(0, len(todo), size)])
        for future in queue:
            _, chunk, attempt = running.pop(future.key)
            try:
                results = future.result()
            except lost as e:
                if client.status != "running":
                    raise SweepClusterError(
                        f"the connection to the scheduler was lost ({type(e).__name__})") from e
                if attempt >= RESUBMITS:
                    raise SweepClusterError(
                        f"cases {chunk[0]}..{chunk[-1]} could not be run: the workers running "
                        f"them kept dying ({type(e).__name__}: {e})") from e
                queue.add(submit(chunk, attempt + 1))
                continue
            except ImportError as e:
                raise SweepClusterError(
                    "the Dask workers cannot import multilift (start them with "
                    "PYTHONPATH=<repo>/python:<build>/python, or install the package): "
                    f"{e}") from e
            except Exception as e:  # the worker refused its plan (a differing file, ...)
                raise SweepClusterError(
                    f"a Dask worker could not run cases {chunk[0]}..{chunk[-1]}: {e}") from e
            del future
            if sorted(r.index for r in results) != sorted(chunk):
                raise SweepClusterError(
                    f"a worker gave cases {[r.index for r in results]} for {chunk}: its "
                    "multilift differs from this one's")
            for r in results:
                if record(r):
                    done += 1
                    failed += r.status != "ok"
            if progress is not None:
                progress(done, total, failed, time.monotonic() - start)
    except BaseException as e:
        futures = [f for f, _, _ in running.values()]
        running.clear()
        if futures and client.status == "running":
            try:
                client.cancel(futures)
            except Exception:  # the cluster is gone: nothing left to cancel
                pass
        if isinstance(e, KeyboardInterrupt) and journal is not None:
            _write_tables(journal, threads, time.monotonic() - start)
        raise
    return rows, threads, time.monotonic() - start


def _write_tables(journal, threads, wall):
    try:
        return journal.write_tables(max(threads, 1), wall)
    except RuntimeError as e:
        raise SweepOutputError(str(e)) from e


def _in_python_words(e):
    """The core's SweepChanged, whose remedy names the command's --restart, with the
    argument that is this function's: restart=True."""
    text = str(e).replace("Run with --restart", "Call with restart=True")
    return type(e)(text.replace("run with --restart", "call with restart=True"))


def _connect(client):
    if isinstance(client, str):
        return _distributed().Client(client), True
    if not isinstance(client, _distributed().Client):  # before: AttributeError 'nthreads'
        raise TypeError("multilift.sweep: client is a distributed.Client or a scheduler "
                        f"address, not {type(client).__name__}")
    return client, False


def sweep(spec_or_path, jobs=None, client=None, output=None, restart=False,
          write_cases=False, chunk_size=None, progress=None):
    """Runs every case of a sweep and returns its table: a pandas DataFrame equal to
    pandas.read_csv(..., float_precision="round_trip") of the cases.csv `multilift sweep`
    writes for it (every number exactly the file's).

    spec_or_path  the path of a sweep file; a dict, the content of one (its `base`
                  relative to the current folder); or a SweepPlan
    jobs          threads on this machine (None: every core); unused with a client
    client        a distributed.Client (or a scheduler's address) to run the cases on
    output        a folder for journal.csv, cases.csv and sweep.json, which a later call
                  with the same sweep resumes; None keeps everything in memory
    restart       discard the cases already in output's journal
    write_cases   also write output/cases/<case>.yaml, each case's resolved scenario
    chunk_size    cases per Dask task (default: about 4 tasks per worker thread, at
                  most MAX_CHUNK)
    progress      progress(done, total, failed, elapsed_seconds), called as cases finish

    Raises ScenarioError for a sweep file the core rejects, SweepChanged (a RuntimeError)
    when output's journal belongs to another version of the sweep, SweepOutputError when
    output cannot be written, SweepClusterError when the cluster cannot run the cases;
    KeyboardInterrupt keeps the journal, so the same call resumes the sweep.
    """
    core = _core()
    _pandas()  # before any case runs: the table is the result
    if progress is not None and not callable(progress):
        raise TypeError("multilift.sweep: progress must be callable as progress(done, total, "
                        f"failed, elapsed), not {type(progress).__name__}")
    plan = plan_of(spec_or_path)
    output = None if output is None else os.fspath(output)
    if jobs is not None:
        from .simulator import _threads  # as run_many and VectorEnv check theirs
        jobs = _threads(jobs, "multilift.sweep: jobs")

    if client is None:
        if output is None:
            return _frame(plan, _run_local(plan, jobs or core.default_jobs(), progress))
        try:
            core.run_sweep(plan, output, jobs=jobs or 0, restart=restart,
                           write_cases=write_cases, progress=progress)
        except core.SweepChanged as e:
            raise _in_python_words(e) from None
        return _read_cases(os.path.join(output, "cases.csv"))

    if output is not None and plan.save == "full":
        # Each case's run folder would be written by whichever worker ran it.
        raise ValueError(f"{plan.file}: save: full needs the cases run on this machine "
                         "(no Dask client); use save: summary on a cluster")
    _distributed()
    client, own = _connect(client)
    try:
        if output is None:
            rows, _, _ = _run_on_client(plan, client, None, chunk_size, progress)
            return _frame(plan, rows)
        try:
            journal = core.SweepJournal(plan, output, restart)
        except core.SweepChanged as e:
            raise _in_python_words(e) from None
        except RuntimeError as e:
            raise SweepOutputError(str(e)) from e
        if write_cases:
            _write_case_files(plan, output, journal.pending())
        _, threads, wall = _run_on_client(plan, client, journal, chunk_size, progress)
        _write_tables(journal, threads, wall)
    finally:
        if own:
            client.close()
    return _read_cases(os.path.join(output, "cases.csv"))


# ---------------------------------------------------------------------------------------
# The command (`multilift sweep --scheduler` runs it)


def _duration_text(s):
    if s < 60:
        return f"{s:.0f}s"
    if s < 3600:
        return f"{int(s) // 60}m{int(s) % 60:02d}s"
    return f"{int(s) // 3600}h{int(s) % 3600 // 60:02d}m"


class _ProgressLine:
    """"[ 42%] 84 of 200 cases, 3 failed, 1m12s left" on a terminal, as the CLI draws it."""

    def __init__(self, resumed, stream=sys.stderr):
        self.stream = stream
        self.tty = stream.isatty()
        self.resumed = resumed
        self.last = 0.0
        self.drawn = False

    def update(self, done, total, failed, elapsed):
        if not self.tty:
            return
        now = time.monotonic()
        if done < total and now - self.last < 0.25:
            return
        self.last = now
        ran = done - self.resumed
        left = 0.0 if ran <= 0 else elapsed / ran * (total - done)
        self.stream.write(f"\r[{int(100 * done / max(total, 1)):3d}%] {done} of {total} "
                          f"cases, {failed} failed, {_duration_text(left)} left   ")
        self.stream.flush()
        self.drawn = True

    def end(self):
        if self.drawn:
            self.stream.write("\n")
            self.stream.flush()
        self.drawn = False


def _say(text):
    print(text, file=sys.stderr, flush=True)


def _address_problem(address):
    """Why `address` is not the address of a Dask scheduler (None when it is one): the
    scheme must be one distributed knows and a TCP-like address needs host:port. Checked
    before anything is written; a well-formed address that nothing answers is found by
    connecting."""
    if not address.strip():
        return "an empty address"
    from distributed.comm import get_address_host_port, parse_address
    from distributed.comm.registry import get_backend
    try:
        scheme, _ = parse_address(address)
        get_backend(scheme)
        if scheme in ("tcp", "tls", "ws", "wss"):
            _, port = get_address_host_port(address)
            if not 0 < port < 65536:
                return f"port {port} is not from 1 to 65535"
    except (ValueError, TypeError) as e:
        return str(e)
    return None


class _WaitingForWorkers:
    """A thread that says every WAITING_MESSAGE_SECONDS on stderr that the cluster has no
    worker, while it has none and cases are pending."""

    def __init__(self, client, address, pending):
        self.client, self.address, self.pending = client, address, pending
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._watch, name="multilift-sweep-wait",
                                       daemon=True)

    def _workers(self):
        try:
            return len(self.client.scheduler_info().get("workers", {}))
        except Exception:  # the scheduler is gone: the sweep itself reports that
            return None

    def _watch(self):
        while True:
            if self._workers() == 0:
                _say(f"multilift: waiting for Dask workers: the scheduler at {self.address} has "
                     f"none ({self.pending()} cases pending; start workers with "
                     f"'dask worker {self.address}', or Ctrl-C to stop)")
            if self.stop.wait(WAITING_MESSAGE_SECONDS):
                return

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.stop.set()
        self.thread.join(timeout=5)


def _quiet_distributed():
    """After the command said in one line that the cluster was lost, the client's
    attempts to reconnect would log a traceback each (about 75 lines) while it closes."""
    import logging
    # distributed gives its loggers levels of their own (distributed.client, ...): all
    # logging of the process is switched off, which is about to end.
    logging.disable(logging.CRITICAL)


def _no_closed_connection_tracebacks():
    """A lost scheduler is said by the command in one line. distributed's background
    sender logs the closed connection with a traceback first, from its own thread, before
    the sweep has seen the loss and switched logging off (_quiet_distributed): that record
    alone is dropped, so that the one line is all that is said."""
    import logging
    from distributed.comm.core import CommClosedError

    class _DropClosedConnection(logging.Filter):
        def filter(self, record):
            return not (record.exc_info and isinstance(record.exc_info[1], CommClosedError))

    logging.getLogger("distributed.batched").addFilter(_DropClosedConnection())


def _stop_on_sigterm(signum, frame):
    raise KeyboardInterrupt


def main(argv=None):
    """The command line; returns the exit status: 0 done, 1 the scheduler cannot be
    reached or the cluster cannot run the cases, 2 a bad sweep file, a --scheduler that is
    not an address, or a journal of another sweep, 3 the output folder cannot be written,
    130 interrupted (the journal is kept, the same command resumes)."""
    ap = argparse.ArgumentParser(
        prog="python3 -m multilift.sweep",
        description="Run the cases of a sweep file on a Dask cluster into a folder "
                    "(journal.csv, cases.csv, sweep.json); run again, it resumes.")
    ap.add_argument("sweep_file", help="the sweep file (YAML)")
    ap.add_argument("-o", "--output", metavar="DIR",
                    help="the output folder (default: results/sweeps/<name>)")
    ap.add_argument("--scheduler", required=True, metavar="ADDRESS",
                    help="the Dask scheduler, e.g. tcp://host:8786")
    ap.add_argument("--restart", action="store_true",
                    help="discard the cases already in the folder's journal")
    ap.add_argument("--write-cases", action="store_true",
                    help="also write DIR/cases/<case>.yaml, each case's resolved scenario")
    ap.add_argument("--check-address", action="store_true",
                    help="only check that --scheduler is a Dask address (exit 0, or 2 with "
                         "the reason) and write nothing; `multilift sweep` asks this before "
                         "it makes the output folder")
    ap.add_argument("--chunk-size", type=int, metavar="N",
                    help=f"cases per Dask task (default: about {CHUNKS_PER_THREAD} tasks per "
                         f"worker thread, at most {MAX_CHUNK})")
    args = ap.parse_args(argv)
    if args.chunk_size is not None and args.chunk_size < 1:
        ap.error("--chunk-size must be at least 1")
    try:
        bad_address = _address_problem(args.scheduler)
    except ImportError as e:
        _say(f"multilift: error: --scheduler: {e} (apt-get install python3-distributed)")
        return 2
    if bad_address is not None:
        _say(f"multilift: error: --scheduler {args.scheduler!r} is not the address of a Dask "
             f"scheduler ({bad_address}); expected e.g. tcp://host:8786")
        return 2
    if args.check_address:
        return 0

    try:
        core = _core()
    except ImportError as e:
        _say(f"multilift: error: the compiled module multilift._multilift is missing: {e}")
        return 2
    try:
        plan = core.SweepPlan.load(args.sweep_file)
    except core.ScenarioError as e:
        _say(f"multilift: error: {e}")
        return 2
    except Exception as e:
        _say(f"multilift: error: {args.sweep_file}: {e}")
        return 2
    if plan.save == "full":
        _say(f"multilift: error: {plan.file}: save: full needs the cases run on this "
             "machine (without --scheduler); use save: summary on a cluster")
        return 2
    out = args.output or os.path.join("results", "sweeps", plan.name)
    try:
        distributed = _distributed()
    except ImportError as e:
        _say(f"multilift: error: --scheduler: {e}")
        return 2

    try:
        journal = core.SweepJournal(plan, out, args.restart)
    except core.SweepChanged as e:
        _say(f"multilift: error: {e}")
        return 2
    except Exception as e:
        _say(f"multilift: error: {e}")
        return 3

    try:
        # The timeout is distributed.comm.timeouts.connect (DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT).
        client = distributed.Client(args.scheduler)
        _no_closed_connection_tracebacks()
    except Exception as e:
        _say(f"multilift: error: cannot connect to the Dask scheduler at {args.scheduler}: "
             f"{type(e).__name__}: {e}")
        return 1

    total = len(plan)
    resumed = journal.resumed
    line = _ProgressLine(resumed)
    previous = signal.signal(signal.SIGTERM, _stop_on_sigterm)
    try:
        if args.write_cases:
            _write_case_files(plan, out, journal.pending())
        if line.tty:
            threads = sum(client.nthreads().values())
            _say(f"multilift: sweep {plan.name}: {total} cases on {threads} threads of "
                 f"{args.scheduler} into {out}")
        with _WaitingForWorkers(client, args.scheduler,
                                lambda: total - journal.finished_count()):
            _, threads, wall = _run_on_client(plan, client, journal, args.chunk_size,
                                              line.update)
        ok = _write_tables(journal, threads, wall)
    except KeyboardInterrupt:
        line.end()
        _say(f"multilift: interrupted after {journal.finished_count()} of {total} cases; "
             "the same command resumes the sweep")
        return 130
    except SweepOutputError as e:
        line.end()
        _say(f"multilift: error: {e}")
        return 3
    except core.SweepChanged as e:
        line.end()
        _say(f"multilift: error: {e}")
        return 2
    except (SweepClusterError, OSError) as e:
        line.end()
        _quiet_distributed()
        _say(f"multilift: error: the Dask cluster at {args.scheduler}: {e}; "
             f"{journal.finished_count()} of {total} cases are in the journal, the same "
             "command resumes the sweep")
        return 1
    finally:
        signal.signal(signal.SIGTERM, previous)
        try:
            client.close()
        except Exception:  # the scheduler is gone already
            pass
    line.end()
    if resumed > 0:
        _say(f"multilift: resumed: {resumed} of {total} cases were in the journal")
    _say(f"multilift: {ok} of {total} cases ok, {total - ok} failed "
         f"({out}/sweep.json has the failures by kind)")
    return 0


class _SweepModule(types.ModuleType):
    """multilift.sweep: this module, which called is its function sweep()."""

    def __call__(self, *args, **kwargs):
        return sweep(*args, **kwargs)

    @property
    def __signature__(self):
        import inspect
        return inspect.signature(sweep)


if __name__ == "__main__":
    # The functions the workers run must be those of multilift.sweep, not of __main__
    # (which a worker cannot import).
    from multilift.sweep import main as _main
    sys.exit(_main())
else:
    sys.modules[__name__].__class__ = _SweepModule
