"""Scenarios: loading (TOML, dict, built-in name), key checking and defaults,
overrides, kind changes, names, and writing back to TOML.

Defaults come from the Rust core (one source of truth); this module merges user
input onto them, rejects unknown keys with the closest valid key suggested, checks
types, and hands the result to the core, which checks every value against
docs/semantics.md. The format is documented in ``docs/scenario.md``; the rules for
names and kind changes are docs/semantics.md §24.
"""

from __future__ import annotations

import copy
import difflib
import functools
import json
import math
import numbers
import os
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from . import _core, distributions, schema
from ._toml import dumps as _toml_dumps
from ._toml import tomllib
from .errors import ConfigError

__all__ = ["Scenario", "ScenarioLike", "as_scenario", "scenarios"]

_DEFAULTS: dict[str, Any] = json.loads(_core.defaults())

#: Allowed values of the string-valued keys ("*" stands for a list index), with aliases.
CHOICES: dict[str, tuple[str, ...]] = {
    path: values + tuple(schema.ALIASES.get(path, {})) for path, values in schema.CHOICES.items()
}
PLANT_OVERRIDES = schema.PLANT_OVERRIDES


def _fail(path: str, value: Any, allowed: str) -> ConfigError:
    return ConfigError(f"{path} = {value!r}: {allowed}")


def _unknown(path: str, key: str, valid: Sequence[str]) -> ConfigError:
    full = f"{path}.{key}" if path else key
    close = difflib.get_close_matches(key, list(valid), n=1, cutoff=0.5)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return ConfigError(f"{full}: unknown key{hint} (valid keys here: {', '.join(valid)})")


def _choice_key(path: str) -> str:
    parts = path.split(".")
    return ".".join("*" if p.isdigit() else p for p in parts)


