"""Independent, slow reference implementation of the ftsc closed loop (test oracle).

Written from ``docs/semantics.md`` (the contract) and ``docs/scenario.md`` (the
scenario schema) only -- deliberately without looking at the production code.
Every function cites the section of docs/semantics.md (§N) or paper equation ((N)) it implements.

Public API
----------
simulate_reference(sc) -> dict[str, np.ndarray]
reference_metrics(sc)  -> dict[str, np.ndarray]
_paper_case(name)      -> fully resolved scenario dict for "case1", "case1-tsmc",
                          "case2", "case2-do"

``sc`` is a *fully resolved* scenario dict (every key of docs/scenario.md present).

Implementation notes
--------------------
* Plain Python floats / tuples inside the integration loop (``math`` module), NumPy
  only to pack the results: a 10 s run at dt = 1e-3 takes a couple of seconds.
* Two parameter sets: ``vehicle`` (the controller's model: decoupling (5), speed
  inverter (7), FTSC/TSMC, observers) and ``plant`` (= vehicle overridden by the
  optional plant.m/L/kF/kM/Ix/Iy/Iz: plant dynamics (4) and the forward rotor map (6)).
  g is vehicle.g for both.
* Augmented state layout (22 floats, docs/semantics.md §9):
      0..2   P = [x, y, z]          3..5   eta = [phi, theta, psi]
      6..8   P_dot                  9..11  eta_dot
      12,13  xi  (phi, theta)       14,15  xi_dot (phi, theta)      -- filter §7
      16..18 z_hat position DO      19..21 z_hat attitude DO        -- §8
"""

from __future__ import annotations

import copy
import math

import numpy as np

__all__ = ["_paper_case", "reference_metrics", "simulate_reference"]

_CHANNELS = {"x": 0, "y": 1, "z": 2, "phi": 3, "theta": 4, "psi": 5}


# ----------------------------------------------------------------------------
# §1 notation
# ----------------------------------------------------------------------------
def sig(x: float, a: float) -> float:
    """sig(x, a) = sign(x) |x|^a, sig(0, a) = 0 (docs/semantics.md §1). NaN propagates."""
    if x == 0.0:
        return 0.0
    return math.copysign(abs(x) ** a, x)


