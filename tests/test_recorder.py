"""Results from any loop: ``ftsc.Recorder`` over the loop of docs/loop.md records
what ``simulate`` records every control period, bit for bit, and its results have
the metrics of the core (docs/semantics.md §12) and everything a ``SimResult``
does; ``SimResult.from_arrays`` for rows recorded elsewhere."""

from __future__ import annotations

import numpy as np
import pytest

import ftsc


def sampled(name: str, rate: float, duration: float, **over) -> ftsc.Scenario:
    changes = {"simulation.control_rate": rate, "simulation.duration": duration}
    changes.update({k.replace("__", "."): v for k, v in over.items()})
    return ftsc.Scenario.builtin(name).replace(changes)


def recorded_loop(sc: ftsc.Scenario, plant=None, ctrl=None) -> ftsc.Recorder:
    """The loop of docs/loop.md with a row recorded at every control instant,
    up to and including the scenario's duration."""
    plant = plant or ftsc.Plant(sc)
    ctrl = ctrl or ftsc.Controller(plant.scenarios)
    rec = ftsc.Recorder(plant)
    init = ctrl.reset(plant.state)
    plant.reset(rotor_speed=init.rotor_speed)
    last = round(sc["simulation.duration"] / plant.dt)
    while True:
        cmd = ctrl.step(plant.t, plant.measured, rotor_speed=plant.rotor_speed)
        rec.record(plant, cmd)
        if round(plant.t / plant.dt) >= last:
            return rec
        plant.step(cmd)


def every(sc: ftsc.Scenario) -> int:
    return round(1.0 / (sc["simulation.control_rate"] * sc["simulation.dt"]))


