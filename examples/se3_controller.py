"""Your own controller in ftsc's world: the geometric tracking controller on SE(3)
of Lee, Leok & McClamroch (2010), written in plain numpy, flies ftsc's rigid body
(``ftsc.Plant``: Newton–Euler, drag, lagging saturated rotors, Dryden wind) on the
``helix`` scenario at 100 Hz, next to FTSC (``ftsc.Controller`` of the same
scenario). Both loops are recorded by ``ftsc.Recorder``, so both get ftsc's
metrics, and the script draws them side by side (docs/loop.md).

    python examples/se3_controller.py se3.png            # moderate Dryden wind
    python examples/se3_controller.py se3.png --no-wind

T. Lee, M. Leok, N. H. McClamroch, "Geometric tracking control of a quadrotor UAV
on SE(3)", 49th IEEE Conference on Decision and Control, 2010, pp. 5420–5425.

The paper's frames have z down; ftsc's world frame has z up (gravity ``−g e3``), so
the force is ``f = (−kx ex − kv ev + m g e3 + m ẍd) · R e3`` and ``b3d`` points along
that vector. ``R = Rz(ψ) Ry(θ) Rx(φ)`` is the body-to-world rotation of ftsc's ZYX
Euler angles, ``Ω`` the body rates (from the measured Euler-angle rates). The
moment is the paper's
``M = −kR eR − kΩ eΩ + Ω × JΩ − J (Ω̂ Rᵀ Rd Ωd − Rᵀ Rd Ω̇d)``,
``eR = ½ vee(Rdᵀ R − Rᵀ Rd)``, ``eΩ = Ω − Rᵀ Rd Ωd``. ``Ωd`` and ``Ω̇d`` are those of
the reference's own attitude (the thrust direction of ``m (ẍd + g e3)`` and the
reference yaw), by central differences of the analytic helix; the feedback part
of ``Rd`` is not differentiated. ``(f, M)`` become rotor speeds through the
inverse of ftsc's '+' map (6): ``U_F = kF Σω²``, ``τx = kF L (ω2² − ω4²)``,
``τy = kF L (ω3² − ω1²)``, ``τz = kM (ω1² − ω2² + ω3² − ω4²)``.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

import ftsc

E3 = np.array([0.0, 0.0, 1.0])


# --- SO(3) ---------------------------------------------------------------------------
def rotation(eta: np.ndarray) -> np.ndarray:
    """Body-to-world rotation of ZYX Euler angles ``[φ, θ, ψ]``: ``Rz(ψ) Ry(θ) Rx(φ)``."""
    sf, cf = math.sin(eta[0]), math.cos(eta[0])
    st, ct = math.sin(eta[1]), math.cos(eta[1])
    sp, cp = math.sin(eta[2]), math.cos(eta[2])
    return np.array(
        [
            [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
            [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
            [-st, sf * ct, cf * ct],
        ]
    )


def euler(r: np.ndarray) -> np.ndarray:
    """ZYX Euler angles of a rotation (ψ in (−π, π])."""
    return np.array(
        [math.atan2(r[2, 1], r[2, 2]), -math.asin(max(-1.0, min(1.0, r[2, 0]))), math.atan2(r[1, 0], r[0, 0])]
    )


def body_rates(eta: np.ndarray, eta_dot: np.ndarray) -> np.ndarray:
    """``ω = W(η)⁻¹ η̇``: body rates from ZYX Euler-angle rates (docs/rigid-body.md)."""
    sf, cf = math.sin(eta[0]), math.cos(eta[0])
    st, ct = math.sin(eta[1]), math.cos(eta[1])
    dphi, dtheta, dpsi = eta_dot
    return np.array([dphi - dpsi * st, dtheta * cf + dpsi * ct * sf, -dtheta * sf + dpsi * ct * cf])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` of two 3-vectors (``np.cross`` is slow on small arrays)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def hat(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def vee(m: np.ndarray) -> np.ndarray:
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


def desired_rotation(b3: np.ndarray, yaw: float) -> np.ndarray:
    """``Rd = [b1d, b2d, b3d]`` with the thrust axis `b3` and a heading whose ZYX yaw
    is `yaw`: ``b1d ⊥ [−sin ψ, cos ψ, 0]``."""
    b2c = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    b1 = cross(b2c, b3)
    b1 /= math.sqrt(b1 @ b1)
    return np.column_stack([b1, cross(b3, b1), b3])


# --- the reference -------------------------------------------------------------------
class HelixReference:
    """The ``helix`` reference of docs/references.md, written out again, with its
    derivatives: ``P_d = center + radius [cos θ, sin θ, 0] + [0, 0, climb t]``,
    ``θ = omega t + phase``; tangent or constant yaw."""

    def __init__(self, table: dict):
        if table["kind"] != "helix":
            raise ValueError(f"this example flies a helix, not {table['kind']!r}")
        self.c = np.asarray(table["center"], dtype=float)
        self.r, self.w, self.phase = table["radius"], table["omega"], table["phase"]
        self.climb = table["climb_rate"]
        self.yaw0, self.yaw_rate = table["yaw"], table["yaw_rate"]
        self.tangent = table["yaw_mode"] == "tangent"

    def position(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``P_d``, ``Ṗ_d``, ``P̈_d`` at `t`."""
        th = self.w * t + self.phase
        c, s = math.cos(th), math.sin(th)
        r, w = self.r, self.w
        x = self.c + np.array([r * c, r * s, self.climb * t])
        v = np.array([-r * w * s, r * w * c, self.climb])
        a = np.array([-r * w * w * c, -r * w * w * s, 0.0])
        return x, v, a

    def yaw(self, t: float) -> float:
        psi = self.yaw0 + self.yaw_rate * t
        if self.tangent:
            psi += self.w * t + self.phase + math.copysign(math.pi / 2, self.w)
        return psi

    def attitude(self, t: float, g: float) -> np.ndarray:
        """The reference's own attitude: thrust along ``ẍd + g e3``, heading ψ_d."""
        _, _, a = self.position(t)
        f = a + g * E3
        return desired_rotation(f / math.sqrt(f @ f), self.yaw(t))

    def attitude_rates(self, t: float, g: float, h: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
        """``Ωd`` and ``Ω̇d`` of :meth:`attitude` (``Ṙd = Rd Ω̂d``), by central
        differences of step `h` (errors O(h²))."""
        r = [self.attitude(t + k * h, g) for k in (-2, -1, 0, 1, 2)]

        def omega(k: int) -> np.ndarray:  # Ωd at t + (k − 2) h
            return vee(r[k].T @ (r[k + 1] - r[k - 1])) / (2 * h)

        return omega(2), (omega(3) - omega(1)) / (2 * h)


# --- the controller ------------------------------------------------------------------
class SE3Controller:
    """Lee, Leok & McClamroch's controller for the model of a scenario
    (``[vehicle]``: m, g, inertia, kF, kM, L) tracking its helix reference.

    Default gains: position loop ``ω = 3 rad/s`` critically damped
    (``kx = m ω²``, ``kv = 2 m ω``), attitude loop ``kR = 12² J̄``, ``kΩ = 2·0.9·12 J̄``
    with ``J̄`` the mean inertia; scalar gains as in the paper.
    """

    def __init__(self, scenario: ftsc.Scenario, kx=None, kv=None, kr=None, kw=None):
        v = scenario["vehicle"]
        self.m, self.g = v["m"], v["g"]
        self.J = np.diag([v["Ix"], v["Iy"], v["Iz"]])
        j = float(np.mean(np.diag(self.J)))
        self.kx = 9.0 * self.m if kx is None else kx
        self.kv = 6.0 * self.m if kv is None else kv
        self.kr = 144.0 * j if kr is None else kr
        self.kw = 2 * 0.9 * 12.0 * j if kw is None else kw
        self.reference = HelixReference(scenario["reference"])
        kf, km, kl = v["kF"], v["kM"], v["kF"] * v["L"]
        # (6): [U_F, τx, τy, τz] = A ω², rotor i at +x, +y, −x, −y
        self.mixer = np.array([[kf, kf, kf, kf], [0.0, kl, 0.0, -kl], [-kl, 0.0, kl, 0.0], [km, -km, km, -km]])
        self.inverse = np.linalg.inv(self.mixer)
        a = scenario["actuators"]
        self.limits = (a["omega_min"] ** 2, a["omega_max"] ** 2) if a["saturation"] else (0.0, math.inf)

    def step(self, t: float, state: np.ndarray) -> dict[str, np.ndarray]:
        """The command for the measured ftsc state ``[P, η, Ṗ, η̇]`` at `t`: rotor
        speeds, and what the recorder shows (the commanded acceleration as the
        virtual control, the attitude reference)."""
        x, eta, v, eta_dot = state[0:3], state[3:6], state[6:9], state[9:12]
        xd, vd, ad = self.reference.position(t)
        ex, ev = x - xd, v - vd
        r = rotation(eta)
        w = body_rates(eta, eta_dot)
        force = -self.kx * ex - self.kv * ev + self.m * self.g * E3 + self.m * ad
        thrust = float(force @ (r @ E3))
        psi_d = self.reference.yaw(t)
        rd = desired_rotation(force / math.sqrt(force @ force), psi_d)
        wd, wd_dot = self.reference.attitude_rates(t, self.g)
        er = 0.5 * vee(rd.T @ r - r.T @ rd)
        ew = w - r.T @ rd @ wd
        moment = (
            -self.kr * er - self.kw * ew + cross(w, self.J @ w) - self.J @ (hat(w) @ r.T @ rd @ wd - r.T @ rd @ wd_dot)
        )
        w2 = np.clip(self.inverse @ np.concatenate([[thrust], moment]), *self.limits)
        eta_d = euler(rd)
        return {
            "rotor_speed": np.sqrt(np.maximum(w2, 0.0)),
            "thrust": thrust,
            "moment": moment,
            "virtual_control": force / self.m - self.g * E3,
            "attitude_ref": np.array([eta_d[0], eta_d[1], psi_d]),
        }


# --- the two loops -------------------------------------------------------------------
def scenario(wind: bool = True, rate: float = 100.0, duration: float | None = None) -> ftsc.Scenario:
    """The built-in ``helix`` at `rate` Hz; with `wind`, a 2 m/s mean wind along x
    with moderate Dryden turbulence."""
    changes: dict = {"simulation.control_rate": rate}
    if duration is not None:
        changes["simulation.duration"] = duration
    if wind:
        changes.update(
            {
                "name": "helix-wind",
                "wind.mean": [2.0, 1.0, 0.0],
                "wind.turbulence.intensity": "moderate",
                "wind.turbulence.altitude": 10.0,
            }
        )
    return ftsc.Scenario.builtin("helix").replace(changes)


def _steps(sc: ftsc.Scenario, plant: ftsc.Plant) -> int:
    return round(sc["simulation.duration"] / plant.period)


def fly_se3(sc: ftsc.Scenario, controller: SE3Controller | None = None) -> ftsc.SimResult:
    """The SE(3) controller on ftsc's plant, one step per control period."""
    plant = ftsc.Plant(sc)
    ctrl = controller or SE3Controller(sc)
    rec = ftsc.Recorder(plant)
    for _ in range(_steps(sc, plant) + 1):
        u = ctrl.step(plant.t, plant.measured)
        rec.record(plant, virtual_control=u["virtual_control"], attitude_ref=u["attitude_ref"])
        plant.step(rotor_speed=u["rotor_speed"])
    return rec.result()


def fly_ftsc(sc: ftsc.Scenario) -> ftsc.SimResult:
    """FTSC (``ftsc.Controller``) on the same plant: the loop of docs/loop.md."""
    plant, ctrl = ftsc.Plant(sc), ftsc.Controller(sc)
    rec = ftsc.Recorder(plant)
    init = ctrl.reset(plant.state)
    plant.reset(rotor_speed=init.rotor_speed)
    for _ in range(_steps(sc, plant) + 1):
        cmd = ctrl.step(plant.t, plant.measured, rotor_speed=plant.rotor_speed)
        rec.record(plant, cmd)
        plant.step(cmd)
    return rec.result()


def position_error(res: ftsc.SimResult) -> np.ndarray:
    """``|P − P_d|`` per row (m)."""
    return np.linalg.norm(res.position - res.position_ref, axis=1)


def figure(results: dict[str, ftsc.SimResult], path: str | Path, title: str = ""):
    """Path in the horizontal plane, height, position error and rotor speeds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(11, 8), constrained_layout=True)
    first = next(iter(results.values()))
    ax[0, 0].plot(first.position_ref[:, 0], first.position_ref[:, 1], "k--", lw=1, label="reference")
    for (name, res), color in zip(results.items(), ("C0", "C3")):
        ax[0, 0].plot(res.position[:, 0], res.position[:, 1], color=color, lw=1.2, label=name)
        ax[0, 1].plot(res.t, res.position[:, 2] - res.position_ref[:, 2], color=color, lw=1.2, label=name)
        ax[1, 0].semilogy(res.t, np.maximum(position_error(res), 1e-6), color=color, lw=1.2, label=name)
        ax[1, 1].plot(res.t, res.rotor_speed[:, 0], color=color, lw=0.8, label=f"{name}: ω1")
    ax[0, 0].set(xlabel="x [m]", ylabel="y [m]", title="path (top view)", aspect="equal")
    ax[0, 1].set(xlabel="t [s]", ylabel="z − z_d [m]", title="height error")
    ax[1, 0].set(xlabel="t [s]", ylabel="|P − P_d| [m]", title="position error", ylim=(1e-3, None))
    ax[1, 1].set(xlabel="t [s]", ylabel="ω1 [rad/s]", title="rotor 1 speed")
    for a in ax.flat:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def main(argv: list[str] | None = None) -> dict[str, ftsc.SimResult]:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("figure", help="where to write the figure (PNG)")
    p.add_argument("--no-wind", action="store_true", help="calm air instead of moderate Dryden wind")
    p.add_argument("--rate", type=float, default=100.0, help="control rate (Hz)")
    p.add_argument("--duration", type=float, default=None, help="seconds (default: the scenario's 20 s)")
    args = p.parse_args(argv)
    sc = scenario(wind=not args.no_wind, rate=args.rate, duration=args.duration)
    results = {"SE(3), Lee et al.": fly_se3(sc), "FTSC + DO": fly_ftsc(sc)}
    table = ftsc.compare(results, metrics=["IAE", "final_error"])
    print(table.to_pandas().to_string(float_format=lambda v: f"{v:.4g}") if _has_pandas() else table)
    for name, res in results.items():
        e = position_error(res)
        print(
            f"{name}: final |P − P_d| = {e[-1] * 100:.2f} cm, max over the second half {e[len(e) // 2 :].max() * 100:.2f} cm"
        )
    wind = "calm air" if args.no_wind else "2 m/s mean wind, moderate Dryden turbulence"
    path = figure(results, args.figure, f"helix, rigid body, motor lag, {wind}; control at {args.rate:g} Hz")
    print(f"wrote {path}")
    return results


def _has_pandas() -> bool:
    try:
        import pandas  # noqa: F401
    except ImportError:
        return False
    return True


if __name__ == "__main__":
    main(sys.argv[1:])
