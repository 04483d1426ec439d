"""The ``ftsc`` command: ``reproduce`` writes every file, its report's numbers are
metrics.csv's, the paper's claims hold in the direction the report says; ``run``
and ``list``; ``python -m ftsc``; the committed docs/figures match a fresh run."""

from __future__ import annotations

import contextlib
import csv
import io
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ftsc
from ftsc import cli, report

ROOT = Path(__file__).resolve().parents[1]
FIGURE_STEMS = [stem for stem, *_ in report.FIGURES]
_SYM = {
    "x": "x",
    "y": "y",
    "z": "z",
    "φ": "phi",
    "θ": "theta",
    "ψ": "psi",
    "Ux": "Ux",
    "Uy": "Uy",
    "Uz": "Uz",
    "τx": "tau_x",
    "τy": "tau_y",
    "τz": "tau_z",
}


@pytest.fixture(scope="module")
def reproduced_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = cli.main(["reproduce", "--out", str(out)])
    assert status == 0
    return out, buf.getvalue()


@pytest.fixture(scope="module")
def reproduced(reproduced_run):
    return reproduced_run[0]


def _read_csv(path: Path) -> dict[tuple[str, str, str, float], float]:
    with path.open(encoding="utf-8") as f:
        return {(r["run"], r["metric"], r["channel"], float(r["t_from"])): float(r["value"]) for r in csv.DictReader(f)}


def _value(cell: str) -> float:
    cell = cell.strip()
    if cell == "—":
        return math.nan
    if cell == "∞":
        return math.inf
    return float(cell)


def _report_tables(text: str) -> list[tuple[list[str | None], list[list[str]]]]:
    """The metric tables of report.md: (run per column or None, rows of cells)."""
    tables = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("| metric | channel |"):
            header = [c.strip() for c in lines[i].strip("|").split("|")]
            runs = [m.group(1) if (m := re.search(r"\(`([^`]+)`\)$", c)) else None for c in header]
            rows = []
            i += 2
            while i < len(lines) and lines[i].startswith("|"):
                rows.append([c.strip() for c in lines[i].strip("|").split("|")])
                i += 1
            tables.append((runs, rows))
        i += 1
    return tables


def test_reproduce_writes_every_file(reproduced, capsys):
    names = {p.name for p in reproduced.iterdir()}
    expected = {"metrics.csv", "theory.csv", "report.md"} | {f"{s}.png" for s in FIGURE_STEMS}
    assert expected <= names
    assert len(FIGURE_STEMS) == 11  # Figs. 3–12 and the theory figure
    for s in FIGURE_STEMS:
        assert (reproduced / f"{s}.png").read_bytes()[:4] == b"\x89PNG"
    text = (reproduced / "report.md").read_text(encoding="utf-8")
    for s in FIGURE_STEMS:
        assert f"]({s}.png)" in text


def test_reproduce_prints_where_it_wrote_what(reproduced_run):
    out_dir, out = reproduced_run
    for name in ["metrics.csv", "theory.csv", "report.md"] + [f"{s}.png" for s in FIGURE_STEMS]:
        assert str(out_dir / name) in out
    assert out.count("SUPPORTED") == 3
    m = re.search(r"wrote (\d+) files to .* in ([\d.]+) s", out)
    assert m and int(m.group(1)) == 3 + len(FIGURE_STEMS)
    assert float(m.group(2)) < 60.0


def test_report_numbers_match_metrics_csv(reproduced):
    values = _read_csv(reproduced / "metrics.csv")
    text = (reproduced / "report.md").read_text(encoding="utf-8")
    tables = _report_tables(text)
    assert len(tables) == 3  # one per claim
    checked = 0
    for runs, rows in tables:
        for row in rows:
            metric = re.search(r"`(\w+)`", row[0]).group(1)
            window = re.search(r"t ≥ ([\d.]+) s", row[0])
            t_from = float(window.group(1)) if window else 0.0
            channel = _SYM[row[1]]
            for run, cell in zip(runs, row):
                if run is None:
                    continue
                want = values[(run, metric, channel, t_from)]
                got = _value(cell)
                if math.isnan(want):
                    assert math.isnan(got), (run, metric, channel)
                else:
                    assert got == pytest.approx(want, rel=6e-4, abs=1e-300), (run, metric, channel, t_from)
                checked += 1
    assert checked >= 80


