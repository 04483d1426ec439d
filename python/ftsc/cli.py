"""The ``ftsc`` command (also ``python -m ftsc``).

    ftsc reproduce [--out DIR] [--format png,pdf,svg] [--dpi N] [--quiet]
    ftsc run SCENARIO [--out DIR] [--set PATH=VALUE ...] [--plot [--format ...] [--dpi N]]
    ftsc montecarlo SCENARIO [--n N] [--seed S] [--vary PATH=DIST ...] [--out FILE]
                    [--threads T] [--chunk-size C] [--dask local|ADDRESS] [--max-memory BYTES]
                    [--plot PNG]
    ftsc tune SCENARIO --space PATH=LO:HI[:log] ... --objective EXPR [--constraint EXPR ...]
              [--vary PATH=DIST ...] [--n N] [--trials T] [--batch B] [--sampler cmaes|tpe|random]
              [--seed S] [--storage URL] [--study-name NAME] [--out best.toml] [--trials-out FILE.csv]
              [--plot PNG]
    ftsc list

``reproduce`` runs the paper's cases and writes every figure, ``metrics.csv``,
``theory.csv`` and ``report.md`` (see :mod:`ftsc.report`). ``run`` runs one
built-in scenario or TOML file, prints its metrics and, with ``--out``, saves the
result (``.npz``), the resolved scenario (``.toml``) and the metrics (``.csv``);
``--plot`` adds the figures. ``tune`` tunes fields of a scenario on Monte Carlo
batches (:func:`ftsc.tune`; docs/tuning.md), its study kept in a SQLite file
(``ftsc-tune.db`` by default) so that running the same command again resumes it.
Figures are drawn with matplotlib's Agg backend.

A user's error (a bad flag, scenario, value or path) is one line on stderr and a
non-zero exit status (2), never a traceback; outputs are checked before anything
runs, and a batch whose table cannot be written where asked is saved elsewhere
(the message says where).
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import math
import os
import re
import signal
import sys
import tempfile
import threading
import time
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn

from .plot import FIGURE_FORMATS

__all__ = ["main"]

DEFAULT_OUT = "ftsc-out"
#: The highest --dpi: a PNG of the largest figure stays within ftsc.plot.MAX_PIXELS.
MAX_DPI = 1200


class _UsageError(Exception):
    """A command line argparse refuses: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    #: the command line being parsed (main() sets it), for the closest option of its command
    given: tuple[str, ...] = ()

    def error(self, message: str) -> NoReturn:
        # one line (not the usage block), and no SystemExit out of main()
        raise _UsageError(f"{self.prog}: error: {message}{self._closest(message)} (see {self.prog} --help)")

    def _closest(self, message: str) -> str:
        """The closest command or option to the one argparse refuses (Python
        3.14's argparse suggests them itself; 3.10–3.13's do not)."""
        from .errors import closest, did_you_mean

        commands: dict[str, argparse.ArgumentParser] = {}
        for a in self._actions:
            if isinstance(a, argparse._SubParsersAction):
                commands.update(a.choices)
        choice = re.search(r"invalid choice: '([^']*)'", message)
        if choice:
            return did_you_mean(choice[1], list(commands))
        unknown = re.match(r"unrecognized arguments: (.*)", message)
        if not unknown:
            return ""
        # the options of the command given (main() hands over the arguments), by name
        used = next((commands[w] for w in self.given if w in commands), None)
        options = {
            o.lstrip("-"): o for q in (self, used) if q is not None for a in q._actions for o in a.option_strings
        }
        for token in unknown[1].split():
            near = closest(token.split("=")[0].lstrip("-"), list(options)) if token.startswith("--") else None
            if near is not None:
                return f"; did you mean {options[near]!r}?"
        return ""


def _line(text: object) -> str:
    """`text` on one line, of a readable length."""
    from .errors import MESSAGE_LIMIT, shorten

    return shorten(" ".join(str(text).split()), MESSAGE_LIMIT)


