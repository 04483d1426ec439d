"""Scenarios: loading (TOML, dict, built-in name), key checking and defaults,
overrides, kind changes, names, and writing back to TOML.

Defaults come from the Rust core (one source of truth); this module merges user
input onto them, rejects unknown keys with the closest valid key suggested, checks
types, and hands the result to the core, which checks every value against
docs/semantics.md. The format is documented in ``docs/scenario.md``; the rules for
names and kind changes are docs/semantics.md §24.
"""

from __future__ import annotations

import contextlib
import copy
import difflib
import functools
import io
import json
import math
import numbers
import os
import re
from collections.abc import Iterator, Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from . import _core, distributions, schema
from ._toml import dumps as _toml_dumps
from ._toml import tomllib
from .errors import MESSAGE_LIMIT, ConfigError, name, one_line, quote

__all__ = ["Scenario", "ScenarioLike", "as_scenario", "scenarios"]

_DEFAULTS: dict[str, Any] = json.loads(_core.defaults())
#: ``Scenario()`` without an argument: the default scenario (``Scenario(None)`` is an error).
_DEFAULT: Any = object()

#: Allowed values of the string-valued keys ("*" stands for a list index), with aliases.
CHOICES: dict[str, tuple[str, ...]] = {
    path: values + tuple(schema.ALIASES.get(path, {})) for path, values in schema.CHOICES.items()
}
PLANT_OVERRIDES = schema.PLANT_OVERRIDES


def _fail(path: str, value: Any, allowed: str) -> ConfigError:
    return ConfigError(f"{name(path)} = {quote(value)}: {allowed}")


def _unknown(path: str, key: str, valid: Sequence[str]) -> ConfigError:
    valid = list(dict.fromkeys(valid))  # a key given and also a default one (plant.m) once
    if not _PLAIN_KEY.fullmatch(key):  # an empty key, or one with spaces, dots, quotes: quoted
        where = f"{name(path or 'scenario')}: key {quote(key)}"
        return ConfigError(f"{where}: unknown key (valid keys here: {', '.join(valid)})")
    full = f"{path}.{key}" if path else key
    # a key of a megabyte is no misspelling: difflib would take long to say so
    close = difflib.get_close_matches(key, list(valid), n=1, cutoff=0.5) if len(key) <= 100 else []
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return ConfigError(f"{name(full)}: unknown key{hint} (valid keys here: {', '.join(valid)})")


_PLAIN_KEY = re.compile(r"[A-Za-z0-9_-]+")


def index(part: str) -> int | None:
    """A part of a field path as a list index.

    ``str.isdigit`` is not the test: it also takes ``"٠"`` and ``"²"``, and ``int``
    takes ``"+1"``, ``" 1"`` and ``"01"``.

    Parameters
    ----------
    part : str
        One part between dots.

    Returns
    -------
    int or None
        The index for ASCII digits without a leading zero (``"0"``, ``"12"``), else None.
    """
    if part.isascii() and part.isdigit() and (part == "0" or part[0] != "0"):
        return int(part)
    return None


def _choice_key(path: str) -> str:
    parts = path.split(".")
    return ".".join("*" if index(p) is not None else p for p in parts)


def _is_array(value: Any) -> bool:
    """Whether `value` is an ordered array: a sequence (list, tuple, …) or a
    numpy array, not a string, a mapping or a set (whose order is its hash's)."""
    if isinstance(value, (str, bytes, bytearray, memoryview, Mapping)):
        return False
    return isinstance(value, Sequence) or _is_ndarray(value)


def _is_ndarray(value: Any) -> bool:
    return type(value).__module__ == "numpy" and type(value).__name__ == "ndarray"


_ATOMS = (str, int, float, bool, type(None))


def _tree_copy(node: Any) -> Any:
    """A deep copy of a scenario's tree (dicts, lists, numbers, strings), a few
    times faster than `copy.deepcopy`, which a `replace` ran five times; any
    other object is deep-copied as before."""
    t = type(node)
    if t is dict:
        return {k: _tree_copy(v) for k, v in node.items()}
    if t is list:
        return [_tree_copy(v) for v in node]
    if t in _ATOMS:
        return node
    return copy.deepcopy(node)


