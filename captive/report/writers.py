"""Writers that format a :class:`~captive.report.Report`; they compute nothing.

Every writer returns the file's bytes; :func:`write_report` writes them atomically. Output is
reproducible byte for byte for the same report (no timestamps; the xlsx zip entries and document
properties carry a fixed date).
"""

from __future__ import annotations

import base64
import csv
import html
import io
import json
import math
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .._table import Table, plain_tables
from ..atomic import atomic_write_many
from ..errors import CaptiveError
from . import Report, to_plain

__all__ = ["FORMATS", "FORMULA_TRIGGERS", "neutralise", "render", "write_report"]

FIXED_DATE = (2000, 1, 1, 0, 0, 0)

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


def _encode(text: str) -> bytes:
    """UTF-8, with anything it cannot hold (a lone surrogate) as a backslash escape."""
    return text.encode("utf-8", errors="backslashreplace")


def _fmt(value: Any) -> str:
    """A cell as text for the human-readable formats."""
    if value is None:
        return ""
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, float | np.floating):
        v = float(value)
        return "" if math.isnan(v) else f"{v:.6g}"
    if isinstance(value, list | tuple):
        return ", ".join(_fmt(v) for v in value)
    return str(value)


def _fmt_column(values: Any, kind: str) -> list[str]:
    """:func:`_fmt` of each value of a plain table's column, as the DataFrame would hold it
    (a float column's numbers as floats, its None as NaN)."""
    if isinstance(values, np.ndarray):
        values = values.tolist()
    if kind == "f":
        return ["" if v is None or v != v else f"{float(v):.6g}" for v in values]
    if kind in "iu":
        return [str(int(v)) for v in values]
    if kind == "b":
        return ["yes" if v else "no" for v in values]
    return [_fmt(v) for v in values]


def _text_tables(report: Report) -> Iterable[tuple[str, list[str], list[bool], list[list[str]]]]:
    """Each table as ``(name, column names, numeric?, columns of cell texts)`` (:func:`_fmt`):
    from the plain tables, without making DataFrames."""
    for name, table in plain_tables(report.tables).items():
        if table.columns is None:                  # a DataFrame given as it is
            frame = table.frame()
            names = [str(c) for c in frame.columns]
            numeric = [pd.api.types.is_numeric_dtype(frame[c]) for c in frame.columns]
            rows = list(frame.itertuples(index=False, name=None))
            cells = [[_fmt(row[j]) for row in rows] for j in range(len(names))]
        else:
            names = table.names
            kinds = [table.kinds[n] for n in names]
            numeric = [k in "biufc" for k in kinds]
            cells = [_fmt_column(table.columns[n], k) for n, k in zip(names, kinds,
                                                                       strict=True)]
        yield name, names, numeric, cells


def _escaped(cells: list[str], escape: Callable[[str], str], memo: dict[str, str]) -> list[str]:
    """Each cell text escaped (each distinct text once)."""
    out = []
    for text in cells:
        done = memo.get(text)
        if done is None:
            done = memo[text] = escape(text)
        out.append(done)
    return out


def _flatten(meta: Mapping[str, Any], prefix: str = "") -> Iterable[tuple[str, Any]]:
    for key, value in meta.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            yield from _flatten(value, f"{name}.")
        else:
            yield name, value


def _column_values(column: pd.Series) -> list[Any]:
    values = column.tolist()                       # numpy scalars -> Python scalars
    kind = column.dtype.kind
    if kind == "f":
        return [None if v != v or v in (math.inf, -math.inf) else v for v in values]
    if kind in "iub":
        return values
    if all(type(v) is str for v in values):
        return values
    return [to_plain(v) for v in values]


Plain = Mapping[str, list[list[Any]]]


def plain_columns(report: Report) -> dict[str, list[list[Any]]]:
    """Every table's columns as lists of plain values (shared by the JSON and CSV writers);
    made from the plain tables (:mod:`captive._table`), without DataFrames, where it can."""
    return {name: t.plain() for name, t in plain_tables(report.tables).items()}


