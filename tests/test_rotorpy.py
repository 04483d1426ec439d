"""ftsc.integrations.rotorpy against the real RotorPy (docs/rotorpy.md).

- the maps: RotorPy's vehicle parameters ↔ ftsc's tables both ways, the layouts
  refused, states and flat outputs, rotations against scipy's;
- the plants agree (examples/rotorpy_agreement.py): ftsc's rigid body and
  RotorPy's Multirotor, driven by the same held rotor speeds (also with isotropic
  drag in wind, and with lagging, saturated rotors), converge to each other as
  dt⁴: ftsc's RK4 at dt against RotorPy's dynamics integrated by solve_ivp at
  tight tolerances; a mirrored spin map does not;
- the controller: RotorPy's Environment flown by FTSCControl (aero off) is
  ``ftsc.simulate`` of the same scenario in sampled mode, to integration accuracy,
  on a hover step and on RotorPy's circle; in RotorPy's world (aero on, wind) it
  hovers and tracks the circle;
- RotorPy's Dryden variance (the doc's note) from its own filter code.
"""

from __future__ import annotations

import ast
import math
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import script_module

import ftsc
from ftsc.integrations import rotorpy as frp

rotorpy = pytest.importorskip("rotorpy")
Rotation = pytest.importorskip("scipy.spatial.transform").Rotation

from rotorpy.controllers.quadrotor_control import SE3Control  # noqa: E402
from rotorpy.environments import Environment  # noqa: E402
from rotorpy.trajectories.circular_traj import ThreeDCircularTraj  # noqa: E402
from rotorpy.trajectories.hover_traj import HoverTraj  # noqa: E402
from rotorpy.vehicles.crazyflie_params import quad_params as CRAZYFLIE  # noqa: E402
from rotorpy.vehicles.hummingbird_params import quad_params as HUMMINGBIRD  # noqa: E402
from rotorpy.vehicles.multirotor import Multirotor  # noqa: E402
from rotorpy.wind.default_winds import ConstantWind  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
TIGHT = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-12}


def _example(name):
    return script_module.load(ROOT / "examples" / f"{name}.py")


@pytest.fixture(scope="module")
def hb():
    return frp.plus_layout(HUMMINGBIRD)


def _rotate(q, eta):
    return Rotation.from_quat(q), Rotation.from_euler("ZYX", np.asarray(eta)[::-1])


# --- rotations, states, references ----------------------------------------------------
def test_euler_angles_of_quaternions_are_scipys_zyx():
    rng = np.random.default_rng(0)
    for q in Rotation.random(200, random_state=1).as_quat():
        eta = frp.euler_from_quat(q * rng.uniform(0.5, 2.0))  # any norm
        np.testing.assert_allclose(eta, Rotation.from_quat(q).as_euler("ZYX")[::-1], atol=1e-12)
        back = frp.quat_from_euler(eta)
        assert back[3] >= 0.0
        assert (Rotation.from_quat(back).inv() * Rotation.from_quat(q)).magnitude() < 1e-12
        # R = Rz(ψ) Ry(θ) Rx(φ), body to world: the third column is the thrust direction
        r = Rotation.from_euler("ZYX", eta[::-1]).as_matrix()
        np.testing.assert_allclose(r @ [0, 0, 1], Rotation.from_quat(q).apply([0, 0, 1]), atol=1e-12)


def test_euler_rates_are_the_kinematics_of_the_body_rates():
    """η̇ = W(η) ω checked by finite differences: Rᵀ Ṙ = ω̂ along η(t) = η + η̇ t."""
    rng = np.random.default_rng(2)
    for _ in range(50):
        eta = rng.uniform([-1.2, -1.2, -3.0], [1.2, 1.2, 3.0])
        omega = rng.normal(size=3)
        deta = frp.euler_rates(eta, omega)
        np.testing.assert_allclose(frp.body_rates(eta, deta), omega, atol=1e-12)
        h = 1e-6
        rp = Rotation.from_euler("ZYX", (eta + h * deta)[::-1]).as_matrix()
        rm = Rotation.from_euler("ZYX", (eta - h * deta)[::-1]).as_matrix()
        r = Rotation.from_euler("ZYX", eta[::-1]).as_matrix()
        w_hat = r.T @ (rp - rm) / (2 * h)
        np.testing.assert_allclose([w_hat[2, 1], w_hat[0, 2], w_hat[1, 0]], omega, atol=1e-7)


def test_states_map_both_ways_and_yaw_follows_a_branch(hb):
    x = np.array([0.1, -0.2, 1.0, 0.2, -0.3, 2.9, 0.5, -0.3, 0.2, 0.4, -0.6, 0.8])
    s = frp.state_from_ftsc(x, [100, 200, 300, 400], hb)
    np.testing.assert_array_equal(s["rotor_speeds"], [100, 200, 300, 400])  # plus_layout: ftsc's order
    np.testing.assert_allclose(frp.state_to_ftsc(s), x, atol=1e-12)
    a, b = _rotate(s["q"], x[3:6])
    assert (a.inv() * b).magnitude() < 1e-12
    # ψ near 2.9 + 2π stays on that branch; without a hint it is in (−π, π]
    y = x.copy()
    y[5] += 2 * math.pi
    np.testing.assert_allclose(frp.state_to_ftsc(frp.state_from_ftsc(y), psi_near=9.0), y, atol=1e-12)
    assert -math.pi < frp.state_to_ftsc(frp.state_from_ftsc(y))[5] <= math.pi