def test_report_theory_table_matches_theory_csv(reproduced):
    with (reproduced / "theory.csv").open(encoding="utf-8") as f:
        rows = {r["channel"]: r for r in csv.DictReader(f)}
    assert set(rows) == {"x", "y", "z", "phi", "theta", "psi"}
    text = (reproduced / "report.md").read_text(encoding="utf-8")
    body = [ln for ln in text.splitlines() if re.match(r"\| (x|y|z|φ|θ|ψ) \| -?\d", ln)]
    assert len(body) == 6
    for ln in body:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        r = rows[_SYM[cells[0]]]
        for cell, col in zip(cells[1:4] + cells[5:9], ["s0", "T_r1", "t_s", "e0", "T_r2", "T_r", "t_e"]):
            assert _value(cell) == pytest.approx(float(r[col]), rel=6e-4)
        assert cells[4] == r["s_status"] and cells[9] == r["e_status"]
    # the report says where the simulation exceeds the bound
    if any(r["s_status"] == "exceeds bound" for r in rows.values()):
        assert "exceeds the reaching-time bound" in text


def test_the_claims_hold(reproduced):
    v = _read_csv(reproduced / "metrics.csv")
    text = (reproduced / "report.md").read_text(encoding="utf-8")
    # 1: FTSC settles x, y, z sooner than TSMC
    for ch in ("x", "y", "z"):
        assert v[("case1", "settling_time", ch, 0.0)] < v[("case1-tsmc", "settling_time", ch, 0.0)]
    # 2: TSMC chatters more than FTSC by a wide margin: ≥ 10× at rest on every
    # control channel, and more over the whole run too
    for u in ("Ux", "Uy", "Uz", "tau_x", "tau_y", "tau_z"):
        assert v[("case1-tsmc", "chattering", u, 5.0)] >= 10 * v[("case1", "chattering", u, 5.0)]
        assert v[("case1-tsmc", "chattering", u, 0.0)] > 4 * v[("case1", "chattering", u, 0.0)]
    # 3: the DO lowers the IAE after t = 3 s on every disturbed axis
    for ch in ("x", "y", "z"):
        assert v[("case2-do", "IAE", ch, 3.0)] < v[("case2", "IAE", ch, 3.0)]
    for n in (1, 2, 3):
        assert re.search(rf"### Claim {n}: .* — \*\*supported\*\*", text)
    assert text.count("| **supported** |") == 3


def test_report_numbers_come_from_the_runs(reproduced, paper_runs):
    v = _read_csv(reproduced / "metrics.csv")
    for name, r in paper_runs.items():
        assert v[(name, "IAE", "x", 0.0)] == r.metrics["IAE"][0]
        assert v[(name, "IAE", "y", 3.0)] == r.compute_metrics(t_from=3.0)["IAE"][1]
        assert v[(name, "chattering", "tau_x", 5.0)] == r.compute_metrics(t_from=5.0)["chattering"][3]


def test_pid_baseline_is_a_third_case1_column(reproduced):
    text = (reproduced / "report.md").read_text(encoding="utf-8")
    runs, _ = _report_tables(text)[0]
    values = _read_csv(reproduced / "metrics.csv")
    assert "case1-pid" in ftsc.scenarios()
    assert [r for r in runs if r] == ["case1", "case1-tsmc", "case1-pid"]
    assert ("case1-pid", "IAE", "x", 0.0) in values
    assert "the PID baseline settles" in text


def test_without_pid_the_case1_comparison_has_two_columns(tmp_path, monkeypatch):
    monkeypatch.setattr(
        report, "paper_runs", lambda: {"case1": ["case1", "case1-tsmc"], "case2": ["case2", "case2-do"]}
    )
    rep = report.reproduce(tmp_path, log=None, figures=False)
    text = (tmp_path / "report.md").read_text(encoding="utf-8")
    runs, _ = _report_tables(text)[0]
    assert [r for r in runs if r] == ["case1", "case1-tsmc"]
    assert "PID" not in text
    assert [c.supported for c in rep.claims] == [True, True, True]