def _items(value: Any) -> list[Any]:
    return value.tolist() if _is_ndarray(value) else list(value)


#: The core's rules for its integer fields, quoted where a value is out of its
#: type's range (the core checks the rest).
_INTEGER_RULES = {
    "simulation.seed": "must be an integer in [0, 2^53)",
    "simulation.record_every": "must be an integer >= 1",
}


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
    if type(default) in (float, int) or isinstance(default, numbers.Real):
        v = _number(path, value, integer=isinstance(default, int))
        if isinstance(default, int) and not 0 <= v < 2**64:
            # the core reads these as unsigned 64-bit integers, and its parser's
            # message would name a JSON column the user never wrote
            raise _fail(path, value, _INTEGER_RULES.get(path, "must be an integer in [0, 2^64)"))
        return v
    if isinstance(default, list) and path in _FREE_LENGTH:
        return _free_list(path, default, value)
    if isinstance(default, list):
        if not _is_array(value):
            raise _fail(path, value, f"must be an array of {len(default)} numbers")
        if len(value) != len(default):
            raise _fail(path, value, f"must be an array of {len(default)} numbers")
        return _numbers(path, _items(value))
    raise AssertionError(f"no rule for {path}")  # pragma: no cover


#: Arrays whose length is the user's (waypoints): element shape from the default.
_FREE_LENGTH = schema.FREE_LENGTH_LISTS
#: The most elements such an array may have (the core's bound), checked before any
#: element, so a list of a million waypoints is refused at once.
_MAX_FREE_LENGTH: int = schema.MAX_WAYPOINTS


def _free_list(path: str, default: list[Any], value: Any) -> list[Any]:
    if not _is_array(value):
        raise _fail(path, value, "must be an array")
    if len(value) > _MAX_FREE_LENGTH:
        raise ConfigError(f"{path}: {len(value)} elements, but at most {_MAX_FREE_LENGTH} are allowed")
    items = _items(value)
    if default and isinstance(default[0], list):
        width = len(default[0])
        out = []
        for k, item in enumerate(items):
            if not _is_array(item) or len(item) != width:
                raise _fail(f"{path}.{k}", item, f"must be an array of {width} numbers")
            out.append(_numbers(f"{path}.{k}", _items(item)))
        return out
    return _numbers(path, items)


def _numbers(path: str, items: list[Any]) -> list[float | int]:
    """The elements of an array field, each checked as :func:`_number` does (the
    element's path is only spelt out for a message)."""
    out: list[float | int] = []
    for k, v in enumerate(items):
        if (type(v) is float and math.isfinite(v)) or (type(v) is int and v.bit_length() < 1000):
            out.append(v)  # the usual cases, at no cost
        else:
            out.append(_number(f"{path}.{k}", v))
    return out


def _number(path: str, value: Any, integer: bool = False) -> float | int:
    """`value` checked as a finite number (an integer if `integer`): an int stays an
    int, exactly; other reals become floats. Bools, strings, NaN, infinities and
    integers too large for a float are refused, naming `path`."""
    t = type(value)
    if t is float and not integer and math.isfinite(value):
        return value  # the usual cases, at no cost (as `_numbers`)
    if t is int and value.bit_length() < 1000:
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise _fail(path, value, "must be a number")
    if isinstance(value, numbers.Integral):
        v = int(value)
        try:
            float(v)
        except OverflowError:
            raise _fail(path, value, "is too large (it must fit a 64-bit float)") from None
        return v
    try:
        x = float(value)
    except (OverflowError, ValueError, TypeError):
        raise _fail(path, value, "must be a finite number") from None
    if not math.isfinite(x):
        raise ConfigError(f"{name(path)} = {x}: must be a finite number")
    if integer:
        if x != int(x):
            raise _fail(path, value, "must be an integer")
        return int(x)
    return x