def _coerce(path: str, default: Any, value: Any) -> Any:
    """Checks `value` against the type of `default` and returns it normalised."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise _fail(path, value, "must be true or false")
        return value
    if isinstance(default, str):
        if not isinstance(value, str):
            raise _fail(path, value, "must be a string")
        allowed = CHOICES.get(_choice_key(path))
        if allowed is not None and value not in allowed:
            close = difflib.get_close_matches(value, allowed, n=1, cutoff=0.5)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise _fail(path, value, f"must be one of {', '.join(map(repr, allowed))}{hint}")
        return value
    if isinstance(default, numbers.Real):
        return _number(path, value, integer=isinstance(default, int))
    if isinstance(default, list) and path in _FREE_LENGTH:
        return _free_list(path, default, value)
    if isinstance(default, list):
        if isinstance(value, (str, bytes, Mapping)) or (
            not isinstance(value, (Sequence,)) and not hasattr(value, "__len__")
        ):
            raise _fail(path, value, f"must be an array of {len(default)} numbers")
        items = list(value)
        if len(items) != len(default):
            raise _fail(path, items, f"must be an array of {len(default)} numbers")
        return [_number(f"{path}.{k}", v) for k, v in enumerate(items)]
    raise AssertionError(f"no rule for {path}")  # pragma: no cover


#: Arrays whose length is the user's (waypoints): element shape from the default.
_FREE_LENGTH = schema.FREE_LENGTH_LISTS


def _free_list(path: str, default: list[Any], value: Any) -> list[Any]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence):
        raise _fail(path, value, "must be an array")
    items = list(value)
    if default and isinstance(default[0], list):
        width = len(default[0])
        out = []
        for k, item in enumerate(items):
            if isinstance(item, (str, bytes, Mapping)) or not isinstance(item, Sequence) or len(item) != width:
                raise _fail(f"{path}.{k}", item, f"must be an array of {width} numbers")
            out.append([_number(f"{path}.{k}.{j}", v) for j, v in enumerate(item)])
        return out
    return [_number(f"{path}.{k}", v) for k, v in enumerate(items)]


def _number(path: str, value: Any, integer: bool = False) -> float | int:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise _fail(path, value, "must be a number")
    x = float(value)
    if not math.isfinite(x):
        raise ConfigError(f"{path} = {x}: must be a finite number")
    if integer:
        if x != int(x):
            raise _fail(path, value, "must be an integer")
        return int(x)
    if isinstance(value, numbers.Integral):
        return int(value)
    return x


def _merge(path: str, base: dict[str, Any], user: Any) -> None:
    if not isinstance(user, Mapping):
        raise _fail(path or "scenario", user, "must be a table")
    for key, value in user.items():
        if not isinstance(key, str):
            raise _fail(path, key, "keys must be strings")
        sub = f"{path}.{key}" if path else key
        if path == "plant" and key in PLANT_OVERRIDES:
            base[key] = _number(sub, value)
            continue
        if key not in base:
            valid = list(base) + (list(PLANT_OVERRIDES) if path == "plant" else [])
            raise _unknown(path, key, valid)
        if sub in _TABLE_LISTS:
            base[key] = _table_list(sub, value)
        elif isinstance(base[key], dict):
            _merge(sub, base[key], value)
        else:
            base[key] = _coerce(sub, base[key], value)


#: Arrays of tables and the defaults of one element.
_TABLE_LISTS = {"disturbance": _DEFAULTS["disturbance"], "wind.gusts": _DEFAULTS["gust"]}


def _table_list(path: str, value: Any) -> list[dict[str, Any]]:
    if isinstance(value, Mapping):
        value = [value]
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise _fail(path, value, f"must be an array of tables ([[{path}]] in TOML)")
    out = []
    for k, term in enumerate(value):
        item = copy.deepcopy(_TABLE_LISTS[path])
        _merge(f"{path}.{k}", item, term)
        out.append(item)
    return out


#: Tables whose ``kind`` selects their keys, each with the defaults of every kind
#: (``controller``, ``reference``): the core's defaults give one table per kind.
_KINDED: tuple[str, ...] = tuple(
    t
    for t, per_kind in _DEFAULTS.items()
    if f"{t}.kind" in schema.CHOICES
    and isinstance(per_kind, dict)
    and set(schema.CHOICES[f"{t}.kind"]) <= set(per_kind)
)


def _canonical_kind(table: str, kind: Any) -> str:
    kind = _coerce(f"{table}.kind", "", kind)
    return schema.ALIASES.get(f"{table}.kind", {}).get(kind, kind)


def _switch_kind(data: dict[str, Any], table: str, kind: Any) -> None:
    """docs/semantics.md §24, the one code path of every entry point (dict or TOML,
    :meth:`Scenario.replace`, ``simulate`` overrides, ``ftsc run --set``): a new
    kind replaces the whole `table` with that kind's defaults (for the controller,
    ``controller.filter`` included); the kind it already has changes nothing. The
    caller then applies the other fields it was given."""
    new = _canonical_kind(table, kind)
    if new != _canonical_kind(table, data[table]["kind"]):
        data[table] = copy.deepcopy(_DEFAULTS[table][new])


def resolve(user: Mapping[str, Any]) -> dict[str, Any]:
    """Merges `user` onto the defaults, checking keys and types (not values)."""
    if not isinstance(user, Mapping):
        raise _fail("scenario", user, "must be a table (dict)")
    base = copy.deepcopy(_DEFAULTS["scenario"])
    for table in _KINDED:
        given = user.get(table)
        if isinstance(given, Mapping) and "kind" in given:
            _switch_kind(base, table, given["kind"])
    _merge("", base, user)
    return base


def _set_path(data: dict[str, Any], path: str, value: Any) -> None:
    parts = path.split(".")
    node: Any = data
    for depth, part in enumerate(parts[:-1]):
        here = ".".join(parts[: depth + 1])
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise ConfigError(f"{path}: {here} has no element {part} (it has {len(node)})")
            node = node[int(part)]
        else:
            if part not in node:
                raise _unknown(".".join(parts[:depth]), part, list(node))
            node = node[part]
    last = parts[-1]
    if isinstance(node, list):
        if not last.isdigit() or int(last) >= len(node):
            raise ConfigError(f"{path}: no element {last}")
        node[int(last)] = value
    else:
        node[last] = value


class Scenario:
    """One closed-loop run's full description, validated.

    Build one with :meth:`from_toml`, :meth:`from_dict`, :meth:`builtin` or
    ``Scenario(dict)``; every omitted field takes its default (the paper's Case I).
    Unknown keys, wrong types and out-of-range values raise
    :class:`ftsc.ConfigError` naming the field.
    """

    __slots__ = ("_data", "_json", "_montecarlo")

    def __init__(self, data: Mapping[str, Any] | None = None):
        data = dict(data or {})
        montecarlo = data.pop("montecarlo", None)
        resolved = resolve(data)
        text = json.dumps(resolved)
        _core.validate(text)  # value checks (docs/semantics.md: gains, positivity, ordering)
        self._data = resolved
        self._json = text
        self._montecarlo = _montecarlo_table(self, montecarlo)

    # --- constructors -----------------------------------------------------------
    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scenario:
        """A scenario from a dict of the TOML's shape; without ``name`` it is named
        ``"scenario"``."""
        return cls(data)

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> Scenario:
        """A scenario from a TOML file; without ``name`` it is named after the
        file's stem (``runs/gusty.toml`` → ``"gusty"``, docs/semantics.md §24)."""
        p = Path(path)
        with p.open("rb") as f:
            return _from_toml_file(f, p.stem, str(p))

    @classmethod
    def from_toml_string(cls, text: str) -> Scenario:
        """A scenario from TOML text; without ``name`` it is named ``"scenario"``."""
        try:
            return cls(tomllib.loads(text))
        except tomllib.TOMLDecodeError as e:
            raise ConfigError(f"not valid TOML: {e}") from None

    @classmethod
    def builtin(cls, name: str) -> Scenario:
        return _builtin(name)

    # --- views ------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The full resolved scenario (a deep copy), with its ``montecarlo`` table if any."""
        out = copy.deepcopy(self._data)
        if self._montecarlo:
            out["montecarlo"] = copy.deepcopy(self._montecarlo)
        return out

    @property
    def montecarlo(self) -> dict[str, Any]:
        """The ``[montecarlo]`` table (``n``, ``seed``, ``vary``), empty if none."""
        return copy.deepcopy(self._montecarlo)

    def to_json(self) -> str:
        return self._json

    def to_toml(self, path: str | os.PathLike[str] | None = None) -> str:
        """The full scenario as TOML text; also written to `path` when given."""
        text = _toml_dumps(self.to_dict())
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text

    @property
    def name(self) -> str:
        return self._data["name"]

    def __getitem__(self, path: str) -> Any:
        node: Any = self._data
        for part in path.split("."):
            node = node[int(part)] if isinstance(node, list) else node[part]
        return copy.deepcopy(node)

    def replace(self, overrides: Mapping[str, Any] | None = None, **kwargs: Any) -> Scenario:
        """A copy with fields changed by path.

        Parameters
        ----------
        overrides : mapping of str to value, optional
            Field path → new value, ``{"controller.position.alpha": 2}``; list
            elements by index (``"disturbance.0.amplitude"``).
        **kwargs
            The same with ``__`` for the dots (``controller__position__alpha=2``).

        Notes
        -----
        A new ``controller.kind`` or ``reference.kind`` replaces the whole table
        with that kind's defaults, then the other fields given are applied, in any
        order; the kind a table already has changes nothing (docs/semantics.md §24).
        """
        changes = dict(overrides or {})
        changes.update({k.replace("__", "."): v for k, v in kwargs.items()})
        data = self.to_dict()
        kinds = {f"{t}.kind": t for t in _KINDED}
        # kinds first, whatever the order given: the other fields land on the new table
        for path, table in kinds.items():
            if path in changes:
                _switch_kind(data, table, changes[path])
        for path, value in changes.items():
            if path not in kinds:
                _set_path(data, path, value)
        return Scenario(data)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scenario) and self._data == other._data and self._montecarlo == other._montecarlo

    def __hash__(self) -> int:
        return hash(self._json)

    def __repr__(self) -> str:
        return f"Scenario(name={self.name!r}, controller={self._data['controller']['kind']!r})"

    def __reduce__(self):
        return (Scenario, (self.to_dict(),))


