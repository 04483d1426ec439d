"""Like-for-like numba baselines of the `case2-do` closed loop (issue #17).

Written the way a speed-minded user writes a simulation kernel: ``@njit`` without
fastmath, the stage as straight-line code on scalar locals, the state and RK4
stages in arrays allocated once per run, nothing allocated per step, constants
(1/τ, sin/cos of the constant ψ_d) hoisted out of the loop. Two kernels share one
stage:

- **metrics only** (`run_metrics`, `batch_metrics`): no recording; the metrics of
  docs/semantics.md §12 accumulated while the run goes, exactly as ftsc's
  metrics-only run computes them — IAE, ISE, ITAE (trapezoids on the recorded
  grid), final error, overshoot and settling time (against the final set-point)
  per tracking channel x, y, z, φ, θ, ψ; effort (trapezoid) and chattering (over
  every integration step) per control channel Ux, Uy, Uz, τx, τy, τz. The
  controls and errors are those of the first RK4 stage of each step, which the
  step reuses (4 evaluations of the closed loop per step, like ftsc).
- **recording** (`run_recorded`): the same, plus the 48 columns of ftsc's recorded
  rows written into a preallocated `(rows, 48)` array from that first stage.

The older `benches/numba_ftsc.py` records every signal at every step by
evaluating the closed loop a fifth time per step, in a different style (a
parameter array read in every stage, ψ_d's sine and cosine per stage, a dummy
record argument); it stays as the baseline of ftsc's recording run.

This module follows docs/semantics.md, not ftsc's source, so its agreement with
ftsc (to ~1e-9 relative) is a check of both. The scenario's numbers come from
`ftsc.Scenario`; its structure (paper plant, FTSC, both observers, constant
set-point, no saturation or lag, continuous control, constant/sine disturbances
on x, y, z) is checked in `params`.

Public API
----------
params(scenario="case2-do") -> np.ndarray                 parameter vector
run_metrics(p, dt, n, record_every=1) -> (8, 6)           metrics, rows in METRICS order
run_recorded(p, dt, n, record_every=1) -> (data, metrics) data (rows, 48) as ftsc's
batch_metrics(p, masses, dt, n, record_every=1) -> (len(masses), 8, 6)
                                     prange over runs; vehicle mass = masses[i]
                                     (plant and controller)
warmup()                                                  compile everything
"""

from __future__ import annotations

import json
import math

import numpy as np
from numba import njit, prange

__all__ = ["METRICS", "batch_metrics", "params", "run_metrics", "run_recorded", "warmup"]

METRICS = ("IAE", "ISE", "ITAE", "final_error", "overshoot", "settling_time", "effort", "chattering")
NCOL = 48
NX = 22  # P, η, Ṗ, η̇ (12) | ξφ, ξθ, ξ̇φ, ξ̇θ (4) | ẑ_p (3) | ẑ_a (3)
DIVERGENCE_LIMIT = 1e12

# ---- parameter vector ---------------------------------------------------------------
_M, _G = 0, 1
_A = 2  # a1..a3
_B = 5  # b1..b3 (1/I)
_KF, _KM, _L = 8, 9, 10
_PD = 11  # x_d, y_d, z_d
_PSID, _SPSID, _CPSID = 14, 15, 16
_GP, _GA = 17, 23  # alpha, beta, gamma, r/p, 1/tau, kn (position, attitude)
_WC, _ZC = 29, 30
_KDP, _KDA = 31, 32
_DX, _DXT = 33, 34  # constant on x: amplitude, t_on
_DY = 35  # sine on y: amplitude, frequency, phase, t_on
_DZ = 39  # sine on z: amplitude, frequency, phase, t_on
_X0 = 43  # initial P, η, Ṗ, η̇ (12)
_STEP = 55  # step per channel (NaN: none)
_SET = 61  # set-point per channel (NaN: none)
_NP = 67


