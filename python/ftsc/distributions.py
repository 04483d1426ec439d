"""The distribution language of Monte Carlo batches: :class:`Distribution` and its
constructors, the string and table forms of scenario files, and the list of
variations the core takes.

Written three ways, the same distribution:

- in Python, ``ftsc.uniform(1, 2)``, ``ftsc.normal(0, 1, low=0)``,
  ``ftsc.relative(0.2)``, ``ftsc.choice([5, 7, 9])``;
- as a string, ``"uniform(1, 2)"``, ``"normal(0, 1, low=0)"``,
  ``"relative(0.2)"`` (or ``"relative(±0.2)"``), ``"choice([5, 7, 9])"``;
- as a table, ``{dist = "uniform", low = 1, high = 2}``.

This module checks the syntax and the field paths (an unknown path gets the
closest valid key suggested); the parameters (``low < high``, ``sd > 0``, …) are
checked once, by the core (``_core.check_vary``), against docs/semantics.md §22.
"""

from __future__ import annotations

import ast
import inspect
import json
import math
import numbers
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, cast

from . import _core, schema
from .errors import MESSAGE_LIMIT, ConfigError, did_you_mean, one_line, quote, shorten
from .errors import name as named

__all__ = ["Distribution", "choice", "normal", "parse", "relative", "uniform", "vary_spec"]


#: The longest string form :func:`parse` reads (a long ``choice([...])`` fits).
MAX_SPEC_LENGTH = 100_000


def _real(dist: str, name: str, x: Any) -> float:
    """Parameter `name` of `dist` as a float: a real number (not a bool, not a
    string), small enough for a float; NaN and infinities pass here and are
    refused by :func:`vary_spec`, which says which parameter."""
    if isinstance(x, bool) or not isinstance(x, numbers.Real):
        raise ConfigError(f"{dist}({name} = {quote(x)}): must be a number")
    try:
        return float(x)
    except OverflowError:
        raise ConfigError(f"{dist}({name} = {quote(x)}): too large for a 64-bit float") from None


def _num(x: float) -> str:
    # as the core prints numbers: integral values without a fraction ("2", not "2.0")
    return str(int(x)) if x.is_integer() and abs(x) < 1e16 else repr(x)


@dataclass(frozen=True)
class Distribution:
    """How one scenario field is drawn; build one with :func:`uniform`,
    :func:`normal`, :func:`relative` or :func:`choice` (or :func:`parse` a string
    or table form). ``str()`` gives the string form of scenario files."""

    dist: str
    params: tuple[tuple[str, Any], ...]

    def spec(self) -> dict[str, Any]:
        """The core's JSON form of the distribution.

        Returns
        -------
        dict
            ``{"dist": "uniform", "low": 1.0, "high": 2.0}`` (unset bounds left out).

        Examples
        --------
        >>> uniform(1, 2).spec()
        {'dist': 'uniform', 'low': 1.0, 'high': 2.0}
        """
        d: dict[str, Any] = {"dist": self.dist}
        d.update({k: list(v) if isinstance(v, tuple) else v for k, v in self.params if v is not None})
        return d

    def __str__(self) -> str:
        p = dict(self.params)
        if self.dist == "uniform":
            return f"uniform({_num(p['low'])}, {_num(p['high'])})"
        if self.dist == "relative":
            return f"relative({_num(p['fraction'])})"
        if self.dist == "choice":
            return f"choice([{', '.join(map(_num, p['values']))}])"
        bounds = "".join(f", {k}={_num(p[k])}" for k in ("low", "high") if p.get(k) is not None)
        return f"normal({_num(p['mean'])}, {_num(p['sd'])}{bounds})"


def uniform(low: float, high: float) -> Distribution:
    """Uniform on ``[low, high)``: ``low + (high − low) u`` (docs/semantics.md §22).

    Parameters
    ----------
    low, high : float
        The bounds; the core requires finite ``low < high``.

    Returns
    -------
    Distribution

    Raises
    ------
    ConfigError
        When a bound is not a real number.

    Examples
    --------
    >>> str(uniform(1, 2))
    'uniform(1, 2)'
    """
    return Distribution("uniform", (("low", _real("uniform", "low", low)), ("high", _real("uniform", "high", high))))


def normal(mean: float, sd: float, low: float | None = None, high: float | None = None) -> Distribution:
    """Normal, optionally truncated to ``[low, high]`` (by rejection: redrawn until
    inside, at most 10 000 tries, then the run is ``invalid``).

    Parameters
    ----------
    mean, sd : float
        Mean and standard deviation (``sd > 0``).
    low, high : float, optional
        Truncation bounds; either may be omitted.

    Returns
    -------
    Distribution

    Raises
    ------
    ConfigError
        When a parameter is not a real number.

    Examples
    --------
    >>> str(normal(2, 0.5, low=0))
    'normal(2, 0.5, low=0)'
    """

    def opt(name: str, x: float | None) -> float | None:
        return None if x is None else _real("normal", name, x)

    return Distribution(
        "normal",
        (
            ("mean", _real("normal", "mean", mean)),
            ("sd", _real("normal", "sd", sd)),
            ("low", opt("low", low)),
            ("high", opt("high", high)),
        ),
    )


