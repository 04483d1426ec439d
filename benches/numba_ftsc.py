"""Numba baseline: the ftsc closed loop as a speed-minded Python user would write it.

Scenario "case2-do" of docs/semantics.md §10: FTSC on both groups, Case II disturbance
[2, 4 sin 5t, 3 sin 4t] on x, y, z from t = 3 s, disturbance observers on both
groups with kd = 50, saturation off and no model mismatch (so the applied
(U_F, tau) are the commanded ones; the rotor speeds only come out of (7) for the
record).  Classic RK4, controller evaluated at every stage in docs/semantics.md §9 order,
recorded signals evaluated afresh at (t_k, x_k) (docs/semantics.md §12).

The arithmetic follows tests/reference_impl.py operation by operation, so the two
agree to round-off.

Public API
----------
warmup()                                           compile everything
run_case2_do(dt=1e-3, duration=10.0) -> dict       every step recorded
run_batch_mass(masses, dt=1e-3, duration=10.0)     (n, 6): final position error
                                                   (x, y, z) and IAE of x, y, z,
                                                   with plant *and* controller
                                                   mass = masses[i]; runs in prange
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

__all__ = ["case2_do_params", "run_batch_mass", "run_case2_do", "warmup"]

# ---- parameter vector layout --------------------------------------------------
_M, _G = 0, 1
_A1, _B1 = 2, 5  # a1..a3 at 2..4, b1..b3 at 5..7
_KF, _KM, _L = 8, 9, 10
_PD, _PSID = 11, 14  # P_d at 11..13, psi_d at 14
_GP, _GA = 15, 21  # (alpha, beta, gamma, r/p, tau, kn) position / attitude
_WC, _ZC = 27, 28
_KDP, _KDA = 29, 30
_NPRM = 31

# ---- recorded signal layout (one row per step) ----------------------------------
# 0..11 plant state (P, eta, P', eta'), then the signals below
_R_PREF, _R_EREF, _R_UP, _R_UF, _R_TAU = 12, 15, 18, 21, 22
_R_W, _R_D, _R_DH, _R_S = 25, 29, 35, 41
_NREC = 47
_NSIG = _NREC - 12


def case2_do_params(m: float = 0.625):
    """(prm, dist) arrays for case2-do (docs/semantics.md §2, §5, §7, §8, §10); vehicle = plant."""
    Ix, Iy, Iz = 2.3e-3, 2.4e-3, 2.6e-3
    prm = np.zeros(_NPRM)
    prm[_M], prm[_G] = m, 9.81
    prm[_A1 : _A1 + 3] = ((Iy - Iz) / Ix, (Iz - Ix) / Iy, (Ix - Iy) / Iz)
    prm[_B1 : _B1 + 3] = (1.0 / Ix, 1.0 / Iy, 1.0 / Iz)
    prm[_KF], prm[_KM], prm[_L] = 2.103e-6, 2.091e-8, 0.1275
    prm[_PD : _PD + 3] = (2.0, 2.0, 2.0)
    prm[_PSID] = 0.5
    prm[_GP : _GP + 6] = (1.5, 0.1, 0.8, 5.0 / 7.0, 0.2, 1.0)
    prm[_GA : _GA + 6] = (2.0, 0.1, 0.8, 5.0 / 7.0, 0.5, 1.0)
    prm[_WC], prm[_ZC] = 50.0, 1.0
    prm[_KDP], prm[_KDA] = 50.0, 50.0
    # disturbance terms: channel, is_sine, amplitude, frequency, phase, t_on
    dist = np.array([[0.0, 0.0, 2.0, 0.0, 0.0, 3.0], [1.0, 1.0, 4.0, 5.0, 0.0, 3.0], [2.0, 1.0, 3.0, 4.0, 0.0, 3.0]])
    return prm, dist


@njit(cache=False, fastmath=False)
def _sig(x, a):
    if x == 0.0:
        return 0.0
    return math.copysign(abs(x) ** a, x)


@njit(cache=False, fastmath=False)
def _decouple_cmd(Ux, Uy, Uz, psi_d, m, g, out):
    """(5): out = (U_F, phi_cmd, theta_cmd)."""
    sp, cp = math.sin(psi_d), math.cos(psi_d)
    UF = m * math.sqrt(Ux * Ux + Uy * Uy + (Uz + g) * (Uz + g))
    if UF == 0.0:
        phi_c = 0.0
    else:
        v = (m / UF) * (Ux * sp - Uy * cp)
        if v > 1.0:
            v = 1.0
        elif v < -1.0:
            v = -1.0
        phi_c = math.asin(v)
    out[0] = UF
    out[1] = phi_c
    out[2] = math.atan2(Ux * cp + Uy * sp, Uz + g)


@njit(cache=False, fastmath=False)
def _rhs(t, x, prm, dist, dx, rec, want):
    """Closed-loop derivative of the 22-state at (t, x); docs/semantics.md §9 order.
    If want, fills rec[0:_NSIG] with the recorded signals."""
    m, g = prm[_M], prm[_G]
    kdp, kda = prm[_KDP], prm[_KDA]
    # 1. references (constant set-point)
    psi_r = prm[_PSID]
    # 2. position DO estimate (12)
    Dp0 = x[16] + kdp * x[6]
    Dp1 = x[17] + kdp * x[7]
    Dp2 = x[18] + kdp * x[8]
    # 3. position FTSC (21), (25): f = 0, B = I
    al, be, ga, rp, ta, kn = (prm[_GP], prm[_GP + 1], prm[_GP + 2], prm[_GP + 3], prm[_GP + 4], prm[_GP + 5])
    e0 = x[0] - prm[_PD]
    e1 = x[1] - prm[_PD + 1]
    e2 = x[2] - prm[_PD + 2]
    ed0 = x[6] - 0.0
    ed1 = x[7] - 0.0
    ed2 = x[8] - 0.0
    s0 = ed0 + al * e0 + be * _sig(e0, ga)
    s1 = ed1 + al * e1 + be * _sig(e1, ga)
    s2 = ed2 + al * e2 + be * _sig(e2, ga)
    Ux = (0.0 - 0.0 - Dp0) / 1.0 - (_sig(s0 / ta, rp) + kn * s0) / 1.0
    Uy = (0.0 - 0.0 - Dp1) / 1.0 - (_sig(s1 / ta, rp) + kn * s1) / 1.0
    Uz = (0.0 - 0.0 - Dp2) / 1.0 - (_sig(s2 / ta, rp) + kn * s2) / 1.0
    # 4. decoupling (5)
    UF = m * math.sqrt(Ux * Ux + Uy * Uy + (Uz + g) * (Uz + g))
    sps, cps_ = math.sin(psi_r), math.cos(psi_r)
    if UF == 0.0:
        phi_c = 0.0
    else:
        v = (m / UF) * (Ux * sps - Uy * cps_)
        if v > 1.0:
            v = 1.0
        elif v < -1.0:
            v = -1.0
        phi_c = math.asin(v)
    th_c = math.atan2(Ux * cps_ + Uy * sps, Uz + g)
    # 5. command filter (§7)
    wc, zc = prm[_WC], prm[_ZC]
    xidd0 = wc * wc * (phi_c - x[12]) - 2.0 * zc * wc * x[14]
    xidd1 = wc * wc * (th_c - x[13]) - 2.0 * zc * wc * x[15]
    # 6. attitude DO estimate (12)
    Da0 = x[19] + kda * x[9]
    Da1 = x[20] + kda * x[10]
    Da2 = x[21] + kda * x[11]
    # 7. attitude FTSC: f from current rates, B = diag(b)
    a1, a2, a3 = prm[_A1], prm[_A1 + 1], prm[_A1 + 2]
    b1, b2, b3 = prm[_B1], prm[_B1 + 1], prm[_B1 + 2]
    p, q, r = x[9], x[10], x[11]
    f0 = a1 * q * r
    f1 = a2 * p * r
    f2 = a3 * p * q
    al, be, ga, rp, ta, kn = (prm[_GA], prm[_GA + 1], prm[_GA + 2], prm[_GA + 3], prm[_GA + 4], prm[_GA + 5])
    ea0 = x[3] - x[12]
    ea1 = x[4] - x[13]
    ea2 = x[5] - psi_r
    ead0 = p - x[14]
    ead1 = q - x[15]
    ead2 = r - 0.0
    sa0 = ead0 + al * ea0 + be * _sig(ea0, ga)
    sa1 = ead1 + al * ea1 + be * _sig(ea1, ga)
    sa2 = ead2 + al * ea2 + be * _sig(ea2, ga)
    tx = (xidd0 - f0 - Da0) / b1 - (_sig(sa0 / ta, rp) + kn * sa0) / b1
    ty = (xidd1 - f1 - Da1) / b2 - (_sig(sa1 / ta, rp) + kn * sa1) / b2
    tz = (0.0 - f2 - Da2) / b3 - (_sig(sa2 / ta, rp) + kn * sa2) / b3
    # 8. actuators: saturation off, no mismatch -> applied = commanded
    # 9. plant (4) with d(t)
    d0 = 0.0
    d1 = 0.0
    d2 = 0.0
    d3 = 0.0
    d4 = 0.0
    d5 = 0.0
    for j in range(dist.shape[0]):
        if t >= dist[j, 5]:
            if dist[j, 1] != 0.0:
                val = dist[j, 2] * math.sin(dist[j, 3] * t + dist[j, 4])
            else:
                val = dist[j, 2]
            ch = int(dist[j, 0])
            if ch == 0:
                d0 += val
            elif ch == 1:
                d1 += val
            elif ch == 2:
                d2 += val
            elif ch == 3:
                d3 += val
            elif ch == 4:
                d4 += val
            else:
                d5 += val
    cph, sph = math.cos(x[3]), math.sin(x[3])
    cth, sth = math.cos(x[4]), math.sin(x[4])
    cps, sps2 = math.cos(x[5]), math.sin(x[5])
    k = UF / m
    up0 = k * (cph * sth * cps + sph * sps2)
    up1 = k * (cph * sth * sps2 - sph * cps)
    up2 = k * (cph * cth) - g
    dx[0] = x[6]
    dx[1] = x[7]
    dx[2] = x[8]
    dx[3] = x[9]
    dx[4] = x[10]
    dx[5] = x[11]
    dx[6] = up0 + d0
    dx[7] = up1 + d1
    dx[8] = up2 + d2
    dx[9] = f0 + b1 * tx + d3
    dx[10] = f1 + b2 * ty + d4
    dx[11] = f2 + b3 * tz + d5
    dx[12] = x[14]
    dx[13] = x[15]
    dx[14] = xidd0
    dx[15] = xidd1
    # 10. DO derivatives (11); U_p_act = up (vehicle = plant here)
    dx[16] = -kdp * (0.0 + up0 + x[16] + kdp * x[6])
    dx[17] = -kdp * (0.0 + up1 + x[17] + kdp * x[7])
    dx[18] = -kdp * (0.0 + up2 + x[18] + kdp * x[8])
    dx[19] = -kda * (f0 + b1 * tx + x[19] + kda * x[9])
    dx[20] = -kda * (f1 + b2 * ty + x[20] + kda * x[10])
    dx[21] = -kda * (f2 + b3 * tz + x[21] + kda * x[11])

    if want:
        o = -12
        rec[o + _R_PREF] = prm[_PD]
        rec[o + _R_PREF + 1] = prm[_PD + 1]
        rec[o + _R_PREF + 2] = prm[_PD + 2]
        rec[o + _R_EREF] = x[12]
        rec[o + _R_EREF + 1] = x[13]
        rec[o + _R_EREF + 2] = psi_r
        rec[o + _R_UP] = Ux
        rec[o + _R_UP + 1] = Uy
        rec[o + _R_UP + 2] = Uz
        rec[o + _R_UF] = UF
        rec[o + _R_TAU] = tx
        rec[o + _R_TAU + 1] = ty
        rec[o + _R_TAU + 2] = tz
        # speed inverter (7), for the record only
        kF, kM, L = prm[_KF], prm[_KM], prm[_L]
        c = 1.0 / (4.0 * kF * kM * L)
        kML = kM * L
        kFL = kF * L
        w1 = c * (kML * UF - 2.0 * kM * ty + kFL * tz)
        w2 = c * (kML * UF + 2.0 * kM * tx - kFL * tz)
        w3 = c * (kML * UF + 2.0 * kM * ty + kFL * tz)
        w4 = c * (kML * UF - 2.0 * kM * tx - kFL * tz)
        rec[o + _R_W] = math.sqrt(w1) if w1 > 0.0 else 0.0
        rec[o + _R_W + 1] = math.sqrt(w2) if w2 > 0.0 else 0.0
        rec[o + _R_W + 2] = math.sqrt(w3) if w3 > 0.0 else 0.0
        rec[o + _R_W + 3] = math.sqrt(w4) if w4 > 0.0 else 0.0
        rec[o + _R_D] = d0
        rec[o + _R_D + 1] = d1
        rec[o + _R_D + 2] = d2
        rec[o + _R_D + 3] = d3
        rec[o + _R_D + 4] = d4
        rec[o + _R_D + 5] = d5
        rec[o + _R_DH] = Dp0
        rec[o + _R_DH + 1] = Dp1
        rec[o + _R_DH + 2] = Dp2
        rec[o + _R_DH + 3] = Da0
        rec[o + _R_DH + 4] = Da1
        rec[o + _R_DH + 5] = Da2
        rec[o + _R_S] = s0
        rec[o + _R_S + 1] = s1
        rec[o + _R_S + 2] = s2
        rec[o + _R_S + 3] = sa0
        rec[o + _R_S + 4] = sa1
        rec[o + _R_S + 5] = sa2


@njit(cache=False, fastmath=False)
def _initial_state(prm, x):
    """Zero initial plant state; xi(0) = cmd(0) with D^_p(0) = 0; z^(0) = -kd x2(0) = 0."""
    for i in range(22):
        x[i] = 0.0
    al, be, ga, rp, ta, kn = (prm[_GP], prm[_GP + 1], prm[_GP + 2], prm[_GP + 3], prm[_GP + 4], prm[_GP + 5])
    U = np.empty(3)
    for i in range(3):
        e = x[i] - prm[_PD + i]
        ed = x[6 + i] - 0.0
        s = ed + al * e + be * _sig(e, ga)
        U[i] = (0.0 - 0.0 - 0.0) / 1.0 - (_sig(s / ta, rp) + kn * s) / 1.0
    cmd = np.empty(3)
    _decouple_cmd(U[0], U[1], U[2], prm[_PSID], prm[_M], prm[_G], cmd)
    x[12] = cmd[1]
    x[13] = cmd[2]


@njit(cache=False, fastmath=False)
def _rk4_step(t, x, dt, prm, dist, k1, k2, k3, k4, xs, dummy):
    h2 = 0.5 * dt
    _rhs(t, x, prm, dist, k1, dummy, False)
    for i in range(22):
        xs[i] = x[i] + h2 * k1[i]
    _rhs(t + h2, xs, prm, dist, k2, dummy, False)
    for i in range(22):
        xs[i] = x[i] + h2 * k2[i]
    _rhs(t + h2, xs, prm, dist, k3, dummy, False)
    for i in range(22):
        xs[i] = x[i] + dt * k3[i]
    _rhs(t + dt, xs, prm, dist, k4, dummy, False)
    h6 = dt / 6.0
    for i in range(22):
        x[i] = x[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=False, fastmath=False)
def _simulate_recorded(prm, dist, dt, n):
    """Every step recorded: returns (t (n+1,), rec (n+1, _NREC))."""
    x = np.empty(22)
    k1, k2, k3, k4, xs, dx = (np.empty(22), np.empty(22), np.empty(22), np.empty(22), np.empty(22), np.empty(22))
    dummy = np.empty(_NSIG)
    ts = np.empty(n + 1)
    rec = np.empty((n + 1, _NREC))
    _initial_state(prm, x)
    for k in range(n + 1):
        tk = k * dt
        if k > 0:
            _rk4_step((k - 1) * dt, x, dt, prm, dist, k1, k2, k3, k4, xs, dummy)
        ts[k] = tk
        for i in range(12):
            rec[k, i] = x[i]
        _rhs(tk, x, prm, dist, dx, rec[k, 12:], True)
    return ts, rec


@njit(cache=False, fastmath=False)
def _simulate_metrics(prm, dist, dt, n, out):
    """No recording: out[0:3] = final P - P_d, out[3:6] = IAE of x, y, z (trapezoid)."""
    x = np.empty(22)
    k1, k2, k3, k4, xs = (np.empty(22), np.empty(22), np.empty(22), np.empty(22), np.empty(22))
    dummy = np.empty(_NSIG)
    _initial_state(prm, x)
    iae0 = 0.0
    iae1 = 0.0
    iae2 = 0.0
    a0 = abs(x[0] - prm[_PD])
    a1 = abs(x[1] - prm[_PD + 1])
    a2 = abs(x[2] - prm[_PD + 2])
    for k in range(n):
        _rk4_step(k * dt, x, dt, prm, dist, k1, k2, k3, k4, xs, dummy)
        h = (k + 1) * dt - k * dt
        b0 = abs(x[0] - prm[_PD])
        b1 = abs(x[1] - prm[_PD + 1])
        b2 = abs(x[2] - prm[_PD + 2])
        iae0 += 0.5 * (a0 + b0) * h
        iae1 += 0.5 * (a1 + b1) * h
        iae2 += 0.5 * (a2 + b2) * h
        a0, a1, a2 = b0, b1, b2
    out[0] = x[0] - prm[_PD]
    out[1] = x[1] - prm[_PD + 1]
    out[2] = x[2] - prm[_PD + 2]
    out[3] = iae0
    out[4] = iae1
    out[5] = iae2


@njit(cache=False, fastmath=False, parallel=True)
def _batch(base_prm, dist, masses, dt, n):
    nr = masses.shape[0]
    res = np.empty((nr, 6))
    for i in prange(nr):
        prm = base_prm.copy()
        prm[_M] = masses[i]  # plant and controller mass (vehicle = plant)
        out = np.empty(6)
        _simulate_metrics(prm, dist, dt, n, out)
        for j in range(6):
            res[i, j] = out[j]
    return res


def run_case2_do(dt: float = 1e-3, duration: float = 10.0) -> dict:
    """case2-do with every step recorded; keys as tests/reference_impl.simulate_reference."""
    prm, dist = case2_do_params()
    n = round(duration / dt)
    t, rec = _simulate_recorded(prm, dist, float(dt), n)
    return {
        "t": t,
        "position": rec[:, 0:3],
        "attitude": rec[:, 3:6],
        "velocity": rec[:, 6:9],
        "attitude_rate": rec[:, 9:12],
        "position_ref": rec[:, _R_PREF : _R_PREF + 3],
        "attitude_ref": rec[:, _R_EREF : _R_EREF + 3],
        "virtual_control": rec[:, _R_UP : _R_UP + 3],
        "thrust": rec[:, _R_UF],
        "torque": rec[:, _R_TAU : _R_TAU + 3],
        "rotor_speed": rec[:, _R_W : _R_W + 4],
        "disturbance": rec[:, _R_D : _R_D + 6],
        "disturbance_estimate": rec[:, _R_DH : _R_DH + 6],
        "sliding": rec[:, _R_S : _R_S + 6],
    }


def run_batch_mass(masses: np.ndarray, dt: float = 1e-3, duration: float = 10.0) -> np.ndarray:
    """Monte Carlo over mass: (len(masses), 6) = [final e_x, e_y, e_z, IAE_x, IAE_y, IAE_z]."""
    prm, dist = case2_do_params()
    masses = np.ascontiguousarray(masses, dtype=np.float64)
    n = round(duration / dt)
    return _batch(prm, dist, masses, float(dt), n)


def warmup() -> None:
    """Compile every jitted function (short runs)."""
    run_case2_do(dt=1e-3, duration=0.01)
    run_batch_mass(np.array([0.6, 0.65]), dt=1e-3, duration=0.01)


if __name__ == "__main__":  # timing report
    import statistics
    import time

    t0 = time.perf_counter()
    warmup()
    print(f"compile: {time.perf_counter() - t0:.2f} s  (numba {numba.__version__}, {numba.get_num_threads()} threads)")
    times = []
    for _ in range(20):
        t0 = time.perf_counter()
        run_case2_do()
        times.append(time.perf_counter() - t0)
    print(f"run_case2_do (10 s, dt=1e-3): median {statistics.median(times) * 1e3:.2f} ms")
    rng = np.random.default_rng(12345)
    masses = 0.625 * rng.uniform(0.8, 1.2, 1000)
    t0 = time.perf_counter()
    res = run_batch_mass(masses)
    el = time.perf_counter() - t0
    print(f"run_batch_mass (1000 runs): {el:.2f} s = {1000 / el:.0f} runs/s")
    print("final |e| max:", np.abs(res[:, :3]).max(axis=0), " IAE mean:", res[:, 3:].mean(axis=0))
