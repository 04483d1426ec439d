"""Property-based tests of the input contract (issue #16): every scenario dict,
TOML text or file, every override, every ``vary`` spec and every file handed to
the loaders either works (a scenario simulates, a batch runs, a file loads) or
raises :class:`ftsc.ConfigError` whose message says where (a field path, the
file, the argument) in one line of a readable length; nothing else escapes, and
each case stays within a time (hypothesis' deadline) and a memory bound.

Inputs are drawn around the real format: the core's defaults give every table,
key and type, and each field is left out, given a plausible value, or given junk
(wrong types, NaN, huge integers, sets, deep nesting, long strings, non-ASCII
digits, misspelt keys). Files start from ones ftsc wrote and are damaged: arrays
dropped, reshaped or retyped, metadata edited, bytes flipped, files cut.

Profiles: ``ci`` (the default; deterministic, ``derandomize=True``, sized for
well under a minute on a 2-core machine) and ``thorough`` (thousands of random
cases): ``FTSC_HYPOTHESIS_PROFILE=thorough python -m pytest tests/test_properties.py``.
With ``FTSC_HYPOTHESIS_REPORT=FILE`` the counts of outcomes (named ConfigErrors,
successes) are written to FILE as JSON.
"""

from __future__ import annotations

import collections
import contextlib
import copy
import io
import json
import math
import os
import re
import shutil
import tempfile
import tracemalloc
import warnings
from datetime import timedelta
from pathlib import Path
from typing import Any

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import ftsc  # noqa: E402
from ftsc import ConfigError, DivergenceError, Scenario, _core, schema  # noqa: E402
from ftsc._toml import dumps as toml_dumps  # noqa: E402
from ftsc.errors import NumericalWarning  # noqa: E402

# --- profiles ------------------------------------------------------------------------------------
_COMMON = {
    "database": None,  # nothing written to the work tree
    "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
    "print_blob": True,
}
settings.register_profile("ci", derandomize=True, max_examples=60, deadline=timedelta(seconds=10), **_COMMON)
settings.register_profile("thorough", max_examples=1500, deadline=timedelta(seconds=30), **_COMMON)
PROFILE = settings.get_profile(os.environ.get("FTSC_HYPOTHESIS_PROFILE", "ci"))


def _examples(weight: float) -> settings:
    """The profile with `weight` times its examples (a slow property gets fewer)."""
    return settings(PROFILE, max_examples=max(5, int(PROFILE.max_examples * weight)))


#: Peak Python memory one case may take (tracemalloc; numpy's arrays included).
MEMORY_LIMIT = 512 * 2**20

OUTCOMES: collections.Counter = collections.Counter()


@pytest.fixture(scope="module", autouse=True)
def _report():
    yield
    path = os.environ.get("FTSC_HYPOTHESIS_REPORT")
    counts: dict[str, dict[str, int]] = {}
    for (test, outcome), k in sorted(OUTCOMES.items()):
        counts.setdefault(test, {})[outcome] = k
    if path:
        Path(path).write_text(json.dumps(counts, indent=2) + "\n", encoding="utf-8")
    shutil.rmtree(_DIR, ignore_errors=True)


# --- the contract --------------------------------------------------------------------------------
_DEFAULTS: dict[str, Any] = json.loads(_core.defaults())
SCENARIO = _DEFAULTS["scenario"]
#: Where a message may say the trouble is: a table of the scenario or a word of the API.
ROOTS = set(SCENARIO) | {
    "scenario",
    "montecarlo",
    "overrides",
    "TOML text",
    "not valid TOML",
    "n",
    "seed",
    "threads",
    "chunk_size",
    "record_every",
    "max_memory",
    "signals",
}


def _names_where(message: str, roots: set[str], text: str = "") -> bool:
    """Whether `message` starts with where: a root, the root of a path (``simulation.dt``),
    either quoted (a path with spaces or control characters is shown quoted), or a
    key of the drawn (and edited) TOML `text`."""
    head = re.split(r" = |: ", message, maxsplit=1)[0]
    bare = head.strip("'\"")
    if text and bare and bare.split(".")[0] in text:
        return True
    return bool(head) and any(h == r or h.startswith((r + ".", r + ":", r + " ")) for h in (head, bare) for r in roots)


