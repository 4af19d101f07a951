"""Writers that format a :class:`~captive.report.Report`; they compute nothing.

Every writer returns the file's bytes; :func:`write_report` writes them atomically. Output is
reproducible byte for byte for the same report (no timestamps; the xlsx zip entries and document
properties carry a fixed date).
"""

from __future__ import annotations

import base64
import functools
import html
import json
import math
import re
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .._table import Table, TableMap, plain_tables
from ..atomic import atomic_write_many
from ..errors import CaptiveError
from . import Report, Section, to_plain
from ._cells import (
    FORMULA_TRIGGERS,
    TableCells,
    csv_texts,
    neutralise,
    report_cells,
    wide_csv,
)
from ._cells import csv_field as _csv_field
from ._cells import csv_value as _csv_value
from ._cells import json_string as _json_string
from ._display import format_number

__all__ = ["FORMATS", "FORMULA_TRIGGERS", "neutralise", "render", "write_report"]

FIXED_DATE = (2000, 1, 1, 0, 0, 0)

def _encode(text: str) -> bytes:
    """UTF-8, with anything it cannot hold (a lone surrogate) as a backslash escape."""
    return text.encode("utf-8", errors="backslashreplace")


def _once(make: Callable[[Any], str]) -> Callable[[Any], str]:
    """``make``, each distinct value's text made once (report tables repeat their numbers and
    texts); at most 100,000 kept."""
    done: dict[Any, str] = {}

    def once(value: Any) -> str:
        out = done.get(value)
        if out is None:
            if len(done) > 100_000:
                done.clear()
            out = done[value] = make(value)
        return out

    return once


_float_text = _once(format_number)      # for floats only (an int may print otherwise)


def _fmt(value: Any) -> str:
    """A cell as text for the human-readable formats: four significant digits
    (:func:`captive.report._display.format_number`); a (text, address) link as its text."""
    kind = type(value)
    if kind is str:
        return value
    if kind is float:
        return _float_text(value)
    if value is None:
        return ""
    if isinstance(value, tuple) and len(value) == 2 and isinstance(value[1], str):
        return _fmt(value[0])
    if isinstance(value, list | tuple):
        return ", ".join(_fmt(v) for v in value)
    return format_number(value)


def _flatten(meta: Mapping[str, Any], prefix: str = "") -> Iterable[tuple[str, Any]]:
    for key, value in meta.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            yield from _flatten(value, f"{name}.")
        else:
            yield name, value


def _cells(report: Report) -> dict[str, TableCells]:
    """Every table's cells as the JSON and CSV writers state them (:mod:`._cells`), made once
    for both."""
    return report_cells(plain_tables(report.tables))


# --- JSON ---------------------------------------------------------------------------------------

_UNDEFINED_COLUMN = ("null where the row has no such number (a formula set without that "
                     "coefficient, a statistic undefined for the fit)")


def render_json(report: Report, cells: Mapping[str, TableCells] | None = None) -> bytes:
    """Strict JSON (RFC 8259): numbers that are not finite are null, listed in "undefined".

    The text is :func:`json.dumps` of ``{"schema", "schema_version", "kind", "title", "meta",
    "tables": {name: [row records]}, "notes", "undefined"}`` (default separators, ASCII); the
    tables' part is written column by column with the encoder's own number and string forms
    (``cells``: :func:`_cells` of the report, if made).
    """
    if cells is None:
        cells = _cells(report)
    head = {"schema": f"captive.{report.kind}-report",
            "schema_version": report.meta.get("schema_version"),
            "kind": report.kind, "title": report.title, "meta": to_plain(report.meta)}
    parts = [json.dumps(head, allow_nan=False)[:-1], ', "tables": {']
    parts.append(", ".join([_json_string(name) + ": " + _json_records(t)
                            for name, t in cells.items()]))
    parts.append('}, "notes": ' + json.dumps(list(report.notes)))
    undefined = {f"tables.{name}.{column}": _UNDEFINED_COLUMN
                 for name, t in cells.items() for column in t.undefined()}
    if undefined:
        parts.append(', "undefined": ' + json.dumps(undefined, allow_nan=False))
    return ("".join(parts) + "}\n").encode()