def _merge(path: str, base: dict[str, Any], user: Any) -> None:
    if not isinstance(user, Mapping):
        raise _fail(path or "scenario", user, "must be a table")
    for key, value in user.items():
        if not isinstance(key, str):
            raise ConfigError(f"{path or 'scenario'}: key {quote(key)}: keys must be strings")
        sub = f"{path}.{key}" if path else key
        if path == "plant" and key in PLANT_OVERRIDES:
            base[key] = _number(sub, value)
            continue
        if key not in base:
            valid = list(base) + (list(PLANT_OVERRIDES) if path == "plant" else [])
            if not path:  # the table the caller took out before resolving
                valid = sorted([*valid, "montecarlo"])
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
    if not _is_array(value):
        raise _fail(path, value, f"must be an array of tables ([[{path}]] in TOML)")
    out = []
    for k, term in enumerate(value):
        item = _tree_copy(_TABLE_LISTS[path])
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
        data[table] = _tree_copy(_DEFAULTS[table][new])


def resolve(user: Mapping[str, Any]) -> dict[str, Any]:
    """Merges a user's scenario onto the defaults, checking keys and types (the
    core checks the values).

    Parameters
    ----------
    user : mapping
        A scenario of the TOML's shape, without ``montecarlo``.

    Returns
    -------
    dict
        The full scenario.

    Raises
    ------
    ConfigError
        For an unknown key (the closest one suggested), a wrong type, a string
        value not allowed.
    """
    if not isinstance(user, Mapping):
        raise _fail("scenario", user, "must be a table (dict)")
    base = _tree_copy(_DEFAULTS["scenario"])
    for table in _KINDED:
        given = user.get(table)
        if isinstance(given, Mapping) and "kind" in given:
            _switch_kind(base, table, given["kind"])
    _merge("", base, user)
    # an alias is written back as the value it stands for (docs/references.md), as
    # _switch_kind stores it when replace() changes the kind
    for path, aliases in schema.ALIASES.items():
        table, key = path.split(".")
        base[table][key] = aliases.get(base[table][key], base[table][key])
    return base


def _leaf(data: dict[str, Any], path: Any) -> tuple[Any, Any, Any] | None:
    """``(node, key, default)``: where the value at `path` of the resolved `data`
    is held, and the default that :func:`resolve` checks a value there against.
    None unless `path` names a value (not a table, not an array of tables) that
    :func:`resolve` checks by its default alone: not a kind, a ``[plant]``
    override or a ``montecarlo`` key."""
    if type(path) is not str:
        return None
    parts = path.split(".")
    if parts[0] == "plant" and len(parts) == 2 and parts[1] in PLANT_OVERRIDES:
        return None
    node: Any = data
    default: Any = _DEFAULTS["scenario"]
    where = ""
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        if type(node) is list:  # an element of an array of tables: `default` is the element's
            k = index(part)
            if k is None or k >= len(node) or last:
                return None
            node = node[k]
            continue
        if not (type(node) is dict and part in node and type(default) is dict and part in default):
            return None
        where = f"{where}.{part}" if where else part
        sub = default[part]
        if where in _KINDED:
            if last or parts[depth + 1] == "kind":
                return None
            # as resolve() does: the table has the defaults of its kind
            sub = _DEFAULTS[where][_canonical_kind(where, node[part]["kind"])]
        if where in _TABLE_LISTS:
            if last or type(node[part]) is not list:
                return None
            node, default = node[part], _TABLE_LISTS[where]
            continue
        if last:
            return None if type(sub) is dict else (node, part, sub)
        node, default = node[part], sub
    return None


def _set_path(data: dict[str, Any], path: Any, value: Any) -> None:
    """Sets the field at `path` (dots; list elements by index) of the resolved
    `data`; every step of the path must exist (the last may be a new ``[plant]``
    override or ``montecarlo`` key, which the checks after it judge)."""
    if not isinstance(path, str):
        raise ConfigError(
            f"overrides: key {quote(path)}: a field path must be a string such as 'controller.position.alpha'"
        )
    parts = path.split(".")
    if not all(parts):
        raise ConfigError(f"overrides: {quote(path)}: not a field path (an empty part between dots)")
    node: Any = data
    for depth, part in enumerate(parts):
        here = ".".join(parts[:depth])
        last = depth == len(parts) - 1
        if isinstance(node, list):
            k = index(part)
            if k is None:
                raise ConfigError(
                    f"{name(path)}: {name(here)} is an array, and {quote(part)} is not an index "
                    "(0, 1, …, in ASCII digits)"
                )
            if k >= len(node):
                raise ConfigError(f"{name(path)}: {name(here)} has no element {k} (it has {len(node)})")
            if last:
                node[k] = _onto(node[k], value, path)
            else:
                node = node[k]
        elif isinstance(node, dict):
            if last:
                node[part] = _onto(node.get(part), value, path)
            elif part not in node:
                raise _unknown(here, part, list(node))
            else:
                node = node[part]
        else:
            raise ConfigError(
                f"{name(path)}: {name(here)} is {quote(node)}, a value, not a table or an array: "
                f"it has no field {quote(part)}"
            )


