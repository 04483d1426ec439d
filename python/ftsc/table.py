"""``Table``: the one tabular return type of the front, whatever is installed.

:func:`ftsc.compare`, :meth:`ftsc.MonteCarloResult.summary` and
:func:`ftsc.theory.settling_time_bound` return a :class:`Table`: named columns of
numpy arrays of equal length and an index of row keys. It prints as text, shows as
HTML in a notebook, writes CSV, and becomes a pandas DataFrame through
:meth:`Table.to_pandas` — the only place pandas is needed.
"""

from __future__ import annotations

import csv
import html
import io
import math
import os
from collections.abc import Hashable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

if TYPE_CHECKING:  # for the annotations only: optional packages, imported when used
    import pandas

__all__ = ["Table"]

#: Rows shown by ``repr`` and ``_repr_html_`` before the middle is elided.
_SHOWN_ROWS = 60


def _scalar(v: Any) -> Any:
    # numpy scalars out: rows() and to_dict() hold plain Python values
    return v.item() if isinstance(v, np.generic) else v


def _cell(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        x = float(v)
        if math.isnan(x):
            return "NaN"
        return f"{x:.6g}"
    return str(v)


class Table:
    """Named columns of equal length with an index of row keys.

    Parameters
    ----------
    columns : mapping of str to array-like
        Column name → values, one per row. Numbers become ``float64`` arrays,
        anything else a numpy array of that kind (e.g. strings).
    index : sequence of hashable
        One key per row: a string (``"x"``) or a tuple (``("IAE", "x")``) when
        the index has several levels.
    index_name : str or tuple of str
        Name of the index, or of each level (``("metric", "channel")``).
    attrs : mapping, optional
        Metadata carried along (copied to ``DataFrame.attrs`` by :meth:`to_pandas`).

    Examples
    --------
    >>> t = Table({"a": [1.0, 2.0]}, index=["x", "y"], index_name="channel")
    >>> t["a"]
    array([1., 2.])
    >>> t["y", "a"]
    2.0
    """

    __slots__ = ("_columns", "_index", "_index_name", "_position", "attrs")

    def __init__(
        self,
        columns: Mapping[str, Any],
        index: Sequence[Hashable],
        index_name: str | tuple[str, ...],
        attrs: Mapping[str, Any] | None = None,
    ):
        self._index = tuple(index)
        self._index_name = index_name
        self._position = {key: i for i, key in enumerate(self._index)}
        if len(self._position) != len(self._index):
            raise ValueError("the index has repeated keys")
        self._columns: dict[str, np.ndarray] = {}
        for name, values in columns.items():
            arr = np.asarray(values)
            if arr.dtype.kind in "biuf":
                arr = arr.astype(np.float64)
            if arr.shape != (len(self._index),):
                raise ValueError(f"column {name!r} has shape {arr.shape}; the index has {len(self._index)} rows")
            arr.setflags(write=False)
            key = str(name)
            # rows() and to_csv() put the index and the columns side by side
            if key in self._columns or key in ((index_name,) if isinstance(index_name, str) else index_name):
                raise ValueError(f"column {key!r} is named twice, or as an index level")
            self._columns[key] = arr
        self.attrs = dict(attrs or {})

    # --- access -------------------------------------------------------------------
    @property
    def columns(self) -> tuple[str, ...]:
        """The column names, in order."""
        return tuple(self._columns)

    @property
    def index(self) -> tuple[Hashable, ...]:
        """The row keys, in order."""
        return self._index

    @property
    def index_name(self) -> str | tuple[str, ...]:
        """The name of the index (a tuple of names for a several-level index)."""
        return self._index_name

    def __len__(self) -> int:
        return len(self._index)

    def __iter__(self) -> Iterator[str]:
        # like a mapping (and a DataFrame): iterating gives the column names
        return iter(self._columns)

    def __contains__(self, column: object) -> bool:
        return column in self._columns

    def __getitem__(self, key: str | tuple[Hashable, str]) -> Any:
        """``table[column]`` is that column (a read-only array);
        ``table[row, column]`` is one value."""
        if isinstance(key, str):
            try:
                return self._columns[key]
            except KeyError:
                raise KeyError(f"no column {key!r}; columns: {', '.join(self._columns)}") from None
        if isinstance(key, tuple) and len(key) == 2 and isinstance(key[1], str):
            row, column = key
            return _scalar(self[column][self._row(row)])
        raise KeyError(f"{key!r}: use table[column] or table[row, column]")

    def _row(self, key: Hashable) -> int:
        try:
            return self._position[key]
        except KeyError:
            raise KeyError(f"no row {key!r} in the index") from None

    def row(self, key: Hashable) -> dict[str, Any]:
        """One row as ``{column: value}``.

        Parameters
        ----------
        key : hashable
            The row's key in the index (a tuple for several levels).

        Returns
        -------
        dict
            Column name → value (numbers as Python floats).

        Raises
        ------
        KeyError
            When no row has that key.
        """
        i = self._row(key)
        return {c: _scalar(v[i]) for c, v in self._columns.items()}

    def _index_fields(self, key: Hashable) -> dict[str, Any]:
        if isinstance(self._index_name, tuple):
            # several levels: each key is a tuple, one value per level
            return dict(zip(self._index_name, cast("tuple[Hashable, ...]", key)))
        return {self._index_name: key}

    def rows(self) -> list[dict[str, Any]]:
        """Every row as a dict, the index first under its name(s).

        Returns
        -------
        list of dict
            ``[{"channel": "x", "s0": …, …}, …]``.

        Examples
        --------
        >>> Table({"a": [1.0, 2.0]}, index=["x", "y"], index_name="channel").rows()
        [{'channel': 'x', 'a': 1.0}, {'channel': 'y', 'a': 2.0}]
        """
        return [{**self._index_fields(key), **self.row(key)} for key in self._index]

    def to_dict(self) -> dict[Hashable, dict[str, Any]]:
        """The rows by key.

        Returns
        -------
        dict
            ``{row key: {column: value}}``.
        """
        return {key: self.row(key) for key in self._index}

    # --- conversions ---------------------------------------------------------------
    def to_pandas(self) -> pandas.DataFrame:
        """A pandas DataFrame with the same index (a MultiIndex for several levels),
        columns and ``attrs``. Needs pandas."""
        try:
            import pandas as pd
        except ImportError as e:
            raise ImportError("Table.to_pandas() needs pandas: pip install 'ftsc[pandas]'") from e
        index: pd.Index
        if isinstance(self._index_name, tuple):
            keys = cast("list[tuple[Hashable, ...]]", list(self._index))  # several levels: tuple keys
            index = pd.MultiIndex.from_tuples(keys, names=list(self._index_name))
        else:
            index = pd.Index(list(self._index), name=self._index_name)
        df = pd.DataFrame(dict(self._columns), index=index)
        df.attrs.update(self.attrs)
        return df

    def to_csv(self, path: str | os.PathLike[str] | None = None) -> str:
        """The table as CSV text, index column(s) first, floats at full precision
        (``repr``).

        Parameters
        ----------
        path : str or path-like, optional
            Also write the text to this file.

        Returns
        -------
        str
            The CSV text.
        """
        names = list(self._index_name) if isinstance(self._index_name, tuple) else [self._index_name]
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(names + list(self._columns))
        for row in self.rows():
            w.writerow([repr(v) if isinstance(v, float) else v for v in row.values()])
        text = buf.getvalue()
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text

    # --- display -----------------------------------------------------------------------
    def _display_rows(self) -> tuple[list[str], list[list[str]]]:
        names = list(self._index_name) if isinstance(self._index_name, tuple) else [self._index_name]
        header = names + list(self._columns)
        keys = list(self._index)
        if len(keys) > _SHOWN_ROWS:
            half = _SHOWN_ROWS // 2
            keys = [*keys[:half], None, *keys[-half:]]
        body = []
        for key in keys:
            if key is None:
                body.append(["…"] * len(header))
                continue
            fields = self._index_fields(key)
            body.append([str(v) for v in fields.values()] + [_cell(v) for v in self.row(key).values()])
        return header, body

    def __repr__(self) -> str:
        header, body = self._display_rows()
        width = [max(len(r[j]) for r in [header, *body]) for j in range(len(header))]
        n_index = len(self._index_name) if isinstance(self._index_name, tuple) else 1
        lines = []
        for r in [header, *body]:
            cells = [c.ljust(w) if j < n_index else c.rjust(w) for j, (c, w) in enumerate(zip(r, width))]
            lines.append("  ".join(cells).rstrip())
        lines.append(f"[{len(self)} rows × {len(self._columns)} columns]")
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        header, body = self._display_rows()
        n_index = len(self._index_name) if isinstance(self._index_name, tuple) else 1
        head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
        rows = []
        for r in body:
            cells = "".join(
                f"<th>{html.escape(c)}</th>" if j < n_index else f'<td style="text-align: right">{html.escape(c)}</td>'
                for j, c in enumerate(r)
            )
            rows.append(f"<tr>{cells}</tr>")
        return (
            f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"
            f"<p>{len(self)} rows × {len(self._columns)} columns</p>"
        )
