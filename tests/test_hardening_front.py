"""The Python front's part of the hardening (issue #16, and #15 items 6 and 8):
bad input escapes only as a ConfigError naming where, with values in messages
cut short; list lengths are checked before their elements; a Monte Carlo batch
checks its memory before it runs, keeps a bounded number of chunks in flight and
keeps every finished chunk on Ctrl-C; the progress bar shows in Jupyter without
tqdm's warning; the CLI checks its outputs before a batch, reports every user
error in one line and never loses a finished batch; the loaders check what they
read; the report's claim-3 note agrees with its table."""

from __future__ import annotations

import concurrent.futures as cf
import io
import json
import math
import re
import sys
import types
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest

import ftsc
from ftsc import ConfigError, Scenario, cli, montecarlo, schema
from ftsc.errors import FileFormatError
from ftsc.montecarlo_result import METRIC_COLUMNS

SHORT = Scenario.builtin("case1").replace({"simulation.duration": 0.2})
MASS = {"plant.m": ftsc.relative(0.2)}


def _same(a: ftsc.MonteCarloResult, b: ftsc.MonteCarloResult, runs: np.ndarray | None = None) -> None:
    """`a` holds exactly the runs `runs` of `b` (all of them by default), bit for bit."""
    idx = np.arange(len(b)) if runs is None else runs
    assert list(a.table) == list(b.table)
    for k in a.table:
        x, y = a.table[k], b.table[k][idx]
        if x.dtype.kind == "f":
            assert x.tobytes() == y.tobytes(), k
        else:
            assert np.array_equal(x, y), k


