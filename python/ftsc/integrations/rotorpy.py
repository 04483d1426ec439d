"""ftsc in RotorPy's world (docs/rotorpy.md).

RotorPy (https://github.com/spencerfolk/rotorpy, ``pip install 'ftsc[rotorpy]'``)
simulates multirotors in Python with its own vehicles, trajectories, winds and
controllers. This module lets ftsc's controller fly there and maps the two
tools' vehicles and states onto each other:

- :class:`FTSCControl`: a RotorPy controller (``update(t, state, flat_output)``
  returning the command dict RotorPy reads) with :class:`ftsc.Controller` inside —
  FTSC (or TSMC / PID) with the disturbance observers, the command filter and the
  speed inverter of an ftsc scenario, for a RotorPy vehicle;
- :func:`to_ftsc` / :func:`from_ftsc`: RotorPy's vehicle parameter dict (e.g.
  ``rotorpy.vehicles.hummingbird_params.quad_params``) ↔ ftsc's ``[vehicle]``,
  ``[plant]`` and ``[actuators]`` tables; :func:`plus_layout` turns RotorPy's '×'
  vehicles into the '+' vehicles ftsc's rotor map (6) describes;
- :func:`state_to_ftsc` / :func:`state_from_ftsc`, :func:`reference`: states and
  flat outputs; :func:`result`: a RotorPy run as an :class:`ftsc.SimResult`.

Conventions (checked in tests/test_rotorpy.py against RotorPy's own dynamics):
both world frames have z up and gravity ``−9.81 e3``; RotorPy's quaternion
``q = [i, j, k, w]`` (scalar last) is the body-to-world rotation, which is
ftsc's ``R = Rz(ψ) Ry(θ) Rx(φ)`` (``scipy``'s ``Rotation.from_euler("ZYX", [ψ,
θ, φ])``); RotorPy's ``'w'`` is the body rates ``ω``, ftsc's state has the
Euler-angle rates ``η̇ = W(η) ω``; RotorPy's rotor ``i`` at ``rotor_pos`` with
``rotor_directions[i] = s`` makes thrust ``k_eta ω²`` along body +z and yaw torque
``s k_m ω²`` about body +z, so ftsc's rotors 1..4 on ``+x, +y, −x, −y`` are
RotorPy's rotors with ``rotor_directions = [+1, −1, +1, −1]``, ``k_eta = kF``,
``k_m = kM``.

RotorPy is not imported by this module: the maps and the controller work on
plain dicts and numpy arrays, so they can be used (and tested) without it.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from typing import Any

import numpy as np

from ftsc.controller import Command, Controller
from ftsc.errors import ConfigError
from ftsc.plant import Plant
from ftsc.result import SimResult
from ftsc.scenario import Scenario, ScenarioLike, as_scenario

__all__ = [
    "GRAVITY",
    "LAYOUT",
    "SPIN",
    "UNMAPPED",
    "FTSCControl",
    "FtscWind",
    "body_rates",
    "euler_from_quat",
    "euler_rates",
    "from_ftsc",
    "plus_layout",
    "quat_from_euler",
    "reference",
    "result",
    "rotor_order",
    "scenario",
    "state_from_ftsc",
    "state_to_ftsc",
    "to_ftsc",
]

#: RotorPy's gravity (hard-coded in its ``Multirotor`` and ``SE3Control``), m/s².
GRAVITY = 9.81

#: ftsc's rotors 1..4 (docs/loop.md, "Rotors"): unit arm directions in the body
#: frame, on +x, +y, −x, −y.
LAYOUT = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (-1.0, 0.0, 0.0), (0.0, -1.0, 0.0))

#: RotorPy's ``rotor_directions`` of ftsc's rotors 1..4: rotors 1 and 3 turn
#: clockwise seen from above, so their reaction on the airframe is ``+k_m ω²``
#: about +z (``τz = kM (ω1² − ω2² + ω3² − ω4²)`` of (6)).
SPIN = (1, -1, 1, -1)

#: RotorPy vehicle parameters without an ftsc counterpart: its aerodynamics
#: beyond an isotropic parasitic drag (rotor drag ``k_d``, induced inflow ``k_z``,
#: translational lift ``k_h``, blade flapping ``k_flap``), the motor noise, the
#: IMU position, the rotor radius and the gains of its low-level loops.
UNMAPPED = ("k_d", "k_z", "k_h", "k_flap", "motor_noise_std", "rI", "rotor_radius", "k_w", "k_v", "kp_att", "kd_att")

#: Geometric tolerance of the layout checks (relative to the arm length).
LAYOUT_TOLERANCE = 1e-6

_REQUIRED = ("mass", "Ixx", "Iyy", "Izz", "rotor_pos", "rotor_directions", "k_eta", "k_m")
_REQUIRED += ("rotor_speed_min", "rotor_speed_max", "tau_m")


# --- rotations and rates ------------------------------------------------------------
def euler_from_quat(q: Any) -> np.ndarray:
    """ZYX Euler angles ``[φ, θ, ψ]`` of a quaternion ``[i, j, k, w]`` (RotorPy's,
    scalar last; normalised first), with ``ψ`` in ``(−π, π]``: ``R(q) = Rz(ψ) Ry(θ)
    Rx(φ)``.

    Parameters
    ----------
    q : array_like
        ``(4,)`` quaternion ``[i, j, k, w]``, any norm but 0.

    Returns
    -------
    ndarray
        ``(3,)`` ``[φ, θ, ψ]`` (rad).

    Examples
    --------
    >>> euler_from_quat([0.0, 0.0, 0.0, 1.0])
    array([0., 0., 0.])
    """
    x, y, z, w = np.asarray(q, dtype=np.float64) / np.linalg.norm(q)
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    theta = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.array([phi, theta, psi])


def quat_from_euler(eta: Any) -> np.ndarray:
    """The quaternion ``[i, j, k, w]`` (``w ≥ 0``) of ZYX Euler angles ``[φ, θ, ψ]``.

    Parameters
    ----------
    eta : array_like
        ``(3,)`` ``[φ, θ, ψ]`` (rad).

    Returns
    -------
    ndarray
        ``(4,)`` unit quaternion, :func:`euler_from_quat`'s inverse.
    """
    phi, theta, psi = (0.5 * float(a) for a in eta)
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    q = np.array(
        [
            sf * ct * cp - cf * st * sp,
            cf * st * cp + sf * ct * sp,
            cf * ct * sp - sf * st * cp,
            cf * ct * cp + sf * st * sp,
        ]
    )
    return -q if q[3] < 0.0 else q


def euler_rates(eta: Any, omega: Any) -> np.ndarray:
    """``η̇ = W(η) ω``: ZYX Euler-angle rates from body rates (docs/rigid-body.md),
    computed as ftsc's rigid body does: ``ψ̇ = (q sφ + r cφ)/cθ``, ``θ̇ = q cφ − r sφ``,
    ``φ̇ = p + ψ̇ sθ``.

    Parameters
    ----------
    eta : array_like
        ``(3,)`` ZYX Euler angles ``[φ, θ, ψ]`` (rad), ``|θ| < π/2``.
    omega : array_like
        ``(3,)`` body rates ``[p, q, r]`` (rad/s).

    Returns
    -------
    ndarray
        ``(3,)`` ``[φ̇, θ̇, ψ̇]`` (rad/s).
    """
    sf, cf = math.sin(eta[0]), math.cos(eta[0])
    st, ct = math.sin(eta[1]), math.cos(eta[1])
    p, q, r = (float(v) for v in omega)
    dpsi = (q * sf + r * cf) / ct
    return np.array([p + dpsi * st, q * cf - r * sf, dpsi])


def body_rates(eta: Any, eta_dot: Any) -> np.ndarray:
    """``ω = W(η)⁻¹ η̇``: body rates from ZYX Euler-angle rates.

    Parameters
    ----------
    eta : array_like
        ``(3,)`` ZYX Euler angles ``[φ, θ, ψ]`` (rad).
    eta_dot : array_like
        ``(3,)`` ``[φ̇, θ̇, ψ̇]`` (rad/s).

    Returns
    -------
    ndarray
        ``(3,)`` ``[p, q, r]`` (rad/s), :func:`euler_rates`' inverse.
    """
    sf, cf = math.sin(eta[0]), math.cos(eta[0])
    st, ct = math.sin(eta[1]), math.cos(eta[1])
    dphi, dtheta, dpsi = (float(v) for v in eta_dot)
    return np.array([dphi - dpsi * st, dtheta * cf + dpsi * ct * sf, -dtheta * sf + dpsi * ct * cf])


def _nearest_turn(angle: float, near: float) -> float:
    """`angle` plus the whole turns that bring it within π of `near`."""
    return angle + 2.0 * math.pi * round((near - angle) / (2.0 * math.pi))


# --- vehicles -------------------------------------------------------------------------
def _number(params: Mapping[str, Any], key: str, default: float | None = None) -> float:
    if key not in params:
        if default is None:
            raise ConfigError(f"quad_params[{key!r}]: missing (RotorPy's Multirotor needs it)")
        return default
    v = params[key]
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(float(v)):
        raise ConfigError(f"quad_params[{key!r}] = {v!r}: must be a finite number")
    return float(v)


def _rotors(params: Mapping[str, Any]) -> tuple[list[str], np.ndarray, np.ndarray]:
    """RotorPy's rotors in its order: names, positions ``(4, 3)``, spin directions."""
    for key in _REQUIRED:
        if key not in params:
            raise ConfigError(f"quad_params[{key!r}]: missing (RotorPy's Multirotor needs it)")
    pos = params["rotor_pos"]
    if not isinstance(pos, Mapping):
        raise ConfigError(f"quad_params['rotor_pos'] = {pos!r}: must be a dict of rotor name → position (m)")
    count = params.get("num_rotors", len(pos))
    if count != 4 or len(pos) != 4:
        raise ConfigError(
            f"quad_params: {len(pos)} rotors (num_rotors = {count!r}): ftsc's vehicle is a quadrotor (4 rotors)"
        )
    names = list(pos)
    r = np.array([np.asarray(pos[k], dtype=np.float64).reshape(-1) for k in names])
    if r.shape != (4, 3) or not np.all(np.isfinite(r)):
        raise ConfigError("quad_params['rotor_pos']: each rotor position must be 3 finite numbers (m)")
    spin = np.asarray(params["rotor_directions"], dtype=np.float64).reshape(-1)
    if spin.shape != (4,) or not np.all(np.isin(spin, (-1.0, 1.0))):
        raise ConfigError(
            f"quad_params['rotor_directions'] = {params['rotor_directions']!r}: must be 4 numbers, each +1 or -1"
        )
    return names, r, spin


