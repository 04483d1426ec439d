"""The outcome of a Monte Carlo batch: :class:`MonteCarloResult` (one row per
run: index, sampled values, status, message, every metric per channel), its
summaries, and its files (``.parquet``, ``.csv``, ``.npz``) with
:func:`load_montecarlo` to read them back."""

from __future__ import annotations

import csv
import json
import numbers
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core, distributions, schema
from .errors import ConfigError, FileFormatError, did_you_mean, one_line, quote, shorten
from .errors import name as named
from .result import KEY_METRICS, read_npz
from .scenario import N_LIMIT, SEED_LIMIT, Scenario, count
from .table import Table

if TYPE_CHECKING:  # for the annotations only: optional packages, imported when used
    import pandas
    import xarray
    from matplotlib.figure import Figure

__all__ = ["FORMATS", "METRIC_COLUMNS", "MonteCarloResult", "check_output", "load_montecarlo"]

#: The file formats of :meth:`MonteCarloResult.save`, by suffix.
FORMATS = (".parquet", ".csv", ".npz")

#: Flat metric columns of the table: ``IAE.x`` … ``chattering.tau_z``.
METRIC_COLUMNS: tuple[str, ...] = schema.metric_columns()
# columns that are not numbers (the rest are float64)
_RUN, _STATUS, _MESSAGE = "run", "status", "message"


