"""ftsc.evaluate: parameter sets over common Monte Carlo samples. Rows against
single simulate() runs built by hand, the samples against monte_carlo's, the
input forms, failure marking, executors, and the objective language against
numpy by hand."""

from __future__ import annotations

import concurrent.futures as cf

import numpy as np
import pytest

import ftsc
from ftsc import schema
from ftsc.evaluate import AGGREGATES, Expression, aggregate, evaluate
from ftsc.montecarlo_result import METRIC_COLUMNS

# short runs of Case II (the disturbance starts at 0.3 s), so each test takes a moment
BASE = ftsc.Scenario.builtin("case2-do").replace(
    {
        "simulation.duration": 1.0,
        "disturbance.0.t_on": 0.3,
        "disturbance.1.t_on": 0.3,
        "disturbance.2.t_on": 0.3,
    }
)
VARY = {"plant.m": "relative(0.2)", "disturbance.1.phase": "uniform(0, 6.283185307179586)", "plant.Ix": "relative(0.2)"}
PARAMS = {"controller.position.alpha": [1.5, 2.5, 1.0], "controller.position.tau": [0.2, 0.3, 0.15]}


@pytest.fixture(scope="module")
def res():
    return evaluate(BASE, PARAMS, vary=VARY, n=5, seed=11, progress=False)


def test_shape_and_indices(res):
    assert res.sets == 3 and res.n == 5 and len(res) == 15 and not res.partial
    assert res.table["set"].tolist() == [k for k in range(3) for _ in range(5)]
    assert res.table["sample"].tolist() == list(range(5)) * 3
    assert res.table["controller.position.alpha"].tolist() == [1.5] * 5 + [2.5] * 5 + [1.0] * 5
    assert np.all(res.ok) and res.complete.all()
    assert set(METRIC_COLUMNS) <= set(res.table)


def test_rows_are_simulate_of_a_hand_built_scenario(res):
    # the set's fields and the sample's drawn values, put into the scenario by hand:
    # simulate() of it gives the row's metrics bit for bit
    for k in range(res.sets):
        for j in (0, 3):
            row = (res.table["set"] == k) & (res.table["sample"] == j)
            fields = {p: PARAMS[p][k] for p in PARAMS}
            fields.update({p: float(res.table[p][row][0]) for p in VARY})
            single = ftsc.simulate(BASE.replace(fields))
            for c in METRIC_COLUMNS:
                metric, channel = c.split(".")
                i = schema.metric_channels(metric).index(channel)
                a, b = res.table[c][row][0], single.metrics[metric][i]
                assert (a == b) or (np.isnan(a) and np.isnan(b)), (k, j, c)
            # and scenario_of(k, j) is that scenario (the run's seed aside)
            again = ftsc.simulate(res.scenario_of(k, j))
            assert np.array_equal(again.metrics["IAE"], single.metrics["IAE"])


def test_common_random_numbers(res):
    # sample j draws the same values for every set: those of run j of monte_carlo
    mc = ftsc.monte_carlo(BASE, 5, seed=11, vary=VARY, progress=False)
    for p in VARY:
        per_set = res.values(p)
        assert np.array_equal(per_set[0], per_set[1]) and np.array_equal(per_set[0], per_set[2])
        assert np.array_equal(per_set[0], mc.table[p])
    # set 0 is the scenario as it is: its rows are the batch's, bit for bit
    first = res.set(0)
    for c in METRIC_COLUMNS:
        assert np.array_equal(first.table[c], mc.table[c], equal_nan=True), c


def test_each_set_is_a_monte_carlo_batch_of_its_scenario(res):
    sc = BASE.replace({p: PARAMS[p][2] for p in PARAMS})
    mc = ftsc.monte_carlo(sc, 5, seed=11, vary=VARY, progress=False)
    assert np.array_equal(res.set(2).table["IAE.y"], mc.table["IAE.y"])
    assert res.set(2).scenario == sc


def test_input_forms_give_the_same_table(res):
    listed = [{p: PARAMS[p][k] for p in PARAMS} for k in range(3)]
    table = ftsc.Table(PARAMS, index=[0, 1, 2], index_name="set")
    arrays = {p: np.array(v) for p, v in PARAMS.items()}
    for form in (listed, table, arrays):
        other = evaluate(BASE, form, vary=VARY, n=5, seed=11, progress=False)
        assert np.array_equal(other.table["IAE.x"], res.table["IAE.x"])
    pd = pytest.importorskip("pandas")
    other = evaluate(BASE, pd.DataFrame(PARAMS), vary=VARY, n=5, seed=11, progress=False)
    assert np.array_equal(other.table["ITAE.z"], res.table["ITAE.z"])
    df = other.to_pandas()
    assert list(df["set"]) == list(other.table["set"]) and df.attrs["n"] == 5