# --- bad input: a ConfigError naming where ------------------------------------------------
def test_a_file_that_is_not_utf8_is_named(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes('description = "café"\n'.encode("latin-1"))
    with pytest.raises(ConfigError, match=r"latin1\.toml: not valid TOML: the file is not UTF-8 text \(byte 18"):
        Scenario.from_toml(path)
    with pytest.raises(ConfigError, match=r"latin1\.toml"):
        ftsc.simulate(path)


def test_nesting_deeper_than_python_recurses_is_named():
    deep = "v = " + "[" * 5000 + "]" * 5000
    with pytest.raises(ConfigError, match="nested too deeply"):
        Scenario.from_toml_string(deep)
    nested: list = []
    for _ in range(5000):
        nested = [nested]
    for data in (
        {"initial": {"position": [nested, 0.0, 0.0]}},
        {"disturbance": [{"amplitude": nested}]},
        {"montecarlo": {"n": 2, "vary": {"plant.m": {"dist": nested}}}},
    ):
        with pytest.raises(ConfigError) as info:
            Scenario(data)
        assert len(str(info.value)) < 400
    with pytest.raises(ConfigError, match=r"montecarlo\.vary\.plant\.m"):
        ftsc.monte_carlo(SHORT, 2, vary={"plant.m": "choice(" + "[" * 1000 + "]" * 1000 + ")"}, progress=False)


@pytest.mark.parametrize(
    "text,path",
    [
        ("[simulation]\ndt = 1" + "0" * 400, "simulation.dt"),
        ("[simulation]\nseed = 1" + "0" * 400, "simulation.seed"),
        ("[initial]\nposition = [0, 1" + "0" * 400 + ", 0]", "initial.position.1"),
        ("[simulation]\ndt = 1" + "0" * 5000, None),  # past Python's int-string limit
    ],
)
def test_integers_too_large_for_a_float_are_named(text, path):
    with pytest.raises(ConfigError) as info:
        Scenario.from_toml_string(text)
    if path:
        assert str(info.value).startswith(f"{path} = <an integer of about")
    assert len(str(info.value)) < 300


@pytest.mark.parametrize(
    "path,message",
    [
        ("simulation.dt.x", r"simulation.dt.x: simulation.dt is 0.001, a value, not a table or an array"),
        ("initial.position.0.x", r"initial.position.0 is 0.0, a value"),
        ("name.x", r"name is 'scenario', a value"),
        ("simulation..dt", r"an empty part between dots"),
        ("disturbance.0.amplitude", r"disturbance has no element 0 \(it has 0\)"),
    ],
)
def test_an_override_path_that_goes_nowhere_is_named(path, message):
    with pytest.raises(ConfigError, match=message):
        Scenario().replace({path: 1.0})


def test_override_keys_and_mappings_must_be_what_they_say():
    with pytest.raises(ConfigError, match="a field path must be a string"):
        Scenario().replace({1: 2.0})
    with pytest.raises(ConfigError, match="overrides = \\[1, 2\\]: must be a mapping"):
        Scenario().replace([1, 2])


def test_a_misspelt_vary_path_in_a_file_is_named(tmp_path):
    path = tmp_path / "mc.toml"
    path.write_text('[montecarlo]\nn = 4\n[montecarlo.vary]\n"plant.mm" = "relative(0.1)"\n', encoding="utf-8")
    with pytest.raises(ConfigError, match=r"mc\.toml: montecarlo\.vary\.plant\.mm: unknown key; did you mean 'm'"):
        Scenario.from_toml(path)


@pytest.mark.parametrize("data", [0, None, [], "case1", 1.5, b"", ("a", 1)])
def test_a_scenario_must_be_a_table(data):
    with pytest.raises(ConfigError, match=r"^scenario = .*: must be a table"):
        Scenario(data)


def test_scenario_without_an_argument_is_the_default():
    assert Scenario() == Scenario({}) == Scenario.from_toml_string("")
    assert Scenario()["controller.position.alpha"] == 1.5  # docs/scenario.md's default
    with pytest.raises(ConfigError, match="scenario = 5: must be a built-in name"):
        ftsc.simulate(5)


@pytest.mark.parametrize("vector", [{1.0, 2.0, 3.0}, frozenset({1.0, 2.0, 3.0}), {"a": 1, "b": 2, "c": 3}, "abc"])
def test_a_vector_must_be_a_sequence_not_a_set(vector):
    with pytest.raises(ConfigError, match=r"^initial\.position = .*: must be an array of 3 numbers"):
        Scenario({"initial": {"position": vector}})
    with pytest.raises(ConfigError, match=r"^reference\.points = .*: must be an array"):
        Scenario({"reference": {"kind": "waypoints", "points": vector}})


def test_tuples_and_numpy_arrays_are_vectors_and_choice_refuses_a_set():
    a = Scenario({"initial": {"position": (0.1, 0.2, 0.3)}})
    b = Scenario({"initial": {"position": np.array([0.1, 0.2, 0.3])}})
    assert a == b and a["initial.position"] == [0.1, 0.2, 0.3]
    pts = np.array([[0, 0, 0, 0], [1, 0, 1, 0], [1, 1, 1, 0.5]], dtype=float)
    wp = Scenario({"reference": {"kind": "waypoints", "points": pts, "times": (0, 2, 4)}})
    assert wp["reference.points"] == pts.tolist()
    with pytest.raises(ConfigError, match=r"montecarlo\.vary\.controller\.position\.p = .*must be an array of numbers"):
        ftsc.monte_carlo(SHORT, 2, vary={"controller.position.p": {"dist": "choice", "values": {7, 9}}})
    with pytest.raises(ConfigError, match="must be an array of numbers"):
        ftsc.choice({7, 9})


@pytest.mark.parametrize("index", ["\u0660", "\u0661", "\u00b2", "+0", "-1", " 0", "00", "01", "0x0", "1e0"])
def test_a_list_index_is_ascii_digits(index):
    sc = Scenario({"disturbance": [{"amplitude": 1.0}, {"amplitude": 2.0}]})
    with pytest.raises(ConfigError, match=r"disturbance is an array, and .* is not an index"):
        sc.replace({f"disturbance.{index}.amplitude": 3.0})
    with pytest.raises(KeyError):
        sc[f"disturbance.{index}.amplitude"]
    with pytest.raises(ConfigError, match=r"montecarlo\.vary\.'?initial\.position\."):
        ftsc.monte_carlo(sc, 2, vary={f"initial.position.{index}": "uniform(0, 1)"}, progress=False)
    # the ASCII indices work
    assert sc.replace({"disturbance.1.amplitude": 3.0})["disturbance.1.amplitude"] == 3.0


ARGUMENTS = ["n", "seed", "threads", "chunk_size", "record_every"]


@pytest.mark.parametrize("name", ARGUMENTS)
@pytest.mark.parametrize("value", [1.5, True, "3", math.nan, math.inf, [2], None])
def test_batch_counts_must_be_whole_numbers(name, value):
    if value is None and name != "n":
        return  # None means the default for the others
    args = {"n": 4, "seed": 0, "threads": 1, "chunk_size": 2, "record_every": 1, "metrics_only": name != "record_every"}
    args[name] = value
    with pytest.raises(ConfigError, match=rf"^{name}"):
        ftsc.monte_carlo(SHORT, vary=MASS, progress=False, **args)


def test_the_chunk_function_and_scenario_of_take_whole_numbers():
    r = ftsc.monte_carlo(SHORT, 3, vary=MASS, progress=False)
    with pytest.raises(ConfigError, match=r"^run = 1\.5: must be an integer"):
        r.scenario_of(1.5)
    assert r.scenario_of(2.0) == r.scenario_of(2)
    args = (SHORT.to_json(), json.dumps(r.vary), 0, 0, 3)
    for k, bad in ((2, -1), (3, 0.5), (4, 2.5), (4, True)):
        wrong = list(args)
        wrong[k] = bad
        with pytest.raises(ConfigError, match=r"^(seed|start|stop) = "):
            montecarlo.run_chunk(*wrong)
    out = montecarlo.run_chunk(*args)  # the whole batch as one chunk: the same runs, bit for bit
    table = np.column_stack([r[c] for c in METRIC_COLUMNS])
    assert out["metrics"].reshape(3, len(METRIC_COLUMNS)).tobytes() == table.tobytes()


def test_a_whole_float_counts_and_runs_that_many():
    r = ftsc.monte_carlo(SHORT, 16.0, seed=3.0, vary=MASS, chunk_size=8.0, progress=False)
    assert len(r) == 16 and r.seed == 3
    _same(r, ftsc.monte_carlo(SHORT, 16, seed=3, vary=MASS, progress=False))


@pytest.mark.parametrize(
    "table,message",
    [
        ("n = 1.5", r"montecarlo\.n = 1\.5: must be an integer"),
        ("n = -1", r"montecarlo\.n = -1: must be an integer in \[0, 2\^63\)"),
        ('n = "4"', r"montecarlo\.n = '4': must be a number"),
        (
            "n = 4\nseed = 18446744073709551616",
            r"montecarlo\.seed = 18446744073709551616: must be an integer in \[0, 2\^64\)",
        ),
        ("n = 4\nseed = -1", r"montecarlo\.seed = -1"),
        ("n = 4\nseed = true", r"montecarlo\.seed = True: must be a number"),
    ],
)
def test_the_montecarlo_table_is_checked_when_loaded(table, message):
    with pytest.raises(ConfigError, match=message):
        Scenario.from_toml_string(f"[montecarlo]\n{table}\n")


def test_the_largest_seed_is_accepted():
    sc = Scenario.from_toml_string(f"[montecarlo]\nn = 2\nseed = {2**64 - 1}\n")
    assert sc.montecarlo["seed"] == 2**64 - 1


def test_a_batch_needs_n():
    with pytest.raises(ConfigError, match="how many runs"):
        ftsc.monte_carlo(SHORT, vary=MASS, progress=False)
    assert len(ftsc.monte_carlo(SHORT, 0, vary=MASS, progress=False)) == 0  # n = 0 said outright is fine


# --- messages of a readable length -----------------------------------------------------------
HUGE = "x" * 10**6


@pytest.mark.parametrize(
    "make",
    [
        lambda: Scenario({"name": [HUGE]}),
        lambda: Scenario({"description": 10**6 * [1]}),
        lambda: Scenario({"initial": {"position": list(range(10**5))}}),
        lambda: Scenario({HUGE: 1}),
        lambda: Scenario({"simulation": {HUGE: 1}}),
        lambda: Scenario({"controller": {"kind": HUGE}}),
        lambda: Scenario().replace({f"simulation.{HUGE}": 1}),
        lambda: Scenario().replace({"simulation.dt": {"a": HUGE}}),
        lambda: ftsc.simulate(HUGE[:5000]),
        lambda: ftsc.monte_carlo(SHORT, 2, vary={"plant.m": HUGE[:50_000]}),
        lambda: ftsc.monte_carlo(SHORT, 2, vary={"plant.m": HUGE}),
        lambda: ftsc.monte_carlo(SHORT, 2, vary={HUGE: "uniform(0, 1)"}),
        lambda: ftsc.monte_carlo(SHORT, 2, vary={"plant.m": {"dist": HUGE}}),
        lambda: ftsc.monte_carlo(SHORT, 2, vary={"plant.m": f"choice([{', '.join(['1e999'] * 10**4)}])"}),
        lambda: ftsc.monte_carlo(SHORT, 2, seed=[HUGE]),
    ],
)
def test_messages_quote_values_cut_short(make):
    with pytest.raises(ConfigError) as info:
        make()
    text = str(info.value)
    assert len(text) <= 1000, len(text)
    assert "xxxxxxxxxx" not in text or "…" in text
    assert "\n" not in text


def test_a_short_value_is_quoted_whole():
    with pytest.raises(ConfigError, match=r"^simulation\.dt = 'fast': must be a number$"):
        Scenario({"simulation": {"dt": "fast"}})


# --- length limits before elements -----------------------------------------------------------
def test_a_long_waypoint_list_is_refused_by_its_length_first():
    limit = schema.MAX_WAYPOINTS
    # a million entries whose first is bad too: the length is what the message names
    points = ["bad"] + [[0.0, 0.0, 0.0, 0.0]] * (10**6 - 1)
    with pytest.raises(ConfigError, match=rf"^reference\.points: 1000000 elements, but at most {limit}"):
        Scenario({"reference": {"kind": "waypoints", "points": points, "times": list(range(10**6))}})
    ok = {"kind": "waypoints", "points": [[k, 0, 1, 0] for k in range(limit)], "times": list(range(limit))}
    assert len(Scenario({"reference": ok})["reference.points"]) == limit


def test_a_long_waypoint_list_is_refused_by_the_core_after_cheap_checks():
    # whatever the front knows, the core refuses the length and names the table
    n = 10**5
    with pytest.raises(ConfigError, match=r"^reference(\.points)?: .*at most"):
        Scenario({"reference": {"kind": "waypoints", "points": [[0, 0, 0, 0]] * n, "times": list(range(n))}})


# --- Monte Carlo: memory, chunks in flight, Ctrl-C ----------------------------------------------
_UNITS = {"B": 1, "KiB": 2**10, "MiB": 2**20, "GiB": 2**30, "TiB": 2**40, "PiB": 2**50, "EiB": 2**60}


def _bytes(text: str) -> float:
    number, unit = text.split()
    return float(number) * _UNITS[unit]


def test_an_absurd_metrics_only_batch_is_refused_upfront():
    with pytest.raises(ConfigError) as info:
        ftsc.monte_carlo("case1", 10**12, vary=MASS, progress=False)
    text = str(info.value)
    m = re.search(r"needs the run table ([\d.e+]+ \w+) .*: ([\d.e+]+ \w+) in all \(max_memory = 2 GiB\)", text)
    assert m, text
    # each of the 48 metric columns alone is a float64 per run
    assert _bytes(m.group(1)) >= 10**12 * len(METRIC_COLUMNS) * 8 * 0.999
    assert _bytes(m.group(2)) >= _bytes(m.group(1))


def test_the_memory_check_counts_the_table_it_builds():
    n = 64
    r = ftsc.monte_carlo(SHORT, n, vary=MASS, progress=False)
    held = sum(a.nbytes for a in r.table.values())
    with pytest.raises(ConfigError, match="max_memory"):
        ftsc.monte_carlo(SHORT, n, vary=MASS, progress=False, max_memory=held - 1)
    with pytest.raises(ConfigError, match=r"max_memory = -1: must be an integer >= 0"):
        ftsc.monte_carlo(SHORT, n, vary=MASS, progress=False, max_memory=-1)


def test_the_memory_check_counts_the_trajectories_it_keeps():
    args = dict(vary=MASS, metrics_only=False, signals=["position"], record_every=5, progress=False)
    r = ftsc.monte_carlo(SHORT, 24, **args)
    rows = 200 // 5 + 1  # 0.2 s at dt = 1e-3: 200 steps, every 5th row kept plus t = 0
    assert r.trajectories["position"].shape == (24, rows, 3) and r.trajectories["t"].shape == (rows,)
    np.testing.assert_allclose(r.trajectories["t"], np.arange(rows) * 5e-3, rtol=0, atol=1e-12)
    kept = r.trajectories["position"].nbytes + r.trajectories["t"].nbytes
    with pytest.raises(ConfigError) as info:
        ftsc.monte_carlo(SHORT, 24, max_memory=kept, **args)
    m = re.search(r"trajectories of 24 runs × 41 samples × 4 values need ([\d.e+]+ \w+)", str(info.value))
    assert m, str(info.value)
    assert _bytes(m.group(1)) == pytest.approx(kept, rel=2e-3)
    # the kept signals are bit-identical to the same runs simulated one by one
    for i in (0, 17):
        single = ftsc.simulate(r.scenario_of(i).replace({"simulation.record_every": 5}))
        assert single.position.tobytes() == np.ascontiguousarray(r.trajectories["position"][i]).tobytes()


class _Counting(cf.Executor):
    """A thread pool of two workers that counts the chunks submitted and not yet done."""

    _max_workers = 2

    def __init__(self):
        self.pool = cf.ThreadPoolExecutor(2)
        self.outstanding = 0
        self.most = 0
        self.submitted = 0

    def submit(self, fn, /, *args, **kwargs):
        self.outstanding += 1
        self.submitted += 1
        self.most = max(self.most, self.outstanding)
        fut = self.pool.submit(fn, *args, **kwargs)
        fut.add_done_callback(lambda _: self._done())
        return fut

    def _done(self):
        self.outstanding -= 1

    def shutdown(self, wait=True, *, cancel_futures=False):
        self.pool.shutdown(wait=wait, cancel_futures=cancel_futures)


def test_chunks_are_submitted_as_workers_free_up():
    ex = _Counting()
    try:
        r = ftsc.monte_carlo(SHORT, 200, seed=4, vary=MASS, executor=ex, chunk_size=8, progress=False)
    finally:
        ex.shutdown()
    assert ex.submitted == 25  # ceil(200 / 8)
    assert ex.most <= 2 * ex._max_workers
    _same(r, ftsc.monte_carlo(SHORT, 200, seed=4, vary=MASS, progress=False))


class _Interrupted(cf.Executor):
    """Runs each chunk at once in this thread. The chunks listed in `stopped` end
    as the core ends a chunk on Ctrl-C (a KeyboardInterrupt in their future); at
    submission `interrupt_at` a KeyboardInterrupt lands in the caller."""

    _max_workers = 8  # 16 in flight: every chunk is submitted before any is collected

    def __init__(self, interrupt_at, stopped=()):
        self.count = 0
        self.interrupt_at = interrupt_at
        self.stopped = set(stopped)
        self.ran: list[int] = []

    def submit(self, fn, /, *args, **kwargs):
        k = self.count
        self.count += 1
        if k == self.interrupt_at:
            raise KeyboardInterrupt
        fut: cf.Future = cf.Future()
        if k in self.stopped:
            fut.set_exception(KeyboardInterrupt())
        else:
            fut.set_result(fn(*args, **kwargs))
            self.ran.append(k)
        return fut


def test_ctrl_c_keeps_every_finished_chunk_and_drops_the_stopped_ones():
    full = ftsc.monte_carlo(SHORT, 48, seed=8, vary=MASS, progress=False)
    ex = _Interrupted(interrupt_at=5, stopped={1})
    r = ftsc.monte_carlo(SHORT, 48, seed=8, vary=MASS, executor=ex, chunk_size=6, progress=False)
    # chunks 0, 2, 3, 4 finished (none was collected yet); chunk 1 was stopped; 5 on never ran
    assert r.partial and ex.ran == [0, 2, 3, 4]
    runs = np.concatenate([np.arange(6 * k, 6 * k + 6) for k in ex.ran])
    assert r["run"].tolist() == runs.tolist()
    _same(r, full, runs)


def test_a_chunk_the_core_stops_on_ctrl_c_makes_the_batch_partial():
    ex = _Interrupted(interrupt_at=-1, stopped={3})
    r = ftsc.monte_carlo(SHORT, 30, seed=8, vary=MASS, executor=ex, chunk_size=6, progress=False)
    assert r.partial and sorted(set(r["run"].tolist()) ^ set(range(30))) == list(range(18, 24))


# --- the progress bar ---------------------------------------------------------------------------
def test_no_bar_when_asked_or_nobody_is_looking(monkeypatch):
    assert montecarlo._progress(10, False) is None
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # redirected: not a terminal
    assert montecarlo._progress(10, True) is None


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_a_text_bar_on_a_terminal(monkeypatch):
    monkeypatch.setattr(sys, "stderr", _Terminal())
    bar = montecarlo._progress(10, True)
    try:
        from tqdm.std import tqdm

        assert isinstance(bar, tqdm)
    finally:
        bar.close()


def test_in_jupyter_without_ipywidgets_a_text_bar_and_no_warning(monkeypatch):
    # a Jupyter kernel as tqdm.autonotebook recognises one, with ipywidgets missing
    class ZMQInteractiveShell:
        pass

    ipython = types.ModuleType("IPython")
    ipython.get_ipython = lambda: ZMQInteractiveShell()
    monkeypatch.setitem(sys.modules, "IPython", ipython)
    monkeypatch.setitem(sys.modules, "ipykernel.zmqshell", types.ModuleType("ipykernel.zmqshell"))
    monkeypatch.setitem(sys.modules, "ipywidgets", None)
    for name in ("tqdm.auto", "tqdm.autonotebook", "tqdm.notebook"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # a kernel's stderr is no terminal
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        bar = montecarlo._progress(10, True)
        assert bar is not None, "no bar in Jupyter"
        bar.update(5)
        bar.close()
        r = ftsc.monte_carlo(SHORT, 8, vary=MASS, progress=True)
    assert len(r) == 8
    assert [str(w.message) for w in caught] == []
    from tqdm.std import tqdm

    assert isinstance(bar, tqdm) and "5/10" in sys.stderr.getvalue()


# --- the CLI -----------------------------------------------------------------------------------
def _invoke(argv, capsys):
    code = cli.main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def _one_line_error(code, err):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code != 0
    assert len(lines) == 1, err
    assert "Traceback" not in err


@pytest.fixture
def files(tmp_path):
    (tmp_path / "latin1.toml").write_bytes(b'name = "caf\xe9"\n')
    (tmp_path / "bad.toml").write_text("[simulation\n", encoding="utf-8")
    (tmp_path / "deep.toml").write_text("v = " + "[" * 3000 + "]" * 3000 + "\n", encoding="utf-8")
    (tmp_path / "plain.txt").write_text("not a folder\n", encoding="utf-8")
    (tmp_path / "folder").mkdir()
    return tmp_path


TUNE = ["tune", "case1", "--space", "controller.position.alpha=0.5:5", "--objective", "mean(IAE.x)"]
MALFORMED = [
    [],
    ["--bogus"],
    ["frobnicate"],
    ["list", "extra"],
    ["run"],
    ["run", "case9"],
    ["run", "{t}/missing.toml"],
    ["run", "{t}/folder"],
    ["run", "{t}/latin1.toml"],
    ["run", "{t}/bad.toml"],
    ["run", "{t}/deep.toml"],
    ["run", "case1", "--set", "no-equals-sign"],
    ["run", "case1", "--set", "=1"],
    ["run", "case1", "--set", "simulation.dt.x=1"],
    ["run", "case1", "--set", "simulation.dtt=1"],
    ["run", "case1", "--set", "simulation.dt=fast"],
    ["run", "case1", "--set", "simulation.dt=" + "[" * 3000 + "]" * 3000],
    ["run", "case1", "--set", "disturbance.\u0660.amplitude=1"],
    ["run", "case1", "--set", "simulation.dt=0.06"],
    ["run", "case1", "--out", "{t}/plain.txt/sub"],
    ["run", "case1", "--format", "jpg"],
    ["run", "case1", "--dpi", "-5"],
    ["run", "case1", "--dpi", "many"],
    ["reproduce", "--out", "{t}/plain.txt"],
    ["montecarlo", "case1"],
    ["montecarlo", "case1", "--n", "1.5"],
    ["montecarlo", "case1", "--n", "-1"],
    ["montecarlo", "case1", "--n", "abc"],
    ["montecarlo", "case1", "--n", "1e12"],
    ["montecarlo", "case1", "--n", "2", "--seed", "-1"],
    ["montecarlo", "case1", "--n", "2", "--seed", "18446744073709551616"],
    ["montecarlo", "case1", "--n", "2", "--threads", "x"],
    ["montecarlo", "case1", "--n", "2", "--chunk-size", "0"],
    ["montecarlo", "case1", "--n", "2", "--vary", "plant.m"],
    ["montecarlo", "case1", "--n", "2", "--vary", "=relative(0.1)"],
    ["montecarlo", "case1", "--n", "2", "--vary", "plant.m=relative("],
    ["montecarlo", "case1", "--n", "2", "--vary", "plant.m=gauss(1, 2)"],
    ["montecarlo", "case1", "--n", "2", "--vary", "plant.mass=relative(0.1)"],
    ["montecarlo", "case1", "--n", "2", "--vary", "plant.m=uniform(2, 1)"],
    ["montecarlo", "case1", "--n", "2", "--out", "{t}/runs.xlsx"],
    ["montecarlo", "case1", "--n", "2", "--out", "{t}/folder"],
    ["montecarlo", "case1", "--n", "2", "--out", "{t}/plain.txt/runs.csv"],
    ["montecarlo", "case1", "--n", "2", "--plot", "{t}/mc.jpg"],
    ["montecarlo", "case1", "--n", "2", "--metric", "IAE.q"],
    ["montecarlo", "case9", "--n", "2"],
    ["montecarlo", "case1", "--n", "2", "--vary", "plant.m=relative(0.2)", "--vary", "plant.m=relative(0.5)"],
    ["run", "case1", "--dpi", "5000", "--plot"],
    ["reproduce", "--dpi", "1e9"],
    ["run", "case1", "--format", "svg"],
    ["run", "case1", "--dpi", "300"],
    ["run", "/dev/zero"],
    ["montecarlo", "case1", "--n", "1000", "--max-memory", "1000"],
    ["montecarlo", "case1", "--n", "2", "--max-memory", "0"],
    [*TUNE, "--storage", "sqlite:///:memory:"],
    [*TUNE, "--vary", "plant.m=relative(0.2)", "--vary", "plant.m=relative(0.5)"],
]


@pytest.mark.parametrize("argv", MALFORMED, ids=lambda a: " ".join(a)[:60] or "(nothing)")
def test_every_user_error_is_one_line_and_a_non_zero_status(argv, files, capsys):
    assert len(MALFORMED) >= 20
    code, out, err = _invoke([a.replace("{t}", str(files)) for a in argv], capsys)
    _one_line_error(code, err)
    assert "runs in" not in out  # no batch ran


def test_a_second_ctrl_c_waits_for_the_table(tmp_path, capsys, monkeypatch):
    # `timeout -s INT` or a second Ctrl-C lands after the batch has returned,
    # while the report is printed: the table is written before it, whole
    from ftsc.montecarlo_result import MonteCarloResult

    def interrupted(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(MonteCarloResult, "report", interrupted)
    out = tmp_path / "runs.csv"
    argv = ["montecarlo", "case1", "--n", "3", "--vary", "simulation.duration=choice([0.1])", "--out", str(out)]
    code, printed, err = _invoke([*argv, "--no-progress"], capsys)
    assert code == 130 and "interrupted" in err and f"wrote {out}" in printed
    _same(ftsc.load_montecarlo(out), ftsc.monte_carlo("case1", 3, vary={"simulation.duration": "choice([0.1])"}))


def test_a_ctrl_c_while_a_file_is_written_comes_after_it(tmp_path):
    import signal

    done = []
    with pytest.raises(KeyboardInterrupt), cli._deferred_interrupt():
        signal.raise_signal(signal.SIGINT)
        done.append("written")
    assert done == ["written"] and signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_an_ignored_ctrl_c_stays_ignored_while_a_file_is_written():
    import signal

    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with cli._deferred_interrupt():
            signal.raise_signal(signal.SIGINT)  # ignored, as before the block
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous)


def test_a_batch_of_unsound_runs_finished_and_a_figure_name_may_hold_a_dot(tmp_path, capsys):
    # dt = 0.02 does not resolve a filter at 100 rad/s: every run unsound, all finished
    path = tmp_path / "unsound.toml"
    path.write_text("[simulation]\ndt = 0.02\nduration = 0.2\n[controller.filter]\nomega = 100.0\n", encoding="utf-8")
    code, out, err = _invoke(
        ["montecarlo", str(path), "--n", "2", "--plot", str(tmp_path / "m_v1.5"), "--no-progress"], capsys
    )
    assert code == 0 and "none of" not in err, err
    assert (tmp_path / "m_v1.5.png").is_file() and "unsound 2" in out


def test_a_figure_that_cannot_be_written_is_named(tmp_path, capsys):
    full = tmp_path / "full.png"
    full.symlink_to("/dev/full")
    argv = ["montecarlo", "case1", "--n", "2", "--vary", "simulation.duration=choice([0.1])", "--plot", str(full)]
    code, _out, err = _invoke([*argv, "--no-progress"], capsys)
    _one_line_error(code, err)
    assert code == 1 and f"--plot {full}: could not write it (No space left on device)" in err


def test_a_batch_none_of_whose_runs_finish_is_an_error(capsys):
    argv = ["montecarlo", "case1", "--n", "3", "--vary", "plant.m=uniform(-1, -0.5)", "--no-progress"]
    code, _out, err = _invoke(argv, capsys)
    assert code == 1 and "none of the 3 runs finished" in err and "Traceback" not in err


def test_help_and_version_still_exit_zero(capsys):
    assert cli.main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"ftsc {ftsc.__version__}"
    assert cli.main(["run", "--help"]) == 0
    assert "--set" in capsys.readouterr().out


def test_an_output_without_its_writer_is_refused_before_the_batch(tmp_path, capsys, monkeypatch):
    from ftsc import montecarlo_result

    def no_pyarrow():
        raise ImportError("no pyarrow")

    monkeypatch.setattr(montecarlo_result, "_pyarrow", no_pyarrow)
    ran = []
    monkeypatch.setattr(montecarlo, "run_chunk", lambda *a: ran.append(a))
    code, out, err = _invoke(["montecarlo", "case1", "--n", "4", "--out", str(tmp_path / "runs.parquet")], capsys)
    _one_line_error(code, err)
    assert "pyarrow" in err and ran == [] and out == ""


def test_a_table_that_cannot_be_written_is_saved_elsewhere(tmp_path, capsys, monkeypatch):
    from ftsc.montecarlo_result import MonteCarloResult

    wanted = tmp_path / "out" / "runs.csv"
    save = MonteCarloResult.save

    def full_disk(self, path):
        if Path(path) == wanted:
            raise OSError(28, "No space left on device", str(path))
        return save(self, path)

    monkeypatch.setattr(MonteCarloResult, "save", full_disk)
    monkeypatch.chdir(tmp_path)
    argv = ["montecarlo", "case1", "--n", "8", "--seed", "3", "--vary", "plant.m=relative(0.1)"]
    argv += ["--vary", "simulation.duration=choice([0.2])", "--out", str(wanted), "--no-progress"]
    code, _out, err = _invoke(argv, capsys)
    _one_line_error(code, err)
    m = re.search(r"could not write .*runs\.csv \(No space left on device\); the table is saved in (\S+) instead", err)
    assert m, err
    back = ftsc.load_montecarlo(m.group(1))
    assert Path(m.group(1)).parent == tmp_path and not wanted.exists()
    vary = {"plant.m": "relative(0.1)", "simulation.duration": "choice([0.2])"}
    _same(back, ftsc.monte_carlo("case1", 8, seed=3, vary=vary, progress=False))


def test_unsound_runs_show_in_the_summary(tmp_path, capsys):
    out = tmp_path / "runs.npz"
    argv = ["montecarlo", "case1", "--n", "8", "--vary", "simulation.dt=choice([0.001, 0.03])"]
    argv += ["--vary", "simulation.duration=choice([0.3])", "--out", str(out), "--no-progress"]
    code, text, _ = _invoke(argv, capsys)
    assert code == 0
    table = ftsc.load_montecarlo(out)
    coarse = int(np.sum(table["simulation.dt"] == 0.03))
    assert 0 < coarse < 8
    assert re.search(
        rf"^unsound: {coarse} runs?, e\.g\. run \d+: simulation\.dt = 0\.03 s does not resolve", text, re.M
    )


def test_run_says_a_step_warning_on_one_line(capsys):
    code, out, err = _invoke(
        ["run", "case1", "--set", "simulation.dt=0.05", "--set", "simulation.duration=0.5"], capsys
    )
    assert code == 0 and "IAE" in out
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("ftsc run: warning: case1: simulation.dt = 0.05 s does not resolve")


# --- the loaders --------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    d = tmp_path_factory.mktemp("saved")
    res = ftsc.simulate(SHORT)
    res.save(d / "run.npz")
    mc = ftsc.monte_carlo(SHORT, 6, seed=2, vary=MASS, progress=False)
    for suffix in (".npz", ".csv", ".parquet"):
        mc.save(d / f"mc{suffix}")
    return d, res, mc


def _npz(path: Path, **arrays):
    np.savez(path, **arrays)
    return path


def _arrays(path: Path) -> dict:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _load_fails(load, path, message):
    with pytest.raises(FileFormatError, match=message) as info:
        load(path)
    assert str(path.name) in str(info.value) and isinstance(info.value, ConfigError)


def test_a_saved_result_loads_back(saved):
    d, res, _ = saved
    back = ftsc.load(d / "run.npz")
    assert back.data.tobytes() == res.data.tobytes() and back.scenario == res.scenario


def test_each_reader_names_the_other_kind_of_file(saved):
    d, _res, _mc = saved
    with pytest.raises(FileFormatError, match=r"mc\.npz: a Monte Carlo table .*read it with ftsc\.load_montecarlo"):
        ftsc.load(d / "mc.npz")
    with pytest.raises(FileFormatError, match=r"run\.npz: a run \(SimResult\.save\): read it with ftsc\.load$"):
        ftsc.load_montecarlo(d / "run.npz")
    with pytest.raises(ConfigError, match=r"path = None: must be a path to an \.npz file"):
        ftsc.load(None)
    with pytest.raises(ConfigError, match=r"path = None: must be a path to a \.parquet, \.csv, \.npz file"):
        ftsc.load_montecarlo(None)


def test_a_window_end_must_be_a_number(saved):
    res = saved[1]
    for bad in ("1", True, float("nan"), [1.0]):
        with pytest.raises(ConfigError, match=r"t_from = .*: must be a time in seconds"):
            res.compute_metrics(t_from=bad)
    assert (
        res.compute_metrics(t_from=np.float64(0.05))["IAE"].tobytes()
        == res.compute_metrics(t_from=0.05)["IAE"].tobytes()
    )


def test_a_saved_result_keeps_its_warning_and_montecarlo_table(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # dt = 0.02 does not resolve a filter at 100 rad/s (docs/semantics.md §25)
        doubtful = ftsc.simulate("case1", simulation__dt=0.02, simulation__duration=0.2, controller__filter__omega=100)
    assert doubtful.warning and "does not resolve" in doubtful.warning
    back = ftsc.load(doubtful.save(tmp_path / "doubtful.npz"))
    assert back.warning == doubtful.warning and "numerically doubtful" in repr(back)
    sc = ftsc.Scenario.builtin("figure8-mismatch").replace(simulation__duration=0.05)
    assert sc.montecarlo["vary"]
    res = ftsc.simulate(sc)
    back = ftsc.load(res.save(tmp_path / "mc-table.npz"))
    assert back.scenario == sc and back.scenario.montecarlo == sc.montecarlo and back.warning is None
    # a file of the format before (no montecarlo table, no warning) still loads
    arrays = _arrays(tmp_path / "mc-table.npz")
    arrays["scenario"] = np.array(sc.to_json())
    arrays["status"] = np.array(json.dumps({"success": True, "message": res.message, "steps": res.steps}))
    old = ftsc.load(_npz(tmp_path / "old.npz", **arrays))
    assert old.scenario.to_json() == sc.to_json() and old.scenario.montecarlo == {} and old.warning is None


@pytest.mark.parametrize(
    "change,message",
    [
        (lambda a: a.pop("data"), r"no 'data'"),
        (
            lambda a: a.update(status=np.array('{"success": true, "message": "ok", "steps": 200, "warning": 3}')),
            r"'status' has warning = 3, not a string or null",
        ),
        (lambda a: a.pop("scenario"), r"no 'scenario'"),
        (
            lambda a: a.update(data=a["data"][:, :-1]),
            r"'data' .* shape \(201, 47\) is larger than allowed|must be numbers of shape",
        ),
        (lambda a: a.update(data=a["data"][0]), r"array 'data' of shape \(48,\): must have 2 axes"),
        (lambda a: a.update(data=a["data"].astype(str)), r"'data' must be numbers"),
        (lambda a: a.update(data=a["data"][::-1]), r"time column .* strictly increasing"),
        (
            lambda a: a.update(columns=a["columns"][::-1]),
            r"its columns do not match .*\(column 0 is .sliding\.psi., this version.s is .t.\)",
        ),
        (lambda a: a.update(columns=a["columns"][:-1]), r"\(47 columns, this version's results have 48\)"),
        (lambda a: a.update(scenario=np.array("{not json")), r"'scenario' is not valid JSON"),
        (lambda a: a.update(scenario=np.array('{"simulation": {"dt": -1}}')), r"its scenario: simulation\.dt = -1"),
        (lambda a: a.update(scenario=np.array(["{}", "{}"])), r"'scenario' .* must have 0 axes"),
        (lambda a: a.update(status=np.array('{"success": 1}')), r"'status' must be"),
        (lambda a: a.update(step=np.zeros(5)), r"'step'"),
        (lambda a: a.update({"metric.IAE": np.zeros((2, 6))}), r"'metric\.IAE' of shape \(2, 6\): must have 1 axes"),
        (lambda a: a.pop("metric.IAE"), r"metrics IAE are missing"),
        (lambda a: a.update(extra=np.zeros(10**6)), r"'extra' of shape \(1000000,\) is not one ftsc reads"),
    ],
)
def test_an_inconsistent_result_file_is_named(saved, tmp_path, change, message):
    arrays = _arrays(saved[0] / "run.npz")
    change(arrays)
    _load_fails(ftsc.load, _npz(tmp_path / "crafted.npz", **arrays), message)


def test_result_files_that_are_not_npz_or_hold_objects(saved, tmp_path):
    text = tmp_path / "text.npz"
    text.write_text("hello", encoding="utf-8")
    _load_fails(ftsc.load, text, "not an .npz file ftsc can read")
    npy = tmp_path / "array.npz"
    with npy.open("wb") as f:
        np.save(f, np.zeros(3))
    _load_fails(ftsc.load, npy, "not an .npz file ftsc can read")
    arrays = _arrays(saved[0] / "run.npz")
    arrays["scenario"] = np.array([{"__reduce__": "os.system"}], dtype=object)
    pickled = tmp_path / "pickled.npz"
    np.savez(pickled, **arrays)
    _load_fails(ftsc.load, pickled, "holds Python objects, which ftsc never loads")
    _load_fails(ftsc.load, tmp_path / "missing.npz", "no such file")
    _load_fails(ftsc.load, tmp_path, "is a directory")


def test_a_header_that_claims_more_than_the_file_holds_is_refused_unread(tmp_path):
    def liar(rows: int) -> Path:
        # an .npy header (magic included) for a (rows, 48) array, with no data after it
        header = io.BytesIO()
        np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": (rows, 48)})
        path = tmp_path / f"liar{rows}.npz"
        with zipfile.ZipFile(path, "w") as z:
            z.writestr("data.npy", header.getvalue())
        return path

    # beyond the largest recording a run may make (docs/semantics.md §23: 4 GiB, 48 × 8 bytes a row)
    _load_fails(ftsc.load, liar(4 * 2**30 // (48 * 8) + 1), r"'data' of shape \(11184811, 48\) is larger than allowed")
    _load_fails(ftsc.load, liar(1000), "'data' claims more data than the file holds")


def test_saved_tables_load_back(saved):
    d, _, mc = saved
    for suffix in (".npz", ".csv", ".parquet"):
        _same(ftsc.load_montecarlo(d / f"mc{suffix}"), mc)


def _meta(mc) -> dict:
    return json.loads(mc._meta())


@pytest.mark.parametrize(
    "change,message",
    [
        (lambda a, m: a.pop("__meta__"), r"no '__meta__'"),
        (lambda a, m: a.pop("IAE.x"), r"missing column\(s\) IAE\.x"),
        (lambda a, m: a.pop("plant.m"), r"missing column\(s\) plant\.m"),
        (lambda a, m: a.update(bonus=np.zeros(6)), r"unexpected column\(s\) bonus"),
        (lambda a, m: a.update({"IAE.x": a["IAE.x"][:5]}), r"columns of different shapes"),
        (lambda a, m: a.update({"IAE.x": a["IAE.x"].astype(str)}), r"column 'IAE\.x' must be numbers"),
        (lambda a, m: a.update(run=a["run"][::-1]), r"increasing run indices"),
        (lambda a, m: a.update(run=a["run"] + 0.5), r"whole numbers"),
        (lambda a, m: a.update(status=np.array(["ok"] * 5 + ["great"])), r"holds \['great'\]"),
        (lambda a, m: a.update(__meta__=np.array("[]")), r"its metadata must hold"),
        (lambda a, m: a.update(__meta__=np.array(json.dumps({**m, "n": 7}))), r"6 rows, but the batch was of n = 7"),
        (lambda a, m: a.update(__meta__=np.array(json.dumps({**m, "seed": -1}))), r"seed = -1"),
        (
            lambda a, m: a.update(__meta__=np.array(json.dumps({**m, "scenario": {"x": 1}}))),
            r"its scenario: x: unknown key",
        ),
        (
            lambda a, m: a.update(__meta__=np.array(json.dumps({**m, "vary": [{"path": "plant.mm", "dist": {}}]}))),
            r"its variations: montecarlo\.vary\.plant\.mm",
        ),
    ],
)
def test_an_inconsistent_npz_table_is_named(saved, tmp_path, change, message):
    d, _, mc = saved
    arrays = _arrays(d / "mc.npz")
    change(arrays, _meta(mc))
    _load_fails(ftsc.load_montecarlo, _npz(tmp_path / "crafted.npz", **arrays), message)


def _csv_lines(saved) -> list[str]:
    return (saved[0] / "mc.csv").read_text(encoding="utf-8").splitlines()


@pytest.mark.parametrize(
    "change,message",
    [
        (lambda ls: ls[1:], r"no '# ftsc' header"),
        (lambda ls: ["# ftsc {oops", *ls[1:]], r"is not valid JSON"),
        (lambda ls: ls[:1], r"no header row"),
        (
            lambda ls: [ls[0], ls[1].replace("IAE.x", "IAE.q"), *ls[2:]],
            r"missing column\(s\) IAE\.x; unexpected column\(s\) IAE\.q",
        ),
        (lambda ls: [ls[0], ls[1], "garbage", *ls[3:]], r"row 1 has 1 cells"),
        (lambda ls: [ls[0], ls[1], re.sub(r",[^,]*$", ",abc", ls[2]), *ls[3:]], r"row 1: 'abc' is not a number"),
        (lambda ls: [ls[0], ls[1] + ",x"] + [ln + ",1" for ln in ls[2:]], r"unexpected column\(s\) x"),
        (lambda ls: [ls[0], ls[1] + ",run"] + [ln + ",1" for ln in ls[2:]], r"a column name is repeated"),
    ],
)
def test_an_inconsistent_csv_table_is_named(saved, tmp_path, change, message):
    path = tmp_path / "crafted.csv"
    path.write_text("\n".join(change(_csv_lines(saved))) + "\n", encoding="utf-8")
    _load_fails(ftsc.load_montecarlo, path, message)


def test_a_csv_that_is_not_utf8_is_named(tmp_path):
    path = tmp_path / "latin1.csv"
    path.write_bytes(b"# ftsc {}\nrun,caf\xe9\n")
    _load_fails(ftsc.load_montecarlo, path, "cannot be read")


def test_an_inconsistent_parquet_table_is_named(saved, tmp_path):
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    t = pq.read_table(saved[0] / "mc.parquet")
    plain = tmp_path / "plain.parquet"
    pq.write_table(t.replace_schema_metadata({}), plain)
    _load_fails(ftsc.load_montecarlo, plain, "no 'ftsc' metadata")
    missing = tmp_path / "missing.parquet"
    pq.write_table(t.drop(["effort.Ux"]), missing)
    _load_fails(ftsc.load_montecarlo, missing, r"missing column\(s\) effort\.Ux")
    nested = tmp_path / "nested.parquet"
    column = pa.array([[1.0]] * t.num_rows)
    pq.write_table(t.set_column(t.column_names.index("IAE.x"), "IAE.x", column), nested)
    _load_fails(ftsc.load_montecarlo, nested, r"column 'IAE\.x' is of type list")
    texts = tmp_path / "texts.parquet"
    column = pa.array(["a"] * t.num_rows)
    pq.write_table(t.set_column(t.column_names.index("ISE.y"), "ISE.y", column), texts)
    _load_fails(ftsc.load_montecarlo, texts, r"column 'ISE\.y' must be numbers")
    junk = tmp_path / "junk.parquet"
    junk.write_bytes(b"PAR1 but not really")
    _load_fails(ftsc.load_montecarlo, junk, "not a Parquet file ftsc can read")


def test_loading_a_table_by_another_name_is_named(tmp_path):
    _load_fails(ftsc.load_montecarlo, tmp_path / "runs.xlsx", r"not a \.parquet, \.csv, \.npz file")
    _load_fails(ftsc.load_montecarlo, tmp_path / "runs.csv", "no such file")


# --- the report --------------------------------------------------------------------------------
def test_the_claim3_note_agrees_with_its_table():
    text = (Path(__file__).resolve().parents[1] / "docs" / "figures" / "report.md").read_text(encoding="utf-8")
    claim3 = text[text.index("### Claim 3") : text.index("## Theory bounds")]
    row = re.search(r"^\| `settling_time` \| y \| (\S+) \| (\S+) \|", claim3, re.M)
    assert row, claim3
    with_do = row.group(2)
    note = next(ln for ln in claim3.splitlines() if ln.startswith("- Against a perfect rejection"))
    if with_do == "—":
        assert "so its settling time is —" in note
    else:
        # the table says y is within the band after 9.311 s; the note must not say it never settles
        assert "settling time is —" not in note and f"{with_do} s" in note
        res = ftsc.simulate("case2-do")
        y, band = res.error[:, 1], schema.SETTLING_BAND * 2.0  # a 2 m step on y
        last_out = res.t[np.flatnonzero(np.abs(y) > band)[-1]]
        assert float(with_do) == pytest.approx(last_out, abs=1e-3)
        late = res.t >= res.t[-1] - 2.0
        assert np.abs(y[late]).max() > band  # it does leave the band near the end: "keeps leaving it"
        assert "keeps leaving it" in note


def test_a_misspelt_keyword_of_simulate_is_named_as_one():
    # extra keywords are fields, so `overides=` used to be "did you mean 'vehicle'"
    with pytest.raises(
        ftsc.ConfigError, match=r"^overides=: simulate\(\) has no such keyword.*did you mean 'overrides'"
    ):
        ftsc.simulate("case1", overides={"simulation.duration": 1.0})
    # a misspelt table is still a misspelt table
    with pytest.raises(ftsc.ConfigError, match=r"^vehicel: unknown key; did you mean 'vehicle'"):
        ftsc.simulate("case1", vehicel={"m": 0.6})


def test_a_key_the_scenario_sets_is_listed_once_among_the_valid_ones():
    sc = ftsc.Scenario.builtin("case1").replace({"plant.m": 0.7})
    with pytest.raises(ConfigError) as e:
        sc.replace({"plant.mass": 1.0})
    valid = str(e.value).split("valid keys here: ")[1].rstrip(")").split(", ")
    assert valid.count("m") == 1 and len(valid) == len(set(valid)), valid
