"""`Scenario.replace`'s quick way (values set on the resolved tree, each checked
against its default) against its full way (the changed tree resolved again as a
user's input): the same scenario, bit for bit, or the same error, for every
change either accepts or refuses, on every built-in scenario and a scenario with
a ``[montecarlo]`` table."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ftsc
from ftsc import Scenario
from ftsc.scenario import CHOICES

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = [Scenario.builtin(n) for n in ftsc.scenarios()]
SCENARIOS.append(Scenario.from_toml(ROOT / "docs" / "figures" / "tuning" / "tuned-ftsc.toml"))
assert any(sc.montecarlo for sc in SCENARIOS)


def _paths(node: Any, prefix: str = "") -> list[str]:
    """Every path of a resolved tree: tables, values, arrays of tables and their
    elements, and the first element of arrays of numbers."""
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, f"{prefix}.{k}" if prefix else k)
    elif isinstance(node, list) and node:
        if isinstance(node[0], dict):
            for i, v in enumerate(node):
                out += _paths(v, f"{prefix}.{i}")
        else:
            out.append(f"{prefix}.0")
    return out


PATHS = sorted({p for sc in SCENARIOS for p in _paths(sc.to_dict())})
# paths the quick way must leave to the full one: misspelt, a list index past the
# end or not canonical, a new [plant] override, a montecarlo key
PATHS += ["controller.positon.alpha", "disturbance.9.amplitude", "disturbance.00.amplitude", "plant.m", "plant.Jx"]
PATHS += ["montecarlo.n", "simulation", "simulation.duration.x", "", "name.x"]
STRINGS = sorted({v for values in CHOICES.values() for v in values})

values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-10, max_value=10),
    st.floats(min_value=1e-4, max_value=50),
    st.integers(min_value=-3, max_value=100),
    st.integers(min_value=10**300, max_value=10**400),
    st.booleans(),
    st.none(),
    st.sampled_from(STRINGS),
    st.text(max_size=8),
    st.lists(st.floats(min_value=-5, max_value=5), max_size=5),
    st.lists(st.integers(min_value=-5, max_value=5), min_size=3, max_size=3),
    st.lists(st.lists(st.floats(min_value=-5, max_value=5), min_size=3, max_size=3), max_size=3),
    st.builds(lambda x: np.array(x), st.lists(st.floats(min_value=0.1, max_value=5), min_size=3, max_size=3)),
    st.builds(np.float64, st.floats(min_value=0.1, max_value=5)),
    st.builds(np.int64, st.integers(min_value=0, max_value=9)),
    st.dictionaries(st.sampled_from(["alpha", "beta", "x"]), st.floats(min_value=0.1, max_value=5), max_size=2),
)


def _like(current: Any) -> st.SearchStrategy[Any]:
    """Values a user would set where `current` is: the same type near it (most
    are accepted), with ints for floats and floats for ints (which the rules of
    some fields refuse)."""
    if isinstance(current, bool):
        return st.booleans()
    if isinstance(current, (int, float)):
        scale = st.floats(min_value=0.25, max_value=4.0)
        return st.one_of(
            scale.map(lambda k: current * k),
            scale.map(lambda k: int(current * k)),
            st.just(current),
            st.floats(min_value=-1.0, max_value=1.0),
        )
    if isinstance(current, str):
        return st.sampled_from([current, *STRINGS, "z", "x"])
    if isinstance(current, list) and current and all(isinstance(v, (int, float)) for v in current):
        return st.lists(st.floats(min_value=-2.0, max_value=2.0), min_size=len(current), max_size=len(current))
    return values


def _current(sc: Scenario, path: str) -> Any:
    try:
        return sc[path]
    except (KeyError, TypeError, ValueError, IndexError):
        return None


@st.composite
def _changes(draw: Any, sc: Scenario) -> dict[str, Any]:
    out = {}
    # mostly values of this scenario, near their current values: most such
    # changes are accepted, the rest refused by one rule or another
    leaves = [p for p in PATHS if not isinstance(_current(sc, p), (dict, type(None)))]
    anywhere = st.one_of(
        st.sampled_from(leaves), st.sampled_from(leaves), st.sampled_from(leaves), st.sampled_from(PATHS)
    )
    for path in draw(st.lists(anywhere, min_size=1, max_size=3, unique=True)):
        near = draw(st.integers(0, 9)) > 0
        out[path] = draw(_like(_current(sc, path)) if near else values)
    return out


def _outcome(make: Any) -> tuple[Any, ...]:
    try:
        sc = make()
    except Exception as e:  # the kind and the message
        return ("error", type(e).__name__, str(e))
    # repr tells an int from a float, which == does not
    return ("ok", sc.to_json(), repr(sc.to_dict()), repr(sc.montecarlo))


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), sc=st.sampled_from(SCENARIOS))
def test_the_quick_way_is_the_full_way(data: Any, sc: Scenario) -> None:
    changes = data.draw(_changes(sc))
    full = _outcome(lambda: sc._replace_resolved(dict(changes)))
    quick = sc._replace_leaves(dict(changes))
    if quick is not None:
        assert _outcome(lambda: quick) == full
    assert _outcome(lambda: sc.replace(dict(changes))) == full


@pytest.mark.parametrize(
    "changes",
    [
        {"simulation.duration": 0.5},
        {"controller.position.alpha": 2},
        {"controller.attitude.gamma": 0.6, "simulation.dt": 5e-4},
        {"disturbance.0.amplitude": 0.3, "disturbance.0.channel": "y"},
        {"name": "mine", "initial.position": [0.5, 0.0, 1.0]},
        {"vehicle.m": 0.9},
    ],
)
def test_values_take_the_quick_way(changes: dict[str, Any]) -> None:
    """The quick way is taken where it applies (else the test above could pass by
    never taking it), and it gives the full way's scenario."""
    sc = Scenario.builtin("case2-do")
    quick = sc._replace_leaves(dict(changes))
    assert quick is not None
    assert _outcome(lambda: quick) == _outcome(lambda: sc._replace_resolved(dict(changes)))
    assert sc == Scenario.builtin("case2-do")  # the original is unchanged


@pytest.mark.parametrize(
    "changes",
    [
        {"controller.kind": "tsmc"},
        {"reference.kind": "setpoint"},
        {"plant.m": 0.9},
        {"montecarlo.n": 4},
        {"disturbance": []},
        {"controller.position": {"alpha": 1.0}},
        {"controller.position.alpha": -1.0},
        {"controller.position.alpha": math.nan},
        {"controller.positon.alpha": 1.0},
    ],
)
def test_kinds_tables_and_refusals_take_the_full_way(changes: dict[str, Any]) -> None:
    assert Scenario.builtin("case2-do")._replace_leaves(dict(changes)) is None


def test_a_montecarlo_table_is_checked_again_on_the_new_values() -> None:
    """The table's checks read the scenario (a relative spread of a nominal value):
    the quick way runs them on the new one, as the full way does."""
    sc = next(s for s in SCENARIOS if s.montecarlo)
    quick = sc._replace_leaves({"simulation.duration": 1.0})
    assert quick is not None and quick.montecarlo == sc.montecarlo
    assert quick["simulation.duration"] == 1.0