def _sign(x: float) -> float:
    """sign(x) with sign(0) = 0 (TSMC switching term, docs/semantics.md §11)."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return x  # 0.0 (or NaN)


# ----------------------------------------------------------------------------
# Scenario -> flat parameter object (built once per run)
# ----------------------------------------------------------------------------
class _Model:
    """Resolved scenario as plain float attributes (fast attribute access)."""

    def __init__(self, sc: dict):
        veh = sc["vehicle"]
        plant = sc["plant"]
        if plant.get("model", "paper") != "paper":
            raise ValueError(f"unsupported plant model {plant.get('model')!r}")

        # --- §2 vehicle: the controller's model --------------------------------
        self.m = float(veh["m"])
        self.L = float(veh["L"])
        self.kF = float(veh["kF"])
        self.kM = float(veh["kM"])
        Ix, Iy, Iz = float(veh["Ix"]), float(veh["Iy"]), float(veh["Iz"])
        self.g = float(veh["g"])
        self.a = ((Iy - Iz) / Ix, (Iz - Ix) / Iy, (Ix - Iy) / Iz)
        self.b = (1.0 / Ix, 1.0 / Iy, 1.0 / Iz)

        # --- plant: vehicle overridden by any plant.<key> (model mismatch) ------
        def pv(key):
            return float(plant[key]) if key in plant else float(veh[key])

        self.pm = pv("m")
        self.pL = pv("L")
        self.pkF = pv("kF")
        self.pkM = pv("kM")
        pIx, pIy, pIz = pv("Ix"), pv("Iy"), pv("Iz")
        self.pa = ((pIy - pIz) / pIx, (pIz - pIx) / pIy, (pIx - pIy) / pIz)
        self.pb = (1.0 / pIx, 1.0 / pIy, 1.0 / pIz)

        # --- §4 actuators --------------------------------------------------------
        act = sc["actuators"]
        self.saturation = bool(act["saturation"])
        self.w2_min = float(act["omega_min"]) ** 2
        self.w2_max = float(act["omega_max"]) ** 2
        # Only when the rotor map differs (or rotors saturate) do the applied
        # (U_F, tau) differ from the commanded ones.  With identical kF, kM, L and
        # no saturation (6)∘(7) is the identity, so we pass the command through
        # unchanged (exactly, not up to round-off): docs/semantics.md §4 "applied = commanded".
        self.rotor_mismatch = (self.pkF, self.pkM, self.pL) != (self.kF, self.kM, self.L)

        # --- reference (constant set-point) --------------------------------------
        ref = sc["reference"]
        if ref.get("kind", "constant") != "constant":
            raise ValueError(f"unsupported reference kind {ref.get('kind')!r}")
        self.Pd = tuple(float(v) for v in ref["position"])
        self.psi_d = float(ref["yaw"])

        # --- controller ------------------------------------------------------------
        ctl = sc["controller"]
        self.kind = ctl["kind"]
        if self.kind == "ftsc":
            self.gp = self._ftsc_gains(ctl["position"])
            self.ga = self._ftsc_gains(ctl["attitude"])
        elif self.kind == "tsmc":
            self.gp = self._tsmc_gains(ctl["position"])
            self.ga = self._tsmc_gains(ctl["attitude"])
        else:
            raise ValueError(f"unknown controller kind {self.kind!r}")
        self.wc = float(ctl["filter"]["omega"])
        self.zc = float(ctl["filter"]["zeta"])

        # --- §8 observers -------------------------------------------------------
        obs = sc["observer"]
        self.do_p = bool(obs["position"]["enabled"])
        self.kd_p = float(obs["position"]["kd"])
        self.do_a = bool(obs["attitude"]["enabled"])
        self.kd_a = float(obs["attitude"]["kd"])

        # --- disturbance terms (§3, §9) ----------------------------------------
        self.dist = []
        for term in sc.get("disturbance", []) or []:
            kind = term["kind"]
            if kind not in ("constant", "sine"):
                raise ValueError(f"unknown disturbance kind {kind!r}")
            self.dist.append(
                (
                    _CHANNELS[term["channel"]],
                    kind == "sine",
                    float(term["amplitude"]),
                    float(term.get("frequency", 0.0)),
                    float(term.get("phase", 0.0)),
                    float(term.get("t_on", 0.0)),
                )
            )

        # --- integration (§9) ------------------------------------------------------
        sim = sc["simulation"]
        self.dt = float(sim["dt"])
        self.n = round(float(sim["duration"]) / self.dt)
        self.record_every = int(sim["record_every"])

        ini = sc["initial"]
        self.x0_plant = tuple(
            float(v)
            for v in (
                list(ini["position"]) + list(ini["attitude"]) + list(ini["velocity"]) + list(ini["attitude_rate"])
            )
        )

    @staticmethod
    def _ftsc_gains(gd):
        # (alpha, beta, gamma, r/p, tau, kn); p and r may be ints or floats
        return (
            float(gd["alpha"]),
            float(gd["beta"]),
            float(gd["gamma"]),
            float(gd["r"]) / float(gd["p"]),
            float(gd["tau"]),
            float(gd["kn"]),
        )

    @staticmethod
    def _tsmc_gains(gd):
        # (alpha, beta, q/p, k1, k2, e_min)
        return (
            float(gd["alpha"]),
            float(gd["beta"]),
            float(gd["q_over_p"]),
            float(gd["k1"]),
            float(gd["k2"]),
            float(gd["e_min"]),
        )


# ----------------------------------------------------------------------------
# References (§7 last line, §10): constant set-point, derivatives zero
# ----------------------------------------------------------------------------
def references(t: float, M: _Model):
    """P_d, P_d', P_d'', psi_d, psi_d', psi_d'' at time t (constant reference)."""
    z3 = (0.0, 0.0, 0.0)
    return M.Pd, z3, z3, M.psi_d, 0.0, 0.0


# ----------------------------------------------------------------------------
# §3 / §9 disturbance d(t)
# ----------------------------------------------------------------------------
def disturbance(t: float, M: _Model):
    """d(t): sum of the terms per channel; a term is 0 for t < t_on (stage time)."""
    d = [0.0] * 6
    for ch, is_sine, A, w, ph, t_on in M.dist:
        if t >= t_on:
            d[ch] += A * math.sin(w * t + ph) if is_sine else A
    return d


# ----------------------------------------------------------------------------
# §5 FTSC, (21) and (25), per channel group
# ----------------------------------------------------------------------------
def ftsc_group(e, ed, xdd, f, b, Dh, gains):
    """s = e' + a e + b sig(e, gamma)                              (21)
    U = B^-1 (x_d'' - f - D^) - B^-1 [sig(s/tau, r/p) + kn s]   (25)
    B = diag(b).  Returns (U, s) as 3-tuples."""
    alpha, beta, gamma, rp, tau, kn = gains
    U = [0.0, 0.0, 0.0]
    S = [0.0, 0.0, 0.0]
    for i in range(3):
        s = ed[i] + alpha * e[i] + beta * sig(e[i], gamma)
        U[i] = (xdd[i] - f[i] - Dh[i]) / b[i] - (sig(s / tau, rp) + kn * s) / b[i]
        S[i] = s
    return U, S


# ----------------------------------------------------------------------------
# §11 TSMC baseline, per channel group
# ----------------------------------------------------------------------------
def tsmc_group(e, ed, xdd, f, b, Dh, gains):
    """s = e' + a e + b sig(e, q/p)
    U = -B^-1 [f + D^ + e'(a + b (q/p) max(|e|, e_min)^(q/p-1)) - x_d'' + k1 s + k2 sign(s)]"""
    alpha, beta, qp, k1, k2, emin = gains
    U = [0.0, 0.0, 0.0]
    S = [0.0, 0.0, 0.0]
    for i in range(3):
        s = ed[i] + alpha * e[i] + beta * sig(e[i], qp)
        gain = alpha + beta * qp * max(abs(e[i]), emin) ** (qp - 1.0)
        U[i] = -(f[i] + Dh[i] + ed[i] * gain - xdd[i] + k1 * s + k2 * _sign(s)) / b[i]
        S[i] = s
    return U, S


# ----------------------------------------------------------------------------
# §6 position-attitude decoupling (5), with the vehicle's m
# ----------------------------------------------------------------------------
def decouple(Up, psi_d: float, m: float, g: float):
    """U_F = m sqrt(Ux^2 + Uy^2 + (Uz+g)^2);
    phi_cmd = asin(clamp((m/U_F)(Ux s psi_d - Uy c psi_d), -1, 1)) (0 if U_F = 0);
    theta_cmd = atan2(Ux c psi_d + Uy s psi_d, Uz + g)."""
    Ux, Uy, Uz = Up
    sp, cp = math.sin(psi_d), math.cos(psi_d)
    UF = m * math.sqrt(Ux * Ux + Uy * Uy + (Uz + g) * (Uz + g))
    if UF == 0.0:
        phi_c = 0.0
    else:
        v = (m / UF) * (Ux * sp - Uy * cp)
        if v > 1.0:  # clamp written out so that NaN propagates
            v = 1.0
        elif v < -1.0:
            v = -1.0
        phi_c = math.asin(v)
    th_c = math.atan2(Ux * cp + Uy * sp, Uz + g)
    return UF, phi_c, th_c


# ----------------------------------------------------------------------------
# §7 attitude command filter (critically damped 2nd order)
# ----------------------------------------------------------------------------
def filter_accel(cmd: float, xi: float, xid: float, wc: float, zc: float) -> float:
    """xi'' = wc^2 (cmd - xi) - 2 zeta wc xi'."""
    return wc * wc * (cmd - xi) - 2.0 * zc * wc * xid


# ----------------------------------------------------------------------------
# §4 actuators: speed inverter (7), saturation, forward map (6)
# ----------------------------------------------------------------------------
def speed_inverter(UF, tau, kF, kM, L):
    """(7): omega_i^2 from (U_F, tau), with the vehicle's kF, kM, L."""
    tx, ty, tz = tau
    c = 1.0 / (4.0 * kF * kM * L)
    kML = kM * L
    kFL = kF * L
    return (
        c * (kML * UF - 2.0 * kM * ty + kFL * tz),
        c * (kML * UF + 2.0 * kM * tx - kFL * tz),
        c * (kML * UF + 2.0 * kM * ty + kFL * tz),
        c * (kML * UF - 2.0 * kM * tx - kFL * tz),
    )


def rotor_forward(w2, kF, kM, L):
    """(6): (U_F, tau) from omega_i^2, with the plant's kF, kM, L."""
    w1, w2_, w3, w4 = w2
    UF = kF * (w1 + w2_ + w3 + w4)
    return UF, (kF * L * (w2_ - w4), kF * L * (w3 - w1), kM * (w1 - w2_ + w3 - w4))


def actuators(UF, tau, M: _Model):
    """§4.  Returns (U_F applied, tau applied, applied omega^2 (4))."""
    w2 = speed_inverter(UF, tau, M.kF, M.kM, M.L)
    if M.saturation:
        lo, hi = M.w2_min, M.w2_max
        w2 = tuple(lo if w < lo else (hi if w > hi else w) for w in w2)
    if M.saturation or M.rotor_mismatch:
        UF_a, tau_a = rotor_forward(w2, M.pkF, M.pkM, M.pL)
    else:
        UF_a, tau_a = UF, tuple(tau)  # saturation off, same rotor map: applied = commanded
    return UF_a, tau_a, w2


# ----------------------------------------------------------------------------
# §3 plant "paper", model (4)
# ----------------------------------------------------------------------------
def thrust_accel(UF, eta, m, g):
    """U_p_act: the first three right-hand sides of (4) without d."""
    ph, th, ps = eta
    cph, sph = math.cos(ph), math.sin(ph)
    cth, sth = math.cos(th), math.sin(th)
    cps, sps = math.cos(ps), math.sin(ps)
    k = UF / m
    return (k * (cph * sth * cps + sph * sps), k * (cph * sth * sps - sph * cps), k * (cph * cth) - g)


def drift(etad, a):
    """f = [a1 th' psi', a2 phi' psi', a3 phi' th']."""
    p, q, r = etad
    return (a[0] * q * r, a[1] * p * r, a[2] * p * q)


def plant_accel(UF_a, tau_a, eta, etad, d, M: _Model):
    """(4) with the plant's m, a, b and the applied (U_F, tau)."""
    up = thrust_accel(UF_a, eta, M.pm, M.g)
    fa = drift(etad, M.pa)
    pb = M.pb
    return (
        up[0] + d[0],
        up[1] + d[1],
        up[2] + d[2],
        fa[0] + pb[0] * tau_a[0] + d[3],
        fa[1] + pb[1] * tau_a[1] + d[4],
        fa[2] + pb[2] * tau_a[2] + d[5],
    )


# ----------------------------------------------------------------------------
# §8 disturbance observer (9)-(12)
# ----------------------------------------------------------------------------
def do_estimate(zh, x2, kd, enabled):
    """(12) D^ = z^ + kd x2; a disabled DO has D^ = 0."""
    if not enabled:
        return (0.0, 0.0, 0.0)
    return (zh[0] + kd * x2[0], zh[1] + kd * x2[1], zh[2] + kd * x2[2])


def do_deriv(f, BU, zh, x2, kd, enabled):
    """(11) z^' = -kd (f + B U_applied + z^ + kd x2); frozen when disabled."""
    if not enabled:
        return (0.0, 0.0, 0.0)
    return tuple(-kd * (f[i] + BU[i] + zh[i] + kd * x2[i]) for i in range(3))


# ----------------------------------------------------------------------------
# One evaluation of the closed loop at (t, state), in docs/semantics.md §9 order
# ----------------------------------------------------------------------------
def closed_loop(t: float, x, M: _Model, record: bool = False):
    """Derivative of the 22-state (tuple).  With record=True also returns the
    recorded controller signals (docs/semantics.md §12) as a dict of tuples."""
    P, eta, Pd_, etad_ = x[0:3], x[3:6], x[6:9], x[9:12]
    xi, xid = x[12:14], x[14:16]
    zp, za = x[16:19], x[19:22]
    group = ftsc_group if M.kind == "ftsc" else tsmc_group

    # 1. references
    Pr, Pr_d, Pr_dd, psi_r, psi_r_d, psi_r_dd = references(t, M)
    # 2. position DO estimate (12)
    Dp = do_estimate(zp, Pd_, M.kd_p, M.do_p)
    # 3. position controller: e = P - P_d, f = 0, B = I
    ep = (P[0] - Pr[0], P[1] - Pr[1], P[2] - Pr[2])
    epd = (Pd_[0] - Pr_d[0], Pd_[1] - Pr_d[1], Pd_[2] - Pr_d[2])
    Up, sp = group(ep, epd, Pr_dd, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), Dp, M.gp)
    # 4. decoupling (5) with the vehicle's m
    UF, phi_c, th_c = decouple(Up, psi_r, M.m, M.g)
    # 5. filter derivatives (§7)
    xidd = (filter_accel(phi_c, xi[0], xid[0], M.wc, M.zc), filter_accel(th_c, xi[1], xid[1], M.wc, M.zc))
    eta_r = (xi[0], xi[1], psi_r)
    eta_r_d = (xid[0], xid[1], psi_r_d)
    eta_r_dd = (xidd[0], xidd[1], psi_r_dd)
    # 6. attitude DO estimate (12)
    Da = do_estimate(za, etad_, M.kd_a, M.do_a)
    # 7. attitude controller: f from the current rates, B = diag(b) (vehicle)
    f_v = drift(etad_, M.a)
    ea = (eta[0] - eta_r[0], eta[1] - eta_r[1], eta[2] - eta_r[2])
    ead = (etad_[0] - eta_r_d[0], etad_[1] - eta_r_d[1], etad_[2] - eta_r_d[2])
    tau, sa = group(ea, ead, eta_r_dd, f_v, M.b, Da, M.ga)
    # 8. actuators (§4)
    UF_a, tau_a, w2 = actuators(UF, tau, M)
    # 9. plant derivatives with d(t) (§3)
    d = disturbance(t, M)
    acc = plant_accel(UF_a, tau_a, eta, etad_, d, M)
    # 10. DO derivatives (11).  "B U_applied" is built with the controller's
    # (vehicle) model, because the observer is part of the controller: the position
    # DO uses U_p_act from the *applied* U_F with the vehicle's m at the actual
    # attitude, the attitude DO uses b_vehicle ⊙ tau_applied and f from the
    # vehicle's a1..a3.  Without model mismatch these equal what the plant gets.
    dzp = do_deriv((0.0, 0.0, 0.0), thrust_accel(UF_a, eta, M.m, M.g), zp, Pd_, M.kd_p, M.do_p)
    bv = M.b
    dza = do_deriv(f_v, (bv[0] * tau_a[0], bv[1] * tau_a[1], bv[2] * tau_a[2]), za, etad_, M.kd_a, M.do_a)

    dx = tuple(Pd_) + tuple(etad_) + acc + tuple(xid) + xidd + dzp + dza
    if not record:
        return dx
    sig_ = {
        "position_ref": tuple(Pr),
        "attitude_ref": eta_r,
        "virtual_control": tuple(Up),
        "thrust": UF_a,
        "torque": tuple(tau_a),
        "rotor_speed": tuple(math.sqrt(w) if w > 0.0 else 0.0 for w in w2),
        "disturbance": tuple(d),
        "disturbance_estimate": tuple(Dp) + tuple(Da),
        "sliding": tuple(sp) + tuple(sa),
    }
    return dx, sig_