def test_flat_outputs_are_ftscs_reference_layout():
    flat = {
        "x": np.array([1.0, 2, 3]),
        "x_dot": np.array([4.0, 5, 6]),
        "x_ddot": np.array([7.0, 8, 9]),
        "x_dddot": np.ones(3),
        "x_ddddot": np.ones(3),
        "yaw": 0.5,
        "yaw_dot": 0.25,
        "yaw_ddot": -0.125,
    }
    np.testing.assert_array_equal(frp.reference(flat), [1, 2, 3, 4, 5, 6, 7, 8, 9, 0.5, 0.25, -0.125])
    del flat["yaw_ddot"]  # trajectories without it: zero
    assert frp.reference(flat)[11] == 0.0
    assert frp.reference({**flat, "yaw": -3.0}, yaw_near=3.0)[9] == pytest.approx(2 * math.pi - 3.0)
    with pytest.raises(ftsc.ConfigError, match="x_dot"):
        frp.reference({**flat, "x_dot": np.zeros(2)})


# --- vehicles -------------------------------------------------------------------------
@pytest.mark.parametrize("params", [HUMMINGBIRD, CRAZYFLIE], ids=["hummingbird", "crazyflie"])
def test_rotorpys_vehicles_in_ftscs_tables(params):
    plus = frp.plus_layout(params)
    t = frp.to_ftsc(plus)
    arm = np.linalg.norm(params["rotor_pos"]["r1"])
    assert t["vehicle"] == pytest.approx(
        {
            "m": params["mass"],
            "L": arm,
            "kF": params["k_eta"],
            "kM": params["k_m"],
            "Ix": params["Ixx"],
            "Iy": params["Iyy"],
            "Iz": params["Izz"],
            "g": 9.81,
        },
        rel=1e-12,
    )
    assert t["actuators"] == {
        "saturation": True,
        "omega_min": params["rotor_speed_min"],
        "omega_max": params["rotor_speed_max"],
        "time_constant": params["tau_m"],
    }
    assert t["plant"] == {"model": "rigid-body", "rotor_inertia": 0.0, "drag_linear": [0.0] * 3, "drag_quadratic": 0.0}
    # each rotor keeps its spin: RotorPy's r1 (front left, +1) is now on +x, its r4 (rear left, −1) on +y
    assert list(plus["rotor_directions"]) == [1, -1, 1, -1]
    ftsc.Scenario(t)  # a valid scenario


