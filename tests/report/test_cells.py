"""The JSON and CSV writers' cells (captive.report._cells) against json.dumps and csv.writer.

The writers state a report's values column by column (all float reprs of a report in one go,
each distinct value once); these tests give them the awkward values a report can hold and
compare with the standard library writing the same plain values one at a time.
"""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np
import pandas as pd
import pytest

from captive._plain import column_values, to_plain
from captive._table import Table, TableMap
from captive.report import Report
from captive.report._cells import float_texts
from captive.report.writers import render_csv, render_files, render_json


def test_float_texts_are_the_reprs_of_each_value():
    rng = np.random.default_rng(3)
    values = np.concatenate([
        rng.normal(size=50) * 10.0 ** rng.integers(-20, 20, size=50),
        rng.choice([0.5, -1.25, 20.0, 1e16, 1e-5, 123456789.0], size=40),   # repeated values
        [0.0, -0.0, -0.0, 0.0, np.nan, np.inf, -np.inf, np.nan, 5e-324, -1.7976931348623157e308],
    ])
    rng.shuffle(values)
    expected = [repr(v) if math.isfinite(v) else None for v in values.tolist()]
    assert float_texts(values) == expected
    assert float_texts(np.array([])) == []
    assert float_texts(np.array([-0.0])) == ["-0.0"]      # the sign kept where 0.0 is absent


def _tables() -> dict[str, Table]:
    return {
        "odd": Table({
            "name": ["a", "=SUM(A1)", "-x", "a,b", 'q"uote'],
            "value": [1, None, np.float64(2.5), -0.0, math.inf],          # kind f from a list
            "array": np.array([0.0, -0.0, np.nan, 1e300, -2.5e-7]),
            "count": [1, np.int64(-2), 3, 4, 10 ** 20],                    # kind i
            "flag": [True, False, np.bool_(True), False, True],
            "mixed": [None, ["=x", 1.5, None], "text", 2.0, math.nan],
            "line": ["one\ntwo", "tab\tstart", "\tlead", "plain", "@home"],
        }),
        "sets": Table({"set": ["s1", "=s2", "s1"], "name": ["Yb", "Nr", "-Yr"],
                       "value": np.array([0.25, 0.25, 0.25])}),
        "numbered": Table({"setting": np.array([-1, 0, 1]), "U": np.array([1.0, 1.0, 1.5])}),
        "empty": Table({"name": [], "value": np.array([], dtype=float)}),
        "no_columns": Table({}),
    }


def _report(tables) -> Report:
    return Report(kind="campaign", title="t, =1", meta={"campaign": "=c", "n": 3,
                                                         "range": [-1.0, math.nan]},
                  tables=tables, notes=("a note, with a comma", "-minus"))


def _by_hand_json(report: Report, frames: dict[str, pd.DataFrame]) -> bytes:
    tables, undefined = {}, {}
    for name, frame in frames.items():
        cols = [column_values(frame[c]) for c in frame.columns]
        names = [str(c) for c in frame.columns]
        tables[name] = [dict(zip(names, row, strict=True)) for row in zip(*cols, strict=True)]
        for c in frame.columns:
            if frame[c].dtype.kind == "f" and None in column_values(frame[c]):
                undefined[f"tables.{name}.{c}"] = (
                    "null where the row has no such number (a formula set without that "
                    "coefficient, a statistic undefined for the fit)")
    payload = {"schema": "captive.campaign-report", "schema_version": None,
               "kind": "campaign", "title": report.title, "meta": to_plain(report.meta),
               "tables": tables, "notes": list(report.notes), "undefined": undefined}
    return (json.dumps(payload, allow_nan=False) + "\n").encode()


def _text(value) -> str:
    """A value as the CSV report writes it (before csv.writer quotes it)."""
    def neutral(text):
        return "'" + text if text.startswith(("=", "+", "-", "@", "\t", "\r")) else text

    if value is None:
        return ""
    if isinstance(value, str):
        return neutral(value)
    if isinstance(value, list):
        return neutral(";".join(_text(v).removeprefix("'") for v in value))
    return repr(value) if isinstance(value, float) else str(value)


def _by_hand_csv(report: Report, frames: dict[str, pd.DataFrame]) -> bytes:
    buf = io.StringIO()
    out = csv.writer(buf, lineterminator="\n")
    out.writerow(["section", "item", "field", "value"])
    out.writerows([["meta", "campaign", "value", "'=c"], ["meta", "n", "value", "3"],
                   ["meta", "range", "value", "'-1.0;"]])
    for name, frame in frames.items():
        fields = [str(c) for c in frame.columns]
        if not fields:
            continue
        cols = [column_values(frame[c]) for c in frame.columns]
        at = fields.index("name") if "name" in fields else 0
        for row in zip(*cols, strict=True):
            if "set" in fields and "name" in fields:
                item = _text(f"{row[fields.index('set')]}/{row[at]}")
            else:
                item = _text(row[at]) if isinstance(row[at], str) else str(row[at])
            out.writerows([name, item, _text(f), _text(v)] for f, v in zip(fields, row,
                                                                            strict=True))
    out.writerows([["notes", "1", "text", "a note, with a comma"], ["notes", "2", "text",
                                                                     "'-minus"]])
    return buf.getvalue().encode()