def _records(table: Any, columns: list[list[Any]] | None = None) -> list[dict[str, Any]]:
    names = table.names if isinstance(table, Table) else [str(c) for c in table.columns]
    if columns is None:
        columns = (table.plain() if isinstance(table, Table)
                   else [_column_values(table[c]) for c in table.columns])
    return [dict(zip(names, row, strict=True)) for row in zip(*columns, strict=True)]


# --- JSON ---------------------------------------------------------------------------------------

def _undefined(report: Report, plain: Plain | None = None) -> dict[str, str]:
    """The table columns whose numbers are null in some rows, and why (strict JSON has no NaN).

    ``plain``: :func:`plain_columns` of the report, if made (a float column's plain values are
    None exactly where its numbers are not finite)."""
    notes = {}
    for name, table in plain_tables(report.tables).items():
        names = table.names if plain is not None else []
        for column in table.float_columns():
            if (None in plain[name][names.index(column)] if plain is not None
                    else table.not_finite(column).any()):
                notes[f"tables.{name}.{column}"] = (
                    "null where the row has no such number (a formula set without that "
                    "coefficient, a statistic undefined for the fit)")
    return notes


def render_json(report: Report, plain: Plain | None = None,
                texts: Mapping[str, list[list[str | None] | None]] | None = None) -> bytes:
    """Strict JSON (RFC 8259): numbers that are not finite are null, listed in "undefined".

    The text is :func:`json.dumps` of ``{"schema", "schema_version", "kind", "title", "meta",
    "tables": {name: [row records]}, "notes", "undefined"}`` (default separators, ASCII); the
    tables' part is written column by column with the encoder's own number and string forms.
    """
    head = {"schema": f"captive.{report.kind}-report",
            "schema_version": report.meta.get("schema_version"),
            "kind": report.kind, "title": report.title, "meta": to_plain(report.meta)}
    parts = [json.dumps(head, allow_nan=False)[:-1], ', "tables": {']
    tables = []
    for name, t in plain_tables(report.tables).items():
        columns = plain[name] if plain else t.plain()
        kinds = t.kinds if t.columns is not None else {}
        tables.append(_json_string(name) + ": " + _json_records(
            t.names, columns, kinds, texts.get(name) if texts else None))
    parts.append(", ".join(tables))
    parts.append('}, "notes": ' + json.dumps(list(report.notes)))
    undefined = _undefined(report, plain)
    if undefined:
        parts.append(', "undefined": ' + json.dumps(undefined, allow_nan=False))
    return ("".join(parts) + "}\n").encode()


_json_string = json.encoder.encode_basestring_ascii  # type: ignore[attr-defined]


def _json_records(names: list[str], columns: list[list[Any]], kinds: Mapping[str, str],
                  texts: Sequence[list[str | None] | None] | None = None) -> str:
    """``json.dumps`` of the table's row records (``[{name: value, ...}, ...]``); ``texts``:
    the float columns' ``repr`` (None for no number), if made."""
    if not columns or not columns[0]:
        return "[]"
    keys = [_json_string(str(n)) + ": " for n in names]
    cells = [[key + v for v in (_json_cells(col, kinds.get(n, "O")) if text is None
                                else ["null" if x is None else x for x in text])]
             for n, key, col, text in zip(names, keys, columns, texts or [None] * len(names),
                                          strict=True)]
    return "[" + ", ".join(["{" + ", ".join(row) + "}" for row in zip(*cells, strict=True)]) \
        + "]"


def _json_cells(values: list[Any], kind: str) -> list[str]:
    """Each plain value as :func:`json.dumps` writes it."""
    if kind == "f":                      # finite floats or None
        return ["null" if v is None else repr(v) for v in values]
    if kind in "iu":
        return [repr(v) for v in values]
    if all(type(v) is str for v in values):
        return [_json_string(v) for v in values]
    out = []
    for v in values:
        t = type(v)
        if t is str:
            out.append(_json_string(v))
        elif t is float and v == v and v not in (math.inf, -math.inf):
            out.append(float.__repr__(v))
        elif v is None:
            out.append("null")
        elif t is bool:
            out.append("true" if v else "false")
        elif t is int:
            out.append(int.__repr__(v))
        else:
            out.append(json.dumps(v, allow_nan=False))
    return out