def params(scenario="case2-do", **replace) -> np.ndarray:
    """The parameter vector of a `case2-do`-structured scenario (name, dict or
    `ftsc.Scenario`); keyword `replace` are field overrides (``vehicle__m=0.6``)."""
    import ftsc

    sc = scenario if isinstance(scenario, ftsc.Scenario) else ftsc.Scenario.builtin(scenario)
    if replace:
        sc = sc.replace({k.replace("__", "."): v for k, v in replace.items()})
    d = json.loads(sc.to_json())
    v, c, o, sim = d["vehicle"], d["controller"], d["observer"], d["simulation"]
    ok = (
        d["plant"]["model"] == "paper"
        and c["kind"] == "ftsc"
        and o["position"]["enabled"]
        and o["attitude"]["enabled"]
        and d["reference"]["kind"] == "constant"
        and not d["actuators"]["saturation"]
        and d["actuators"]["time_constant"] == 0.0
        and sim["control_rate"] == 0.0
        and not any(d["random_disturbance"]["sigma"])
        and d["wind"]["turbulence"]["intensity"] == "none"
        and not any(d["wind"]["mean"])
        and not any(x for grp in d["sensors"].values() for a in grp.values() for x in a)
        and set(d["plant"]) == {"model", "drag_linear", "drag_quadratic", "rotor_inertia"}
        and not any(d["plant"]["drag_linear"])
        and d["plant"]["drag_quadratic"] == 0.0
        and d["plant"]["rotor_inertia"] == 0.0
    )
    dist = {t["channel"]: t for t in d["disturbance"]}
    ok = ok and len(dist) == len(d["disturbance"]) == 3
    ok = ok and dist.get("x", {}).get("kind") == "constant"
    ok = ok and dist.get("y", {}).get("kind") == "sine" and dist.get("z", {}).get("kind") == "sine"
    if not ok:
        raise ValueError("numba_metrics runs case2-do's structure only")
    p = np.zeros(_NP)
    ix, iy, iz = v["Ix"], v["Iy"], v["Iz"]
    p[_M], p[_G] = v["m"], v["g"]
    p[_A : _A + 3] = ((iy - iz) / ix, (iz - ix) / iy, (ix - iy) / iz)
    p[_B : _B + 3] = (1.0 / ix, 1.0 / iy, 1.0 / iz)
    p[_KF], p[_KM], p[_L] = v["kF"], v["kM"], v["L"]
    ref = d["reference"]
    p[_PD : _PD + 3] = ref["position"]
    p[_PSID], p[_SPSID], p[_CPSID] = ref["yaw"], math.sin(ref["yaw"]), math.cos(ref["yaw"])
    for base, g in ((_GP, c["position"]), (_GA, c["attitude"])):
        p[base : base + 6] = (g["alpha"], g["beta"], g["gamma"], g["r"] / g["p"], 1.0 / g["tau"], g["kn"])
    p[_WC], p[_ZC] = c["filter"]["omega"], c["filter"]["zeta"]
    p[_KDP], p[_KDA] = o["position"]["kd"], o["attitude"]["kd"]
    p[_DX], p[_DXT] = dist["x"]["amplitude"], dist["x"]["t_on"]
    for base, ch in ((_DY, "y"), (_DZ, "z")):
        t = dist[ch]
        p[base : base + 4] = (t["amplitude"], t["frequency"], t["phase"], t["t_on"])
    ini = d["initial"]
    p[_X0 : _X0 + 12] = ini["position"] + ini["attitude"] + ini["velocity"] + ini["attitude_rate"]
    set_point = np.array([*ref["position"], np.nan, np.nan, ref["yaw"]])
    y0 = p[_X0 : _X0 + 6]
    step = set_point - y0
    step[step == 0.0] = np.nan  # a zero step counts as none (§12)
    p[_STEP : _STEP + 6] = step
    p[_SET : _SET + 6] = set_point
    return p


def _sig(x, a):
    if x == 0.0:
        return 0.0
    return math.copysign(abs(x) ** a, x)


_sig = njit(fastmath=False)(_sig)


