"""FTSC + DO against RotorPy's SE(3) controller in RotorPy's own world (docs/rotorpy.md).

Both controllers fly RotorPy's ``Environment``: its ``Multirotor`` dynamics (solve_ivp,
its aerodynamics on: parasitic drag, rotor drag, induced inflow, translational
lift), RotorPy's Hummingbird turned into ftsc's '+' layout
(``ftsc.integrations.rotorpy.plus_layout``; lagging rotors, ``tau_m = 5 ms``,
0–1500 rad/s), its trajectories (``HoverTraj`` from an offset, ``ThreeDCircularTraj``)
and its winds (none, ``ConstantWind``, ``SinusoidWind``, its Dryden ``DrydenWind``
loaded without torch, see examples/rotorpy_dryden.py), plus ftsc's MIL-F-8785C Dryden
through ``FtscWind``. FTSC + DO is ``FTSCControl`` with the gains and observers of
the ``case2-do`` scenario (the paper's), called at RotorPy's rate; SE(3) is
RotorPy's ``SE3Control`` with its own gains. The controllers see the true state.

    python examples/rotorpy_compare.py --out docs/figures/rotorpy            # 100 Hz, ~4 min
    python examples/rotorpy_compare.py --out docs/figures/rotorpy --rates 100 500

writes ``table.md`` (the metrics) and ``compare_<rate>hz.png`` into ``--out``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from ftsc.integrations import rotorpy as frp

HERE = Path(__file__).resolve().parent

#: the winds: label → (kind, parameters)
WINDS = {
    "none": ("none", {}),
    "constant (2, 1, 0) m/s": ("constant", {"w": (2.0, 1.0, 0.0)}),
    "sinusoid": ("sinusoid", {"amplitudes": (1.5, 1.0, 0.5), "frequencies": (0.3, 0.2, 0.5)}),
    "RotorPy Dryden (light σ, 10 ft, mean 2 m/s)": ("rotorpy-dryden", {}),
    "ftsc Dryden (light, 10 ft, mean 2 m/s)": ("ftsc-dryden", {}),
}
#: MIL-F-8785C light turbulence at 10 ft (docs/wind.md): σ_u = σ_v, σ_w (m/s)
LIGHT_10FT = (1.5148, 1.5148, 0.7717)
ALTITUDE = 3.048  # m (10 ft, the low-altitude model's floor)
MEAN = (2.0, 0.0, 0.0)

TRAJECTORIES = ("hover", "circle")
CONTROLLERS = ("FTSC + DO", "SE(3)")


def vehicle_params() -> dict[str, Any]:
    """RotorPy's Hummingbird with its arms on ftsc's '+' axes."""
    from rotorpy.vehicles.hummingbird_params import quad_params

    return frp.plus_layout(quad_params)


class RotorPyDryden:
    """RotorPy's ``DrydenGust`` (``update`` returns ``DrydenWind.getWind(dt)``), with
    its ``DrydenWind`` loaded without torch; seeded through numpy's global generator
    as RotorPy's own code draws from it."""

    def __init__(self, dt: float, mean: tuple[float, ...], sigma: tuple[float, ...], altitude: float, seed: int):
        sys.path.insert(0, str(HERE))
        from rotorpy_dryden import rotorpy_dryden

        np.random.seed(seed)
        self.dt = dt
        self.wind = rotorpy_dryden().DrydenWind(*mean, *sigma, altitude)

    def update(self, t: float, position: Any) -> np.ndarray:
        return self.wind.getWind(self.dt)


def wind_profile(label: str, rate: float, seed: int = 1) -> Any:
    from rotorpy.wind.default_winds import ConstantWind, NoWind, SinusoidWind

    kind, p = WINDS[label]
    if kind == "none":
        return NoWind()
    if kind == "constant":
        return ConstantWind(*p["w"])
    if kind == "sinusoid":
        return SinusoidWind(amplitudes=np.array(p["amplitudes"]), frequencies=np.array(p["frequencies"]))
    if kind == "rotorpy-dryden":
        return RotorPyDryden(1.0 / rate, MEAN, LIGHT_10FT, ALTITUDE, seed)
    return ftsc_dryden(seed)


def ftsc_dryden(seed: int) -> frp.FtscWind:
    """ftsc's MIL-F-8785C turbulence, light, at 10 ft, in a 2 m/s mean wind."""
    return frp.FtscWind({"mean": list(MEAN), "turbulence": {"intensity": "light", "altitude": ALTITUDE}}, seed=seed)