# --- CSV (tidy, long) ---------------------------------------------------------------------------

def _csv_value(value: Any) -> str:
    if value is None:
        return ""
    if type(value) is float:
        return "" if value != value or value in (math.inf, -math.inf) else repr(value)
    if isinstance(value, str):
        return "'" + value if value.startswith(FORMULA_TRIGGERS) else value   # neutralise
    value = to_plain(value)
    if isinstance(value, list):
        return neutralise(";".join(_csv_value(v).removeprefix("'") for v in value))
    if value is None or isinstance(value, float):
        return _csv_value(value)
    return str(value) if isinstance(value, int | bool) else neutralise(str(value))


def _csv_specials() -> str:
    """The characters that make :mod:`csv` quote a field in this dialect (found by asking it:
    ``,``, ``"`` and the line end, as this Python's csv module does it)."""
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


def _csv_field(text: str) -> str:
    """A field as :func:`csv.writer` writes it here (quoted, quotes doubled, when needed)."""
    if _CSV_SPECIALS == ',"\n':                   # (the usual set: three quick tests)
        if "," not in text and '"' not in text and "\n" not in text:
            return text
    elif _CSV_QUOTE.search(text) is None:
        return text
    return '"' + text.replace('"', '""') + '"'


def _csv_cells(values: list[Any], kind: str = "O") -> list[str]:
    """:func:`_csv_value` of a column's plain values, as CSV fields (``kind``: the column's
    dtype kind; a float column's plain values are finite floats or None)."""
    if kind == "f":
        return ["" if v is None else repr(v) for v in values]
    if kind in "iu":
        return [str(v) for v in values]
    if all(type(v) is str for v in values):                # text (neutralised)
        return [_csv_field("'" + v if v.startswith(FORMULA_TRIGGERS) else v) for v in values]
    out = []
    for v in values:
        t = type(v)
        if t is float:
            out.append(repr(v) if v == v and v not in (math.inf, -math.inf) else "")
        elif v is None:
            out.append("")
        elif t is int:
            out.append(str(v))
        else:
            out.append(_csv_field(_csv_value(v)))
    return out


def render_csv(report: Report, plain: Plain | None = None,
               texts: Mapping[str, list[list[str | None] | None]] | None = None) -> bytes:
    """Long-format tidy CSV: ``section,item,field,value``, one value a row.

    ``meta`` rows carry the metadata (item: the key path); each table's rows carry its cells,
    the item being the row's ``name`` (prefixed by its ``set`` where the table has one) or its
    first column. Floats are written with ``repr`` so they parse back exactly. The rows are
    those :func:`csv.writer` writes (its quoting, ``\n`` line ends), built column by column.
    """
    lines = ["section,item,field,value\n"]
    for key, value in _flatten(report.meta):
        lines.append(f"meta,{_csv_field(neutralise(key))},value,"
                     f"{_csv_field(_csv_value(value))}\n")
    for name, table in plain_tables(report.tables).items():
        fields = table.names
        if not fields:
            continue
        safe_fields = [_csv_field(neutralise(f)) for f in fields]
        columns = plain[name] if plain else table.plain()
        at = fields.index("name") if "name" in fields else 0
        prefix = columns[fields.index("set")] if "set" in fields and "name" in fields else None
        kinds = table.kinds if table.columns is not None else {}
        head = _csv_field(name)
        starts = []
        for i, key in enumerate(columns[at]):
            item = str(key) if prefix is None else f"{prefix[i]}/{key}"
            if isinstance(key, str) or prefix is not None:
                item = neutralise(item)
            starts.append(f"{head},{_csv_field(item)},")
        floats = (texts.get(name) if texts else None) or [None] * len(fields)
        by_column = [[f"{start}{field},{v}\n" for start, v in zip(
            starts, (_csv_cells(col, kinds.get(f, "O")) if text is None
                     else ["" if x is None else x for x in text]), strict=True)]
            for f, field, col, text in zip(fields, safe_fields, columns, floats, strict=True)]
        lines.extend([line for row in zip(*by_column, strict=True) for line in row])
    for i, note in enumerate(report.notes):
        lines.append(f"notes,{i + 1},text,{_csv_field(neutralise(note))}\n")
    return _encode("".join(lines))