def _json_records(cells: TableCells) -> str:
    """``json.dumps`` of the table's row records (``[{name: value, ...}, ...]``)."""
    columns = cells.json()
    if not columns or not columns[0]:
        return "[]"
    record = _json_record(tuple(cells.names))
    return "[" + ", ".join(map(record.__mod__, zip(*columns, strict=True))) + "]"


@functools.lru_cache(maxsize=1024)
def _json_record(names: tuple[str, ...]) -> str:
    """A row record as a %-template of its keys, to fill with the row's cells."""
    return "{" + ", ".join(_json_string(n).replace("%", "%%") + ": %s" for n in names) + "}"


# --- CSV (tidy, long) ---------------------------------------------------------------------------

def render_csv(report: Report, cells: Mapping[str, TableCells] | None = None) -> bytes:
    """Long-format tidy CSV: ``section,item,field,value``, one value a row.

    ``meta`` rows carry the metadata (item: the key path); each table's rows carry its cells,
    the item being the row's ``name`` (prefixed by its ``set`` where the table has one) or its
    first column. Floats are written with ``repr`` so they parse back exactly. The rows are
    those :func:`csv.writer` writes (its quoting, ``\n`` line ends), built column by column
    (``cells``: :func:`_cells` of the report, if made).
    """
    if cells is None:
        cells = _cells(report)
    lines = ["section,item,field,value\n"]
    lines += [(_text_meta_line if type(value) is str else _meta_line)(key, value)
              for key, value in _flatten(report.meta)]
    for name, table in cells.items():
        fields = table.names
        if not fields:
            continue
        at = fields.index("name") if "name" in fields else 0
        keys = table.plain(at)
        if "set" in fields and "name" in fields:
            items = csv_texts([f"{s}/{k}" for s, k in zip(table.plain(fields.index("set")),
                                                           keys, strict=True)])
        elif set(map(type, keys)) <= {str}:
            items = csv_texts(keys)
        else:                                           # (a number is not neutralised)
            items = [_csv_field(neutralise(k) if isinstance(k, str) else str(k)) for k in keys]
        row = _csv_row(name, tuple(fields))
        columns: list[list[str]] = []
        for column in table.csv():
            columns += (items, column)
        lines.extend(map(row.__mod__, zip(*columns, strict=True)))
    for i, note in enumerate(report.notes):
        lines.append(f"notes,{i + 1},text,{_csv_field(neutralise(note))}\n")
    return _encode("".join(lines))


def _meta_line(key: str, value: Any) -> str:
    """The CSV line of a metadata value."""
    return f"meta,{_csv_field(neutralise(key))},value,{_csv_field(_csv_value(value))}\n"


# The lines of text values, most the same in every campaign, made once (not of numbers: a cache
# holds 0.0 and -0.0, or 1 and True, as one key).
_text_meta_line = functools.lru_cache(maxsize=4096)(_meta_line)


@functools.lru_cache(maxsize=1024)            # (the same tables in every campaign's report)
def _csv_row(name: str, fields: tuple[str, ...]) -> str:
    """A row of the table ``name`` as one %-template of its lines, to fill with the row's item
    and its cells: ``name,%s,field,%s\n`` a field."""
    head = _csv_field(name).replace("%", "%%")
    return "".join(f"{head},%s,{field},%s\n" for field in
                   [f.replace("%", "%%") for f in csv_texts(list(fields))])


def render_table_csv(table: pd.DataFrame) -> bytes:
    """A plain wide CSV of one table (the batch's tidy coefficient table).

    Text cells and column names a spreadsheet would evaluate are neutralised
    (:func:`neutralise`); numbers that are not finite are empty cells. Written column by
    column (:func:`captive.report._cells.wide_csv`) where the table is of numbers, bools and
    text, else by pandas.
    """
    text = wide_csv(table)
    if text is not None:
        return _encode(text)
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
    return _md_escape(_fmt(value))


_md_escape = _once(lambda text: _MD_RE.sub(lambda m: _MD_ESCAPES[m.group()], text))


