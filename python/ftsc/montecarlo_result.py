"""The outcome of a Monte Carlo batch: :class:`MonteCarloResult` (one row per
run: index, sampled values, status, message, every metric per channel), its
summaries, and its files (``.parquet``, ``.csv``, ``.npz``) with
:func:`load_montecarlo` to read them back."""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from . import _core, schema
from .errors import ConfigError
from .scenario import Scenario
from .table import Table

__all__ = ["METRIC_COLUMNS", "MonteCarloResult", "load_montecarlo"]

#: Flat metric columns of the table: ``IAE.x`` … ``chattering.tau_z``.
METRIC_COLUMNS: tuple[str, ...] = schema.metric_columns()
# columns that are not numbers (the rest are float64)
_RUN, _STATUS, _MESSAGE = "run", "status", "message"


class MonteCarloResult:
    """The outcome of :func:`ftsc.monte_carlo`: one row per finished run.

    ``table`` is a dict of numpy arrays: ``run`` (index), one column per varied
    path, ``status`` (one of :data:`ftsc.schema.STATUS`: ``"ok"``, ``"invalid"``,
    ``"diverged"``, ``"failed"``), ``message``, and every metric of
    docs/semantics.md §12 per channel (``IAE.x``, …, ``chattering.tau_z``).
    ``partial`` is True when the batch was stopped early; ``trajectories`` holds
    the kept signals when the batch was run with ``metrics_only=False``.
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
        """Per run, whether it finished (status ``"ok"``)."""
        return self.table[_STATUS] == schema.OK

    @property
    def failure_rate(self) -> float:
        """The fraction of runs that did not finish (NaN for an empty batch)."""
        return float(np.mean(~self.ok)) if len(self) else float("nan")

    def metric(self, name: str) -> np.ndarray:
        """``(runs, 6)`` array of one metric over its channels."""
        return np.column_stack([self.table[f"{name}.{c}"] for c in schema.metric_channels(name)])

    def scenario_of(self, run: int) -> Scenario:
        """The sampled scenario of run `run` (``ftsc.simulate`` of it reproduces the run)."""
        _, sc_json, message = _core.monte_carlo_sample(
            self.scenario.to_json(), json.dumps(self.vary), self.seed, int(run)
        )
        if sc_json is None:
            raise ConfigError(f"run {run}: {message}")
        return Scenario(json.loads(sc_json))

    def __repr__(self) -> str:
        state = ", partial" if self.partial else ""
        return (
            f"<MonteCarloResult {self.scenario.name!r}: {len(self)}/{self.n} runs, "
            f"{self.failure_rate:.1%} failed{state}>"
        )

    # --- summaries --------------------------------------------------------------------
    def summary(self, columns: Sequence[str] | None = None, percentiles: Sequence[float] = (5, 50, 95)) -> Table:
        """Statistics of each metric column over the successful runs.

        Parameters
        ----------
        columns : sequence of str, optional
            The columns (default: every metric column).
        percentiles : sequence of float
            The percentiles to report, as ``p5``, ``p50``, …

        Returns
        -------
        Table
            One row per column (index ``"column"``) with ``count``, ``mean``,
            ``std`` (ddof = 1; 0 for one value), ``min``, the percentiles and
            ``max``; NaN where no successful run has a finite value.
        """
        cols = list(columns) if columns is not None else [c for c in METRIC_COLUMNS if c in self.table]
        stats = ["count", "mean", "std", "min", *(f"p{p:g}" for p in percentiles), "max"]
        out: dict[str, list[float]] = {s: [] for s in stats}
        for c in cols:
            x = self.table[c][self.ok]
            x = x[np.isfinite(x)]
            row = dict.fromkeys(stats, float("nan"))
            row["count"] = float(x.size)
            if x.size:
                row.update(mean=float(x.mean()), std=float(x.std(ddof=1)) if x.size > 1 else 0.0, min=float(x.min()))
                row.update({f"p{p:g}": float(np.percentile(x, p)) for p in percentiles})
                row["max"] = float(x.max())
            for s in stats:
                out[s].append(row[s])
        return Table(out, index=cols, index_name="column")

    def worst(self, by: str = "IAE.x", k: int = 5) -> np.ndarray:
        """Run indices of the `k` worst successful runs by column `by` (largest first)."""
        ok = np.flatnonzero(self.ok)
        vals = self.table[by][ok]
        order = np.argsort(-np.nan_to_num(vals, nan=-np.inf), kind="stable")[:k]
        return self.table[_RUN][ok[order]]

    def report(self, by: str = "IAE.x") -> str:
        """A few lines for a terminal: counts, failure rate, a metric's spread, worst runs."""
        lines = [repr(self)]
        counts = {s: int(np.sum(self.table[_STATUS] == s)) for s in schema.STATUS}
        lines.append("status: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
        if np.any(self.ok):
            x = self.table[by][self.ok]
            lines.append(
                f"{by}: mean {np.nanmean(x):.4g}, std {np.nanstd(x):.4g}, p5 {np.nanpercentile(x, 5):.4g}, "
                f"p95 {np.nanpercentile(x, 95):.4g}"
            )
            lines.append(f"worst runs by {by}: {', '.join(map(str, self.worst(by)))}")
        for i in np.flatnonzero(~self.ok)[:3]:
            lines.append(f"run {self.table[_RUN][i]} {self.table[_STATUS][i]}: {self.table[_MESSAGE][i]}")
        return "\n".join(lines)

    # --- conversions --------------------------------------------------------------------
    def to_pandas(self):
        """The table as a DataFrame (``attrs``: scenario name, seed, n, partial). Needs pandas."""
        try:
            import pandas as pd
        except ImportError as e:
            raise ImportError("MonteCarloResult.to_pandas() needs pandas: pip install 'ftsc[pandas]'") from e
        df = pd.DataFrame(dict(self.table))
        df.attrs.update(scenario=self.scenario.name, seed=self.seed, n=self.n, partial=self.partial)
        return df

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
        """
        p = Path(path)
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
            np.savez_compressed(p, __meta__=np.array(meta), **self.table)
        else:
            raise ValueError(f"{p}: use a .parquet, .csv or .npz file name")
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


def _read_csv(p: Path) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    with p.open(encoding="utf-8", newline="") as f:
        first = f.readline()
        if not first.startswith("# ftsc "):
            raise ValueError(f"{p}: not a table written by MonteCarloResult.save (no '# ftsc' header)")
        meta = json.loads(first[len("# ftsc ") :])
        reader = csv.reader(f)
        header = next(reader)
        cells = list(reader)
    text = {c: [row[j] for row in cells] for j, c in enumerate(header)}
    table: dict[str, np.ndarray] = {}
    for c, values in text.items():
        if c in (_STATUS, _MESSAGE):
            table[c] = np.array(values, dtype=str)
        else:
            # an empty cell is a missing number (files written with pandas)
            table[c] = np.array([float(v) if v else float("nan") for v in values], dtype=np.float64)
    return meta, table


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
    """
    p = Path(path)
    if p.suffix == ".parquet":
        _, pq = _pyarrow()
        t = pq.read_table(p)
        meta = json.loads(t.schema.metadata[b"ftsc"])
        table = {name: t.column(name).to_numpy(zero_copy_only=False) for name in t.column_names}
    elif p.suffix == ".csv":
        meta, table = _read_csv(p)
    elif p.suffix == ".npz":
        with np.load(p, allow_pickle=False) as z:
            meta = json.loads(str(z["__meta__"]))
            table = {k: z[k] for k in z.files if k != "__meta__"}
    else:
        raise ValueError(f"{p}: not a .parquet, .csv or .npz file")
    table[_STATUS] = np.asarray(table[_STATUS]).astype(str)
    table[_MESSAGE] = np.asarray(table[_MESSAGE]).astype(str)
    table[_RUN] = np.asarray(table[_RUN]).astype(np.int64)
    for c in table:
        if c not in (_STATUS, _MESSAGE, _RUN):
            table[c] = np.asarray(table[c], dtype=np.float64)
    return MonteCarloResult(table, Scenario(meta["scenario"]), meta["vary"], meta["seed"], meta["n"], meta["partial"])
