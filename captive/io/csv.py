"""Delimited text records (CSV, semicolon, tab or whitespace separated).

Layout understood::

    # run: 12              <- comment lines: "key: value" or "key = value" become header values
    # zero FY1 = 0.0123
    Time;Speed;FY1;FY2     <- channel names (may carry units: "FY1 [kgf]")
    s;m/s;kgf;kgf          <- optional units row ([format] units_row = true)
    0.000;0.0;0.011;...

``[format]`` keys: ``delimiter`` (default: guessed from the header among ``, ; tab`` and
whitespace), ``decimal`` (``"."``), ``comment`` (``"#"``), ``units_row`` (default: a second
line holding a non-number is a units row; say true or false to be sure), ``encoding``
(``"utf-8-sig"``: UTF-8, with or without a byte-order mark).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import CaptiveError, ReadLimitError, RecordError
from .formats import RecordFormat, register_format
from .limits import check_file_size, current_limits
from .profile import Profile, load_profile
from .record import RawRecord, Sheet, split_name_unit

__all__ = ["read_csv", "read_csv_sheet"]


def read_csv(path: str | Path, profile: str | Path | Profile | None = None) -> RawRecord:
    """Read a delimited text record and apply a facility profile.

    Parameters
    ----------
    path : str or Path
    profile : str, Path, Profile or None
        See :func:`captive.io.load_profile`.

    Raises
    ------
    RecordError
        Naming the file, channel and line for anything that does not parse.
    """
    from . import read_record

    return read_record(path, load_profile(profile), kind="csv")


def _value(text: str) -> Any:
    text = text.strip()
    try:
        return float(text)
    except ValueError:
        return text


def _split(line: str, delimiter: str | None) -> list[str]:
    if delimiter is None:
        return line.split()
    return [c.strip().strip('"').strip() for c in line.split(delimiter)]


def _guess_delimiter(line: str) -> str | None:
    counts = {d: line.count(d) for d in (",", ";", "\t")}
    best = max(counts, key=lambda d: counts[d])
    return best if counts[best] > 0 else None


def read_csv_sheet(path: str | Path, profile: Profile, wanted: set[str] | None = None) -> Sheet:
    """Parse a delimited text file into a :class:`~captive.io.record.Sheet`.

    ``wanted``: the tank channel names to parse (None: all); others are skipped, which is faster.
    Reading is bounded by the file size and cell limits of :mod:`captive.io.limits`; anything
    the parser raises for a damaged file is a :class:`~captive.errors.RecordError`.
    """
    path = Path(path)
    check_file_size(path)
    try:
        sheet = _parse(path, profile, wanted)
    except (CaptiveError, KeyboardInterrupt):
        raise
    except MemoryError:
        raise ReadLimitError(f"{path}: not enough memory to parse the file") from None
    except Exception as exc:  # noqa: BLE001 - pandas and the codecs raise many kinds
        raise RecordError(f"{path}: cannot be read as delimited text: {type(exc).__name__}: "
                          f"{' '.join(str(exc).split())}") from None
    limits = current_limits()
    n_rows = max((v.size for v in sheet.columns.values()), default=0)
    if n_rows > limits.max_rows or n_rows * max(len(sheet.columns), 1) > limits.max_cells:
        raise ReadLimitError(f"{path}: {n_rows:,} rows of {len(sheet.columns)} channels, more "
                             f"than the limits of {limits.max_rows:,} rows and "
                             f"{limits.max_cells:,} cells (captive.io.limits.read_limits)")
    return sheet


def _parse(path: Path, profile: Profile, wanted: set[str] | None) -> Sheet:
    fmt = profile.fmt
    comment = fmt.get("comment", "#")
    encoding = fmt.get("encoding", "utf-8-sig")     # a byte-order mark is not a channel name
    meta: dict[str, Any] = {}
    n_comment = 0
    try:
        with path.open(encoding=encoding, newline="") as fh:
            header = None
            for line in fh:
                stripped = line.strip()
                if comment and stripped.startswith(comment):
                    n_comment += 1
                    body = stripped[len(comment):].strip()
                    for sep in (":", "="):
                        if sep in body:
                            key, _, value = body.partition(sep)
                            meta[key.strip()] = _value(value)
                            break
                    continue
                if stripped == "" and header is None:
                    n_comment += 1
                    continue
                header = line.rstrip("\r\n")
                break
            units_line = fh.readline().rstrip("\r\n")
    except FileNotFoundError:
        raise RecordError(f"{path}: no such file") from None
    except UnicodeDecodeError as exc:
        raise RecordError(f"{path}: not {encoding} text: {exc}") from None
    if header is None:
        raise RecordError(f"{path}: empty file (no header row of channel names)")
    delimiter = fmt.get("delimiter")
    if delimiter is None:
        delimiter = _guess_delimiter(header)
    elif delimiter in (" ", "whitespace"):
        delimiter = None
    names, units = [], {}
    for cell in _split(header, delimiter):
        name, unit = split_name_unit(cell)
        names.append(name)
        if unit is not None:
            units[name] = unit
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise RecordError(f"{path}: line {n_comment + 1}: channel name {dup!r} appears twice")
    skip = n_comment + 1
    units_row = fmt.get("units_row")
    if units_row is None:      # not said: a second line with a non-number in it is a units row
        units_row = any(_value(c) != "" and isinstance(_value(c), str)
                        for c in _split(units_line, delimiter))
    if units_row:
        if not units_line:
            raise RecordError(f"{path}: line {skip + 1}: expected a units row under the channel "
                              "names, found the end of the file")
        unit_cells = _split(units_line, delimiter)
        if len(unit_cells) != len(names):
            raise RecordError(f"{path}: line {skip + 1}: units row has {len(unit_cells)} "
                              f"fields, the header {len(names)}")
        for name, unit in zip(names, unit_cells, strict=True):
            units[name] = unit
        skip += 1
    # all columns are parsed: pandas' C parser is slower with a subset (usecols) than without
    usecols = names if wanted is None else [n for n in names if n in wanted]
    sep = r"\s+" if delimiter is None else delimiter
    kwargs: dict[str, Any] = dict(sep=sep, header=None, names=names, skiprows=skip,
                                  decimal=fmt.get("decimal", "."), encoding=encoding,
                                  skip_blank_lines=True, engine="c")
    frame = _parse_fast(path, kwargs, n_comment, bool(units_row), _split(header, delimiter))
    try:
        try:
            if frame is None:
                frame = pd.read_csv(path, dtype=np.float64, **kwargs)
        except (ValueError, pd.errors.ParserError):
            if len(usecols) == len(names):
                raise
            # a column we do not need may hold text: parse only the ones we need
            frame = pd.read_csv(path, dtype=np.float64, usecols=usecols, **kwargs)
    except pd.errors.EmptyDataError:
        frame = pd.DataFrame({n: np.empty(0) for n in names})
    except (ValueError, pd.errors.ParserError) as exc:
        _explain(path, kwargs, usecols, exc)
        raise  # pragma: no cover - _explain always raises
    columns = {name: frame[name].to_numpy() for name in usecols}
    first_data_line = skip + 1

    def locate(column: str, sample: int) -> str:
        return f"line {first_data_line + sample}"

    return Sheet(path=str(path), columns=columns, units=units, meta=meta, locate=locate)


def _parse_fast(path: Path, kwargs: dict[str, Any], n_comment: int, units_row: bool,
                cells: list[str]) -> pd.DataFrame | None:
    """The file parsed with its header row read by pandas too (``header=0``), or None.

    Given ``names`` (and ``header=None``), pandas copies the parsed columns into one block;
    reading the header row itself it keeps each column as parsed: the same numbers, a third
    less memory and time for a long record. Used only when pandas finds the same header
    cells; anything else (a damaged file, a header pandas reads otherwise) is left to the
    reading with ``names``, which explains what is wrong.
    """
    skip = list(range(n_comment)) + ([n_comment + 1] if units_row else [])
    try:
        frame = pd.read_csv(path, dtype=np.float64, **{**kwargs, "header": 0, "names": None,
                                                       "skiprows": skip})
    except Exception:  # noqa: BLE001 - left to the reading with names
        return None
    found = [str(c).strip().strip('"').strip() for c in frame.columns]
    if found != cells or frame.columns.has_duplicates:
        return None
    frame.columns = kwargs["names"]
    return frame


def _explain(path: Path, kwargs: dict[str, Any], usecols: list[str], exc: Exception) -> None:
    """Find the cell that did not parse as a number and raise a RecordError naming it."""
    first_data_line = kwargs["skiprows"] + 1
    if len(usecols) < len(kwargs["names"]):
        kwargs = {**kwargs, "usecols": usecols}
    try:
        text = pd.read_csv(path, dtype=str, keep_default_na=False, **kwargs)
    except (ValueError, pd.errors.ParserError) as exc2:
        raise RecordError(f"{path}: cannot be read as delimited text: "
                          f"{' '.join(str(exc2).split())}") from None
    decimal = kwargs["decimal"]
    for name in usecols:
        col = text[name]
        cleaned = col.str.replace(decimal, ".", regex=False) if decimal != "." else col
        values = pd.to_numeric(cleaned, errors="coerce")
        bad = values.isna() & (col.str.strip() != "")
        if bad.any():
            i = int(np.argmax(bad.to_numpy()))
            raise RecordError(f"{path}: channel {name!r}: line {first_data_line + i}: "
                              f"{col.iloc[i]!r} is not a number") from None
    raise RecordError(f"{path}: cannot be read as delimited text: "
                      f"{' '.join(str(exc).split())}") from None


FORMAT = register_format(RecordFormat("csv", (".csv", ".txt", ".dat"), read_csv_sheet,
                             "delimited text (comma, semicolon, tab...; decimal point or comma)"))
