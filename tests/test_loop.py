"""The loop opened (docs/loop.md): ``ftsc.Controller`` and ``ftsc.Plant`` stepped
by a Python loop at the control rate reproduce ``ftsc.simulate()`` of the same
scenario in sampled mode bit for bit (simulate is the core's own closed loop,
independent of the stepping path), for single vehicles and for ``n`` at once;
bad arguments are named and change nothing; the conventions of docs/loop.md
(shapes, rotor layout, frames) hold against hand formulas and physics."""

from __future__ import annotations

import collections
import math
import warnings

import numpy as np
import pytest

import ftsc

# --- the contract -------------------------------------------------------------------


def sampled(name: str, rate: float, duration: float, **changes) -> ftsc.Scenario:
    over = {"simulation.control_rate": rate, "simulation.duration": duration}
    over.update({k.replace("__", "."): v for k, v in changes.items()})
    return ftsc.Scenario.builtin(name).replace(over)


def noisy_windy(duration: float = 2.0) -> ftsc.Scenario:
    """Rigid body, drag, lagging saturated rotors, mean wind with moderate Dryden
    turbulence, random forces and torques, sensor noise and bias."""
    return sampled(
        "hover-wind",
        500.0,
        duration,
        random_disturbance__sigma=[0.1, 0.1, 0.0, 0.2, 0.2, 0.0],
        sensors__noise__position=[0.002] * 3,
        sensors__noise__attitude=[1e-3] * 3,
        sensors__noise__velocity=[0.01] * 3,
        sensors__bias__attitude_rate=[0.001, 0.0, -0.002],
        simulation__seed=11,
    )


class Looped:
    """Per control update ``j``: the plant's true state before the step, the
    command, what it applied and the disturbance then (all ``(n, …)``)."""

    def __init__(self):
        self.state, self.commands, self.applied, self.disturbance = [], [], [], []


def run_loop(plant: ftsc.Plant, ctrl: ftsc.Controller, updates: int, before_step=None) -> Looped:
    """The loop of docs/loop.md: reset both as simulate does, then once per control
    period read the sensors, step the controller, step the plant."""
    n = plant.n
    init = ctrl.reset(plant.state)
    plant.reset(rotor_speed=init.rotor_speed)
    out = Looped()
    for j in range(updates):
        cmd = ctrl.step(plant.t, plant.measured, rotor_speed=plant.rotor_speed)
        out.state.append(np.reshape(plant.state, (n, 12)))
        out.commands.append(cmd.arrays())
        out.applied.append({k: np.reshape(v, (n, -1)) for k, v in plant.applied(cmd).items()})
        out.disturbance.append(np.reshape(plant.disturbance, (n, 6)))
        if before_step is not None:
            before_step(j, plant, ctrl, cmd)
        plant.step(cmd)
    return out


def updates_of(sc: ftsc.Scenario) -> int:
    every = round(1.0 / (sc["simulation.control_rate"] * sc["simulation.dt"]))
    return round(sc["simulation.duration"] / sc["simulation.dt"]) // every


def assert_same_as_simulate(sc: ftsc.Scenario, looped: Looped, vehicle: int = 0) -> None:
    """Vehicle `vehicle` of the loop against ``simulate(sc)``, bit for bit, at every
    control instant: true state, controller signals, applied wrench and rotor
    speeds, disturbance."""
    res = ftsc.simulate(sc)
    every = round(1.0 / (sc["simulation.control_rate"] * sc["simulation.dt"]))
    random_inputs = any(s > 0 for s in sc["random_disturbance.sigma"])
    for j, state in enumerate(looped.state):
        k = j * every
        want = np.concatenate([res.position[k], res.attitude[k], res.velocity[k], res.attitude_rate[k]])
        np.testing.assert_array_equal(state[vehicle], want, err_msg=f"{sc.name}: state at update {j}")
        cmd = looped.commands[j]
        for name in ("virtual_control", "disturbance_estimate", "sliding", "attitude_ref"):
            np.testing.assert_array_equal(cmd[name][vehicle], getattr(res, name)[k], err_msg=f"{name}, update {j}")
        applied = looped.applied[j]
        for name in ("thrust", "torque", "rotor_speed"):
            np.testing.assert_array_equal(
                applied[name][vehicle].reshape(-1), np.reshape(getattr(res, name)[k], -1), err_msg=f"{name}, {j}"
            )
        # the plant reports the random inputs as interpolated at the end of the
        # last step (to rounding what simulate records at the start of the next),
        # and at the reset their first sample, exactly simulate's (docs/loop.md)
        d = looped.disturbance[j][vehicle]
        if not random_inputs or j == 0:
            np.testing.assert_array_equal(d, res.disturbance[k], err_msg=f"d, update {j}")
        else:
            np.testing.assert_allclose(d, res.disturbance[k], rtol=0, atol=1e-13, err_msg=f"d, update {j}")