def test_threads_and_executors_do_not_change_the_bits(res):
    one = evaluate(BASE, PARAMS, vary=VARY, n=5, seed=11, threads=1, chunk_size=2, progress=False)
    with cf.ThreadPoolExecutor(2) as ex:
        pooled = evaluate(BASE, PARAMS, vary=VARY, n=5, seed=11, executor=ex, progress=False)
    # a process pool ships run_set_chunk by name and the chunks as plain data (as Dask does)
    with cf.ProcessPoolExecutor(1) as ex:
        shipped = evaluate(BASE, PARAMS, vary=VARY, n=5, seed=11, executor=ex, chunk_size=3, progress=False)
    for other in (one, pooled, shipped):
        for c in ("IAE.x", "effort.Uz", "plant.m"):
            assert np.array_equal(other.table[c], res.table[c])


def test_identical_on_a_dask_local_cluster(res, dask_executor):
    on_dask = evaluate(BASE, PARAMS, vary=VARY, n=5, seed=11, executor=dask_executor(1), threads=1, progress=False)
    for c in ("IAE.x", "chattering.tau_z", "disturbance.1.phase"):
        assert np.array_equal(on_dask.table[c], res.table[c])


def test_an_invalid_set_is_marked_and_the_others_run():
    r = evaluate(BASE, {"controller.position.p": [7, 6]}, n=2, progress=False)
    assert r.table["status"].tolist() == ["ok", "ok", "invalid", "invalid"]
    assert "controller.position.p" in r.table["message"][2] and r.scenarios[1] is None
    assert np.isnan(r.table["IAE.x"][2:]).all() and r.failure_rates.tolist() == [0.0, 1.0]
    with pytest.raises(ftsc.ConfigError, match="set 1"):
        r.scenario_of(1, 0)


def test_a_set_cannot_set_the_runs_seed():
    # the batch seeds sample j of every set alike, so a set's own seed would be
    # overwritten: both sets would run the same draws (docs/semantics.md §22)
    with pytest.raises(ftsc.ConfigError, match=r"^params\.simulation\.seed: a parameter set cannot set the runs' seed"):
        evaluate(BASE, {"simulation.seed": [1, 2]}, n=2, progress=False)
    # nor by a whole [simulation] table
    with pytest.raises(ftsc.ConfigError, match=r"^params\[0\]: a parameter set cannot set the runs' seed"):
        evaluate(BASE, [{"simulation": {"seed": 5}}, {"simulation": {"seed": 9}}], n=2, progress=False)
    # varying it over the samples is the way to get other draws
    r = evaluate(BASE, [{}], vary={"simulation.seed": "choice([1, 2])"}, n=2, progress=False)
    assert r.table["status"].tolist() == ["ok", "ok"]


def test_one_set_of_the_scenario_itself_and_kind_changes():
    r = evaluate(BASE, [{}], n=1, progress=False)
    assert np.array_equal(r.table["IAE.x"], [ftsc.simulate(BASE).metrics["IAE"][0]])
    # a new kind replaces the controller table first, so its gains may be set
    t = evaluate(BASE, {"controller.kind": ["tsmc"], "controller.position.k1": [2.0]}, n=1, progress=False)
    sc = BASE.replace({"controller.kind": "tsmc", "controller.position.k1": 2.0})
    assert t.table["controller.kind"].tolist() == ["tsmc"]
    assert np.array_equal(t.table["IAE.y"], [ftsc.simulate(sc).metrics["IAE"][1]])


@pytest.mark.parametrize(
    ("params", "vary", "match"),
    [
        ({"plant.m": [0.6, 0.7]}, {"plant.m": "relative(0.1)"}, r"vary\.plant\.m: also set by params"),
        ({"controller.position.alpah": [1.0]}, None, r"params\.controller\.position\.alpah.*did you mean 'alpha'"),
        ({"controller.position.alpha": [1.0, 2.0], "controller.position.tau": [0.1]}, None, "all of one length"),
        ({"controller.position.alpha": 1.0}, None, r"must be an array of values, one per parameter set"),
        ([{"controller.position.alpha": 1.0}, {"controller.position.tau": 1.0}], None, "every set must set the same"),
        ({}, None, "no field to set"),
        ([], None, "no parameter set"),
        ("alpha", None, "must be a mapping"),
        ({"controller.position.alpha": [1.0]}, {"plant.q": "relative(0.1)"}, r"plant\.q"),
    ],
)
def test_bad_input_is_a_config_error(params, vary, match):
    with pytest.raises(ftsc.ConfigError, match=match):
        evaluate(BASE, params, vary=vary, n=2, progress=False)