@pytest.mark.parametrize("as_frames", [False, True], ids=["plain tables", "DataFrames"])
def test_awkward_tables_written_as_json_dumps_and_csv_writer_write_them(as_frames):
    tables = _tables()
    frames = {name: t.frame() for name, t in tables.items()}
    report = _report(frames if as_frames else TableMap(tables))
    assert render_json(report) == _by_hand_json(report, frames)
    assert render_csv(report) == _by_hand_csv(report, frames)
    both = {p.suffix: data for p, data in render_files(report, "d", "x", ("json", "csv"))
            .items()}
    assert both == {".json": render_json(report), ".csv": render_csv(report)}
    json.loads(both[".json"])                       # strict JSON: no NaN or Infinity tokens


def _pandas_wide_csv(table: pd.DataFrame) -> bytes:
    """render_table_csv as pandas writes it: the text neutralised, then DataFrame.to_csv."""
    def neutral(text):
        return "'" + text if text.startswith(("=", "+", "-", "@", "\t", "\r")) else text

    out = table.copy()
    out.columns = [neutral(str(c)) for c in table.columns]
    for j, column in enumerate(out.columns):
        values = out.iloc[:, j]
        if pd.api.types.is_float_dtype(values):
            out.iloc[:, j] = values.where(np.isfinite(values.to_numpy(dtype=float)))
        elif not pd.api.types.is_numeric_dtype(values) or pd.api.types.is_bool_dtype(values):
            out[column] = [neutral(v) if isinstance(v, str) else v for v in values]
    return out.to_csv(index=False, lineterminator="\n").encode()


@pytest.mark.parametrize(("columns", "by_column"), [
    ({"x": [0.1 + 0.2, -0.0, 0.0, np.nan, np.inf, -np.inf, 1e16, 1e-5, 5e-324, 123456789.0],
     "n": np.arange(-5, 5), "ok": [True, False] * 5,
     "text": ["a", "=1", "b,c", 'say "x"', "two\nlines", None, "-", "@", "\tt", ""]}, True),
    ({"objects": pd.Series([True, None, False, True, None], dtype=object),
     "mixed": pd.Series(["a", 1.5, np.nan, True, "b"], dtype=object),
     "codes": pd.Series(["a", 7, "-b", -8, "c"], dtype=object),
     "floats": pd.Series([1.5, np.inf, np.nan, 2.0, -0.0], dtype=object),
     "=name": ["Yb", "Nr", "+x", "Yr", "Nb"]}, True),
    ({"ints_and_none": pd.Series([1, None, 3], dtype=object), "v": [1.0, 2.0, 3.0]}, False),
    ({"f32": np.array([0.1, 0.2], dtype=np.float32), "v": [1.0, 2.0]}, False),
    ({"only": [1.0, np.nan]}, False),
    ({"a": pd.Series([], dtype=float), "b": pd.Series([], dtype=object)}, True),
], ids=["numbers and text", "objects", "ints with none", "float32", "one column", "no rows"])
def test_the_wide_csv_is_what_pandas_writes(columns, by_column):
    from captive.report._cells import wide_csv
    from captive.report.writers import render_table_csv

    table = pd.DataFrame(columns)
    assert render_table_csv(table) == _pandas_wide_csv(table)
    assert (wide_csv(table) is not None) is by_column      # written column by column, or by pandas


@pytest.mark.parametrize("value", [
    [1.5, -0.0, 2.0], [1e308, 1e308], [1.0, math.nan], [math.inf], (1, "a", None, True),
    [1, 2.5], [np.float64(1.5), 2.0], {"a": [1.0, math.nan], 2: ("x", [math.inf, 3])},
    [[1.0, math.nan], "y"], [], (),
], ids=repr)
def test_to_plain_is_each_value_made_plain(value):
    def by_hand(v):
        if isinstance(v, dict):
            return {str(k): by_hand(x) for k, x in v.items()}
        if isinstance(v, list | tuple):
            return [by_hand(x) for x in v]
        if isinstance(v, float) and not math.isfinite(v):
            return None
        return v.item() if isinstance(v, np.generic) else v

    out = to_plain(value)
    assert out == by_hand(value)
    assert json.dumps(out, allow_nan=False) == json.dumps(by_hand(value), allow_nan=False)
    assert [type(x) for x in out] == [type(x) for x in by_hand(value)]


def test_text_columns_escaped_as_value_by_value():
    from captive.report._cells import csv_field, csv_texts, neutralise

    rng = np.random.default_rng(11)
    alphabet = list('ab ,"\n\r\t=+-@\x00x')
    for _ in range(3000):
        column = ["".join(rng.choice(alphabet, size=rng.integers(0, 4)))
                  for _ in range(rng.integers(0, 4))]
        assert csv_texts(column) == [csv_field(neutralise(v)) for v in column], column