def _pid_with_integral() -> ftsc.Scenario:
    return sampled("case1-pid", 200.0, 2.0, controller__position__ki=0.5, controller__attitude__ki=2.0)


CASES = {
    # paper plant (4)
    "case2-do: disturbance, both observers, 500 Hz": lambda: sampled("case2-do", 500.0, 4.0),
    "case1: no observers, 1 kHz": lambda: sampled("case1", 1000.0, 1.0),
    "case1-pid: integral states, 200 Hz": _pid_with_integral,
    "case1-tsmc: saturation, 1 kHz": lambda: sampled(
        "case1-tsmc", 1000.0, 1.0, actuators__saturation=True, actuators__omega_max=900.0
    ),
    "case2-do: mass and rotor mismatch": lambda: sampled("case2-do", 500.0, 4.0, plant__m=0.7, plant__kF=2.2e-6),
    # rigid body
    "hover-wind: lag, saturation, wind, turbulence, random inputs, sensors": noisy_windy,
    "helix: lag, saturation, observers, moving reference, 500 Hz": lambda: sampled("helix", 500.0, 3.0),
    "helix: 100 Hz": lambda: sampled("helix", 100.0, 3.0),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_python_loop_reproduces_sampled_simulate_bit_for_bit(case):
    sc = CASES[case]()
    looped = run_loop(ftsc.Plant(sc), ftsc.Controller(sc), updates_of(sc))
    assert len(looped.state) == updates_of(sc) > 50
    assert_same_as_simulate(sc, looped)


@pytest.mark.parametrize("threads", [1, 2])
def test_n_vehicles_at_once_equal_single_vehicles(threads):
    # 11 vehicles (a block of eight and a padded one): masses, gains, starts, seeds
    # differ; on one thread or with the blocks spread over two
    base = noisy_windy(duration=0.5)
    scs = [
        base.replace(
            {
                "simulation.seed": 100 + i,
                "plant.m": 0.6 + 0.01 * i,
                "controller.position.alpha": 1.5 + 0.05 * i,
                "initial.position": [0.1 * i, 0.0, 2.0],
            }
        )
        for i in range(11)
    ]
    plant, ctrl = ftsc.Plant(scs, threads=threads), ftsc.Controller(scs, threads=threads)
    assert plant.threads == ctrl.threads == threads
    looped = run_loop(plant, ctrl, updates_of(base))
    assert looped.state[0].shape == (11, 12)
    for i, sc in enumerate(scs):
        assert_same_as_simulate(sc, looped, vehicle=i)


def test_vehicles_of_other_lengths_and_recordings_share_a_stepper():
    # a loop's length and recording are its caller's, not the scenario's, so
    # vehicles may differ in them (a Monte Carlo block may not)
    base = noisy_windy(duration=0.5)
    other = base.replace({"simulation.duration": 3.0, "simulation.record_every": 7, "plant.m": 0.65})
    looped = run_loop(ftsc.Plant([base, other]), ftsc.Controller([base, other]), updates_of(base))
    for i, sc in enumerate((base, other)):
        assert_same_as_simulate(sc.replace({"simulation.duration": 0.5, "simulation.record_every": 1}), looped, i)
    # any sequence of scenarios but a string is one per vehicle
    assert ftsc.Plant(collections.deque([base, other])).n == 2
    # the rest of the structure is still one for all
    for bad in ({"simulation.dt": 5e-4}, {"simulation.control_rate": 250.0}, {"actuators.time_constant": 0.0}):
        for make in (ftsc.Plant, ftsc.Controller):
            with pytest.raises(ftsc.ConfigError, match=r"^vehicle 1 = .*must have the structure of vehicle 0"):
                make([base, base.replace(bad)])


def test_n_copies_of_one_scenario_take_seed_plus_i():
    sc = noisy_windy(duration=0.3)
    plant = ftsc.Plant(sc, n=3, seed=40)
    np.testing.assert_array_equal(plant.seeds, [40, 41, 42])
    looped = run_loop(plant, ftsc.Controller(sc, n=3), updates_of(sc))
    for i in range(3):
        assert_same_as_simulate(sc.replace({"simulation.seed": 40 + i}), looped, vehicle=i)
    # by default vehicle i gets the scenario's seed + i; a list keeps its own seeds
    np.testing.assert_array_equal(ftsc.Plant(sc, n=2).seeds, [11, 12])
    np.testing.assert_array_equal(ftsc.Plant([sc, sc]).seeds, [11, 11])
    np.testing.assert_array_equal(ftsc.Plant(sc, n=2, seed=[5, 3]).seeds, [5, 3])
    for bad in ([1, 2, 3], 1.5, [1, "2"], -1, 2**53):
        with pytest.raises(ftsc.ConfigError, match="seed"):
            ftsc.Plant(sc, n=2, seed=bad)


def test_a_continuous_scenario_stepped_at_a_rate_is_that_rate_sampled():
    # an interval that is not the scenario's period is discretised for its length:
    # stepping a continuous scenario every 2 ms is the scenario sampled at 500 Hz
    sc = noisy_windy(duration=1.0)
    continuous = sc.replace({"simulation.control_rate": 0.0})
    plant, ctrl = ftsc.Plant(continuous), ftsc.Controller(continuous)
    assert ctrl.period is None and plant.period == plant.dt
    init = ctrl.reset(plant.state)
    plant.reset(rotor_speed=init.rotor_speed)
    looped = Looped()
    for _ in range(updates_of(sc)):
        cmd = ctrl.step(plant.t, plant.measured, rotor_speed=plant.rotor_speed)
        looped.state.append(plant.state.reshape(1, 12))
        looped.commands.append(cmd.arrays())
        looped.applied.append({k: np.reshape(v, (1, -1)) for k, v in plant.applied(cmd).items()})
        looped.disturbance.append(plant.disturbance.reshape(1, 6))
        plant.step(cmd, duration=0.002)
    assert_same_as_simulate(sc, looped)


def test_an_explicit_reference_equal_to_the_scenarios_gives_the_same_commands():
    sc = sampled("case2-do", 500.0, 1.0)
    # the constant reference of case2-do: P_d = [2, 2, 2], ψ_d = 0.5, derivatives 0
    ref = np.array([2.0, 2.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0])
    plant, ctrl = ftsc.Plant(sc), ftsc.Controller(sc)
    init = ctrl.reset(plant.state)
    plant.reset(rotor_speed=init.rotor_speed)
    looped = Looped()
    for _ in range(updates_of(sc)):
        cmd = ctrl.step(plant.t, plant.measured, reference=ref)
        looped.state.append(plant.state.reshape(1, 12))
        looped.commands.append(cmd.arrays())
        looped.applied.append({k: np.reshape(v, (1, -1)) for k, v in plant.applied(cmd).items()})
        looped.disturbance.append(plant.disturbance.reshape(1, 6))
        plant.step(cmd)
    assert_same_as_simulate(sc, looped)


def test_bad_arguments_are_named_and_change_nothing():
    # in the middle of the loop every bad call raises, naming its argument; the
    # loop then goes on and still equals simulate bit for bit
    sc = noisy_windy(duration=0.4)
    seen = []

    def bad_calls(j, plant, ctrl, cmd):
        if j != 5:
            return
        y, t, w = plant.measured, plant.t, plant.rotor_speed
        nan = y.copy()
        nan[4] = np.nan
        far = y.copy()
        far[2] = 1e13
        fast = w.copy()
        fast[3] = 1e13
        ctrl_calls = [
            ("state", lambda: ctrl.step(t + 0.002, y[:6])),
            ("state", lambda: ctrl.step(t + 0.002, y.reshape(2, 6))),
            ("state", lambda: ctrl.step(t + 0.002, [[1.0] * 12] * 2)),
            (r"state\[0\]\[4\] = NaN", lambda: ctrl.step(t + 0.002, nan)),
            ("t = ", lambda: ctrl.step(t, y)),
            ("t = ", lambda: ctrl.step(t - 0.002, y)),
            ("t = ", lambda: ctrl.step(math.inf, y)),
            ("t = ", lambda: ctrl.step("later", y)),
            ("reference", lambda: ctrl.step(t + 0.002, y, reference=np.zeros(11))),
            ("reference", lambda: ctrl.step(t + 0.002, y, reference=np.full(12, np.nan))),
            (r"rotor_speed\[0\]\[1\] = -1", lambda: ctrl.step(t + 0.002, y, rotor_speed=[1.0, -1.0, 1.0, 1.0])),
            ("rotor_speed", lambda: ctrl.step(t + 0.002, y, rotor_speed=w[:3])),
            ("state", lambda: ctrl.reset(y[:11])),
            (r"state\[0\]\[2\] = 10000000000000: must be within", lambda: ctrl.step(t + 0.002, far)),
            (r"state\[0\]\[2\] = 10000000000000: must be within", lambda: ctrl.reset(far)),
            (
                r"rotor_speed\[0\]\[3\] = 10000000000000: must be within",
                lambda: ctrl.step(t + 0.002, y, rotor_speed=fast),
            ),
            ("state = .*complex", lambda: ctrl.step(t + 0.002, y.astype(complex))),
            ("rotor_speed = .*complex", lambda: ctrl.step(t + 0.002, y, rotor_speed=w + 0j)),
        ]
        plant_calls = [
            ("duration", lambda: plant.step(cmd, duration=0.0015)),
            ("duration", lambda: plant.step(cmd, duration=0.0)),
            ("duration", lambda: plant.step(cmd, duration=-0.002)),
            ("duration", lambda: plant.step(cmd, duration=math.nan)),
            ("exactly one", lambda: plant.step()),
            ("exactly one", lambda: plant.step(cmd, rotor_speed=w)),
            ("go together", lambda: plant.step(thrust=6.0)),
            ("rotor_speed", lambda: plant.step(rotor_speed=[1.0, math.nan, 1.0, 1.0])),
            ("rotor_speed", lambda: plant.step(rotor_speed=[1.0, -1.0, 1.0, 1.0])),
            ("rotor_speed", lambda: plant.step(rotor_speed=np.ones((2, 4)))),
            ("torque", lambda: plant.step(thrust=6.0, torque=[0.0, 0.0])),
            ("command", lambda: plant.step({"thrust": 6.0})),
            ("command", lambda: plant.step(ftsc.Controller(sc, n=2).reset(np.zeros((2, 12))))),
            ("state", lambda: plant.reset(state=np.zeros(13))),
            ("rotor_speed", lambda: plant.reset(rotor_speed=-np.ones(4))),
            ("rotor_speed = .*complex", lambda: plant.step(rotor_speed=w * (1 + 1e-3j))),
            ("thrust = .*complex", lambda: plant.step(thrust=6.0 + 0j, torque=[0.0, 0.0, 0.0])),
            ("state = .*complex", lambda: plant.reset(state=y + 0j)),
        ]
        for match, call in ctrl_calls + plant_calls:
            with pytest.raises(ftsc.ConfigError, match=match):
                call()
            seen.append(match)
        assert plant.t == t and ctrl.t == t

    looped = run_loop(ftsc.Plant(sc), ftsc.Controller(sc), updates_of(sc), before_step=bad_calls)
    assert len(seen) == 36
    assert_same_as_simulate(sc, looped)


def test_step_before_reset_and_a_first_step_before_the_reset_time():
    sc = sampled("case1", 500.0, 1.0)
    ctrl = ftsc.Controller(sc)
    with pytest.raises(ftsc.ConfigError, match="reset"):
        ctrl.step(0.0, np.zeros(12))
    ctrl.reset(np.zeros(12), t=1.0)
    with pytest.raises(ftsc.ConfigError, match="t0 = 1"):
        ctrl.step(0.5, np.zeros(12))
    assert ctrl.step(1.0, np.zeros(12)).t == 1.0


def test_a_state_beyond_the_divergence_limit_is_refused():
    """The plant stops a vehicle past |x| = 1e12 (docs/semantics.md §21); the
    controller refuses a state (or measured rotor speed) past it, naming the
    element, rather than command 0 rad/s from then on."""
    sc = sampled("case2-do", 500.0, 1.0)
    ctrl = ftsc.Controller(sc)
    x = np.zeros(12)
    with pytest.raises(ftsc.ConfigError, match=r"^state\[0\]\[0\] = 1e300: must be within ±1e12, the range"):
        ctrl.reset(np.full(12, 1e300))
    assert ctrl.t is None
    ctrl.reset(x)
    edge = np.full(12, 1e12)  # the limit itself is in range, as for the plant
    ctrl.step(0.0, edge)
    beyond = edge.copy()
    beyond[7] = np.nextafter(1e12, np.inf)
    with pytest.raises(ftsc.ConfigError, match=r"^state\[0\]\[7\] = 1000000000000\.0001: must be within"):
        ctrl.step(0.002, beyond)
    assert ctrl.t == 0.0
    with pytest.raises(ftsc.ConfigError, match=r"^state\[0\]\[4\] = -1e300"):
        ctrl.step(0.002, np.r_[0.0, 0, 0, 0, -1e300, 0, 0, 0, 0, 0, 0, 0])
    # n vehicles: the row and column of the first one out of range
    many = ftsc.Controller(sc, n=3)
    y = np.zeros((3, 12))
    y[2, 9] = -5e12
    with pytest.raises(ftsc.ConfigError, match=r"^state\[2\]\[9\] = -5000000000000: "):
        many.reset(y)
    # the rotors' speeds are part of the plant's state when they lag
    lagging = ftsc.Controller(sampled("helix", 500.0, 1.0))
    lagging.reset(x)
    with pytest.raises(ftsc.ConfigError, match=r"^rotor_speed\[0\]\[1\] = 1e200: must be within"):
        lagging.step(0.0, x, rotor_speed=[0.0, 1e200, 0.0, 0.0])


@pytest.mark.parametrize("saturation", [False, True])
def test_a_command_that_is_not_finite_raises_instead_of_zero_rotor_speeds(saturation):
    """An interval far beyond what the discretisations resolve (1e200 s) makes the
    command NaN; the core reports its rotor speeds as sqrt(max(NaN, 0)) = 0 rad/s,
    so the controller raises rather than hand out motors off."""
    sc = sampled("case2-do", 500.0, 1.0, actuators__saturation=saturation)
    ctrl = ftsc.Controller(sc, n=2)
    x = np.zeros((2, 12))
    ctrl.reset(x)
    ctrl.step(0.0, x)
    with pytest.raises(ftsc.DivergenceError, match=r"not finite \(rotor_speed_squared = \[nan.*reset\(\)") as got:
        ctrl.step(1e200, x)
    err = got.value
    assert err.t == 1e200 and err.vehicles == [0, 1]
    np.testing.assert_array_equal(err.state, x[0])
    assert ctrl.t == 1e200  # the core has taken the step: only a reset starts over
    with pytest.raises(ftsc.DivergenceError):
        ctrl.step(1e200 * 1.5, x)
    cmd = ctrl.reset(x)
    assert np.isfinite(cmd.rotor_speed_squared).all() and (cmd.rotor_speed > 0).all()
    # one vehicle, given without the vehicle axis
    one = ftsc.Controller(sc)
    one.reset(x[0])
    one.step(0.0, x[0])
    with pytest.raises(ftsc.DivergenceError, match=r"^the vehicle: the command at t = 1e\+200 s is not finite") as got:
        one.step(1e200, x[0])
    assert got.value.vehicles == [0] and got.value.state.shape == (12,)


def test_complex_arrays_are_refused_not_cut_to_their_real_part():
    sc = sampled("case1", 500.0, 1.0)
    ctrl, plant = ftsc.Controller(sc), ftsc.Plant(sc)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no ComplexWarning: refused before any cast
        with pytest.raises(ftsc.ConfigError, match=r"^state = .*: must be real numbers, not complex"):
            ctrl.reset(np.zeros(12, dtype=complex))
        ctrl.reset(np.zeros(12))
        with pytest.raises(ftsc.ConfigError, match=r"^reference = .*complex"):
            ctrl.step(0.0, np.zeros(12), reference=[0j] * 12)
        with pytest.raises(ftsc.ConfigError, match=r"^thrust = \(6\+0j\): must be real numbers"):
            plant.step(thrust=6 + 0j, torque=[0.0, 0.0, 0.0])
        with pytest.raises(ftsc.ConfigError, match=r"^torque = .*complex"):
            plant.step(thrust=6.0, torque=np.zeros(3, dtype=np.complex64))
    assert plant.t == 0.0


def test_what_the_plant_reports_right_after_a_reset():
    """docs/loop.md, "The plant": the reset's rotor speeds are held with no
    commanded wrench; thrust and torque are (6) of them, except where the wrench
    passes through; the disturbance and the wind are their values at t = 0, the
    generators' first samples."""
    sc = noisy_windy(duration=0.1)  # lag, saturation, wind and turbulence, random inputs
    res = ftsc.simulate(sc)
    plant, ctrl = ftsc.Plant(sc), ftsc.Controller(sc)
    init = ctrl.reset(plant.state)
    plant.reset(rotor_speed=init.rotor_speed)
    for name in ("rotor_speed", "thrust", "torque", "disturbance"):
        np.testing.assert_array_equal(np.reshape(getattr(plant, name), -1), np.reshape(getattr(res, name)[0], -1))
    assert np.abs(plant.disturbance[[0, 1, 3, 4]]).min() > 0  # the random part is sampled, not zero
    wind = plant.wind
    assert np.abs(wind - sc["wind.mean"]).min() > 0  # so is the turbulence
    plant.step(init)
    plant.reset(rotor_speed=init.rotor_speed)
    np.testing.assert_array_equal(plant.wind, wind)  # the same first sample at each reset

    # the default reset holds the hover speeds sqrt(m g / (4 kF)): thrust m g, no torque
    for lag in (0.03, 0.0):
        hover = ftsc.Plant(sampled("hover-wind", 100.0, 1.0, actuators__time_constant=lag))
        hover.reset()
        v = hover.scenario["vehicle"]
        np.testing.assert_allclose(hover.rotor_speed, math.sqrt(v["m"] * v["g"] / (4 * v["kF"])), rtol=1e-15)
        assert hover.thrust == pytest.approx(v["m"] * v["g"], rel=1e-14)
        np.testing.assert_array_equal(hover.torque, [0.0, 0.0, 0.0])
    # a wrench that passes through (saturation and lag off, the model's rotors): 0 until a step holds one
    passing = ftsc.Plant("case1")
    passing.reset()
    assert passing.thrust == 0.0 and not passing.torque.any() and (passing.rotor_speed > 0).all()
    # the wind at t = 0 by hand: mean + A sin(φ) of a gust on from t = 0
    gust = {"amplitude": [1.0, -0.5, 0.25], "frequency": 2.0, "phase": 0.3, "t_on": 0.0}
    calm = ftsc.Plant(
        ftsc.Scenario.builtin("hover-wind").replace({"wind.turbulence.intensity": "none", "wind.gusts": [gust]})
    )
    calm.reset()
    np.testing.assert_allclose(
        calm.wind, np.array([5.0, 0.0, 0.0]) + np.array(gust["amplitude"]) * math.sin(0.3), rtol=0, atol=1e-15
    )


def test_durations_are_whole_numbers_of_dt():
    sc = sampled("case1", 100.0, 1.0)
    plant, ctrl = ftsc.Plant(sc), ftsc.Controller(sc)
    cmd = ctrl.reset(plant.state)
    assert plant.period == pytest.approx(0.01) and plant.dt == 1e-3
    plant.step(cmd)  # the control period: 10 steps
    assert plant.t == 10 * 1e-3
    plant.step(cmd, duration=3e-3 * (1 + 1e-12))  # within 1e-9 relative: 3 steps
    assert plant.t == 13 * 1e-3
    for bad in (3e-3 * (1 + 1e-6), 0.5e-3, 2.5e-3):
        with pytest.raises(ftsc.ConfigError, match="whole number of RK4 steps"):
            plant.step(cmd, duration=bad)
    assert plant.t == 13 * 1e-3
    # a continuous scenario steps one dt by default
    assert ftsc.Plant("case1").period == 1e-3


# --- divergence ---------------------------------------------------------------------


def runaway(kn: float = 1000.0) -> ftsc.Scenario:
    """Case I sampled at 100 Hz with a runaway attitude gain: simulate diverges."""
    return sampled("case1", 100.0, 1.0, controller__attitude__kn=kn)


def test_a_diverging_vehicle_raises_at_simulates_time():
    sc = runaway()
    with pytest.raises(ftsc.DivergenceError) as sim:
        ftsc.simulate(sc)
    plant, ctrl = ftsc.Plant(sc), ftsc.Controller(sc)
    ctrl.reset(plant.state)
    with pytest.raises(ftsc.DivergenceError) as got:
        for _ in range(updates_of(sc)):
            plant.step(ctrl.step(plant.t, plant.measured))
    err = got.value
    assert err.t == sim.value.t and 0 < err.t < 1.0
    assert err.vehicles == [0] and np.isfinite(err.state).all() and err.state.shape == (12,)
    assert plant.diverged and plant.diverged_at == err.t
    # the vehicle stays where it left the range
    np.testing.assert_array_equal(plant.state, err.state)
    plant.reset()
    assert not plant.diverged and np.isnan(plant.diverged_at)


def test_marked_divergence_leaves_the_other_vehicles_bit_for_bit():
    scs = [runaway(1.0), runaway(1000.0), runaway(1.0).replace({"initial.position": [0.5, 0.0, 0.0]})]
    with pytest.raises(ftsc.DivergenceError) as sim:
        ftsc.simulate(scs[1])
    plant = ftsc.Plant(scs, on_divergence="mark")
    looped = run_loop(plant, ftsc.Controller(scs), updates_of(scs[0]))
    np.testing.assert_array_equal(plant.diverged, [False, True, False])
    assert plant.diverged_at[1] == sim.value.t and np.isnan(plant.diverged_at[[0, 2]]).all()
    for i in (0, 2):
        assert_same_as_simulate(scs[i], looped, vehicle=i)
    with pytest.raises(ftsc.ConfigError, match="on_divergence"):
        ftsc.Plant(scs, on_divergence="ignore")


# --- shapes and conventions -----------------------------------------------------------


def test_shapes_follow_the_state_and_the_plant():
    sc = sampled("case2-do", 500.0, 1.0)
    one, many = ftsc.Controller(sc), ftsc.Controller(sc, n=3)
    y = ftsc.Plant(sc).state
    assert y.shape == (12,)
    c = one.reset(y)
    assert c.rotor_speed.shape == (4,) and np.ndim(c.thrust) == 0 and c.torque.shape == (3,) and c.n == 1
    c1 = one.step(0.0, y[None, :])
    assert c1.rotor_speed.shape == (1, 4) and c1.thrust.shape == (1,) and c1.sliding.shape == (1, 6)
    np.testing.assert_array_equal(c1.rotor_speed[0], c.rotor_speed)
    c3 = many.reset(np.tile(y, (3, 1)))
    assert c3.rotor_speed.shape == (3, 4) and c3.disturbance_estimate.shape == (3, 6) and c3.n == 3
    with pytest.raises(ftsc.ConfigError, match=r"\(3, 12\)"):
        many.reset(y)
    # a plant for one vehicle speaks without the vehicle axis; n > 1 or a list, with it
    assert ftsc.Plant(sc).rotor_speed.shape == (4,)
    assert ftsc.Plant([sc]).state.shape == (1, 12) and ftsc.Plant(sc, n=2).body_rates.shape == (2, 3)
    with pytest.raises(ftsc.ConfigError, match="n = 2"):
        ftsc.Controller([sc, sc, sc], n=2)
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ftsc.ConfigError, match="n = "):
            ftsc.Plant(sc, n=bad)
    for bad in (-1, 1.5, 10**6):
        with pytest.raises(ftsc.ConfigError, match="threads = "):
            ftsc.Controller(sc, threads=bad)
    # a command is read-only
    with pytest.raises(AttributeError):
        c.thrust = 1.0
    with pytest.raises(ValueError, match="read-only"):
        c.rotor_speed[0] = 1.0