def trajectory(name: str):
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
    from rotorpy.trajectories.hover_traj import HoverTraj

    if name == "hover":
        return HoverTraj(x0=np.array([0.0, 0.0, 0.0])), np.array([0.5, -0.3, 0.2]), np.zeros(3)
    traj = ThreeDCircularTraj(center=np.zeros(3), radius=np.array([1.0, 1.0, 0.0]), freq=np.array([0.2, 0.2, 0.0]))
    f0 = traj.update(0.0)
    return traj, np.asarray(f0["x"], dtype=float), np.asarray(f0["x_dot"], dtype=float)


def fly(controller: str, traj_name: str, wind: str, rate: float, duration: float, seed: int = 1) -> dict[str, Any]:
    """One RotorPy run; returns RotorPy's result dict with ``"ftsc"`` (the run as an
    ``ftsc.SimResult``) and ``"wall"`` (s)."""
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.vehicles.multirotor import Multirotor

    p = vehicle_params()
    traj, x0, v0 = trajectory(traj_name)
    hover = math.sqrt(p["mass"] * frp.GRAVITY / (4 * p["k_eta"]))
    init = {"x": x0, "v": v0, "q": np.array([0.0, 0.0, 0.0, 1.0]), "w": np.zeros(3), "wind": np.zeros(3)}
    init["rotor_speeds"] = np.full(4, hover)
    ctrl = frp.FTSCControl(p, "case2-do", rate=rate) if controller == "FTSC + DO" else SE3Control(p)
    env = Environment(
        vehicle=Multirotor(p, initial_state=init),  # aero on: RotorPy's default
        controller=ctrl,
        trajectory=traj,
        wind_profile=wind_profile(wind, rate, seed),
        sim_rate=rate,
    )
    np.random.seed(seed)  # RotorPy's sensors (and its Dryden) draw from numpy's global generator
    start = time.perf_counter()
    run = env.run(t_final=duration, terminate=False)
    run["wall"] = time.perf_counter() - start
    run["ftsc"] = frp.result(run, frp.scenario(p, "case2-do", rate=rate), p)
    return run


def metrics(run: dict[str, Any], t_from: float = 3.0) -> dict[str, float]:
    t = run["time"]
    e = np.linalg.norm(run["state"]["x"] - run["flat"]["x"], axis=1)
    late = t >= t_from
    wind = run["state"]["wind"]
    speeds = run["state"]["rotor_speeds"]
    return {
        "rms": float(np.sqrt(np.mean(e**2))),
        "rms_late": float(np.sqrt(np.mean(e[late] ** 2))),
        "max": float(e.max()),
        "final": float(e[-1]),
        "iae": float(np.sum(run["ftsc"].metrics["IAE"][:3])),
        "wind_mean": float(np.linalg.norm(wind.mean(axis=0))),
        "wind_rms": float(np.sqrt(np.mean(np.sum((wind - wind.mean(axis=0)) ** 2, axis=1)))),
        "saturated": float(np.mean(np.any((speeds <= 1e-9) | (speeds >= 1500.0 - 1e-6), axis=1))),
        "exit": str(run["exit"].value).split(":")[0],
    }


def table(rows: list[dict[str, Any]]) -> str:
    head = (
        "| trajectory | wind | rate | controller | RMS ‖e‖ (m) | RMS ‖e‖, t ≥ 3 s (m) | max ‖e‖ (m) | final ‖e‖ (m) "
        "| IAE x+y+z (m·s) | wind: ‖mean‖, RMS of ‖w − mean‖ (m/s) |\n|---|---|---|---|---|---|---|---|---|---|"
    )
    out = [head]
    for r in rows:
        m = r["metrics"]
        out.append(
            f"| {r['trajectory']} | {r['wind']} | {r['rate']:g} Hz | {r['controller']} | {m['rms']:.4f} | "
            f"{m['rms_late']:.4f} | {m['max']:.4f} | {m['final']:.4f} | {m['iae']:.4f} | {m['wind_mean']:.2f}, {m['wind_rms']:.3f} |"
        )
    return "\n".join(out)