def _onto(old: Any, new: Any, where: str) -> Any:
    """`new` set at `where`, where `old` is: a table given for a table changes the
    keys it has, deep, and keeps the others (the caller has already switched a
    table to a new kind's defaults). ``montecarlo.vary`` is replaced whole: its
    keys are the variations, as an array's elements are."""
    if where in _WHOLE_TABLES or not (isinstance(new, Mapping) and type(old) is dict):
        return new
    out = old.copy()
    for k, v in new.items():
        out[k] = _onto(out.get(k), v, f"{where}.{k}")
    return out


#: Tables that :meth:`Scenario.replace` replaces whole (maps of entries, not fields).
_WHOLE_TABLES = frozenset({"montecarlo.vary"})


def _frozen(node: Any) -> Any:
    """A hashable copy of a tree of dicts and lists, equal where the trees are."""
    if type(node) is dict:
        return frozenset((k, _frozen(v)) for k, v in node.items())
    if type(node) is list:
        return tuple(_frozen(v) for v in node)
    return node


class Scenario:
    """One closed-loop run's full description, validated.

    Build one with :meth:`from_toml`, :meth:`from_dict`, :meth:`builtin` or
    ``Scenario(dict)``; every omitted field takes its default (the paper's Case I).
    Unknown keys, wrong types and out-of-range values raise
    :class:`ftsc.ConfigError` naming the field.

    Parameters
    ----------
    data : mapping, optional
        A scenario of the TOML's shape (nested tables as dicts), with an optional
        ``montecarlo`` table; without it, the default scenario.

    Raises
    ------
    ConfigError
        Naming the field, the value and the rule: an unknown key, a wrong type,
        a value the semantics do not allow, a bad ``[montecarlo]`` table.
    """

    __slots__ = ("_data", "_json", "_montecarlo")

    def __init__(self, data: Mapping[str, Any] = _DEFAULT):
        if data is _DEFAULT:
            data = {}
        elif not isinstance(data, Mapping):
            raise _fail(
                "scenario",
                data,
                "must be a table (a dict of the TOML's shape); Scenario() without an argument is the default",
            )
        with _named_errors():
            data = dict(data)
            montecarlo = data.pop("montecarlo", None)
            resolved = resolve(data)
            text = json.dumps(resolved)
            _core.validate(text)  # value checks (docs/semantics.md: gains, positivity, ordering)
            self._data = resolved
            self._json = text
            self._montecarlo = {}  # the checks of the table replace() the scenario, which reads it
            self._montecarlo = _montecarlo_table(self, montecarlo)

    # --- constructors -----------------------------------------------------------
    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scenario:
        """A scenario from a dict of the TOML's shape.

        Parameters
        ----------
        data : mapping
            As for ``Scenario(data)``; without ``name`` it is named ``"scenario"``.

        Returns
        -------
        Scenario

        Raises
        ------
        ConfigError
            As ``Scenario(data)``.
        """
        return cls(data)

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> Scenario:
        """A scenario from a TOML file.

        Parameters
        ----------
        path : str or path
            The file; without ``name`` the scenario is named after its stem
            (``runs/gusty.toml`` → ``"gusty"``, docs/semantics.md §24).

        Returns
        -------
        Scenario

        Raises
        ------
        ConfigError
            Naming the file: unreadable, not UTF-8, not valid TOML, or a field
            that is not allowed.
        """
        try:
            p = Path(path)
        except TypeError:
            raise _fail("path", path, "must be a path to a .toml file") from None
        try:
            with p.open("rb") as f:
                return _from_toml_file(f, p.stem, str(p))
        except OSError as e:
            raise ConfigError(f"{name(p)}: cannot read the file: {e.strerror or e}") from None

    @classmethod
    def from_toml_string(cls, text: str) -> Scenario:
        """A scenario from TOML text.

        Parameters
        ----------
        text : str
            The TOML; without ``name`` the scenario is named ``"scenario"``.

        Returns
        -------
        Scenario

        Raises
        ------
        ConfigError
            For text that is not a str or not valid TOML, or a field that is not allowed.
        """
        if not isinstance(text, str):
            raise _fail("TOML text", text, "must be a str (for a file, use Scenario.from_toml)")
        return cls(_parse_toml(lambda: tomllib.loads(text), "not valid TOML"))

    @classmethod
    def builtin(cls, name: str) -> Scenario:
        """A built-in scenario (:func:`scenarios` lists them).

        Parameters
        ----------
        name : str
            Its name: ``"case1"``, ``"case2-do"``, ``"helix"``, …

        Returns
        -------
        Scenario

        Raises
        ------
        ConfigError
            For an unknown name (the closest one suggested).
        """
        return _builtin(name)

    # --- views ------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The full resolved scenario.

        Returns
        -------
        dict
            A deep copy, with its ``montecarlo`` table if it has one.
        """
        out = _tree_copy(self._data)
        if self._montecarlo:
            out["montecarlo"] = _tree_copy(self._montecarlo)
        return out

    @property
    def montecarlo(self) -> dict[str, Any]:
        """The ``[montecarlo]`` table (``n``, ``seed``, ``vary``), empty if none."""
        return _tree_copy(self._montecarlo)

    def to_json(self) -> str:
        """The resolved scenario as the core reads it.

        Returns
        -------
        str
            JSON, without the ``montecarlo`` table.
        """
        return self._json

    def to_toml(self, path: str | os.PathLike[str] | None = None) -> str:
        """The full scenario as TOML text.

        Parameters
        ----------
        path : str or path, optional
            Also write it to this file.

        Returns
        -------
        str
            The TOML; :meth:`from_toml` of it gives this scenario back.
        """
        text = _toml_dumps(self.to_dict())
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text

    @property
    def name(self) -> str:
        """The scenario's name (labels, file names)."""
        return self._data["name"]

    def __getitem__(self, path: str) -> Any:
        """The field at `path` (``"controller.position.alpha"``, list elements by
        index: ``"disturbance.0.amplitude"``); ``KeyError`` if there is none."""
        node: Any = self._data
        for part in str(path).split("."):
            if isinstance(node, list) and (k := index(part)) is not None and k < len(node):
                node = node[k]
            elif isinstance(node, dict) and part in node:
                node = node[part]
            else:
                raise KeyError(path)
        return _tree_copy(node)

    def replace(self, overrides: Mapping[str, Any] | None = None, **kwargs: Any) -> Scenario:
        """A copy with fields changed by path.

        Parameters
        ----------
        overrides : mapping of str to value, optional
            Field path → new value, ``{"controller.position.alpha": 2}``; list
            elements by index (``"disturbance.0.amplitude"``).
        **kwargs
            The same with ``__`` for the dots (``controller__position__alpha=2``).

        Returns
        -------
        Scenario
            A new scenario, checked; this one is unchanged.

        Raises
        ------
        ConfigError
            For a path that names no field, or a value the field does not allow.

        Notes
        -----
        A new ``controller.kind`` or ``reference.kind`` replaces the whole table
        with that kind's defaults, then the other fields given are applied, in any
        order; the kind a table already has changes nothing (docs/semantics.md §24).
        A table given as a value changes only the keys it has, the others keep
        this scenario's values: ``{"observer.position": {"kd": 30}}`` is
        ``{"observer.position.kd": 30}``. An array (of numbers or of tables) and
        ``montecarlo.vary`` (its keys are the variations) are replaced whole.
        """
        if overrides is None:
            overrides = {}
        elif not isinstance(overrides, Mapping):
            raise _fail("overrides", overrides, "must be a mapping of field path → value")
        changes = dict(overrides)
        changes.update({k.replace("__", "."): v for k, v in kwargs.items()})
        quick = self._replace_leaves(changes)
        return quick if quick is not None else self._replace_resolved(changes)

    def _replace_resolved(self, changes: dict[str, Any]) -> Scenario:
        """:meth:`replace` the full way: the changes set on a copy of the resolved
        tree, which is then resolved again as a user's input (every key and type
        checked, every kind's defaults applied)."""
        data = self.to_dict()
        kinds = {f"{t}.kind": t for t in _KINDED}
        with _named_errors():
            # kinds first, whatever the order given: the other fields land on the new table
            for path, table in kinds.items():
                if path in changes:
                    _switch_kind(data, table, changes[path])
                given = changes.get(table)
                if isinstance(given, Mapping) and "kind" in given:
                    _switch_kind(data, table, given["kind"])
            for path, value in changes.items():
                if path in kinds:
                    continue
                if isinstance(path, str) and path.split(".")[0] == "montecarlo" and "." in path:
                    # a scenario without the table gets one; a key of `vary` is a
                    # field path itself, dots and all
                    table = data.setdefault("montecarlo", {})
                    if path.startswith("montecarlo.vary.") and isinstance(table.get("vary", {}), Mapping):
                        table["vary"] = {**table.get("vary", {}), path[len("montecarlo.vary.") :]: value}
                        continue
                _set_path(data, path, value)
        return Scenario(data)

    def _replace_leaves(self, changes: dict[str, Any]) -> Scenario | None:
        """:meth:`replace` where every change sets one value (a number, a string,
        an array of numbers) that this scenario has: the resolved tree copied,
        each new value checked against its default as :func:`resolve` checks it,
        and the core's checks. Resolving the whole tree again would check every
        other value once more and change none of them (they passed those checks),
        which cost three quarters of a ``replace``. None where the full way must
        decide: a kind, a ``[montecarlo]`` key, a ``[plant]`` override, a whole
        table or array of tables, a path this scenario lacks, or a value refused,
        so that every message is the full way's."""
        try:
            data = _tree_copy(self._data)
            for path, value in changes.items():
                found = _leaf(data, path)
                if found is None:
                    return None
                node, key, default = found
                node[key] = _coerce(path, default, value)
            text = json.dumps(data)
            _core.validate(text)
            out = Scenario.__new__(Scenario)
            out._data, out._json, out._montecarlo = data, text, {}
            if self._montecarlo:
                out._montecarlo = _montecarlo_table(out, _tree_copy(self._montecarlo))
        except Exception:
            return None  # the full way says what is wrong, as it would have
        return out

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scenario) and self._data == other._data and self._montecarlo == other._montecarlo

    def __hash__(self) -> int:
        # consistent with __eq__, which compares values (10 == 10.0, so their
        # hashes are equal too), not the JSON text (where "10" is not "10.0")
        return hash(_frozen(self._data))

    def _summary(self) -> list[tuple[str, str]]:
        """The main fields, as ``(label, text)`` rows: what runs (controller,
        observers, reference, plant, actuators), what acts on it (disturbances,
        wind, noise), how it is integrated, and the ``[montecarlo]`` table."""
        d = self._data
        observers = [g for g in ("position", "attitude") if d["observer"][g]["enabled"]]
        rows = [("controller", d["controller"]["kind"] + (f" + DO ({', '.join(observers)})" if observers else ""))]
        ref = d["reference"]
        rows.append(("reference", ref["kind"]))
        plant = d["plant"]["model"]
        mismatch = [k for k in PLANT_OVERRIDES if k in d["plant"]]
        rows.append(("plant", plant + (f", mismatch in {', '.join(mismatch)}" if mismatch else "")))
        act = d["actuators"]
        parts = []
        if act["saturation"]:
            parts.append(f"saturation [{act['omega_min']:g}, {act['omega_max']:g}] rad/s")
        if act["time_constant"] > 0:
            parts.append(f"motor lag {act['time_constant']:g} s")
        if parts:
            rows.append(("actuators", ", ".join(parts)))
        acting = []
        if d["disturbance"]:
            k = len(d["disturbance"])
            channels = ", ".join(dict.fromkeys(t["channel"] for t in d["disturbance"]))
            acting.append(f"{k} disturbance term{'s' if k > 1 else ''} ({channels})")
        wind = d["wind"]
        if any(wind["mean"]) or wind["turbulence"]["intensity"] != "none" or wind["gusts"]:
            acting.append(f"wind (turbulence {wind['turbulence']['intensity']}, {len(wind['gusts'])} gusts)")
        if any(d["random_disturbance"]["sigma"]):
            acting.append("random disturbance")
        if any(any(v) for group in d["sensors"].values() for v in group.values()):
            acting.append("sensor noise/bias")
        rows.append(("acting on it", ", ".join(acting) or "nothing"))
        sim = d["simulation"]
        rate = f", control at {sim['control_rate']:g} Hz" if sim["control_rate"] > 0 else ""
        rows.append(("simulation", f"dt = {sim['dt']:g} s, duration = {sim['duration']:g} s{rate}"))
        mc = self._montecarlo
        if mc:
            vary = mc.get("vary", {})
            what = f"n = {mc['n']}" if "n" in mc else "n not set"
            if vary:
                what += f", varies {', '.join(vary)}"
            rows.append(("montecarlo", what))
        return rows

    def __repr__(self) -> str:
        """One line: the name and the main fields (:meth:`_summary`)."""
        fields = "; ".join(f"{k} {v}" for k, v in self._summary())
        return f"<Scenario {self.name!r}: {fields}>"

    def _repr_html_(self) -> str:
        """Jupyter's display: the name, the description and the main fields, escaped."""
        from . import _html

        rows = [("description", self._data["description"])] if self._data["description"] else []
        return _html.block("Scenario", self.name, None, True, [_html.facts(rows + self._summary())])

    def __reduce__(self):
        return (Scenario, (self.to_dict(),))