class _Bounded:
    """Runs a case under tracemalloc and checks the peak of Python allocations."""

    def __enter__(self):
        tracemalloc.start()
        return self

    def __exit__(self, *exc):
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        assert peak <= MEMORY_LIMIT, f"the case took {peak / 2**20:.0f} MiB"
        return False


def _contract(test: str, action, roots: set[str], text: str = "") -> Any:
    """`action()` either returns (the outcome "ok") or raises a ConfigError naming
    one of `roots` (the outcome "ConfigError"); anything else fails the test."""
    with _Bounded(), warnings.catch_warnings():
        warnings.simplefilter("ignore", NumericalWarning)
        try:
            out = action()
        except ConfigError as e:
            message = str(e)
            assert message and "\n" not in message and len(message) <= 1000, message[:2000]
            assert _names_where(message, roots, text), f"the message does not say where: {message}"
            OUTCOMES[(test, "ConfigError")] += 1
            return None
        except DivergenceError:  # a scenario that simulates, and diverges: a named outcome
            OUTCOMES[(test, "diverged")] += 1
            return None
    OUTCOMES[(test, "ok")] += 1
    return out


def _short(sc: Scenario) -> Scenario:
    """`sc` cut to at most 0.05 s and 2000 steps, to simulate it in bounded time."""
    duration = min(float(sc["simulation.duration"]), 0.05)
    changes: dict[str, Any] = {"simulation.duration": duration}
    if duration / float(sc["simulation.dt"]) > 2000:
        changes["simulation.dt"] = duration / 2000
    return sc.replace(changes)


def _simulate(sc: Scenario) -> Any:
    return ftsc.simulate(_short(sc))


# --- values --------------------------------------------------------------------------------------
class _DeepList(list):
    """A list nested 400 deep, with a short repr (hypothesis prints its examples)."""

    def __repr__(self) -> str:
        return "<a list nested 400 deep>"


class _DeepDict(dict):
    def __repr__(self) -> str:
        return "<a dict nested 400 deep>"


_DEEP_LIST = _DeepList()
_DEEP_DICT = _DeepDict()
_inner_list: list = []
_inner_dict: dict = {}
for _ in range(400):
    _inner_list, _inner_dict = [_inner_list], {"a": _inner_dict}
_DEEP_LIST.append(_inner_list)
_DEEP_DICT["a"] = _inner_dict


def _often(good: st.SearchStrategy, other: st.SearchStrategy, odds: int = 3) -> st.SearchStrategy:
    """`good` `odds` times as often as `other` (``st.one_of`` of one strategy
    repeated would not weigh it: it draws its distinct branches evenly)."""
    return st.integers(0, odds).flatmap(lambda k: other if k == 0 else good)


def _big(text: str):
    """A big value made when drawn, so that no strategy's repr holds it."""
    return st.builds(eval, st.just(text))


_SCALAR_JUNK = st.one_of(
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([2**53 + 1, 2**64, -1, 0]),
    _big("10**400"),
    _big("-(10**400)"),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.sampled_from(["", "1.0", "\u0661", "nan", "a\x00b"]),
    _big("'x' * 100_000"),
    st.lists(st.one_of(st.floats(), st.integers(-10, 10), st.text(max_size=3)), max_size=5),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=3),
    st.just([[1.0, 2.0], [3.0]]),
)
_PYTHON_JUNK = st.one_of(
    _SCALAR_JUNK,
    st.none(),
    st.just("\ud800"),
    st.binary(max_size=8),
    st.builds(lambda: _DEEP_LIST),
    st.builds(lambda: _DEEP_DICT),
    st.sampled_from([(), complex(1, 2)]),
    st.sets(st.integers(-5, 5), max_size=4),
    st.frozensets(st.floats(-1, 1), max_size=3),
    st.sampled_from([np.float64(0.5), np.int64(3), np.bool_(True)]),
    st.builds(lambda: np.array([1.0, 2.0, 3.0])),
    st.builds(lambda: np.array([[1.0]])),
)
#: Junk of every kind a Python caller can pass; behind a short repr (hypothesis
#: prints its strategies, and a repr of every field's junk is megabytes).
JUNK = st.deferred(lambda: _PYTHON_JUNK)
#: Junk that TOML can write (no None, sets, bytes, numpy values).
TOML_JUNK = st.deferred(lambda: _SCALAR_JUNK)