def _md_link(value: Any) -> str:
    """A cell; a (text, address) pair as a Markdown link to the percent-encoded address."""
    if isinstance(value, tuple) and len(value) == 2 and isinstance(value[1], str):
        from urllib.parse import quote

        return f"[{_md_cell(value[0])}]({quote(value[1])})"
    return _md_cell(value)


def _md_table(table: Any) -> str:
    names, _kinds, rows = _grid(table)
    if not names or not rows:
        return "_(none)_\n"
    head = "| " + " | ".join(_md_cell(c) for c in names) + " |"
    rule = "|" + "|".join("---" for _ in names) + "|"
    body = ["| " + " | ".join(_md_link(v) for v in row) + " |" for row in rows]
    return "\n".join([head, rule, *body]) + "\n"


def _grid(table: Any) -> tuple[list[str], list[str], list[list[Any]]]:
    """``(column names, dtype kinds, rows)`` of a DataFrame or a plain table, each value as the
    DataFrame holds it (a float column's None as NaN), without making a DataFrame of a plain
    table (:mod:`captive._table`)."""
    if isinstance(table, Table) and table.columns is not None:
        names = table.names
        kinds = [table.kinds[n] for n in names]
        columns = [_held(table.columns[n], k) for n, k in zip(names, kinds, strict=True)]
        return names, kinds, [list(row) for row in zip(*columns, strict=True)]
    frame = table.frame() if isinstance(table, Table) else table
    return ([str(c) for c in frame.columns], [d.kind for d in frame.dtypes],
            frame.to_numpy(dtype=object).tolist())


def _held(values: Any, kind: str) -> list[Any]:
    """A plain column's values as its DataFrame column holds them."""
    if isinstance(values, np.ndarray):
        return values.astype(float).tolist() if kind == "f" else values.tolist()
    if kind == "f":
        return [math.nan if v is None else float(v) for v in values]
    if kind in "iu":
        return [int(v) for v in values]
    if kind == "b":
        return [bool(v) for v in values]
    return list(values)


def _plain_table(report: Report, name: str) -> Any:
    """A report's data table ``name`` as its plain table where it has one (else the
    DataFrame): the human-readable writers read its cells without making a DataFrame."""
    tables = report.tables
    return tables.table(name) if isinstance(tables, TableMap) else tables[name]


def _heading(name: str) -> str:
    return name.replace("_", " ").capitalize()


def _shown(report: Report) -> set[str]:
    """The tables a report's sections show."""
    return {v for sec in report.sections for k, v in sec.blocks if k == "table"}


def _section_items(report: Report, section: Section) -> Iterable[tuple[str, Any, str | None]]:
    """A section's blocks resolved: ``("text", str, None)``, ``("table", DataFrame, heading)``
    (the display table of that name, else the data table with its heading), ``("figures",
    None, None)``. Every human-readable writer renders these, each in its own syntax."""
    for kind, value in section.blocks:
        if kind == "table":
            table = (report.display[value] if value in report.display
                     else _plain_table(report, value) if value in report.tables else None)
            if table is not None:
                yield ("table", table, None if value in report.display else _heading(value))
        else:
            yield (kind, value, None)


def _appendix(report: Report) -> list[str]:
    """The tables given under "Provenance": those no section shows, or as the report says."""
    if report.provenance is not None:
        return [n for n in report.provenance if n in report.tables]
    shown = _shown(report)
    return [n for n in report.tables if n not in shown]


