"""multilift: n quadrotors carrying a point-mass load on rigid links.

Pure-Python modules for reading run folders and drawing figures and replay pages.
Submodules are imported on first use, so importing the package itself is cheap and
never loads numpy, matplotlib or a compiled extension:

    from multilift import runio      # read DIR/trajectory.csv and DIR/summary.json
    from multilift import figures    # make_figures(run_dir)
    from multilift import replay     # write_replay(run_dir, template_path)
    from multilift import index      # write_index(results_dir)
"""

import importlib

__all__ = ["runio", "figures", "replay", "index", "report"]


def __getattr__(name):
    if name in __all__:
        module = importlib.import_module("." + name, __name__)
        globals()[name] = module
        return module
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