_FLOAT_NEAR = st.one_of(
    st.sampled_from([0.0, -1.0, 1.0, 0.5, 2.0, 1e-9, 1e9, 1e300, -1e300]),
    st.floats(min_value=-1e3, max_value=1e3, allow_nan=False),
)


def _float_like(default: float) -> st.SearchStrategy:
    """Near the default (within a factor of 2, or its sign flipped), or anywhere."""
    near = st.floats(0.5, 2.0).map(lambda f: default * f if default else f - 0.5)
    return st.one_of(st.just(default), near, near, _FLOAT_NEAR)


_SMALL = st.one_of(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0), _FLOAT_NEAR)


def _leaf(path: str, default: Any, junk: st.SearchStrategy | None = JUNK) -> st.SearchStrategy:
    """Plausible values of the field at `path` (its default's type), or `junk`."""
    if isinstance(default, bool):
        good: st.SearchStrategy = st.booleans()
    elif isinstance(default, str):
        key = ".".join("*" if p.isdigit() else p for p in path.split("."))
        choices = schema.CHOICES.get(key)
        good = st.sampled_from([*choices, *choices, "circle", "fsmc"]) if choices else st.text(max_size=20)
    elif isinstance(default, int):
        good = st.one_of(
            st.just(default), st.integers(1, 20), st.integers(-3, 50), st.sampled_from([2**53 - 1, 2**53, 10**6])
        )
    elif isinstance(default, float):
        good = _float_like(default)
    elif isinstance(default, list) and path in schema.FREE_LENGTH_LISTS:
        width = len(default[0]) if default and isinstance(default[0], list) else None
        item = st.lists(_SMALL, min_size=width, max_size=width) if width else _SMALL
        good = st.one_of(
            st.just(copy.deepcopy(default)),
            st.lists(item, max_size=6),
            st.lists(item, min_size=30, max_size=40),
        )
        times = st.lists(st.floats(0, 50), min_size=2, max_size=6).map(sorted)
        if path.endswith("times"):
            good = st.one_of(good, times, times, st.just([0.0, 1.0, 1e20]))
    elif isinstance(default, list):
        n = len(default)
        near = st.lists(st.floats(0.0, 1.0) if all(x == 0 for x in default) else _SMALL, min_size=n, max_size=n)
        good = st.one_of(
            st.just(copy.deepcopy(default)),
            near,
            near.map(tuple),
            st.lists(_FLOAT_NEAR, min_size=max(0, n - 1), max_size=n + 1),
        )
    else:  # pragma: no cover
        raise AssertionError(path)
    # junk one time in four, so that a drawn table of many fields still often holds
    return _often(good, junk) if junk is not None else good


def _table(path: str, default: dict[str, Any], junk: st.SearchStrategy, depth: int = 0) -> st.SearchStrategy:
    """A (partial) table like `default`, with keys left out, values drawn by
    :func:`_leaf`, kinded tables of a drawn kind, and now and then a key that is
    not in it; a table below the top may be `junk` itself."""
    fields = {}
    for key, value in default.items():
        sub = f"{path}.{key}" if path else key
        fields[key] = _field(sub, value, junk, depth + 1)
    optional = st.fixed_dictionaries({}, optional=fields)
    stray = st.dictionaries(
        st.one_of(st.sampled_from(["dtt", "kind ", "Alpha", "p ", "m", "x", "montecarlo", ""]), st.text(max_size=6)),
        junk,
        max_size=1,
    )
    return st.one_of(
        optional, st.tuples(optional, stray).map(lambda ab: {**ab[0], **ab[1]}), junk if depth else st.nothing()
    )


