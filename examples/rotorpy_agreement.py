"""ftsc and RotorPy agree (docs/rotorpy.md): the rigid bodies, and the closed loop.

1. The plants. ftsc's rigid body (``ftsc.Plant``: RK4 at ``dt`` on Euler angles) and
   RotorPy's ``Multirotor`` (quaternions, integrated by ``solve_ivp``), the vehicle
   mapped by ``ftsc.integrations.rotorpy``, start from the same state and hold the
   same rotor speeds, changed every 20 ms, for 1 s of a tumbling manoeuvre. RotorPy's
   side is integrated at tight tolerances (DOP853, 1e-12), so the difference is
   ftsc's RK4 error: it must shrink 16× per halving of ``dt``. Three cases: held
   speeds (rotor state set to the command, no lag), isotropic drag in a constant
   wind, lagging rotors clipped at a limit. Also: what RotorPy's default integrator
   (RK45, rtol 1e-3) leaves.
2. The loop. RotorPy's ``Environment`` flown by ``FTSCControl`` (aero off) against
   ``ftsc.simulate`` of the same scenario sampled at the same 100 Hz: a hover step and
   RotorPy's circle (ftsc's ``helix`` reference), with RotorPy at tight tolerances and
   at its defaults.

    python examples/rotorpy_agreement.py
"""

from __future__ import annotations

import math
import sys
from typing import Any

import numpy as np

import ftsc
from ftsc.integrations import rotorpy as frp

TIGHT = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-12}
PERIOD = 0.02  # s: the speeds are held this long
X0 = np.array([0.1, -0.2, 1.0, 0.1, -0.05, 0.3, 0.5, -0.3, 0.2, 0.4, -0.6, 0.8])


def hummingbird() -> dict[str, Any]:
    from rotorpy.vehicles.hummingbird_params import quad_params

    return frp.plus_layout(quad_params)


def held_speeds(k: int, hover: float) -> np.ndarray:
    """The rotor speeds of hold ``k``: a few % around hover, different per rotor."""
    t = k * PERIOD
    a = [0.03 * math.sin(3 * t), 0.025 * math.sin(2 * t + 1), 0.03 * math.cos(2.5 * t), 0.02 * math.sin(4 * t + 2)]
    return hover * (1.02 + np.array(a))


def fly_both(
    params: dict[str, Any],
    dt: float,
    *,
    aero: bool = False,
    wind: tuple[float, float, float] = (0.0, 0.0, 0.0),
    lag: float = 0.0,
    limit: float | None = None,
    rotorpy_params: dict[str, Any] | None = None,
    integrator: dict[str, Any] | None = None,
    seconds: float = 1.0,
) -> tuple[float, Any, dict[str, Any]]:
    """ftsc's Plant (RK4 at `dt`) and RotorPy's Multirotor (`integrator`, default
    tight) from :data:`X0` under :func:`held_speeds`; returns the largest
    difference over the hold instants — position (m), velocity (m/s), rotation
    angle (rad), body rates (rad/s), rotor speeds (relative to hover) — and the two
    vehicles' final states."""
    from rotorpy.vehicles.multirotor import Multirotor
    from scipy.spatial.transform import Rotation

    tables = frp.to_ftsc(params, aero=aero)
    tables["actuators"].update(saturation=limit is not None, time_constant=lag)
    if limit is not None:
        tables["actuators"]["omega_max"] = limit
    w_air = np.array(wind, dtype=float)
    sc = ftsc.Scenario({**tables, "simulation": {"dt": dt}, "wind": {"mean": w_air.tolist()}})
    rp = rotorpy_params or frp.from_ftsc(sc, tau_m=1.0)  # tau_m unused without lag: the rotor state is the command
    hover = math.sqrt(params["mass"] * frp.GRAVITY / (4 * params["k_eta"]))
    plant = ftsc.Plant(sc)
    plant.reset(state=X0, rotor_speed=np.full(4, hover))
    state = frp.state_from_ftsc(X0, np.full(4, hover))  # from_ftsc: RotorPy's rotors in ftsc's order
    vehicle = Multirotor(rp, initial_state=state, aero=aero, integrator_kwargs=integrator or TIGHT)
    worst = 0.0
    for k in range(round(seconds / PERIOD)):
        w = held_speeds(k, hover)
        plant.step(rotor_speed=w, duration=PERIOD)
        if not lag:
            state["rotor_speeds"] = w.copy()  # RotorPy's rotors held at the speeds: no lag
        state["wind"] = w_air.copy()  # RotorPy holds the wind over a step
        state = vehicle.step(state, {"cmd_motor_speeds": w}, PERIOD)
        raw = plant.raw_state
        turn = Rotation.from_euler("ZYX", raw[3:6][::-1]).inv() * Rotation.from_quat(state["q"])
        worst = max(
            worst,
            float(np.abs(raw[0:3] - state["x"]).max()),
            float(np.abs(raw[6:9] - state["v"]).max()),
            float(turn.magnitude()),
            float(np.abs(raw[9:12] - state["w"]).max()),
            float(np.abs(plant.rotor_speed - state["rotor_speeds"]).max() / hover),
        )
    return worst, plant, state


