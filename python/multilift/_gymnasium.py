"""What Env and VectorEnv take from gymnasium where it can be imported (it is optional,
not a Debian 12 package; its Box is taken in spaces.py): their base classes, gymnasium.Env
and gymnasium.vector.VectorEnv, so that gymnasium's env_checker and its wrappers, which
test isinstance, take them; and the value of VectorEnv.metadata["autoreset_mode"],
gymnasium's AutoresetMode.NEXT_STEP from gymnasium 1.1 on (its vector wrappers compare
against the enum), else the string "next_step". Without gymnasium the bases are object.
"""

from __future__ import annotations

try:  # pragma: no cover - depends on the machine
    import gymnasium as _gym
    import gymnasium.vector as _gym_vector
except ImportError:  # gymnasium is optional
    _gym = _gym_vector = None

EnvBase = getattr(_gym, "Env", object)
VectorEnvBase = getattr(_gym_vector, "VectorEnv", object)
_modes = getattr(_gym_vector, "AutoresetMode", None)
NEXT_STEP = _modes.NEXT_STEP if _modes is not None else "next_step"