# ----------------------------------------------------------------------------
# Initial augmented state (§7, §8)
# ----------------------------------------------------------------------------
def initial_state(M: _Model):
    x = M.x0_plant
    Pd_, etad_ = x[6:9], x[9:12]
    # §8: z^(0) = -kd x2(0), so that D^(0) = 0 (set for disabled DOs too; unused)
    zp0 = tuple(-M.kd_p * v for v in Pd_)
    za0 = tuple(-M.kd_a * v for v in etad_)
    # §7: xi(0) = cmd(0) at the initial state; cmd(0) needs U_p(0), which uses
    # D^_p(0) = 0.  xi'(0) = 0.
    Pr, Pr_d, Pr_dd, psi_r, _, _ = references(0.0, M)
    group = ftsc_group if M.kind == "ftsc" else tsmc_group
    P = x[0:3]
    ep = (P[0] - Pr[0], P[1] - Pr[1], P[2] - Pr[2])
    epd = (Pd_[0] - Pr_d[0], Pd_[1] - Pr_d[1], Pd_[2] - Pr_d[2])
    Up, _ = group(ep, epd, Pr_dd, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (0.0, 0.0, 0.0), M.gp)
    _, phi_c, th_c = decouple(Up, psi_r, M.m, M.g)
    return (*x, phi_c, th_c, 0.0, 0.0, *zp0, *za0)


