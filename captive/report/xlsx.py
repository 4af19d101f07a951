"""The xlsx writer: a workbook's XML written directly (no openpyxl in the way).

The workbook is the one openpyxl 3.1 wrote for captive before (one sheet a table plus ``meta``,
inline strings, numbers as ``%.16g``, booleans, empty cells left out, openpyxl's default styles
and theme), part for part and byte for byte, except ``docProps/app.xml``, which now names
captive as the application. The zip entries carry a fixed date, so a report is reproducible.
Writing the XML directly costs a few times the CSV writer where openpyxl's object model cost
tens of times (``benchmarks/bench_refit.py``, issue 17).

References
----------
.. [1] ECMA-376, "Office Open XML File Formats", 5th edition, Part 1 (SpreadsheetML), 2016.
.. [2] openpyxl 3.1 (MIT licence), whose serialisation this follows and whose default
   ``styles.xml`` and ``theme1.xml`` are shipped beside this module.
"""

from __future__ import annotations

import io
import re
import zipfile
from collections.abc import Iterable, Sequence
from functools import cache
from importlib.resources import files
from typing import Any

__all__ = ["write_workbook"]

_MAIN = "http://schemas.openxmlformats.org/spreadsheetml/2006/main"
_REL = "http://schemas.openxmlformats.org/officeDocument/2006/relationships"
_PKG_REL = "http://schemas.openxmlformats.org/package/2006/relationships"
_WORKSHEET_TYPE = "application/vnd.openxmlformats-officedocument.spreadsheetml.worksheet+xml"
_SHEET_HEAD = (f'<worksheet xmlns="{_MAIN}"><sheetPr><outlinePr summaryBelow="1" '
               'summaryRight="1" /><pageSetUpPr /></sheetPr><dimension ref="{ref}" />'
               '<sheetViews><sheetView workbookViewId="0"><selection activeCell="A1" '
               'sqref="A1" /></sheetView></sheetViews><sheetFormatPr baseColWidth="8" '
               'defaultRowHeight="15" /><sheetData>')
_SHEET_TAIL = ('</sheetData><pageMargins left="0.75" right="0.75" top="1" bottom="1" '
               'header="0.5" footer="0.5" /></worksheet>')
#: Characters XML 1.0 does not allow (openpyxl's ILLEGAL_CHARACTERS_RE).
ILLEGAL_CHARACTERS_RE = re.compile(r"[\000-\010]|[\013-\014]|[\016-\037]")


@cache
def _shipped(name: str) -> bytes:
    return files(__package__).joinpath(name).read_bytes()


def _column_letter(j: int) -> str:
    letters = ""
    j += 1
    while j:
        j, rest = divmod(j - 1, 26)
        letters = chr(65 + rest) + letters
    return letters


def _text(value: str) -> str:
    """ElementTree's escaping of element text."""
    if "&" in value:
        value = value.replace("&", "&amp;")
    if "<" in value:
        value = value.replace("<", "&lt;")
    if ">" in value:
        value = value.replace(">", "&gt;")
    return value


def _attribute(value: str) -> str:
    """ElementTree's escaping of an attribute value."""
    value = _text(value)
    for ch, entity in (('"', "&quot;"), ("\r", "&#13;"), ("\n", "&#10;"), ("\t", "&#09;")):
        if ch in value:
            value = value.replace(ch, entity)
    return value


def _cell(ref: str, value: Any) -> str | None:
    """One cell's XML as openpyxl writes it (None: no cell, for an empty value)."""
    t = type(value)
    if t is str:
        if value == "":
            return f'<c r="{ref}" t="inlineStr" />'
        stripped = value.strip()
        space = ' xml:space="preserve"' if stripped and stripped != value else ""
        return f'<c r="{ref}" t="inlineStr"><is><t{space}>{_text(value)}</t></is></c>'
    if t is bool:
        return f'<c r="{ref}" t="b"><v>{int(value)}</v></c>'
    if t is int or t is float:
        if value != value or value in (float("inf"), float("-inf")):
            return f'<c r="{ref}" t="n"><v></v></c>'
        return f'<c r="{ref}" t="n"><v>{value:.16g}</v></c>'     # openpyxl's "%.16g"
    if value is None:
        return None
    raise TypeError(f"an xlsx cell cannot hold {type(value).__name__}")


def _sheet(rows: Iterable[Sequence[Any]], width: int) -> bytes:
    """A worksheet's XML from its rows of cell values (str, int, float, bool or None)."""
    letters = [_column_letter(j) for j in range(max(width, 1))]
    body = []
    n_rows = 0
    for i, row in enumerate(rows, start=1):
        n_rows = i
        cells = [_cell(f"{letters[j]}{i}", v) for j, v in enumerate(row)]
        body.append(f'<row r="{i}">' + "".join(c for c in cells if c is not None) + "</row>")
    ref = f"A1:{letters[width - 1]}{n_rows}" if n_rows and width else "A1:A1"
    return (_SHEET_HEAD.replace("{ref}", ref) + "".join(body) + _SHEET_TAIL).encode()


