"""Notebook and library manners (#15 item 5): the progress bar in Jupyter, the
rich and plain displays of results and scenarios (escaped), logging instead of
prints, ``ax=``/``fig=`` on every figure, xarray Datasets, and animations."""

from __future__ import annotations

import ast
import importlib.util
import io
import json
import logging
import stat
import sys
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

import ftsc
from ftsc import ConfigError, montecarlo, plot

SHORT = {"name": "short", "simulation": {"duration": 0.3}}
MASS = {"plant.m": "relative(0.1)"}


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def short_run():
    return ftsc.simulate("case2-do", simulation__duration=1.0)


@pytest.fixture(scope="module")
def batch():
    # gamma must be in (0, 1): the draws above 1 are invalid runs, so the batch has failures
    vary = {"plant.m": "relative(0.2)", "controller.position.gamma": "uniform(0.5, 1.2)"}
    return ftsc.monte_carlo(
        SHORT, 24, seed=5, vary=vary, progress=False, metrics_only=False, record_every=10, signals=None
    )


# --- the progress bar ----------------------------------------------------------------------------
def _notebook(monkeypatch, widgets: bool) -> io.StringIO:
    """A Jupyter kernel as the bar sees one, with or without ipywidgets; its
    stderr (no terminal) returned."""
    monkeypatch.setattr(montecarlo, "_in_notebook", lambda: True)
    monkeypatch.setattr(montecarlo, "_widgets", lambda: widgets)
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    return err


def test_no_bar_when_nobody_is_looking_or_when_asked(monkeypatch):
    monkeypatch.setattr(montecarlo, "_in_notebook", lambda: False)
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # redirected: no terminal
    assert montecarlo._progress(10, True) is None
    _notebook(monkeypatch, widgets=False)
    assert montecarlo._progress(10, False) is None