def _layout(params: Mapping[str, Any]) -> tuple[tuple[int, int, int, int], float]:
    """The RotorPy rotor index of each of ftsc's rotors 1..4, and the arm length;
    a ConfigError for a vehicle that is not ftsc's '+' quadrotor."""
    names, r, spin = _rotors(params)
    arms = np.linalg.norm(r, axis=1)
    arm = float(np.mean(arms))
    if not arm > 0.0:
        raise ConfigError("quad_params['rotor_pos']: the rotors are at the centre of mass")
    order = [-1, -1, -1, -1]
    for i, name in enumerate(names):
        if abs(r[i, 2]) > LAYOUT_TOLERANCE * arm:
            raise ConfigError(
                f"quad_params['rotor_pos'][{name!r}] = {r[i].tolist()}: off the body x–y plane; "
                "ftsc's rotors are in the plane of the centre of mass"
            )
        if abs(arms[i] - arm) > LAYOUT_TOLERANCE * arm:
            raise ConfigError(
                f"quad_params['rotor_pos']: arm lengths {np.round(arms, 6).tolist()} differ; "
                "ftsc's four arms have one length L"
            )
        cosines = np.array(LAYOUT) @ (r[i] / arms[i])
        j = int(np.argmax(cosines))
        if cosines[j] < 1.0 - LAYOUT_TOLERANCE or order[j] >= 0:
            angle = math.degrees(math.atan2(r[i, 1], r[i, 0]))
            raise ConfigError(
                f"quad_params['rotor_pos'][{name!r}] = {np.round(r[i], 6).tolist()} ({angle:.4g}° from +x): "
                "not a '+' layout; ftsc's vehicle has one rotor on each of +x, +y, −x, −y (docs/rotorpy.md). "
                "ftsc.integrations.rotorpy.plus_layout(quad_params) gives the same airframe with its arms "
                "turned onto the axes"
            )
        order[j] = i
    have = [int(spin[i]) for i in order]
    if have != list(SPIN):
        mirrored = have == [-s for s in SPIN]
        raise ConfigError(
            f"quad_params['rotor_directions'] = {spin.astype(int).tolist()}: the rotors on +x, +y, −x, −y have "
            f"directions {have}, ftsc's have {list(SPIN)} (rotors on ±x clockwise seen from above, yaw "
            "torque +k_m ω² about +z)" + ("; this vehicle's spins are mirrored" if mirrored else "")
        )
    return (order[0], order[1], order[2], order[3]), arm