def draggy(params: dict[str, Any], c: float = 0.05) -> dict[str, Any]:
    """`params` with an isotropic parasitic drag and no other aerodynamics."""
    return {**params, "c_Dx": c, "c_Dy": c, "c_Dz": c, "k_d": 0.0, "k_z": 0.0, "k_h": 0.0, "k_flap": 0.0}


CASES = {
    "held speeds": {},
    "drag 0.05 N/(m/s)² in wind (3, −2, 0.5) m/s": {"aero": True, "wind": (3.0, -2.0, 0.5)},
    "lagging rotors (40 ms), clipped at 1.04 × hover": {"lag": 0.04, "limit": 1.04},
}


def case(params: dict[str, Any], name: str) -> tuple[dict[str, Any], dict[str, Any]]:
    kw = dict(CASES[name])
    p = draggy(params) if kw.get("aero") else params
    if "limit" in kw:
        kw["limit"] *= math.sqrt(params["mass"] * frp.GRAVITY / (4 * params["k_eta"]))
    return p, kw


def loop_against_simulate(params: dict[str, Any], which: str, integrator: dict[str, Any] | None, seconds: float = 2.0):
    """Max |Δ position| between RotorPy's Environment + FTSCControl (aero off) and
    ftsc.simulate of the same scenario at 100 Hz, over `seconds`."""
    from rotorpy.environments import Environment
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
    from rotorpy.trajectories.hover_traj import HoverTraj
    from rotorpy.vehicles.multirotor import Multirotor

    sc = frp.scenario(params, rate=100.0)
    if which == "hover step":
        traj, sc = HoverTraj(), sc.replace({"initial.position": [0.5, -0.3, 0.2]})
    else:
        f = 0.2
        traj = ThreeDCircularTraj(
            center=np.array([0.0, 0.0, 1.0]), radius=np.array([1.0, 1.0, 0.0]), freq=np.array([f, f, 0.0])
        )
        helix = {"kind": "helix", "center": [0.0, 0.0, 1.0], "radius": 1.0, "omega": 2 * math.pi * f}
        sc = sc.replace({"initial.position": [1.1, 0.1, 0.9], "reference": helix})
    sc = sc.replace({"simulation.duration": seconds, "simulation.record_every": 10})
    res = ftsc.simulate(sc)
    x0 = np.r_[sc["initial.position"], np.zeros(9)]
    init = ftsc.Controller(sc).reset(x0).rotor_speed  # where simulate's lagging rotors start
    vehicle = Multirotor(
        params, initial_state=frp.state_from_ftsc(x0, init, params), aero=False, integrator_kwargs=integrator
    )
    env = Environment(vehicle=vehicle, controller=frp.FTSCControl(params, rate=100.0), trajectory=traj, sim_rate=100)
    run = env.run(t_final=seconds, terminate=False)
    n = len(res.t)
    return float(np.abs(run["state"]["x"][:n] - res.position).max())


def main() -> int:
    hb = hummingbird()
    print("1. plants: max state difference over 1 s (ftsc RK4 at dt vs RotorPy DOP853 at 1e-12)")
    print(f"   {'case':48s} {'dt = 20 ms':>11s} {'10 ms':>11s} {'5 ms':>11s}   ratios")
    for name in CASES:
        p, kw = case(hb, name)
        e = [fly_both(p, dt, **kw)[0] for dt in (0.02, 0.01, 0.005)]
        print(f"   {name:48s} {e[0]:11.3e} {e[1]:11.3e} {e[2]:11.3e}   {e[0] / e[1]:.1f}, {e[1] / e[2]:.1f}")
    default = fly_both(hb, 0.001, integrator={"method": "RK45"})[0]
    rk4 = fly_both(hb, 0.001)[0]
    print(
        f"   held speeds, dt = 1 ms: RotorPy's default RK45 (rtol 1e-3) vs tight {default:.3e}; "
        f"ftsc's RK4 vs tight {rk4:.3e}"
    )
    sc = ftsc.Scenario(frp.to_ftsc(hb))
    mirrored = {**frp.from_ftsc(sc, tau_m=1.0), "rotor_directions": -np.array(frp.SPIN)}
    print(f"   the same with RotorPy's spins mirrored: {fly_both(hb, 0.005, rotorpy_params=mirrored)[0]:.3e}")
    print("2. loop: max |Δ position| (m), RotorPy Environment + FTSCControl vs ftsc.simulate, 100 Hz, 2 s")
    for which in ("hover step", "circle"):
        tight = loop_against_simulate(hb, which, {"method": "DOP853", "rtol": 1e-10, "atol": 1e-10})
        loose = loop_against_simulate(hb, which, None)
        print(f"   {which:12s} RotorPy DOP853 1e-10: {tight:.2e}   RotorPy default RK45: {loose:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
