"""Exceptions raised by ftsc (the Rust core raises these same classes)."""

from __future__ import annotations

from typing import Any


class FtscError(Exception):
    """Base class of every ftsc error."""


class ConfigError(FtscError, ValueError):
    """A scenario field is unknown, of the wrong type, or outside what is allowed.

    The message names the field path, the value and the rule, e.g.
    ``controller.position.p = 6: p and r must be odd integers with p > r > 0``.
    """


class DivergenceError(FtscError, RuntimeError):
    """A run whose state became non-finite.

    Attributes: ``t`` (time of the first non-finite state, s), ``state`` (that
    plant state ``P, η, Ṗ, η̇``) and ``result`` (a :class:`ftsc.SimResult` with
    everything recorded before, ``success = False``).
    """

    def __init__(self, message: str, t: float = float("nan"), state: Any = None, partial: Any = None):
        super().__init__(message)
        self.message = message
        self.t = t
        self.state = state
        self.partial = partial
        self.result = None

    def __str__(self) -> str:
        return self.message

    def __reduce__(self):
        return (type(self), (self.message, self.t, self.state, self.partial))


class NumericalWarning(UserWarning):
    """A run finished, but its RK4 step or control period does not resolve a fast
    mode of its scenario (the command filter, an observer, the motor lag), so its
    numbers are doubtful; the message names the field that sets the mode and the
    step to use instead (docs/semantics.md §25)."""