def _field(path: str, default: Any, junk: st.SearchStrategy, depth: int) -> st.SearchStrategy:
    if path in ("controller", "reference"):
        kinds = sorted(_DEFAULTS[path])
        return st.sampled_from(kinds).flatmap(lambda k: _table(path, _DEFAULTS[path][k], junk, depth))
    if path in schema.TABLE_LISTS:
        element = _DEFAULTS["disturbance"] if path == "disturbance" else _DEFAULTS["gust"]
        return st.one_of(st.lists(_table(f"{path}.0", element, junk, depth), max_size=3), junk)
    if path == "plant":
        extra = {k: _leaf(f"plant.{k}", SCENARIO["vehicle"][k], junk) for k in schema.PLANT_OVERRIDES}
        return st.tuples(_table(path, default, junk, depth), st.fixed_dictionaries({}, optional=extra)).map(
            lambda ab: {**ab[0], **ab[1]} if isinstance(ab[0], dict) else ab[0]
        )
    if isinstance(default, dict):
        return _table(path, default, junk, depth)
    return _leaf(path, default, junk)


def _montecarlo(junk: st.SearchStrategy, vary: st.SearchStrategy) -> st.SearchStrategy:
    return st.fixed_dictionaries(
        {},
        optional={
            "n": st.one_of(st.integers(-2, 5), junk),
            "seed": st.one_of(st.integers(0, 2**64 + 2), junk),
            "vary": vary,
        },
    )


def _nest(changes: list[tuple[str, Any]]) -> dict[str, Any]:
    """A scenario dict holding just `changes` (field path → value)."""
    out: dict[str, Any] = {}
    for path, value in changes:
        *tables, key = path.split(".")
        node = out
        for t in tables:
            node = node.setdefault(t, {}) if isinstance(node.get(t, {}), dict) else {}
        node[key] = value
    return out


def _few(junk: st.SearchStrategy | None) -> st.SearchStrategy:
    """A scenario of a few fields changed from the defaults (most such run)."""
    leaves = [(p, v) for p, v in _leaf_paths(SCENARIO) if not any(part.isdigit() for part in p.split("."))]
    change = st.sampled_from(leaves).flatmap(lambda leaf: st.tuples(st.just(leaf[0]), _leaf(*leaf, junk=junk)))
    return st.lists(change, max_size=4).map(_nest)


def _scenarios(junk: st.SearchStrategy, vary: st.SearchStrategy) -> st.SearchStrategy:
    top = _often(_few(None), st.one_of(_few(junk), _table("", SCENARIO, junk)), odds=1)
    return st.one_of(top, st.tuples(top, _montecarlo(junk, vary)).map(lambda ab: {**ab[0], "montecarlo": ab[1]}))


#: Scenario dicts (or junk instead of one), behind short reprs.
SCENARIOS = st.deferred(lambda: _often(_scenarios(JUNK, VARY), JUNK, odds=5))
#: The same, of what TOML can write (a TOML table at the top).
TOML_SCENARIOS = st.deferred(lambda: _scenarios(TOML_JUNK, TOML_VARY))


def _roots_of(data: Any) -> set[str]:
    return ROOTS | ({str(k) for k in data} if isinstance(data, dict) else set())


# --- scenario dicts and TOML texts -----------------------------------------------------------------
def _run(sc: Scenario) -> Any:
    out = _simulate(sc)
    table = sc.montecarlo
    if "vary" in table:  # the file's batch, two runs of it
        ftsc.monte_carlo(_short(sc), 2, progress=False, threads=1)
    return out


@_examples(1.5)
@given(SCENARIOS)
def test_a_scenario_dict_simulates_or_is_named(data):
    _contract("dict", lambda: _run(Scenario(data)), _roots_of(data))


def _dumps(data: dict[str, Any]) -> str:
    """`data` as TOML text (ftsc's writer); data it cannot write (a table inside an
    array of numbers) is not drawn."""
    try:
        return toml_dumps(data)
    except TypeError:
        hypothesis.assume(False)
        raise AssertionError from None  # pragma: no cover