def test_run_prints_metrics_and_writes_files(tmp_path, capsys):
    status = cli.main(
        [
            "run",
            "case2",
            "--out",
            str(tmp_path),
            "--plot",
            "--set",
            "observer.position.enabled=true",
            "--set",
            "name=c2-do-pos",
        ]
    )
    assert status == 0
    out = capsys.readouterr().out
    assert "c2-do-pos" in out and "IAE" in out and "chattering" in out
    for name in (
        "c2-do-pos.npz",
        "c2-do-pos.toml",
        "c2-do-pos-metrics.csv",
        "c2-do-pos-overview.png",
        "c2-do-pos-disturbance.png",
        "c2-do-pos-convergence.png",
    ):
        assert (tmp_path / name).is_file(), name
        assert str(tmp_path / name) in out
    # the saved result and scenario are the run
    res = ftsc.load(tmp_path / "c2-do-pos.npz")
    assert res.scenario["observer.position.enabled"] is True
    again = ftsc.simulate(tmp_path / "c2-do-pos.toml")
    np.testing.assert_array_equal(again.metrics["IAE"], res.metrics["IAE"])
    with (tmp_path / "c2-do-pos-metrics.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 48
    assert float(rows[0]["value"]) == res.metrics["IAE"][0]


def test_run_a_toml_file_without_output(tmp_path, capsys):
    path = tmp_path / "short.toml"
    path.write_text('name = "short"\n[simulation]\nduration = 1.0\n', encoding="utf-8")
    assert cli.main(["run", str(path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("short") and "1001 samples" in out
    assert list(tmp_path.iterdir()) == [path]


def test_two_files_without_names_do_not_collide(tmp_path, capsys):
    out = tmp_path / "out"
    for stem, duration in (("calm", 0.2), ("gusty", 0.3)):
        (tmp_path / f"{stem}.toml").write_text(f"[simulation]\nduration = {duration}\n", encoding="utf-8")
        assert cli.main(["run", str(tmp_path / f"{stem}.toml"), "--out", str(out)]) == 0
    capsys.readouterr()
    assert {p.name for p in out.iterdir()} == {
        f"{s}{x}" for s in ("calm", "gusty") for x in (".npz", ".toml", "-metrics.csv")
    }
    assert len(ftsc.load(out / "calm.npz")) == 201 and len(ftsc.load(out / "gusty.npz")) == 301
    assert ftsc.load(out / "gusty.npz").name == "gusty"


def test_run_set_changes_a_kind_as_everywhere(tmp_path, capsys):
    # a built-in's reference is "constant": a new kind takes the helix's own keys
    args = ["run", "case1", "--out", str(tmp_path), "--set", "name=h", "--set", "simulation.duration=0.2"]
    assert cli.main([*args, "--set", "reference.kind=helix", "--set", "reference.radius=1.5"]) == 0
    ref = ftsc.Scenario.from_toml(tmp_path / "h.toml")["reference"]
    assert (
        ref["kind"] == "helix" and ref["radius"] == 1.5 and ref["center"] == [0.0, 0.0, 2.0] and "position" not in ref
    )
    # the controller table is replaced whole; the other --set fields of the call apply on top, in any order
    tuned = ["--set", "controller.filter.omega=30", "--set", "name=t"]
    assert cli.main([*args, *tuned, "--set", "controller.attitude.k2=3", "--set", "controller.kind=tsmc"]) == 0
    ctrl = ftsc.Scenario.from_toml(tmp_path / "t.toml")["controller"]
    assert ctrl["kind"] == "tsmc" and ctrl["filter"] == {"omega": 30.0, "zeta": 1.0}
    assert ctrl["attitude"] == {"alpha": 2.0, "beta": 0.1, "q_over_p": 0.8, "k1": 1.0, "k2": 3.0, "e_min": 1e-6}
    capsys.readouterr()


def test_run_rejects_bad_input(capsys):
    assert cli.main(["run", "case9"]) == 2
    assert "unknown scenario 'case9'" in capsys.readouterr().err
    assert cli.main(["run", "case1", "--set", "controller.position.p=6"]) == 2
    assert "odd integers" in capsys.readouterr().err
    # argparse's refusals too: one line and status 2 out of main(), no SystemExit
    assert cli.main(["run", "case1", "--set", "no-equals-sign"]) == 2
    assert "--set takes PATH=VALUE" in capsys.readouterr().err
    assert cli.main(["reproduce", "--format", "jpg"]) == 2
    assert "formats are png, pdf, svg" in capsys.readouterr().err


def test_a_misspelt_command_or_option_gets_the_closest(capsys):
    assert cli.main(["runn", "case1"]) == 2
    assert "invalid choice: 'runn'" in (err := capsys.readouterr().err) and "did you mean 'run'?" in err
    # the options of the command given: run has --set, montecarlo --seed
    assert cli.main(["run", "case1", "--sett", "simulation.duration=1"]) == 2
    assert "unrecognized arguments: --sett simulation.duration=1; did you mean '--set'?" in capsys.readouterr().err
    assert cli.main(["montecarlo", "case1", "--seeed", "2"]) == 2
    assert "did you mean '--seed'?" in capsys.readouterr().err
    # nothing close: no guess
    assert cli.main(["run", "case1", "--xyz"]) == 2
    assert "did you mean" not in capsys.readouterr().err


def test_run_warns_of_a_vehicle_that_flipped(capsys):
    # the run finishes "ok" with a finite state; the tilt says it did not fly
    assert cli.main(["run", "case1", "--set", "initial.attitude=[1.0, 0, 0]", "--set", "simulation.duration=2"]) == 0
    err = capsys.readouterr().err
    assert re.search(r"^ftsc run: warning: case1: the vehicle tilted past 90° \(up to 110° at t = 0\.652 s\)", err)
    res = ftsc.simulate("case1", {"initial.attitude": [1.0, 0.0, 0.0], "simulation.duration": 2.0})
    tilt = np.degrees(np.arccos(np.cos(res.attitude[:, 0]) * np.cos(res.attitude[:, 1])))
    assert round(float(tilt.max())) == 110 and float(res.t[np.argmax(tilt)]) == 0.652
    assert cli.main(["run", "case1", "--set", "simulation.duration=2"]) == 0
    assert "tilted" not in capsys.readouterr().err


def test_python_dash_m(tmp_path):
    done = subprocess.run([sys.executable, "-m", "ftsc", "list"], capture_output=True, text=True, check=True)
    for name in ("case1", "case1-tsmc", "case2", "case2-do"):
        assert re.search(rf"^{re.escape(name)}\s", done.stdout, re.M)
    done = subprocess.run([sys.executable, "-m", "ftsc", "--version"], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == f"ftsc {ftsc.__version__}"


# a subprocess whose Ctrl-C arrives while `import ftsc.cli` runs (a finder that
# signals the process when that import starts), then runs ENTRY
_CTRL_C_IN_IMPORT = """
import os, signal, sys
class CtrlC:
    def find_spec(self, name, path=None, target=None):
        if name == "ftsc.cli":
            os.kill(os.getpid(), signal.SIGINT)
        return None
sys.meta_path.insert(0, CtrlC())
sys.argv = ["ftsc", "list"]
{entry}
"""


def test_the_command_s_entry_point_is_the_launcher():
    import importlib.metadata

    (script,) = [e for e in importlib.metadata.entry_points(group="console_scripts") if e.name == "ftsc"]
    assert script.value == "_ftsc_cli:main"


def test_ctrl_c_while_ftsc_imports_ends_quietly():
    # the `ftsc` command's entry point holds it until the import is done
    entry = "import _ftsc_cli; sys.exit(_ftsc_cli.main())"
    done = subprocess.run([sys.executable, "-c", _CTRL_C_IN_IMPORT.format(entry=entry)], capture_output=True, text=True)
    assert (done.returncode, done.stdout, done.stderr) == (130, "", "ftsc: interrupted\n")
    # without it, the Ctrl-C ends in a traceback (what the launcher is for)
    entry = "from ftsc.cli import main; sys.exit(main())"
    done = subprocess.run([sys.executable, "-c", _CTRL_C_IN_IMPORT.format(entry=entry)], capture_output=True, text=True)
    assert "Traceback" in done.stderr and "KeyboardInterrupt" in done.stderr
    # no Ctrl-C: the command as ever
    code = "import sys; sys.argv = ['ftsc', 'list']\nimport _ftsc_cli; sys.exit(_ftsc_cli.main())"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0 and re.search(r"^case2-do\s", done.stdout, re.M), done.stderr


# --- the committed copy -----------------------------------------------------------------------
DOCS = ROOT / "docs" / "figures"


def test_committed_figures_are_current(reproduced):
    """docs/figures is `ftsc reproduce --out docs/figures`; if the core changed,
    regenerate it with that command."""
    committed = _read_csv(DOCS / "metrics.csv")
    fresh = _read_csv(reproduced / "metrics.csv")
    assert set(committed) == set(fresh), "runs differ: regenerate with `ftsc reproduce --out docs/figures`"
    for k, want in fresh.items():
        got = committed[k]
        assert (math.isnan(got) and math.isnan(want)) or got == pytest.approx(want, rel=1e-9, abs=1e-12), (
            f"{k}: committed {got}, fresh {want}; regenerate with `ftsc reproduce --out docs/figures`"
        )
    assert {f"{s}.png" for s in FIGURE_STEMS} <= {p.name for p in DOCS.iterdir()}
    assert (DOCS / "report.md").read_text(encoding="utf-8") == (reproduced / "report.md").read_text(encoding="utf-8")


def test_docs_page_quotes_the_current_claims_table():
    page = (ROOT / "docs" / "reproduce.md").read_text(encoding="utf-8")
    generated = (DOCS / "report.md").read_text(encoding="utf-8")
    rows = [ln for ln in page.splitlines() if re.match(r"\| [123] \|", ln)]
    assert len(rows) == 3
    theory_rows = [ln for ln in page.splitlines() if re.match(r"\| (x|y|z|φ|θ|ψ) \| -?\d", ln)]
    assert len(theory_rows) == 6
    for ln in rows + theory_rows:
        assert ln in generated, f"docs/reproduce.md is stale (regenerate docs/figures, update the page): {ln}"
    for s in FIGURE_STEMS:
        assert f"figures/{s}.png" in page


def test_run_plot_of_a_name_with_a_dot_writes_every_figure(tmp_path, capsys):
    args = ["run", "case1", "--set", "simulation.duration=0.3", "--set", "name=alpha1.5"]
    assert cli.main([*args, "--out", str(tmp_path), "--plot", "--format", "png,svg"]) == 0
    out = capsys.readouterr().out
    kinds = ("overview", "position", "attitude", "position_control", "attitude_control", "trajectory")
    for kind in kinds:
        for fmt in ("png", "svg"):
            f = tmp_path / f"alpha1.5-{kind}.{fmt}"
            assert f.is_file() and f"wrote {f}" in out
    assert not list(tmp_path.glob("alpha1.png")) and not list(tmp_path.glob(".*"))


def test_tune_without_a_feasible_trial_still_writes_its_trials(tmp_path, capsys):
    csv_out, png = tmp_path / "trials.csv", tmp_path / "tune.png"
    args = ["tune", "case1"]
    args += ["--space", "controller.position.alpha=0.5:5", "--objective", "mean(IAE.x)"]
    args += ["--constraint", "mean(IAE.x) < 0", "--vary", "simulation.duration=choice([0.2])"]
    args += ["--n", "2", "--trials", "3", "--batch", "3", "--sampler", "random", "--no-progress"]
    args += ["--storage", f"sqlite:///{tmp_path / 't.db'}", "--out", str(tmp_path / "best.toml")]
    assert cli.main([*args, "--trials-out", str(csv_out), "--plot", str(png)]) == 1
    out, err = capsys.readouterr()
    # which constraint never held, how close the best trial came, once
    assert "ftsc tune: no best scenario to write: no trial of 3 is feasible: " in err
    assert "constraint mean(IAE.x) < 0 does not hold in 3 of 3 (closest " in err
    assert err.count("does not hold in") == 1
    rows = list(csv.DictReader(csv_out.open()))
    assert len(rows) == 3 and {float(r["feasible"]) for r in rows} == {0.0}
    assert png.read_bytes()[:4] == b"\x89PNG" and not (tmp_path / "best.toml").exists()
    assert f"wrote {csv_out}" in out and f"wrote {png}" in out
