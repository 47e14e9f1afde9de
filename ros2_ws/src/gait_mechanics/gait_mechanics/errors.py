"""
Error classes of the gait_mechanics core.

One class per subsystem: :class:`ModelError` for system descriptions, the reduction, the
compiled models and their inputs; :class:`GaitError` for gaits and their evaluation.  Both
derive from :class:`ValueError`, so callers that validate input can catch either.  Messages
name the offending argument and quote its value.
"""

from __future__ import annotations

__all__ = ['GaitError', 'ModelError']


class ModelError(ValueError):
    """Raise for a bad system description, model parameter or shape, or a singular shape."""


class GaitError(ValueError):
    """Raise for a bad gait definition, gait parameter or gait evaluation request."""