def _mutate_text(text: str, edits: list[tuple[int, int, str]]) -> str:
    for at, cut, insert in edits:
        k = at % (len(text) + 1)
        text = text[:k] + insert + text[k + cut :]
    return text


TOML_EDITS = st.lists(
    st.tuples(
        st.integers(0, 10**6),
        st.integers(0, 8),
        st.one_of(
            st.sampled_from(["[", "]", "=", '"', "\n", "[[", "{", "}", ",", "#", "0x", "e"]),
            _big("'\\nv = ' + '[' * 3000 + ']' * 3000 + '\\n'"),  # deeper than Python recurses
            _big("'\\nv = 1' + '0' * 5000"),  # more digits than Python converts
            st.text(max_size=4),
        ),
    ),
    max_size=3,
)


@_examples(1.5)
@given(TOML_SCENARIOS, TOML_EDITS)
def test_a_toml_text_simulates_or_is_named(data, edits):
    text = _mutate_text(_dumps(data), edits)
    _contract("toml text", lambda: _run(Scenario.from_toml_string(text)), _roots_of(data), text)


_DIR = Path(tempfile.mkdtemp(prefix="ftsc-properties-"))


@_examples(0.75)
@given(
    TOML_SCENARIOS,
    st.lists(st.tuples(st.integers(0, 10**6), st.binary(min_size=1, max_size=3)), max_size=3),
)
def test_a_toml_file_simulates_or_is_named(data, flips):
    raw = bytearray(_dumps(data).encode("utf-8"))
    for at, b in flips:  # bytes overwritten: invalid UTF-8 among them
        k = at % (len(raw) + 1)
        raw[k : k + len(b)] = b
    path = _DIR / "drawn.toml"
    path.write_bytes(bytes(raw))
    _contract("toml file", lambda: _run(Scenario.from_toml(path)), _roots_of(data) | {str(path)})


# --- overrides -------------------------------------------------------------------------------------
def _leaf_paths(node: Any, path: str = "") -> list[tuple[str, Any]]:
    if isinstance(node, dict):
        return [p for k, v in node.items() for p in _leaf_paths(v, f"{path}.{k}" if path else k)]
    out = [(path, node)]
    if isinstance(node, list) and node and not isinstance(node[0], dict):
        out += [(f"{path}.{k}", v) for k, v in enumerate(node)]
    return out


_BASE = Scenario(
    {
        "disturbance": [{"amplitude": 1.0}],
        "plant": {"model": "rigid-body", "drag_linear": [0.1, 0.1, 0.1]},
        "wind": {"gusts": [{"t_on": 1.0}]},
    }
)
LEAVES = (
    # the base's own fields three times as often as those of the other kinds
    _leaf_paths(_BASE.to_dict()) * 3
    + [
        (f"controller.{t}.{k}", v)
        for kind in ("tsmc", "pid")
        for t in ("position", "attitude")
        for k, v in _DEFAULTS["controller"][kind][t].items()
    ]
    + [(f"reference.{k}", v) for kind, table in _DEFAULTS["reference"].items() for k, v in table.items()]
)


def _mangle(path: str, how: int, extra: str) -> str:
    parts = path.split(".")
    if how == 1:
        return path + ".x"
    if how == 2:
        return path.replace(".0", ".\u0660").replace(".1", ".+1")
    if how == 3:
        return path + "."
    if how == 4:
        return ".".join([*parts[:-1], parts[-1] + extra])
    if how == 5:
        return extra
    if how == 6:
        return path.replace(".", "..", 1)
    return path


OVERRIDES = st.lists(
    st.sampled_from(LEAVES).flatmap(
        lambda leaf: st.tuples(st.just(leaf[0]), st.integers(0, 30), st.text(max_size=5), _leaf(*leaf, junk=JUNK))
    ),
    min_size=1,
    max_size=4,
)


