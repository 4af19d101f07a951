"""A report table's cells as the JSON and CSV writers state them, made once for both.

A campaign report holds some 3,000 values and a batch report many more; the JSON writer states
each as :func:`json.dumps` would, the CSV writer as :func:`csv.writer` would after neutralising
formulas (:func:`neutralise`). Most of the cost is the numbers: a float's shortest ``repr`` is
the same text in both formats, so it is made once for both, for all the report's float columns
in one ``repr`` of a list (one call, not one a value), and once for each distinct value (the
runs' speeds, drift angles and yaw-rate levels repeat). A text column is stated as it is where
none of its values needs quoting or neutralising (one test of the whole column).

Every value is stated as the plain values of :mod:`captive._table` (and
:func:`captive._plain.column_values` for a DataFrame) give it: a float column's NaN and
infinities are null (JSON) or empty (CSV); ``tests/test_speed.py`` compares these reports with
those written value by value from the DataFrames.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from .._plain import column_values, to_plain
from .._table import Table, plain_values

__all__ = ["FORMULA_TRIGGERS", "TableCells", "csv_field", "csv_texts", "csv_value", "float_texts",
           "json_string", "neutralise", "report_cells"]

# A spreadsheet evaluates a cell whose text starts with one of these (OWASP, "CSV Injection"):
# such text is written with a leading apostrophe, so that it stays text.
FORMULA_TRIGGERS = ("=", "+", "-", "@", "\t", "\r")


def neutralise(text: str) -> str:
    """Text a spreadsheet will not evaluate: a leading ``'`` before ``= + - @``, tab or CR.

    References
    ----------
    .. [1] OWASP, "CSV Injection", https://owasp.org/www-community/attacks/CSV_Injection
    """
    return "'" + text if text.startswith(FORMULA_TRIGGERS) else text


def _csv_specials() -> str:
    """The characters that make :mod:`csv` quote a field in this dialect (found by asking it:
    ``,``, ``"`` and the line end, as this Python's csv module does it)."""
    import csv
    import io

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    found = []
    for ch in ',"\n\r\t\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029\'\\ ':
        buf.seek(0)
        buf.truncate()
        writer.writerow(["a" + ch + "b", "x"])
        if buf.getvalue() != f"a{ch}b,x\n":
            found.append(ch)
    return "".join(found)


_CSV_SPECIALS = _csv_specials()
_CSV_QUOTE = re.compile("[" + re.escape(_CSV_SPECIALS) + "]")
# A formula trigger where a value starts, in values joined by NUL.
_TRIGGERS_AFTER_NUL = tuple("\x00" + t for t in FORMULA_TRIGGERS)


def csv_field(text: str) -> str:
    """A field as :func:`csv.writer` writes it here (quoted, quotes doubled, when needed)."""
    if _CSV_SPECIALS == ',"\n':                   # (the usual set: three quick tests)
        if "," not in text and '"' not in text and "\n" not in text:
            return text
    elif _CSV_QUOTE.search(text) is None:
        return text
    return '"' + text.replace('"', '""') + '"'


json_string: Callable[[str], str] = json.encoder.encode_basestring_ascii  # type: ignore[attr-defined]

def float_texts(values: np.ndarray) -> list[str | None]:
    """``repr`` of each float (None for NaN and infinities: null in JSON, empty in CSV), each
    distinct value's made once.

    The reprs are those of ``repr(list)`` (a list's repr is its items' reprs joined by
    ``", "``; no number's repr holds a comma). Values are told apart by their bits, so that
    ``-0.0`` keeps its sign (``-0.0 == 0.0``).
    """
    if values.size == 0:
        return []
    bits, where = np.unique(values.view(np.int64), return_inverse=True)
    distinct = bits.view(np.float64)
    texts = np.array(repr(distinct.tolist())[1:-1].split(", "), dtype=object)
    texts[~np.isfinite(distinct)] = None
    return texts[where.reshape(-1)].tolist()


def int_texts(values: list[int]) -> list[str]:
    """``repr`` of each Python int (as ``repr(list)`` writes them)."""
    return repr(values)[1:-1].split(", ") if values else []


class _Numbers:
    """The float (or integer) columns of a report, gathered to be made text in one go; each
    column's texts are then a slice of the whole."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self.listed: list[Any] = []              # the values of the columns held as lists
        self.arrays: list[np.ndarray] = []       # the columns held as numpy arrays
        self.n_arrays = 0
        self.columns: list[tuple[list[Any], int, bool, int, int]] = []

    def add(self, forms: list[Any], j: int, values: Any) -> None:
        """Column ``j`` of a table (its texts go to ``forms[j]``)."""
        if self.kind == "f" and isinstance(values, np.ndarray) and values.dtype.kind in "fiub":
            self.arrays.append(values)
            self.n_arrays += len(values)
            self.columns.append((forms, j, True, self.n_arrays - len(values), self.n_arrays))
        else:
            self.listed += values.tolist() if isinstance(values, np.ndarray) else values
            self.columns.append((forms, j, False, len(self.listed) - len(values),
                                 len(self.listed)))

    def place(self) -> None:
        """Make the texts and give each column its own: ``("n", texts)``."""
        texts: list[Any]
        if self.kind == "f":
            # (None as NaN, as pandas holds a float column; :func:`plain_values` states both
            # as no number)
            values = np.concatenate([np.array(self.listed, dtype=np.float64),
                                     *[a.astype(np.float64, copy=False) for a in self.arrays]])
            texts = float_texts(values)
        else:
            listed = self.listed
            if not set(map(type, listed)) <= {int}:
                listed = [int(v) for v in listed]        # as :func:`plain_values` does
            texts = int_texts(listed)
        after = len(self.listed)                         # the arrays follow the listed values
        for forms, j, in_array, start, stop in self.columns:
            at = after if in_array else 0
            forms[j] = ("n", texts[at + start:at + stop])


def report_cells(tables: Mapping[str, Table]) -> dict[str, TableCells]:
    """Every table's cells (:class:`TableCells`), the numbers of all tables made text in one
    go (see the module docstring)."""
    cells = {name: TableCells(table) for name, table in tables.items()}
    floats, ints = _Numbers("f"), _Numbers("i")
    for table in cells.values():
        for j, (values, kind) in enumerate(table.raw):
            if kind == "f":
                floats.add(table.forms, j, values)
            elif kind in "iu":
                ints.add(table.forms, j, values)
            elif kind == "b":
                table.forms[j] = ("b", table.plain(j))
            else:
                table.forms[j] = _text_or_plain(table, j)
    floats.place()
    ints.place()
    return cells


def csv_texts(strings: list[str]) -> list[str]:
    """Texts as CSV fields, neutralised (:func:`neutralise`, :func:`csv_field`)."""
    return strings if _csv_clean(strings) else [csv_field(neutralise(v)) for v in strings]


def _csv_clean(strings: list[str]) -> bool:
    """No value needs quoting or neutralising in CSV (asked of the values joined by NUL, by
    substring tests: each a quick scan in C)."""
    joined = "\x00".join(strings)
    if _CSV_SPECIALS == ',"\n':                   # (the usual set)
        if "," in joined or '"' in joined or "\n" in joined:
            return False
    elif _CSV_QUOTE.search(joined) is not None:
        return False
    return not joined.startswith(FORMULA_TRIGGERS) and not any(
        t in joined for t in _TRIGGERS_AFTER_NUL)


def _text_or_plain(table: TableCells, j: int) -> tuple[str, list[Any]]:
    """Column ``j`` of objects as ``("s", strings)`` (all text) or ``("O", plain values)``."""
    values, kind = table.raw[j]
    if isinstance(values, np.ndarray):
        values = values.tolist()
    if set(map(type, values)) <= {str}:          # (:func:`plain_values` keeps text as it is)
        return "s", values
    return "O", table.plain(j)


class TableCells:
    """One table's columns as JSON and CSV cell texts (made by :func:`report_cells`).

    Attributes
    ----------
    names : list of str
    floats : list of bool
        Which columns are of float dtype.
    raw : list of (values, kind)
        The columns as the table holds them, with their dtype kinds (``"P"``: plain values).
    forms : list of (form, data)
        Each column's ``("n", number texts)``, ``("b", bools)``, ``("s", strings)`` or
        ``("O", plain values)``.
    """

    __slots__ = ("_csv", "_json", "_plain", "floats", "forms", "names", "raw")

    def __init__(self, table: Table) -> None:
        raw: list[tuple[Any, str]] = []
        if table.columns is not None:
            self.names = table.names
            raw = [(table.columns[n], table.kinds[n]) for n in self.names]
            self.floats = [table.kinds[n] == "f" for n in self.names]
        else:                                            # over a DataFrame: read it once
            frame = table.frame()
            self.names = [str(c) for c in frame.columns]
            series = [frame[c] for c in frame.columns]
            self.floats = [s.dtype.kind == "f" for s in series]
            for s in series:
                # numpy columns by their dtype; others (pandas' extension dtypes, objects) as
                # their plain values
                if isinstance(s.dtype, np.dtype) and s.dtype.kind in "fiub":
                    raw.append((s.to_numpy(), s.dtype.kind))
                else:
                    raw.append((column_values(s), "P"))
        self.raw = raw
        self.forms: list[tuple[str, list[Any]]] = [("O", [])] * len(raw)
        self._json: list[list[str]] | None = None
        self._csv: list[list[str]] | None = None
        self._plain: dict[int, list[Any]] = {}

    def plain(self, j: int) -> list[Any]:
        """Column ``j``'s plain values (:func:`captive._table.plain_values`)."""
        if j not in self._plain:
            values, kind = self.raw[j]
            self._plain[j] = values if kind == "P" else plain_values(values, kind)
        return self._plain[j]

    def undefined(self) -> list[str]:
        """The float columns with a value that is no number (null in JSON)."""
        return [n for n, is_float, (_, data) in zip(self.names, self.floats, self.forms,
                                                    strict=True)
                if is_float and None in data]

    def json(self) -> list[list[str]]:
        """Each column's cells as :func:`json.dumps` writes its values."""
        if self._json is None:
            self._json = [_json_cells(form, data) for form, data in self.forms]
        return self._json

    def csv(self) -> list[list[str]]:
        """Each column's cells as CSV fields (neutralised, quoted where needed)."""
        if self._csv is None:
            self._csv = [_csv_cells(form, data) for form, data in self.forms]
        return self._csv


# --- JSON ---------------------------------------------------------------------------------------

def _json_cells(form: str, data: list[Any]) -> list[str]:
    if form == "n":
        return ["null" if t is None else t for t in data] if None in data else data
    if form == "s":
        return list(map(json_string, data))
    if form == "b":
        return ["true" if v else "false" for v in data]
    return [_json_value(v) for v in data]


def _json_value(v: Any) -> str:
    """A plain value as :func:`json.dumps` writes it."""
    t = type(v)
    if t is str:
        return json_string(v)
    if t is float and v == v and v not in (math.inf, -math.inf):
        return float.__repr__(v)
    if v is None:
        return "null"
    if t is bool:
        return "true" if v else "false"
    if t is int:
        return int.__repr__(v)
    return json.dumps(v, allow_nan=False)


# --- CSV ----------------------------------------------------------------------------------------

def _csv_cells(form: str, data: list[Any]) -> list[str]:
    if form == "n":
        return ["" if t is None else t for t in data] if None in data else data
    if form == "s":
        return csv_texts(data)
    if form == "b":
        return ["True" if v else "False" for v in data]
    return [_csv_field_of(v) for v in data]


def _csv_field_of(value: Any) -> str:
    t = type(value)
    if t is float:
        return repr(value) if value == value and value not in (math.inf, -math.inf) else ""
    if value is None:
        return ""
    if t is int:
        return str(value)
    return csv_field(csv_value(value))


def csv_value(value: Any) -> str:
    """A value as the CSV report's text (before quoting): numbers by ``repr``, no number
    empty, lists joined by ``;``, text neutralised."""
    if value is None:
        return ""
    if type(value) is float:
        return "" if value != value or value in (math.inf, -math.inf) else repr(value)
    if isinstance(value, str):
        return "'" + value if value.startswith(FORMULA_TRIGGERS) else value   # neutralise
    value = to_plain(value)
    if isinstance(value, list):
        return neutralise(";".join(csv_value(v).removeprefix("'") for v in value))
    if value is None or isinstance(value, float):
        return csv_value(value)
    return str(value) if isinstance(value, int | bool) else neutralise(str(value))


# --- a wide CSV of a DataFrame ------------------------------------------------------------------

_NONE = type(None)


def wide_csv(frame: Any) -> str | None:
    """The text ``DataFrame.to_csv(index=False, lineterminator="\\n")`` writes for the table
    :func:`captive.report.writers.render_table_csv` gives it (column names and text
    neutralised, a float that is not finite an empty cell), made column by column; None for a
    table of other columns than numpy floats (float64), integers and bools, and text, bools
    and numbers held as objects, or of fewer than two columns, which pandas writes.

    pandas writes a float64 column with numpy's ``astype(str)`` (the shortest repr, as
    Python's), an integer or bool column with ``str``, a column of objects as
    :func:`csv.writer` writes its values (``str``; ``repr`` of a float; a missing value empty).
    """
    names = [str(c) for c in frame.columns]
    if len(names) < 2 or len(set(names)) < len(names):
        return None                  # (csv.writer quotes a row of one empty field: pandas)
    columns: list[Any] = []
    floats = _Numbers("f")
    for j in range(len(names)):
        series = frame.iloc[:, j]
        dtype = series.dtype
        if dtype == np.float64:
            floats.add(columns, j, series.to_numpy())
            columns.append(None)
        elif isinstance(dtype, np.dtype) and dtype.kind in "iu":
            columns.append(int_texts(series.to_numpy().tolist()))
        elif isinstance(dtype, np.dtype) and dtype.kind == "b":
            columns.append(["True" if v else "False" for v in series.to_numpy().tolist()])
        elif (isinstance(dtype, np.dtype) and dtype.kind == "O") or dtype == "str":
            texts = _object_csv(series.to_numpy(dtype=object).tolist())
            if texts is None:
                return None
            columns.append(texts)
        else:
            return None
    floats.place()                       # each float column's ("n", texts) in its place
    for j, column in enumerate(columns):
        if type(column) is tuple:
            columns[j] = _csv_cells(*column)
    header = ",".join(csv_texts(names))
    body = "\n".join(map(",".join, zip(*columns, strict=True)))
    return header + "\n" + (body + "\n" if len(frame) else "")


def _object_csv(values: list[Any]) -> list[str] | None:
    """A column of objects as pandas writes it (after the text is neutralised); None where
    pandas would first make it a column of other values (ints with None or floats: floats)."""
    types = set(map(type, values))
    if types <= {str}:
        return csv_texts(values)
    if not types <= {str, _NONE, bool, float, int} or (int in types and not types <= {int, str}):
        return None
    out = []
    for v in values:
        if type(v) is str:
            out.append(csv_field(neutralise(v)))
        elif v is None or (type(v) is float and v != v):
            out.append("")
        else:
            out.append(repr(v) if type(v) is float else str(v))
    return out