# ----------------------------------------------------------------------------
# §9 classic RK4
# ----------------------------------------------------------------------------
def rk4_step(t: float, x, dt: float, M: _Model):
    h2 = 0.5 * dt
    k1 = closed_loop(t, x, M)
    k2 = closed_loop(t + h2, tuple(xi + h2 * ki for xi, ki in zip(x, k1)), M)
    k3 = closed_loop(t + h2, tuple(xi + h2 * ki for xi, ki in zip(x, k2)), M)
    k4 = closed_loop(t + dt, tuple(xi + dt * ki for xi, ki in zip(x, k3)), M)
    h6 = dt / 6.0
    return tuple(xi + h6 * (a + 2.0 * b + 2.0 * c + d) for xi, a, b, c, d in zip(x, k1, k2, k3, k4))


_VEC_KEYS = (
    "position_ref",
    "attitude_ref",
    "virtual_control",
    "torque",
    "rotor_speed",
    "disturbance",
    "disturbance_estimate",
    "sliding",
)


def simulate_reference(sc: dict) -> dict:
    """Run the scenario; returns recorded signals (docs/semantics.md §12), time first."""
    M = _Model(sc)
    dt, n, R = M.dt, M.n, M.record_every
    x = initial_state(M)

    rec = {k: [] for k in ("t", "position", "velocity", "attitude", "attitude_rate", "thrust", *_VEC_KEYS)}
    _math_errors = (OverflowError, ValueError, ZeroDivisionError)

    def record(tk, xk):
        _, s = closed_loop(tk, xk, M, record=True)  # evaluated afresh (§12)
        rec["t"].append(tk)
        rec["position"].append(xk[0:3])
        rec["attitude"].append(xk[3:6])
        rec["velocity"].append(xk[6:9])
        rec["attitude_rate"].append(xk[9:12])
        for k, v in s.items():
            rec[k].append(v)

    diverged_at = None
    try:
        record(0.0, x)
    except _math_errors:
        diverged_at = 0.0
    k = 0
    while diverged_at is None and k < n:
        tk = k * dt  # multiplied, not accumulated
        try:
            x = rk4_step(tk, x, dt, M)
        except _math_errors:  # overflow inside a stage
            diverged_at = (k + 1) * dt
            break
        k += 1
        if not all(map(math.isfinite, x)):
            diverged_at = k * dt
            break
        if k % R == 0:
            try:
                record(k * dt, x)
            except _math_errors:
                diverged_at = k * dt
                break

    out = {}
    nrec = len(rec["t"])
    for key, vals in rec.items():
        if key in ("t", "thrust"):
            out[key] = np.asarray(vals, dtype=float).reshape(nrec)
        else:
            width = (
                4 if key == "rotor_speed" else (6 if key in ("disturbance", "disturbance_estimate", "sliding") else 3)
            )
            out[key] = np.asarray(vals, dtype=float).reshape(nrec, width)
    if diverged_at is not None:
        out["diverged_at"] = np.asarray(diverged_at, dtype=float)
    return out


