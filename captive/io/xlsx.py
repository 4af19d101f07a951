"""Excel .xlsx records (openpyxl).

Layout understood: rows above ``[format] header_row`` (1-based, default 1; ``start_row`` is
another name for it) are header values when they hold a key in the first cell and a value in
the second; the header row names the channels (optionally with units, ``"FY1 [kgf]"``); with
``units_row = true`` the next row holds units; data follow until the first empty row.
``[format] sheet`` picks the worksheet by name or by 0-based index (default: the first).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..errors import RecordError
from .profile import Profile
from .record import RawRecord, Sheet, split_name_unit

__all__ = ["read_xlsx", "read_xlsx_sheet"]


def read_xlsx(path: str | Path, profile: str | Path | Profile | None = None) -> RawRecord:
    """Read an Excel record and apply a facility profile (see :func:`captive.io.read_record`)."""
    from . import read_record

    return read_record(path, profile, kind="xlsx")


def read_xlsx_sheet(path: str | Path, profile: Profile, wanted: set[str] | None = None) -> Sheet:
    """Parse an .xlsx worksheet into a :class:`~captive.io.record.Sheet`."""
    import openpyxl
    from openpyxl.utils import get_column_letter

    path = Path(path)
    fmt = profile.fmt
    try:
        book = openpyxl.load_workbook(path, read_only=True, data_only=True)
    except Exception as exc:  # noqa: BLE001 - openpyxl raises many kinds for a bad file
        raise RecordError(f"{path}: not a readable .xlsx workbook: {type(exc).__name__}: "
                          f"{exc}") from None
    try:
        sheet_key = fmt.get("sheet", 0)
        if isinstance(sheet_key, int):
            if not 0 <= sheet_key < len(book.sheetnames):
                raise RecordError(f"{path}: no worksheet {sheet_key} (0-based; the workbook has "
                                  f"{len(book.sheetnames)})")
            ws = book[book.sheetnames[sheet_key]]
        elif sheet_key in book.sheetnames:
            ws = book[sheet_key]
        else:
            raise RecordError(f"{path}: no worksheet {sheet_key!r} (has "
                              f"{', '.join(book.sheetnames)})")
        rows = list(ws.iter_rows(values_only=True))
    finally:
        book.close()
    header_row = int(fmt.get("header_row", fmt.get("start_row", 1)))
    if len(rows) < header_row:
        raise RecordError(f"{path}: worksheet {ws.title!r} has {len(rows)} rows, no header row "
                          f"{header_row}")
    meta: dict[str, Any] = {}
    for row in rows[: header_row - 1]:
        cells = [c for c in row if c is not None]
        if len(cells) >= 2 and isinstance(cells[0], str):
            meta[cells[0].strip().rstrip(":=").strip()] = cells[1]
    header = rows[header_row - 1]
    names: list[str] = []
    units: dict[str, str] = {}
    for j, cell in enumerate(header):
        if cell is None or str(cell).strip() == "":
            names.append(f"<empty {get_column_letter(j + 1)}>")
            continue
        name, unit = split_name_unit(str(cell))
        names.append(name)
        if unit is not None:
            units[name] = unit
    first = header_row + 1
    if fmt.get("units_row"):
        if len(rows) < first:
            raise RecordError(f"{path}: row {first}: expected a units row, found the end of the "
                              "sheet")
        for name, cell in zip(names, rows[first - 1], strict=False):
            if cell is not None:
                units[name] = str(cell)
        first += 1
    data = rows[first - 1:]
    end = next((i for i, r in enumerate(data) if all(c is None for c in r)), len(data))
    data = data[:end]
    columns: dict[str, np.ndarray] = {}
    for j, name in enumerate(names):
        if wanted is not None and name not in wanted:
            continue
        values = np.empty(len(data))
        for i, row in enumerate(data):
            cell = row[j] if j < len(row) else None
            if isinstance(cell, int | float) and not isinstance(cell, bool):
                values[i] = cell
            else:
                ref = f"{get_column_letter(j + 1)}{first + i}"
                what = "empty" if cell is None else f"{cell!r}, not a number"
                raise RecordError(f"{path}: channel {name!r}: cell {ref}: value is {what}")
        columns[name] = values
    col_of = {name: j for j, name in enumerate(names)}

    def locate(column: str, sample: int) -> str:
        j = col_of.get(column)
        letter = get_column_letter(j + 1) if j is not None else "?"
        return f"cell {letter}{first + sample}"

    return Sheet(path=str(path), columns=columns, units=units, meta=meta, locate=locate)