def test_rotor_layout_and_signs_of_6():
    # model (4) at rest under rotor speeds: φ̈ = τx/Ix, θ̈ = τy/Iy, ψ̈ = τz/Iz with
    # τx = kF L (ω2² − ω4²), τy = kF L (ω3² − ω1²), τz = kM (ω1² − ω2² + ω3² − ω4²):
    # rotor 1 on +x, 2 on +y, 3 on −x, 4 on −y; 1 and 3 spin clockwise seen from
    # above. Each pattern below gives one torque alone, and a constant angular
    # acceleration from rest turns the angle by ½ a t² (exact for RK4).
    v = ftsc.Scenario.builtin("case1")["vehicle"]
    h2 = v["m"] * v["g"] / (4 * v["kF"])  # hover ω²
    d = 0.05 * h2
    t = 0.05
    for squares, axis, accel in [
        ([h2, h2 + d, h2, h2 - d], 0, v["kF"] * v["L"] * 2 * d / v["Ix"]),
        ([h2 - d, h2, h2 + d, h2], 1, v["kF"] * v["L"] * 2 * d / v["Iy"]),
        ([h2 + d, h2 - d, h2 + d, h2 - d], 2, v["kM"] * 4 * d / v["Iz"]),
    ]:
        plant = ftsc.Plant("case1")
        plant.reset(state=np.zeros(12))
        plant.step(rotor_speed=np.sqrt(squares), duration=t)
        angles = plant.state[3:6]
        assert accel > 0 and angles[axis] == pytest.approx(0.5 * accel * t * t, rel=1e-9)
        np.testing.assert_allclose(np.delete(angles, axis), 0.0, atol=1e-12 * angles[axis])


