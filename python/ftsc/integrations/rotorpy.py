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

from ftsc.controller import STATE_LIMIT, Command, Controller
from ftsc.errors import ConfigError, did_you_mean, quote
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

_REQUIRED: tuple[str, ...] = ("mass", "Ixx", "Iyy", "Izz", "rotor_pos", "rotor_directions", "k_eta", "k_m")
_REQUIRED += ("rotor_speed_min", "rotor_speed_max", "tau_m")

# What is read of RotorPy's state: its Multirotor's states and its motion-capture
# estimates have 'x', 'v', 'q', 'w'; 'rotor_speeds' (the vehicle's only) is read
# when the rotors lag. Other keys ('wind', …) are RotorPy's own and left alone.
_STATE_NEEDS = "RotorPy's state has 'x', 'v', 'q', 'w'"
_QUATERNION_RULE = (
    "must be a quaternion [i, j, k, w] of 4 finite numbers with a nonzero norm (it is normalised, as RotorPy's "
    "rotations are)"
)
# Every flat output RotorPy's trajectories give (rotorpy/trajectories/*.py: all of
# them give exactly these, its batched minimum-snap one a subset); each of them
# gives 'x' and 'yaw', the only ones a reference cannot do without.
_FLAT_KEYS = ("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot", "yaw", "yaw_dot", "yaw_ddot")
_FLAT_SET = frozenset(_FLAT_KEYS)
_FLAT_NEEDS = "every RotorPy trajectory gives 'x' and 'yaw'; a missing derivative is 0"
_FLAT_NAMES = {key: f"flat_output[{key!r}]" for key in _FLAT_KEYS}
# The rule of each value read, by the name messages give it; "{bound}" is where a
# caller with a range puts it.
_RULES = {
    "state['x']": "must be 3 finite numbers{bound} (m, world frame)",
    "state['v']": "must be 3 finite numbers{bound} (m/s, world frame)",
    "state['w']": "must be 3 finite numbers (rad/s, body rates)",
    "state['q']": _QUATERNION_RULE,
    "q": _QUATERNION_RULE,
    "state['rotor_speeds']": f"must be 4 finite numbers >= 0 and <= {STATE_LIMIT:g} (rad/s, RotorPy's rotor order)",
    "flat_output['x']": "must be 3 finite numbers (m)",
    "flat_output['x_dot']": "must be 3 finite numbers (m/s)",
    "flat_output['x_ddot']": "must be 3 finite numbers (m/s²)",
    "flat_output['yaw']": "must be a finite number (rad)",
    "flat_output['yaw_dot']": "must be a finite number (rad/s)",
    "flat_output['yaw_ddot']": "must be a finite number (rad/s²)",
}
# the reference's slots of each flat output read
_FLAT_SLOTS = (
    ("x", 0, 3),
    ("x_dot", 3, 6),
    ("x_ddot", 6, 9),
    ("yaw", 9, 10),
    ("yaw_dot", 10, 11),
    ("yaw_ddot", 11, 12),
)
_FLOAT64 = np.dtype(np.float64)


def _norm(a: np.ndarray) -> float:
    """The Euclidean norm of a few numbers: NaN or inf when one is, inf also when
    it overflows; Python's hypot is quicker than numpy's reductions for 12 floats,
    and neither overflows nor warns."""
    return math.hypot(*a.tolist())


# --- checks of RotorPy's dicts ------------------------------------------------------
def _refused(name: str, value: Any, bound: str = "", why: str = "") -> ConfigError:
    return ConfigError(f"{name} = {quote(value)}: {_RULES[name].format(bound=bound)}{why}")


def _floats(value: Any, name: str, width: int) -> np.ndarray:
    """`value` as `width` float64 numbers (any shape of that size), or a
    ConfigError naming it with its rule. Finiteness is the caller's to check."""
    try:
        # RotorPy's arrays and numbers take the quick ways (this runs 11 times a step)
        if type(value) is np.ndarray and value.dtype is _FLOAT64:
            a = value
        elif width == 1 and (type(value) is float or type(value) is int):
            return np.array((value,), dtype=np.float64)
        else:
            a = value if isinstance(value, np.ndarray) else np.asarray(value)
            if a.dtype.kind == "c":
                # the cast would drop the imaginary part with only a ComplexWarning
                raise _refused(name, value, why=", not complex")
            a = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as e:  # OverflowError: an int beyond float's range
        if isinstance(e, ConfigError):
            raise
        raise _refused(name, value) from None
    if a.size != width:
        raise _refused(name, value, why=f" (it has shape {a.shape})")
    return a.reshape(width)