def render_table_csv(table: pd.DataFrame) -> bytes:
    """A plain wide CSV of one table (the batch's tidy coefficient table).

    Text cells and column names a spreadsheet would evaluate are neutralised
    (:func:`neutralise`); numbers that are not finite are empty cells.
    """
    out = table.copy()
    out.columns = [neutralise(str(c)) for c in table.columns]
    for j, column in enumerate(out.columns):
        values = out.iloc[:, j]
        if pd.api.types.is_float_dtype(values):
            out.iloc[:, j] = values.where(np.isfinite(values.to_numpy(dtype=float)))
        elif not pd.api.types.is_numeric_dtype(values) or pd.api.types.is_bool_dtype(values):
            out[column] = [neutralise(v) if isinstance(v, str) else v for v in values]
    return _encode(out.to_csv(index=False, lineterminator="\n"))


# --- Markdown -----------------------------------------------------------------------------------

_MD_ESCAPES = {"\\": "\\\\", "&": "&amp;", "<": "&lt;", ">": "&gt;", "[": "\\[", "]": "\\]",
               "`": "\\`", "|": "\\|", "\n": " ", "\r": " "}
_MD_RE = re.compile("|".join(re.escape(k) for k in _MD_ESCAPES))


def _md_cell(value: Any) -> str:
    """Text for Markdown: no HTML (``& < >`` as entities), no links or images (``[ ]``
    escaped, so ``javascript:`` can never be a target), no code spans, table pipes escaped."""
    return _MD_RE.sub(lambda m: _MD_ESCAPES[m.group()], _fmt(value))


def _md_text(text: str) -> str:
    return _MD_RE.sub(lambda m: _MD_ESCAPES[m.group()], text)


def render_markdown(report: Report) -> bytes:
    out = [f"# {_md_cell(report.title)}\n"]
    out += [f"- **{_md_cell(k)}**: {_md_cell(v)}" for k, v in _flatten(report.meta)]
    out.append("")
    memo: dict[str, str] = {}
    for name, names, _numeric, cells in _text_tables(report):
        out.append(f"## {name.replace('_', ' ').capitalize()}\n")
        if not names or not cells[0]:
            out.append("_(none)_\n")
            continue
        head = "| " + " | ".join(_md_cell(c) for c in names) + " |"
        rule = "|" + "|".join("---" for _ in names) + "|"
        columns = [_escaped(col, _md_text, memo) for col in cells]
        body = ["| " + " | ".join(row) + " |" for row in zip(*columns, strict=True)]
        out.append("\n".join([head, rule, *body]) + "\n")
    if report.notes:
        out += ["## Notes\n"] + [f"- {_md_cell(n)}" for n in report.notes] + [""]
    return _encode("\n".join(out).rstrip() + "\n")


# --- HTML ---------------------------------------------------------------------------------------

_CSS = ("body{font-family:sans-serif;margin:2em;color:#222}table{border-collapse:collapse;"
        "margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}"
        "th{background:#eee}td.t,th.t{text-align:left}dt{font-weight:bold}"
        "img{max-width:100%}")


def _e(value: Any) -> str:
    return html.escape(_fmt(value), quote=True)


def _html_text(text: str) -> str:
    return html.escape(text, quote=True)