_MONTECARLO_KEYS = ("n", "seed", "vary")
#: Batch seeds are 64-bit (docs/semantics.md §22).
SEED_LIMIT = 2**64
#: The most runs a batch may ask for (run indices are 64-bit signed in the table).
N_LIMIT = 2**63


def count(path: str, value: Any, low: int = 0, high: int | None = None, rule: str = "") -> int:
    """A whole number of a batch (``n``, ``seed``, ``threads``, ``chunk_size``,
    ``record_every``, as arguments or in a ``[montecarlo]`` table), checked.

    An integral float (``1e6``) counts; ``1.5``, ``True``, ``"8"`` and NaN do not.

    Parameters
    ----------
    path : str
        The name in messages.
    value : object
        The value given.
    low, high : int
        The range ``[low, high)`` (`high` None: no upper bound).
    rule : str
        Said after the range in a message, e.g. ``" (the number of runs)"``.

    Returns
    -------
    int

    Raises
    ------
    ConfigError
        Naming `path`, the value and the range.
    """
    v = int(_number(path, value, integer=True))
    if v < low or (high is not None and v >= high):
        bound = f"an integer >= {low}" if high is None else f"an integer in [{low}, {_power(high)})"
        raise _fail(path, value, f"must be {bound}{rule}")
    return v