def test_accessors_take_one_column_and_refuse_what_is_not_there(res):
    one = res.summary("IAE.x")
    assert one["mean(IAE.x)"].tolist() == pytest.approx([np.mean(res.set(k).table["IAE.x"]) for k in range(3)])
    with pytest.raises(ftsc.ConfigError, match=r"'IAE\.q' is not a column of the table; did you mean 'IAE\.x'\?"):
        res.summary(["IAE.q"])
    # a sample after the n run is the sampler's next, as in a batch; sets are [0, K)
    assert res.scenario_of(0, 5) == res.set(0).scenario_of(5)
    with pytest.raises(ftsc.ConfigError, match=r"^sample = -1: must be an integer in \[0, 2\^63\)"):
        res.scenario_of(0, -1)
    with pytest.raises(ftsc.ConfigError, match=r"^set = 3: must be an integer in \[0, 3\)"):
        res.scenario_of(3, 0)


# --- the expression language -------------------------------------------------------------------
def test_score_against_numpy_by_hand(res):
    got = res.score("mean(IAE.x + IAE.y) + 0.5 * p95(effort.Uz) - std(abs(final_error.x)) / 2 ** 2")
    for k in range(res.sets):
        t = res.set(k).table
        want = (
            np.mean(t["IAE.x"] + t["IAE.y"])
            + 0.5 * np.percentile(t["effort.Uz"], 95)
            - np.std(np.abs(t["final_error.x"]), ddof=1) / 4
        )
        assert got[k] == pytest.approx(want, rel=1e-12)
    summary = res.summary(("IAE.x",), stat="p50")
    assert summary["p50(IAE.x)"].tolist() == [np.median(res.set(k).table["IAE.x"]) for k in range(3)]


def test_aggregates_by_hand():
    x = np.array([3.0, 1.0, 2.0, 10.0])
    assert [aggregate(a, x) for a in AGGREGATES] == [4.0, 2.5, 10.0, 1.0, pytest.approx(np.std(x, ddof=1))]
    assert aggregate("p50", x) == 2.5 and aggregate("p99_5", x) == pytest.approx(np.percentile(x, 99.5))
    assert np.isnan(aggregate("mean", np.array([]))) and aggregate("std", np.array([2.0])) == 0.0
    assert np.isnan(aggregate("max", np.array([1.0, np.nan])))


def test_constraints_by_hand(res):
    r = res.set(1)
    worst = float(np.max(r.table["overshoot.x"]))
    assert Expression(f"max(overshoot.x) <= {worst!r}", compare=True).holds(r)
    assert not Expression(f"max(overshoot.x) < {worst!r}", compare=True).holds(r)
    c = Expression("p50(IAE.x) <= 0", compare=True)
    assert c.violation(r) == pytest.approx(np.median(r.table["IAE.x"]))
    assert Expression("failure_rate <= 0", compare=True).holds(r)
    assert Expression("divergence_rate + failure_rate", "objective").value(r) == 0.0


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("mean(ISE.xx)", r"'ISE\.xx': unknown name; did you mean 'ISE\.x'"),
        ("mean(IAE.x) + IAE.y", r"'IAE\.y': a metric column is a value per run: aggregate it, e\.g\. mean\(IAE\.y\)"),
        ("avg(IAE.x)", r"'avg\(IAE\.x\)': unknown aggregate"),
        ("mean(mean(IAE.x))", "aggregates do not nest"),
        ("__import__('os').system('true')", "not an aggregate"),
        ("mean(IAE.x) if 1 else 0", "not allowed"),
        ("mean(IAE.x) < 1", "not allowed"),
        ("mean(IAE.x) // 2", r"only \+ - \* / \*\* are allowed"),
        ("mean(IAE.x", "not an expression"),
        ("mean(IAE.x, IAE.y)", "takes one argument"),
        ("mean(failure_rate)", "outside the aggregate"),
        ("abs(IAE.x)", "inside an aggregate"),
        ("mean(IAE.x.y)", "not allowed inside an aggregate"),
        ("mean('IAE.x')", "not allowed inside an aggregate"),
        ("mean(True)", "not allowed inside an aggregate"),
        ("falure_rate", r"did you mean 'failure_rate'"),
        ("p101(IAE.x)", "unknown aggregate"),
    ],
)
def test_objective_errors_name_the_token(text, match):
    with pytest.raises(ftsc.ConfigError, match=match) as e:
        Expression(text, "objective")
    assert str(e.value).startswith("objective = ") and "\n" not in str(e.value)


