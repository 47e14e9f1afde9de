"""
The ``twin`` section of a robot file: which digital twin the mock bridge runs, and its physics.

The section says how the robot is simulated when the mock bridge stands in for it (a ``mock``
robot, or any robot under ``gaitctl up --mock``); the serial bridge ignores it. Schema::

    twin: mujoco                       # short form: the model only
    twin:
      model: reduced | mujoco          (default reduced: the reduced equations, eqs. 5.7-5.9)
      # mujoco only (gait_mechanics.physics: a multibody model built from the description):
      friction: 10.0                   (wheel/floor Coulomb coefficient, > 0; the default
                                        approximates no-slip, docs/physics.md)
      timestep: 0.001                  (physics step, s, in (0, 0.01])
      servo_bandwidth: 250.0           (servo natural frequency, rad/s; default 0.25 / timestep)

The mock bridge's ``twin`` parameter overrides ``model``. Errors name the key path, e.g.
``twin.friction: must be > 0, got -1.`` (:mod:`gait_common.validation`'s helpers).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from gait_common.text import brief
from gait_common.validation import fail, Section

__all__ = ['MAX_FRICTION', 'MAX_TIMESTEP', 'TWIN_MODELS', 'TwinSettings', 'parse_twin',
           'twin_model']

#: The twins the mock bridge can run: the reduced equations, or MuJoCo.
TWIN_MODELS: tuple[str, ...] = ('reduced', 'mujoco')
#: Largest physics step (s): MuJoCo's contacts at twice the step lose the no-slip limit.
MAX_TIMESTEP = 0.01
#: Largest friction coefficient (far above any tyre; the no-slip limit is reached near 10).
MAX_FRICTION = 1e3
#: Largest servo bandwidth, rad/s.
MAX_BANDWIDTH = 1e6

_KEYS = frozenset({'model', 'friction', 'timestep', 'servo_bandwidth'})


@dataclass(frozen=True)
class TwinSettings:
    """The validated ``twin`` section (defaults: the reduced twin, no-slip-like friction)."""

    model: str = 'reduced'
    friction: float = 10.0
    timestep: float = 1e-3
    servo_bandwidth: float | None = None


def twin_model(value: Any, key: str = 'twin.model') -> str:
    """Return a twin model name, or raise naming ``key`` and the known models."""
    if not isinstance(value, str) or value not in TWIN_MODELS:
        raise fail(key, f'unknown twin {brief(value)}; expected one of '
                   f'{", ".join(TWIN_MODELS)}')
    return value


def parse_twin(top: Section) -> TwinSettings:
    """Read the optional ``twin`` section of a robot file (a model name or a mapping)."""
    raw = top.raw('twin', None)
    if isinstance(raw, str):
        return TwinSettings(model=twin_model(raw, top.key('twin')))
    twin = top.section('twin', _KEYS)
    defaults = TwinSettings()
    model = twin_model(twin.raw('model', defaults.model), twin.key('model'))
    friction = twin.number('friction', defaults.friction, positive=True)
    if friction > MAX_FRICTION:
        raise fail(twin.key('friction'), f'must be at most {MAX_FRICTION:g}, got {friction:g}')
    timestep = twin.number('timestep', defaults.timestep, positive=True)
    if timestep > MAX_TIMESTEP:
        raise fail(twin.key('timestep'), f'must be at most {MAX_TIMESTEP:g} s, got '
                   f'{timestep:g}')
    bandwidth = None
    if twin.raw('servo_bandwidth', None) is not None:
        bandwidth = twin.number('servo_bandwidth', positive=True)
        if bandwidth > MAX_BANDWIDTH:
            raise fail(twin.key('servo_bandwidth'), f'must be at most {MAX_BANDWIDTH:g} '
                       f'rad/s, got {bandwidth:g}')
    return TwinSettings(model, friction, timestep, bandwidth)