def test_round_trip_rotorpy_to_ftsc_to_rotorpy(hb):
    back = frp.from_ftsc(ftsc.Scenario(frp.to_ftsc(hb)))
    for key in ("mass", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", "k_eta", "k_m", "tau_m"):
        assert back[key] == pytest.approx(hb[key], rel=1e-12), key
    assert (back["rotor_speed_min"], back["rotor_speed_max"]) == (hb["rotor_speed_min"], hb["rotor_speed_max"])
    assert list(back["rotor_pos"]) == list(hb["rotor_pos"])
    for k in hb["rotor_pos"]:
        np.testing.assert_allclose(back["rotor_pos"][k], hb["rotor_pos"][k], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(back["rotor_directions"], hb["rotor_directions"])
    # with aero: an isotropic parasitic drag is ftsc's quadratic drag
    draggy = {**hb, "c_Dx": 0.02, "c_Dy": 0.02, "c_Dz": 0.02, "k_d": 0.0, "k_z": 0.0, "k_h": 0.0, "k_flap": 0.0}
    t = frp.to_ftsc(draggy, aero=True)
    assert t["plant"]["drag_quadratic"] == 0.02
    assert frp.from_ftsc(ftsc.Scenario(t))["c_Dx"] == 0.02


@pytest.mark.parametrize("name", ["case1", "helix", "hover-wind", "figure8-mismatch"])
def test_round_trip_ftsc_to_rotorpy_to_ftsc(name):
    sc = ftsc.Scenario.builtin(name).replace(
        {
            "plant.rotor_inertia": 0.0,
            "plant.drag_linear": [0.0, 0.0, 0.0],
            "plant.drag_quadratic": 0.01,
            "plant.model": "rigid-body",
            "actuators.saturation": True,
            "actuators.time_constant": 0.02,
            "wind": {},
        }
    )
    tables = frp.to_ftsc(frp.from_ftsc(sc, model="vehicle"), aero=True)
    assert tables["vehicle"] == sc["vehicle"]
    assert tables["actuators"] == sc["actuators"]
    # the simulated vehicle: [plant] overrides (figure8-mismatch: +20 % mass and inertia) applied
    plant = frp.to_ftsc(frp.from_ftsc(sc), aero=True)
    for key, value in sc["vehicle"].items():
        assert plant["vehicle"][key] == sc["plant"].get(key, value), key
    assert plant["plant"] == {k: sc["plant"][k] for k in ("model", "rotor_inertia", "drag_linear", "drag_quadratic")}


def test_a_permuted_plus_layout_is_mapped_by_rotor_order(hb):
    """RotorPy's rotors in another order: the controller's speeds follow each rotor."""
    order = [3, 0, 2, 1]  # RotorPy rotor k is ftsc's rotor order[k]
    perm = {
        **hb,
        "rotor_pos": {f"r{k + 1}": hb["rotor_pos"][f"r{j + 1}"] for k, j in enumerate(order)},
        "rotor_directions": np.array([hb["rotor_directions"][j] for j in order]),
    }
    got = frp.rotor_order(perm)
    assert [order[i] for i in got] == [0, 1, 2, 3]
    state = frp.state_from_ftsc(np.array([0.1, -0.2, 0.3, 0.05, -0.04, 0.3, 0.2, 0.1, 0, 0.1, 0.2, 0.3]))
    flat = HoverTraj(x0=np.array([0.5, 0.2, 0.1])).update(0.0)
    a = frp.FTSCControl(hb).update(0.0, state, flat)
    b = frp.FTSCControl(perm).update(0.0, state, flat)
    np.testing.assert_array_equal(b["cmd_motor_speeds"], a["cmd_motor_speeds"][order])
    assert frp.to_ftsc(perm) == frp.to_ftsc(hb)


def _hexa():
    return {
        **HUMMINGBIRD,
        "num_rotors": 6,
        "rotor_pos": {f"r{i}": 0.2 * np.array([math.cos(i), math.sin(i), 0]) for i in range(6)},
        "rotor_directions": np.array([1, -1] * 3),
    }


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda p: HUMMINGBIRD, r"\(45° from \+x\): not a '\+' layout.*plus_layout"),
        (lambda p: {**p, "rotor_directions": -p["rotor_directions"]}, "mirrored"),
        (lambda p: {**p, "rotor_directions": np.array([1, 1, -1, -1])}, "directions"),
        (lambda p: _hexa(), "6 rotors"),
        (lambda p: {**p, "Ixz": 1e-5}, "product of inertia"),
        (lambda p: {**p, "rotor_pos": {**p["rotor_pos"], "r1": np.array([0.2, 0, 0])}}, "arm lengths"),
        (lambda p: {**p, "rotor_pos": {**p["rotor_pos"], "r1": np.array([0.17, 0, 0.01])}}, "off the body x–y plane"),
        (lambda p: {k: v for k, v in p.items() if k != "tau_m"}, r"\['tau_m'\]: missing"),
        (lambda p: {**p, "rotor_speed_max": -1.0}, "min < max"),
        (lambda p: {**p, "mass": float("nan")}, "finite"),
    ],
)
def test_vehicles_ftsc_cannot_represent_are_refused(hb, change, message):
    with pytest.raises(ftsc.ConfigError, match=message):
        frp.to_ftsc(change(hb))


def test_aerodynamics_and_plants_rotorpy_cannot_represent_are_refused(hb):
    with pytest.raises(ftsc.ConfigError, match="isotropic"):
        frp.to_ftsc(hb, aero=True)  # the Hummingbird's c_D is 0.005, 0.005, 0.01
    with pytest.raises(ftsc.ConfigError, match="k_d"):
        frp.to_ftsc({**hb, "c_Dz": 0.005}, aero=True)  # its rotor drag
    sc = ftsc.Scenario(frp.to_ftsc(hb))
    with pytest.raises(ftsc.ConfigError, match="gyroscopic"):
        frp.from_ftsc(sc.replace({"plant.rotor_inertia": 1e-6}))
    with pytest.raises(ftsc.ConfigError, match="drag_linear"):
        frp.from_ftsc(sc.replace({"plant.drag_linear": [0.1, 0.1, 0.1]}))
    with pytest.raises(ftsc.ConfigError, match="gravity"):
        frp.from_ftsc(sc.replace({"vehicle.g": 9.8}))
    with pytest.raises(ftsc.ConfigError, match="tau_m="):
        frp.from_ftsc(sc.replace({"actuators.time_constant": 0.0}))
    with pytest.raises(ftsc.ConfigError, match="neighbours"):
        frp.plus_layout({**HUMMINGBIRD, "rotor_directions": np.array([1, 1, -1, -1])})


# --- the plants agree -----------------------------------------------------------------
@pytest.fixture(scope="module")
def agreement():
    return _example("rotorpy_agreement")


def _assert_fourth_order(errors):
    ratios = [errors[i] / errors[i + 1] for i in range(len(errors) - 1)]
    for r in ratios:
        assert 8.0 < r < 32.0, (errors, ratios)  # 16 = 2⁴, within a factor of 2
    return ratios


def test_rigid_bodies_agree_to_dt4_under_held_rotor_speeds(hb, agreement):
    errors = [agreement.fly_both(hb, dt)[0] for dt in (0.02, 0.01, 0.005)]
    _assert_fourth_order(errors)
    assert errors[-1] < 1e-9
    _, plant, _ = agreement.fly_both(hb, 0.005)
    assert np.degrees(np.abs(plant.state[3:5])).max() > 30  # a real manoeuvre, not a hover


