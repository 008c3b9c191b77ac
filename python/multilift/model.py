"""The pieces alone: the equations of motion at one instant, the initial state, and the
control law by itself (no loop, no zero-order hold)."""

from __future__ import annotations

from . import _multilift as _core
from .scenario import as_scenario


class Model:
    """Physical parameters of a scenario: n, m_y, g, total_mass, m (n,), l (n,),
    J (n, 3, 3); dynamics(state, inputs) as the function `dynamics`."""

    def __init__(self, scenario):
        self._scenario = as_scenario(scenario)
        self._model = _core.Model(self._scenario._compile())

    def __getattr__(self, key):
        if key in ("n", "m_y", "g", "total_mass", "m", "l", "J"):
            return getattr(self._model, key)
        raise AttributeError(key)

    def dynamics(self, state, inputs=None):
        return dynamics(self, state, inputs)

    def __repr__(self):
        return f"<multilift.Model n={self.n}, m_y={self.m_y}, g={self.g}>"


def initial_state(scenario):
    """The scenario's initial state as a dict of numpy arrays (see Simulator.state)."""
    return _core.initial_state(as_scenario(scenario)._compile())


def dynamics(model, state, inputs=None):
    """The equations of motion (5)-(7) at one instant.

    model: a Model, or anything load_scenario accepts. state: dict with any of
    y, y_dot (3,), q, omega, Omega (n, 3), R (n, 3, 3); missing entries take the
    scenario's initial values. inputs: dict with any of f (n,), M (n, 3) (body frame),
    u (n, 3) (thrust force vectors: the simplified model; f is then ignored),
    F_ext_load (3,), F_ext (n, 3); missing entries are zero. Returns a dict of new
    arrays: y_ddot (3,), omega_dot (n, 3), Omega_dot (n, 3), tension (n,), x (n, 3)
    vehicle positions, and floats kinetic, potential, energy, power.
    """
    m = model if isinstance(model, Model) else Model(model)
    full = initial_state(m._scenario)
    full.update(state or {})
    return m._model.dynamics(full, dict(inputs or {}))


class Controller:
    """The scenario's control law alone (no loop, no zero-order hold).

    compute(state, t) -> (f (n,), M (n, 3)): the inputs the law gives at (t, state); for
    an open-loop scenario, its constant inputs. details(state, t) -> dict of every
    quantity of the law (y_d, e_y, e_ydot, F_d (3,); q_d, omega_d, omega_d_dot, e_q,
    e_omega, mu, u, Omega_c, Omega_c_dot, e_R, e_Omega, M (n, 3); R_c (n, 3, 3); f, psi
    (n,) with psi in degrees). `state` entries missing from the dict take the scenario's
    initial values. A singularity of the law raises SimulationError.
    """

    def __init__(self, scenario):
        self.scenario = as_scenario(scenario)
        self._c = _core.Controller(self.scenario._compile())
        self.type = self._c.type
        self.n = self._c.n

    def compute(self, state, t=0.0):
        return self._c.compute(dict(state), float(t))

    def details(self, state, t=0.0):
        return self._c.details(dict(state), float(t))

    def __repr__(self):
        return f"<multilift.Controller {self.type}, n={self.n}>"


def controller(scenario):
    """The Controller of a scenario (a Scenario, a path or a dict)."""
    return Controller(scenario)
