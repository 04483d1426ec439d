"""SimResult: shapes, labels, pandas, save/load, and divergence reporting."""

from __future__ import annotations

import numpy as np
import pytest

import ftsc


def test_shapes_and_labels(paper_runs):
    r = paper_runs["case2-do"]
    n = len(r)
    widths = dict(ftsc.SIGNALS)
    for name, width in ftsc.SIGNALS:
        arr = getattr(r, name)
        assert arr.shape == ((n,) if width == 1 else (n, width)), name
        assert len(r.labels[name]) == width
        assert not arr.flags.writeable
    assert widths["rotor_speed"] == 4 and r.error.shape == (n, 6)
    assert set(r.metrics) == {"IAE", "ISE", "ITAE", "final_error", "overshoot", "settling_time", "effort", "chattering"}
    assert all(v.shape == (6,) for v in r.metrics.values())
    assert r.success and r.message == "ok" and r.steps == 10_000
    assert "case2-do" in repr(r)


def test_to_pandas(paper_runs):
    r = paper_runs["case1"]
    df = r.to_pandas()
    assert df.index.name == "t" and len(df) == len(r)
    np.testing.assert_array_equal(df["position.z"].to_numpy(), r.position[:, 2])
    np.testing.assert_array_equal(df["attitude.psi"].to_numpy(), r.attitude[:, 2])
    np.testing.assert_array_equal(df["rotor_speed.4"].to_numpy(), r.rotor_speed[:, 3])
    np.testing.assert_array_equal(df["sliding.theta"].to_numpy(), r.sliding[:, 4])
    assert df.shape[1] == 47
    m = r.metrics_table().to_pandas()
    assert m.loc["IAE"].iloc[0] == r.metrics["IAE"][0]


def test_metrics_table(paper_runs):
    r = paper_runs["case2"]
    tab = r.metrics_table()
    assert tab.index == ("IAE", "ISE", "ITAE", "final_error", "overshoot", "settling_time", "effort", "chattering")
    assert tab.columns == ("x/Ux", "y/Uy", "z/Uz", "phi/tau_x", "theta/tau_y", "psi/tau_z")
    assert tab["ITAE", "y/Uy"] == r.metrics["ITAE"][1]
    assert tab["chattering", "psi/tau_z"] == r.metrics["chattering"][5]


def test_save_load_round_trip_and_rerun(tmp_path, paper_runs):
    r = paper_runs["case2-do"]
    path = r.save(tmp_path / "run")
    assert path.suffix == ".npz"
    back = ftsc.load(path)
    assert back.data.tobytes() == r.data.tobytes()
    assert back.scenario == r.scenario
    assert back.success and back.steps == r.steps
    for k, v in r.metrics.items():
        np.testing.assert_array_equal(back.metrics[k], v)
    # the file holds the scenario, so the result can be re-run bit for bit
    assert ftsc.simulate(back.scenario).data.tobytes() == r.data.tobytes()


def test_divergence_stops_with_time_state_and_partial_result():
    with pytest.raises(ftsc.DivergenceError) as info:
        ftsc.simulate("case1", controller__attitude__kn=1e6)
    e = info.value
    assert 0.0 < e.t < 1.0
    assert "diverged at t = " in str(e) and "reduce dt" in str(e)
    assert e.state.shape == (12,) and not np.all(np.abs(e.state) <= 1e12)
    res = e.result
    assert isinstance(res, ftsc.SimResult) and not res.success
    assert res.message == str(e)
    assert len(res) > 0 and res.t[-1] < e.t
    assert np.all(np.isfinite(res.position))
    assert isinstance(e, RuntimeError)


def test_plot_overview_is_a_figure(paper_runs):
    fig = paper_runs["case1"].plot()
    assert len(fig.axes) >= 4
    for ax in fig.axes:
        assert ax.get_xlabel() or ax.get_ylabel()


def test_tilt_and_a_flip_in_the_display():
    # tilt = arccos(cos φ cos θ): 0 level, 90° on its side; a flip shows in repr
    res = ftsc.simulate("case1", {"initial.attitude": [1.0, 0.0, 0.0], "simulation.duration": 2.0})
    phi, theta = res.attitude[:, 0], res.attitude[:, 1]
    np.testing.assert_allclose(np.cos(np.radians(res.tilt)), np.cos(phi) * np.cos(theta), rtol=0, atol=1e-12)
    assert res.tilt[0] == pytest.approx(np.degrees(1.0)) and round(res.max_tilt) == 110
    assert "ok, flipped (tilt up to 110°)" in repr(res) and "flipped" in res._repr_html_()
    level = ftsc.simulate("case1", simulation__duration=1.0)
    assert level.max_tilt < 90 and "flipped" not in repr(level)