def render_html(report: Report) -> bytes:
    """A self-contained page: figures embedded as PNG data, every text escaped."""
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8"/>',
             f"<title>{_e(report.title)}</title><style>{_CSS}</style></head><body>",
             f"<h1>{_e(report.title)}</h1><dl>"]
    parts += [f"<dt>{_e(k)}</dt><dd>{_e(v)}</dd>" for k, v in _flatten(report.meta)]
    parts.append("</dl>")
    for caption, png in report.figures.items():
        data = base64.b64encode(png).decode("ascii")
        parts.append(f'<figure><img alt="{_e(caption)}" src="data:image/png;base64,{data}"/>'
                     f"<figcaption>{_e(caption)}</figcaption></figure>")
    memo: dict[str, str] = {}
    for name, names, numeric, cells in _text_tables(report):
        parts.append(f"<h2>{_e(name.replace('_', ' ').capitalize())}</h2>")
        if not names or not cells[0]:
            parts.append("<p><em>(none)</em></p>")
            continue
        classes = ['class=""' if n else 'class="t"' for n in numeric]
        head = "".join(f"<th {k}>{_e(c)}</th>" for c, k in zip(names, classes, strict=True))
        columns = [[f"<td {k}>{t}</td>" for t in _escaped(col, _html_text, memo)]
                   for k, col in zip(classes, cells, strict=True)]
        rows = "".join("<tr>" + "".join(row) + "</tr>" for row in zip(*columns, strict=True))
        parts.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
    if report.notes:
        parts.append("<h2>Notes</h2><ul>" + "".join(f"<li>{_e(n)}</li>" for n in report.notes)
                     + "</ul>")
    parts.append("</body></html>")
    return _encode("\n".join(parts) + "\n")


# --- LaTeX --------------------------------------------------------------------------------------

_TEX = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
        "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
        "<": r"\textless{}", ">": r"\textgreater{}"}
_TEX_RE = re.compile("|".join(re.escape(k) for k in _TEX))


def _tex(value: Any) -> str:
    return _TEX_RE.sub(lambda m: _TEX[m.group()], _fmt(value))


def _tex_text(text: str) -> str:
    return _TEX_RE.sub(lambda m: _TEX[m.group()], text)


def render_latex(report: Report) -> bytes:
    """LaTeX tables (booktabs), to ``\\input`` into a document."""
    out = [f"\\section*{{{_tex(report.title)}}}",
           "\\begin{description}"]
    out += [f"  \\item[{_tex(k)}] {_tex(v)}" for k, v in _flatten(report.meta)]
    out.append("\\end{description}")
    memo: dict[str, str] = {}
    for name, names, numeric, cells in _text_tables(report):
        if not names or not cells[0]:
            continue
        align = "".join("r" if n else "l" for n in numeric)
        out += ["\\begin{table}[htbp]\\centering\\small",
                f"\\caption{{{_tex(name.replace('_', ' ').capitalize())}}}",
                f"\\begin{{tabular}}{{{align}}}", "\\toprule",
                " & ".join(_tex(c) for c in names) + " \\\\", "\\midrule"]
        columns = [_escaped(col, _tex_text, memo) for col in cells]
        out += [" & ".join(row) + " \\\\" for row in zip(*columns, strict=True)]
        out += ["\\bottomrule", "\\end{tabular}", "\\end{table}"]
    if report.notes:
        out += ["\\begin{itemize}"] + [f"  \\item {_tex(n)}" for n in report.notes]
        out.append("\\end{itemize}")
    return _encode("\n".join(out) + "\n")


# --- xlsx ---------------------------------------------------------------------------------------

def _sheet_name(name: str, used: set[str]) -> str:
    base = re.sub(r"[\[\]:*?/\\]", "_", name)[:31] or "sheet"
    candidate, i = base, 1
    while candidate.lower() in used:
        i += 1
        candidate = f"{base[:28]}_{i}"
    used.add(candidate.lower())
    return candidate


_EXCEL_MAX_TEXT = 32767          # characters Excel holds in one cell


def _excel_value(value: Any) -> Any:
    value = to_plain(value)
    if isinstance(value, list):
        value = ", ".join(str(v) for v in value)
    if isinstance(value, str):
        from .xlsx import ILLEGAL_CHARACTERS_RE

        value = ILLEGAL_CHARACTERS_RE.sub(lambda m: f"\\x{ord(m.group()):02x}",
                                          _encode(value).decode("utf-8"))
        value = neutralise(value)           # never let a name become a formula
        if len(value) > _EXCEL_MAX_TEXT:
            value = value[: _EXCEL_MAX_TEXT - 1] + "\u2026"
    return value