@_examples(1.5)
@given(OVERRIDES, st.booleans())
def test_overrides_simulate_or_are_named(drawn, as_kwargs):
    changes: dict[str, Any] = {}
    for path, how, extra, value in drawn:
        changes[_mangle(path, how, extra)] = value
    roots = ROOTS | {p.split(".")[0] for p in changes}
    if as_kwargs:
        kwargs = {p.replace(".", "__"): v for p, v in changes.items()}
        _contract("overrides", lambda: _simulate(_BASE.replace(**kwargs)), roots)
    else:
        _contract("overrides", lambda: _simulate(_BASE.replace(changes)), roots)


# --- vary specs ------------------------------------------------------------------------------------
NUMBER = st.one_of(
    st.floats(min_value=-10, max_value=10, allow_nan=False),
    st.sampled_from([0, 1, -1, 0.5, 1e308, math.inf, math.nan, True]),
    _big("10**400"),
)
_NUMERIC_LEAVES = [
    p for p, v in _leaf_paths(_BASE.to_dict()) if isinstance(v, (int, float)) and not isinstance(v, bool)
]
_GOOD_PATHS = st.sampled_from(_NUMERIC_LEAVES + [f"plant.{k}" for k in schema.PLANT_OVERRIDES])
TEXT_PATHS = _often(
    _GOOD_PATHS,
    st.one_of(
        st.sampled_from(["plant.model", "name", "controller.position", "initial.position.3", "plant.mm", ""]),
        _big("'x' * 500"),
        st.tuples(st.sampled_from(_NUMERIC_LEAVES), st.integers(0, 12), st.text(max_size=4)).map(lambda t: _mangle(*t)),
    ),
)
PATHS = _often(TEXT_PATHS, st.deferred(lambda: _PYTHON_JUNK).filter(lambda p: _hashable(p)), odds=5)


def _hashable(x: Any) -> bool:
    try:
        hash(x)
    except TypeError:
        return False
    return True


def _call(name: str, args: list[Any], kwargs: dict[str, Any]) -> str:
    inner = [repr(a) for a in args] + [f"{k}={v!r}" for k, v in kwargs.items()]
    return f"{name}({', '.join(inner)})"


DIST_NAMES = st.sampled_from(["uniform", "normal", "relative", "choice", "gauss", "", "Uniform"])


def _dists(junk: st.SearchStrategy) -> st.SearchStrategy:
    """Distributions in every form: strings (well formed or not), tables, junk."""
    good = st.sampled_from(
        ["uniform(0.9, 1.1)", "relative(0.1)", "normal(1, 0.1, low=0.5)", "choice([1, 2])", "relative(±0.3)"]
    )
    return _often(
        good,
        st.one_of(
            st.tuples(
                DIST_NAMES,
                st.lists(NUMBER, max_size=3),
                st.dictionaries(st.sampled_from(["low", "high", "sd"]), NUMBER, max_size=2),
            ).map(lambda t: _call(*t)),
            st.lists(NUMBER, max_size=4).map(lambda v: f"choice({v!r})"),
            st.floats(0, 2).map(lambda f: f"relative(±{f})"),
            st.fixed_dictionaries(
                {"dist": st.one_of(DIST_NAMES, junk)},
                optional={
                    "low": NUMBER,
                    "high": NUMBER,
                    "mean": NUMBER,
                    "sd": NUMBER,
                    "fraction": NUMBER,
                    "values": st.one_of(st.lists(NUMBER, max_size=3), junk),
                },
            ),
            st.text(max_size=20),
            st.sampled_from(["uniform(1, 2", "__import__('os')", "uniform(*[1, 2])", "normal(0, 1, low=2, high=1)"]),
            _big("'choice(' + '[' * 400 + ']' * 400 + ')'"),
            _big("'x' * 200_000"),
            junk,
        ),
    )


VARY = st.deferred(lambda: _often(st.dictionaries(PATHS, _dists(JUNK), max_size=3), JUNK))
TOML_VARY = st.deferred(lambda: st.dictionaries(TEXT_PATHS, _dists(TOML_JUNK), max_size=3))
_SHORT = Scenario.builtin("case2-do").replace({"simulation.duration": 0.05})