def render_markdown(report: Report) -> bytes:
    """Markdown in the report's reading order (its sections, the notes, the provenance)."""
    out = [f"# {_md_cell(report.title)}\n"]
    if not report.sections:
        out += [f"- **{_md_cell(k)}**: {_md_cell(v)}" for k, v in _flatten(report.meta)]
        out.append("")
        for name in report.tables:
            out += [f"## {_heading(name)}\n", _md_table(_plain_table(report, name))]
    else:
        for section in report.sections:
            out.append(f"## {_md_cell(section.title)}\n")
            for kind, value, heading in _section_items(report, section):
                if kind == "text":
                    out.append(_md_cell(value) + "\n")
                elif kind == "table":
                    out += ([f"### {heading}\n"] if heading else []) + [_md_table(value)]
                elif kind == "figures":
                    out += [f"- _Figure (in the HTML report): {_md_cell(c)}_"
                            for c in report.figures]
                    out.append("")
    if report.notes:
        out += ["## Notes\n"] + [f"- {_md_cell(n)}" for n in report.notes] + [""]
    if report.sections:
        out.append("## Provenance\n")
        out += [f"- **{_md_cell(k)}**: {_md_cell(v)}" for k, v in _flatten(report.meta)]
        out.append("")
        for name in _appendix(report):
            out += [f"### {_heading(name)}\n", _md_table(_plain_table(report, name))]
    return _encode("\n".join(out).rstrip() + "\n")


# --- HTML ---------------------------------------------------------------------------------------

_CSS = ("body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,'DejaVu Sans',sans-serif;"
        "margin:0;color:#222;line-height:1.4}"
        "main{max-width:1200px;margin:0 auto;padding:0.8em 1.2em}"
        "h1{font-size:1.45em;margin:0.4em 0}h2{font-size:1.2em;margin-top:1.5em;"
        "border-bottom:1px solid #ccc}h3{font-size:1.02em}"
        "p,li,dd,figcaption{overflow-wrap:anywhere}"
        "nav{font-size:0.9em;margin:0.3em 0 1em}nav a{margin-right:1.1em}"
        ".scroll{overflow-x:auto;max-width:100%}"
        "table{border-collapse:collapse;margin:0.3em 0 1.1em;font-size:0.82em}"
        "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right;white-space:nowrap}"
        "th{background:#f2f2f2}td.t,th.t{text-align:left}td.w{white-space:normal;"
        "min-width:14em}figure{margin:0.8em 0 1.4em}img{max-width:100%;height:auto}"
        "figcaption{font-size:0.85em;color:#444}"
        "summary{cursor:pointer;font-weight:bold}"
        "dl{display:grid;grid-template-columns:minmax(8em,max-content) minmax(0,1fr);"
        "gap:0 1em;font-size:0.85em}dt{font-weight:bold;overflow-wrap:anywhere}dd{margin:0}")

_NUMERIC = re.compile("^[\\s0-9.,\u00b1\u00d7\u2070-\u209f\u00b9\u00b2\u00b3\u2212+()\\[\\]e"
                      "-]*$")


def _e(value: Any) -> str:
    return _html_escape(_fmt(value))


_html_escape = _once(lambda text: html.escape(text, quote=True))


def _html_cell(value: Any, cls: str) -> str:
    if isinstance(value, tuple) and len(value) == 2 and isinstance(value[1], str):
        from urllib.parse import quote

        return (f'<td class="{cls}"><a href="{html.escape(quote(value[1]), quote=True)}">'
                f"{_e(value[0])}</a></td>")
    return f'<td class="{cls}">{_e(value)}</td>'


def _column_classes(kinds: list[str], rows: list[list[Any]]) -> list[str]:
    """Per column (of these dtype kinds): "" (numbers, right-aligned), "t" (text, left) or
    "t w" (long text, wrapped)."""
    out = []
    for j, kind in enumerate(kinds):
        if kind in "iuf":
            out.append("")
            continue
        texts = [_fmt(row[j]) for row in rows]
        if all(_NUMERIC.match(t) for t in texts):
            out.append("")
        else:
            out.append("t w" if any(len(t) > 60 for t in texts) else "t")
    return out


def _html_table(table: Any) -> str:
    names, kinds, values = _grid(table)
    if not names or not values:
        return "<p><em>(none)</em></p>"
    classes = _column_classes(kinds, values)
    head = "".join(f'<th class="{k}">{_e(c)}</th>'
                   for c, k in zip(names, classes, strict=True))
    rows = []
    for row in values:
        cells = "".join(_html_cell(v, k) for v, k in zip(row, classes, strict=True))
        rows.append(f"<tr>{cells}</tr>")
    return (f'<div class="scroll"><table><thead><tr>{head}</tr></thead>'
            f"<tbody>{''.join(rows)}</tbody></table></div>")