_MONTECARLO_KEYS = ("n", "seed", "vary")


def _montecarlo_table(sc: Scenario, table: Any) -> dict[str, Any]:
    """Checks a ``[montecarlo]`` table: ``n`` and ``seed`` integers, ``vary`` a table
    of field path → distribution (see :mod:`ftsc.distributions`)."""
    if table is None:
        return {}
    if not isinstance(table, Mapping):
        raise _fail("montecarlo", table, "must be a table")
    out: dict[str, Any] = {}
    for key, value in table.items():
        if key not in _MONTECARLO_KEYS:
            raise _unknown("montecarlo", key, list(_MONTECARLO_KEYS))
        if key in ("n", "seed"):
            v = _number(f"montecarlo.{key}", value, integer=True)
            if v < 0:
                raise _fail(f"montecarlo.{key}", value, "must be >= 0")
            out[key] = v
        else:
            distributions.vary_spec(sc, value)  # paths, syntax and parameters
            out[key] = {str(p): str(distributions.parse(f"montecarlo.vary.{p}", d)) for p, d in value.items()}
    return out


def _scenario_dir():
    return resources.files("ftsc") / "scenarios"


def scenarios() -> dict[str, str]:
    """The built-in scenarios: name → description."""
    out = {}
    for entry in sorted(_scenario_dir().iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".toml"):
            out[entry.name[:-5]] = _builtin(entry.name[:-5]).to_dict()["description"]
    return out