def relative(fraction: float) -> Distribution:
    """Uniform within ``±fraction`` of the field's nominal value:
    ``nominal · (1 + fraction (2u − 1))``. For a ``plant.*`` field that the
    scenario does not override, the nominal value is ``[vehicle]``'s.

    Parameters
    ----------
    fraction : float
        The half-width, relative to the nominal value (``0 <= fraction < 1``).

    Returns
    -------
    Distribution

    Raises
    ------
    ConfigError
        When `fraction` is not a real number.

    Examples
    --------
    >>> relative(0.2).spec()
    {'dist': 'relative', 'fraction': 0.2}
    """
    return Distribution("relative", (("fraction", _real("relative", "fraction", fraction)),))


def choice(values: Sequence[float]) -> Distribution:
    """One of `values`, each equally likely.

    Parameters
    ----------
    values : sequence of float
        At least one value, in an order (a list, tuple or numpy array: a set's
        order would change with the hash seed, and so would the draws).

    Returns
    -------
    Distribution

    Raises
    ------
    ConfigError
        For a set, a string, a mapping, or a value that is not a real number.

    Examples
    --------
    >>> str(choice([7, 9]))
    'choice([7, 9])'
    """
    ordered = isinstance(values, Sequence) or (type(values).__module__ == "numpy" and hasattr(values, "tolist"))
    if isinstance(values, (str, bytes, bytearray, Mapping)) or not ordered:
        # a set has no order of its own: its draws would change with the hash seed
        raise ConfigError(f"choice(values = {quote(values)}): must be an array of numbers, e.g. choice([5, 7, 9])")
    items = values.tolist() if hasattr(values, "tolist") else list(values)
    return Distribution("choice", (("values", tuple(_real("choice", f"values[{k}]", v) for k, v in enumerate(items))),))


_FACTORIES: dict[str, Callable[..., Distribution]] = {
    "uniform": uniform,
    "normal": normal,
    "relative": relative,
    "choice": choice,
}


class _Unknown(Exception):
    """A distribution name :func:`parse` does not know."""


def parse(field: str, spec: Any) -> Distribution:
    """A :class:`Distribution` from any of its forms.

    Parameters
    ----------
    field : str
        The name used in error messages (``"montecarlo.vary.plant.m"``).
    spec : Distribution, str or mapping
        A distribution, a string such as ``"uniform(1, 2)"``, ``"normal(0, 1, low=0)"``,
        ``"relative(0.2)"`` (or ``"relative(±0.2)"``), ``"choice([5, 7, 9])"``, or a
        table ``{"dist": "uniform", "low": 1, "high": 2}``.

    Returns
    -------
    Distribution

    Raises
    ------
    ConfigError
        For an unknown distribution or a form that does not parse. Parameter values
        are not checked here (see :func:`vary_spec`).

    Examples
    --------
    >>> parse("plant.m", "relative(±0.2)") == relative(0.2)
    True
    >>> parse("plant.m", {"dist": "uniform", "low": 1, "high": 2})
    Distribution(dist='uniform', params=(('low', 1.0), ('high', 2.0)))
    """
    if isinstance(spec, Distribution):
        return spec
    field = shorten(str(field)) if str(field).isprintable() else quote(str(field))
    if isinstance(spec, str) and len(spec) > MAX_SPEC_LENGTH:
        raise ConfigError(f"{field} = {quote(spec)}: longer than {MAX_SPEC_LENGTH} characters")
    try:
        if isinstance(spec, str):
            # "relative(±0.2)" reads as it is meant; a ± anywhere else is no number
            call = ast.parse(re.sub(r"^(\s*relative\(\s*)±", r"\1", spec).strip(), mode="eval").body
            if not isinstance(call, ast.Call) or not isinstance(call.func, ast.Name):
                raise ValueError("not a call")
            name = call.func.id
            args = [_literal(a) for a in call.args]
            kwargs = {k.arg: _literal(k.value) for k in call.keywords}
        elif isinstance(spec, Mapping):
            kwargs = dict(spec)
            if "dist" not in kwargs:
                raise ValueError(f"no 'dist' key, the distribution: {', '.join(_FACTORIES)}")
            name = kwargs.pop("dist")
            args = []
        else:
            raise ValueError(f"a {type(spec).__name__}")
        if not isinstance(name, str) or name not in _FACTORIES:
            raise _Unknown(name)
        factory = _FACTORIES[name]
        params = [p for p in inspect.signature(factory).parameters if p != "self"]
        for k in kwargs:
            if k not in params:
                raise ValueError(f"{name}() has no parameter {k!r}{did_you_mean(k, params)} ({', '.join(params)})")
        # str keys: each was checked above to be one of the factory's parameters
        return factory(*args, **cast("dict[str, Any]", kwargs))
    except _Unknown as e:
        name = e.args[0]
        raise ConfigError(
            f"{field} = {quote(spec)}: unknown distribution {quote(name)}{did_you_mean(name, list(_FACTORIES))} "
            f"(the distributions: {', '.join(_FACTORIES)})"
        ) from None
    except ConfigError as e:
        raise ConfigError(f"{field} = {quote(spec)}: {e}") from None
    except (ValueError, TypeError, SyntaxError, ArithmeticError, RecursionError, MemoryError) as e:
        if isinstance(e, (RecursionError, MemoryError)):
            why = "nested too deeply"
        elif isinstance(e, SyntaxError):  # its words without "(<unknown>, line 1)"
            why = e.msg if e.msg != "invalid syntax" else "not a call of numbers, such as relative(0.2)"
            if isinstance(spec, str) and "%" in spec:
                why += "; a percentage is a fraction: 20 % is 0.2"
        else:
            why = one_line(e)
        raise ConfigError(
            f"{field} = {quote(spec)}: not a distribution ({why}); write uniform(low, high), "
            "normal(mean, sd[, low, high]), relative(fraction) or choice([v1, v2, ...])"
        ) from None