def _power(x: int) -> str:
    return f"2^{x.bit_length() - 1}" if x > 1024 and x & (x - 1) == 0 else str(x)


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
            raise _unknown("montecarlo", str(key), list(_MONTECARLO_KEYS))
        if key == "n":
            out[key] = count("montecarlo.n", value, 0, N_LIMIT)
        elif key == "seed":
            out[key] = count("montecarlo.seed", value, 0, SEED_LIMIT)
        else:
            distributions.vary_spec(sc, value)  # paths, syntax and parameters
            out[key] = {str(p): str(distributions.parse(f"montecarlo.vary.{p}", d)) for p, d in value.items()}
    return out


@contextlib.contextmanager
def _named_errors() -> Iterator[None]:
    """What may escape while a user's input is read, as a :class:`ConfigError`:
    input nested deeper than Python recurses, and messages (the core's included)
    cut to :data:`ftsc.errors.MESSAGE_LIMIT` characters."""
    try:
        yield
    except RecursionError:
        raise ConfigError("scenario: nested too deeply (tables and arrays inside each other)") from None
    except ConfigError as e:
        text = str(e)
        if len(text) > MESSAGE_LIMIT or "\n" in text:
            raise ConfigError(one_line(text, MESSAGE_LIMIT)) from None
        raise