CASES = {
    "case2-do": lambda: sampled("case2-do", 500.0, 4.0),
    "case1-tsmc, saturation": lambda: sampled(
        "case1-tsmc", 1000.0, 1.0, actuators__saturation=True, actuators__omega_max=900.0
    ),
    "case1, smoothed step": lambda: sampled("case1", 250.0, 3.0, reference__kind="step"),
    "helix": lambda: sampled("helix", 100.0, 6.0),
    "hover-wind": lambda: sampled("hover-wind", 500.0, 2.0),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_recorded_loop_is_simulate_recorded_every_control_period(case):
    sc = CASES[case]()
    res = recorded_loop(sc).result()
    sim = ftsc.simulate(sc, simulation__record_every=every(sc))
    assert res.data.shape == sim.data.shape
    # every column: t, true state, references (the reference sampled as the core
    # samples it), controller signals, applied wrench, rotor speeds, disturbance
    np.testing.assert_array_equal(res.data, sim.data)
    np.testing.assert_array_equal(res.step, sim.step)
    np.testing.assert_array_equal(res.set_point, sim.set_point)
    assert res.success and res.steps == sim.steps and res.scenario == sc
    # the metrics: those of the recorded rows, as ftsc.metrics recomputes them
    recomputed = ftsc.metrics.compute(sim, recompute=True)
    for name, values in recomputed.items():
        np.testing.assert_array_equal(res.metrics[name], values, err_msg=name)
    # and the core's, computed online while simulate ran, for all but the
    # chattering index (the core's sums over every RK4 step, not the rows)
    for name in ("IAE", "ISE", "ITAE", "effort"):
        np.testing.assert_allclose(res.metrics[name], sim.metrics[name], rtol=1e-12, err_msg=name)
    for name in ("final_error", "overshoot", "settling_time"):
        np.testing.assert_array_equal(res.metrics[name], sim.metrics[name], err_msg=name)


def test_a_result_plots_compares_converts_and_saves(tmp_path):
    sc = sampled("case2-do", 500.0, 2.0)
    res = recorded_loop(sc).result()
    fig = res.plot()
    assert fig is not None
    table = ftsc.compare({"loop": res, "simulate": ftsc.simulate(sc, simulation__record_every=every(sc))})
    np.testing.assert_array_equal(table["loop"], table["simulate"])
    df = res.to_pandas()
    np.testing.assert_array_equal(df["position.x"].to_numpy(), res.position[:, 0])
    back = ftsc.load(res.save(tmp_path / "loop.npz"))
    assert back.data.tobytes() == res.data.tobytes() and back.scenario == sc
    for name, values in res.metrics.items():
        np.testing.assert_array_equal(back.metrics[name], values)
    np.testing.assert_array_equal(back.step, res.step)


def test_n_vehicles_give_one_result_each():
    base = sampled("hover-wind", 500.0, 0.5)
    scs = [base.replace({"plant.m": 0.6 + 0.02 * i, "initial.position": [0.2 * i, 0.0, 2.0]}) for i in range(3)]
    results = recorded_loop(base, plant=ftsc.Plant(scs)).results()
    for sc, res in zip(scs, results):
        sim = ftsc.simulate(sc, simulation__record_every=every(sc))
        np.testing.assert_array_equal(res.data, sim.data)
        assert res.scenario == sc


def test_a_diverged_vehicle_stops_being_recorded():
    runaway = sampled("case1", 100.0, 1.0, controller__attitude__kn=1000.0)
    with pytest.raises(ftsc.DivergenceError) as sim:
        ftsc.simulate(runaway)
    scs = [sampled("case1", 100.0, 1.0), runaway]
    plant = ftsc.Plant(scs, on_divergence="mark")
    rec = recorded_loop(scs[0], plant=plant)
    ok, bad = rec.results()
    assert ok.success and len(ok) == 101
    assert not bad.success and f"{sim.value.t:g}" in bad.message
    # its rows stop before the divergence, as simulate's partial result does
    assert bad.t[-1] < sim.value.t and len(bad) == len(sim.value.result.t[:: every(runaway)])
    np.testing.assert_array_equal(bad.position, sim.value.result.position[:: every(runaway)])


def test_rows_of_a_loop_with_its_own_controller():
    # no ftsc command: the reference comes from the scenario, the controller's
    # signals are NaN unless given, the wrench is the plant's
    sc = sampled("helix", 100.0, 1.0)
    plant = ftsc.Plant(sc)
    rec = ftsc.Recorder(plant)
    for _ in range(50):
        rec.record(plant, virtual_control=[0.1, 0.2, 0.3])
        plant.step(rotor_speed=np.full(4, 850.0))
    res = rec.result()
    sim = ftsc.simulate(sc, simulation__record_every=every(sc))
    np.testing.assert_array_equal(res.position_ref, sim.position_ref[:50])
    np.testing.assert_array_equal(res.attitude_ref[:, 2], sim.attitude_ref[:50, 2])
    assert np.isnan(res.attitude_ref[:, :2]).all() and np.isnan(res.sliding).all()
    assert np.isnan(res.disturbance_estimate).all()
    np.testing.assert_array_equal(res.virtual_control, np.tile([0.1, 0.2, 0.3], (50, 1)))
    np.testing.assert_allclose(res.rotor_speed[1:], 850.0, rtol=0.1)  # lagging towards 850
    assert np.isfinite(res.metrics["IAE"][[0, 1, 2, 5]]).all() and np.isnan(res.metrics["IAE"][[3, 4]]).all()


def test_rows_without_a_plant_and_bad_rows():
    sc = sampled("case2-do", 500.0, 1.0)
    rec = ftsc.Recorder(sc)
    rec.record(t=0.0, state=np.zeros(12))
    rec.record(t=0.5, state=np.ones(12), thrust=6.0, torque=[0.0, 0.1, 0.0])
    res = rec.result()
    np.testing.assert_array_equal(res.position, [[0, 0, 0], [1, 1, 1]])
    np.testing.assert_array_equal(res.position_ref, [[2, 2, 2], [2, 2, 2]])
    assert res.thrust[1] == 6.0 and np.isnan(res.thrust[0])
    # the integrals by hand: the trapezoid over two rows
    np.testing.assert_allclose(res.metrics["IAE"][:3], 0.5 * 0.5 * (2.0 + 1.0))
    assert res.steps == 500
    for match, call in [
        ("after the previous row", lambda: rec.record(t=0.5, state=np.zeros(12))),
        ("unknown signal", lambda: rec.record(t=1.0, positon=np.zeros(3))),
        ("state", lambda: rec.record(t=1.0, state=np.zeros(11))),
        ("thrust", lambda: rec.record(t=1.0, thrust=[1.0, 2.0])),
        ("plant or t=", lambda: rec.record(state=np.zeros(12))),
        ("vehicle", lambda: rec.result(1)),
        ("1 vehicle", lambda: ftsc.Recorder(ftsc.Plant(sc), n=2)),
    ]:
        with pytest.raises(ftsc.ConfigError, match=match):
            call()
    assert len(rec) == 2


def test_from_arrays():
    sc = ftsc.Scenario.builtin("case1")
    t = np.linspace(0.0, 1.0, 11)
    line = np.column_stack([t, t, t])
    res = ftsc.SimResult.from_arrays(sc, {"t": t, "position": line}, position_ref=np.full((11, 3), 2.0))
    assert len(res) == 11 and np.isnan(res.attitude).all() and res.steps == 1000
    # IAE of e = t − 2 over [0, 1] by the trapezoid rule (exact for a linear e): 1.5;
    # ITAE, t |t − 2| = 2t − t²: the trapezoid rule at h = 0.1 gives 2/3 + h² f''/12
    np.testing.assert_allclose(res.metrics["IAE"][:3], 1.5, rtol=1e-14)
    np.testing.assert_allclose(res.metrics["ITAE"][:3], 2.0 / 3.0 - 0.01 * 2.0 / 12.0, rtol=1e-13)
    assert np.isnan(res.metrics["IAE"][3:]).all()  # no attitude given
    # the step from the first row to the set-point: 2 − 0
    np.testing.assert_array_equal(res.step[:3], [2.0, 2.0, 2.0])
    with pytest.raises(ValueError, match="unknown signal"):
        ftsc.SimResult.from_arrays(sc, t=t, positon=t)
    with pytest.raises(ValueError, match="increasing"):
        ftsc.SimResult.from_arrays(sc, t=t[::-1])
    with pytest.raises(ValueError, match="shape"):
        ftsc.SimResult.from_arrays(sc, t=t, position=t)
