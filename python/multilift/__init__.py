"""multilift: n quadrotors carrying a point-mass load on rigid links.

Modules by job: scenario (Scenario objects), result (run, run_many and their arrays),
simulator (stepping), env and vector_env (gymnasium-conformant environments, with
spaces, render and env_checker), model (the dynamics and the control law
alone), plotting; and pure-Python modules for reading run folders and drawing figures
and replay pages. Submodules are imported on first use, so importing the package itself
is cheap and never loads numpy, matplotlib or a compiled extension:

    from multilift import runio      # read DIR/trajectory.csv and DIR/summary.json
    from multilift import figures    # make_figures(run_dir)
    from multilift import replay     # write_replay(run_dir, template_path)
    from multilift import index      # write_index(results_dir)

The simulator itself (the C++ core, through the compiled module multilift._multilift)
is used through the names below, also loaded on first use (docs/python.md):

    import multilift
    s = multilift.load_scenario("scenarios/paper-relative-n4.yaml")
    r = multilift.run(s)
    multilift.plot(r, "figures")

The compiled module is built into <build>/python/multilift/; with
PYTHONPATH=<repo>/python:<build>/python both folders make up this package.
"""

import importlib
import os
import pkgutil

__all__ = ["runio", "figures", "replay", "index", "report"]

# The simulator's API, one module per job (each imports numpy and the compiled module);
# every name is loaded on first use.
_API = {
    "load_scenario": "scenario", "parse_scenario": "scenario", "Scenario": "scenario",
    "schema": "scenario",
    "ScenarioError": "_errors", "SimulationError": "_errors",
    "run": "result", "Result": "result", "Outcome": "result", "run_many": "result",
    "Simulator": "simulator",
    "Reference": "references", "reference": "references",
    "Env": "env", "VectorEnv": "vector_env",
    "check_env": "env_checker", "check_vector_env": "env_checker",
    "Model": "model", "dynamics": "model", "initial_state": "model", "controller": "model",
    "Controller": "model",
    "plot": "plotting",
    "sweep": "sweep", "SweepPlan": "_multilift", "SweepChanged": "_errors",
    "SweepOutputError": "sweep", "SweepClusterError": "sweep",
}

# Every folder multilift/ on sys.path joins the package (the build tree holds the compiled
# module); without one, the default build folder <repo>/build/python/multilift, or
# $MULTILIFT_BUILD_DIR/python/multilift, is used.
__path__ = pkgutil.extend_path(__path__, __name__)
if len(__path__) == 1:
    for _build in (os.environ.get("MULTILIFT_BUILD_DIR"),
                   os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
                       os.path.abspath(__file__)))), "build")):
        if _build and os.path.isdir(os.path.join(_build, "python", "multilift")):
            __path__.append(os.path.join(_build, "python", "multilift"))
            break


def __getattr__(name):
    if name in __all__:
        module = importlib.import_module("." + name, __name__)
        globals()[name] = module
        return module
    if name in _API:
        module = importlib.import_module("." + _API[name], __name__)
        # A name that is its module's own (sweep) is the module, which is callable: the
        # import system binds multilift.sweep to the module whenever it is imported.
        value = module if _API[name] == name else getattr(module, name)
        globals()[name] = value
        return value
    if name == "version":
        value = importlib.import_module("._multilift", __name__).version
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + __all__ + list(_API) + ["version"])