def _literal(node: ast.AST) -> Any:
    """A distribution's argument: a number, a string or a list of them."""
    try:
        return ast.literal_eval(node)
    except ValueError:
        text = ast.unparse(node)
        if text in ("nan", "inf", "-inf"):
            raise ValueError(f"{text} is not a finite number") from None
        raise ValueError(f"{text!r} is not a number (nor a string or a list of numbers)") from None


def _numbers(d: Distribution) -> list[float]:
    return [x for _, v in d.params if v is not None for x in (v if isinstance(v, tuple) else (v,))]


def _nominal(scenario: Any, path: str) -> Any:
    parts = path.split(".")
    if parts[0] == "plant" and len(parts) == 2 and parts[1] in schema.PLANT_OVERRIDES:
        # an absent [plant] override's nominal is the [vehicle] value
        return scenario[f"vehicle.{parts[1]}"]
    return scenario[path]


def _checked_nominal(scenario: Any, path: str, where: str, missing: str = "no such field") -> Any:
    """`path`'s nominal value (:func:`_nominal`), or a :class:`ConfigError` under
    `where`: the scenario's own key checks name a bad key and suggest the closest,
    and `missing` is said of a path they accept but that holds no value."""
    try:
        return _nominal(scenario, path)
    except (KeyError, IndexError, ValueError, TypeError):
        try:
            scenario.replace({path: 0.0})
        except ConfigError as e:
            # the scenario's message starts with the path, which `where` names already
            said = str(e).removeprefix(f"{named(path)}: ")
            raise ConfigError(f"{where}: {said}") from None
        raise ConfigError(f"{where}: {missing}") from None


def _check_path(scenario: Any, path: str) -> None:
    field = f"montecarlo.vary.{named(path)}"
    nominal = _checked_nominal(scenario, path, field)
    if isinstance(nominal, bool) or not isinstance(nominal, (int, float)):
        raise ConfigError(
            f"{field}: {named(path)} = {quote(nominal)} is not a number; "
            "vary numeric fields only (arrays by index, e.g. initial.position.0)"
        )


def vary_spec(scenario: Any, vary: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The core's list of variations for `vary`, checked.

    Parameters
    ----------
    scenario : Scenario
        The scenario the paths refer to.
    vary : mapping of str to distribution
        Field path → distribution in any form :func:`parse` takes.

    Returns
    -------
    list of dict
        ``[{"path": "plant.m", "dist": {"dist": "relative", "fraction": 0.2}}, …]``,
        JSON-ready for ``_core.monte_carlo_chunk``.

    Raises
    ------
    ConfigError
        For an unknown or non-numeric path (with the closest valid key suggested), a
        form that does not parse, or parameters the core rejects
        (``montecarlo.vary.vehicle.m = uniform(2, 1): uniform(low, high) needs finite low < high``).
    """
    if not isinstance(vary, Mapping):
        raise ConfigError(f"montecarlo.vary = {quote(vary)}: must be a table of field path → distribution")
    out = []
    for path, spec in vary.items():
        if not isinstance(path, str):
            raise ConfigError(f"montecarlo.vary: key {quote(path)}: a field path must be a string, e.g. 'plant.m'")
        field = f"montecarlo.vary.{named(path)}"
        d = parse(field, spec)
        _check_path(scenario, path)
        if not all(math.isfinite(v) for v in _numbers(d)):
            # JSON, the core's input, has no NaN or infinity: say so before encoding
            raise ConfigError(f"{field} = {shorten(str(d))}: the parameters must be finite numbers")
        out.append({"path": path, "dist": d.spec()})
    try:
        _core.check_vary(scenario.to_json(), json.dumps(out))
    except ConfigError as e:
        raise ConfigError(one_line(e, MESSAGE_LIMIT)) from None
    return out