def _unit_quaternion(q: Any, name: str) -> np.ndarray:
    """`q` divided by its norm, or a ConfigError naming it: a zero, overflowing or
    non-finite norm has no rotation."""
    a = _floats(q, name, 4)
    # the norm in the given precision (a float32 quaternion's in float32), as before
    # these checks; numbers of other kinds as converted
    n = np.linalg.norm(q if isinstance(q, np.ndarray) and q.dtype.kind == "f" else a)
    if not 0.0 < n < math.inf:
        raise _refused(name, q)
    return a / n


def _missing(values: Mapping[str, Any], where: str, keys: tuple[str, ...], needs: str) -> ConfigError:
    key = next(k for k in keys if k not in values)
    return ConfigError(f"{where}[{key!r}]: missing ({needs}; this one has {quote(list(values))})")


def _mapping(value: Any, name: str, what: str) -> None:
    # RotorPy's dicts pass the quick test; isinstance of an ABC is slower
    if type(value) is not dict and not isinstance(value, Mapping):
        raise ConfigError(f"{name} = {quote(value)}: must be RotorPy's {what}")


def _seconds(t: Any) -> float:
    """`t` as a finite time (s), or a ConfigError naming it."""
    given = t
    if not isinstance(t, float):
        if isinstance(t, bool) or not isinstance(t, numbers.Real):
            raise ConfigError(f"t = {quote(given)}: must be a finite number (s)")
        try:
            t = float(t)
        except OverflowError:  # an int beyond float's range
            raise ConfigError(f"t = {quote(given)}: must be a finite number (s)") from None
    if not math.isfinite(t):
        raise ConfigError(f"t = {quote(given)}: must be a finite number (s)")
    return float(t)


def _explain(state: Mapping[str, Any], x: np.ndarray, speeds: bool) -> None:
    """A ConfigError naming RotorPy's key when the state `x` mapped from `state`,
    or its rotor speeds (when read), are out of :class:`ftsc.Controller`'s range
    (not finite, or beyond ±1e12)."""
    if not np.all(np.abs(x) <= STATE_LIMIT):  # NaN too
        raise _state_error(state, x, STATE_LIMIT)
    if speeds:
        given = state["rotor_speeds"]
        w = _floats(given, "state['rotor_speeds']", 4)
        if not (np.all(w >= 0.0) and np.all(w <= STATE_LIMIT)):
            raise _refused("state['rotor_speeds']", given)


def _unknown_flat(flat: Mapping[str, Any]) -> ConfigError:
    key = next(k for k in flat if k not in _FLAT_SET)
    hint = did_you_mean(key, _FLAT_KEYS)
    return ConfigError(f"flat_output[{quote(key)}]: unknown key{hint} (valid keys: {', '.join(_FLAT_KEYS)})")


def _state_error(state: Mapping[str, Any], x: np.ndarray, limit: float) -> ConfigError:
    """What is wrong with the state `x` mapped from RotorPy's `state`: an element
    not finite, or beyond `limit` (inf: no limit), named by RotorPy's key."""
    bound, beyond = ("", "") if math.isinf(limit) else (f" within ±{limit:g}", f" or beyond ±{limit:g}")
    for name, key, part in (("state['x']", "x", x[0:3]), ("state['v']", "v", x[6:9])):
        if not np.all(np.abs(part) <= limit):
            return _refused(name, state[key], bound)
    w = state["w"]
    if not np.isfinite(_floats(w, "state['w']", 3)).all():
        return _refused("state['w']", w)
    rates = x[9:12]
    if not np.all(np.abs(rates) <= limit):
        return ConfigError(
            f"state['w'] = {quote(w)}: its Euler-angle rates W(η) ω = {quote(rates.tolist())} (rad/s) are not "
            f"finite{beyond}: the ZYX angles of state['q'] have θ = {x[4]:.6g} rad, and W(η) is singular at "
            "θ = ±π/2"
        )
    return ConfigError(
        f"state['q'] = {quote(state['q'])}: its yaw ψ = {x[5]!r} rad, followed from call to call, is not finite{beyond}"
    )


