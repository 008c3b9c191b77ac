"""The exceptions of the package that come from the compiled module."""

from . import _multilift as _core

ScenarioError = _core.ScenarioError
"""A rejected scenario (a ValueError): str(e) is "FILE:LINE: KEY: MESSAGE", exactly as the
CLI prints it; e.file, e.line (0 when unknown), e.key and e.message give the parts."""

SimulationError = _core.SimulationError
"""A step of a Simulator that could not be taken (a RuntimeError): a singularity of the
control law or a state that stopped being finite; the message names the time."""

SweepChanged = _core.SweepChanged
"""A sweep's output folder holds the journal of another version of the sweep (a
RuntimeError): multilift.sweep(..., restart=True) starts it again."""