def image_type(image: bytes) -> str:
    """The media type of a report figure: SVG (captive's report figures) or PNG."""
    head = image[:256].lstrip()
    return "image/svg+xml" if head.startswith((b"<svg", b"<?xml")) else "image/png"


def _html_figures(report: Report) -> list[str]:
    out = []
    for caption, image in report.figures.items():
        data = base64.b64encode(image).decode("ascii")
        out.append(f'<figure><img alt="{_e(caption)}" src="data:{image_type(image)};base64,'
                   f'{data}"/><figcaption>{_e(caption)}</figcaption></figure>')
    return out


def _html_section(report: Report, section: Section) -> list[str]:
    anchor = f' id="{html.escape(section.anchor, quote=True)}"' if section.anchor else ""
    out = [f"<section{anchor}><h2>{_e(section.title)}</h2>"]
    for kind, value, heading in _section_items(report, section):
        if kind == "text":
            out.append(f"<p>{_e(value)}</p>")
        elif kind == "table":
            out += ([f"<h3>{_e(heading)}</h3>"] if heading else []) + [_html_table(value)]
        elif kind == "figures":
            out += _html_figures(report)
    out.append("</section>")
    return out


def render_html(report: Report) -> bytes:
    """A self-contained page in the report's reading order: figures embedded (SVG or PNG
    data), every text escaped, no horizontal scrolling of the page (wide tables scroll in
    their own box)."""
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8"/>',
             '<meta name="viewport" content="width=device-width, initial-scale=1"/>',
             f"<title>{_e(report.title)}</title><style>{_CSS}</style></head><body><main>",
             f"<h1>{_e(report.title)}</h1>"]
    if not report.sections:
        parts.append("<dl>")
        parts += [f"<dt>{_e(k)}</dt><dd>{_e(v)}</dd>" for k, v in _flatten(report.meta)]
        parts.append("</dl>")
        parts += _html_figures(report)
        for name in report.tables:
            parts += [f"<h2>{_e(_heading(name))}</h2>", _html_table(_plain_table(report, name))]
        if report.notes:
            parts.append("<h2>Notes</h2><ul>" + "".join(f"<li>{_e(n)}</li>"
                                                        for n in report.notes) + "</ul>")
        parts.append("</main></body></html>")
        return _encode("\n".join(parts) + "\n")
    links = [(s.anchor, s.title) for s in report.sections if s.anchor]
    links += [("notes", "Notes")] if report.notes else []
    links.append(("provenance", "Provenance"))
    parts.append("<nav>" + "".join(f'<a href="#{html.escape(a, quote=True)}">{_e(t)}</a>'
                                   for a, t in links) + "</nav>")
    for section in report.sections:
        parts += _html_section(report, section)
    if report.notes:
        parts.append('<section id="notes"><h2>Notes</h2><ul>'
                     + "".join(f"<li>{_e(n)}</li>" for n in report.notes) + "</ul></section>")
    rest = _appendix(report)
    parts.append('<section id="provenance"><h2>Provenance</h2><details><summary>Metadata'
                 + (", " + ", ".join(_heading(n).lower() for n in rest) if rest else "")
                 + "</summary><dl>")
    parts += [f"<dt>{_e(k)}</dt><dd>{_e(v)}</dd>" for k, v in _flatten(report.meta)]
    parts.append("</dl>")
    for name in rest:
        parts += [f"<h3>{_e(_heading(name))}</h3>", _html_table(_plain_table(report, name))]
    parts.append("</details></section></main></body></html>")
    return _encode("\n".join(parts) + "\n")


# --- LaTeX --------------------------------------------------------------------------------------

_TEX = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
        "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
        "<": r"\textless{}", ">": r"\textgreater{}",
        # the display tables' typography, in plain LaTeX
        "\u00b1": r"$\pm$", "\u2212": "-", "\u00d7": r"$\times$", "\u221e": r"$\infty$",
        "\u03c4": r"$\tau$", "\u03b2": r"$\beta$", "\u2032": "'",
        **{c: rf"\textsuperscript{{{d}}}" for c, d in zip(
            "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079",
            "-0123456789", strict=True)}}
