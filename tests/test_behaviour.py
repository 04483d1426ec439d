"""The paper's closed-loop behaviour (docs/semantics.md §10) and the observer's theory."""

from __future__ import annotations

import numpy as np

import ftsc


def test_case1_settles_within_2cm_and_yaw_converges(paper_runs):
    r = paper_runs["case1"]
    after = r.t >= 3.0
    assert np.max(np.abs(r.position[after] - 2.0)) < 0.02
    assert abs(r.attitude[-1, 2] - 0.5) < 1e-3
    assert np.max(np.abs(r.attitude[r.t >= 5.0, 2] - 0.5)) < 0.01


def test_case1_tsmc_also_converges(paper_runs):
    r = paper_runs["case1-tsmc"]
    assert np.max(np.abs(r.position[-1] - 2.0)) < 0.01


def test_case2_without_do_keeps_a_steady_x_offset(paper_runs):
    r = paper_runs["case2"]
    late = r.t >= 6.0
    offset = r.position[late, 0] - 2.0
    # the constant 2 m/s² disturbance against the position FTSC: e_x → about 0.24 m
    assert 0.22 < offset.mean() < 0.26
    assert np.ptp(offset) < 0.02


def test_case2_with_do_rejects_the_disturbance(paper_runs):
    r = paper_runs["case2-do"]
    late = r.t >= 6.0
    worst = np.max(np.abs(r.position[late] - 2.0), axis=0)
    assert np.all(worst < 0.05), worst
    # and it is much better than without the observer on every disturbed axis
    without = np.max(np.abs(paper_runs["case2"].position[late] - 2.0), axis=0)
    assert np.all(worst < without)


def test_do_estimate_tracks_the_disturbance_with_first_order_lag(paper_runs):
    # D̂ obeys dD̂/dt = k_d (D − D̂) exactly (docs/semantics.md §8): a sinusoid A sin ωt is tracked
    # with an error of amplitude ωA/√(k_d² + ω²), a constant with no error.
    r = paper_runs["case2-do"]
    kd = 50.0
    late = r.t >= 6.0
    err = r.disturbance[late, :3] - r.disturbance_estimate[late, :3]
    assert np.max(np.abs(err[:, 0])) < 1e-6
    for axis, (amp, w) in ((1, (4.0, 5.0)), (2, (3.0, 4.0))):
        want = w * amp / np.hypot(kd, w)
        got = np.max(np.abs(err[:, axis]))
        assert abs(got - want) < 0.01 * want, (axis, got, want)
    # the estimate is zero before the disturbance starts, and so is D̂ at t = 0
    assert np.max(np.abs(r.disturbance_estimate[r.t < 2.9, :3])) < 1e-6
    assert np.all(r.disturbance_estimate[0] == 0.0)


def test_disabled_observer_estimates_nothing(paper_runs):
    assert np.all(paper_runs["case2"].disturbance_estimate == 0.0)


def test_recorded_signals_are_consistent(paper_runs):
    r = paper_runs["case2-do"]
    assert r.t[0] == 0.0 and r.t[-1] == 10.0 and len(r) == 10_001
    np.testing.assert_allclose(np.diff(r.t), 1e-3, rtol=1e-9)
    # applied thrust and torques equal (6) of the recorded rotor speeds where ω² > 0
    v = r.scenario["vehicle"]
    w2 = r.rotor_speed**2
    ok = np.all(r.rotor_speed > 0, axis=1)
    np.testing.assert_allclose(r.thrust[ok], v["kF"] * w2[ok].sum(axis=1), rtol=1e-9)
    np.testing.assert_allclose(r.torque[ok, 0], v["kF"] * v["L"] * (w2[ok, 1] - w2[ok, 3]), atol=1e-9)
    # s recorded is (21) of the recorded errors
    e = r.error
    g = r.scenario["controller.position"]
    s = np.gradient(e[:, 0], r.t) + g["alpha"] * e[:, 0] + g["beta"] * np.sign(e[:, 0]) * np.abs(e[:, 0]) ** g["gamma"]
    assert np.max(np.abs(s[5:-5] - r.sliding[5:-5, 0])) < 1e-3


def test_record_every_decimates_without_changing_the_run():
    full = ftsc.simulate("case1", simulation__duration=2.0)
    every = ftsc.simulate("case1", simulation__duration=2.0, simulation__record_every=10)
    assert len(every) == 201
    np.testing.assert_array_equal(every.data, full.data[::10])
    # chattering is over every step, so it does not depend on the recording
    np.testing.assert_array_equal(every.metrics["chattering"], full.metrics["chattering"])


def test_same_scenario_gives_bit_identical_results():
    a = ftsc.simulate("case2-do")
    b = ftsc.simulate(ftsc.Scenario.builtin("case2-do").to_dict())
    assert a.data.tobytes() == b.data.tobytes()


def test_pid_baseline_settles(paper_runs):
    r = ftsc.simulate("case1-pid")
    assert np.max(np.abs(r.position[r.t >= 6.0] - 2.0)) < 0.02
    assert np.nanmax(r.metrics["overshoot"][:3]) < 0.02
