"""The scenarios' references in numpy, for ``n`` environments at their own times.

The environments need ``P_d``, ``Ṗ_d``, ``P̈_d``, ``ψ_d`` and ``ψ̇_d`` of every
sub-environment at its own episode time for the observation and the reward, in
one vectorised call. The core samples references inside its controller only
(it exports no sampler), so the closed forms of docs/references.md are written
again here, for the kinds ``constant``, ``step``, ``helix``, ``lissajous`` and
``figure8``, in the same arithmetic as ``inputs/reference.rs``. They agree with
the core's samples to rounding (tests/test_gym_reference.py checks them against
the controller's own reference). ``waypoints`` is not supported here.

The residual action mode leaves the reference to the controller, which samples
it itself: these samples enter only the observation and the reward.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ftsc.errors import ConfigError

__all__ = ["KINDS", "References"]

#: The reference kinds the environments can sample.
KINDS = ("constant", "step", "helix", "lissajous", "figure8")

# per-lane parameters of each sampled form, by column
_STEP = ("sx", "sy", "sz", "syaw", "tx", "ty", "tz", "tyaw", "t0", "inv_t", "smooth")
_HELIX = ("cx", "cy", "cz", "radius", "omega", "phase", "climb", "yaw0", "yaw_rate")
_LISS = ("cx", "cy", "cz", "ax", "ay", "az", "fx", "fy", "fz", "px", "py", "pz", "yaw", "yaw_rate")
_CONST = ("x", "y", "z", "yaw")


def _row(kind: str, ref: Mapping[str, Any]) -> list[float]:
    """One lane's parameters of `kind` from a scenario's ``[reference]`` table."""
    if kind == "constant":
        return [*ref["position"], ref["yaw"]]
    if kind == "step":
        smoothing = float(ref["smoothing"])
        smooth = smoothing > 0.0
        return [
            *ref["start"],
            ref["start_yaw"],
            *ref["position"],
            ref["yaw"],
            ref["t0"],
            1.0 / smoothing if smooth else 0.0,
            1.0 if smooth else 0.0,
        ]
    if kind == "helix":
        omega = float(ref["omega"])
        yaw, rate = float(ref["yaw"]), float(ref["yaw_rate"])
        if ref["yaw_mode"] == "tangent":
            # the core folds the heading θ + sign(ω) π/2 into the yaw's offset and rate
            yaw, rate = yaw + (float(ref["phase"]) + math.copysign(1.0, omega) * (math.pi / 2)), rate + omega
        return [*ref["center"], ref["radius"], omega, ref["phase"], ref["climb_rate"], yaw, rate]
    if kind == "figure8":
        a, w = float(ref["size"]), float(ref["omega"])
        return [*ref["center"], a, a * 0.5, 0.0, w, w * 2.0, 0.0, 0.0, 0.0, 0.0, ref["yaw"], ref["yaw_rate"]]
    # lissajous
    return [*ref["center"], *ref["amplitude"], *ref["frequency"], *ref["phase"], ref["yaw"], ref["yaw_rate"]]


class References:
    """The references of `n` lanes of one kind, each with its own parameters.

    Parameters
    ----------
    tables : sequence of mapping
        One scenario ``[reference]`` table per lane (all of one kind).
    """

    def __init__(self, tables: Sequence[Mapping[str, Any]]):
        kind = str(tables[0]["kind"])
        if kind == "circle":
            kind = "helix"
        if kind not in KINDS:
            raise ConfigError(
                f"reference.kind = {kind!r}: ftsc.gym samples the references {', '.join(KINDS)} "
                "(waypoints are sampled by the core's controller only)"
            )
        self.kind = kind
        self._columns = {"constant": _CONST, "step": _STEP, "helix": _HELIX, "figure8": _LISS, "lissajous": _LISS}[kind]
        self.n = len(tables)
        self._p = np.array([_row(kind, t) for t in tables], dtype=np.float64)
        self._derived()

    def set(self, lanes: Sequence[int] | np.ndarray, tables: Sequence[Mapping[str, Any]]) -> None:
        """New parameters for `lanes` (one ``[reference]`` table each)."""
        if len(lanes) == 0:
            return
        self._p[np.asarray(lanes)] = np.array([_row(self.kind, t) for t in tables], dtype=np.float64)
        self._derived()

    def _col(self, name: str) -> np.ndarray:
        return self._p[:, self._columns.index(name)]

    def _derived(self) -> None:
        """The products the core forms once (``r ω``, ``A f``, …)."""
        if self.kind == "helix":
            r, w = self._col("radius"), self._col("omega")
            self._r_omega = r * w
            self._r_omega2 = r * w * w
        elif self.kind in ("lissajous", "figure8"):
            a = self._p[:, 3:6]
            f = self._p[:, 6:9]
            self._af = a * f
            self._af2 = a * f * f
        elif self.kind == "constant":
            n = self.n
            z3 = np.zeros((n, 3))
            self._fixed = (self._p[:, :3].copy(), z3, z3, self._p[:, 3].copy(), np.zeros(n))
            r = np.zeros((n, 12))
            r[:, 0:3] = self._p[:, :3]
            r[:, 5] = self._p[:, 3]
            self._fixed_state = (r, z3)
            for a in (*self._fixed, r):
                a.flags.writeable = False

    @property
    def moving(self) -> bool:
        """Whether the samples depend on time."""
        return self.kind != "constant"

    def state(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The reference as a state at the lanes' times `t`: ``[P_d, 0, 0, ψ_d, Ṗ_d,
        0, 0, ψ̇_d]`` (n, 12) and ``P̈_d`` (n, 3), not to be changed (a constant
        reference's are read-only arrays kept between calls)."""
        if self.kind == "constant":
            return self._fixed_state
        pos, vel, acc, yaw, rate = self.sample(t)
        r = np.zeros((self.n, 12))
        r[:, 0:3] = pos
        r[:, 5] = yaw
        r[:, 6:9] = vel
        r[:, 11] = rate
        return r, acc

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``P_d`` (n, 3), ``Ṗ_d`` (n, 3), ``P̈_d`` (n, 3), ``ψ_d`` (n,), ``ψ̇_d`` (n,)
        at the lanes' times `t` (n,), not to be changed (a constant reference's
        are read-only arrays kept between calls)."""
        n = self.n
        if self.kind == "constant":
            return self._fixed
        if self.kind == "helix":
            c = self._p
            th = c[:, 4] * t + c[:, 5]
            s, co = np.sin(th), np.cos(th)
            pos = np.empty((n, 3))
            pos[:, 0] = c[:, 0] + c[:, 3] * co
            pos[:, 1] = c[:, 1] + c[:, 3] * s
            pos[:, 2] = c[:, 2] + c[:, 6] * t
            vel = np.empty((n, 3))
            vel[:, 0] = -(self._r_omega * s)
            vel[:, 1] = self._r_omega * co
            vel[:, 2] = c[:, 6]
            acc = np.zeros((n, 3))
            acc[:, 0] = -(self._r_omega2 * co)
            acc[:, 1] = -(self._r_omega2 * s)
            return pos, vel, acc, c[:, 7] + c[:, 8] * t, c[:, 8].copy()
        if self.kind in ("lissajous", "figure8"):
            c = self._p
            arg = c[:, 6:9] * t[:, None] + c[:, 9:12]
            s, co = np.sin(arg), np.cos(arg)
            pos = c[:, 0:3] + c[:, 3:6] * s
            vel = self._af * co
            acc = -(self._af2 * s)
            return pos, vel, acc, c[:, 12] + c[:, 13] * t, c[:, 13].copy()
        # step: start + Δσ while q >= 1/2, target − Δq after (as the core)
        c = self._p
        start, target = c[:, 0:4], c[:, 4:8]
        delta = target - start
        inv_t, smooth = c[:, 9], c[:, 10] > 0.0
        dt = t - c[:, 8]
        after = dt >= 0.0
        tau = np.maximum(dt, 0.0) * inv_t
        e = np.exp(-tau)
        half_tau2 = tau * tau * 0.5
        q = np.where(smooth, e * (1.0 + tau + half_tau2), np.where(after, 0.0, 1.0))
        ds = np.where(smooth, e * half_tau2 * inv_t, 0.0)
        dds = np.where(smooth, e * (tau - half_tau2) * (inv_t * inv_t), 0.0)
        early = (q >= 0.5)[:, None]
        p = np.where(early, start + delta * (1.0 - q)[:, None], target - delta * q[:, None])
        v = delta * ds[:, None]
        a = delta * dds[:, None]
        return p[:, :3].copy(), v[:, :3].copy(), a[:, :3].copy(), p[:, 3].copy(), v[:, 3].copy()