def _make_stage(record):
    """The closed loop at one stage (t, x) → dx, in docs/semantics.md §9 order.

    Returns the controls (Ux, Uy, Uz, τx, τy, τz). With `record` (a compile-time
    constant) it also writes columns 13–47 of a recorded row (after t and the
    12 plant states)."""

    @njit(fastmath=False)
    def stage(t, x, dx, p, row):
        m, g = p[_M], p[_G]
        kdp, kda = p[_KDP], p[_KDA]
        spd, cpd = p[_SPSID], p[_CPSID]
        px, py, pz, vx, vy, vz = x[0], x[1], x[2], x[6], x[7], x[8]
        phi, th, psi, wp, wq, wr = x[3], x[4], x[5], x[9], x[10], x[11]
        xi0, xi1, xid0, xid1 = x[12], x[13], x[14], x[15]
        # position DO estimate (12)
        dp0 = x[16] + kdp * vx
        dp1 = x[17] + kdp * vy
        dp2 = x[18] + kdp * vz
        # position FTSC (21), (25): f = 0, B = I, reference at rest
        al, be, ga, rp, it, kn = p[_GP], p[_GP + 1], p[_GP + 2], p[_GP + 3], p[_GP + 4], p[_GP + 5]
        e0, e1, e2 = px - p[_PD], py - p[_PD + 1], pz - p[_PD + 2]
        s0 = vx + al * e0 + be * _sig(e0, ga)
        s1 = vy + al * e1 + be * _sig(e1, ga)
        s2 = vz + al * e2 + be * _sig(e2, ga)
        ux = -dp0 - (_sig(s0 * it, rp) + kn * s0)
        uy = -dp1 - (_sig(s1 * it, rp) + kn * s1)
        uz = -dp2 - (_sig(s2 * it, rp) + kn * s2)
        # decoupling (5)
        ug = uz + g
        uf = m * math.sqrt(ux * ux + uy * uy + ug * ug)
        if uf == 0.0:
            phi_c = 0.0
        else:
            v = (m / uf) * (ux * spd - uy * cpd)
            phi_c = math.asin(min(1.0, max(-1.0, v)))
        th_c = math.atan2(ux * cpd + uy * spd, ug)
        # command filter (§7)
        wc, zc = p[_WC], p[_ZC]
        xidd0 = wc * wc * (phi_c - xi0) - 2.0 * zc * wc * xid0
        xidd1 = wc * wc * (th_c - xi1) - 2.0 * zc * wc * xid1
        # attitude DO estimate (12)
        da0 = x[19] + kda * wp
        da1 = x[20] + kda * wq
        da2 = x[21] + kda * wr
        # attitude FTSC: f at the rates, B = diag(b)
        b1, b2, b3 = p[_B], p[_B + 1], p[_B + 2]
        f0 = p[_A] * wq * wr
        f1 = p[_A + 1] * wp * wr
        f2 = p[_A + 2] * wp * wq
        al, be, ga, rp, it, kn = p[_GA], p[_GA + 1], p[_GA + 2], p[_GA + 3], p[_GA + 4], p[_GA + 5]
        ea0, ea1, ea2 = phi - xi0, th - xi1, psi - p[_PSID]
        sa0 = (wp - xid0) + al * ea0 + be * _sig(ea0, ga)
        sa1 = (wq - xid1) + al * ea1 + be * _sig(ea1, ga)
        sa2 = wr + al * ea2 + be * _sig(ea2, ga)
        tx = (xidd0 - f0 - da0 - (_sig(sa0 * it, rp) + kn * sa0)) / b1
        ty = (xidd1 - f1 - da1 - (_sig(sa1 * it, rp) + kn * sa1)) / b2
        tz = (-f2 - da2 - (_sig(sa2 * it, rp) + kn * sa2)) / b3
        # disturbance d(t): constant on x, sines on y and z, each from its t_on
        d0 = p[_DX] if t >= p[_DXT] else 0.0
        d1 = p[_DY] * math.sin(p[_DY + 1] * t + p[_DY + 2]) if t >= p[_DY + 3] else 0.0
        d2 = p[_DZ] * math.sin(p[_DZ + 1] * t + p[_DZ + 2]) if t >= p[_DZ + 3] else 0.0
        # plant (4): applied wrench = commanded (no saturation, lag or mismatch)
        cph, sph = math.cos(phi), math.sin(phi)
        cth, sth = math.cos(th), math.sin(th)
        cps, sps = math.cos(psi), math.sin(psi)
        a = uf / m
        ap0 = a * (cph * sth * cps + sph * sps)
        ap1 = a * (cph * sth * sps - sph * cps)
        ap2 = a * (cph * cth) - g
        aa0 = f0 + b1 * tx
        aa1 = f1 + b2 * ty
        aa2 = f2 + b3 * tz
        dx[0], dx[1], dx[2] = vx, vy, vz
        dx[3], dx[4], dx[5] = wp, wq, wr
        dx[6], dx[7], dx[8] = ap0 + d0, ap1 + d1, ap2 + d2
        dx[9], dx[10], dx[11] = aa0, aa1, aa2
        dx[12], dx[13], dx[14], dx[15] = xid0, xid1, xidd0, xidd1
        # observers (11): a_known = U_p_act and f + b τ of the applied input
        dx[16] = -kdp * (ap0 + dp0)
        dx[17] = -kdp * (ap1 + dp1)
        dx[18] = -kdp * (ap2 + dp2)
        dx[19] = -kda * (aa0 + da0)
        dx[20] = -kda * (aa1 + da1)
        dx[21] = -kda * (aa2 + da2)
        if record:
            row[13], row[14], row[15] = p[_PD], p[_PD + 1], p[_PD + 2]
            row[16], row[17], row[18] = xi0, xi1, p[_PSID]
            row[19], row[20], row[21] = ux, uy, uz
            row[22], row[23], row[24], row[25] = uf, tx, ty, tz
            # rotor speeds by the inverter (7)
            kf, km, el = p[_KF], p[_KM], p[_L]
            c = 1.0 / (4.0 * kf * km * el)
            kml, kfl = km * el, kf * el
            w1 = c * (kml * uf - 2.0 * km * ty + kfl * tz)
            w2 = c * (kml * uf + 2.0 * km * tx - kfl * tz)
            w3 = c * (kml * uf + 2.0 * km * ty + kfl * tz)
            w4 = c * (kml * uf - 2.0 * km * tx - kfl * tz)
            row[26] = math.sqrt(w1) if w1 > 0.0 else 0.0
            row[27] = math.sqrt(w2) if w2 > 0.0 else 0.0
            row[28] = math.sqrt(w3) if w3 > 0.0 else 0.0
            row[29] = math.sqrt(w4) if w4 > 0.0 else 0.0
            row[30], row[31], row[32] = d0, d1, d2
            row[33], row[34], row[35] = 0.0, 0.0, 0.0
            row[36], row[37], row[38] = dp0, dp1, dp2
            row[39], row[40], row[41] = da0, da1, da2
            row[42], row[43], row[44] = s0, s1, s2
            row[45], row[46], row[47] = sa0, sa1, sa2
        return ux, uy, uz, tx, ty, tz

    return stage