_TEX_RE = re.compile("|".join(re.escape(k) for k in _TEX))


def _tex(value: Any) -> str:
    kind = type(value)
    if kind is str or kind is float:            # the usual cells: one look-up
        return _tex_cell(value)
    return _tex_escape(_fmt(value))


_tex_escape = _once(lambda text: _TEX_RE.sub(lambda m: _TEX[m.group()], text))
# a text's or a float's cell, escaped (a text never equals a float: one memo holds both)
_tex_cell = _once(lambda value: _tex_escape(_fmt(value)))


def _tex_table(name: str, table: Any) -> list[str]:
    names, kinds, values = _grid(table)
    if not names or not values:
        return []
    align = "".join("r" if k == "" else "l" for k in _column_classes(kinds, values))
    out = ["\\begin{table}[htbp]\\centering\\small",
           f"\\caption{{{_tex(_heading(name))}}}",
           f"\\begin{{tabular}}{{{align}}}", "\\toprule",
           " & ".join(_tex(c) for c in names) + " \\\\", "\\midrule"]
    out += [" & ".join(_tex(v) for v in row) + " \\\\" for row in values]
    out += ["\\bottomrule", "\\end{tabular}", "\\end{table}"]
    return out


def render_latex(report: Report) -> bytes:
    """LaTeX tables (booktabs), to ``\\input`` into a document, in the report's reading
    order."""
    out = [f"\\section*{{{_tex(report.title)}}}"]
    meta = ["\\begin{description}"]
    meta += [f"  \\item[{_tex(k)}] {_tex(v)}" for k, v in _flatten(report.meta)]
    meta.append("\\end{description}")
    if not report.sections:
        out += meta
        for name in report.tables:
            out += _tex_table(name, _plain_table(report, name))
    else:
        for section in report.sections:
            out.append(f"\\subsection*{{{_tex(section.title)}}}")
            for kind, value, heading in _section_items(report, section):
                if kind == "text":
                    out.append(_tex(value) + "\n")
                elif kind == "table":
                    out += _tex_table(heading or section.title, value)
                elif kind == "figures":
                    out += [f"Figure (in the HTML report): {_tex(c)}\n" for c in report.figures]
    if report.notes:
        out += ["\\begin{itemize}"] + [f"  \\item {_tex(n)}" for n in report.notes]
        out.append("\\end{itemize}")
    if report.sections:
        out.append("\\subsection*{Provenance}")
        out += meta
        for name in _appendix(report):
            out += _tex_table(name, _plain_table(report, name))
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
    t = type(value)
    if t is float:                             # (the usual cells first: no conversion)
        return value if value == value and value not in (math.inf, -math.inf) else None
    if t is int or t is bool or value is None:
        return value
    if t is not str:
        value = to_plain(value)
        if isinstance(value, list):
            value = ", ".join(str(v) for v in value)
    return _excel_text(value) if isinstance(value, str) else value


@functools.lru_cache(maxsize=4096)
def _excel_text(value: str) -> str:
    """A text cell: characters XML cannot hold escaped, neutralised, cut to Excel's length
    (each distinct text once: a table's texts repeat)."""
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


def render(report: Report, fmt: str, *,
           cells: Mapping[str, TableCells] | None = None) -> bytes:
    """The report in one format, as bytes (``cells``: :func:`_cells` of it, if made, for the
    JSON and CSV writers)."""
    if fmt not in FORMATS:
        raise CaptiveError(f"unknown report format {fmt!r}; use {', '.join(FORMATS)}")
    if fmt in ("json", "csv"):
        return FORMATS[fmt][1](report, cells)  # type: ignore[call-arg]
    return FORMATS[fmt][1](report)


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
    cells = _cells(report) if {"json", "csv"} & set(formats) else None
    return {Path(directory) / f"{stem}{FORMATS[fmt][0]}": render(report, fmt, cells=cells)
            for fmt in formats}