# ----------------------------------------------------------------------------
# §12 metrics
# ----------------------------------------------------------------------------
def _trapezoid(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Trapezoid rule along axis 0."""
    if len(t) < 2:
        return np.zeros(y.shape[1:])
    dt = np.diff(t)
    return np.sum(0.5 * (y[1:] + y[:-1]) * dt.reshape((-1,) + (1,) * (y.ndim - 1)), axis=0)


def reference_metrics(sc: dict) -> dict:
    """docs/semantics.md §12 metrics.  Integrals, final error, overshoot and settling time on the
    grid of the requested record_every; chattering over every integration step."""
    R = int(sc["simulation"]["record_every"])
    sc1 = copy.deepcopy(sc)
    sc1["simulation"]["record_every"] = 1
    r = simulate_reference(sc1)

    t_all = r["t"]
    y_all = np.hstack([r["position"], r["attitude"]])
    ref_all = np.hstack([r["position_ref"], r["attitude_ref"]])
    u_all = np.hstack([r["virtual_control"], r["torque"]])

    kidx = np.rint(t_all / float(sc["simulation"]["dt"])).astype(np.int64)
    sub = (kidx % R) == 0
    t, y, ref, u = t_all[sub], y_all[sub], ref_all[sub], u_all[sub]
    e = y - ref
    ae = np.abs(e)

    out = {
        "IAE": _trapezoid(ae, t),
        "ISE": _trapezoid(e * e, t),
        "ITAE": _trapezoid(t[:, None] * ae, t),
        "final_error": e[-1].copy(),
        "effort": _trapezoid(u * u, t),
        "chattering": np.sum(np.abs(np.diff(u_all, axis=0)), axis=0),
    }

    # step references: x, y, z, psi when (reference - initial value) != 0
    Pd = [float(v) for v in sc["reference"]["position"]]
    P0 = [float(v) for v in sc["initial"]["position"]]
    steps = [
        Pd[0] - P0[0],
        Pd[1] - P0[1],
        Pd[2] - P0[2],
        None,
        None,
        float(sc["reference"]["yaw"]) - float(sc["initial"]["attitude"][2]),
    ]
    overshoot = np.full(6, np.nan)
    settling = np.full(6, np.nan)
    for c, step in enumerate(steps):
        if step is None or step == 0.0:
            continue
        overshoot[c] = max(0.0, float(np.max(math.copysign(1.0, step) * e[:, c])))
        outside = ae[:, c] > 0.02 * abs(step)
        if outside[-1]:
            settling[c] = np.nan
        elif not outside.any():
            settling[c] = 0.0
        else:
            settling[c] = t[np.nonzero(outside)[0][-1]]
    out["overshoot"] = overshoot
    out["settling_time"] = settling
    if "diverged_at" in r:
        out["diverged_at"] = r["diverged_at"]
    return out


# ----------------------------------------------------------------------------
# The paper's scenarios (docs/scenario.md defaults, docs/semantics.md §10)
# ----------------------------------------------------------------------------
def _default_scenario() -> dict:
    """docs/scenario.md defaults (= Case I), fully resolved."""
    return {
        "name": "case1",
        "description": "",
        "simulation": {"dt": 1e-3, "duration": 10.0, "record_every": 1},
        "vehicle": {
            "m": 0.625,
            "L": 0.1275,
            "kF": 2.103e-6,
            "kM": 2.091e-8,
            "Ix": 2.3e-3,
            "Iy": 2.4e-3,
            "Iz": 2.6e-3,
            "g": 9.81,
        },
        "plant": {"model": "paper"},
        "initial": {
            "position": [0.0, 0.0, 0.0],
            "velocity": [0.0, 0.0, 0.0],
            "attitude": [0.0, 0.0, 0.0],
            "attitude_rate": [0.0, 0.0, 0.0],
        },
        "reference": {"kind": "constant", "position": [2.0, 2.0, 2.0], "yaw": 0.5},
        "controller": {
            "kind": "ftsc",
            "position": {"alpha": 1.5, "beta": 0.1, "gamma": 0.8, "p": 7, "r": 5, "tau": 0.2, "kn": 1.0},
            "attitude": {"alpha": 2.0, "beta": 0.1, "gamma": 0.8, "p": 7, "r": 5, "tau": 0.5, "kn": 1.0},
            "filter": {"omega": 50.0, "zeta": 1.0},
        },
        "observer": {"position": {"enabled": False, "kd": 50.0}, "attitude": {"enabled": False, "kd": 50.0}},
        "actuators": {"saturation": False, "omega_min": 0.0, "omega_max": 2000.0},
        "disturbance": [],
    }


def _case2_disturbance() -> list:
    """[dx, dy, dz] = [2, 4 sin 5t, 3 sin 4t] for t >= 3 s (docs/semantics.md §10)."""

    def term(ch, kind, A, w):
        return {"channel": ch, "kind": kind, "amplitude": A, "frequency": w, "phase": 0.0, "t_on": 3.0}

    return [term("x", "constant", 2.0, 0.0), term("y", "sine", 4.0, 5.0), term("z", "sine", 3.0, 4.0)]


def _paper_case(name: str) -> dict:
    """Resolved scenario dict of a built-in case: case1, case1-tsmc, case2, case2-do."""
    sc = _default_scenario()
    sc["name"] = name
    if name == "case1":
        sc["description"] = "Case I, FTSC, no disturbance"
    elif name == "case1-tsmc":
        sc["description"] = "Case I, TSMC baseline"
        sc["controller"]["kind"] = "tsmc"
        sc["controller"]["position"] = {"alpha": 1.5, "beta": 0.1, "q_over_p": 0.8, "k1": 1.0, "k2": 0.5, "e_min": 1e-6}
        sc["controller"]["attitude"] = {"alpha": 2.0, "beta": 0.1, "q_over_p": 0.8, "k1": 1.0, "k2": 2.0, "e_min": 1e-6}
    elif name == "case2":
        sc["description"] = "Case II disturbance, FTSC without DO"
        sc["disturbance"] = _case2_disturbance()
    elif name == "case2-do":
        sc["description"] = "Case II disturbance, FTSC with both DOs (kd = 50)"
        sc["disturbance"] = _case2_disturbance()
        sc["observer"]["position"]["enabled"] = True
        sc["observer"]["attitude"]["enabled"] = True
    else:
        raise KeyError(f"unknown paper case {name!r}")
    return sc
