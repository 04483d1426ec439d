"""``ftsc.simulate``: one closed-loop run of a scenario in the Rust core."""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import Any

from . import _core
from .errors import DivergenceError, NumericalWarning
from .result import SimResult
from .scenario import ScenarioLike, as_scenario

__all__ = ["simulate"]


def simulate(scenario: ScenarioLike = "case1", overrides: Mapping[str, Any] | None = None, **kwargs: Any) -> SimResult:
    """Runs `scenario` and returns a :class:`SimResult`.

    `scenario` is a built-in name (``"case1"``, ``"case1-tsmc"``, ``"case2"``,
    ``"case2-do"``; see :func:`ftsc.scenarios`), a path to a TOML file, a
    :class:`ftsc.Scenario` or a dict of the same shape as the TOML. Fields change
    by path, as ``overrides={"controller.position.alpha": 2.0}`` or as keyword
    arguments with ``__`` for the dots (``controller__position__alpha=2.0``).

    Raises :class:`ftsc.ConfigError` for a bad scenario and
    :class:`ftsc.DivergenceError` (with ``.result``, ``.t``, ``.state``) when the
    state turns non-finite. A run whose step does not resolve a fast mode of the
    scenario (docs/semantics.md §25) succeeds with ``result.warning`` set and an
    :class:`ftsc.NumericalWarning`; Ctrl-C stops a long run within a fraction of
    a second (``KeyboardInterrupt``).
    """
    sc = as_scenario(scenario)
    if overrides or kwargs:
        sc = sc.replace(overrides, **kwargs)
    try:
        raw = _core.simulate(sc.to_json())
    except DivergenceError as e:
        if e.partial is not None:
            e.result = SimResult._from_core(e.partial, sc, success=False, message=e.message)
        raise
    result = SimResult._from_core(raw, sc)
    if result.warning:
        warnings.warn(f"{sc.name}: {result.warning}", NumericalWarning, stacklevel=2)
    return result
