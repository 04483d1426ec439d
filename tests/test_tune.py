"""ftsc.tune: the search space, a short seeded study that beats the paper's gains,
determinism, resuming from SQLite, Ctrl-C, constraints against the trials'
runs recomputed by ftsc.evaluate, the result's scenario and figure, and the
``ftsc tune`` command end to end."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ftsc
import ftsc.cli
from ftsc.evaluate import evaluate
from ftsc.tune import Param, categorical, integer, odd_pair, parse_space, real, tune

pytest.importorskip("optuna")

# Case II, short: the disturbance from 0.5 s, 2 s in all
BASE = ftsc.Scenario.builtin("case2-do").replace(
    {
        "simulation.duration": 2.0,
        "disturbance.0.t_on": 0.5,
        "disturbance.1.t_on": 0.5,
        "disturbance.2.t_on": 0.5,
    }
)
VARY = {"plant.m": "relative(0.2)", "disturbance.1.phase": "uniform(0, 6.283185307179586)"}
SPACE = {
    "controller.position.alpha": "0.5:5",
    "controller.position.tau": "0.05:1:log",
    "controller.position.p/r": "odd_pair(9)",
}
OBJECTIVE = "mean(IAE.x + IAE.y + IAE.z)"


def _study(**kw):
    args = dict(vary=VARY, n=4, trials=16, batch=8, seed=3, progress=False)
    args.update(kw)
    return tune(BASE, SPACE, OBJECTIVE, **args)


@pytest.fixture(scope="module")
def study():
    return _study()


# --- the space ----------------------------------------------------------------------------------
def test_odd_pairs_are_every_distinct_ratio_by_hand():
    pairs = odd_pair(9).pairs()
    want = sorted({r / p: (p, r) for p in (3, 5, 7, 9) for r in range(1, p, 2) if math.gcd(p, r) == 1}.items())
    assert pairs == [pr for _, pr in want]
    assert all(p % 2 and r % 2 and p > r > 0 for p, r in pairs)
    # 3/9 is 1/3: one law, one entry
    assert (9, 3) not in pairs and (3, 1) in pairs
    assert [r / p for p, r in pairs] == sorted(r / p for p, r in pairs)


def test_odd_pairs_above_one_keep_every_ratio_at_its_smallest_pair():
    from fractions import Fraction

    # by hand: odd 3 <= r < p <= 15; r/p = 1/3 is (p, r) = (9, 3) (and (15, 5)), 1/5 is (15, 3),
    # 3/5 is (5, 3) (and (15, 9))
    valid = [(p, r) for p in range(5, 16, 2) for r in range(3, p, 2)]
    smallest = {}
    for p, r in sorted(valid):
        smallest.setdefault(Fraction(r, p), (p, r))
    want = [smallest[q] for q in sorted(smallest)]
    pairs = odd_pair(15, 3).pairs()
    assert pairs == want and len(pairs) == 19
    assert {(9, 3), (15, 3), (5, 3)} <= set(pairs) and not {(15, 5), (15, 9)} & set(pairs)
    # with LOW = 1 every ratio's smallest pair is its reduced form: as before, the default spaces unchanged
    for high in (9, 15, 99):
        reduced = sorted({Fraction(r, p) for p in range(3, high + 1, 2) for r in range(1, p, 2)})
        assert odd_pair(high).pairs() == [(q.denominator, q.numerator) for q in reduced]


def test_a_scenario_whose_power_is_a_ratio_below_low_gets_its_baseline():
    # r/p = 1/3 is in odd_pair(3, 15) as (p, r) = (9, 3): the same power, the same runs
    sc = BASE.replace({"controller.position.p": 3, "controller.position.r": 1})
    res = tune(sc, {"controller.position.p/r": "odd_pair(3, 15)"}, OBJECTIVE, n=1, trials=1, progress=False)
    t = res.trials
    assert (t[0, "controller.position.p"], t[0, "controller.position.r"]) == (9, 3)
    assert res.baseline_value == evaluate(sc, [{}], n=1, seed=0, progress=False).score(OBJECTIVE)[0]


def test_a_stored_study_of_the_fewer_pairs_of_before_is_refused(tmp_path):
    import optuna

    url = f"sqlite:///{tmp_path / 'tune.db'}"
    key = "controller.position.p/r"
    kw = dict(n=1, trials=1, storage=url, progress=False)
    tune(BASE, {key: "odd_pair(3, 15)"}, OBJECTIVE, **kw)
    # a trial as ftsc made it when odd_pair(3, 15) had 17 pairs (no 1/3, no 1/5)
    stored = optuna.load_study(study_name="ftsc-case2-do", storage=url)
    old = optuna.distributions.IntDistribution(0, 16)
    stored.add_trial(optuna.trial.create_trial(params={key: 3}, distributions={key: old}, value=1.0))
    with pytest.raises(
        ftsc.ConfigError, match=r"space\.controller\.position\.p/r = odd_pair\(3, 15\): trial 1 indexes 17"
    ):
        tune(BASE, {key: "odd_pair(3, 15)"}, OBJECTIVE, **{**kw, "trials": 2})


def test_space_forms():
    space = parse_space(
        BASE,
        {
            "controller.position.alpha": "0.5:5",
            "controller.position.kn": "0.01:10:log",
            "controller.position.p/r": "odd_pair(3, 11)",
            "observer.position.kd": (10, 80),
            "controller.attitude.p": "3:9:int",
            "controller.attitude.alpha": "choice(1, 2, 4)",
        },
    )
    assert space["controller.position.alpha"] == real(0.5, 5)
    assert space["controller.position.kn"] == real(0.01, 10, log=True)
    assert space["controller.position.p/r"] == odd_pair(11, 3)
    assert space["observer.position.kd"] == real(10, 80)
    assert space["controller.attitude.p"] == integer(3, 9)
    assert space["controller.attitude.alpha"] == categorical([1, 2, 4])
    for p in space.values():  # the string form reads back
        assert parse_space(
            BASE, {"controller.position.beta" if p.kind != "odd_pair" else "controller.position.p/r": str(p)}
        )


@pytest.mark.parametrize(
    ("space", "match"),
    [
        ({"controller.position.alpah": "1:2"}, r"space\.controller\.position\.alpah.*did you mean 'alpha'"),
        ({"controller.kind": "1:2"}, "is not a number"),
        ({"controller.position.alpha": "2:1"}, "needs low < high"),
        ({"controller.position.alpha": "0:1:log"}, "log scale needs low > 0"),
        ({"controller.position.alpha": "1.5"}, "not a parameter"),
        ({"controller.position.alpha": "odd_pair(9)"}, "needs a key PATH/OTHER"),
        ({"controller.position.p/r": "1:9"}, "joins the two paths of an odd_pair only"),
        ({"controller.position.p/r": "odd_pair(8)"}, "must be an odd integer"),
        ({"controller.position.p/r": "odd_pair(9)", "controller.position.p": "3:9:int"}, "already tuned"),
        ({"controller.position.alpha": "1.5:2.5:int"}, "must be integers"),
        ({}, "give a mapping"),
        ({"simulation.seed": "0:100:int"}, r"^space\.simulation\.seed: a parameter set cannot set the runs' seed"),
    ],
)
def test_bad_space_is_a_config_error(space, match):
    with pytest.raises(ftsc.ConfigError, match=match):
        parse_space(BASE, space)


def test_tuned_and_varied_is_an_error():
    with pytest.raises(ftsc.ConfigError, match=r"vary\.controller\.position\.alpha: also in the space"):
        tune(BASE, SPACE, OBJECTIVE, vary={"controller.position.alpha": "uniform(1, 2)"}, trials=1, progress=False)
    with pytest.raises(ftsc.ConfigError, match="unknown sampler; did you mean 'cmaes'"):
        tune(BASE, SPACE, OBJECTIVE, sampler="cma", trials=1, progress=False)
    with pytest.raises(ftsc.ConfigError, match=r"objective = 'mean\(IAE\.x\) \+ IAE\.y'"):
        tune(BASE, SPACE, "mean(IAE.x) + IAE.y", trials=1, progress=False)


# --- a study --------------------------------------------------------------------------------------
def test_a_short_study_beats_the_papers_gains(study):
    assert len(study.study.trials) == 16 and not study.interrupted
    assert study.runs == 16 * 4
    trials = study.trials
    # trial 0 is the paper's gains, evaluated on the same samples
    assert trials[0, "controller.position.alpha"] == 1.5 and trials[0, "controller.position.p"] == 7
    assert study.best_value < study.baseline_value
    # the values are the objective of the trials' runs, recomputed by evaluate
    best = study.best_params
    own = {p: BASE[p] for p in best}
    again = evaluate(BASE, [own, best], vary=VARY, n=4, seed=3, progress=False).score(OBJECTIVE)
    assert again.tolist() == [study.baseline_value, study.best_value]
    # and the gain holds on samples it was not tuned on
    fresh = study.compare(n=8)
    assert fresh.seed == 4
    score = fresh.score(OBJECTIVE)
    assert score[1] < score[0]


def test_the_best_scenario_writes_toml_with_its_batch(study, tmp_path):
    sc = study.best_scenario
    for path, value in study.best_params.items():
        assert sc[path] == value
    assert sc.montecarlo == {
        "n": 4,
        "seed": 3,
        "vary": {k: str(ftsc.distributions.parse(k, v)) for k, v in VARY.items()},
    }
    sc.to_toml(tmp_path / "best.toml")
    back = ftsc.Scenario.from_toml(tmp_path / "best.toml")
    assert back == sc


def test_a_vary_table_gives_the_best_scenario_and_compare_and_resumes_as_its_string(tmp_path):
    import optuna

    url = f"sqlite:///{tmp_path / 'tune.db'}"
    space = {"controller.position.alpha": "0.5:5"}
    kw = dict(n=2, trials=2, batch=2, sampler="random", storage=url, progress=False)
    res = tune(BASE, space, OBJECTIVE, vary={"plant.m": {"dist": "relative", "fraction": 0.2}}, **kw)
    assert res.best_scenario.montecarlo["vary"] == {"plant.m": "relative(0.2)"}
    best = res.best_params
    fresh = res.compare(n=2)
    want = evaluate(BASE, [{"controller.position.alpha": 1.5}, best], vary={"plant.m": "relative(0.2)"}, n=2, seed=1)
    assert fresh.score(OBJECTIVE).tolist() == want.score(OBJECTIVE).tolist()
    # the same distribution written otherwise is the same study
    for same in ("relative(0.2)", "relative(0.20)", "relative(±0.2)", ftsc.distributions.relative(0.2)):
        assert tune(BASE, space, OBJECTIVE, vary={"plant.m": same}, **kw).runs == 0, same
    with pytest.raises(ftsc.ConfigError, match="was made with another vary"):
        tune(BASE, space, OBJECTIVE, vary={"plant.m": "relative(0.3)"}, **kw)
    # an earlier ftsc stored the form as given (the str() of a table, too)
    stored = optuna.load_study(study_name="ftsc-case2-do", storage=url)
    for old in ("relative(±0.20)", str({"dist": "relative", "fraction": 0.2})):
        stored.set_user_attr("ftsc", {**stored.user_attrs["ftsc"], "vary": {"plant.m": old}})
        assert tune(BASE, space, OBJECTIVE, vary={"plant.m": "relative(0.2)"}, **kw).runs == 0, old


def test_same_seed_same_study(study):
    again = _study()
    for c in study.trials.columns:
        a, b = np.asarray(again.trials[c]), np.asarray(study.trials[c])
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), c


@pytest.mark.parametrize("sampler", ["tpe", "random"])
def test_other_samplers(sampler):
    res = _study(sampler=sampler, trials=10, batch=5)
    assert len(res.study.trials) == 10 and res.best_value <= res.baseline_value


def test_plot(study):
    import matplotlib.pyplot as plt

    fig = study.plot()
    assert len([a for a in fig.axes if a.get_visible()]) == 1 + len(SPACE)
    plt.close(fig)
    fig, ax = plt.subplots()
    assert study.plot(ax=ax) is fig and ax.get_xlabel() == "trial"
    plt.close(fig)


def test_a_log_axis_is_labelled_in_plain_numbers():
    # tau's log axis spans a decade or so: matplotlib's default labels its minor
    # ticks 2×10⁻¹, 3×10⁻¹, … into each other; ours says 0.05, 0.1, 0.2, 0.5, 1
    import matplotlib.pyplot as plt

    study = _study(trials=4)
    fig = study.plot()
    fig.canvas.draw()
    tau = next(a for a in fig.axes if a.get_xlabel() == "controller.position.tau")
    assert tau.get_xscale() == "log"
    labels = [t.get_text() for t in tau.get_xticklabels(minor=False) + tau.get_xticklabels(minor=True)]
    shown = [x for x in labels if x]
    assert shown and all(float(x) > 0 for x in shown), labels  # plain numbers only, no mathtext
    lo, hi = tau.get_xlim()
    minor = [t for t in tau.get_xticklabels(minor=True) if t.get_text()]
    assert all(t.get_text().lstrip("0.")[0] in "25" for t in minor) and (hi > 30 * lo or minor), labels
    plt.close(fig)


# --- constraints and failures -------------------------------------------------------------------
def test_constraints_make_trials_infeasible_with_the_reason():
    import sys

    penalty = sys.modules["ftsc.tune"].PENALTY
    limit = 0.12
    res = _study(trials=8, constraints=[f"max(overshoot.x) <= {limit}"])
    trials = res.trials
    column = f"max(overshoot.x) <= {limit}"
    for k in range(len(trials)):
        params = {p: trials[k, p] for p in ("controller.position.alpha", "controller.position.tau")}
        params.update({p: int(trials[k, p]) for p in ("controller.position.p", "controller.position.r")})
        runs = evaluate(BASE, [params], vary=VARY, n=4, seed=3, progress=False)
        worst = float(np.max(runs.table["overshoot.x"]))
        assert trials[k, column] == worst
        assert trials[k, "value"] == runs.score(OBJECTIVE)[0]
        feasible = worst <= limit
        assert trials[k, "feasible"] == feasible and trials[k, "state"] == "COMPLETE"
        told = res.study.trials[k].value
        if feasible:
            assert told == trials[k, "value"] and trials[k, "reason"] == ""
        else:
            # above every feasible value, ranked by the violation: the sampler learns to avoid it
            assert "does not hold" in trials[k, "reason"]
            assert told == penalty * (1 + (worst - limit))
    assert not all(trials["feasible"]) and any(trials["feasible"])
    assert res.best_value == min(v for v, f in zip(trials["value"], trials["feasible"]) if f)


def test_no_feasible_trial():
    with pytest.warns(RuntimeWarning, match="no trial of 4 is feasible"):
        res = _study(trials=4, batch=4, constraints=["max(IAE.x) < 0"])
    assert res.best_params is None and res.best_scenario is None and math.isnan(res.best_value)
    assert not any(res.trials["feasible"]) and not res.baseline_feasible
    # the baseline's objective is known even so
    assert res.baseline_value == evaluate(BASE, [{}], vary=VARY, n=4, seed=3, progress=False).score(OBJECTIVE)[0]


def test_failed_runs_count_against_the_failure_rate():
    # gains whose scenario is invalid (tau <= 0) fail every run of their trial
    res = tune(
        BASE,
        {"controller.position.tau": "-1:1"},
        OBJECTIVE,
        n=2,
        trials=6,
        batch=6,
        seed=1,
        sampler="random",
        progress=False,
    )
    trials = res.trials
    bad = np.asarray(trials["controller.position.tau"]) <= 0
    assert bad.any() and (~bad).any()
    assert not np.asarray(trials["feasible"])[bad].any() and np.asarray(trials["feasible"])[~bad].all()
    assert all("failure rate 1 > 0" in r for r in np.asarray(trials["reason"])[bad])
    assert list(np.asarray(trials["failure_rate"])[bad]) == [1.0] * int(bad.sum())
    assert all(np.isnan(np.asarray(trials["value"])[bad]))


def test_a_callable_objective():
    res = tune(
        BASE, SPACE, lambda runs: float(np.mean(runs["IAE.x"])), vary=VARY, n=4, trials=4, batch=4, progress=False
    )
    runs = evaluate(BASE, [{}], vary=VARY, n=4, seed=0, progress=False)
    assert res.trials[0, "value"] == float(np.mean(runs.table["IAE.x"]))
    assert res.study.user_attrs["ftsc"]["objective"].startswith("callable")


# --- storage ------------------------------------------------------------------------------------------
def test_resume_from_sqlite(tmp_path, study):
    url = f"sqlite:///{tmp_path / 'tune.db'}"
    first = _study(trials=8, storage=url)
    assert len(first.study.trials) == 8 and first.runs == 8 * 4
    second = _study(trials=16, storage=url)
    assert second.runs == 8 * 4 and len(second.study.trials) == 16
    t1, t2 = first.trials, second.trials
    for k in range(8):  # the first session's trials are kept as they were
        assert t2.row(k) == t1.row(k)
    done = _study(trials=16, storage=url)
    assert done.runs == 0 and len(done.study.trials) == 16
    with pytest.raises(ftsc.ConfigError, match="was made with another objective"):
        tune(BASE, SPACE, "mean(IAE.x)", vary=VARY, n=4, trials=16, seed=3, storage=url, progress=False)
    with pytest.raises(ftsc.ConfigError, match="was made with another n"):
        _study(n=5, storage=url)


def test_ctrl_c_keeps_finished_trials_and_resumes(tmp_path, monkeypatch):
    import sys

    module = sys.modules["ftsc.tune"]  # ftsc.tune is the function

    url = f"sqlite:///{tmp_path / 'tune.db'}"
    real_evaluate = module.evaluate
    calls = []

    def interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real_evaluate(*args, **kwargs)

    monkeypatch.setattr(module, "evaluate", interrupted)
    # call 1 checks the inputs, call 2 runs the first batch of 8 trials, call 3 is stopped
    res = _study(trials=16, storage=url)
    assert res.interrupted and len(calls) == 3
    states = list(res.trials["state"])
    assert states[:8] == ["COMPLETE"] * 8 and states[8:] == ["FAIL"] * 8 and all(res.trials["feasible"][:8])
    assert list(res.trials["reason"][8:]) == ["interrupted"] * 8
    monkeypatch.setattr(module, "evaluate", real_evaluate)
    again = _study(trials=16, storage=url)
    # the interrupted trials do not count: 8 more are run
    assert not again.interrupted and again.runs == 8 * 4
    assert sum(again.trials["feasible"]) == 16


def test_ctrl_c_in_the_first_batch_keeps_the_baseline_for_the_resumed_study(tmp_path):
    # Ctrl-C in a callable objective takes the path of SIGINT; at its first call the
    # baseline trial (trial 0) is interrupted with the rest of its batch
    url = f"sqlite:///{tmp_path / 'tune.db'}"
    calls = []

    def objective(runs):
        calls.append(1)
        if len(calls) == 1:
            raise KeyboardInterrupt
        return float(np.mean(runs["IAE.x"]))

    kw = dict(vary=VARY, n=2, trials=4, batch=2, sampler="random", storage=url, progress=False)
    space = {"controller.position.alpha": "0.5:5:log"}
    first = tune(BASE, space, objective, **kw)
    assert first.interrupted and list(first.trials["reason"]) == ["interrupted"] * 2
    assert math.isnan(first.baseline_value)
    again = tune(BASE, space, objective, **kw)
    assert not again.interrupted and list(again.trials["state"]).count("COMPLETE") == 4
    own = evaluate(BASE, [{}], vary=VARY, n=2, seed=0, progress=False)
    assert again.baseline_value == float(np.mean(own.table["IAE.x"]))
    assert again.baseline_feasible
    baselines = [t for t in again.study.trials if t.user_attrs["ftsc"].get("baseline") and t.state.name == "COMPLETE"]
    assert [t.params for t in baselines] == [{"controller.position.alpha": 1.5}]
    # once it is done it is not run again
    more = tune(BASE, space, objective, **{**kw, "trials": 6})
    assert more.runs == 2 * 2 and more.baseline_value == again.baseline_value
    marked = [t.state.name for t in more.study.trials if t.user_attrs["ftsc"].get("baseline")]
    assert marked == ["FAIL", "COMPLETE"]  # the interrupted one, the one run anew


def test_params_are_plain_python(study):
    assert isinstance(study.best_params["controller.position.p"], int)
    assert isinstance(study.space["controller.position.alpha"], Param)


_IN_A_NOTEBOOK_WITHOUT_IPYWIDGETS = """
import sys, types, warnings