# --- rotations and rates ------------------------------------------------------------
def euler_from_quat(q: Any) -> np.ndarray:
    """ZYX Euler angles ``[φ, θ, ψ]`` of a quaternion ``[i, j, k, w]`` (RotorPy's,
    scalar last; normalised first), with ``ψ`` in ``(−π, π]``: ``R(q) = Rz(ψ) Ry(θ)
    Rx(φ)``.

    Parameters
    ----------
    q : array_like
        ``(4,)`` quaternion ``[i, j, k, w]``, any finite norm but 0.

    Returns
    -------
    ndarray
        ``(3,)`` ``[φ, θ, ψ]`` (rad).

    Raises
    ------
    ftsc.ConfigError
        For a `q` that is not 4 finite real numbers with a nonzero, finite norm.

    Examples
    --------
    >>> euler_from_quat([0.0, 0.0, 0.0, 1.0])
    array([0., 0., 0.])
    """
    return _euler(_unit_quaternion(q, "q"))


def _euler(unit: np.ndarray) -> np.ndarray:
    """:func:`euler_from_quat` of a unit quaternion."""
    x, y, z, w = unit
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
        RotorPy's state dict; other keys than these four are not read.
    psi_near : float, optional
        A yaw (rad) the result's ``ψ`` is taken within π of.

    Returns
    -------
    ndarray
        ``(12,)``.

    Raises
    ------
    ftsc.ConfigError
        Naming the key: one of the four missing, not 3 (``'q'``: 4) finite real
        numbers, a ``'q'`` of norm 0, or Euler-angle rates that are not finite
        (``θ`` at ±π/2).
    """
    if psi_near is not None and not (isinstance(psi_near, numbers.Real) and math.isfinite(psi_near)):
        raise ConfigError(f"psi_near = {quote(psi_near)}: must be a finite number (rad)")
    x = _state(state, psi_near)
    # the norm is also infinite when it overflows: then the closer look passes
    if not math.isfinite(_norm(x)) and not np.isfinite(x).all():
        raise _state_error(state, x, math.inf)
    return x


def _state(state: Mapping[str, Any], psi_near: float | None) -> np.ndarray:
    """:func:`state_to_ftsc` with the keys, shapes and ``'q'`` checked, not yet
    whether the numbers are finite."""
    _mapping(state, "state", "state dict ('x', 'v', 'q', 'w', …)")
    try:
        x_, v, q, w = state["x"], state["v"], state["q"], state["w"]
    except KeyError:
        raise _missing(state, "state", ("x", "v", "q", "w"), _STATE_NEEDS) from None
    eta = _euler(_unit_quaternion(q, "state['q']"))
    if psi_near is not None:
        eta[2] = _nearest_turn(eta[2], psi_near)
    x = np.empty(12)
    x[0:3] = _floats(x_, "state['x']", 3)
    x[3:6] = eta
    x[6:9] = _floats(v, "state['v']", 3)
    x[9:12] = euler_rates(eta, _floats(w, "state['w']", 3))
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
        if key == "x" or key == "yaw":  # refused: missing, or None as any other non-number
            if key not in flat:
                raise _missing(flat, "flat_output", (key,), _FLAT_NEEDS)
            return _floats(v, _FLAT_NAMES[key], width)
        return np.zeros(width)
    return _floats(v, _FLAT_NAMES[key], width)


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
        Naming the key: ``'x'`` or ``'yaw'`` missing, a key that is none of
        RotorPy's (``x``, ``x_dot``, ``x_ddot``, ``x_dddot``, ``x_ddddot``,
        ``yaw``, ``yaw_dot``, ``yaw_ddot``; the closest one suggested), or a value
        used that is not 3 (the yaws: 1) finite real numbers.
    """
    if yaw_near is not None and not (isinstance(yaw_near, numbers.Real) and math.isfinite(yaw_near)):
        raise ConfigError(f"yaw_near = {quote(yaw_near)}: must be a finite number (rad)")
    r = _reference(flat_output, yaw_near)
    # the norm is also infinite when it overflows: then the closer look passes
    if not math.isfinite(_norm(r)):
        _check_flat(flat_output, r)
    return r