def write_workbook(sheets: Sequence[tuple[str, list[list[Any]]]], *, creator: str,
                   application: str, stamp: str, date_time: tuple[int, ...]) -> bytes:
    """An xlsx file of ``(sheet name, rows)``; names checked and unique already.

    Parameters
    ----------
    sheets : sequence of (str, list of rows)
        Each row a list of cell values: str, int, float, bool or None (left empty).
    creator, application : str
        ``docProps/core.xml`` dc:creator and ``docProps/app.xml`` Application.
    stamp : str
        The created and modified date of the document, ``YYYY-MM-DDTHH:MM:SSZ``.
    date_time : tuple
        The zip entries' date and time.
    """
    n = len(sheets)
    parts: list[tuple[str, bytes]] = [
        ("docProps/app.xml", (
            '<Properties xmlns="http://schemas.openxmlformats.org/officeDocument/2006/'
            f'extended-properties"><Application>{_text(application)}</Application>'
            "<AppVersion>3.1</AppVersion></Properties>").encode()),
        ("docProps/core.xml", (
            '<cp:coreProperties xmlns:cp="http://schemas.openxmlformats.org/package/2006/'
            'metadata/core-properties" xmlns:dc="http://purl.org/dc/elements/1.1/" '
            'xmlns:dcterms="http://purl.org/dc/terms/" '
            'xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">'
            f"<dc:creator>{_text(creator)}</dc:creator>"
            f'<dcterms:created xsi:type="dcterms:W3CDTF">{stamp}</dcterms:created>'
            f'<dcterms:modified xsi:type="dcterms:W3CDTF">{stamp}</dcterms:modified>'
            "</cp:coreProperties>").encode()),
        ("xl/theme/theme1.xml", _shipped("xlsx_theme1.xml")),
    ]
    for k, (_, rows) in enumerate(sheets, start=1):
        width = max((len(r) for r in rows), default=0)
        parts.append((f"xl/worksheets/sheet{k}.xml", _sheet(rows, width)))
    parts.append(("xl/styles.xml", _shipped("xlsx_styles.xml")))
    parts.append(("_rels/.rels", (
        f'<Relationships xmlns="{_PKG_REL}"><Relationship Type="{_REL}/officeDocument" '
        'Target="xl/workbook.xml" Id="rId1" /><Relationship Type="http://schemas.'
        'openxmlformats.org/package/2006/relationships/metadata/core-properties" '
        'Target="docProps/core.xml" Id="rId2" /><Relationship Type="http://schemas.'
        'openxmlformats.org/officeDocument/2006/relationships/extended-properties" '
        'Target="docProps/app.xml" Id="rId3" /></Relationships>').encode()))
    names = "".join(f'<sheet name="{_attribute(name)}" sheetId="{k}" state="visible" '
                    f'r:id="rId{k}" />' for k, (name, _) in enumerate(sheets, start=1))
    parts.append(("xl/workbook.xml", (
        f'<workbook xmlns:r="{_REL}" xmlns="{_MAIN}"><workbookPr /><workbookProtection />'
        '<bookViews><workbookView visibility="visible" minimized="0" '
        'showHorizontalScroll="1" showVerticalScroll="1" showSheetTabs="1" tabRatio="600" '
        'firstSheet="0" activeTab="0" autoFilterDateGrouping="1" /></bookViews><sheets>'
        f'{names}</sheets><definedNames /><calcPr calcId="124519" fullCalcOnLoad="1" />'
        "</workbook>").encode()))
    rels = "".join(f'<Relationship Type="{_REL}/worksheet" Target="/xl/worksheets/sheet{k}.xml"'
                   f' Id="rId{k}" />' for k in range(1, n + 1))
    parts.append(("xl/_rels/workbook.xml.rels", (
        f'<Relationships xmlns="{_PKG_REL}">{rels}<Relationship Type="{_REL}/styles" '
        f'Target="styles.xml" Id="rId{n + 1}" /><Relationship Type="{_REL}/theme" '
        f'Target="theme/theme1.xml" Id="rId{n + 2}" /></Relationships>').encode()))
    overrides = "".join(f'<Override PartName="/xl/worksheets/sheet{k}.xml" '
                        f'ContentType="{_WORKSHEET_TYPE}" />' for k in range(1, n + 1))
    office = "application/vnd.openxmlformats-officedocument"
    parts.append(("[Content_Types].xml", (
        '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
        '<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.'
        'relationships+xml" /><Default Extension="xml" ContentType="application/xml" />'
        f'<Override PartName="/xl/styles.xml" ContentType="{office}.spreadsheetml.'
        'styles+xml" />'
        f'<Override PartName="/xl/theme/theme1.xml" ContentType="{office}.theme+xml" />'
        '<Override PartName="/docProps/core.xml" ContentType="application/vnd.'
        'openxmlformats-package.core-properties+xml" />'
        f'<Override PartName="/docProps/app.xml" ContentType="{office}.extended-'
        f'properties+xml" />{overrides}<Override PartName="/xl/workbook.xml" '
        f'ContentType="{office}.spreadsheetml.sheet.main+xml" /></Types>').encode()))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, content in parts:
            entry = zipfile.ZipInfo(name, date_time=date_time)   # type: ignore[arg-type]
            entry.compress_type = zipfile.ZIP_DEFLATED
            entry.external_attr = 0o600 << 16
            zf.writestr(entry, content)
    return out.getvalue()
