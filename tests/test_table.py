"""ftsc.Table: access by column, row and cell, rows and dicts, text/HTML/CSV, and
pandas only behind to_pandas()."""

from __future__ import annotations

import csv
import io
import sys

import numpy as np
import pytest

from ftsc import Table


@pytest.fixture
def tab() -> Table:
    return Table(
        {"value": [1.5, float("nan"), 3], "status": ["ok", "bad <x>", "ok"]},
        index=[("IAE", "x"), ("IAE", "y"), ("ISE", "x")],
        index_name=("metric", "channel"),
        attrs={"seed": 1},
    )


def test_access(tab):
    assert tab.columns == ("value", "status") and list(tab) == ["value", "status"] and "value" in tab
    assert tab.index == (("IAE", "x"), ("IAE", "y"), ("ISE", "x")) and len(tab) == 3
    assert tab["value"].dtype == np.float64 and tab["value"][2] == 3.0
    assert not tab["value"].flags.writeable
    assert tab[("ISE", "x"), "status"] == "ok"
    v = tab[("IAE", "x"), "value"]
    assert v == 1.5 and type(v) is float
    assert tab.row(("IAE", "y"))["status"] == "bad <x>"
    with pytest.raises(KeyError, match="no column 'val'"):
        tab["val"]
    with pytest.raises(KeyError, match="no row"):
        tab[("ISE", "z"), "value"]


def test_rows_and_dict(tab):
    rows = tab.rows()
    assert rows[0] == {"metric": "IAE", "channel": "x", "value": 1.5, "status": "ok"}
    assert list(rows[2]) == ["metric", "channel", "value", "status"]
    assert tab.to_dict()[("ISE", "x")] == {"value": 3.0, "status": "ok"}
    one = Table({"a": [1.0, 2.0]}, index=["x", "y"], index_name="channel")
    assert one.rows() == [{"channel": "x", "a": 1.0}, {"channel": "y", "a": 2.0}]


def test_text_html_and_csv(tab):
    text = repr(tab)
    lines = text.splitlines()
    assert lines[0].split() == ["metric", "channel", "value", "status"]
    assert lines[2].split() == ["IAE", "y", "NaN", "bad", "<x>"]
    assert lines[-1] == "[3 rows × 2 columns]"
    html = tab._repr_html_()
    assert "<th>metric</th>" in html and "bad &lt;x&gt;" in html and "<x>" not in html
    back = list(csv.reader(io.StringIO(tab.to_csv())))
    assert back[0] == ["metric", "channel", "value", "status"]
    assert back[1] == ["IAE", "x", "1.5", "ok"] and back[2][2] == "nan"
    # a long table elides its middle rows on screen, not in CSV
    long = Table({"a": np.arange(200.0)}, index=[f"r{i}" for i in range(200)], index_name="row")
    assert "…" in repr(long) and len(repr(long).splitlines()) < 70
    assert len(long.to_csv().splitlines()) == 201


def test_bad_shapes():
    with pytest.raises(ValueError, match="repeated"):
        Table({"a": [1, 2]}, index=["x", "x"], index_name="i")
    with pytest.raises(ValueError, match="has shape"):
        Table({"a": [1, 2, 3]}, index=["x", "y"], index_name="i")


def test_to_pandas(tab):
    pd = pytest.importorskip("pandas")
    df = tab.to_pandas()
    assert isinstance(df.index, pd.MultiIndex) and list(df.index.names) == ["metric", "channel"]
    assert df.loc[("ISE", "x"), "value"] == 3.0 and df.attrs == {"seed": 1}


def test_without_pandas_only_to_pandas_needs_it(tab, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas now raises ImportError
    assert tab.rows() and repr(tab) and tab.to_csv()
    with pytest.raises(ImportError, match=r"pip install 'ftsc\[pandas\]'"):
        tab.to_pandas()
