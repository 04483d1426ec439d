"""The Rust path against the slow, independent pure-NumPy implementation of
docs/semantics.md in ``reference_impl.py``: the paper's runs and randomized scenarios."""

from __future__ import annotations

import numpy as np
import pytest
from reference_impl import _paper_case, reference_metrics, simulate_reference

import ftsc

SIGNALS = [name for name, _ in ftsc.SIGNALS]
# rotor speeds are square roots of ω² and near-zero ω² amplifies round-off
LOOSE = {"rotor_speed": 1e-4, "attitude_rate": 1e-7, "virtual_control": 1e-7, "torque": 1e-7}


def _compare(sc: dict, position_tol: float = 1e-9) -> None:
    ref = simulate_reference(sc)
    assert "diverged_at" not in ref
    res = ftsc.simulate(sc)
    assert res.success
    np.testing.assert_array_equal(res.t, ref["t"])
    pos_err = np.max(np.abs(res.position - ref["position"]))
    assert pos_err <= position_tol, f"max |Δposition| = {pos_err:.3g} m"
    for name in SIGNALS:
        tol = LOOSE.get(name, 1e-8)
        got, want = getattr(res, name), ref[name]
        assert got.shape == want.shape, name
        err = np.max(np.abs(got - want)) if got.size else 0.0
        assert err <= tol * max(1.0, np.max(np.abs(want))), f"{name}: max abs difference {err:.3g}"


@pytest.mark.parametrize("name", ["case1", "case1-tsmc", "case2", "case2-do"])
def test_paper_runs_match_the_reference(name):
    sc = _paper_case(name)
    sc["description"] = ftsc.Scenario.builtin(name)["description"]
    # the shipped TOML file is the paper's run as docs/semantics.md §10 describes it
    assert ftsc.Scenario(sc) == ftsc.Scenario.builtin(name)
    _compare(sc)


@pytest.mark.parametrize("name", ["case1-tsmc", "case2-do"])
def test_metrics_match_the_reference(name):
    sc = ftsc.Scenario.builtin(name).replace({"simulation.record_every": 7}).to_dict()
    want = reference_metrics(sc)
    got = ftsc.simulate(sc).metrics
    for key, w in want.items():
        np.testing.assert_allclose(got[key], w, rtol=1e-8, atol=1e-9, equal_nan=True, err_msg=key)


def _random_scenario(seed: int) -> dict:
    rng = np.random.default_rng(seed)
    u = lambda lo, hi, n=None: rng.uniform(lo, hi, n).tolist() if n else float(rng.uniform(lo, hi))  # noqa: E731
    p, r = [(7, 5), (5, 3), (9, 7), (3, 1), (9, 5), (11, 7)][rng.integers(6)]
    kind = ["ftsc", "ftsc", "tsmc"][seed % 3]

    def gains() -> dict:
        if kind == "ftsc":
            return {
                "alpha": u(0.8, 2.5),
                "beta": u(0.05, 0.5),
                "gamma": u(0.55, 0.95),
                "p": p,
                "r": r,
                "tau": u(0.15, 0.8),
                "kn": u(0.5, 2.0),
            }
        return {
            "alpha": u(1.0, 2.5),
            "beta": u(0.05, 0.3),
            "q_over_p": u(0.6, 0.9),
            "k1": u(0.5, 2.0),
            "k2": u(0.1, 0.5),
            "e_min": 1e-6,
        }

    channels = ["x", "y", "z", "phi", "theta", "psi"]
    terms = []
    for _ in range(rng.integers(0, 4)):
        ch = channels[rng.integers(6)]
        scale = 1.5 if ch in "xyz" else 0.5
        terms.append(
            {
                "channel": ch,
                "kind": ["constant", "sine"][rng.integers(2)],
                "amplitude": u(-scale, scale),
                "frequency": u(0.5, 6.0),
                "phase": u(-np.pi, np.pi),
                "t_on": u(0.0, 2.0),
            }
        )
    sc = {
        "name": f"random-{seed}",
        "simulation": {"dt": 2e-3, "duration": 3.0, "record_every": [1, 3][seed % 2]},
        "initial": {
            "position": u(-1, 1, 3),
            "velocity": u(-0.5, 0.5, 3),
            "attitude": u(-0.2, 0.2, 3),
            "attitude_rate": u(-0.3, 0.3, 3),
        },
        "reference": {"kind": "constant", "position": u(-2, 2, 3), "yaw": u(-1, 1)},
        "controller": {"kind": kind, "position": gains(), "attitude": gains()},
        "observer": {
            "position": {"enabled": bool(rng.integers(2)), "kd": u(10, 80)},
            "attitude": {"enabled": bool(rng.integers(2)), "kd": u(10, 80)},
        },
        "actuators": {"saturation": bool(seed % 4 == 1), "omega_min": 300.0, "omega_max": 1100.0},
        "disturbance": terms,
    }
    if seed % 5 == 2:  # model mismatch: the plant differs from the controller's model
        sc["plant"] = {"m": 0.625 * u(0.85, 1.15), "Ix": 2.3e-3 * u(0.9, 1.1), "kF": 2.103e-6 * u(0.95, 1.05)}
    return sc


@pytest.mark.parametrize("seed", range(10))
def test_random_scenarios_match_the_reference(seed):
    _compare(ftsc.Scenario(_random_scenario(seed)).to_dict())


def test_random_scenarios_cover_the_features():
    scs = [_random_scenario(s) for s in range(10)]
    assert {s["controller"]["kind"] for s in scs} == {"ftsc", "tsmc"}
    saturated = [ftsc.simulate(s).rotor_speed for s in scs if s["actuators"]["saturation"]]
    assert max(np.mean((w >= 1100 - 1e-9) | (w <= 300 + 1e-9)) for w in saturated) > 0.01, "no run clamps"
    assert any("plant" in s for s in scs)
    assert any(s["disturbance"] for s in scs)
    assert any(s["observer"]["position"]["enabled"] for s in scs)
    assert len({(s["controller"]["position"].get("p"), s["controller"]["position"].get("r")) for s in scs}) > 2