def rotor_order(quad_params: Mapping[str, Any]) -> tuple[int, int, int, int]:
    """For ftsc's rotors 1..4 (on +x, +y, −x, −y), the index of the same rotor in
    RotorPy's order (``quad_params['rotor_pos']`` and ``'rotor_speeds'``):
    ``rotorpy_speeds[order[j]] = ftsc_speeds[j]``. Raises :class:`ftsc.ConfigError`
    for a vehicle that is not ftsc's '+' quadrotor.

    Parameters
    ----------
    quad_params : mapping
        A RotorPy vehicle's parameters (``quad_params`` of ``rotorpy.vehicles``).

    Returns
    -------
    tuple of 4 int
    """
    return _layout(quad_params)[0]


def to_ftsc(quad_params: Mapping[str, Any], *, aero: bool = False) -> dict[str, dict[str, Any]]:
    """ftsc's ``[vehicle]``, ``[plant]`` and ``[actuators]`` tables of a RotorPy vehicle.

    Parameters
    ----------
    quad_params : dict
        RotorPy's vehicle parameters (``rotorpy.vehicles.*_params.quad_params``
        shape): ``mass``, ``Ixx``, ``Iyy``, ``Izz`` (products of inertia ``Ixy``,
        ``Ixz``, ``Iyz`` must be 0), ``rotor_pos`` (a '+' layout: one rotor on each
        of +x, +y, −x, −y, in any order, in the body x–y plane, at one arm length),
        ``rotor_directions`` (``+1`` on ±x, ``−1`` on ±y), ``k_eta``, ``k_m``,
        ``rotor_speed_min``, ``rotor_speed_max``, ``tau_m``.
    aero : bool
        False (default): no drag, as RotorPy's ``Multirotor(aero=False)``. True: its
        parasitic drag ``c_Dx = c_Dy = c_Dz`` (isotropic; ``−|v_b| diag(c_D) v_b`` in
        the body frame is then ftsc's ``−c |v| v``) becomes ``plant.drag_quadratic``;
        its other aerodynamic terms must be 0 (``k_d``, ``k_z``, ``k_h``, ``k_flap``:
        no ftsc counterpart).

    Returns
    -------
    dict
        ``{"vehicle": {m, L, kF, kM, Ix, Iy, Iz, g}, "plant": {model = "rigid-body",
        rotor_inertia = 0, drag_linear, drag_quadratic}, "actuators": {saturation =
        true, omega_min, omega_max, time_constant}}``: ``kF = k_eta``, ``kM = k_m``,
        ``L`` the arm length, ``g = 9.81`` (RotorPy's), the rotor limits (RotorPy
        always clips to them) and ``time_constant = tau_m``. Not mapped:
        :data:`UNMAPPED`. The rotor order is :func:`rotor_order`'s.

    Raises
    ------
    ftsc.ConfigError
        Naming the parameter: a missing or non-finite value, not four rotors, a
        layout that is not ftsc's '+' (e.g. RotorPy's '×' Hummingbird and
        Crazyflie: see :func:`plus_layout`), other spin directions, products of
        inertia, or aerodynamics that ftsc cannot represent (with ``aero=True``).
    """
    _, arm = _layout(quad_params)
    p = quad_params
    for key in ("Ixy", "Ixz", "Iyz"):
        if _number(p, key, 0.0) != 0.0:
            raise ConfigError(
                f"quad_params[{key!r}] = {p[key]!r}: ftsc's inertia is diagonal (Ix, Iy, Iz); a product of "
                "inertia cannot be represented"
            )
    lo, hi = _number(p, "rotor_speed_min"), _number(p, "rotor_speed_max")
    if not 0.0 <= lo < hi:
        raise ConfigError(f"quad_params: rotor_speed_min = {lo}, rotor_speed_max = {hi}: need 0 <= min < max (rad/s)")
    tau = _number(p, "tau_m")
    if tau < 0.0:
        raise ConfigError(f"quad_params['tau_m'] = {tau}: must be >= 0 (s)")
    drag = 0.0
    if aero:
        cd = [_number(p, k, 0.0) for k in ("c_Dx", "c_Dy", "c_Dz")]
        if not cd[0] == cd[1] == cd[2]:
            raise ConfigError(
                f"quad_params: c_Dx, c_Dy, c_Dz = {cd}: with aero=True ftsc needs one parasitic drag "
                "coefficient (its quadratic drag is isotropic)"
            )
        for key in ("k_d", "k_z", "k_h", "k_flap"):
            if _number(p, key, 0.0) != 0.0:
                raise ConfigError(
                    f"quad_params[{key!r}] = {p[key]!r}: RotorPy's rotor drag, inflow, lift and flapping terms "
                    "have no ftsc counterpart; set them to 0 or use aero=False"
                )
        drag = cd[0]
    return {
        "vehicle": {
            "m": _number(p, "mass"),
            "L": arm,
            "kF": _number(p, "k_eta"),
            "kM": _number(p, "k_m"),
            "Ix": _number(p, "Ixx"),
            "Iy": _number(p, "Iyy"),
            "Iz": _number(p, "Izz"),
            "g": GRAVITY,
        },
        "plant": {"model": "rigid-body", "rotor_inertia": 0.0, "drag_linear": [0.0, 0.0, 0.0], "drag_quadratic": drag},
        "actuators": {"saturation": True, "omega_min": lo, "omega_max": hi, "time_constant": tau},
    }


