"""Monte Carlo batches: determinism across threads, chunks and executors (a real
Dask LocalCluster included), batch run i = single run of its sample, the
distributions, model mismatch, failed runs, cancellation, file round trips."""

from __future__ import annotations

import concurrent.futures as cf
import os
import re
import signal
import threading

import numpy as np
import pytest

import ftsc
from ftsc import ConfigError
from ftsc.montecarlo_result import METRIC_COLUMNS

SHORT = ftsc.Scenario.builtin("case2-do").replace({"simulation.duration": 0.5})
VARY = {
    "plant.m": ftsc.relative(0.2),
    "controller.position.alpha": "uniform(1.0, 2.0)",
    "disturbance.0.amplitude": "normal(2, 0.5, low=0)",
}


def _same(a: ftsc.MonteCarloResult, b: ftsc.MonteCarloResult) -> None:
    assert list(a.table) == list(b.table)
    for k in a.table:
        x, y = a.table[k], b.table[k]
        if x.dtype.kind == "f":
            assert x.tobytes() == y.tobytes(), k
        else:
            assert np.array_equal(x, y), k


@pytest.fixture(scope="module")
def local():
    return ftsc.monte_carlo(SHORT, 24, seed=5, vary=VARY, threads=1, progress=False)


def test_table_shape_and_columns(local):
    assert len(local) == 24 and not local.partial and local.failure_rate == 0.0
    assert list(local.table)[:4] == ["run", "plant.m", "controller.position.alpha", "disturbance.0.amplitude"]
    assert all(c in local.table for c in METRIC_COLUMNS) and len(METRIC_COLUMNS) == 48
    np.testing.assert_array_equal(local["run"], np.arange(24))
    assert local.metric("IAE").shape == (24, 6)
    assert np.all(np.abs(local["plant.m"] / 0.625 - 1) <= 0.2)
    assert np.all(local["disturbance.0.amplitude"] >= 0)


@pytest.mark.parametrize("threads,chunk", [(2, None), (1, 5), (2, 7), (None, 1)])
def test_identical_whatever_threads_and_chunks(local, threads, chunk):
    _same(local, ftsc.monte_carlo(SHORT, 24, seed=5, vary=VARY, threads=threads, chunk_size=chunk, progress=False))


@pytest.mark.parametrize("n,size", [(100, 8), (27, 16), (8, 8), (5, 8), (10_005, 80)])
def test_default_chunks_share_the_tail(n, size):
    from ftsc.montecarlo import _plan_chunks

    for split in (False, True):
        chunks = list(_plan_chunks(n, size, split))
        assert [a for a, _ in chunks] == [0] + [b for _, b in chunks[:-1]] and chunks[-1][1] == n
        whole = n - n % ftsc.schema.BLOCK
        lengths = [b - a for a, b in chunks]
        if split:  # the runs past the last whole block, one per chunk; before them whole blocks
            assert lengths[len(lengths) - n % ftsc.schema.BLOCK :] == [1] * (n % ftsc.schema.BLOCK)
            assert all(a % ftsc.schema.BLOCK == 0 and b - a <= size for a, b in chunks if b <= whole and b - a > 1)
        else:  # a chunk size the user gave is kept as given
            assert lengths == [min(size, n - a) for a, _ in chunks]


def test_a_shared_tail_gives_the_same_bits():
    # 27 runs by the default plan (three blocks, three one-run chunks) against one chunk
    one = ftsc.monte_carlo(SHORT, 27, seed=5, vary=VARY, chunk_size=27, threads=1, progress=False)
    _same(one, ftsc.monte_carlo(SHORT, 27, seed=5, vary=VARY, threads=2, progress=False))


def test_identical_with_thread_and_process_executors(local):
    with cf.ThreadPoolExecutor(2) as ex:
        _same(local, ftsc.monte_carlo(SHORT, 24, seed=5, vary=VARY, executor=ex, chunk_size=5, progress=False))
    with cf.ProcessPoolExecutor(2) as ex:
        _same(local, ftsc.monte_carlo(SHORT, 24, seed=5, vary=VARY, executor=ex, chunk_size=4, progress=False))


def test_identical_on_a_dask_local_cluster(local, dask_executor):
    ex = dask_executor(2)
    _same(local, ftsc.monte_carlo(SHORT, 24, seed=5, vary=VARY, executor=ex, chunk_size=6, threads=1, progress=False))


def test_other_seed_other_samples(local):
    other = ftsc.monte_carlo(SHORT, 24, seed=6, vary=VARY, progress=False)
    assert not np.array_equal(other["plant.m"], local["plant.m"])


