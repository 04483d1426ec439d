"""``ftsc.simulate``: one closed-loop run of a scenario in the Rust core."""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import Any

from . import _core
from .errors import ConfigError, DivergenceError, NumericalWarning, closest
from .result import SimResult
from .scenario import Scenario, ScenarioLike, as_scenario

__all__ = ["simulate"]


#: simulate's own keywords, which a misspelt keyword is closer to than to a field
_KEYWORDS = ("scenario", "overrides")


def _misspelt_keyword(sc: Scenario, kwargs: Mapping[str, Any]) -> ConfigError | None:
    """When the scenario refused the keywords: one that is no table of `sc` and
    closer to one of simulate's own than to any table (``overides=``) is a
    misspelt keyword, said as such rather than as the table it is near."""
    tables = list(sc.to_dict())
    for key in kwargs:
        if "__" in key or key in tables:
            continue
        near = closest(key, [*_KEYWORDS, *tables])
        if near in _KEYWORDS:
            return ConfigError(
                f"{key}=: simulate() has no such keyword, and the scenario no such table; did you mean {near!r}? "
                f"(keywords: {', '.join(_KEYWORDS)}; fields as keywords use __ for the dots)"
            )
    return None


def simulate(scenario: ScenarioLike = "case1", overrides: Mapping[str, Any] | None = None, **kwargs: Any) -> SimResult:
    """Runs `scenario` in the Rust core and returns a :class:`SimResult`.

    Parameters
    ----------
    scenario : str, path, dict or Scenario
        A built-in name (``"case1"``, ``"case1-tsmc"``, ``"case2"``, ``"case2-do"``,
        …; see :func:`ftsc.scenarios`), a path to a TOML file, a
        :class:`ftsc.Scenario` or a dict of the same shape as the TOML.
    overrides : mapping, optional
        Fields changed by path, ``{"controller.position.alpha": 2.0}``.
    **kwargs
        The same as keyword arguments, with ``__`` for the dots
        (``controller__position__alpha=2.0``).

    Returns
    -------
    SimResult
        The recorded signals (numpy arrays, time first), the metrics of
        docs/semantics.md §12 and the resolved scenario.

    Raises
    ------
    ConfigError
        For a bad scenario or override, naming the field, the value and the rule.
    DivergenceError
        When the state turns non-finite or exceeds 1e12 (docs/semantics.md §21),
        with ``.t``, ``.state`` and the partial ``.result``.
    KeyboardInterrupt
        Ctrl-C stops a long run within a fraction of a second.

    Warns
    -----
    NumericalWarning
        When the step does not resolve a fast mode of the scenario
        (docs/semantics.md §25): the run succeeds, with ``result.warning`` set.

    Examples
    --------
    >>> import ftsc
    >>> res = ftsc.simulate("case1", simulation__duration=3.0)
    >>> float(res.t[-1]), res.position.shape
    (3.0, (3001, 3))
    >>> bool(res.success)
    True
    """
    sc = as_scenario(scenario)
    if overrides or kwargs:
        try:
            sc = sc.replace(overrides, **kwargs)
        except ConfigError:
            better = _misspelt_keyword(sc, kwargs)
            if better is None:
                raise
            raise better from None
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