def test_thrust_and_torque_commands_and_frames():
    # z up: twice the hover thrust from rest climbs z = ½ g t² (RK4 is exact on it);
    # the hover thrust holds the vehicle
    v = ftsc.Scenario.builtin("case1")["vehicle"]
    plant = ftsc.Plant("case1")
    plant.reset(state=np.zeros(12))
    plant.step(thrust=2 * v["m"] * v["g"], torque=[0.0, 0.0, 0.0], duration=1.0)
    assert plant.state[2] == pytest.approx(0.5 * v["g"], rel=1e-12)
    assert plant.thrust == pytest.approx(2 * v["m"] * v["g"], rel=1e-12)
    plant.reset(state=np.zeros(12))
    plant.step(thrust=v["m"] * v["g"], torque=[0.0, 0.0, 0.0], duration=1.0)
    np.testing.assert_allclose(plant.state, 0.0, atol=1e-12)
    # the hover rotor speeds of the default reset: sqrt(m g / (4 kF))
    np.testing.assert_allclose(plant.rotor_speed, math.sqrt(v["m"] * v["g"] / (4 * v["kF"])), rtol=1e-15)


def test_body_rates_and_euler_rates_of_the_rigid_body():
    # η̇ = W(η) ω (docs/rigid-body.md): ψ̇ = (q sφ + r cφ)/cθ, θ̇ = q cφ − r sφ, φ̇ = p + ψ̇ sθ
    plant = ftsc.Plant("helix")
    x0 = np.array([2.0, 0.0, 1.0, 0.3, -0.2, 1.0, 0.0, 0.0, 0.0, 0.4, -0.3, 0.2])
    plant.reset(state=x0)
    np.testing.assert_allclose(plant.state, x0, rtol=1e-14, atol=1e-15)
    plant.step(rotor_speed=[800.0, 820.0, 810.0, 790.0], duration=0.2)
    phi, theta, _ = plant.state[3:6]
    p, q, r = plant.body_rates
    np.testing.assert_array_equal(plant.raw_state[9:12], plant.body_rates)
    psi_dot = (q * math.sin(phi) + r * math.cos(phi)) / math.cos(theta)
    want = [p + psi_dot * math.sin(theta), q * math.cos(phi) - r * math.sin(phi), psi_dot]
    np.testing.assert_allclose(plant.state[9:12], want, rtol=1e-12)