def test_batch_run_is_the_single_run_of_its_sample(local):
    for i in (0, 7, 23):
        sc = local.scenario_of(i)
        assert sc["plant.m"] == local["plant.m"][i]
        assert sc["controller.position.alpha"] == local["controller.position.alpha"][i]
        one = ftsc.simulate(sc)
        for name, arr in one.metrics.items():
            assert arr.tobytes() == local.metric(name)[i].tobytes(), name


def test_mismatch_changes_only_the_plant(local):
    sc = local.scenario_of(3)
    assert sc["vehicle.m"] == 0.625 and sc["plant.m"] != 0.625
    # varying vehicle.m instead moves the controller's model with the plant
    both = ftsc.monte_carlo(SHORT, 3, vary={"vehicle.m": ftsc.relative(0.2)}, progress=False)
    s = both.scenario_of(1)
    assert s["vehicle.m"] == both["vehicle.m"][1] and "m" not in s["plant"]
    # with mismatch the nominal model no longer matches: the runs differ from nominal
    nominal = ftsc.simulate(SHORT)
    assert not np.allclose(local.metric("IAE")[:, 2], nominal.metrics["IAE"][2])


def test_distribution_moments():
    one_step = ftsc.Scenario.builtin("case1").replace({"simulation.duration": 1e-3})
    r = ftsc.monte_carlo(
        one_step,
        4000,
        seed=2,
        progress=False,
        vary={
            "reference.yaw": ftsc.normal(0.5, 0.1),
            "initial.position.0": ftsc.uniform(-1.0, 3.0),
            "controller.position.p": ftsc.choice([7, 9]),
            "vehicle.Ix": "relative(±0.1)",
            "initial.velocity.1": ftsc.normal(0.0, 1.0, low=0.0),
        },
    )
    n = 4000
    yaw = r["reference.yaw"]
    assert abs(yaw.mean() - 0.5) < 4 * 0.1 / np.sqrt(n) and abs(yaw.std() - 0.1) < 0.005
    x0 = r["initial.position.0"]
    assert x0.min() >= -1 and x0.max() < 3 and abs(x0.mean() - 1.0) < 4 * (4 / np.sqrt(12)) / np.sqrt(n)
    assert set(np.unique(r["controller.position.p"])) == {7.0, 9.0}
    assert abs(np.mean(r["controller.position.p"] == 7.0) - 0.5) < 4 * 0.5 / np.sqrt(n)
    ix = r["vehicle.Ix"] / 2.3e-3
    assert ix.min() >= 0.9 and ix.max() <= 1.1 and abs(ix.mean() - 1.0) < 4 * (0.2 / np.sqrt(12)) / np.sqrt(n)
    half = r["initial.velocity.1"]
    assert half.min() >= 0 and abs(half.mean() - np.sqrt(2 / np.pi)) < 4 * 0.6 / np.sqrt(n)


def test_invalid_and_diverging_runs_are_marked_and_the_rest_complete():
    base = ftsc.Scenario.builtin("case1").replace({"simulation.duration": 0.3})
    r = ftsc.monte_carlo(
        base,
        40,
        seed=1,
        progress=False,
        vary={
            "controller.position.p": ftsc.choice([6, 7]),
            "controller.attitude.kn": ftsc.choice([1.0, 1e6]),
        },
    )
    st = r["status"]
    assert set(st) == {"ok", "invalid", "diverged"}
    assert np.all(r["controller.position.p"][st == "invalid"] == 6)
    assert all(m.startswith("controller.position.p = 6: p and r must be odd") for m in r["message"][st == "invalid"])
    assert all("diverged at t = " in m for m in r["message"][st == "diverged"])
    assert np.all(np.isnan(r["IAE.x"][st != "ok"])) and np.all(np.isfinite(r["IAE.x"][st == "ok"]))
    assert 0 < r.failure_rate < 1
    assert "invalid" in r.report()