def test_rigid_bodies_agree_to_dt4_with_drag_in_wind(hb, agreement):
    p, kw = agreement.case(hb, "drag 0.05 N/(m/s)² in wind (3, −2, 0.5) m/s")
    errors = [agreement.fly_both(p, dt, **kw)[0] for dt in (0.02, 0.01, 0.005)]
    _assert_fourth_order(errors)
    # the drag matters: far more than the agreement
    _, calm, _ = agreement.fly_both(p, 0.005)
    _, windy, _ = agreement.fly_both(p, 0.005, **kw)
    assert np.abs(windy.state[:3] - calm.state[:3]).max() > 1e4 * errors[-1]


def test_rigid_bodies_agree_to_dt4_with_lagging_saturated_rotors(hb, agreement):
    p, kw = agreement.case(hb, "lagging rotors (40 ms), clipped at 1.04 × hover")
    hover = math.sqrt(hb["mass"] * 9.81 / (4 * hb["k_eta"]))
    assert max(agreement.held_speeds(k, hover).max() for k in range(50)) > kw["limit"]  # some are clipped
    errors = [agreement.fly_both(p, dt, **kw)[0] for dt in (0.02, 0.01, 0.005)]
    _assert_fourth_order(errors)


def test_a_mirrored_spin_map_does_not_agree(hb, agreement):
    """The comparison sees the map: RotorPy's vehicle with the opposite spins."""
    sc = ftsc.Scenario(frp.to_ftsc(hb))
    mirrored = {**frp.from_ftsc(sc, tau_m=1.0), "rotor_directions": -np.array(frp.SPIN)}
    good, _, _ = agreement.fly_both(hb, 0.005)
    bad, _, _ = agreement.fly_both(hb, 0.005, rotorpy_params=mirrored)
    assert bad > 1e-2 > 1e6 * good