@_examples(1.0)
@given(VARY, st.integers(0, 3), st.integers(0, 2**64 - 1))
def test_vary_specs_run_or_are_named(vary, n, seed):
    roots = ROOTS | {"montecarlo"}
    if isinstance(vary, dict):
        roots |= {str(p).split(".")[0] for p in vary}
    _contract("vary", lambda: ftsc.monte_carlo(_SHORT, n, seed=seed, vary=vary, progress=False, threads=1), roots)


@_examples(0.5)
@given(st.deferred(lambda: _table("", SCENARIO, JUNK)), VARY)
def test_vary_specs_in_a_montecarlo_table_load_or_are_named(data, vary):
    data = {**data, "montecarlo": {"n": 2, "vary": vary}}
    _contract("vary table", lambda: _run(Scenario(data)), _roots_of(data))


# --- the file loaders ----------------------------------------------------------------------------
_SAVED = _DIR / "saved"
_SAVED.mkdir()
_RESULT = ftsc.simulate(_SHORT)
_RESULT.save(_SAVED / "run.npz")
_BATCH = ftsc.monte_carlo(_SHORT, 4, seed=3, vary={"plant.m": ftsc.relative(0.2)}, progress=False)
for _suffix in (".npz", ".csv", ".parquet"):
    with contextlib.suppress(ImportError):  # .parquet without pyarrow
        _BATCH.save(_SAVED / f"mc{_suffix}")


def _arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


ARRAYS = st.one_of(
    st.tuples(st.sampled_from(["f8", "i4", "U7", "?", "c16", "f4"]), st.lists(st.integers(0, 5), max_size=3)).map(
        lambda t: np.zeros(tuple(t[1]), dtype=t[0])
    ),
    st.sampled_from([np.array("not json"), np.array("{}"), np.array('{"success": true}'), np.array(["a", "b"])]),
    st.just(np.array([object()], dtype=object)),
)
ARRAY_EDITS = st.lists(
    st.tuples(
        st.sampled_from(["drop", "replace", "add", "slice", "json"]), st.integers(0, 100), ARRAYS, st.text(max_size=6)
    ),
    max_size=3,
)
BYTE_EDITS = st.lists(st.tuples(st.integers(0, 10**7), st.binary(min_size=1, max_size=4)), max_size=3)


def _edit_arrays(arrays: dict[str, np.ndarray], edits) -> dict[str, np.ndarray]:
    for how, k, value, text in edits:
        names = sorted(arrays)
        if not names:
            break
        name = names[k % len(names)]
        if how == "drop":
            arrays.pop(name)
        elif how == "replace":
            arrays[name] = value
        elif how == "add":
            arrays[f"extra{text}"] = value
        elif how == "slice" and arrays[name].ndim:
            arrays[name] = arrays[name][: k % (arrays[name].shape[0] + 1)]
        elif how == "json" and arrays[name].dtype.kind == "U" and arrays[name].ndim == 0:
            s = str(arrays[name])
            cut = k % (len(s) + 1)
            arrays[name] = np.array(s[:cut] + text + s[cut + len(text) :])
    return arrays


def _write_npz(path: Path, arrays: dict[str, np.ndarray], cut: int | None, flips) -> None:
    buf = io.BytesIO()
    np.savez(buf, **arrays)  # object arrays are pickled: the loaders must refuse them
    raw = bytearray(buf.getvalue())
    for at, b in flips:
        k = at % (len(raw) + 1)
        raw[k : k + len(b)] = b
    if cut is not None:
        raw = raw[: cut % (len(raw) + 1)]
    path.write_bytes(bytes(raw))


@_examples(1.0)
@given(ARRAY_EDITS, st.one_of(st.none(), st.integers(0, 10**6)), BYTE_EDITS)
def test_a_result_file_loads_or_is_named(edits, cut, flips):
    path = _DIR / "drawn-run.npz"
    _write_npz(path, _edit_arrays(_arrays(_SAVED / "run.npz"), edits), cut, flips)
    _contract("load npz", lambda: ftsc.load(path), {str(path)})