_stage = _make_stage(False)
_stage_rec = _make_stage(True)


def _make_run(record):
    stage = _stage_rec if record else _stage

    @njit(fastmath=False)
    def run(p, dt, n, record_every, out, data):
        """n RK4 steps; metrics into out (8, 6); rows into data if record.
        Returns the steps done (< n if the run diverged; its metrics are then NaN)."""
        x = np.empty(NX)
        k1 = np.empty(NX)
        k2 = np.empty(NX)
        k3 = np.empty(NX)
        k4 = np.empty(NX)
        xs = np.empty(NX)
        u = np.empty(6)
        e = np.empty(6)
        pu = np.zeros(6)  # controls at the previous step (chattering)
        pe = np.zeros(6)  # errors at the previous recorded step
        pr = np.zeros(6)  # controls at the previous recorded step
        iae = np.zeros(6)
        ise = np.zeros(6)
        itae = np.zeros(6)
        effort = np.zeros(6)
        chat = np.zeros(6)
        peak = np.zeros(6)
        last_out = np.zeros(6)
        fin_off = np.zeros(6)
        step = p[_STEP : _STEP + 6]
        setp = p[_SET : _SET + 6]
        # initial state (§15): ξ(0) = cmd(0) at D̂(0) = 0, ξ̇(0) = 0, ẑ(0) = −kd ẋ2(0)
        for i in range(12):
            x[i] = p[_X0 + i]
        for i in range(12, NX):
            x[i] = 0.0
        for i in range(3):
            x[16 + i] = -p[_KDP] * x[6 + i]
            x[19 + i] = -p[_KDA] * x[9 + i]
        al, be, ga, rp, it, kn = p[_GP], p[_GP + 1], p[_GP + 2], p[_GP + 3], p[_GP + 4], p[_GP + 5]
        for i in range(3):
            ei = x[i] - p[_PD + i]
            si = x[6 + i] + al * ei + be * _sig(ei, ga)
            u[i] = -(_sig(si * it, rp) + kn * si)
        m, g = p[_M], p[_G]
        ug = u[2] + g
        uf = m * math.sqrt(u[0] * u[0] + u[1] * u[1] + ug * ug)
        if uf != 0.0:
            v = (m / uf) * (u[0] * p[_SPSID] - u[1] * p[_CPSID])
            x[12] = math.asin(min(1.0, max(-1.0, v)))
        x[13] = math.atan2(u[0] * p[_CPSID] + u[1] * p[_SPSID], ug)

        h2 = 0.5 * dt
        h6 = dt / 6.0
        tp = 0.0
        row_i = 0
        k = 0
        while True:
            t = k * dt
            row = data[row_i] if record else x
            u[0], u[1], u[2], u[3], u[4], u[5] = stage(t, x, k1, p, row)
            if k > 0:
                for c in range(6):
                    chat[c] += abs(u[c] - pu[c])
            for c in range(6):
                pu[c] = u[c]
            if k % record_every == 0:
                e[0], e[1], e[2] = x[0] - p[_PD], x[1] - p[_PD + 1], x[2] - p[_PD + 2]
                e[3], e[4], e[5] = x[3] - x[12], x[4] - x[13], x[5] - p[_PSID]
                if k > 0:
                    h = 0.5 * (t - tp)
                    for c in range(6):
                        a0, a1 = abs(pe[c]), abs(e[c])
                        iae[c] += (a0 + a1) * h
                        ise[c] += (pe[c] * pe[c] + e[c] * e[c]) * h
                        itae[c] += (a0 * tp + a1 * t) * h
                        effort[c] += (pr[c] * pr[c] + u[c] * u[c]) * h
                for c in range(6):
                    if step[c] == step[c]:  # channels with a step
                        off = x[c] - setp[c]
                        peak[c] = max(peak[c], off if step[c] > 0.0 else -off)
                        if abs(off) > 0.02 * abs(step[c]):
                            last_out[c] = t
                        fin_off[c] = abs(off)
                    pe[c] = e[c]
                    pr[c] = u[c]
                tp = t
                if record:
                    row[0] = t
                    for i in range(12):
                        row[1 + i] = x[i]
                    row_i += 1
            if k == n:
                break
            for i in range(NX):
                xs[i] = x[i] + h2 * k1[i]
            _stage(t + h2, xs, k2, p, x)  # stages 2-4 record nothing
            for i in range(NX):
                xs[i] = x[i] + h2 * k2[i]
            _stage(t + h2, xs, k3, p, x)
            for i in range(NX):
                xs[i] = x[i] + dt * k3[i]
            _stage(t + dt, xs, k4, p, x)
            bounded = True
            for i in range(NX):
                x[i] = x[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * h6
                bounded &= abs(x[i]) <= DIVERGENCE_LIMIT
            k += 1
            if not bounded:
                out[:, :] = np.nan
                return k
        for c in range(6):
            out[0, c] = iae[c]
            out[1, c] = ise[c]
            out[2, c] = itae[c]
            out[3, c] = pe[c]
            if step[c] == step[c]:
                out[4, c] = peak[c]
                out[5, c] = np.nan if fin_off[c] > 0.02 * abs(step[c]) else last_out[c]
            else:
                out[4, c] = np.nan
                out[5, c] = np.nan
            out[6, c] = effort[c]
            out[7, c] = chat[c]
        return n

    return run


_run_m = _make_run(False)
_run_r = _make_run(True)
_NO_ROWS = np.empty((0, NCOL))


@njit(fastmath=False, parallel=True)
def _batch(p, masses, dt, n, record_every, out):
    for i in prange(masses.shape[0]):
        q = p.copy()
        q[_M] = masses[i]  # vehicle mass: plant and controller
        _run_m(q, dt, n, record_every, out[i], _NO_ROWS)


def run_metrics(p: np.ndarray, dt: float = 1e-3, n: int = 10_000, record_every: int = 1, out=None) -> np.ndarray:
    """One metrics-only run of `n` steps: (8, 6), rows in METRICS order."""
    out = np.empty((8, 6)) if out is None else out
    _run_m(p, float(dt), int(n), int(record_every), out, _NO_ROWS)
    return out


def run_recorded(p: np.ndarray, dt: float = 1e-3, n: int = 10_000, record_every: int = 1):
    """One recorded run: (data (n // record_every + 1, 48) as ftsc's rows, metrics (8, 6))."""
    data = np.empty((n // record_every + 1, NCOL))
    out = np.empty((8, 6))
    _run_r(p, float(dt), int(n), int(record_every), out, data)
    return data, out


def batch_metrics(p: np.ndarray, masses, dt: float = 1e-3, n: int = 10_000, record_every: int = 1) -> np.ndarray:
    """Metrics-only runs over `masses` in `prange` (numba's threads: numba.set_num_threads)."""
    masses = np.ascontiguousarray(masses, dtype=np.float64)
    out = np.empty((masses.shape[0], 8, 6))
    _batch(p, masses, float(dt), int(n), int(record_every), out)
    return out


def warmup() -> None:
    """Compile every kernel (short runs)."""
    p = params()
    run_metrics(p, 1e-3, 10)
    run_recorded(p, 1e-3, 10)
    batch_metrics(p, np.array([0.6, 0.65]), 1e-3, 10)
