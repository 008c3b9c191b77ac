"""Desired load trajectories y_d(t) from Python: evaluate a scenario's reference, or write
one in Python that drives a run (docs/references.md).

    r = multilift.reference("scenarios/paper-relative-n4.yaml")
    r.evaluate(1.0, 6)            # (7, 3): y_d(1), its derivatives 1..6

    class Line(multilift.Reference):
        def evaluate(self, t, order):
            d = np.zeros((order + 1, 3))
            d[0] = [0.1 * t, 0, 0]
            if order >= 1:
                d[1] = [0.1, 0, 0]
            return d

    multilift.run(scenario, reference=Line())
"""

from __future__ import annotations

import math
import operator

from . import _multilift as _core
from .scenario import as_scenario

MAX_ORDER = 6


def _order(order):
    try:
        k = operator.index(order)
    except TypeError:
        raise TypeError(f"order: expected an integer 0..{MAX_ORDER}, got {order!r}") from None
    if not 0 <= k <= MAX_ORDER:
        raise ValueError(f"order: expected 0..{MAX_ORDER}, got {k}")
    return k


class Reference:
    """A reference written in Python. Override evaluate(t, order), returning an array of
    shape (order + 1, 3): y_d(t) and its time derivatives 1..order [m, m/s, ...], in the
    paper's frame (e3 down). The exact feedforward asks for order 6 at every evaluation
    of the law (four per step with rk4/rkmk4), so the derivatives must be exact and the
    curve smooth to order 6. Give an instance to multilift.run(..., reference=) or
    multilift.Simulator(..., reference=): it replaces the scenario's reference. Each call
    takes the GIL; an exception, a wrong shape or a non-finite entry fails the step
    that asked (the run's error names it)."""

    max_order = MAX_ORDER

    def evaluate(self, t, order):  # pragma: no cover - the subclass's job
        raise NotImplementedError("a multilift.Reference subclass defines evaluate(t, order)")


class ScenarioReference:
    """A scenario's reference, evaluated by the C++ core."""

    max_order = MAX_ORDER

    def __init__(self, compiled):
        self._r = compiled

    def evaluate(self, t, order=MAX_ORDER):
        """y_d(t) and its derivatives 1..order, an array (order + 1, 3)."""
        t = float(t)
        if not math.isfinite(t):
            raise ValueError(f"t: expected a finite time, got {t}")
        return self._r.evaluate(t, _order(order))


def reference(scenario):
    """The reference of a scenario (a Scenario, a path or a dict)."""
    return ScenarioReference(_core.reference(as_scenario(scenario)._compile()))