def test_ctrl_c_stops_at_the_next_chunk_and_keeps_finished_runs():
    base = ftsc.Scenario.builtin("case2-do")
    timer = threading.Timer(0.4, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        r = ftsc.monte_carlo(
            base, 2000, seed=3, vary={"plant.m": ftsc.relative(0.1)}, chunk_size=4, threads=1, progress=False
        )
    finally:
        timer.cancel()
    assert r.partial and 0 < len(r) < 2000
    runs = r["run"]
    assert np.all(np.diff(runs) > 0), "finished runs come back in run order"
    full = ftsc.monte_carlo(base, int(runs.max()) + 1, seed=3, vary={"plant.m": ftsc.relative(0.1)}, progress=False)
    assert r["IAE.x"].tobytes() == full["IAE.x"][runs].tobytes()


@pytest.mark.parametrize("suffix", [".parquet", ".csv", ".npz"])
def test_file_round_trip(tmp_path, suffix):
    base = ftsc.Scenario.builtin("case1").replace({"simulation.duration": 0.2})
    r = ftsc.monte_carlo(
        base,
        12,
        seed=4,
        progress=False,
        vary={"controller.position.p": ftsc.choice([6, 7]), "plant.m": ftsc.relative(0.1)},
    )
    path = r.save(tmp_path / f"runs{suffix}")
    back = ftsc.load_montecarlo(path)
    assert back.scenario == r.scenario and back.vary == r.vary and back.seed == 4 and back.n == 12
    for k in r.table:
        if r.table[k].dtype.kind == "f":
            np.testing.assert_array_equal(back.table[k], r.table[k], err_msg=k)
        else:
            assert list(back.table[k]) == list(r.table[k]), k
    assert back.to_pandas().shape == r.to_pandas().shape


def test_montecarlo_table_in_toml(tmp_path):
    text = (
        SHORT.to_toml()
        + '\n[montecarlo]\nn = 6\nseed = 9\n\n[montecarlo.vary]\n"plant.m" = "relative(0.2)"\n"initial.position.2" = "uniform(-0.5, 0.5)"\n'
    )
    path = tmp_path / "mc.toml"
    path.write_text(text)
    sc = ftsc.Scenario.from_toml(path)
    assert sc.montecarlo == {
        "n": 6,
        "seed": 9,
        "vary": {"plant.m": "relative(0.2)", "initial.position.2": "uniform(-0.5, 0.5)"},
    }
    r = ftsc.monte_carlo(path, progress=False)
    assert len(r) == 6 and r.seed == 9 and r.paths == ["plant.m", "initial.position.2"]
    assert ftsc.Scenario.from_toml_string(sc.to_toml()) == sc
    again = ftsc.monte_carlo(
        SHORT, 6, seed=9, vary={"plant.m": "relative(0.2)", "initial.position.2": "uniform(-0.5, 0.5)"}, progress=False
    )
    _same(r, again)


@pytest.mark.parametrize(
    "vary,message",
    [
        ({"plant.mass": "relative(0.1)"}, "montecarlo.vary.plant.mass: unknown key"),
        ({"controller.position.alpah": "relative(0.1)"}, "did you mean 'alpha'?"),
        (
            {"vehicle.m": "uniform(2, 1)"},
            "montecarlo.vary.vehicle.m = uniform(2, 1): uniform(low, high) needs finite low < high",
        ),
        ({"vehicle.m": "gauss(1, 2)"}, "unknown distribution 'gauss'"),
        ({"vehicle.m": "relative(1.5)"}, "relative(fraction) needs 0 <= fraction < 1"),
        ({"vehicle.m": "normal(1, 0)"}, "needs a finite mean and sd > 0"),
        ({"vehicle.m": "choice([])"}, "needs at least one value"),
        ({"vehicle.m": 3}, "not a distribution"),
        ({"controller.kind": "choice([1])"}, "is not a number"),
        ({"initial.position": "uniform(0, 1)"}, "is not a number; vary numeric fields only (arrays by index"),
    ],
)
def test_bad_vary_specs(vary, message):
    with pytest.raises(ConfigError) as info:
        ftsc.monte_carlo(SHORT, 2, vary=vary, progress=False)
    assert message in str(info.value)


def test_trajectories_and_their_memory_check():
    r = ftsc.monte_carlo(
        SHORT,
        4,
        vary={"plant.m": ftsc.relative(0.2)},
        metrics_only=False,
        signals=["position", "thrust"],
        record_every=10,
        progress=False,
    )
    assert r.trajectories["position"].shape == (4, 51, 3) and r.trajectories["thrust"].shape == (4, 51)
    np.testing.assert_allclose(r.trajectories["t"], np.arange(51) * 0.01)
    one = ftsc.simulate(r.scenario_of(2))
    np.testing.assert_array_equal(r.trajectories["position"][2], one.position[::10])
    with pytest.raises(ConfigError, match=r"trajectories of 100000 runs .* need .* GiB"):
        ftsc.monte_carlo("case2-do", 100_000, vary={"plant.m": ftsc.relative(0.2)}, metrics_only=False, progress=False)
    with pytest.raises(ConfigError, match="unknown signal 'speed'"):
        ftsc.monte_carlo(SHORT, 2, metrics_only=False, signals=["speed"], progress=False)


@pytest.mark.parametrize(
    ("path", "dist"),
    [
        ("simulation.duration", "uniform(1, 2)"),
        ("simulation.dt", "choice([0.001, 0.002])"),
        ("simulation.record_every", "choice([1, 2])"),
    ],
)
def test_keeping_trajectories_refuses_a_varied_grid_before_running(monkeypatch, path, dist):
    # the runs would record different numbers of samples: said before any chunk runs
    from ftsc import montecarlo

    def never(*args, **kwargs):
        raise AssertionError("the chunks ran")

    monkeypatch.setattr(montecarlo, "_run_chunks", never)
    vary = {"plant.m": ftsc.relative(0.1), path: dist}
    with pytest.raises(ConfigError, match=rf"^montecarlo\.vary\.{re.escape(path)} = .*metrics_only=True"):
        ftsc.monte_carlo(SHORT, 4, vary=vary, metrics_only=False, progress=False)


def test_empty_batch_and_bad_arguments():
    r = ftsc.monte_carlo(SHORT, 0, vary=VARY, progress=False)
    assert len(r) == 0 and np.isnan(r.failure_rate)
    with pytest.raises(ConfigError, match="n = -1"):
        ftsc.monte_carlo(SHORT, -1, progress=False)
    with pytest.raises(ConfigError, match="chunk_size = 0"):
        ftsc.monte_carlo(SHORT, 3, chunk_size=0, progress=False)


def test_cli_montecarlo_writes_table_and_figure(tmp_path, capsys):
    from ftsc.cli import main

    out, png = tmp_path / "runs.csv", tmp_path / "mc.png"
    code = main(
        [
            "montecarlo",
            "case1",
            "--n",
            "16",
            "--seed",
            "2",
            "--vary",
            "plant.m=relative(0.1)",
            "--vary",
            "simulation.duration=choice([0.2])",
            "--out",
            str(out),
            "--plot",
            str(png),
            "--no-progress",
        ]
    )
    assert code == 0
    text = capsys.readouterr().out
    assert "16/16 runs" in text and "status: ok 16" in text and "runs/s" in text and str(out) in text
    back = ftsc.load_montecarlo(out)
    assert len(back) == 16 and back.paths == ["plant.m", "simulation.duration"]
    assert png.stat().st_size > 10_000
    assert main(["montecarlo", "case1", "--n", "2", "--vary", "plant.mass=relative(0.1)", "--no-progress"]) == 2
    assert "plant.mass: unknown key" in capsys.readouterr().err


def test_cli_montecarlo_on_a_local_dask_cluster(tmp_path, capsys):
    # `--dask local`: a real LocalCluster on 127.0.0.1, the same bits as the
    # same batch run here; with port 8787 taken (a notebook's cluster, say) its
    # scheduler's HTTP server takes a free port without a warning
    pytest.importorskip("distributed")
    import socket
    import warnings

    from ftsc.cli import main

    args = ["montecarlo", "case1", "--n", "6", "--seed", "4", "--vary", "plant.m=relative(0.1)"]
    args += ["--vary", "simulation.duration=choice([0.2])", "--no-progress"]
    here, there = tmp_path / "here.csv", tmp_path / "there.csv"
    assert main([*args, "--out", str(here)]) == 0
    with socket.socket() as busy, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        busy.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            busy.bind(("127.0.0.1", 8787))
            busy.listen()
        except OSError:
            pass  # taken already: the case this is about
        assert main([*args, "--dask", "local", "--out", str(there)]) == 0
    assert not [w for w in caught if "8787" in str(w.message)], [str(w.message) for w in caught]
    assert "6/6 runs" in capsys.readouterr().out
    a, b = ftsc.load_montecarlo(here), ftsc.load_montecarlo(there)
    for c in ("plant.m", "IAE.x", "ISE.z", "status"):
        assert np.array_equal(a.table[c], b.table[c]), c


def test_robustness_figure(local):
    import matplotlib.pyplot as plt

    fig = ftsc.plot.montecarlo(local, metrics=("IAE.x", "IAE.z"), against="plant.m")
    try:
        assert len(fig.axes) == 4
        # labels carry units: "IAE.x [m·s]", "plant.m [kg]"
        assert fig.axes[0].get_xlabel().startswith("IAE.x [") and fig.axes[0].get_ylabel() == "runs"
        scatter = fig.axes[2]
        assert scatter.get_xlabel().startswith("plant.m [") and scatter.get_ylabel().startswith("IAE.x [")
        assert len(scatter.collections[0].get_offsets()) == len(local)
    finally:
        plt.close(fig)
    # one name alone is one column, not its letters; a misspelt one gets the closest
    fig = ftsc.plot.montecarlo(local, metrics="IAE.z")
    assert len(fig.axes) == 1 and fig.axes[0].get_xlabel().startswith("IAE.z [")
    plt.close(fig)
    with pytest.raises(
        ftsc.ConfigError, match=r"'IAE\.zz': not a column of the batch's table; did you mean 'IAE\.z'\?"
    ):
        ftsc.plot.montecarlo(local, metrics=["IAE.zz"])
    with pytest.raises(ftsc.ConfigError, match=r"'plant\.M': .*did you mean 'plant\.m'\?"):
        ftsc.plot.montecarlo(local, against="plant.M")