def figure(runs: dict[tuple[str, str, str, float], dict[str, Any]], path: Path, rate: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    colours = dict(zip(WINDS, plt.rcParams["axes.prop_cycle"].by_key()["color"]))
    styles = {"FTSC + DO": "-", "SE(3)": "--"}
    windy = "ftsc Dryden (light, 10 ft, mean 2 m/s)"
    ax = axes[0, 0]
    for c in CONTROLLERS:
        run = runs.get((c, "circle", windy, rate))
        if run is not None:
            ax.plot(run["state"]["x"][:, 0], run["state"]["x"][:, 1], styles[c], label=c)
    run = runs.get((CONTROLLERS[0], "circle", windy, rate))
    if run is not None:
        ax.plot(run["flat"]["x"][:, 0], run["flat"]["x"][:, 1], "k:", lw=1, label="reference")
    ax.set_aspect("equal")
    ax.set_title(f"circle (r = 1 m, 1.26 m/s), {windy}")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=8)
    for ax, traj in ((axes[0, 1], "circle"), (axes[1, 0], "hover")):
        for (c, tr, w, r), run in runs.items():
            if tr != traj or r != rate:
                continue
            e = np.linalg.norm(run["state"]["x"] - run["flat"]["x"], axis=1)
            ax.semilogy(run["time"], np.maximum(e, 1e-5), styles[c], color=colours[w], lw=1.1)
        ax.set_title(
            f"circle: ‖e‖ at {rate:g} Hz (solid FTSC + DO, dashed SE(3))"
            if traj == "circle"
            else f"hover from (0.5, −0.3, 0.2) m at {rate:g} Hz (solid FTSC + DO, dashed SE(3))"
        )
        ax.set_xlabel("t (s)")
        ax.set_ylabel("‖e‖ (m)")
        ax.grid(True, which="both", alpha=0.3)
    for w, col in colours.items():
        axes[1, 0].plot([], [], color=col, label=w)
    axes[1, 0].legend(
        fontsize=7, loc="lower left", title="wind (both error panels; ‖e‖ floored at 10 µm)", title_fontsize=7
    )
    ax = axes[1, 1]
    labels = list(WINDS)
    x = np.arange(len(labels))
    for k, c in enumerate(CONTROLLERS):
        vals = [
            metrics(runs[(c, "circle", w, rate)])["rms_late"] if (c, "circle", w, rate) in runs else np.nan
            for w in labels
        ]
        ax.bar(x + (k - 0.5) * 0.38, vals, 0.38, label=c)
    ax.set_xticks(x, [lab.split(" (")[0] for lab in labels], rotation=20, fontsize=8)
    ax.set_ylabel("RMS ‖e‖, t ≥ 3 s (m)")
    ax.set_title(f"circle: tracking error by wind, {rate:g} Hz")
    ax.legend(fontsize=8)
    fig.suptitle("RotorPy's world (Hummingbird '+', aero on, 5 ms motor lag): ftsc's FTSC + DO vs RotorPy's SE(3)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="rotorpy-out", help="folder for table.md and the figures")
    parser.add_argument("--rates", type=float, nargs="+", default=[100.0], help="RotorPy sim_rate(s) (Hz)")
    parser.add_argument("--duration", type=float, default=10.0, help="s per run")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs: dict[tuple[str, str, str, float], dict[str, Any]] = {}
    rows = []
    for rate in args.rates:
        for traj in TRAJECTORIES:
            winds = list(WINDS) if traj == "circle" else ["none", "constant (2, 1, 0) m/s", list(WINDS)[-1]]
            for w in winds:
                for c in CONTROLLERS:
                    run = fly(c, traj, w, rate, args.duration, args.seed)
                    runs[(c, traj, w, rate)] = run
                    m = metrics(run)
                    rows.append({"trajectory": traj, "wind": w, "rate": rate, "controller": c, "metrics": m})
                    print(
                        f"{traj:6s} {w:45s} {rate:5g} Hz {c:10s} RMS {m['rms']:.4f} late {m['rms_late']:.4f} "
                        f"max {m['max']:.4f} final {m['final']:.4f}  ({m['exit']}, {run['wall']:.0f} s)",
                        flush=True,
                    )
    text = table(rows)
    (out / "table.md").write_text(text + "\n", encoding="utf-8")
    print(text)
    for rate in args.rates:
        figure(runs, out / f"compare_{rate:g}hz.png", rate)
    print("wrote", out / "table.md", *(out / f"compare_{r:g}hz.png" for r in args.rates))
    return 0


if __name__ == "__main__":
    sys.exit(main())