def _check_flat(flat_output: Mapping[str, Any], r: np.ndarray) -> None:
    """A ConfigError naming the flat output of `r` that is not finite, if any."""
    for key, lo, hi in _FLAT_SLOTS:
        if not np.isfinite(r[lo:hi]).all():
            raise _refused(_FLAT_NAMES[key], flat_output[key])


def _reference(flat_output: Mapping[str, Any], yaw_near: float | None) -> np.ndarray:
    _mapping(flat_output, "flat_output", "flat-output dict ('x', 'x_dot', …, 'yaw', …)")
    if not flat_output.keys() <= _FLAT_SET:
        raise _unknown_flat(flat_output)
    r = np.empty(12)
    r[0:3] = _flat(flat_output, "x", 3)
    r[3:6] = _flat(flat_output, "x_dot", 3)
    r[6:9] = _flat(flat_output, "x_ddot", 3)
    r[9] = _flat(flat_output, "yaw", 1)[0]
    r[10] = _flat(flat_output, "yaw_dot", 1)[0]
    r[11] = _flat(flat_output, "yaw_ddot", 1)[0]
    # no turn of the yaw or of the state's ψ is nearest a yaw that is not finite; the
    # other numbers are the controller's to check
    if not math.isfinite(r[9]):
        raise _refused("flat_output['yaw']", flat_output["yaw"])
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

        Raises
        ------
        ftsc.ConfigError
            Naming the argument or key, its value and the rule: a `t` that is not a
            finite number; a `state` without ``'x'``, ``'v'``, ``'q'`` or ``'w'``,
            with one that is not 3 finite real numbers (``'q'``: 4, of nonzero
            norm), a position or velocity beyond ±1e12 (where ftsc's plant stops a
            vehicle, docs/semantics.md §21) or Euler-angle rates beyond it (``θ``
            at ±π/2), rotor speeds (when read) not 4 finite numbers in [0, 1e12];
            a `flat_output` as :func:`reference` refuses it. The controller is
            then unchanged.
        ftsc.DivergenceError
            When the command comes out not finite (:meth:`ftsc.Controller.step`);
            :meth:`reset` before the next call.
        """
        t = _seconds(t)
        if self._t is not None and t == self._t and self._out is not None:
            return {k: np.copy(v) for k, v in self._out.items()}
        fresh = self._ctrl is None or self._t is None or t < self._t
        r = _reference(flat_output, None if fresh else self._yaw_ref)
        x = _state(state, r[9] if fresh else self._psi)
        w = None
        if self._lags and self._measured and "rotor_speeds" in state:
            w = _floats(state["rotor_speeds"], "state['rotor_speeds']", 4)[self._order]
        # a new run's controller replaces the old one only once it has stepped
        ctrl = self._ctrl
        try:
            if fresh:
                ctrl = Controller(self._scenario.replace({"reference": _tangent_reference(r, t)}))
                ctrl.reset(x, t)
            assert ctrl is not None
            cmd = ctrl.step(t, x, reference=r, rotor_speed=w)
        except ConfigError:
            # the controller checks the numbers (finite, within its range) and names
            # them by its own state, reference and rotor order: say it in RotorPy's
            _explain(state, x, w is not None)
            _check_flat(flat_output, r)
            raise
        self._ctrl = ctrl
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
    — at ``t`` (rounded to the step `dt`, and at least one step: ``update(0)`` is
    the wind at ``t = dt``, not the generator's first sample at 0). The wind does
    not depend on `position` (frozen turbulence at ``turbulence.airspeed``).
    RotorPy's own ``DrydenGust`` is not the standard's (docs/rotorpy.md); this one
    is.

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

        Raises
        ------
        ftsc.ConfigError
            For a `t` that is not a finite number.
        """
        k = max(1, round(_seconds(t) / self._dt))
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
    if not isinstance(run, Mapping):
        raise ConfigError(f"run = {quote(run)}: give what RotorPy's Environment.run() returns (a dict)")
    # what Environment.run() returns, and what is read of it
    missing = [k for k in ("time", "state", "control", "flat") if k not in run]
    if missing:
        raise ConfigError(
            f"run: no {', '.join(repr(k) for k in missing)}: give what RotorPy's Environment.run() returns "
            f"(time, state, control, flat, …; this one has {sorted(map(str, run))})"
        )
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