def _parse_toml(load: Any, what: str) -> dict[str, Any]:
    """``load()`` (``tomllib.load``/``loads`` of the input), its failures as a
    :class:`ConfigError` saying `what`: bad TOML, bytes that are not UTF-8,
    nesting deeper than the parser recurses."""
    try:
        return load()
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{what}: {one_line(e, MESSAGE_LIMIT)}") from None
    except UnicodeDecodeError as e:
        raise ConfigError(f"{what}: the file is not UTF-8 text (byte {e.start}: {e.reason})") from None
    except ValueError as e:  # an integer of more digits than Python converts
        raise ConfigError(f"{what}: {one_line(e)}") from None
    except RecursionError:
        raise ConfigError(f"{what}: nested too deeply (arrays or inline tables inside each other)") from None


def _scenario_dir():
    return resources.files("ftsc") / "scenarios"


def scenarios() -> dict[str, str]:
    """The built-in scenarios.

    Returns
    -------
    dict of str to str
        Name → description.
    """
    return {name: _builtin(name).to_dict()["description"] for name in _builtin_names()}


@functools.cache
def _builtin_names() -> tuple[str, ...]:
    return tuple(sorted(e.name[:-5] for e in _scenario_dir().iterdir() if e.name.endswith(".toml")))


def _builtin(name: str) -> Scenario:
    names = _builtin_names()
    if not isinstance(name, str) or name not in names:
        close = difflib.get_close_matches(name, names, n=1) if isinstance(name, str) and len(name) <= 100 else []
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ConfigError(
            f"unknown scenario {quote(name)}{hint} (built-in: {', '.join(names)}; or give a path to a .toml file)"
        )
    return _load_builtin(name)