# --- the controller ---------------------------------------------------------------------
def test_the_controller_speaks_rotorpys_interface(hb):
    ctrl = frp.FTSCControl(hb, rate=100)
    flat = ThreeDCircularTraj(radius=np.array([1.0, 1.0, 0.0])).update(0.0)
    state = frp.state_from_ftsc(np.r_[1.1, 0.1, 0.1, np.zeros(9)], np.full(4, 469.0), hb)
    out = ctrl.update(0.0, state, flat)
    cmd = ctrl.command
    assert set(out) >= {"cmd_motor_speeds", "cmd_motor_thrusts", "cmd_thrust", "cmd_moment", "cmd_q", "cmd_acc"}
    np.testing.assert_array_equal(out["cmd_motor_speeds"], cmd.rotor_speed)  # plus_layout: ftsc's order
    np.testing.assert_allclose(out["cmd_motor_thrusts"], hb["k_eta"] * cmd.rotor_speed**2, rtol=1e-12)
    assert out["cmd_thrust"] == cmd.thrust
    np.testing.assert_array_equal(out["cmd_moment"], cmd.torque)
    a, b = _rotate(out["cmd_q"], cmd.attitude_command)
    assert (a.inv() * b).magnitude() < 1e-12
    np.testing.assert_allclose(out["cmd_acc"], cmd.virtual_control + np.array([0.0, 0.0, 9.81]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(out["cmd_acc"]) * hb["mass"], out["cmd_thrust"], rtol=1e-12)
    # RotorPy's own allocation of (thrust, moment) for this vehicle gives the same speeds (no clipping here)
    vehicle = Multirotor(hb, initial_state=state)
    vehicle.control_abstraction = "cmd_ctbm"
    np.testing.assert_allclose(vehicle.get_cmd_motor_speeds(state, out), out["cmd_motor_speeds"], rtol=1e-9)
    # the same t again: the same command; an earlier t: a new run, as a fresh controller's
    again = ctrl.update(0.0, state, flat)
    np.testing.assert_array_equal(again["cmd_motor_speeds"], out["cmd_motor_speeds"])
    later = ctrl.update(0.01, state, ThreeDCircularTraj(radius=np.array([1.0, 1.0, 0.0])).update(0.01))
    assert ctrl.controller.t == 0.01 and not np.array_equal(later["cmd_moment"], out["cmd_moment"])
    restart = ctrl.update(0.0, state, flat)
    np.testing.assert_array_equal(restart["cmd_motor_speeds"], out["cmd_motor_speeds"])
    assert "rotorpy" in repr(ctrl.scenario.name) and "FTSCControl" in repr(ctrl)


def _hover_state(hb):
    """RotorPy's state at rest, level, at (0.1, −0.2, 1) m, the rotors at hover."""
    hover = math.sqrt(hb["mass"] * 9.81 / (4 * hb["k_eta"]))
    return {
        "x": np.array([0.1, -0.2, 1.0]),
        "v": np.zeros(3),
        "q": np.array([0.0, 0.0, 0.0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, hover),
    }


def _without(d, key):
    return {k: v for k, v in d.items() if k != key}


def _at_gimbal_lock(s):
    # θ = π/2: ψ̇ = (q sφ + r cφ)/cθ of a 1 rad/s yaw rate is 1/cos(π/2) ≈ 1.6e16 rad/s
    return {**s, "q": frp.quat_from_euler([0.0, math.pi / 2, 0.0]), "w": np.array([0.0, 0.0, 1.0])}


BAD_STATES = {
    "no q": (lambda s: _without(s, "q"), r"^state\['q'\]: missing"),
    "no w": (lambda s: _without(s, "w"), r"^state\['w'\]: missing"),
    "no x": (lambda s: _without(s, "x"), r"^state\['x'\]: missing"),
    "no v": (lambda s: _without(s, "v"), r"^state\['v'\]: missing"),
    "q of 3": (lambda s: {**s, "q": np.zeros(3)}, r"^state\['q'\] = .*: must be a quaternion \[i, j, k, w\] of 4"),
    "q zero": (lambda s: {**s, "q": np.zeros(4)}, r"^state\['q'\] = .*nonzero"),
    "q NaN": (lambda s: {**s, "q": np.array([0.0, 0.0, np.nan, 1.0])}, r"^state\['q'\] = .*finite"),
    "q inf": (lambda s: {**s, "q": np.array([0.0, np.inf, 0.0, 1.0])}, r"^state\['q'\] = .*finite"),
    "q complex": (lambda s: {**s, "q": np.array([0, 0, 0, 1 + 1j])}, r"^state\['q'\] = .*complex"),
    "q text": (lambda s: {**s, "q": "abcd"}, r"^state\['q'\] = 'abcd': must be a quaternion"),
    "x of 2": (lambda s: {**s, "x": np.zeros(2)}, r"^state\['x'\] = .*: must be 3 finite numbers"),
    "x NaN": (lambda s: {**s, "x": np.array([0.0, np.nan, 0.0])}, r"^state\['x'\] = .*: must be 3 finite numbers"),
    "x beyond 1e12": (lambda s: {**s, "x": np.array([0.0, 1e300, 0.0])}, r"^state\['x'\] = .*within ±1e\+?12"),
    "v beyond 1e12": (lambda s: {**s, "v": np.array([0.0, 0.0, -2e12])}, r"^state\['v'\] = .*within ±1e\+?12"),
    "w inf": (lambda s: {**s, "w": np.array([0.0, np.inf, 0.0])}, r"^state\['w'\] = .*: must be 3 finite numbers"),
    "w at gimbal lock": (_at_gimbal_lock, r"^state\['w'\] = .*Euler-angle rates .* θ = 1\.5708"),
    "rotor_speeds of 3": (lambda s: {**s, "rotor_speeds": np.zeros(3)}, r"^state\['rotor_speeds'\] = .*: must be 4"),
    "rotor_speeds NaN": (
        lambda s: {**s, "rotor_speeds": np.array([1.0, 2.0, np.nan, 4.0])},
        r"^state\['rotor_speeds'\] = .*: must be 4 finite numbers >= 0",
    ),
    "rotor_speeds negative": (
        lambda s: {**s, "rotor_speeds": np.array([1.0, 2.0, -3.0, 4.0])},
        r"^state\['rotor_speeds'\] = .*>= 0",
    ),
    "not a dict": (lambda s: [1.0, 2.0, 3.0], r"^state = \[1\.0, 2\.0, 3\.0\]: must be RotorPy's state dict"),
}


@pytest.mark.parametrize("case", list(BAD_STATES))
def test_bad_rotorpy_states_are_refused_naming_the_key(hb, case):
    change, message = BAD_STATES[case]
    flat = HoverTraj().update(0.0)
    ctrl = frp.FTSCControl(hb)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning or ComplexWarning on the way
        with pytest.raises(ftsc.ConfigError, match=message):
            ctrl.update(0.0, change(_hover_state(hb)), flat)
    assert ctrl.controller is None  # nothing started


BAD_FLAT = {
    "no x": (lambda f: _without(f, "x"), r"^flat_output\['x'\]: missing"),
    "empty": (lambda f: {}, r"^flat_output\['x'\]: missing"),
    "no yaw": (lambda f: _without(f, "yaw"), r"^flat_output\['yaw'\]: missing"),
    "x None": (lambda f: {**f, "x": None}, r"^flat_output\['x'\] = None: must be 3 finite numbers"),
    "yaw NaN": (lambda f: {**f, "yaw": math.nan}, r"^flat_output\['yaw'\] = nan: must be a finite number"),
    "yaw complex": (lambda f: {**f, "yaw": 0.5 + 1j}, r"^flat_output\['yaw'\] = .*complex"),
    "x_dot NaN": (lambda f: {**f, "x_dot": np.array([np.nan, 0, 0])}, r"^flat_output\['x_dot'\] = .*finite"),
    "x_ddot of 2": (lambda f: {**f, "x_ddot": np.zeros(2)}, r"^flat_output\['x_ddot'\] = .*3 finite numbers"),
    "typo xdot": (
        lambda f: {**f, "xdot": np.ones(3)},
        r"^flat_output\['xdot'\]: unknown key; did you mean 'x_dot'\? \(valid keys: x, x_dot, .*yaw_ddot\)",
    ),
    "unknown": (lambda f: {**f, "zzz": 1.0}, r"^flat_output\['zzz'\]: unknown key \(valid keys: x, "),
    "not a dict": (lambda f: [1, 2], r"^flat_output = \[1, 2\]: must be RotorPy's flat-output dict"),
}


@pytest.mark.parametrize("case", list(BAD_FLAT))
def test_bad_flat_outputs_are_refused_naming_the_key(hb, case):
    change, message = BAD_FLAT[case]
    flat = HoverTraj().update(0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ftsc.ConfigError, match=message):
            frp.FTSCControl(hb).update(0.0, _hover_state(hb), change(flat))
        with pytest.raises(ftsc.ConfigError, match=message):
            frp.reference(change(flat))


@pytest.mark.parametrize("t", [math.nan, math.inf, -math.inf, "0.5", None, True])
def test_a_bad_time_is_refused_naming_t(hb, t):
    message = rf"^t = {re.escape(repr(t))}: must be a finite number \(s\)"
    with pytest.raises(ftsc.ConfigError, match=message):
        frp.FTSCControl(hb).update(t, _hover_state(hb), HoverTraj().update(0.0))
    with pytest.raises(ftsc.ConfigError, match=message):
        frp.FtscWind({"mean": [1.0, 0.0, 0.0]}).update(t)


def test_what_rotorpys_trajectories_give_is_taken_and_a_missing_derivative_is_zero(hb):
    # every RotorPy trajectory gives these keys (rotorpy/trajectories/*.py): none is refused
    for traj in (HoverTraj(), ThreeDCircularTraj(radius=np.array([1.0, 1.0, 0.0]))):
        flat = traj.update(0.3)
        assert set(flat) == {"x", "x_dot", "x_ddot", "x_dddot", "x_ddddot", "yaw", "yaw_dot", "yaw_ddot"}
        frp.reference(flat)
    # position and yaw only (RotorPy's HoverTraj shape): the derivatives are 0
    r = frp.reference({"x": [1.0, 2.0, 3.0], "yaw": 0.5, "x_dot": None})
    np.testing.assert_array_equal(r, [1, 2, 3, 0, 0, 0, 0, 0, 0, 0.5, 0, 0])
    # a quaternion of any norm but 0 is normalised, as RotorPy's (scipy's) rotations
    # do: twice q is exactly q in floating point, so the command is the same bits
    s = frp.state_from_ftsc(np.array([0.1, -0.2, 1.0, 0.05, -0.04, 0.3, 0, 0, 0, 0.1, 0.2, 0.3]))
    flat = HoverTraj(x0=np.array([0.5, 0.2, 1.1])).update(0.0)
    a = frp.FTSCControl(hb).update(0.0, s, flat)
    b = frp.FTSCControl(hb).update(0.0, {**s, "q": 2.0 * s["q"]}, flat)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_bad_calls_change_nothing(hb):
    """A bad call (first or later) raises and leaves the controller as it was: the
    run goes on with the same commands as one without the bad calls."""
    traj = ThreeDCircularTraj(radius=np.array([1.0, 1.0, 0.0]))
    state = _hover_state(hb)
    tested, clean = frp.FTSCControl(hb), frp.FTSCControl(hb)
    for k in range(6):
        t = 0.01 * k
        flat = traj.update(t)
        if k in (0, 3):
            for bad in (
                (t, _without(state, "q"), flat),
                (t, {**state, "x": np.array([1e13, 0.0, 0.0])}, flat),
                (t, {**state, "rotor_speeds": np.array([1.0, np.nan, 1.0, 1.0])}, flat),
                (math.nan, state, flat),
                (t, state, {**flat, "yaw": math.nan}),
                (t, state, {**flat, "x_dot": np.array([0.0, np.inf, 0.0])}),
                (t, state, _without(flat, "x")),
            ):
                with pytest.raises(ftsc.ConfigError):
                    tested.update(*bad)
        a, b = tested.update(t, state, flat), clean.update(t, state, flat)
        for key in a:
            np.testing.assert_array_equal(a[key], b[key], err_msg=f"{key} at t = {t}")


def _environment_against_simulate(hb, traj, sc, duration):
    """RotorPy's Environment with FTSCControl (aero off, tight integration) and
    ftsc.simulate of the same scenario, sampled at the same rate."""
    sc = sc.replace({"simulation.duration": duration, "simulation.record_every": 10})
    res = ftsc.simulate(sc)
    x0 = np.r_[sc["initial.position"], np.zeros(9)]
    init = ftsc.Controller(sc).reset(x0).rotor_speed  # simulate's lagging rotors start there
    vehicle = Multirotor(hb, initial_state=frp.state_from_ftsc(x0, init, hb), aero=False, integrator_kwargs=TIGHT)
    env = Environment(vehicle=vehicle, controller=frp.FTSCControl(hb, rate=100), trajectory=traj, sim_rate=100)
    run = env.run(t_final=duration, terminate=False)
    n = len(res.t)
    np.testing.assert_allclose(run["time"][:n], res.t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(run["flat"]["x"][:n], res.position_ref, rtol=0, atol=1e-12)
    got = frp.result(run, sc, hb)
    return res, run, got, n


def test_in_rotorpys_environment_it_is_ftsc_simulate_hover_step(hb):
    sc = frp.FTSCControl(hb, rate=100).scenario.replace({"initial.position": [0.5, -0.3, 0.2]})
    res, _, got, n = _environment_against_simulate(hb, HoverTraj(), sc, 2.0)
    np.testing.assert_allclose(got.position[:n], res.position, rtol=0, atol=1e-7)
    np.testing.assert_allclose(got.attitude[:n], res.attitude, rtol=0, atol=1e-7)
    np.testing.assert_allclose(got.velocity[:n], res.velocity, rtol=0, atol=1e-6)
    np.testing.assert_allclose(got.rotor_speed[:n], res.rotor_speed, rtol=1e-5)
    d = np.abs(got.disturbance_estimate[:n] - res.disturbance_estimate).max()
    assert d < 1e-4 * np.abs(res.disturbance_estimate).max()
    assert np.abs(res.position[-1]).max() < 0.5  # it moved


def test_in_rotorpys_environment_it_is_ftsc_simulate_circle(hb):
    f = 0.2
    traj = ThreeDCircularTraj(
        center=np.array([0.0, 0.0, 1.0]), radius=np.array([1.0, 1.0, 0.0]), freq=np.array([f, f, 0.0])
    )
    helix = {"kind": "helix", "center": [0.0, 0.0, 1.0], "radius": 1.0, "omega": 2 * math.pi * f}
    sc = frp.FTSCControl(hb, rate=100).scenario.replace({"initial.position": [1.1, 0.1, 0.9], "reference": helix})
    res, _, got, n = _environment_against_simulate(hb, traj, sc, 2.0)
    np.testing.assert_allclose(got.position[:n], res.position, rtol=0, atol=1e-7)
    np.testing.assert_allclose(got.attitude[:n], res.attitude, rtol=0, atol=1e-7)
    d = np.abs(got.disturbance_estimate[:n] - res.disturbance_estimate).max()
    assert d < 1e-4 * np.abs(res.disturbance_estimate).max()


def _rotorpy_world(params, ctrl, traj, x0, v0, wind, seconds, rate=100):
    hover = math.sqrt(params["mass"] * 9.81 / (4 * params["k_eta"]))
    init = {"x": x0, "v": v0, "q": np.array([0, 0, 0, 1.0]), "w": np.zeros(3), "wind": np.zeros(3)}
    init["rotor_speeds"] = np.full(4, hover)
    env = Environment(
        vehicle=Multirotor(params, initial_state=init),
        controller=ctrl,
        trajectory=traj,
        wind_profile=wind,
        sim_rate=rate,
    )
    np.random.seed(0)
    run = env.run(t_final=seconds, terminate=False)
    assert run["exit"].name == "TIMEOUT"
    return run, np.linalg.norm(run["state"]["x"] - run["flat"]["x"], axis=1)


def test_it_hovers_in_rotorpys_wind_with_the_observer_taking_the_drag(hb):
    """Aero on, 3 m/s constant wind, from rest at the set-point: the position DO
    estimates the drag (RotorPy's parasitic and rotor drag), FTSC stays on the
    point; RotorPy's SE(3) controller (no integral) is blown off by the drag."""
    wind = np.array([3.0, 0.0, 0.0])
    x0 = np.array([0.0, 0.0, 0.0])
    run, e = _rotorpy_world(hb, frp.FTSCControl(hb), HoverTraj(), x0, np.zeros(3), ConstantWind(*wind), 4.0)
    _, e_se3 = _rotorpy_world(hb, SE3Control(hb), HoverTraj(), x0, np.zeros(3), ConstantWind(*wind), 4.0)
    late = run["time"] >= 3.0
    assert e[late].max() < 0.02 and e.max() < 0.1
    assert e_se3[late].min() > 3 * e[late].max()
    # what the DO estimates is the drag RotorPy applies: m v̇ = R T + m g + F_drag at rest
    d = run["control"]["ftsc_disturbance_estimate"][-1, :3]
    assert d[0] > 0.2 and abs(d[1]) < 0.1 * d[0]  # along the wind


def test_it_tracks_rotorpys_circle_in_rotorpys_world_as_in_ftscs(hb):
    """Aero on: RotorPy's drag is what the DO takes; the tracking error is that of
    ftsc's own closed loop of the same scenario on the same circle (rigid body, no
    drag, sampled at the same 100 Hz), where the sampled FTSC's own error dominates."""
    traj = ThreeDCircularTraj(center=np.zeros(3), radius=np.array([1.0, 1.0, 0.0]), freq=np.array([0.2, 0.2, 0.0]))
    f0 = traj.update(0.0)
    run, e = _rotorpy_world(hb, frp.FTSCControl(hb), traj, f0["x"], f0["x_dot"], None, 5.0)
    helix = {"kind": "helix", "center": [0.0, 0.0, 0.0], "radius": 1.0, "omega": 2 * math.pi * 0.2}
    sc = frp.scenario(hb).replace(
        {"reference": helix, "initial.position": f0["x"].tolist(), "initial.velocity": f0["x_dot"].tolist()}
    )
    own = ftsc.simulate(sc.replace({"simulation.duration": 5.0, "simulation.record_every": 10}))
    e_own = np.linalg.norm(own.position - own.position_ref, axis=1)
    late = run["time"] >= 2.0
    assert e.max() < 0.2 and e.max() < 1.25 * e_own.max()
    assert np.sqrt(np.mean(e[late] ** 2)) < 1.25 * np.sqrt(np.mean(e_own[own.t >= 2.0] ** 2))
    assert (
        np.abs(run["control"]["ftsc_disturbance_estimate"][:, :3]).max()
        > 1.2 * np.abs(own.disturbance_estimate[:, :3]).max()
    )
    res = frp.result(run, sc, hb)
    err = np.abs(res.position - res.position_ref)
    iae = np.sum(0.5 * (err[1:] + err[:-1]) * np.diff(res.t)[:, None], axis=0)  # the trapezoid rule
    np.testing.assert_allclose(res.metrics["IAE"][:3], iae, rtol=1e-9)


# --- wind -----------------------------------------------------------------------------
def test_ftsc_wind_in_rotorpy_is_ftscs_wind():
    gust = {"amplitude": [1.0, -0.5, 0.25], "frequency": 2.0, "phase": 0.3, "t_on": 0.5}
    w = frp.FtscWind({"mean": [2.0, 1.0, 0.0], "gusts": [gust]}, dt=1e-3)
    for t in (0.2, 0.7, 1.3, 0.7):  # back in time: the sequence starts over
        expect = np.array([2.0, 1.0, 0.0]) + (t >= 0.5) * np.array(gust["amplitude"]) * math.sin(2.0 * t + 0.3)
        np.testing.assert_allclose(w.update(t, None), expect, rtol=0, atol=1e-12)
    turbulent = {"mean": [2.0, 0.0, 0.0], "turbulence": {"intensity": "light", "altitude": 3.048}}
    a = [frp.FtscWind(turbulent, seed=4).update(t) for t in np.arange(1, 200) * 0.01]
    b = frp.FtscWind(turbulent, seed=4)
    np.testing.assert_array_equal(a, [b.update(t) for t in np.arange(1, 200) * 0.01])
    c = frp.FtscWind(turbulent, seed=5)
    assert not np.array_equal(a, [c.update(t) for t in np.arange(1, 200) * 0.01])


def test_rotorpys_dryden_variance_is_sigma2_dt_over_3pi():
    """RotorPy's own GustModelBase (loaded without torch) driven by an impulse:
    output variance Σh²/3 = σ² dt/(3π) to O(dt/c), not σ²; time scale 2L/(1 m/s)."""
    dryden = _example("rotorpy_dryden")
    for dt in (0.01, 0.004):
        r = dryden.variance_check(sigma=1.5, altitude=2.0, dt=dt, sample_seconds=300.0)
        for a in r["axes"]:
            assert a["exact_variance"] == pytest.approx(1.5**2 * dt / (3 * math.pi), rel=2e-3)
            assert a["sigma_of_filter"] == pytest.approx(1.5, rel=1e-12)
            assert a["c"] == pytest.approx(2 * a["L_standard"] / 1.0, rel=1e-4)  # V = 1 m/s, twice L
        z = r["axes"][2]
        assert z["sample_variance"] == pytest.approx(z["exact_variance"], rel=0.25)


# --- layout ---------------------------------------------------------------------------
def test_rotorpy_is_imported_by_nothing_of_ftsc():
    code = (
        "import sys, ftsc, ftsc.integrations, ftsc.integrations.rotorpy; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('rotorpy', 'scipy', 'torch')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    package = ROOT / "python" / "ftsc"
    for path in package.glob("*.py"):  # the core front never imports the integrations
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                assert "integrations" not in (node.module or ""), path.name
                assert all(a.name != "integrations" for a in node.names), path.name
            if isinstance(node, ast.Import):
                assert all("integrations" not in a.name for a in node.names), path.name
    for path in (package / "integrations").glob("*.py"):  # absolute imports of the flat front only
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                assert node.level == 0, f"{path.name}: relative import"
                if node.module and node.module.startswith("ftsc."):
                    assert node.module.count(".") == 1 and node.module != "ftsc.integrations", path.name


def test_a_result_from_something_else_than_a_run_is_named():
    with pytest.raises(ftsc.ConfigError, match=r"^run: no 'state', 'control', 'flat': give what RotorPy's Environment"):
        frp.result({"time": [0.0]}, "case1")
    with pytest.raises(ftsc.ConfigError, match=r"^run = 5: give what RotorPy's Environment\.run\(\) returns"):
        frp.result(5, "case1")  # type: ignore[arg-type]