class ZMQInteractiveShell:  # a Jupyter kernel, as tqdm.autonotebook recognises one
    pass

ipython = types.ModuleType("IPython")
ipython.get_ipython = lambda: ZMQInteractiveShell()
sys.modules["IPython"] = ipython
sys.modules["ipykernel.zmqshell"] = types.ModuleType("ipykernel.zmqshell")
sys.modules["ipywidgets"] = None
warnings.simplefilter("always")

import ftsc

assert "optuna" not in sys.modules and "tqdm.autonotebook" not in sys.modules
sc = ftsc.Scenario.builtin("case2-do").replace({"simulation.duration": 0.2})
ftsc.tune(sc, {"controller.position.alpha": "0.5:5"}, "mean(IAE.x)", n=1, trials=1, progress=False)
assert "tqdm.autonotebook" in sys.modules  # Optuna's tqdm.auto looked for a notebook, and found one
from tqdm.std import TqdmWarning

warnings.warn("IProgress not found (anyone else's)", TqdmWarning)  # still shown: the filter was the import's only
"""


def test_in_a_notebook_without_ipywidgets_tune_prints_no_tqdm_warning():
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-c", _IN_A_NOTEBOOK_WITHOUT_IPYWIDGETS], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stderr.count("IProgress not found") == 1 and "anyone else's" in done.stderr, done.stderr


def test_what_docs_tuning_says_of_the_space_and_of_errors_holds():
    import importlib
    import pathlib
    import re

    text = (pathlib.Path(__file__).parents[1] / "docs" / "tuning.md").read_text(encoding="utf-8")
    flat = " ".join(text.split())
    # every Python name it gives is reachable as written (ftsc.tune is the function: no ftsc.tune.real)
    for dotted in re.findall(r"\bftsc\.tune\.(\w+)", text):
        assert hasattr(ftsc.tune, dotted), f"docs/tuning.md: ftsc.tune.{dotted}"
    (names,) = re.findall(r"from ftsc\.tune import ([\w, ]+)", flat)
    for name in names.split(", "):
        assert hasattr(importlib.import_module("ftsc.tune"), name), name
    # the messages it quotes are the ones a user gets
    (misspelt,) = re.findall(r"\(`('IAE\.q': unknown name; did you mean '[^']+'\?)`\)", flat)
    (unaggregated,) = re.findall(r"\(`(a metric column is a value per run: [^`]+)`\)", flat)
    for expr, quoted in (("mean(IAE.q)", misspelt), ("IAE.y", unaggregated)):
        with pytest.raises(ftsc.ConfigError) as e:
            tune(BASE, SPACE, expr, trials=1, progress=False)
        assert quoted in str(e.value)


# --- the command ------------------------------------------------------------------------------------
def _cli(tmp_path, *extra):
    base = tmp_path / "short.toml"
    if not base.exists():
        BASE.to_toml(base)
    args = [
        "tune",
        str(base),
        "--space",
        "controller.position.alpha=0.5:5",
        "--space",
        "controller.position.p/r=odd_pair(9)",
        "--objective",
        OBJECTIVE,
        "--vary",
        "plant.m=relative(0.2)",
        "--n",
        "3",
        "--batch",
        "4",
        "--no-progress",
        *extra,
    ]
    return ftsc.cli.main(args)


def test_cli_tune_end_to_end(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out, csv, png = tmp_path / "best.toml", tmp_path / "trials.csv", tmp_path / "tune.png"
    assert _cli(tmp_path, "--trials", "4", "--out", str(out), "--trials-out", str(csv), "--plot", str(png)) == 0
    text = capsys.readouterr().out
    assert "study 'ftsc-case2-do' in sqlite:///ftsc-tune.db: 4 trials" in text and (tmp_path / "ftsc-tune.db").exists()
    best = ftsc.Scenario.from_toml(out)
    assert best.montecarlo["n"] == 3 and best["controller.position.p"] % 2 == 1
    assert csv.read_text().startswith("trial,state,feasible,value,controller.position.alpha") and png.stat().st_size > 0
    # the same command with more trials resumes the study
    assert _cli(tmp_path, "--trials", "8") == 0
    text = capsys.readouterr().out
    assert "8 trials" in text and "this session: 12 runs" in text


def test_cli_tune_counts_the_trials_that_count(tmp_path, capsys, monkeypatch):
    # interrupted trials are run anew and do not count toward --trials: the count says so
    import sys

    module = sys.modules["ftsc.tune"]
    monkeypatch.chdir(tmp_path)
    real_evaluate, calls = module.evaluate, []

    def interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 3:  # the check, the first batch of 4, then Ctrl-C
            raise KeyboardInterrupt
        return real_evaluate(*args, **kwargs)

    monkeypatch.setattr(module, "evaluate", interrupted)
    assert _cli(tmp_path, "--trials", "8") == 130
    assert ": 4 trials (+4 interrupted, not counted) (interrupted; run the same command to resume)" in (
        capsys.readouterr().out
    )
    monkeypatch.setattr(module, "evaluate", real_evaluate)
    assert _cli(tmp_path, "--trials", "8") == 0
    assert ": 8 trials (+4 interrupted, not counted)\n" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["--objective", "mean(IAE.x) + IAE.y"], "a metric column is a value per run"),
        (["--out", "best.txt"], "--out best.txt: give a file name ending in .toml"),
        (["--space", "controller.position.alpah=1:2"], "did you mean 'alpha'"),
        (["--constraint", "max(IAE.x)"], "one comparison"),
        (["--sampler", "grid"], "unknown sampler"),
    ],
)
def test_cli_tune_errors_are_one_line(tmp_path, capsys, monkeypatch, extra, match):
    monkeypatch.chdir(tmp_path)
    assert _cli(tmp_path, "--trials", "2", *extra) == 2
    err = capsys.readouterr().err
    assert match in err and err.startswith("ftsc tune: error: ") and err.count("\n") == 1
    assert not (tmp_path / "best.txt").exists() and not (tmp_path / "ftsc-tune.db").exists()


def test_without_optuna_the_error_says_what_to_install(monkeypatch, tmp_path, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "optuna", None)  # import optuna raises ImportError
    with pytest.raises(ImportError, match=r"pip install 'ftsc\[tune\]'"):
        tune(BASE, SPACE, OBJECTIVE, n=1, trials=1, progress=False)
    monkeypatch.chdir(tmp_path)
    assert _cli(tmp_path, "--trials", "1") == 1
    err = capsys.readouterr().err
    assert err.startswith("ftsc tune: error: ") and "pip install 'ftsc[tune]'" in err and err.count("\n") == 1


def test_a_saturation_time_constraint():
    sc = BASE.replace({"actuators.saturation": True, "actuators.omega_max": 1200.0})
    limit = "max(saturation_time) <= 0.3"
    with pytest.warns(RuntimeWarning, match=r"constraint max\(saturation_time\) <= 0\.3 does not hold in 4 of 4"):
        res = tune(
            sc,
            {"controller.position.kn": "0.5:3"},
            OBJECTIVE,
            vary=VARY,
            n=3,
            trials=4,
            batch=4,
            constraints=[limit],
            progress=False,
        )
    t = res.trials
    for k in range(len(t)):
        runs = evaluate(
            sc,
            {"controller.position.kn": [t[k, "controller.position.kn"]]},
            vary=VARY,
            n=3,
            seed=0,
            signals=["rotor_speed"],
            progress=False,
        )
        assert t[k, limit] == runs.score("max(saturation_time)")[0]
        assert t[k, "feasible"] == (t[k, limit] <= 0.3)


def test_an_odd_pair_is_for_odd_integer_fields():
    sc = ftsc.Scenario.builtin("case1")
    assert set(parse_space(sc, {"controller.attitude.p/r": "odd_pair(15)"})) == {"controller.attitude.p/r"}
    with pytest.raises(ftsc.ConfigError, match=r"controller\.position\.alpha = 1\.5 is not an odd integer; odd_pair"):
        parse_space(sc, {"controller.position.alpha/beta": "odd_pair(15)"})


def test_a_study_without_a_feasible_trial_says_why():
    # which constraint never held, in how many trials, and the closest one
    with pytest.warns(RuntimeWarning, match=r"^ftsc\.tune: no trial of 3 is feasible: constraint mean\(IAE\.x\) < 0 "):
        res = tune(BASE, SPACE, OBJECTIVE, constraints=["mean(IAE.x) < 0"], n=2, trials=3, batch=3, progress=False)
    assert res.best_params is None
    closest = min(res.trials["mean(IAE.x) < 0"])
    assert res.why_infeasible == (
        f"no trial of 3 is feasible: constraint mean(IAE.x) < 0 does not hold in 3 of 3 (closest {closest:.4g} vs 0)"
    )
    with pytest.raises(ftsc.ConfigError, match=r"^compare: nothing to compare: no trial of 3 is feasible"):
        res.compare()
    # a study with a feasible trial has nothing to say
    assert _study(trials=2).why_infeasible == ""