def test_constraint_errors():
    with pytest.raises(ftsc.ConfigError, match="one comparison"):
        Expression("max(IAE.x)", "constraint", compare=True)
    with pytest.raises(ftsc.ConfigError, match="one comparison"):
        Expression("0 < max(IAE.x) < 1", "constraint", compare=True)
    with pytest.raises(ftsc.ConfigError, match="must be a string"):
        Expression(3, "objective")  # type: ignore[arg-type]


# --- saturation time (from the kept rotor speeds) ------------------------------------------------
def test_saturation_time_by_hand():
    from ftsc.evaluate import saturation_time

    sc = BASE.replace({"actuators.saturation": True, "actuators.omega_max": 1200.0})
    r = evaluate(sc, {"controller.position.kn": [1.0, 2.0]}, vary=VARY, n=3, signals=["rotor_speed"], progress=False)
    for k in range(2):
        got = saturation_time(r.set(k))
        for j in range(3):
            run = ftsc.simulate(r.scenario_of(k, j))
            w, t = run.rotor_speed, run.t
            at = ((w >= 1200.0 * (1 - 1e-6)) | (w <= 1200.0 * 1e-6)).any(axis=1)
            want = float(np.sum(np.diff(t)[at[:-1]]))
            assert got[j] == pytest.approx(want, rel=1e-12, abs=1e-12)
        assert r.score("max(saturation_time)")[k] == np.max(got)
    assert 0 < np.max(saturation_time(r.set(0))) < 1.0
    # without the rotor speeds kept, saturation_time says what to ask for
    plain = evaluate(sc, [{}], n=1, progress=False)
    with pytest.raises(ftsc.ConfigError, match=r"signals=\['rotor_speed'\]"):
        plain.score("max(saturation_time)")
    assert Expression("max(saturation_time) <= 0.5", compare=True).signals == ["rotor_speed"]
    assert Expression("mean(IAE.x)").signals == []


# --- kept signals on each set's own grid ---------------------------------------------------------
@pytest.mark.parametrize(
    ("params", "rows"),
    [
        ({"simulation.duration": [1.0, 0.5]}, [1001, 501]),  # round(T / dt) + 1 rows
        ({"simulation.record_every": [1, 10]}, [1001, 101]),  # floor(1000 / every) + 1 rows
    ],
)
def test_kept_signals_follow_each_sets_grid(params, rows):
    r = evaluate(BASE, params, vary={"plant.m": "relative(0.2)"}, n=3, signals=["position"], progress=False)
    for k in range(2):
        traj = r.set(k).trajectories
        assert traj["position"].shape == (3, rows[k], 3) and traj["t"].shape == (rows[k],)
        for j in (0, 2):
            one = ftsc.simulate(r.scenario_of(k, j))
            assert traj["position"][j].tobytes() == one.position.tobytes(), (k, j)
            assert traj["t"].tobytes() == one.t.tobytes()


def test_the_memory_check_counts_the_longest_set():
    # the second set's 1001 rows, not the scenario's 101, bound what the runs keep
    short = BASE.replace({"simulation.duration": 0.1})
    with pytest.raises(ftsc.ConfigError, match=r"trajectories of 4 runs × 1001 samples"):
        evaluate(short, {"simulation.duration": [0.1, 1.0]}, n=2, signals=["position"], max_memory=1, progress=False)


def test_a_varied_grid_with_kept_signals_is_refused_before_running(monkeypatch):
    import importlib

    module = importlib.import_module("ftsc.evaluate")  # ftsc.evaluate is also the function

    def never(*args, **kwargs):
        raise AssertionError("the chunks ran")

    monkeypatch.setattr(module, "_run_chunks", never)
    with pytest.raises(ftsc.ConfigError, match=r"^montecarlo\.vary\.simulation\.dt = choice.*\(signals=None\)"):
        evaluate(BASE, [{}], vary={"simulation.dt": "choice([0.001, 0.002])"}, n=2, signals=["t"], progress=False)