def from_ftsc(scenario: ScenarioLike, *, tau_m: float | None = None, model: str = "plant") -> dict[str, Any]:
    """RotorPy's vehicle parameters of an ftsc scenario's vehicle ('+' layout).

    Parameters
    ----------
    scenario : str, path, dict or Scenario
    tau_m : float, optional
        RotorPy's motor time constant when the scenario's rotors do not lag
        (``actuators.time_constant = 0``): RotorPy's rotors always do (its
        ``Multirotor`` divides by ``tau_m``). Otherwise ``time_constant``.
    model : {"plant", "vehicle"}
        The simulated vehicle (``[vehicle]`` with the ``[plant]`` overrides of
        mass, inertia, arm and rotor coefficients, default) or the controller's
        model (``[vehicle]``).

    Returns
    -------
    dict
        ``mass``, ``Ixx``, ``Iyy``, ``Izz``, ``Ixy = Ixz = Iyz = 0``, ``num_rotors =
        4``, ``rotor_pos`` (``r1..r4`` on +x, +y, −x, −y: ftsc's rotors in order),
        ``rotor_directions = [1, -1, 1, -1]``, ``k_eta``, ``k_m``, ``c_Dx = c_Dy =
        c_Dz = plant.drag_quadratic`` (active with ``Multirotor(aero=True)``),
        ``k_d = k_z = k_h = k_flap = 0``, ``rotor_speed_min/max`` (the scenario's
        limits, which RotorPy applies whether or not ``actuators.saturation`` is
        on), ``tau_m``, ``motor_noise_std = 0``, ``rI = 0``.

    Raises
    ------
    ftsc.ConfigError
        For what RotorPy's vehicle cannot represent: ``g`` other than 9.81, rotor
        inertia (no gyroscopic term in RotorPy), linear drag, or no ``tau_m`` for
        rotors without lag.
    """
    sc = as_scenario(scenario)
    if model not in ("plant", "vehicle"):
        raise ConfigError(f"model = {model!r}: must be 'plant' or 'vehicle'")
    values = dict(sc["vehicle"])
    if model == "plant":
        values.update({k: v for k, v in sc["plant"].items() if k in values})
        if sc["plant.rotor_inertia"] != 0.0:
            raise ConfigError(
                f"plant.rotor_inertia = {sc['plant.rotor_inertia']}: RotorPy's Multirotor has no rotor gyroscopic "
                "torque; set it to 0"
            )
        if any(c != 0.0 for c in sc["plant.drag_linear"]):
            raise ConfigError(
                f"plant.drag_linear = {sc['plant.drag_linear']}: RotorPy has no linear body-axis drag of this "
                "form (its rotor drag scales with the rotor speeds); set it to 0"
            )
    if values["g"] != GRAVITY:
        raise ConfigError(f"vehicle.g = {values['g']}: RotorPy's gravity is {GRAVITY} m/s²")
    tau = float(sc["actuators.time_constant"])
    if tau == 0.0:
        if tau_m is None:
            raise ConfigError(
                "actuators.time_constant = 0: RotorPy's rotors always lag (its Multirotor divides by tau_m); "
                "pass tau_m="
            )
        tau = float(tau_m)
    if not tau > 0.0:
        raise ConfigError(f"tau_m = {tau}: must be > 0 (s)")
    arm = float(values["L"])
    drag = float(sc["plant.drag_quadratic"]) if model == "plant" else 0.0
    return {
        "mass": float(values["m"]),
        "Ixx": float(values["Ix"]),
        "Iyy": float(values["Iy"]),
        "Izz": float(values["Iz"]),
        "Ixy": 0.0,
        "Ixz": 0.0,
        "Iyz": 0.0,
        "num_rotors": 4,
        "rotor_pos": {f"r{j + 1}": arm * np.array(LAYOUT[j]) for j in range(4)},
        "rotor_directions": np.array(SPIN),
        "rI": np.zeros(3),
        "c_Dx": drag,
        "c_Dy": drag,
        "c_Dz": drag,
        "k_eta": float(values["kF"]),
        "k_m": float(values["kM"]),
        "k_d": 0.0,
        "k_z": 0.0,
        "k_h": 0.0,
        "k_flap": 0.0,
        "tau_m": tau,
        "rotor_speed_min": float(sc["actuators.omega_min"]),
        "rotor_speed_max": float(sc["actuators.omega_max"]),
        "motor_noise_std": 0.0,
    }


