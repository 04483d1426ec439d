"""The fair comparison of docs/tuning.md: FTSC, TSMC and PID, each tuned with the
same budget on a robust Case II, then judged on fresh samples.

    python examples/fair_comparison.py --out docs/figures/tuning

Case II with its disturbance observers (``case2-do``) is made robust: ±20 % mass
and inertia mismatch in the plant, the three disturbance amplitudes within ±50 %
and the two sine phases anywhere in [0, 2π). Each controller kind has its
position gains tuned by CMA-ES on the same n samples (seed 1), with the same
number of trials, the same objective, the same overshoot rule and the same
observers; the attitude gains stay at their defaults. Then the paper's (or the default) gains and the tuned
ones of each kind are evaluated on other samples (seed 1001), so no controller is
judged on the samples it was tuned on.

Writes, in --out: ``comparison.csv`` (the fresh-sample table), ``comparison.md``
(the same as Markdown, quoted in docs/tuning.md), ``paired.md`` (tuned FTSC
against each tuned baseline, sample by sample), ``at_rest.md`` (the chattering
claim with each configuration's gains), ``fair_comparison.png``, the
tuned scenarios ``tuned-ftsc.toml``, ``tuned-tsmc.toml``, ``tuned-pid.toml``, and
each study's trials ``trials-KIND.csv``.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

import ftsc

TWO_PI = 2 * math.pi
#: The robust Case II: model mismatch and disturbances drawn per sample.
VARY = {
    "plant.m": "relative(0.2)",
    "plant.Ix": "relative(0.2)",
    "plant.Iy": "relative(0.2)",
    "plant.Iz": "relative(0.2)",
    "disturbance.0.amplitude": "relative(0.5)",
    "disturbance.1.amplitude": "relative(0.5)",
    "disturbance.2.amplitude": "relative(0.5)",
    "disturbance.1.phase": f"uniform(0, {TWO_PI!r})",
    "disturbance.2.phase": f"uniform(0, {TWO_PI!r})",
}
#: Tracking error, with a price on control effort and on its variation, so no gain wins by growing without bound.
OBJECTIVE = (
    "mean(IAE.x + IAE.y + IAE.z)"
    " + 0.002 * mean(effort.Ux + effort.Uy + effort.Uz)"
    " + 0.002 * mean(chattering.Ux + chattering.Uy + chattering.Uz)"
)
#: A design rule for every controller: at most 5 % overshoot of the 2 m steps on x and z in 95 % of the samples
#: (y is left out: its 4 sin 5t disturbance pushes it past the set-point whatever the gains).
CONSTRAINTS = ["p95(overshoot.x) <= 0.1", "p95(overshoot.z) <= 0.1"]
#: The position gains of each kind (docs/semantics.md §5, §11, §14), each range holding the paper's or default value.
SPACES = {
    "ftsc": {
        "controller.position.alpha": "0.2:10:log",
        "controller.position.beta": "0.01:2:log",
        "controller.position.gamma": "0.3:0.95",
        "controller.position.p/r": "odd_pair(15)",
        "controller.position.tau": "0.02:2:log",
        "controller.position.kn": "0.1:20:log",
    },
    "tsmc": {
        "controller.position.alpha": "0.2:10:log",
        "controller.position.beta": "0.01:2:log",
        "controller.position.q_over_p": "0.3:0.95",
        "controller.position.k1": "0.1:20:log",
        "controller.position.k2": "0.01:5:log",
    },
    "pid": {
        "controller.position.kp": "0.2:50:log",
        "controller.position.ki": "0:5",
        "controller.position.kd": "0.2:20:log",
    },
}
NAMES = {"ftsc": "FTSC", "tsmc": "TSMC", "pid": "PID"}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="docs/figures/tuning", help="output directory")
    ap.add_argument("--trials", type=int, default=160, help="trials per controller (the budget)")
    ap.add_argument("--n", type=int, default=16, help="samples per trial")
    ap.add_argument("--batch", type=int, default=8, help="trials per batch (CMA-ES population)")
    ap.add_argument("--fresh", type=int, default=64, help="fresh samples for the judgement")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = ftsc.Scenario.builtin("case2-do")
    t0 = time.perf_counter()

    studies: dict[str, ftsc.TuneResult] = {}
    for kind, space in SPACES.items():
        about = f"Case II made robust (±20 % mass and inertia, disturbances varied), {NAMES[kind]} with DO (kd = 50)"
        sc = base.replace({"controller.kind": kind, "name": f"case2-do-{kind}", "description": about})
        res = ftsc.tune(
            sc,
            space,
            OBJECTIVE,
            vary=VARY,
            n=args.n,
            trials=args.trials,
            batch=args.batch,
            seed=1,
            constraints=CONSTRAINTS,
            progress=False,
        )
        studies[kind] = res
        res.trials.to_csv(out / f"trials-{kind}.csv")
        res.best_scenario.to_toml(out / f"tuned-{kind}.toml")
        own = "" if res.baseline_feasible else ", breaks the overshoot rule"
        feasible = int(np.sum(res.trials["feasible"]))
        print(
            f"{NAMES[kind]}: {len(res.study.trials)} trials ({feasible} feasible), {res.runs} runs in {res.seconds:.1f} s; "
            f"objective {res.baseline_value:.4g} (paper/default{own}) → {res.best_value:.4g} (tuned)"
        )
        for path, value in res.best_params.items():
            print(f"    {path} = {value:.4g}")

    # the judgement, on samples no study saw: every configuration on the same fresh samples
    configs = []
    for kind, res in studies.items():
        own = {p: res.scenario[p] for p in res.best_params}
        configs.append((f"{NAMES[kind]} paper" if kind != "pid" else "PID default", kind, own))
        configs.append((f"{NAMES[kind]} tuned", kind, res.best_params))
    fresh = []
    for label, kind, params in configs:
        sc = studies[kind].scenario
        r = ftsc.evaluate(sc, [params], vary=VARY, n=args.fresh, seed=1001, progress=False)
        fresh.append((label, kind, r))
    rows = _table(fresh)
    _write_table(rows, out)
    _paired(fresh, out)
    _at_rest(fresh, out)
    _figure(studies, fresh, out)
    print(f"all in {time.perf_counter() - t0:.0f} s; wrote {out}/")


def _per_run(r: ftsc.EvaluateResult) -> np.ndarray:
    """The objective's terms run by run (its value if each run were a set of one), for the box plot."""
    t = r.set(0).table
    ok = r.set(0).ok
    iae = t["IAE.x"] + t["IAE.y"] + t["IAE.z"]
    effort = t["effort.Ux"] + t["effort.Uy"] + t["effort.Uz"]
    chat = t["chattering.Ux"] + t["chattering.Uy"] + t["chattering.Uz"]
    return (iae + 0.002 * effort + 0.002 * chat)[ok]