@_examples(1.0)
@given(ARRAY_EDITS, st.one_of(st.none(), st.integers(0, 10**6)), BYTE_EDITS)
def test_an_npz_table_loads_or_is_named(edits, cut, flips):
    path = _DIR / "drawn-mc.npz"
    _write_npz(path, _edit_arrays(_arrays(_SAVED / "mc.npz"), edits), cut, flips)
    _contract("load_montecarlo npz", lambda: ftsc.load_montecarlo(path), {str(path)})


LINE_EDITS = st.lists(
    st.tuples(
        st.sampled_from(["drop", "dup", "cell", "text"]), st.integers(0, 100), st.integers(0, 200), st.text(max_size=8)
    ),
    max_size=4,
)


@_examples(1.0)
@given(LINE_EDITS, BYTE_EDITS)
def test_a_csv_table_loads_or_is_named(edits, flips):
    lines = (_SAVED / "mc.csv").read_text(encoding="utf-8").splitlines()
    for how, k, j, text in edits:
        if not lines:
            break
        i = k % len(lines)
        if how == "drop":
            lines.pop(i)
        elif how == "dup":
            lines.insert(i, lines[i])
        elif how == "cell":
            cells = lines[i].split(",")
            cells[j % len(cells)] = text
            lines[i] = ",".join(cells)
        else:
            lines[i] = _mutate_text(lines[i], [(j, len(text), text)])
    raw = bytearray("\n".join(lines).encode("utf-8", "surrogatepass"))
    for at, b in flips:
        k = at % (len(raw) + 1)
        raw[k : k + len(b)] = b
    path = _DIR / "drawn-mc.csv"
    path.write_bytes(bytes(raw))
    _contract("load_montecarlo csv", lambda: ftsc.load_montecarlo(path), {str(path)})


@_examples(0.75)
@given(
    st.lists(
        st.tuples(st.sampled_from(["drop", "retype", "meta", "rename"]), st.integers(0, 100), st.text(max_size=6)),
        max_size=3,
    ),
    BYTE_EDITS,
)
def test_a_parquet_table_loads_or_is_named(edits, flips):
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    t = pq.read_table(_SAVED / "mc.parquet")
    for how, k, text in edits:
        if not t.num_columns:
            break
        i = k % t.num_columns
        name = t.column_names[i]
        if how == "drop":
            t = t.remove_column(i)
        elif how == "retype":
            kinds = [pa.array([text] * t.num_rows), pa.array([[1.0]] * t.num_rows), pa.array([k] * t.num_rows)]
            t = t.set_column(i, name, kinds[k % 3])
        elif how == "rename":
            t = t.rename_columns([text if c == name else c for c in t.column_names])
        else:
            meta = (t.schema.metadata or {}).get(b"ftsc", b"")
            cut = k % (len(meta) + 1)
            t = t.replace_schema_metadata({b"ftsc": meta[:cut] + text.encode("utf-8", "surrogatepass")})
    buf = io.BytesIO()
    pq.write_table(t, buf)
    raw = bytearray(buf.getvalue())
    for at, b in flips:
        k = at % (len(raw) + 1)
        raw[k : k + len(b)] = b
    path = _DIR / "drawn-mc.parquet"
    path.write_bytes(bytes(raw))
    _contract("load_montecarlo parquet", lambda: ftsc.load_montecarlo(path), {str(path)})


def test_the_contract_checker_can_fail():
    # a bare ValueError, a message without a place and a memory hog all fail
    with pytest.raises(ValueError):
        _contract("self", lambda: int("x"), ROOTS)
    with pytest.raises(AssertionError, match="does not say where"):
        _contract("self", lambda: (_ for _ in ()).throw(ConfigError("something went wrong")), ROOTS)
    with pytest.raises(AssertionError, match="MiB"):
        _contract("self", lambda: np.ones(MEMORY_LIMIT // 8 + 2**20), ROOTS)
    assert _names_where("simulation.dt = 0: must be > 0", ROOTS)
    assert not _names_where("must be > 0", ROOTS)