def plus_layout(quad_params: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of a RotorPy quadrotor with its four arms on ftsc's '+' axes.

    The rotors keep the arm length (their mean distance from the centre of mass,
    in the body x–y plane) and are renamed ``r1..r4`` on +x, +y, −x, −y with
    ``rotor_directions = [1, -1, 1, -1]``; everything else (mass, inertia,
    coefficients, limits, aerodynamics) is kept. For RotorPy's '×' vehicles
    (Hummingbird, Crazyflie: rotors at ±45°, ±135°, directions ``[1, -1, 1, -1]``
    from the front-left) this turns each rotor 45° clockwise seen from above, so
    each keeps its spin. It is a different vehicle — the same airframe flown '+'
    — with the same inertia tensor, exactly so when ``Ixx = Iyy``.

    Raises :class:`ftsc.ConfigError` unless the vehicle has four rotors in the x–y
    plane at one arm length, two spinning each way with equal spins opposite
    each other.

    Parameters
    ----------
    quad_params : mapping
        A RotorPy vehicle's parameters.

    Returns
    -------
    dict
        The new vehicle's parameters (`quad_params` itself is not changed).
    """
    _, r, spin = _rotors(quad_params)
    arms = np.linalg.norm(r, axis=1)
    arm = float(np.mean(arms))
    if (
        not arm > 0.0
        or np.any(np.abs(arms - arm) > LAYOUT_TOLERANCE * arm)
        or np.any(np.abs(r[:, 2]) > LAYOUT_TOLERANCE * arm)
    ):
        raise ConfigError(
            "quad_params['rotor_pos']: the four rotors must be in the body x–y plane at one arm length "
            f"(distances {np.round(arms, 6).tolist()})"
        )
    angles = np.arctan2(r[:, 1], r[:, 0])
    ring = np.argsort(angles)
    spins = spin[ring]
    if not (spins[0] == spins[2] == -spins[1] == -spins[3]):
        raise ConfigError(
            f"quad_params['rotor_directions'] = {spin.astype(int).tolist()}: opposite rotors must spin alike "
            "and neighbours oppositely"
        )
    out = dict(quad_params)
    out["num_rotors"] = 4
    out["rotor_pos"] = {f"r{j + 1}": arm * np.array(LAYOUT[j]) for j in range(4)}
    out["rotor_directions"] = np.array(SPIN)
    return out


def scenario(
    quad_params: Mapping[str, Any],
    base: ScenarioLike = "case2-do",
    *,
    rate: float = 100.0,
    aero: bool = False,
    overrides: Mapping[str, Any] | None = None,
) -> Scenario:
    """An ftsc scenario of a RotorPy vehicle with the controller of `base`.

    The ``[controller]`` and ``[observer]`` tables come from `base` (default
    ``case2-do``: FTSC with both disturbance observers, ``kd = 50``); ``[vehicle]``,
    ``[plant]`` and ``[actuators]`` from :func:`to_ftsc` of `quad_params`;
    ``simulation.control_rate = rate`` (Hz: the rate RotorPy calls the controller
    at, its ``Environment``'s ``sim_rate``) with ``dt`` the largest divisor of the
    period that is at most 1 ms and at most ``tau_m``; the reference a constant
    set-point at the origin, yaw 0 (:class:`FTSCControl` sets it from the flat
    outputs). No disturbance, wind or sensor tables: those are RotorPy's.
    `overrides` (field path → value) are applied last.

    Parameters
    ----------
    quad_params : mapping
        A RotorPy vehicle's parameters, on ftsc's '+' layout (:func:`plus_layout`).
    base : str, path, dict or Scenario
        The scenario whose controller and observers are used.
    rate : float
        The control rate (Hz), RotorPy's ``sim_rate``.
    aero : bool
        Take RotorPy's aerodynamic drag into the plant (:func:`to_ftsc`).
    overrides : mapping, optional
        Field path → value, applied last.

    Returns
    -------
    Scenario

    Raises
    ------
    ConfigError
        For a bad rate, a vehicle that is not ftsc's '+' quadrotor, or bad overrides.
    """
    tables = to_ftsc(quad_params, aero=aero)
    if isinstance(rate, bool) or not isinstance(rate, numbers.Real) or not (math.isfinite(rate) and rate > 0):
        raise ConfigError(f"rate = {rate!r}: must be a finite number > 0 (Hz)")
    period = 1.0 / float(rate)
    tau = tables["actuators"]["time_constant"]
    dt_max = min(1e-3, tau) if tau > 0.0 else 1e-3
    steps = max(1, math.ceil(period / dt_max * (1.0 - 1e-12)))
    b = as_scenario(base)
    sc = Scenario(
        {
            "name": f"rotorpy-{b.name}",
            "description": f"a RotorPy vehicle (m = {tables['vehicle']['m']:g} kg) with the controller of {b.name}",
            "simulation": {"dt": period / steps, "control_rate": float(rate), "duration": 10.0},
            "controller": b["controller"],
            "observer": b["observer"],
            "reference": {"kind": "constant", "position": [0.0, 0.0, 0.0], "yaw": 0.0},
            **tables,
        }
    )
    return sc.replace(overrides) if overrides else sc


# --- states and references ------------------------------------------------------------
def state_to_ftsc(state: Mapping[str, Any], psi_near: float | None = None) -> np.ndarray:
    """ftsc's 12-state ``[x, y, z, φ, θ, ψ, ẋ, ẏ, ż, φ̇, θ̇, ψ̇]`` of a RotorPy state
    (``'x'`` world position, ``'v'`` world velocity, ``'q'`` ``[i, j, k, w]``,
    ``'w'`` body rates): ZYX angles of ``q`` and ``η̇ = W(η) ω``. ``ψ`` is taken
    within π of `psi_near` (default: in ``(−π, π]``), so a yaw followed from call
    to call stays continuous.

    Parameters
    ----------
    state : mapping
        RotorPy's state dict.
    psi_near : float, optional
        A yaw (rad) the result's ``ψ`` is taken within π of.

    Returns
    -------
    ndarray
        ``(12,)``.
    """
    eta = euler_from_quat(state["q"])
    if psi_near is not None:
        eta[2] = _nearest_turn(eta[2], psi_near)
    x = np.empty(12)
    x[0:3] = np.asarray(state["x"], dtype=np.float64).reshape(3)
    x[3:6] = eta
    x[6:9] = np.asarray(state["v"], dtype=np.float64).reshape(3)
    x[9:12] = euler_rates(eta, np.asarray(state["w"], dtype=np.float64).reshape(3))
    return x


def state_from_ftsc(
    state: Any, rotor_speed: Any = None, quad_params: Mapping[str, Any] | None = None
) -> dict[str, np.ndarray]:
    """RotorPy's state dict of ftsc's 12-state (the inverse of
    :func:`state_to_ftsc`): ``'x'``, ``'v'``, ``'q'`` (``[i, j, k, w]``), ``'w'``
    (body rates ``W(η)⁻¹ η̇``), ``'wind'`` (zero) and ``'rotor_speeds'``: ftsc's
    rotor speeds (rotors 1..4) put in `quad_params`' rotor order
    (:func:`rotor_order`; identity without it), zero if not given.

    Parameters
    ----------
    state : array_like
        ``(12,)`` ftsc state.
    rotor_speed : array_like, optional
        ``(4,)`` ftsc rotor speeds (rad/s), rotors 1..4.
    quad_params : mapping, optional
        The RotorPy vehicle whose rotor order to use.

    Returns
    -------
    dict of str to ndarray
    """
    s = np.asarray(state, dtype=np.float64).reshape(12)
    speeds = np.zeros(4)
    if rotor_speed is not None:
        w = np.asarray(rotor_speed, dtype=np.float64).reshape(4)
        order = rotor_order(quad_params) if quad_params is not None else (0, 1, 2, 3)
        speeds[list(order)] = w
    return {
        "x": s[0:3].copy(),
        "v": s[6:9].copy(),
        "q": quat_from_euler(s[3:6]),
        "w": body_rates(s[3:6], s[9:12]),
        "wind": np.zeros(3),
        "rotor_speeds": speeds,
    }


def _flat(flat: Mapping[str, Any], key: str, width: int) -> np.ndarray:
    v = flat.get(key)
    if v is None:
        return np.zeros(width)
    a = np.asarray(v, dtype=np.float64).reshape(-1)
    if a.shape != (width,):
        raise ConfigError(f"flat_output[{key!r}]: has shape {a.shape}, must have {width} number(s)")
    return a


def reference(flat_output: Mapping[str, Any], yaw_near: float | None = None) -> np.ndarray:
    """ftsc's explicit reference ``[x, y, z, ẋ, ẏ, ż, ẍ, ÿ, z̈, ψ, ψ̇, ψ̈]`` (the
    ``reference=`` of :meth:`ftsc.Controller.step`) of RotorPy's flat outputs
    ``'x'``, ``'x_dot'``, ``'x_ddot'``, ``'yaw'``, ``'yaw_dot'``, ``'yaw_ddot'`` (a
    missing derivative is 0; jerk and snap are not used). ``ψ`` is taken within π
    of `yaw_near` when given.

    Parameters
    ----------
    flat_output : mapping
        RotorPy's flat outputs at one instant.
    yaw_near : float, optional
        A yaw (rad) the result's ``ψ`` is taken within π of.

    Returns
    -------
    ndarray
        ``(12,)``.

    Raises
    ------
    ConfigError
        For a flat output of the wrong shape, naming it.
    """
    r = np.empty(12)
    r[0:3] = _flat(flat_output, "x", 3)
    r[3:6] = _flat(flat_output, "x_dot", 3)
    r[6:9] = _flat(flat_output, "x_ddot", 3)
    r[9] = _flat(flat_output, "yaw", 1)[0]
    r[10] = _flat(flat_output, "yaw_dot", 1)[0]
    r[11] = _flat(flat_output, "yaw_ddot", 1)[0]
    if yaw_near is not None:
        r[9] = _nearest_turn(r[9], yaw_near)
    return r


def _tangent_reference(r: np.ndarray, t: float) -> dict[str, Any]:
    """A ``lissajous`` reference table with the position, velocity, acceleration,
    yaw and yaw rate of the explicit reference `r` at time `t` (per axis ``c + A
    sin(t + φ)``, ``A sin(t + φ) = −a``, ``A cos(t + φ) = v``): what a reset needs to
    put the command filter at rest on the command ``simulate`` would start from."""
    p, v, a = r[0:3], r[3:6], r[6:9]
    phase = np.arctan2(-a, v) - t
    return {
        "kind": "lissajous",
        "center": (p + a).tolist(),
        "amplitude": np.hypot(a, v).tolist(),
        "frequency": [1.0, 1.0, 1.0],
        "phase": phase.tolist(),
        "yaw": float(r[9] - r[10] * t),
        "yaw_rate": float(r[10]),
    }


# --- the controller -------------------------------------------------------------------
class FTSCControl:
    """ftsc's controller as a RotorPy controller: ``update(t, state, flat_output)``.

    Parameters
    ----------
    quad_params : dict
        The RotorPy vehicle's parameters (a '+' layout, :func:`to_ftsc`; for RotorPy's
        own '×' vehicles use :func:`plus_layout`, and give the vehicle the same).
    base : str, path, dict or Scenario
        Where the controller's gains and observers come from (default
        ``case2-do``: FTSC with both disturbance observers), see :func:`scenario`.
    rate : float
        The rate RotorPy calls :meth:`update` at (Hz; ``Environment(sim_rate=…)``,
        100 by default there). Calls at other intervals work too, each interval
        discretised exactly for its own length (docs/loop.md).
    aero, overrides
        As for :func:`scenario`: the controller's model ignores drag either way;
        `overrides` changes any scenario field (``"controller.position.alpha"``,
        ``"observer.position.kd"``, ``"actuators.saturation"``, …).
    measured_rotor_speeds : bool
        Pass RotorPy's ``state['rotor_speeds']`` to the observers when the rotors
        lag (default True; they then see the wrench actually applied, docs/loop.md
        "What the observers assume").

    Notes
    -----
    Time: the first call (or a call at a time before the previous one: a new run)
    resets the controller on that call's state (the command filter at rest on the
    command for the flat outputs' position, velocity, acceleration, yaw and yaw
    rate there, as ``ftsc.simulate`` starts); each later call advances the filter,
    observers and integrals over the interval since the previous one with that
    call's command held (zero-order hold, as RotorPy holds the command until its
    next step), then evaluates at ``t``. A second call at the same ``t`` returns the
    same command. Yaw: the state's ``ψ`` and the reference's are each followed
    continuously from call to call (ftsc never wraps angles); the first state's
    ``ψ`` is taken within π of the first reference yaw.

    The returned dict has RotorPy's keys ``cmd_motor_speeds`` (RotorPy's rotor
    order), ``cmd_motor_thrusts`` (``k_eta ω²``), ``cmd_thrust`` (N),
    ``cmd_moment`` (N·m, body), ``cmd_q`` (the attitude ``[φ_cmd, θ_cmd, ψ_d]`` of
    the decoupling (5) as ``[i, j, k, w]``) and ``cmd_acc`` (``U_p + g e3``, m/s²,
    world), for the control abstractions ``cmd_motor_speeds`` (ftsc's own
    inverter and limits: the faithful one), ``cmd_motor_thrusts``, ``cmd_ctbm``,
    ``cmd_ctatt`` and ``cmd_acc``; and ftsc's signals ``ftsc_virtual_control``,
    ``ftsc_attitude_ref`` (the filtered ``[φ_d, θ_d, ψ_d]``),
    ``ftsc_disturbance_estimate`` (``D̂``, 6) and ``ftsc_sliding`` (6), which
    RotorPy records with the rest. ``cmd_w`` and ``cmd_v`` are not given (ftsc has
    no body-rate or velocity command).
    """

    def __init__(
        self,
        quad_params: Mapping[str, Any],
        base: ScenarioLike = "case2-do",
        *,
        rate: float = 100.0,
        aero: bool = False,
        overrides: Mapping[str, Any] | None = None,
        measured_rotor_speeds: bool = True,
    ):
        self._scenario = scenario(quad_params, base, rate=rate, aero=aero, overrides=overrides)
        self._order = list(rotor_order(quad_params))
        self._kf = float(self._scenario["vehicle.kF"])
        self._g = float(self._scenario["vehicle.g"])
        self._measured = bool(measured_rotor_speeds)
        self._lags = float(self._scenario["actuators.time_constant"]) > 0.0
        self._ctrl: Controller | None = None
        self._t: float | None = None
        self._psi = 0.0
        self._yaw_ref = 0.0
        self._last: Command | None = None
        self._out: dict[str, Any] | None = None

    @property
    def scenario(self) -> Scenario:
        """The ftsc scenario the controller runs (before the set-point of a reset)."""
        return self._scenario

    @property
    def controller(self) -> Controller | None:
        """The :class:`ftsc.Controller` inside (None before the first call)."""
        return self._ctrl

    @property
    def command(self) -> Command | None:
        """The :class:`ftsc.Command` of the last call (ftsc's rotor order)."""
        return self._last

    def reset(self) -> None:
        """Forget the run: the next :meth:`update` starts over."""
        self._ctrl = None
        self._t = None
        self._last = None
        self._out = None

    def update(self, t: float, state: Mapping[str, Any], flat_output: Mapping[str, Any]) -> dict[str, Any]:
        """The command at `t` for RotorPy's `state` and desired `flat_output`.

        Parameters
        ----------
        t : float
            Time (s). A time before the previous call's starts the controller over.
        state : mapping
            RotorPy's state dict (``'x'``, ``'v'``, ``'q'``, ``'w'``; ``'rotor_speeds'``
            for lagging rotors).
        flat_output : mapping
            RotorPy's desired flat outputs at `t`.

        Returns
        -------
        dict
            RotorPy's control dict (``cmd_motor_speeds``, ``cmd_motor_thrusts``,
            ``cmd_thrust``, ``cmd_moment``, ``cmd_q``, ``cmd_acc``) and ftsc's
            signals, as the class describes; rotors in RotorPy's order. A second
            call at the same `t` returns the same command.
        """
        t = float(t)
        if self._t is not None and t == self._t and self._out is not None:
            return {k: np.copy(v) for k, v in self._out.items()}
        fresh = self._ctrl is None or self._t is None or t < self._t
        r = reference(flat_output, None if fresh else self._yaw_ref)
        x = state_to_ftsc(state, r[9] if fresh else self._psi)
        w = None
        if self._lags and self._measured and "rotor_speeds" in state:
            w = np.asarray(state["rotor_speeds"], dtype=np.float64).reshape(4)[self._order]
        if fresh:
            self._ctrl = Controller(self._scenario.replace({"reference": _tangent_reference(r, t)}))
            self._ctrl.reset(x, t)
        assert self._ctrl is not None
        cmd = self._ctrl.step(t, x, reference=r, rotor_speed=w)
        self._t, self._psi, self._yaw_ref, self._last = t, float(x[5]), float(r[9]), cmd
        speeds = np.empty(4)
        speeds[self._order] = cmd.rotor_speed
        thrusts = np.empty(4)
        thrusts[self._order] = self._kf * cmd.rotor_speed_squared
        acc = np.array(cmd.virtual_control, dtype=np.float64)
        acc[2] += self._g
        self._out = {
            "cmd_motor_speeds": speeds,
            "cmd_motor_thrusts": thrusts,
            "cmd_thrust": float(cmd.thrust),
            "cmd_moment": np.array(cmd.torque, dtype=np.float64),
            "cmd_q": quat_from_euler(cmd.attitude_command),
            "cmd_acc": acc,
            "ftsc_virtual_control": np.array(cmd.virtual_control, dtype=np.float64),
            "ftsc_attitude_ref": np.array(cmd.attitude_ref, dtype=np.float64),
            "ftsc_disturbance_estimate": np.array(cmd.disturbance_estimate, dtype=np.float64),
            "ftsc_sliding": np.array(cmd.sliding, dtype=np.float64),
        }
        return {k: np.copy(v) for k, v in self._out.items()}

    def __repr__(self) -> str:
        kind = self._scenario["controller.kind"]
        state = "not started" if self._t is None else f"t = {self._t:g} s"
        return f"<FTSCControl ({kind}, {self._scenario['simulation.control_rate']:g} Hz): {state}>"


# --- wind ---------------------------------------------------------------------------
class FtscWind:
    """ftsc's wind as a RotorPy wind profile: ``update(t, position)`` returns the
    world-frame wind (m/s) of an ftsc ``[wind]`` table — mean, sinusoid gusts and
    MIL-F-8785C Dryden turbulence, exactly discretised and seeded (docs/wind.md)
    — at ``t`` (rounded to the step `dt`; the first value is that of one step, as
    the turbulence is sampled by the first step). The wind does not depend on
    `position` (frozen turbulence at ``turbulence.airspeed``). RotorPy's own
    ``DrydenGust`` is not the standard's (docs/rotorpy.md); this one is.

    Parameters
    ----------
    wind : dict
        ftsc's ``[wind]`` table, e.g. ``{"mean": [2, 0, 0], "turbulence":
        {"intensity": "light", "altitude": 3.048}}``.
    seed : int
        ``simulation.seed`` of the turbulence.
    dt : float
        The step the wind is generated at (s); the turbulence is sampled every
        ``turbulence.sample_period`` and interpolated in between.

    Notes
    -----
    The generator is ftsc's own: an :class:`ftsc.Plant` whose wind is read and
    whose (hovering, irrelevant) vehicle is otherwise ignored. A call at a time
    before the previous one starts the sequence over.
    """

    def __init__(self, wind: Mapping[str, Any], *, seed: int = 0, dt: float = 1e-3):
        # wind needs a rigid body with drag to validate; the drag value is never used here
        self._scenario = Scenario(
            {
                "name": "rotorpy-wind",
                "plant": {"model": "rigid-body", "drag_quadratic": 1e-12},
                "wind": dict(wind),
                "simulation": {"dt": float(dt), "seed": int(seed)},
            }
        )
        self._plant = Plant(self._scenario)
        self._dt = self._plant.dt
        self._k = 0
        self._plant.reset()
        self._hover = self._plant.rotor_speed

    @property
    def scenario(self) -> Scenario:
        """The scenario whose wind this is."""
        return self._scenario

    def update(self, t: float, position: Any = None) -> np.ndarray:
        """The wind at `t` (m/s, world frame).

        Parameters
        ----------
        t : float
            Time (s); an earlier time than the last call's starts the wind over.
        position : array_like, optional
            Ignored (ftsc's wind is uniform in space); RotorPy passes the position.

        Returns
        -------
        ndarray
            ``(3,)`` wind velocity.
        """
        k = max(1, round(float(t) / self._dt))
        if k < self._k:
            self._plant.reset()
            self._k = 0
        if k > self._k:
            self._plant.step(rotor_speed=self._hover, duration=(k - self._k) * self._dt)
            self._k = k
        return np.array(self._plant.wind, dtype=np.float64)


# --- results --------------------------------------------------------------------------
def result(run: Mapping[str, Any], sc: ScenarioLike, quad_params: Mapping[str, Any] | None = None) -> SimResult:
    """A RotorPy run (what ``Environment.run()`` returns: ``time``, ``state``,
    ``control``, ``flat``) as an :class:`ftsc.SimResult` with ftsc's metrics,
    plots and tables, whatever controller flew it.

    Recorded: the true state (angles from the quaternions, ``ψ`` and the reference
    yaw unwrapped), ``position_ref`` and ``ψ_d`` from the flat outputs, the
    commanded ``cmd_thrust`` and ``cmd_moment`` (the applied wrench when the
    rotors follow at once and do not saturate), the rotors' speeds in ftsc's order
    (`quad_params`' :func:`rotor_order`; RotorPy's order without it) and, when
    :class:`FTSCControl` flew, its ``D̂``, ``s``, ``U_p`` and filtered ``φ_d, θ_d``;
    for another controller ``φ_d, θ_d`` are those of ``cmd_q`` if it has one.
    `sc` is the scenario the step-response metrics read their set-point from
    (e.g. ``FTSCControl.scenario`` or :func:`scenario` of the vehicle).

    Parameters
    ----------
    run : mapping
        What RotorPy's ``Environment.run()`` returned.
    sc : str, path, dict or Scenario
        The scenario of the step-response set-point and of the result.
    quad_params : mapping, optional
        The RotorPy vehicle, for its rotor order.

    Returns
    -------
    SimResult
    """
    scn = as_scenario(sc)
    t = np.asarray(run["time"], dtype=np.float64)
    st, ctl, flat = run["state"], run["control"], run["flat"]
    n = len(t)
    q = np.asarray(st["q"], dtype=np.float64)
    w = np.asarray(st["w"], dtype=np.float64)
    yaw_ref = np.unwrap(np.asarray(flat["yaw"], dtype=np.float64).reshape(n))
    eta = np.array([euler_from_quat(qi) for qi in q])
    eta[:, 2] = np.unwrap(eta[:, 2])
    eta[:, 2] += 2.0 * np.pi * np.round((yaw_ref[0] - eta[0, 2]) / (2.0 * np.pi))
    rates = np.array([euler_rates(e, wi) for e, wi in zip(eta, w)])
    speeds = np.asarray(st["rotor_speeds"], dtype=np.float64)
    if quad_params is not None:
        speeds = speeds[:, list(rotor_order(quad_params))]
    att_ref = np.full((n, 3), np.nan)
    att_ref[:, 2] = yaw_ref
    signals: dict[str, Any] = {
        "t": t,
        "position": np.asarray(st["x"], dtype=np.float64),
        "attitude": eta,
        "velocity": np.asarray(st["v"], dtype=np.float64),
        "attitude_rate": rates,
        "position_ref": np.asarray(flat["x"], dtype=np.float64),
        "rotor_speed": speeds,
    }
    if "cmd_thrust" in ctl:
        signals["thrust"] = np.asarray(ctl["cmd_thrust"], dtype=np.float64).reshape(n)
    if "cmd_moment" in ctl:
        signals["torque"] = np.asarray(ctl["cmd_moment"], dtype=np.float64).reshape(n, 3)
    if "ftsc_attitude_ref" in ctl:
        att_ref[:, 0:2] = np.asarray(ctl["ftsc_attitude_ref"], dtype=np.float64)[:, 0:2]
        signals["disturbance_estimate"] = np.asarray(ctl["ftsc_disturbance_estimate"], dtype=np.float64)
        signals["sliding"] = np.asarray(ctl["ftsc_sliding"], dtype=np.float64)
        signals["virtual_control"] = np.asarray(ctl["ftsc_virtual_control"], dtype=np.float64)
    elif "cmd_q" in ctl:
        att_ref[:, 0:2] = np.array([euler_from_quat(qi)[0:2] for qi in np.asarray(ctl["cmd_q"], dtype=np.float64)])
    signals["attitude_ref"] = att_ref
    dt = float(scn["simulation.dt"])
    return SimResult.from_arrays(scn, signals, steps=round(float(t[-1]) / dt) if n > 1 else 0)