def _whole(low: int, high: int | None = None):
    """An argparse type: a whole number >= `low` (and <= `high`: ``1000``,
    ``1_000``, ``1e3``)."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            try:
                x = float(text)
            except ValueError:
                raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
            if not (math.isfinite(x) and x == int(x)):
                raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
            v = int(x)
        if v < low:
            raise argparse.ArgumentTypeError(f"{text!r}: must be >= {low}")
        if high is not None and v > high:
            raise argparse.ArgumentTypeError(f"{text!r}: must be <= {high}")
        return v

    parse.__name__ = "whole number"
    return parse


def _agg() -> None:
    import matplotlib

    matplotlib.use("Agg")


def _formats(text: str) -> list[str]:
    fmts = [f.strip().lower().lstrip(".") for f in text.split(",") if f.strip()]
    bad = [f for f in fmts if f not in FIGURE_FORMATS]
    if bad or not fmts:
        raise argparse.ArgumentTypeError(f"formats are png, pdf, svg (comma-separated), not {text!r}")
    return fmts


def _override(text: str) -> tuple[str, Any]:
    from ._toml import tomllib

    if "=" not in text:
        raise argparse.ArgumentTypeError(f"--set takes PATH=VALUE (e.g. controller.position.alpha=2), not {text!r}")
    path, raw = (p.strip() for p in text.split("=", 1))
    if not path:
        raise argparse.ArgumentTypeError(f"--set {text!r}: empty path")
    if "\n" in raw or "\r" in raw:
        raise argparse.ArgumentTypeError(f"--set {path}: the value must be on one line")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw  # a bare word: a string (e.g. controller.kind=tsmc)
    except RecursionError:
        raise argparse.ArgumentTypeError(f"--set {path}: the value is nested too deeply") from None
    return path, value


def _vary(text: str) -> tuple[str, str]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"--vary takes PATH=DIST (e.g. plant.m='relative(0.2)'), not {text!r}")
    path, dist = (p.strip() for p in text.split("=", 1))
    if not path:
        raise argparse.ArgumentTypeError(f"--vary {text!r}: empty path")
    return path, dist


def _parser() -> _Parser:
    from ._core import __version__

    p = _Parser(
        prog="ftsc", description="Finite-time synergetic control of quadrotors: simulate, compare, reproduce the paper."
    )
    p.add_argument("--version", action="version", version=f"ftsc {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    rp = sub.add_parser("reproduce", help="run the paper's cases; write figures, metrics.csv, theory.csv, report.md")
    rp.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help=f"output directory (default: {DEFAULT_OUT})")
    rp.add_argument(
        "--format",
        type=_formats,
        default=["png"],
        metavar="FMT",
        help="figure formats, comma-separated: png, pdf, svg (default: png)",
    )
    rp.add_argument(
        "--dpi", type=_whole(1, MAX_DPI), default=150, help=f"PNG resolution, 1 to {MAX_DPI} (default: 150)"
    )
    rp.add_argument("--quiet", "-q", action="store_true", help="print only the summary")

    run = sub.add_parser("run", help="run one scenario (built-in name or TOML file) and print its metrics")
    run.add_argument("scenario", metavar="SCENARIO", help="built-in name (see `ftsc list`) or path to a .toml file")
    run.add_argument(
        "--out", default=None, metavar="DIR", help="write the result (.npz), scenario (.toml) and metrics (.csv) here"
    )
    run.add_argument("--plot", action="store_true", help=f"also write the figures (to --out, default {DEFAULT_OUT})")
    run.add_argument(
        "--set",
        dest="overrides",
        type=_override,
        action="append",
        default=[],
        metavar="PATH=VALUE",
        help="change a field, e.g. --set controller.position.alpha=2 (repeatable)",
    )
    # None: not given, so that giving them without --plot can be refused
    run.add_argument(
        "--format", type=_formats, default=None, metavar="FMT", help="figure formats, with --plot (default: png)"
    )
    run.add_argument(
        "--dpi",
        type=_whole(1, MAX_DPI),
        default=None,
        help=f"PNG resolution, with --plot, 1 to {MAX_DPI} (default: 150)",
    )

    mc = sub.add_parser("montecarlo", help="run a Monte Carlo batch of a scenario; print a summary, save the table")
    mc.add_argument(
        "scenario", metavar="SCENARIO", help="built-in name or .toml file (its [montecarlo] table gives the defaults)"
    )
    mc.add_argument(
        "--n", type=_whole(0), default=None, help="number of runs (default: montecarlo.n of the file; one is needed)"
    )
    mc.add_argument("--seed", type=_whole(0), default=None, help="seed (default: montecarlo.seed of the file, else 0)")
    mc.add_argument(
        "--vary",
        type=_vary,
        action="append",
        default=[],
        metavar="PATH=DIST",
        help="e.g. --vary plant.m='relative(0.2)' --vary controller.position.alpha='uniform(1,2)' (repeatable; replaces the file's table)",
    )
    mc.add_argument("--out", default=None, metavar="FILE", help="write the table: .parquet, .csv or .npz")
    mc.add_argument(
        "--threads",
        type=_whole(0),
        default=None,
        help="worker threads, one run at a time each (default: all cores); with --dask, threads per task (default 1)",
    )
    mc.add_argument(
        "--chunk-size", type=_whole(1), default=None, help="runs per chunk (progress and Ctrl-C act between chunks)"
    )
    mc.add_argument(
        "--dask",
        default=None,
        metavar="local|ADDRESS",
        help="hand chunks to Dask: 'local' starts a LocalCluster, else a scheduler address",
    )
    mc.add_argument(
        "--max-memory",
        type=_whole(1),
        default=2 << 30,
        metavar="BYTES",
        help="the most memory the batch may take, checked before it runs (default: 2 GiB, 2147483648)",
    )
    mc.add_argument("--metric", default="IAE.x", help="metric column for the summary and the figure (default: IAE.x)")
    mc.add_argument(
        "--plot",
        default=None,
        metavar="PNG",
        help="write a robustness figure (histograms, scatter against the first varied field)",
    )
    mc.add_argument("--no-progress", action="store_true", help="no progress bar")

    _tune_parser(sub)
    sub.add_parser("list", help="list the built-in scenarios")
    return p


def _space(text: str) -> tuple[str, str]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(
            f"--space takes PATH=RANGE (e.g. controller.position.alpha=0.5:5, controller.position.tau=0.05:1:log), not {text!r}"
        )
    path, spec = (p.strip() for p in text.split("=", 1))
    if not path:
        raise argparse.ArgumentTypeError(f"--space {text!r}: empty path")
    return path, spec


#: Where ``ftsc tune`` keeps its study unless --storage says otherwise.
DEFAULT_STORAGE = "sqlite:///ftsc-tune.db"


def _tune_parser(sub: Any) -> None:
    tp = sub.add_parser(
        "tune", help="tune fields of a scenario on Monte Carlo batches (Optuna); resumable, writes the best as TOML"
    )
    tp.add_argument("scenario", metavar="SCENARIO", help="built-in name or .toml file")
    tp.add_argument(
        "--space",
        type=_space,
        action="append",
        default=[],
        required=True,
        metavar="PATH=RANGE",
        help="a tuned field: LO:HI, LO:HI:log, LO:HI:int, 'choice(a, b)', or PATH/OTHER=odd_pair(HIGH) for FTSC's p/r "
        "(repeatable)",
    )
    tp.add_argument(
        "--objective",
        required=True,
        metavar="EXPR",
        help="to minimise, e.g. 'mean(IAE.x + IAE.y + IAE.z) + 0.01 * p95(effort.Uz)'",
    )
    tp.add_argument(
        "--constraint",
        action="append",
        default=[],
        metavar="EXPR",
        help="e.g. 'p95(settling_time.z) <= 4' (repeatable)",
    )
    tp.add_argument(
        "--max-failure-rate", type=float, default=0.0, help="fraction of a trial's runs that may fail (default 0)"
    )
    tp.add_argument(
        "--vary",
        type=_vary,
        action="append",
        default=[],
        metavar="PATH=DIST",
        help="the samples, e.g. --vary plant.m='relative(0.2)' (repeatable; default: the file's [montecarlo] table)",
    )
    tp.add_argument("--n", type=_whole(1), default=32, help="samples per trial (default 32)")
    tp.add_argument("--trials", type=_whole(1), default=200, help="trials of the study in all (default 200)")
    tp.add_argument("--batch", type=_whole(1), default=8, help="trials run together (default 8)")
    tp.add_argument("--sampler", default="cmaes", help="cmaes, tpe or random (default cmaes)")
    tp.add_argument("--seed", type=_whole(0), default=0, help="the samples' seed (default 0)")
    tp.add_argument(
        "--storage",
        default=DEFAULT_STORAGE,
        metavar="URL",
        help=f"Optuna storage; the same command resumes the study (default {DEFAULT_STORAGE})",
    )
    tp.add_argument("--study-name", default=None, help="the study's name in the storage (default: ftsc-SCENARIO)")
    tp.add_argument("--out", default=None, metavar="TOML", help="write the best scenario here (.toml)")
    tp.add_argument("--trials-out", default=None, metavar="CSV", help="write the trials table here (.csv)")
    tp.add_argument("--plot", default=None, metavar="PNG", help="write the study's figure")
    tp.add_argument("--threads", type=_whole(0), default=None, help="worker threads (default: all cores)")
    tp.add_argument("--no-progress", action="store_true", help="no progress bar")


# --- commands ---------------------------------------------------------------------------------
def _cmd_list(args: argparse.Namespace) -> int:
    from .scenario import scenarios

    items = scenarios()
    width = max(len(n) for n in items)
    for name, desc in items.items():
        print(f"{name:<{width}}  {desc}")
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    _agg()
    from .report import reproduce

    out = _writable_dir(Path(args.out), "--out")
    print(f"ftsc reproduce: writing to {out}/")
    started = time.time()
    try:
        rep = reproduce(out, formats=args.format, dpi=args.dpi, log=None if args.quiet else print)
    except KeyboardInterrupt:
        # each file is written whole (ftsc.plot.save renames it into place); say
        # which are this run's, as report.md, written last, is not among them
        kept = sorted(f.name for f in out.iterdir() if f.is_file() and f.stat().st_mtime >= started - 1)
        print(
            f"ftsc reproduce: interrupted; kept the {len(kept)} files written to {out}/ so far"
            + (f" ({', '.join(kept[:6])}{', …' if len(kept) > 6 else ''})" if kept else "")
            + "; no report.md. Run the command again for all of them",
            file=sys.stderr,
        )
        return 130
    print()
    for c in rep.claims:
        print(f"  claim {c.number}: {c.statement} — {c.verdict.upper()}")
        print(f"           {c.summary}")
    print()
    print(f"wrote {len(rep.files)} files to {out}/ in {rep.seconds:.1f} s; read {out / 'report.md'}")
    return 0


def _fmt(v: float) -> str:
    return "—" if math.isnan(v) else f"{v:.4g}"


def _print_metrics(result: Any) -> None:
    from .metrics import CONTROL_METRICS, METRICS

    chans = list(result.channels)
    ctrls = list(result.controls)
    w = 11
    print(f"{'metric':<14}" + "".join(f"{c:>{w}}" for c in chans))
    for m in METRICS:
        if m in CONTROL_METRICS:
            continue
        print(f"{m:<14}" + "".join(f"{_fmt(float(v)):>{w}}" for v in result.metrics[m]))
    print(f"{'':<14}" + "".join(f"{c:>{w}}" for c in ctrls))
    for m in METRICS:
        if m in CONTROL_METRICS:
            print(f"{m:<14}" + "".join(f"{_fmt(float(v)):>{w}}" for v in result.metrics[m]))


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("_") or "run"


def _write_run(result: Any, out: Path) -> list[Path]:
    from .metrics import CONTROL_METRICS, METRICS

    out.mkdir(parents=True, exist_ok=True)
    stem = _slug(result.name)
    files = [result.save(out / f"{stem}.npz")]
    toml = out / f"{stem}.toml"
    result.scenario.to_toml(toml)
    files.append(toml)
    mpath = out / f"{stem}-metrics.csv"
    with mpath.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["run", "metric", "channel", "value"])
        for m in METRICS:
            chans = result.controls if m in CONTROL_METRICS else result.channels
            for ch, v in zip(chans, result.metrics[m]):
                w.writerow([result.name, m, ch, repr(float(v))])
    files.append(mpath)
    return files


def _plot_run(result: Any, out: Path, formats: Sequence[str], dpi: int) -> list[Path]:
    import matplotlib.pyplot as plt

    from . import plot, theory

    out.mkdir(parents=True, exist_ok=True)
    stem = _slug(result.name)
    sc = result.scenario
    figures = [
        ("overview", lambda: plot.overview(result)),
        ("position", lambda: plot.position(result, title=f"Position tracking — {result.name}")),
        ("attitude", lambda: plot.attitude(result, title=f"Attitude — {result.name}")),
        (
            "position_control",
            lambda: plot.position_control(result, title=f"Position controller outputs — {result.name}"),
        ),
        (
            "attitude_control",
            lambda: plot.attitude_control(result, title=f"Attitude controller outputs — {result.name}"),
        ),
        ("trajectory", lambda: plot.trajectory(result, title=f"3-D trajectory — {result.name}")),
    ]
    if plot._moving_reference(result):
        # a trajectory reference (helix, figure8, waypoints, …): flown vs reference path
        figures.append(("path", lambda: plot.path(result)))
    if sc["disturbance"] or sc["observer.position.enabled"] or sc["observer.attitude.enabled"]:
        # wind acts through drag and model mismatch through the plant: neither is in
        # the recorded d, but the observers estimate their lumped effect
        windy = sc["plant.model"] == "rigid-body" and (
            any(sc["wind.mean"]) or sc["wind.gusts"] or sc["wind.turbulence.intensity"] != "none"
        )
        dtitle = f"Disturbance and its estimate — {result.name}"
        if sc["plant.model"] == "rigid-body":
            dtitle += "\n" + (
                "$\\hat D$ lumps wind drag and model error; $d$ is the explicit disturbance only"
                if windy
                else "$\\hat D$ lumps the rigid-body and parameter model error; $d$ is the explicit disturbance only"
            )
        figures.append(("disturbance", lambda: plot.disturbance(result, title=dtitle)))
    if (
        sc["controller.kind"] == "ftsc"
        and result.success
        and sc["plant.model"] == "paper"
        and not plot._moving_reference(result)
    ):
        # the bounds of docs/semantics.md §13 are for model (4) and a set-point; on the
        # rigid body, in wind or along a trajectory they do not apply, so they are not drawn
        figures.append(("convergence", lambda: plot.convergence(result, theory.settling_time_bound(result))))
    files: list[Path] = []
    for kind, make in figures:
        fig = make()
        try:
            files += plot.save(fig, out / f"{stem}-{kind}", formats=formats, dpi=dpi)
        finally:
            plt.close(fig)
    return files


def _writable_dir(path: Path, what: str) -> Path:
    """Makes directory `path` (and its parents) and checks that it takes a file,
    before anything runs; a :class:`ftsc.ConfigError` saying why not."""
    from .errors import ConfigError, shorten

    where = shorten(str(path))
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".ftsc-check-"):
            pass  # the one sure test (permission bits do not bind root)
    except OSError as e:
        raise ConfigError(f"{what} {where}: cannot write there: {e.strerror or e}") from None
    return path


def _figure_path(text: str) -> Path:
    """A figure file `--plot` names, checked before the batch runs."""
    from .errors import ConfigError, shorten

    p = Path(text)
    fmt = p.suffix.lower().lstrip(".")
    # as ftsc.plot.save reads it: a suffix of letters is a format (jpg is refused),
    # another is part of the name ("m_v1.5" is m_v1.5.png)
    if fmt.isalpha() and fmt not in FIGURE_FORMATS:
        raise ConfigError(f"--plot {shorten(text)}: figures are {', '.join(FIGURE_FORMATS)}, not {fmt!r}")
    if p.is_dir():
        raise ConfigError(f"--plot {shorten(text)}: is a directory; give a file name")
    _writable_dir(p.parent, "--plot")
    return p


def _cmd_run(args: argparse.Namespace) -> int:
    from .errors import ConfigError, DivergenceError, NumericalWarning
    from .scenario import as_scenario
    from .simulation import simulate

    if not args.plot and (args.format is not None or args.dpi is not None):
        given = " and ".join(o for o, v in (("--format", args.format), ("--dpi", args.dpi)) if v is not None)
        raise ConfigError(f"{given}: set how figures are written, and only --plot writes them")
    formats = args.format or ["png"]
    dpi = 150 if args.dpi is None else args.dpi
    sc = as_scenario(args.scenario)
    if args.overrides:
        sc = sc.replace(dict(args.overrides))
    if args.out is not None:
        _writable_dir(Path(args.out), "--out")
    if args.plot:
        _writable_dir(Path(args.out or DEFAULT_OUT), "--plot: figures go to")
    t0 = time.perf_counter()
    status = 0
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NumericalWarning)  # said below, on one line
            result = simulate(sc)
    except DivergenceError as e:
        print(f"ftsc run: {sc.name}: {_line(e.message)} (t = {e.t:g} s)", file=sys.stderr)
        if e.result is None:
            return 1
        result, status = e.result, 1
    elapsed = time.perf_counter() - t0
    if result.warning:
        print(f"ftsc run: warning: {sc.name}: {_line(result.warning)}", file=sys.stderr)
    flipped = _flipped(result)
    if flipped:
        print(f"ftsc run: warning: {sc.name}: {flipped}", file=sys.stderr)
    desc = sc["description"]
    print(f"{result.name}: {desc}" if desc else result.name)
    print(
        f"{len(result)} samples, t = 0…{result.t[-1]:g} s, {result.steps} steps in {elapsed * 1e3:.0f} ms, {result.message}"
    )
    print()
    _print_metrics(result)
    files: list[Path] = []
    if args.out is not None:
        files += _write_run(result, Path(args.out))
    if args.plot:
        _agg()
        files += _plot_run(result, Path(args.out or DEFAULT_OUT), formats, dpi)
    if files:
        print()
        for f in files:
            print(f"  wrote {f}")
    return status


def _flipped(result: Any) -> str:
    """What to say of a run whose vehicle tilted past 90° (its thrust pointing
    down), or "": such a run finishes "ok", with a finite state, yet it did not
    fly (a figure shows it; a status does not)."""
    if not result.max_tilt > 90.0:
        return ""
    k = int(result.tilt.argmax())
    return (
        f"the vehicle tilted past 90° (up to {result.tilt[k]:.0f}° at t = {result.t[k]:g} s): the run finished, "
        "but it flipped; its metrics describe a vehicle out of control"
    )


def _save_table(res: Any, out: str) -> int:
    """Writes the batch's table to `out`; if that fails, to a new ``.npz`` file in
    the current directory, else in the temporary one, and says where. The exit
    status: 0, or 1 when the table is not where it was asked for."""
    try:
        print(f"  wrote {res.save(out)}")
        return 0
    except (OSError, ImportError, ValueError) as e:
        reason = _line(getattr(e, "strerror", None) or e)
    stem = f"ftsc-montecarlo-{_slug(res.scenario.name)}-"
    for folder in (Path.cwd(), Path(tempfile.gettempdir())):
        try:
            fd, name = tempfile.mkstemp(suffix=".npz", prefix=stem, dir=folder)  # a name of its own
            os.close(fd)
            fallback = res.save(name)
        except OSError:
            continue
        print(
            f"ftsc montecarlo: error: could not write {out} ({reason}); the table is saved in {fallback} instead",
            file=sys.stderr,
        )
        return 1
    print(
        f"ftsc montecarlo: error: could not write {out} ({reason}), nor a copy in the current or the temporary "
        "directory: the table is lost",
        file=sys.stderr,
    )
    return 1


def _cmd_montecarlo(args: argparse.Namespace) -> int:
    from .errors import ConfigError
    from .montecarlo import monte_carlo
    from .montecarlo_result import METRIC_COLUMNS, check_output
    from .scenario import as_scenario

    # everything that can be checked is, before the batch (and a Dask cluster) starts
    sc = as_scenario(args.scenario)
    if args.n is None and "n" not in sc.montecarlo:
        raise ConfigError(f"{sc.name}: how many runs? give --n N, or an n in the scenario's [montecarlo] table")
    if args.metric not in METRIC_COLUMNS:
        raise ConfigError(f"--metric {args.metric!r}: not a metric column (e.g. IAE.x, settling_time.z, effort.Ux)")
    if args.out:
        check_output(args.out)
    if args.plot:
        _figure_path(args.plot)
    vary = _unique("--vary", args.vary)
    with contextlib.ExitStack() as stack:
        executor = None
        if args.dask is not None:
            try:
                import distributed
            except ImportError:
                raise ConfigError("--dask needs dask.distributed: pip install 'ftsc[dask]'") from None
            try:
                if args.dask == "local":
                    # no dashboard; the scheduler's HTTP server (health, metrics)
                    # still starts, on a free port rather than 8787, which another
                    # cluster (a notebook's) often holds
                    cluster = stack.enter_context(
                        distributed.LocalCluster(
                            host="127.0.0.1",
                            dashboard_address=None,
                            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                            processes=True,
                        )
                    )
                    client = stack.enter_context(distributed.Client(cluster))
                else:
                    client = stack.enter_context(distributed.Client(args.dask, timeout="10s"))
            except (OSError, ValueError, TypeError) as e:
                raise ConfigError(f"--dask {args.dask}: cannot connect: {_line(e)}") from None
            executor = client.get_executor()
            print(
                f"ftsc montecarlo: dask scheduler {client.scheduler.address}, {len(client.scheduler_info()['workers'])} workers"
            )
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as said:
            warnings.simplefilter("always", RuntimeWarning)
            res = monte_carlo(
                sc,
                n=args.n,
                seed=args.seed,
                vary=vary,
                threads=args.threads,
                executor=executor,
                chunk_size=args.chunk_size,
                progress=not args.no_progress,
                max_memory=args.max_memory,
            )
        elapsed = time.perf_counter() - t0
    for w in said:  # one line each (a failing executor's), not a warning's source line
        print(f"ftsc montecarlo: warning: {_line(w.message)}", file=sys.stderr)
    # the table first, and a second Ctrl-C waits for it: finished runs are not lost
    with _deferred_interrupt():
        status = _save_table(res, args.out) if args.out else 0
    print(res.report(by=args.metric))
    print(f"{len(res)} runs in {elapsed:.2f} s ({len(res) / elapsed if elapsed else float('nan'):.0f} runs/s)")
    # unsound runs finished, with their metrics (docs/montecarlo.md)
    if len(res) and not any(s in ("ok", "unsound") for s in res.table["status"].tolist()):
        print(f"ftsc montecarlo: error: none of the {len(res)} runs finished (see the statuses above)", file=sys.stderr)
        status = status or 1
    if args.plot:
        _agg()
        import matplotlib.pyplot as plt

        from . import plot

        fig = plot.montecarlo(res, metrics=(args.metric,), against=res.paths[0] if res.paths else None)
        try:
            with _deferred_interrupt():
                if not _try_write("montecarlo", "--plot", args.plot, lambda: plot.save(fig, args.plot)):
                    status = status or 1
        finally:
            plt.close(fig)
    if res.partial:
        # stopped by a failing executor (its runs say so), or else by Ctrl-C
        broke = any(str(m).startswith("executor failed") for m in res.table["message"])
        return (status or 1) if broke else 130
    return status


def _unique(option: str, pairs: Sequence[tuple[str, str]]) -> dict[str, str] | None:
    """PATH=VALUE options as a dict; a path given twice is refused, not
    silently the last one."""
    from .errors import ConfigError

    out: dict[str, str] = {}
    for path, value in pairs:
        if path in out:
            raise ConfigError(f"{option} {path}: given twice ({out[path]!r} and {value!r})")
        out[path] = value
    return out or None


@contextlib.contextmanager
def _deferred_interrupt() -> Iterator[None]:
    """A block that a Ctrl-C does not cut short: it is raised when the block
    ends, so that a file being written is written whole (a second Ctrl-C, or
    ``timeout -s INT``'s signal to the group, would otherwise land in it)."""
    if threading.current_thread() is not threading.main_thread() or signal.getsignal(signal.SIGINT) in (
        signal.SIG_IGN,
        None,
    ):
        yield  # a process that ignores Ctrl-C goes on ignoring it
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def _try_write(command: str, option: str, path: Any, write: Any) -> bool:
    """Writes a file with `write`, saying which; False, with the option, the file
    and the reason on stderr (a full disk's OSError names neither), if it cannot
    be written."""
    try:
        written = write()
    except (OSError, ValueError) as e:
        reason = getattr(e, "strerror", None) or e
        print(f"ftsc {command}: error: {option} {path}: could not write it ({_line(reason)})", file=sys.stderr)
        return False
    for f in written if isinstance(written, list) else [path]:
        print(f"  wrote {f}")
    return True


def _file_path(option: str, text: str, suffix: str) -> Path:
    """An output file an option names, checked before anything runs."""
    from .errors import ConfigError, shorten

    p = Path(text)
    if p.suffix.lower() != suffix:
        raise ConfigError(f"{option} {shorten(text)}: give a file name ending in {suffix}")
    if p.is_dir():
        raise ConfigError(f"{option} {shorten(text)}: is a directory; give a file name")
    _writable_dir(p.parent, option)
    return p


def _sqlite_path(url: str) -> Path | None:
    """The file of a ``sqlite:///FILE`` URL (None for another database or in memory)."""
    prefix = "sqlite:///"
    if not url.startswith(prefix) or url[len(prefix) :] in ("", ":memory:"):
        return None
    return Path(url[len(prefix) :])


def _cmd_tune(args: argparse.Namespace) -> int:
    from .errors import ConfigError
    from .scenario import as_scenario
    from .tune import parse_space, tune

    sc = as_scenario(args.scenario)
    space = dict(args.space)
    if len(space) != len(args.space):
        raise ConfigError("--space: a field is given twice")
    parse_space(sc, space)  # before a database is made
    out = _file_path("--out", args.out, ".toml") if args.out else None
    trials_out = _file_path("--trials-out", args.trials_out, ".csv") if args.trials_out else None
    if args.plot:
        _figure_path(args.plot)
    if args.storage.startswith("sqlite:///") and args.storage[len("sqlite:///") :] in ("", ":memory:"):
        raise ConfigError(
            f"--storage {args.storage}: a study in memory ends with the command and cannot be resumed; "
            "give a file (sqlite:///study.db)"
        )
    db = _sqlite_path(args.storage)
    if db is not None:
        if db.is_dir():
            raise ConfigError(f"--storage {args.storage}: {db} is a directory")
        _writable_dir(db.parent if str(db.parent) else Path("."), "--storage")
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always", RuntimeWarning)
        res = _tune_call(tune, sc, space, args)
    broke = False
    for w in said:  # one line each; a failing executor's stops the study like Ctrl-C, but is no Ctrl-C
        if res.best_params is None and str(w.message) == f"ftsc.tune: {res.why_infeasible}":
            continue  # the report below says it, as why there is no best scenario
        print(f"ftsc tune: warning: {_line(w.message)}", file=sys.stderr)
        broke |= str(w.message).startswith("the executor failed")
    return _tune_report(res, args, out, trials_out, broke)


def _tune_call(tune: Any, sc: Any, space: dict[str, str], args: argparse.Namespace) -> Any:
    return tune(
        sc,
        space,
        args.objective,
        vary=_unique("--vary", args.vary),
        n=args.n,
        trials=args.trials,
        batch=args.batch,
        seed=args.seed,
        sampler=args.sampler,
        constraints=args.constraint,
        max_failure_rate=args.max_failure_rate,
        storage=args.storage,
        study_name=args.study_name,
        threads=args.threads,
        progress=not args.no_progress,
    )


def _tune_report(res: Any, args: argparse.Namespace, out: Path | None, trials_out: Path | None, broke: bool) -> int:
    """Prints a study's outcome and writes its files; the exit status."""
    study = res.study
    from .tune import _finished

    done = _finished(study)  # what counts toward --trials; interrupted trials are run anew
    stopped = len(study.trials) - done
    print(
        f"study {study.study_name!r} in {args.storage}: {done} trials"
        + (f" (+{stopped} interrupted, not counted)" if stopped else "")
        + (" (interrupted; run the same command to resume)" if res.interrupted else "")
    )
    if res.runs:
        rate = res.runs / res.seconds if res.seconds else float("nan")
        print(
            f"this session: {res.runs} runs in {res.seconds:.1f} s ({rate:.0f} runs/s), "
            f"{res.batch_seconds:.1f} s of it in the batches"
        )
    status = (1 if broke else 130) if res.interrupted else 0
    best = res.best_params
    if best is None:
        # the trials and the figure still say why none is feasible
        why = res.why_infeasible or "no trial is feasible yet"
        print(f"ftsc tune: no best scenario to write: {why}", file=sys.stderr)
        status = status or 1
    else:
        print(
            f"best: trial {res.best_trial.number}, objective {res.best_value:.6g} (baseline {_fmt(res.baseline_value)})"
        )
        for path, value in best.items():
            print(f"  {path} = {value!r}")
    # each file on its own: one that cannot be written does not keep the others
    failed = False
    with _deferred_interrupt():
        best_scenario = res.best_scenario if best is not None else None
        if out is not None and best_scenario is not None:
            failed |= not _try_write("tune", "--out", out, lambda: best_scenario.to_toml(out))
        if trials_out is not None:
            failed |= not _try_write("tune", "--trials-out", trials_out, lambda: res.trials.to_csv(trials_out))
        if args.plot and len(res.study.trials):
            _agg()
            import matplotlib.pyplot as plt

            from . import plot

            fig = res.plot()
            try:
                failed |= not _try_write("tune", "--plot", args.plot, lambda: plot.save(fig, args.plot))
            finally:
                plt.close(fig)
    return status or (1 if failed else 0)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``ftsc`` console script.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: 0 on success; a user's error is one line on stderr, with
        status 2 for a bad command line or input, 1 for a file that cannot be
        written or read, 130 on Ctrl-C.
    """
    from .errors import ConfigError, FtscError

    parser = _parser()
    parser.given = tuple(sys.argv[1:] if argv is None else argv)
    try:
        args = parser.parse_args(argv)
    except _UsageError as e:
        print(_line(e), file=sys.stderr)
        return 2
    except SystemExit as e:  # --help and --version print and stop
        return e.code if isinstance(e.code, int) else 0
    where = f"ftsc {args.command}"
    try:
        commands = {
            "reproduce": _cmd_reproduce,
            "run": _cmd_run,
            "montecarlo": _cmd_montecarlo,
            "tune": _cmd_tune,
            "list": _cmd_list,
        }
        return commands[args.command](args)
    except ConfigError as e:
        print(f"{where}: error: {_line(e)}", file=sys.stderr)
        return 2
    except FtscError as e:
        print(f"{where}: error: {_line(e)}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # pragma: no cover - e.g. `ftsc list | head`
        return 0
    except OSError as e:
        name = f"{e.filename}: " if e.filename else ""
        print(f"{where}: error: {_line(name + (e.strerror or str(e)))}", file=sys.stderr)
        return 1
    except ImportError as e:
        print(f"{where}: error: {_line(e)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{where}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