class MonteCarloResult:
    """The outcome of :func:`ftsc.monte_carlo`: one row per finished run.

    ``table`` is a dict of numpy arrays: ``run`` (index), one column per varied
    path, ``status`` (one of :data:`ftsc.schema.STATUS`: ``"ok"``, ``"invalid"``,
    ``"diverged"``, ``"failed"``, ``"unsound"``), ``message``, and every metric of
    docs/semantics.md §12 per channel (``IAE.x``, …, ``chattering.tau_z``).
    ``partial`` is True when the batch was stopped early (Ctrl-C, or a chunk the
    executor failed to run: its runs are ``failed``, with the message
    ``executor failed: …``); ``trajectories`` holds the kept signals when the
    batch was run with ``metrics_only=False``.

    Batches come from :func:`ftsc.monte_carlo` or :func:`load_montecarlo`; the
    constructor is theirs.

    Parameters
    ----------
    table : dict of str to ndarray
        The columns above, one row per finished run.
    scenario : Scenario
        The nominal scenario.
    vary : list of dict
        The variations, ``{"path": …, "dist": …}`` in the core's JSON form.
    seed, n : int
        The batch seed and the number of runs asked for.
    partial : bool
        Whether the batch was stopped before every run finished (Ctrl-C, or an
        executor that failed a chunk).
    trajectories : dict of str to ndarray, optional
        ``t`` ``(samples,)`` and each kept signal ``(runs, samples[, width])``.
    """

    def __init__(
        self,
        table: dict[str, np.ndarray],
        scenario: Scenario,
        vary: list[dict[str, Any]],
        seed: int,
        n: int,
        partial: bool = False,
        trajectories: dict[str, np.ndarray] | None = None,
    ):
        self.table = table
        self.scenario = scenario
        self.vary = vary
        self.seed = int(seed)
        self.n = int(n)
        self.partial = bool(partial)
        self.trajectories = trajectories

    # --- access ---------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.table[_RUN])

    def __getitem__(self, column: str) -> np.ndarray:
        return self.table[column]

    @property
    def paths(self) -> list[str]:
        """The varied field paths, in the order of their columns."""
        return [v["path"] for v in self.vary]

    @property
    def ok(self) -> np.ndarray:
        """Per row, whether its status is ``"ok"``: the run finished and its step
        resolves every fast mode. An ``unsound`` run finished too, with metrics,
        but is not ``ok`` (docs/semantics.md §25)."""
        return self.table[_STATUS] == schema.OK

    @property
    def failure_rate(self) -> float:
        """The fraction of the rows whose status is not ``"ok"``: runs that did not
        finish (``invalid``, ``diverged``, ``failed``) and ``unsound`` ones, which
        finished with metrics; NaN for an empty batch. In a partial batch, of the
        rows it has."""
        return float(np.mean(~self.ok)) if len(self) else float("nan")

    def _numbers(self, what: str, column: Any) -> np.ndarray:
        """The table's column `column`, checked to be one of numbers; `what` names
        the argument in the message."""
        numeric = [c for c, x in self.table.items() if x.dtype.kind in "fiu"]
        if not isinstance(column, str) or column not in self.table:
            varied = f", the varied fields {', '.join(self.paths)}" if self.paths else ""
            raise ConfigError(
                f"{what} = {quote(column)}: not a column of the table{did_you_mean(column, numeric)} "
                f"(metric columns such as IAE.x, effort.Uz{varied})"
            )
        if column not in numeric:
            raise ConfigError(
                f"{what} = {quote(column)}: a column of text, not numbers; use a metric column such as "
                "IAE.x or a varied field"
            )
        return self.table[column]

    def metric(self, name: str) -> np.ndarray:
        """One metric over its channels, per run.

        Parameters
        ----------
        name : str
            A metric of docs/semantics.md §12 (``"IAE"``, ``"effort"``, …).

        Returns
        -------
        ndarray
            ``(runs, 6)``: its columns ``name.x`` … (or ``name.Ux`` …) side by side.

        Raises
        ------
        ConfigError
            For a name that is not a metric (with the closest one).
        """
        if not isinstance(name, str) or name not in schema.METRICS:
            raise ConfigError(
                f"name = {quote(name)}: not a metric{did_you_mean(name, schema.METRICS)} "
                f"(one of {', '.join(schema.METRICS)})"
            )
        return np.column_stack([self.table[f"{name}.{c}"] for c in schema.metric_channels(name)])

    def scenario_of(self, run: int) -> Scenario:
        """The sampled scenario of one run.

        Parameters
        ----------
        run : int
            The run index: one of the batch's ``[0, n)``, finished or not, or any
            later one of the same sampler (a run is a pure function of the seed
            and its index, so ``ftsc.monte_carlo(sc, 0, seed=s, vary=v)`` samples
            runs without running any); no negative indices, as everywhere in a
            batch.

        Returns
        -------
        Scenario
            ``ftsc.simulate`` of it reproduces the run, bit for bit.

        Raises
        ------
        ConfigError
            When `run` is not a whole number in ``[0, 2^63)``, or its draw makes
            no valid scenario (the message says why).
        """
        run = count("run", run, 0, N_LIMIT, " (a run index)")
        _, sc_json, message = _core.monte_carlo_sample(self.scenario.to_json(), json.dumps(self.vary), self.seed, run)
        if sc_json is None:
            raise ConfigError(f"run {run}: {message}")
        return Scenario(json.loads(sc_json))

    # --- display ----------------------------------------------------------------------
    def _counts(self) -> dict[str, int]:
        """Runs per status, the statuses that occur, in :data:`ftsc.schema.STATUS` order."""
        counts = {s: int(np.sum(self.table[_STATUS] == s)) for s in schema.STATUS}
        return {s: k for s, k in counts.items() if k}

    def _outcome(self) -> str:
        """``"100/100 runs, 2.0% failed (diverged 2)"``, ``", partial"`` when stopped early."""
        text = f"{len(self)}/{self.n} runs"
        if len(self):
            bad = [f"{s} {k}" for s, k in self._counts().items() if s != schema.OK]
            text += f", {self.failure_rate:.1%} failed" + (f" ({', '.join(bad)})" if bad else "")
        return text + (", partial" if self.partial else "")

    def _dist(self, entry: dict[str, Any]) -> str:
        """A variation's distribution in its string form (``relative(0.2)``)."""
        try:
            return str(distributions.parse(entry["path"], entry["dist"]))
        except ConfigError:  # pragma: no cover - checked when the batch was made or loaded
            return str(entry["dist"])

    def _varied(self) -> str:
        return ", ".join(f"{v['path']} ~ {self._dist(v)}" for v in self.vary) or "nothing"

    def __repr__(self) -> str:
        """One line: the scenario, runs done of those asked, failure rate and why,
        partial or not, the seed and what was varied."""
        return (
            f"<MonteCarloResult {self.scenario.name!r}: {self._outcome()}; seed {self.seed}; varies {self._varied()}>"
        )

    def _repr_html_(self) -> str:
        """Jupyter's display: runs and failures, the seed, the varied fields, the
        kept trajectories, and the summary over the successful runs of the x/y/z
        :data:`ftsc.result.KEY_METRICS` (of every metric folded below); escaped."""
        from . import _html

        rows: list[tuple[str, object]] = [("runs", self._outcome()), ("seed", self.seed)]
        rows += [(f"varies {v['path']}", self._dist(v)) for v in self.vary] or [("varies", "nothing")]
        for status, k in self._counts().items():
            if status != schema.OK:
                first = int(np.argmax(self.table[_STATUS] == status))
                rows.append((f"{status} ({k})", f"e.g. run {self.table[_RUN][first]}: {self.table[_MESSAGE][first]}"))
        if self.trajectories is not None:
            kept = [k for k in self.trajectories if k != schema.SIGNALS[0][0]]
            rows.append(("trajectories", f"{len(np.atleast_1d(self.trajectories['t']))} samples of {', '.join(kept)}"))
        key = [f"{m}.{c}" for m in KEY_METRICS for c in schema.CHANNELS[:3]]
        parts = [_html.facts(rows)]
        sections = []
        if len(self):
            parts.append(self.summary([c for c in key if c in self.table])._repr_html_())
            sections.append(("summary of every metric", self.summary()._repr_html_()))
        sections.append(("scenario", _html.facts(self.scenario._summary())))
        status = "partial" if self.partial else ("ok" if len(self) and not np.any(~self.ok) else self._outcome())
        return _html.block("MonteCarloResult", self.scenario.name, status, status == "ok", parts, sections)

    # --- summaries --------------------------------------------------------------------
    def summary(
        self, columns: str | Sequence[str] | None = None, percentiles: float | Sequence[float] = (5, 50, 95)
    ) -> Table:
        """Statistics of each column over the runs whose status is ``"ok"``
        (:attr:`ok`: ``unsound`` runs are left out).

        Parameters
        ----------
        columns : str or sequence of str, optional
            The columns, each of numbers: metric columns or varied fields (one
            name alone is one column; default: every metric column).
        percentiles : float or sequence of float
            The percentiles to report, each in ``[0, 100]``, as ``p5``, ``p50``, …

        Returns
        -------
        Table
            One row per column (index ``"column"``) with ``count``, ``mean``,
            ``std`` (ddof = 1; 0 for one value), ``min``, the percentiles and
            ``max`` of its finite values; NaN where no ``ok`` run has a finite value.

        Raises
        ------
        ConfigError
            For a column that is not in the table (with the closest one), one of
            text (``status``, ``message``), a column given twice, or a percentile
            that is not a number in ``[0, 100]``.
        """
        if columns is None:
            cols = [c for c in METRIC_COLUMNS if c in self.table]
        elif isinstance(columns, str):
            cols = [columns]
        elif isinstance(columns, Iterable) and not isinstance(columns, bytes):
            cols = list(columns)
        else:
            raise ConfigError(f"columns = {quote(columns)}: must be a column name or a list of them, e.g. ['IAE.x']")
        for c in cols:
            self._numbers("columns", c)
        twice = next((c for i, c in enumerate(cols) if c in cols[:i]), None)
        if twice is not None:
            raise ConfigError(f"columns = {quote(columns)}: {quote(twice)} is given twice")
        ps = _percentiles(percentiles)
        stats = ["count", "mean", "std", "min", *(f"p{p:g}" for p in ps), "max"]
        out: dict[str, list[float]] = {s: [] for s in stats}
        for c in cols:
            x = np.asarray(self.table[c][self.ok], dtype=np.float64)
            x = x[np.isfinite(x)]
            row = dict.fromkeys(stats, float("nan"))
            row["count"] = float(x.size)
            if x.size:
                row.update(mean=float(x.mean()), std=float(x.std(ddof=1)) if x.size > 1 else 0.0, min=float(x.min()))
                row.update({f"p{p:g}": float(np.percentile(x, p)) for p in ps})
                row["max"] = float(x.max())
            for s in stats:
                out[s].append(row[s])
        return Table(out, index=cols, index_name="column")

    def worst(self, by: str = "IAE.x", k: int = 5) -> np.ndarray:
        """The worst runs whose status is ``"ok"`` by one column.

        Parameters
        ----------
        by : str
            A column of numbers (``"IAE.x"``, ``"settling_time.z"``, a varied field).
        k : int
            How many: an integer >= 0 (0: none; more than there are: all of them).

        Returns
        -------
        ndarray of int
            Their run indices, largest value first (NaN last).

        Raises
        ------
        ConfigError
            For a `by` that is not a column of numbers (with the closest one), or
            a `k` that is not an integer >= 0.
        """
        column = self._numbers("by", by)
        k = count("k", k, 0, None, " (how many runs)")
        ok = np.flatnonzero(self.ok)
        vals = np.asarray(column[ok], dtype=np.float64)
        order = np.argsort(-np.nan_to_num(vals, nan=-np.inf), kind="stable")[:k]
        return self.table[_RUN][ok[order]]

    def report(self, by: str = "IAE.x") -> str:
        """A few lines for a terminal.

        Parameters
        ----------
        by : str
            The column of numbers whose spread and worst runs are shown.

        Returns
        -------
        str
            The ``repr``, counts per status, for each status but ``ok`` how many
            runs have it and why (the first such run's message; runs that are
            ``unsound`` finished, with metrics, but their step does not resolve a
            fast mode, docs/semantics.md §25), the spread of `by` over the ``ok``
            runs — mean, std (ddof = 1, as :meth:`summary`), p5 and p95 of its
            finite values, the numbers :meth:`summary` gives — and the worst runs.

        Raises
        ------
        ConfigError
            For a `by` that is not a column of numbers (with the closest one).
        """
        self._numbers("by", by)
        lines = [repr(self)]
        counts = {s: int(np.sum(self.table[_STATUS] == s)) for s in schema.STATUS}
        lines.append("status: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
        for status, k in counts.items():
            if status != schema.OK and k:
                first = int(np.argmax(self.table[_STATUS] == status))
                lines.append(
                    f"{status}: {k} run{'s' if k > 1 else ''}, e.g. run {self.table[_RUN][first]}: "
                    f"{shorten(str(self.table[_MESSAGE][first]))}"
                )
        if np.any(self.ok):
            row = self.summary([by], percentiles=(5, 95))
            mean, std, p5, p95 = (float(row[s][0]) for s in ("mean", "std", "p5", "p95"))
            lines.append(f"{by}: mean {mean:.4g}, std {std:.4g}, p5 {p5:.4g}, p95 {p95:.4g}")
            if int(row["count"][0]):
                lines.append(f"worst runs by {by}: {', '.join(map(str, self.worst(by)))}")
            else:  # NaN in every run (overshoot.phi of a set-point at 0): no run is worst
                lines.append(f"worst runs by {by}: none ({by} is NaN in every run that finished)")
        return "\n".join(lines)

    # --- conversions --------------------------------------------------------------------
    def to_pandas(self) -> pandas.DataFrame:
        """The table as a DataFrame.

        Returns
        -------
        pandas.DataFrame
            One column per table column; ``attrs``: scenario name, seed, n, partial.

        Raises
        ------
        ImportError
            Without pandas, naming the extra to install (``ftsc[pandas]``).
        """
        try:
            import pandas as pd
        except ImportError as e:
            raise ImportError("MonteCarloResult.to_pandas() needs pandas: pip install 'ftsc[pandas]'") from e
        df = pd.DataFrame(dict(self.table))
        df.attrs.update(scenario=self.scenario.name, seed=self.seed, n=self.n, partial=self.partial)
        return df

    def to_xarray(self) -> xarray.Dataset:
        """The kept trajectories as an xarray Dataset, ``run × t × channel``.

        Returns
        -------
        xarray.Dataset
            One variable per kept signal, ``(run, t)`` or ``(run, t, dim)`` with
            the dimensions of :meth:`ftsc.SimResult.to_xarray` (``axis``,
            ``angle``, ``rotor``, ``channel``); coordinates ``run`` (the run
            indices), ``t`` (the batch's one time axis), each varied field path
            on ``run`` (its sampled values) and ``status`` on ``run``. ``attrs``:
            the scenario's name and JSON, the seed, n, partial, the variations
            as JSON. Runs that did not finish (``invalid``, ``diverged``,
            ``failed``) hold NaN in every row, ``t = 0`` included: a batch keeps
            no part of a recording that did not finish. For what such a run
            recorded, run it alone: ``ftsc.simulate(mc.scenario_of(i))`` raises a
            :class:`ftsc.DivergenceError` whose ``result`` holds every row up to
            the divergence. ``unsound`` runs finished and hold their rows. The
            values are copies of :attr:`trajectories`.

        Raises
        ------
        ConfigError
            When the batch kept no trajectories (run it with ``metrics_only=False``).
        ImportError
            Without xarray, naming the extra to install (``ftsc[xarray]``).
        """
        from .result import _variable, channel_coords
        from .result import _xarray as load_xarray

        if self.trajectories is None:
            raise ConfigError(
                "metrics_only: this batch kept no trajectories; run it with "
                "ftsc.monte_carlo(..., metrics_only=False) to get them"
            )
        xr = load_xarray("MonteCarloResult.to_xarray()")
        time = schema.SIGNALS[0][0]
        names = [k for k in self.trajectories if k != time]
        t = np.asarray(self.trajectories[time], dtype=np.float64)
        if t.ndim != 1:  # an empty batch: no time axis, as many samples as the signals
            rows = np.shape(self.trajectories[names[0]])[1] if names else 0
            t = np.full(rows, np.nan)
        variables = {k: _variable(k, ("run", time), self.trajectories[k]) for k in names}
        coords: dict[str, Any] = {"run": ("run", np.array(self.table[_RUN])), time: (time, t)}
        for path in self.paths:
            coords[path] = ("run", np.array(self.table[path]))
        coords[_STATUS] = ("run", np.array(self.table[_STATUS]))
        coords.update(channel_coords(names))
        ds = xr.Dataset(variables, coords=coords)
        ds.attrs.update(
            scenario=self.scenario.name,
            scenario_json=self.scenario.to_json(),
            seed=str(self.seed),  # up to 2^64: a string keeps it exact in any file format
            n=self.n,
            partial=int(self.partial),
            vary=json.dumps(self.vary),
        )
        return ds

    def plot(self, **kwargs: Any) -> Figure:
        """Robustness figure: histograms of metric columns, scatter against a varied field.

        Parameters
        ----------
        **kwargs
            Those of :func:`ftsc.plot.montecarlo`: ``metrics``, ``against``,
            ``bins``, ``title``, ``figsize``, ``fig``, ``ax``.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn on.
        """
        from .plot import montecarlo

        return montecarlo(self, **kwargs)

    def _meta(self) -> str:
        return json.dumps(
            {
                "scenario": self.scenario.to_dict(),
                "vary": self.vary,
                "seed": self.seed,
                "n": self.n,
                "partial": self.partial,
            }
        )

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Writes the table to ``.parquet`` (needs pyarrow), ``.csv`` or ``.npz``.

        The scenario, seed and distributions go along (Parquet/npz metadata, a CSV
        header comment), so :func:`load_montecarlo` restores everything.

        Parameters
        ----------
        path : str or path
            The file, by its suffix.

        Returns
        -------
        pathlib.Path
            The file written.

        Raises
        ------
        ConfigError
            For another suffix, ``.parquet`` without pyarrow, or a directory.
        OSError
            When the file cannot be written.
        """
        p = check_output(path, create=False)
        meta = self._meta()
        if p.suffix == ".parquet":
            pa, pq = _pyarrow()
            table = pa.table(dict(self.table))
            table = table.replace_schema_metadata({b"ftsc": meta.encode()})
            pq.write_table(table, p)
        elif p.suffix == ".csv":
            columns = list(self.table)
            with p.open("w", encoding="utf-8", newline="") as f:
                f.write(f"# ftsc {meta}\n")
                w = csv.writer(f)
                w.writerow(columns)
                for i in range(len(self)):
                    w.writerow([_csv_cell(self.table[c][i]) for c in columns])
        elif p.suffix == ".npz":
            # mypy matches a **dict against numpy's keyword allow_pickle: bool too; no column is allow_pickle
            np.savez_compressed(p, __meta__=np.array(meta), **self.table)  # type: ignore[arg-type]
        return p


def _percentiles(percentiles: Any) -> list[float]:
    """`percentiles` (one number, or a sequence of them) as a list, each checked
    to be a number in ``[0, 100]``."""
    ps = [percentiles] if isinstance(percentiles, numbers.Real) else percentiles
    if isinstance(ps, (str, bytes)) or not isinstance(ps, Iterable):
        raise ConfigError(
            f"percentiles = {quote(percentiles)}: must be a list of numbers in [0, 100], e.g. [5, 50, 95]"
        )
    ps = list(ps)
    for p in ps:
        # typeshed's numbers.Real has __le__/__lt__ but no __ge__, so `0 <= p` is refused; ints, floats and
        # numpy numbers compare with ints
        if isinstance(p, bool) or not isinstance(p, numbers.Real) or not 0 <= p <= 100:  # type: ignore[operator]
            raise ConfigError(
                f"percentiles = {quote(percentiles)}: {quote(p)} is not a percentile (each must be a number in [0, 100])"
            )
    return [float(p) for p in ps]


def check_output(path: str | os.PathLike[str], create: bool = True) -> Path:
    """Checks, before a batch runs, that :meth:`MonteCarloResult.save` can write
    `path`: a known suffix, its writer importable (pyarrow for ``.parquet``), not
    a directory, in a directory that exists (made if `create`) and takes a file.

    Parameters
    ----------
    path : str or path
        The table file to be.
    create : bool
        Make its directory if missing, and try writing a file there.

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    ConfigError
        Saying what is wrong and what to do.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ConfigError(f"path = {quote(path)}: must be a path to a {', '.join(FORMATS)} file")
    p = Path(path)
    where = named(p)
    if p.suffix not in FORMATS:
        raise ConfigError(f"{where}: use a file name ending in {', '.join(FORMATS)}")
    if p.suffix == ".parquet":
        try:
            _pyarrow()
        except ImportError:
            raise ConfigError(
                f"{where}: Parquet files need pyarrow (pip install pyarrow), or use .csv / .npz"
            ) from None
    if p.is_dir():
        raise ConfigError(f"{where}: is a directory; give a file name")
    folder = p.parent
    if create:
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise ConfigError(f"{where}: cannot make its directory: {e.strerror or e}") from None
    if not folder.is_dir():
        raise ConfigError(f"{where}: directory {named(folder)} does not exist")
    if create:
        import tempfile

        try:  # the one sure test: write a file there (permission bits do not bind root)
            with tempfile.NamedTemporaryFile(dir=folder, prefix=".ftsc-check-"):
                pass
        except OSError as e:
            raise ConfigError(f"{where}: cannot write in {named(folder)}: {e.strerror or e}") from None
    return p


def _csv_cell(v: Any) -> str:
    # floats at full precision, so a table read back is bit-identical
    return repr(float(v)) if isinstance(v, (float, np.floating)) else str(v)


def _pyarrow():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as e:
        raise ImportError("Parquet files need pyarrow: pip install pyarrow (or use .csv / .npz)") from e
    return pa, pq


def _read_csv(p: Path) -> tuple[Any, dict[str, np.ndarray]]:
    where = named(p)
    with p.open(encoding="utf-8", newline="") as f:
        first = f.readline()
        if not first.startswith("# ftsc "):
            raise FileFormatError(f"{where}: not a table written by MonteCarloResult.save (no '# ftsc' header)")
        meta = _json(where, first[len("# ftsc ") :], "the '# ftsc' header")
        reader = csv.reader(f)
        header = next(reader, None)
        if header is None:
            raise FileFormatError(f"{where}: no header row after the '# ftsc' line")
        cells = list(reader)
    if len(set(header)) != len(header):
        raise FileFormatError(f"{where}: a column name is repeated in the header")
    for i, row in enumerate(cells):
        if len(row) != len(header):
            raise FileFormatError(f"{where}: row {i + 1} has {len(row)} cells, the header {len(header)}")
    text = {c: [row[j] for row in cells] for j, c in enumerate(header)}
    table: dict[str, np.ndarray] = {}
    for c, values in text.items():
        if c in (_STATUS, _MESSAGE):
            table[c] = np.array(values, dtype=str)
            continue
        out = np.empty(len(values))
        for i, v in enumerate(values):
            try:
                # an empty cell is a missing number (files written with pandas)
                out[i] = float(v) if v else float("nan")
            except ValueError:
                raise FileFormatError(f"{where}: column {quote(c)}, row {i + 1}: {quote(v)} is not a number") from None
        table[c] = out
    return meta, table


def _json(where: str, text: str | bytes, what: str) -> Any:
    try:
        return json.loads(text)
    except (ValueError, RecursionError) as e:  # UnicodeDecodeError is a ValueError
        raise FileFormatError(f"{where}: {what} is not valid JSON ({one_line(e)})") from None


def _read_parquet(p: Path) -> tuple[Any, dict[str, np.ndarray]]:
    where = named(p)
    pa, pq = _pyarrow()
    try:
        t = pq.read_table(p)
    except (pa.ArrowException, OSError, ValueError) as e:
        raise FileFormatError(f"{where}: not a Parquet file ftsc can read ({one_line(e)})") from None
    metadata = t.schema.metadata or {}
    if b"ftsc" not in metadata:
        raise FileFormatError(f"{where}: not a table written by MonteCarloResult.save (no 'ftsc' metadata)")
    meta = _json(where, metadata[b"ftsc"], "its 'ftsc' metadata")
    if len(set(t.column_names)) != len(t.column_names):
        raise FileFormatError(f"{where}: a column name is repeated")
    table = {}
    for name in t.column_names:
        column = t.column(name)
        if pa.types.is_nested(column.type) or pa.types.is_dictionary(column.type):
            raise FileFormatError(f"{where}: column {quote(name)} is of type {column.type}, not numbers or text")
        table[name] = column.to_numpy(zero_copy_only=False)
    return meta, table


def _read_npz(p: Path) -> tuple[Any, dict[str, np.ndarray]]:
    where = named(p)
    z = read_npz(p, {"__meta__": ()}, other=(-1,))
    if "__meta__" not in z:
        raise FileFormatError(f"{where}: not a table written by MonteCarloResult.save (no '__meta__')")
    meta = z.pop("__meta__")
    if meta.dtype.kind != "U":
        raise FileFormatError(f"{where}: '__meta__' must be a string, not {meta.dtype}")
    return _json(where, str(meta), "its '__meta__'"), z


def _checked(p: Path, meta: Any, table: dict[str, np.ndarray]) -> MonteCarloResult:
    """The table and metadata read from `p` as a :class:`MonteCarloResult`, after
    checking that they are what :meth:`MonteCarloResult.save` writes."""
    where = named(p)

    def bad(what: str) -> FileFormatError:
        return FileFormatError(f"{where}: {what}")

    types = {"scenario": dict, "vary": list, "seed": int, "n": int, "partial": bool}
    if not isinstance(meta, dict) or any(type(meta.get(k)) is not v for k, v in types.items()):
        raise bad(f"its metadata must hold {', '.join(f'{k} ({v.__name__})' for k, v in types.items())}")
    if not 0 <= meta["seed"] < SEED_LIMIT or not 0 <= meta["n"] < N_LIMIT:
        raise bad(f"its metadata has seed = {quote(meta['seed'])}, n = {quote(meta['n'])}: out of range")
    try:
        scenario = Scenario(meta["scenario"])
    except ConfigError as e:
        raise bad(f"its scenario: {e}") from None
    entries = meta["vary"]
    if not all(isinstance(v, dict) and isinstance(v.get("path"), str) and "dist" in v for v in entries):
        raise bad('its metadata\'s vary must be a list of {"path": …, "dist": …}')
    paths = [v["path"] for v in entries]
    if len(set(paths)) != len(paths):
        raise bad("its metadata varies a field twice")
    try:
        vary = distributions.vary_spec(scenario, {v["path"]: v["dist"] for v in entries})
    except ConfigError as e:
        raise bad(f"its variations: {e}") from None
    want = [_RUN, *paths, _STATUS, _MESSAGE, *METRIC_COLUMNS]
    missing = [c for c in want if c not in table]
    extra = [c for c in table if c not in want]
    if missing or extra:
        what = []
        if missing:
            what.append(f"missing column(s) {shorten(', '.join(missing))}")
        if extra:
            what.append(f"unexpected column(s) {shorten(', '.join(named(c) for c in extra))}")
        raise bad("; ".join(what))
    rows = {c: np.shape(table[c]) for c in want}
    if any(len(shape) != 1 for shape in rows.values()) or len({shape[0] for shape in rows.values()}) != 1:
        odd = next(c for c in want if rows[c] != rows[_RUN])
        raise bad(f"columns of different shapes: {_RUN!r} {rows[_RUN]}, {quote(odd)} {rows[odd]}")
    out: dict[str, np.ndarray] = {}
    for c in want:
        a = np.asarray(table[c])
        if c in (_STATUS, _MESSAGE):
            if a.dtype.kind not in "UO" or not all(isinstance(x, str) for x in a.tolist()):
                raise bad(f"column {c!r} must be text")
            out[c] = a.astype(str)
        else:
            if a.dtype.kind not in "fiu":
                raise bad(f"column {quote(c)} must be numbers, not {a.dtype}")
            out[c] = a.astype(np.float64)
    run = out[_RUN]
    if not (np.all(np.isfinite(run)) and np.all(run == np.floor(run)) and np.all(run >= 0)):
        raise bad(f"column {_RUN!r} must hold run indices (whole numbers >= 0)")
    if len(run) and (np.any(np.diff(run) <= 0) or run[-1] >= meta["n"]):
        raise bad(f"column {_RUN!r} must be increasing run indices below n = {meta['n']}")
    if not meta["partial"] and len(run) != meta["n"]:
        raise bad(f"{len(run)} rows, but the batch was of n = {meta['n']} runs and is not marked partial")
    unknown = set(np.unique(out[_STATUS]).tolist()) - set(schema.STATUS)
    if unknown:
        raise bad(f"column {_STATUS!r} holds {quote(sorted(unknown))}, not one of {', '.join(schema.STATUS)}")
    out[_RUN] = run.astype(np.int64)
    return MonteCarloResult(out, scenario, vary, meta["seed"], meta["n"], meta["partial"])


def load_montecarlo(path: str | os.PathLike[str]) -> MonteCarloResult:
    """Reads a table written by :meth:`MonteCarloResult.save`.

    Parameters
    ----------
    path : str or path
        A ``.parquet``, ``.csv`` or ``.npz`` file.

    Returns
    -------
    MonteCarloResult
        With the scenario, distributions, seed and ``partial`` flag it was saved with.

    Raises
    ------
    FileFormatError
        (a :class:`ftsc.ConfigError`) naming the file and what is wrong: not
        readable, not the format its suffix says, metadata missing or not parsing,
        a column missing, unexpected, of another length or type, run indices out
        of order, unknown statuses. Pickled objects are never loaded.
    ImportError
        For a ``.parquet`` file without pyarrow.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ConfigError(f"path = {quote(path)}: must be a path to a {', '.join(FORMATS)} file")
    p = Path(path)
    where = named(p)
    if p.suffix not in FORMATS:
        raise FileFormatError(f"{where}: not a {', '.join(FORMATS)} file")
    if not p.is_file():
        raise FileFormatError(f"{where}: " + ("is a directory, not a file" if p.is_dir() else "no such file"))
    try:
        if p.suffix == ".parquet":
            meta, table = _read_parquet(p)
        elif p.suffix == ".csv":
            meta, table = _read_csv(p)
        else:
            meta, table = _read_npz(p)
    except (FileFormatError, ImportError):
        raise
    except Exception as e:
        # the readers' own failures on a damaged file (csv, pyarrow, text decoding)
        raise FileFormatError(f"{where}: cannot be read ({type(e).__name__}: {one_line(e)})") from None
    return _checked(p, meta, table)
