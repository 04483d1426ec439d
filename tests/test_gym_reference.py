"""The references ftsc.gym samples in numpy (ftsc/gym/_reference.py) against the
core's own samples, for every kind it supports, with different values per lane.

The core samples a reference inside its controller only. Evaluated at a reset on
the zero state, ftsc's controller gives ``e = 0 − X_d``, so ``P_d = −e`` and
``ψ_d`` is the third attitude command; the sliding variable
``s = ė + α e + β sig(e, γ)`` with ``ė = 0 − Ẋ_d`` gives ``Ṗ_d`` and ``ψ̇_d``; and
(25) with ``D̂ = 0`` at a reset, ``U_p = P̈_d − sig(s/τ, r/p) − k_n s``, gives
``P̈_d``. The accelerations are also checked against central differences of the
velocities.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("gymnasium")

import ftsc
from ftsc import _core
from ftsc.gym._reference import KINDS, References

CASES = {
    "constant": [{"position": [1.0, -2.0, 3.0], "yaw": 0.7}, {"position": [0.0, 0.5, 1.0], "yaw": -4.0}],
    "step": [
        {"start": [0, 0, 1], "start_yaw": 0.1, "position": [2, -1, 3], "yaw": 1.0, "t0": 0.5, "smoothing": 0.4},
        {"start": [1, 1, 1], "start_yaw": 0.0, "position": [0, 2, 2], "yaw": -0.5, "t0": 1.0, "smoothing": 0.0},
    ],
    "helix": [
        {"center": [0, 0, 1], "radius": 2.0, "omega": 0.5, "phase": 0.3, "climb_rate": 0.2, "yaw_mode": "tangent"},
        {
            "center": [1, -1, 2],
            "radius": 1.0,
            "omega": -0.8,
            "phase": 0.0,
            "climb_rate": 0.0,
            "yaw": 0.4,
            "yaw_rate": 0.1,
            "yaw_mode": "constant",
        },
        {
            "center": [0, 0, 2],
            "radius": 0.5,
            "omega": -1.2,
            "phase": 2.0,
            "yaw": 0.2,
            "yaw_rate": -0.3,
            "yaw_mode": "tangent",
        },
    ],
    "lissajous": [
        {"center": [0, 0, 2], "amplitude": [1, 0.5, 0.3], "frequency": [0.5, 1.0, 0.7], "phase": [0.1, 0.2, 0.3]},
        {
            "center": [1, 2, 3],
            "amplitude": [2, 1, 0],
            "frequency": [0.2, 0.4, 0],
            "phase": [0, 1, 0],
            "yaw": 1.0,
            "yaw_rate": 0.2,
        },
    ],
    "figure8": [
        {"center": [0, 0, 2], "size": 2.0, "omega": 0.6},
        {"center": [1, 0, 1], "size": 1.0, "omega": -0.3, "yaw": 0.5, "yaw_rate": 0.05},
    ],
}
TIMES = [0.0, 0.2, 0.5, 0.73, 1.0, 1.5, 2.9, 7.25, 31.0]


def _sig(x: np.ndarray, a: float) -> np.ndarray:
    return np.sign(x) * np.abs(x) ** a


def _core_samples(scs: list[ftsc.Scenario], t: float) -> tuple[np.ndarray, ...]:
    """P_d, Ṗ_d, P̈_d, ψ_d, ψ̇_d of the core's controller at `t` (see the module doc)."""
    ctrl = _core.ControllerStepper([s.to_json() for s in scs])
    c = ctrl.reset(t, np.zeros((len(scs), 12)))
    e, s = c["error"], c["sliding"]
    gp, ga = scs[0]["controller.position"], scs[0]["controller.attitude"]
    pos = -e[:, :3]
    vel = -(s[:, :3] - gp["alpha"] * e[:, :3] - gp["beta"] * _sig(e[:, :3], gp["gamma"]))
    feedback = _sig(s[:, :3] / gp["tau"], gp["r"] / gp["p"]) + gp["kn"] * s[:, :3]
    acc = c["virtual_control"] + feedback
    yaw = c["attitude_command"][:, 2]
    yaw_rate = -(s[:, 5] - ga["alpha"] * e[:, 5] - ga["beta"] * _sig(e[:, 5], ga["gamma"]))
    return pos, vel, acc, yaw, yaw_rate


def test_every_kind_is_tested():
    assert set(CASES) == set(KINDS)


@pytest.mark.parametrize("kind", list(CASES))
def test_numpy_samples_are_the_cores(kind):
    scs = [ftsc.Scenario({"reference": {"kind": kind, **params}}) for params in CASES[kind]]
    refs = References([s["reference"] for s in scs])
    n = len(scs)
    for t in TIMES:
        got = refs.sample(np.full(n, t))
        want = _core_samples(scs, t)
        for name, g, w in zip(("position", "velocity", "acceleration", "yaw", "yaw rate"), got, want):
            np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-9, err_msg=f"{kind} {name} at t = {t}")
        # positions and yaw: the same formulas, sines to an ulp or two
        np.testing.assert_allclose(got[0], want[0], rtol=0, atol=1e-14 * max(1.0, np.abs(want[0]).max()))
        np.testing.assert_allclose(got[3], want[3], rtol=0, atol=1e-14 * max(1.0, np.abs(want[3]).max()))
        # the reference as a state, and the acceleration beside it
        state, acc = refs.state(np.full(n, t))
        np.testing.assert_array_equal(state[:, 0:3], got[0])
        np.testing.assert_array_equal(state[:, 5], got[3])
        np.testing.assert_array_equal(state[:, 6:9], got[1])
        np.testing.assert_array_equal(state[:, 11], got[4])
        assert not state[:, [3, 4, 9, 10]].any()
        np.testing.assert_array_equal(acc, got[2])


@pytest.mark.parametrize("kind", list(CASES))
def test_derivatives_are_those_of_the_samples(kind):
    scs = [ftsc.Scenario({"reference": {"kind": kind, **params}}) for params in CASES[kind]]
    refs = References([s["reference"] for s in scs])
    n, h = len(scs), 1e-5
    for t in (0.3, 1.7, 4.1):  # away from the raw step's jump at t0
        lo, mid, hi = (refs.sample(np.full(n, t + d)) for d in (-h, 0.0, h))
        np.testing.assert_allclose((hi[0] - lo[0]) / (2 * h), mid[1], atol=1e-6)
        np.testing.assert_allclose((hi[1] - lo[1]) / (2 * h), mid[2], atol=1e-6)
        np.testing.assert_allclose((hi[3] - lo[3]) / (2 * h), mid[4], atol=1e-6)


def test_lanes_at_their_own_times_and_new_parameters():
    tables = [ftsc.Scenario({"reference": {"kind": "helix", **p}})["reference"] for p in CASES["helix"]]
    refs = References(tables)
    t = np.array([0.1, 2.0, 5.5])
    got = refs.sample(t)
    for i in range(3):
        one = References([tables[i]]).sample(t[i : i + 1])
        for g, o in zip(got, one):
            np.testing.assert_array_equal(g[i], o[0])
    refs.set([1], [tables[0]])
    again = refs.sample(np.array([0.1, 0.1, 5.5]))
    np.testing.assert_array_equal(again[0][1], got[0][0])
    assert math.isclose(float(again[3][1]), float(got[3][0]))