COLUMNS = [
    ("objective", OBJECTIVE),
    ("IAE x+y+z mean", "mean(IAE.x + IAE.y + IAE.z)"),
    ("IAE x+y+z p95", "p95(IAE.x + IAE.y + IAE.z)"),
    ("effort mean", "mean(effort.Ux + effort.Uy + effort.Uz)"),
    ("chattering mean", "mean(chattering.Ux + chattering.Uy + chattering.Uz)"),
    ("settling x p95 (s)", "p95(settling_time.x)"),
    ("settling z p95 (s)", "p95(settling_time.z)"),
    ("overshoot z max (m)", "max(overshoot.z)"),
    ("failure rate", "failure_rate"),
]


def _table(fresh: list[tuple[str, str, ftsc.EvaluateResult]]) -> list[dict[str, object]]:
    rows = []
    for label, _, r in fresh:
        row: dict[str, object] = {"controller": label}
        for name, expr in COLUMNS:
            row[name] = float(r.score(expr)[0])
        rows.append(row)
    return rows


def _write_table(rows: list[dict[str, object]], out: Path) -> None:
    names = list(rows[0])
    table = ftsc.Table(
        {c: [r[c] for r in rows] for c in names[1:]}, index=[r["controller"] for r in rows], index_name="controller"
    )
    table.to_csv(out / "comparison.csv")
    lines = ["| " + " | ".join(names) + " |", "|" + "---|" * len(names)]
    for r in rows:
        cells = [str(r["controller"])] + [_fmt(float(r[c])) for c in names[1:]]  # type: ignore[arg-type]
        lines.append("| " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    (out / "comparison.md").write_text(text, encoding="utf-8")
    print(text)


def _paired(fresh: list[tuple[str, str, ftsc.EvaluateResult]], out: Path) -> None:
    """Tuned FTSC against each tuned baseline, sample by sample (the samples are
    common to all, so the difference of two runs is that of the controllers)."""
    tuned = {kind: _per_run(r) for label, kind, r in fresh if "tuned" in label}
    lines = [
        "| tuned FTSC against | mean objective difference (FTSC − other) | samples where FTSC is better |",
        "|---|---|---|",
    ]
    for kind in ("tsmc", "pid"):
        if len(tuned[kind]) != len(tuned["ftsc"]):  # a failed run would misalign the pairs
            lines.append(f"| {NAMES[kind]} tuned | (runs failed: not paired) | |")
            continue
        d = tuned["ftsc"] - tuned[kind]
        lines.append(f"| {NAMES[kind]} tuned | {_fmt(float(np.mean(d)))} | {np.mean(d < 0):.0%} |")
    text = "\n".join(lines) + "\n"
    (out / "paired.md").write_text(text, encoding="utf-8")
    print(text)


def _at_rest(fresh: list[tuple[str, str, ftsc.EvaluateResult]], out: Path) -> None:
    """The paper's chattering claim re-checked with every configuration's gains: the
    total variation of the virtual control at rest (t >= 5 s) in Case I with the
    observers on (no disturbance, no mismatch), as docs/reproduce.md measures it."""
    lines = [
        "| controller | total variation of Ux, Uy, Uz at rest, t ≥ 5 s (Case I with the observers on) |",
        "|---|---|",
    ]
    for label, _, r in fresh:
        sc = r.scenarios[0].replace({"disturbance": []})
        m = ftsc.simulate(sc).compute_metrics(t_from=5.0)["chattering"][:3]
        lines.append(f"| {label} | {', '.join(_fmt(float(x)) for x in m)} |")
    text = "\n".join(lines) + "\n"
    (out / "at_rest.md").write_text(text, encoding="utf-8")
    print(text)


def _fmt(x: float) -> str:
    return "NaN" if math.isnan(x) else f"{x:.4g}"


def _figure(studies: dict[str, ftsc.TuneResult], fresh: list[tuple[str, str, ftsc.EvaluateResult]], out: Path) -> None:
    colors = {"ftsc": "C0", "tsmc": "C1", "pid": "C2"}
    with ftsc.plot.style():
        fig, axes = plt.subplots(1, 3, figsize=(14.0, 4.2), layout="constrained")
        a = axes[0]
        for kind, res in studies.items():
            t = res.trials
            ok = np.asarray(t["feasible"], dtype=bool)
            value = np.where(ok, np.asarray(t["value"], dtype=float), np.inf)
            best = np.minimum.accumulate(value)
            a.step(
                np.arange(len(best)),
                np.where(np.isfinite(best), best, np.nan),
                where="post",
                color=colors[kind],
                label=NAMES[kind],
            )
            a.axhline(res.baseline_value, color=colors[kind], ls=":", lw=1)
        a.set_xlabel("trial")
        a.set_ylabel("objective (tuning samples)")
        a.set_title("best so far (dotted: paper/default gains)")
        a.set_yscale("log")
        a.legend()

        a = axes[1]
        data = [_per_run(r) for _, _, r in fresh]
        box = a.boxplot(
            data, tick_labels=[lab.replace(" ", "\n") for lab, _, _ in fresh], patch_artist=True, showfliers=False
        )
        for patch, (label, kind, _) in zip(box["boxes"], fresh):
            patch.set_facecolor(colors[kind])
            patch.set_alpha(0.8 if "tuned" in label else 0.3)
        a.set_ylabel("objective per run (fresh samples)")
        a.set_title("fresh samples (seed 1001)")

        a = axes[2]
        for label, kind, r in fresh:
            if "tuned" not in label:
                continue
            res = ftsc.simulate(r.scenario_of(0, 0))
            a.plot(res.t, res.position[:, 1], color=colors[kind], label=label)
        a.plot(res.t, res.position_ref[:, 1], color="0.3", ls="--", lw=1, label="reference")
        a.set_xlabel("t (s)")
        a.set_ylabel("y (m)")
        a.set_title("tuned, fresh sample 0: y")
        a.legend(loc="lower right")
        fig.suptitle("Case II, robust: FTSC, TSMC and PID tuned with the same budget")
        fig.savefig(out / "fair_comparison.png", dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    main()
