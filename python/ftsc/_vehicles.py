"""The vehicles of the stepping objects (:mod:`ftsc.controller`,
:mod:`ftsc.plant`, :mod:`ftsc.recorder`; docs/loop.md): one scenario per
vehicle, and per-vehicle arrays in two forms — ``(w,)`` for a single vehicle,
``(n, w)`` for ``n`` vehicles (one row each)."""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np

from .errors import ConfigError, quote
from .scenario import Scenario, ScenarioLike, as_scenario

#: One scenario per vehicle: a list, a tuple or any other sequence but a string.
Vehicles = Sequence[ScenarioLike]

__all__ = ["MAX_THREADS", "control_period", "count", "real_array", "rows", "scalars", "threads", "vehicle_scenarios"]

#: The most threads a stepping object may start.
MAX_THREADS = 1024


def count(n: Any) -> int:
    """`n` as a number of vehicles (an integer >= 1)."""
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
        raise ConfigError(f"n = {n!r}: the number of vehicles must be an integer >= 1")
    return int(n)


def threads(value: Any) -> int:
    """`value` as the core's thread count: 1 (the caller's thread), 0 (all cores)
    or up to :data:`MAX_THREADS`."""
    # typeshed's numbers.Integral has __le__/__lt__ but no __ge__, so `0 <= value` is refused; ints and
    # numpy integers compare with ints
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not 0 <= value <= MAX_THREADS:  # type: ignore[operator]
        raise ConfigError(f"threads = {value!r}: must be an integer in [0, {MAX_THREADS}] (0: all cores)")
    return int(value)


def vehicle_scenarios(scenario: ScenarioLike | Vehicles, n: int | None) -> tuple[list[Scenario], bool]:
    """One :class:`Scenario` per vehicle, and whether the caller asked for ``n``
    vehicles (a sequence, or ``n > 1``) rather than a single one.

    Parameters
    ----------
    scenario : scenario or sequence of scenarios
        Anything :func:`ftsc.simulate` takes, used for every vehicle; or one
        scenario per vehicle in a list, a tuple or any sequence but a string
        (the same structure, values may differ).
    n : int, optional
        The number of vehicles: 1 by default, the sequence's length for one.
    """
    if isinstance(scenario, Sequence) and not isinstance(scenario, (str, bytes)):
        if not scenario:
            raise ConfigError("scenario = []: give at least one scenario (one per vehicle)")
        scs = [as_scenario(s) for s in scenario]
        if n is not None and count(n) != len(scs):
            raise ConfigError(f"n = {n!r}: must be the number of scenarios given ({len(scs)}) or left out")
        return scs, True
    sc = as_scenario(scenario)
    k = 1 if n is None else count(n)
    return [sc] * k, k > 1


def control_period(sc: Scenario) -> float | None:
    """The scenario's control period ``m dt`` (docs/semantics.md §18), or None in
    continuous mode."""
    rate = float(sc["simulation.control_rate"])
    if rate <= 0.0:
        return None
    dt = float(sc["simulation.dt"])
    return round(1.0 / (rate * dt)) * dt


def real_array(name: str, value: Any) -> np.ndarray:
    """`value` as a C-contiguous float64 array, or a ConfigError naming `name`:
    not numbers, or complex ones (whose imaginary part the cast would drop)."""
    try:
        # a list's or a scalar's dtype shows whether it holds a complex number
        a = value if isinstance(value, np.ndarray) else np.asarray(value)
        if a.dtype.kind == "c":
            # the cast to float64 would drop the imaginary part with only a ComplexWarning
            raise ConfigError(f"{name} = {quote(value)}: must be real numbers, not complex ({a.dtype})")
        return np.ascontiguousarray(a, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as e:  # OverflowError: an int beyond float's range
        if isinstance(e, ConfigError):
            raise
        raise ConfigError(f"{name} = {quote(value)}: must be an array of numbers ({e})") from None


def rows(name: str, value: Any, n: int, width: int) -> tuple[np.ndarray, bool]:
    """`value` as C-contiguous float64 rows of `width` numbers, one per vehicle,
    and whether it came with the vehicle axis: ``(width,)`` for a single vehicle
    (``n = 1``) or ``(n, width)``. Anything else raises a :class:`ConfigError`
    naming `name`. (Finiteness is the core's to check.)"""
    a = real_array(name, value)
    if a.ndim == 2 and a.shape == (n, width):
        return a, True
    if a.ndim == 1 and n == 1 and a.shape[0] == width:
        return a, False
    want = f"({width},) or (1, {width})" if n == 1 else f"({n}, {width}), one row per vehicle"
    raise ConfigError(f"{name} = array of shape {a.shape}: must have shape {want}")


def scalars(name: str, value: Any, n: int) -> tuple[np.ndarray, bool]:
    """`value` as one number per vehicle, ``(n,)`` float64: a scalar for a single
    vehicle, or ``(n,)``; and whether it came with the vehicle axis."""
    a = real_array(name, value)
    if a.ndim == 1 and a.shape == (n,):
        return a, True
    if a.ndim == 0 and n == 1:
        return a.reshape(1), False
    want = "a number or (1,)" if n == 1 else f"({n},), one per vehicle"
    raise ConfigError(f"{name} = array of shape {a.shape}: must be {want}")