@functools.cache
def _builtin(name: str) -> Scenario:
    entry = _scenario_dir() / f"{name}.toml"
    if not entry.is_file():
        names = [e.name[:-5] for e in _scenario_dir().iterdir() if e.name.endswith(".toml")]
        close = difflib.get_close_matches(name, names, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ConfigError(
            f"unknown scenario {name!r}{hint} (built-in: {', '.join(sorted(names))}; or give a path to a .toml file)"
        )
    with entry.open("rb") as f:
        return _from_toml_file(f, name, f"built-in scenario {name!r}")


def _from_toml_file(f: Any, stem: str, where: str) -> Scenario:
    """A scenario from an open binary TOML file; named `stem` unless it has a
    ``name`` (docs/semantics.md §24). Errors name the file (`where`)."""
    try:
        data = tomllib.load(f)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{where}: not valid TOML: {e}") from None
    data.setdefault("name", stem)
    try:
        return Scenario(data)
    except ConfigError as e:
        raise ConfigError(f"{where}: {e}") from None


ScenarioLike = str | os.PathLike | Scenario | Mapping[str, Any]


def as_scenario(scenario: ScenarioLike) -> Scenario:
    """A built-in name, a TOML path, a :class:`Scenario` or a dict → :class:`Scenario`."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, Mapping):
        return Scenario(scenario)
    if isinstance(scenario, (str, os.PathLike)):
        s = os.fspath(scenario)
        if isinstance(scenario, str) and not s.endswith(".toml") and os.sep not in s and not os.path.exists(s):
            return _builtin(s)
        if not os.path.exists(s):
            raise ConfigError(f"scenario file {s!r} does not exist")
        return Scenario.from_toml(s)
    raise TypeError(f"scenario must be a name, a path, a Scenario or a dict, not {type(scenario).__name__}")