@functools.cache
def _load_builtin(name: str) -> Scenario:
    entry = _scenario_dir() / f"{name}.toml"
    with entry.open("rb") as f:
        return _from_toml_file(f, name, f"built-in scenario {name!r}")


#: The largest scenario file read (a built-in one is about 2 kB).
MAX_TOML_BYTES = 16 * 2**20


def _from_toml_file(f: Any, stem: str, where: str) -> Scenario:
    """A scenario from an open binary TOML file; named `stem` unless it has a
    ``name`` (docs/semantics.md §24). Errors name the file (`where`)."""
    where = name(where)
    # a scenario is a few kB; /dev/zero or a wrong file of gigabytes is not read whole
    raw = f.read(MAX_TOML_BYTES + 1)
    if len(raw) > MAX_TOML_BYTES:
        raise ConfigError(f"{where}: larger than {MAX_TOML_BYTES // 2**20} MiB: not a scenario file")
    data = _parse_toml(lambda: tomllib.load(io.BytesIO(raw)), f"{where}: not valid TOML")
    data.setdefault("name", stem)
    try:
        return Scenario(data)
    except ConfigError as e:
        raise ConfigError(f"{where}: {e}") from None


ScenarioLike = str | os.PathLike | Scenario | Mapping[str, Any]


def as_scenario(scenario: ScenarioLike) -> Scenario:
    """Anything that names a scenario, as a :class:`Scenario`.

    Parameters
    ----------
    scenario : str, path, Scenario or mapping
        A built-in name, a path to a TOML file, a scenario, or a dict.

    Returns
    -------
    Scenario

    Raises
    ------
    ConfigError
        For an unknown name, a file that does not exist or does not load, a dict
        that is not a valid scenario, or another type.
    """
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, Mapping):
        return Scenario(scenario)
    if isinstance(scenario, (str, os.PathLike)):
        s = os.fspath(scenario)
        if not isinstance(s, str):
            raise _fail("scenario", scenario, "a path must be text, not bytes")
        if isinstance(scenario, str) and not s.endswith(".toml") and os.sep not in s and not os.path.isfile(s):
            return _builtin(s)
        if not os.path.exists(s):
            raise ConfigError(f"scenario file {quote(s)} does not exist")
        return Scenario.from_toml(s)
    raise _fail(
        "scenario",
        scenario,
        f"must be a built-in name, a path to a .toml file, a Scenario or a dict, not {type(scenario).__name__}",
    )