def test_the_disturbance_and_the_wind_acting_now():
    # case II's d = [2, 4 sin 5t, 3 sin 4t] from t = 3 s; a mean wind with no turbulence
    plant = ftsc.Plant("case2")
    plant.step(rotor_speed=np.full(4, 850.0), duration=3.5)
    np.testing.assert_allclose(plant.disturbance, [2.0, 4 * math.sin(17.5), 3 * math.sin(14.0), 0, 0, 0], rtol=1e-12)
    windy = ftsc.Scenario.builtin("hover-wind").replace(
        {"wind.turbulence.intensity": "none", "wind.mean": [3.0, -1.0, 0.5]}
    )
    plant = ftsc.Plant(windy, n=2)
    plant.step(rotor_speed=np.full((2, 4), 850.0))
    np.testing.assert_array_equal(plant.wind, [[3.0, -1.0, 0.5]] * 2)


@pytest.mark.parametrize("lag", [0.0, 0.03])
def test_the_rotor_speed_read_alone_is_the_inputs_rotor_speed(lag):
    """``_core.PlantStepper.rotor_speed()`` (the vector environment reads it every
    step) is ``inputs()["rotor_speed"]``: without lag the held command clamped to
    the rotors' limits (by hand), with lag the rotors' own state."""
    sc = sampled("hover-wind", 100.0, 1.0, actuators__time_constant=lag)
    plant = ftsc.Plant(sc, n=3)
    w = np.array([[0.0, 500.0, 900.0, 2000.0], [850.0, 860.0, 870.0, 880.0], [100.0, 1500.0, 99.0, 1501.0]])
    plant.step(rotor_speed=w, duration=0.05)
    core = plant._core
    got = core.rotor_speed()
    np.testing.assert_array_equal(got, core.inputs()["rotor_speed"])
    if lag == 0.0:
        lo, hi = sc["actuators.omega_min"], sc["actuators.omega_max"]
        np.testing.assert_array_equal(got, np.sqrt(np.clip(w * w, lo * lo, hi * hi)))
    else:
        assert not np.allclose(got, np.clip(w, 100.0, 1500.0))  # still spinning up or down