def render_xlsx(report: Report) -> bytes:
    """A workbook, one sheet per table plus ``meta``; reproducible (fixed dates).

    Written by :mod:`captive.report.xlsx` from the plain tables (the workbook openpyxl wrote,
    part for part, in a small part of the time).
    """
    from .xlsx import write_workbook

    used: set[str] = set()
    meta_rows: list[list[Any]] = [["key", "value"]]
    meta_rows += [[key, _excel_value(value)] for key, value in _flatten(report.meta)]
    meta_rows += [["note", _excel_value(note)] for note in report.notes]
    sheets = [(_sheet_name("meta", used), meta_rows)]
    for name, table in plain_tables(report.tables).items():
        rows = [[_excel_value(str(c)) for c in table.names]]
        columns = [[_excel_value(v) for v in col] for col in table.plain()]
        rows += [list(row) for row in zip(*columns, strict=True)]
        sheets.append((_sheet_name(name, used), rows))
    stamp = "{:04d}-{:02d}-{:02d}T{:02d}:{:02d}:{:02d}Z".format(*FIXED_DATE)
    return write_workbook(sheets, creator="captive", application=XLSX_APPLICATION,
                          stamp=stamp, date_time=FIXED_DATE)


#: The application the workbooks name (docProps/app.xml).
XLSX_APPLICATION = f"captive {__import__('captive').__version__}"


FORMATS: dict[str, tuple[str, Callable[[Report], bytes]]] = {
    "csv": (".csv", render_csv),
    "json": (".json", render_json),
    "md": (".md", render_markdown),
    "html": (".html", render_html),
    "tex": (".tex", render_latex),
    "xlsx": (".xlsx", render_xlsx),
}


def render(report: Report, fmt: str, *, plain: Plain | None = None,
           texts: Mapping[str, list[list[str | None] | None]] | None = None) -> bytes:
    """The report in one format, as bytes (``plain``: :func:`plain_columns`, if made;
    ``texts``: :func:`_float_texts` of it, if made)."""
    if fmt not in FORMATS:
        raise CaptiveError(f"unknown report format {fmt!r}; use {', '.join(FORMATS)}")
    if fmt in ("json", "csv"):
        return FORMATS[fmt][1](report, plain, texts)  # type: ignore[call-arg]
    return FORMATS[fmt][1](report)


def _float_texts(report: Report, plain: Plain) -> dict[str, list[list[str | None] | None]]:
    """Each float column's ``repr`` of its plain values (None for no number), made once for
    the JSON and CSV writers (a float's shortest repr is what both write)."""
    out: dict[str, list[list[str | None] | None]] = {}
    for name, table in plain_tables(report.tables).items():
        kinds = table.kinds if table.columns is not None else {}
        out[name] = [[None if v is None else repr(v) for v in col]
                     if kinds.get(f) == "f" else None
                     for f, col in zip(table.names, plain[name], strict=True)]
    return out


def write_report(report: Report, directory: str | Path, stem: str,
                 formats: Iterable[str] = ("json", "csv"), *, fsync: bool = False,
                 tmp_dir: str | Path | None = None) -> list[Path]:
    """Write the report in each format as ``directory/stem.<ext>``, each file atomically.

    Each file is renamed into place complete, so a killed process leaves the old file or the
    new one; ``fsync=True`` also survives a power cut, at a few milliseconds a file.
    """
    formats = list(formats)
    for fmt in formats:
        if fmt not in FORMATS:
            raise CaptiveError(f"unknown report format {fmt!r}; use {', '.join(FORMATS)}")
    return atomic_write_many(render_files(report, directory, stem, formats), fsync=fsync,
                             tmp_dir=tmp_dir)


def render_files(report: Report, directory: str | Path, stem: str,
                 formats: Iterable[str] = ("json", "csv")) -> dict[Path, bytes]:
    """``{directory/stem.<ext>: bytes}`` of the report in each format (what
    :func:`write_report` writes)."""
    formats = list(formats)
    for fmt in formats:
        if fmt not in FORMATS:
            raise CaptiveError(f"unknown report format {fmt!r}; use {', '.join(FORMATS)}")
    plain = plain_columns(report) if {"json", "csv"} <= set(formats) else None
    texts = _float_texts(report, plain) if plain is not None else None
    return {Path(directory) / f"{stem}{FORMATS[fmt][0]}": render(report, fmt, plain=plain,
                                                                  texts=texts)
            for fmt in formats}