def test_in_a_notebook_without_ipywidgets_a_text_bar_and_no_warning(monkeypatch):
    from tqdm.notebook import tqdm as widget
    from tqdm.std import tqdm as text

    err = _notebook(monkeypatch, widgets=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any warning (tqdm's "IProgress not found") fails
        bar = montecarlo._progress(10, True)
        assert isinstance(bar, text) and not isinstance(bar, widget)
        bar.update(4)
        bar.close()
        res = ftsc.monte_carlo(SHORT, 8, vary=MASS, progress=True)
    assert len(res) == 8
    shown = err.getvalue()
    assert "4/10" in shown and "8/8" in shown  # both bars drew on the kernel's stderr


def test_each_bar_draws_its_own_name_from_the_first_line(monkeypatch):
    # a notebook's text bar keeps every line it draws: evaluate's and tune's bars
    # must not first draw as "monte carlo"
    pytest.importorskip("optuna")
    err = _notebook(monkeypatch, widgets=False)
    ftsc.evaluate(SHORT, {"controller.position.alpha": [1.5, 2.0]}, n=2, vary=MASS, progress=True)
    ftsc.tune(SHORT, {"controller.position.alpha": "1:3"}, "mean(IAE.x)", n=2, trials=2, batch=2, progress=True)
    shown = err.getvalue()
    assert "evaluate:" in shown and "tune:" in shown and "trial" in shown
    assert "monte carlo" not in shown


def test_in_a_notebook_with_ipywidgets_the_widget(monkeypatch):
    import tqdm.auto

    made = []

    class Widget:
        def __init__(self, **kwargs):
            made.append(kwargs)

    _notebook(monkeypatch, widgets=True)
    monkeypatch.setattr(tqdm.auto, "tqdm", Widget)
    bar = montecarlo._progress(12, True)
    assert isinstance(bar, Widget) and made[0]["total"] == 12


def test_widgets_are_found_as_ipywidgets_is():
    assert montecarlo._widgets() == (importlib.util.find_spec("ipywidgets") is not None)


def test_in_a_real_kernel_the_bar_shows_and_results_display_as_html():
    """End to end, in a Jupyter kernel (without ipywidgets here: the text bar)."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    code = f"import ftsc\nftsc.monte_carlo({SHORT!r}, 8, vary={MASS!r})"
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(code)])
    nbclient.NotebookClient(nb, timeout=120, kernel_name="python3").execute()
    outputs = nb.cells[0].outputs
    streams = "".join(o.text for o in outputs if o.output_type == "stream")
    assert "IProgress" not in streams and "Warning" not in streams
    if importlib.util.find_spec("ipywidgets") is None:
        assert "monte carlo: 100%" in streams and "8/8" in streams
    (result,) = [o for o in outputs if o.output_type == "execute_result"]
    assert result.data["text/html"].startswith('<div class="ftsc-repr">')
    assert result.data["text/plain"].startswith("<MonteCarloResult 'short': 8/8 runs")


# --- displays ------------------------------------------------------------------------------------
NASTY = "<script>alert('x')</script> & co"


def _well_formed(markup: str) -> ET.Element:
    # our HTML closes every tag and escapes every text: it parses as XML
    return ET.fromstring(markup.replace("&nbsp;", " "))


def test_simresult_repr_says_what_ran_and_how_it_went(short_run):
    r = short_run
    text = repr(r)
    assert text.startswith("<SimResult 'case2-do' (ftsc): ") and text.endswith(">")
    assert f"{len(r.t)} samples" in text and "t = 0…1 s" in text and ", ok;" in text
    # IAE of x, y, z as the trapezoidal ∫|x − x_d| dt of the recorded samples
    # (the core integrates at every step: the same to the digits shown)
    e = np.abs(r.position - r.position_ref)
    iae = np.sum(0.5 * (e[1:] + e[:-1]) * np.diff(r.t)[:, None], axis=0)
    shown = text.split("IAE x/y/z ")[1].split(" m·s")[0].split("/")
    np.testing.assert_allclose([float(v) for v in shown], iae, rtol=2e-3)
    shown = text.split("settling_time x/y/z ")[1].split(" s>")[0].split("/")
    np.testing.assert_allclose([float(v) for v in shown], r.metrics["settling_time"][:3], rtol=1e-3)
    assert "\n" not in text


def test_a_failed_result_says_so():
    sc = ftsc.Scenario(SHORT)
    t = np.linspace(0.0, 0.1, 11)
    r = ftsc.SimResult.from_arrays(sc, t=t, position=np.zeros((11, 3)), success=False, message="diverged at t = 0.1 s")
    assert "FAILED: diverged at t = 0.1 s" in repr(r)
    root = _well_formed(r._repr_html_())
    status = next(e for e in root.iter("span"))
    assert status.text == "FAILED: diverged at t = 0.1 s" and "#cf222e" in status.get("style")


def test_html_is_escaped_everywhere():
    sc = ftsc.Scenario({**SHORT, "name": NASTY, "description": NASTY})
    res = ftsc.simulate(sc)
    mc = ftsc.monte_carlo(sc, 4, vary=MASS, progress=False)
    for obj in (sc, res, mc):
        markup = obj._repr_html_()
        assert "<script>" not in markup and "&lt;script&gt;" in markup
        root = _well_formed(markup)
        assert root.find(".//code").text == NASTY  # the name, shown as text
        assert NASTY in repr(obj) or repr(NASTY) in repr(obj)


def test_simresult_html_shows_the_metrics_table(short_run):
    root = _well_formed(short_run._repr_html_())
    cells = {th.text: th for th in root.iter("th")}
    assert {"IAE", "settling_time", "samples", "RK4 steps"} <= set(cells)
    assert [s.text for s in root.iter("summary")] == ["scenario"]
    # the metrics table: one row per metric, the core's values
    rows = root.findall("table")[1].findall("tbody/tr")
    assert [r.find("th").text for r in rows] == list(ftsc.schema.METRICS)
    iae = [float(td.text) for td in rows[0].findall("td")]
    np.testing.assert_allclose(iae, short_run.metrics["IAE"], rtol=1e-5)


def test_montecarlo_repr_counts_from_the_table(batch):
    status = batch["status"]
    failed = np.mean(status != "ok")
    assert 0 < failed < 1  # the fixture has both
    invalid = int(np.sum(status == "invalid"))
    text = repr(batch)
    assert text.startswith("<MonteCarloResult 'short': 24/24 runs, ")
    assert f"{failed:.1%} failed (invalid {invalid})" in text
    assert "seed 5" in text
    assert "varies plant.m ~ relative(0.2), controller.position.gamma ~ uniform(0.5, 1.2)" in text
    root = _well_formed(batch._repr_html_())
    rows = {tr.find("th").text: tr.find("td") for tr in root.find("table").findall("tr")}
    assert rows["varies plant.m"].text == "relative(0.2)"
    assert rows[f"invalid ({invalid})"].text.startswith("e.g. run ")
    # the summary of the key metrics: count = successful runs with a value
    summary = root.findall("table")[1]
    first = summary.find("tbody/tr")
    assert first.find("th").text == "IAE.x"
    x = batch["IAE.x"][batch.ok]
    assert float(first.findall("td")[0].text) == np.isfinite(x).sum()
    np.testing.assert_allclose(float(first.findall("td")[1].text), np.nanmean(x), rtol=1e-5)


def test_a_partial_batch_and_an_empty_one_say_so(batch):
    part = ftsc.MonteCarloResult(
        {k: v[:3] for k, v in batch.table.items()}, batch.scenario, batch.vary, batch.seed, batch.n, partial=True
    )
    assert "3/24 runs" in repr(part) and ", partial;" in repr(part)
    assert ">partial<" in part._repr_html_()
    empty = ftsc.monte_carlo(SHORT, 0, progress=False)
    assert "0/0 runs;" in repr(empty) and "nan" not in repr(empty).lower()
    _well_formed(empty._repr_html_())


def test_scenario_repr_names_its_kinds_and_main_fields():
    sc = ftsc.Scenario.builtin("hover-wind")
    d = sc.to_dict()
    text = repr(sc)
    assert text.startswith("<Scenario 'hover-wind': ")
    assert f"controller {d['controller']['kind']} + DO (position, attitude)" in text
    assert f"reference {d['reference']['kind']}" in text and f"plant {d['plant']['model']}" in text
    lo, hi = d["actuators"]["omega_min"], d["actuators"]["omega_max"]
    assert f"saturation [{lo:g}, {hi:g}] rad/s" in text
    assert f"turbulence {d['wind']['turbulence']['intensity']}" in text
    assert f"dt = {d['simulation']['dt']:g} s, duration = {d['simulation']['duration']:g} s" in text
    mc = repr(ftsc.Scenario.builtin("figure8-mismatch"))
    assert "montecarlo n = 200, varies plant.m" in mc and "mismatch in m" in mc
    plain = repr(ftsc.Scenario())
    assert "acting on it nothing" in plain and "DO" not in plain
    root = _well_formed(ftsc.Scenario.builtin("case2-do")._repr_html_())
    rows = {tr.find("th").text: tr.find("td").text for tr in root.iter("tr")}
    assert rows["acting on it"] == "3 disturbance terms (x, y, z)"
    assert rows["description"] == ftsc.Scenario.builtin("case2-do").to_dict()["description"]


# --- logging ---------------------------------------------------------------------------------------
PACKAGE = Path(ftsc.__file__).resolve().parent


def test_the_library_prints_nothing_but_the_cli():
    offenders = []
    for path in sorted(PACKAGE.glob("*.py")):
        if path.name in ("cli.py", "__main__.py"):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "print":
                offenders.append(f"{path.name}:{node.lineno}")
    assert offenders == []


def test_the_ftsc_logger_is_quiet_by_default_and_batches_log_to_it(caplog):
    handlers = logging.getLogger("ftsc").handlers
    assert any(isinstance(h, logging.NullHandler) for h in handlers)
    with caplog.at_level(logging.DEBUG, logger="ftsc"):
        ftsc.monte_carlo(SHORT, 3, seed=2, vary=MASS, progress=False)
    records = [r for r in caplog.records if r.name == "ftsc.montecarlo"]
    assert records and "3 runs, seed 2" in records[0].getMessage()


# --- ax= and fig= on every figure --------------------------------------------------------------------
def _lines(ax) -> list[np.ndarray]:
    return [np.asarray(ln.get_ydata()) for ln in ax.get_lines()]


def _has(ax, y) -> bool:
    return any(a.shape == np.shape(y) and np.array_equal(a, y) for a in _lines(ax))


STACKED = [
    (plot.position, "position"),
    (plot.attitude, "attitude"),
    (plot.position_control, "virtual_control"),
    (plot.attitude_control, "torque"),
]


@pytest.mark.parametrize("fn, signal", STACKED, ids=[f.__name__ for f, _ in STACKED])
def test_stacked_figures_take_ax_and_fig(short_run, fn, signal):
    fig, axes = plt.subplots(3, 1)
    assert fn(short_run, ax=axes) is fig
    for k, ax in enumerate(axes):
        assert _has(ax, getattr(short_run, signal)[:, k])
    assert axes[0].get_title() and axes[0].get_legend() is not None
    own = plt.figure()
    assert fn(short_run, fig=own, title="mine") is own
    assert len(own.axes) == 3 and own.get_suptitle() == "mine"
    assert _has(own.axes[2], getattr(short_run, signal)[:, 2])
    with pytest.raises(ConfigError, match=r"ax: 2 axes given, .* draws 3 panels: give 3"):
        fn(short_run, ax=axes[:2])


def test_a_subfigure_takes_a_figure(short_run):
    fig = plt.figure(layout="constrained")
    left, right = fig.subfigures(1, 2)
    assert plot.position(short_run, fig=left) is left
    assert plot.attitude(short_run, fig=right) is right
    assert len(fig.axes) == 6 and _has(right.axes[0], short_run.attitude[:, 0])


def test_disturbance_takes_ax_and_fig(short_run):
    fig, axes = plt.subplots(3, 1)
    assert plot.disturbance(short_run, ax=axes) is fig
    for k in range(3):
        assert _has(axes[k], short_run.disturbance_estimate[:, k])
    own = plt.figure()
    assert plot.disturbance(short_run, channels=["y"], fig=own) is own and len(own.axes) == 1
    with pytest.raises(ConfigError, match="give 3"):
        plot.disturbance(short_run, ax=axes[0])


def test_trajectory_and_path_take_ax_and_fig(short_run):
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    assert plot.trajectory(short_run, ax=ax) is fig
    z = [ln.get_data_3d()[2] for ln in ax.get_lines()]
    assert any(np.array_equal(a, short_run.position[:, 2]) for a in z)
    own = plt.figure()
    assert plot.trajectory(short_run, fig=own) is own and own.axes[0].name == "3d"
    with pytest.raises(ConfigError, match="projection='3d'"):
        plot.trajectory(short_run, ax=plt.figure().add_subplot())
    fig2, top = plt.subplots()
    assert plot.path(short_run, ax=top) is fig2 and _has(top, short_run.position[:, 1])
    own = plt.figure()
    assert plot.path(short_run, fig=own) is own and [a.name for a in own.axes] == ["rectilinear", "3d"]
    with pytest.raises(ConfigError, match="needs a 3-D axes"):
        plot.path(short_run, ax=top, view="3d")


def test_convergence_takes_ax_and_fig(paper_runs):
    r = paper_runs["case1"]
    bounds = ftsc.theory.settling_time_bound(r)
    fig, axes = plt.subplots(2, 2)
    assert plot.convergence(r, bounds, ax=axes) is fig
    k = 4  # θ: attitude group (right column), second channel; zeros are not drawn on the log scale
    s = np.abs(r.sliding[:, k])
    drawn = np.where(s > 0, s, np.nan)
    assert any(a.shape == s.shape and np.array_equal(a, drawn, equal_nan=True) for a in _lines(axes[0, 1]))
    # the panel's own legend stays beside the key
    assert axes[0, 0].get_legend() is not None and len(axes[0, 0].artists) == 1
    own = plt.figure()
    assert plot.convergence(r, bounds, fig=own) is own and len(own.axes) == 4


def test_overview_and_simresult_plot_take_ax_and_fig(short_run):
    fig, axes = plt.subplots(2, 2)
    assert short_run.plot(ax=axes) is fig
    assert _has(axes[1, 1], short_run.torque[:, 0])
    fig6, axes6 = plt.subplots(3, 2)
    assert plot.overview(short_run, ax=axes6) is fig6
    assert _has(axes6[2, 0], short_run.rotor_speed[:, 3])
    own = plt.figure()
    assert short_run.plot(fig=own, actuators=False) is own and len(own.axes) == 4
    with pytest.raises(ConfigError, match="give 6"):
        plot.overview(short_run, ax=axes, actuators=True)


def test_montecarlo_figure_and_its_plot_method_take_ax_and_fig(batch):
    fig, axes = plt.subplots(2, 2)
    out = batch.plot(metrics=("IAE.x", "IAE.z"), against="plant.m", ax=axes)
    assert out is fig
    ok = batch.ok
    xy = axes[1, 1].collections[0].get_offsets()
    np.testing.assert_array_equal(np.asarray(xy)[:, 0], batch["plant.m"][ok])
    np.testing.assert_array_equal(np.asarray(xy)[:, 1], batch["IAE.z"][ok])
    own = plt.figure()
    assert plot.montecarlo(batch, fig=own) is own and len(own.axes) == 3
    with pytest.raises(ConfigError, match=r"IAE\.q"):
        batch.plot(metrics=("IAE.q",))
    with pytest.raises(ConfigError, match="fig = 3: must be a matplotlib Figure"):
        batch.plot(fig=3)


def test_an_empty_batch_draws_without_a_nan_failure_rate():
    fig = plot.montecarlo(ftsc.monte_carlo(SHORT, 0, progress=False))
    assert fig.get_suptitle() == "short: 0 runs, seed 0"


def test_ax_of_another_figure_than_fig_is_refused(short_run):
    _, axes = plt.subplots(3, 1)
    with pytest.raises(ConfigError, match="not in that figure"):
        plot.position(short_run, ax=axes, fig=plt.figure())


# --- xarray --------------------------------------------------------------------------------------------
@pytest.fixture
def xr():
    return pytest.importorskip("xarray")


def test_simresult_to_xarray_holds_the_arrays(short_run, xr):
    r = short_run
    ds = r.to_xarray()
    np.testing.assert_array_equal(ds["t"].values, r.t)
    for name, width in ftsc.SIGNALS[1:]:
        np.testing.assert_array_equal(ds[name].values, getattr(r, name), err_msg=name)
        assert ds[name].dims[0] == "t" and len(ds[name].dims) == (1 if width == 1 else 2)
    np.testing.assert_array_equal(ds.position.sel(axis="z").values, r.position[:, 2])
    np.testing.assert_array_equal(ds.attitude.sel(angle="theta").values, r.attitude[:, 1])
    np.testing.assert_array_equal(ds.rotor_speed.sel(rotor=3).values, r.rotor_speed[:, 2])
    np.testing.assert_array_equal(ds.disturbance.sel(channel="psi").values, r.disturbance[:, 5])
    np.testing.assert_array_equal(ds.virtual_control.sel(axis="y").values, r.virtual_control[:, 1])
    assert ds.position.attrs["units"] == "m" and ds.disturbance.attrs["units"].startswith("x: m/s²")
    assert ds.attrs["scenario"] == "case2-do" and ds.attrs["success"] == 1
    assert ftsc.Scenario.from_dict(json.loads(ds.attrs["scenario_json"])) == r.scenario
    # a copy: the result's arrays stay read-only and untouched
    ds.position[0, 0] = 99.0
    assert r.position[0, 0] == 0.0


def test_montecarlo_to_xarray_is_run_by_t_by_channel(batch, xr):
    ds = batch.to_xarray()
    runs = len(batch)
    assert ds.position.dims == ("run", "t", "axis") and ds.thrust.dims == ("run", "t")
    np.testing.assert_array_equal(ds["run"].values, batch["run"])
    np.testing.assert_array_equal(ds["plant.m"].values, batch["plant.m"])
    np.testing.assert_array_equal(ds["status"].values, batch["status"])
    for name in batch.trajectories:
        if name != "t":
            np.testing.assert_array_equal(ds[name].values, batch.trajectories[name])
    assert ds.sizes["run"] == runs
    # run 7 as simulate() of its sampled scenario, every 10th sample
    i = int(np.flatnonzero(batch.ok)[1])
    alone = ftsc.simulate(batch.scenario_of(i), simulation__record_every=1)
    np.testing.assert_array_equal(ds.t.values, alone.t[::10])
    np.testing.assert_array_equal(ds.position.sel(run=i).values, alone.position[::10])
    np.testing.assert_array_equal(ds.rotor_speed.sel(run=i, rotor=1).values, alone.rotor_speed[::10, 0])
    # the varied values select runs
    heavy = ds.where(ds["plant.m"] > 0.625, drop=True)
    assert set(heavy.run.values.tolist()) == set(batch["run"][batch["plant.m"] > 0.625].tolist())
    assert ds.attrs["seed"] == "5" and ds.attrs["n"] == 24


def test_montecarlo_to_xarray_of_some_signals_and_of_none(xr):
    res = ftsc.monte_carlo(SHORT, 3, vary=MASS, progress=False, metrics_only=False, signals=["position", "thrust"])
    ds = res.to_xarray()
    assert set(ds.data_vars) == {"position", "thrust"} and set(ds.dims) == {"run", "t", "axis"}
    metrics_only = ftsc.monte_carlo(SHORT, 3, vary=MASS, progress=False)
    with pytest.raises(ConfigError, match="metrics_only=False"):
        metrics_only.to_xarray()


def test_without_xarray_the_error_names_the_extra(short_run, batch, monkeypatch):
    monkeypatch.setitem(sys.modules, "xarray", None)
    with pytest.raises(ImportError, match=r"pip install 'ftsc\[xarray\]'"):
        short_run.to_xarray()
    with pytest.raises(ImportError, match=r"pip install 'ftsc\[xarray\]'"):
        batch.to_xarray()


def test_the_xarray_extra_is_declared():
    from ftsc._toml import tomllib

    pyproject = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text(encoding="utf-8"))
    extras = pyproject["project"]["optional-dependencies"]
    assert extras["xarray"] == ["xarray>=2024.1"]
    assert "xarray>=2024.1" in extras["test"] and "xarray>=2024.1" in extras["all"]
    assert any(d.startswith("tqdm") for d in pyproject["project"]["dependencies"])


# --- animations ------------------------------------------------------------------------------------------
def test_frame_times_spread_the_frames_over_the_run(short_run):
    t = short_run.t
    k = plot.frame_times(short_run, fps=4, duration=2.5)
    assert len(k) == 10
    want = [np.flatnonzero(t <= x + 1e-12)[-1] for x in np.linspace(t[0], t[-1], 10)]
    np.testing.assert_array_equal(k, want)
    assert k[0] == 0 and k[-1] == len(t) - 1
    assert len(plot.frame_times(short_run, fps=10)) == 10  # real time: 1 s at 10 fps
    long = ftsc.SimResult.from_arrays(ftsc.Scenario(SHORT), t=np.linspace(0, 60, 601))
    assert len(plot.frame_times(long, fps=3)) == 30  # at most 10 s by default


def test_rotation_is_the_zyx_matrix_of_the_docs():
    rng = np.random.default_rng(1)
    eta = rng.uniform(-1.0, 1.0, size=(5, 3))
    for (phi, theta, psi), R in zip(eta, plot._rotation(eta)):
        c, s = np.cos, np.sin
        rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
        ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
        rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
        np.testing.assert_allclose(R, rz @ ry @ rx, atol=1e-15)


@pytest.mark.parametrize("view, size", [("3d", (400, 360)), ("top-side", (640, 320))])
def test_a_gif_of_the_expected_frames(tmp_path, short_run, view, size):
    from PIL import Image

    out = plot.animate(short_run, tmp_path / "sub" / "fly.gif", fps=4, duration=1.5, view=view, trail=0.5)
    assert out == tmp_path / "sub" / "fly.gif"
    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames == 6 and im.size == size
        assert im.info["duration"] == 250 and im.info["loop"] == 0
        im.seek(0)
        first = np.asarray(im.convert("RGB"))
        im.seek(5)
        last = np.asarray(im.convert("RGB"))
    assert not np.array_equal(first, last)  # the vehicle moved
    again = plot.animate(short_run, tmp_path / "again.gif", fps=4, duration=1.5, view=view, trail=0.5)
    assert again.read_bytes() == out.read_bytes()  # deterministic
    assert plt.get_fignums() == []  # nothing left open in pyplot


def test_an_mp4_goes_through_ffmpeg(tmp_path, short_run, monkeypatch):
    # a stand-in ffmpeg that writes how many bytes of frames it was given
    fake = tmp_path / "ffmpeg"
    fake.write_text(
        "#!" + sys.executable + "\n"
        "import sys\n"
        "data = sys.stdin.buffer.read()\n"
        "size = sys.argv[sys.argv.index('-s') + 1]\n"
        "open(sys.argv[-1], 'w').write(f'{len(data)} {size}')\n",
        encoding="utf-8",
    )
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setitem(matplotlib.rcParams, "animation.ffmpeg_path", str(fake))
    out = plot.animate(short_run, tmp_path / "fly.mp4", fps=5, duration=0.6, dpi=50, figsize=(4.0, 3.0))
    count, size = out.read_text().split()
    assert size == "200x150" and int(count) == 3 * 200 * 150 * 4


def test_animation_inputs_are_checked_before_drawing(tmp_path, short_run, monkeypatch):
    monkeypatch.setitem(matplotlib.rcParams, "animation.ffmpeg_path", str(tmp_path / "no-ffmpeg-here"))
    cases = [
        ({"path": tmp_path / "a.mp4"}, r"writing MP4 needs ffmpeg, which is not installed"),
        ({"path": tmp_path / "a.avi"}, r"a\.avi'?: use a file name ending in \.gif or \.mp4"),
        ({"fps": 0}, r"fps = 0: must be a finite number > 0"),
        ({"fps": "fast"}, r"fps = 'fast': must be a number > 0"),
        ({"duration": -1.0}, r"duration = -1\.0: must be a finite number > 0"),
        ({"trail": float("nan")}, r"trail = nan"),
        ({"view": "side"}, r"view = 'side': use one of '3d', 'top-side'"),
        ({"arm_length": 0}, r"arm_length = 0"),
    ]
    for change, message in cases:
        args = {"path": tmp_path / "a.gif", **change}
        with pytest.raises(ConfigError, match=message):
            plot.animate(short_run, **args)
    assert list(tmp_path.iterdir()) == []  # nothing written
    empty = ftsc.SimResult.from_arrays(ftsc.Scenario(SHORT), t=np.zeros(0))
    with pytest.raises(ConfigError, match="no samples to animate"):
        plot.animate(empty, tmp_path / "a.gif")
