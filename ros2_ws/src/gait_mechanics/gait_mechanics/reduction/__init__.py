"""
The reduction pipeline of Chapters 3-5.

:func:`reduce` maps a description to a :class:`ReducedModel`.

Modules: :mod:`.kinematics` (reduced mass matrix and constraints at g = e), :mod:`.core`
(classification, connection, height functions), :mod:`.momentum` (momentum evolution and
scaled momentum).
"""

from gait_mechanics.reduction.core import SYSTEM_TYPES, ReducedModel, base_pairs, reduce

__all__ = ['SYSTEM_TYPES', 'ReducedModel', 'base_pairs', 'reduce']
