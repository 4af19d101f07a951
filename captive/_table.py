"""Report tables as plain columns, with the pandas DataFrame made only when someone asks for it.

A campaign report holds some twenty tables; the JSON and CSV writers need each as columns of
plain values, and a batch refit writes nothing else, so making a DataFrame of each (and reading
its columns back) was most of a refit's time. A :class:`Table` holds the columns as they were
computed (numpy arrays or lists) with what pandas would make of each (its dtype kind), and makes
the DataFrame on first request, exactly as the code that computes the table always made it.
:class:`TableMap` is a ``{name: DataFrame}`` mapping over such tables: reading an entry makes
its DataFrame; :meth:`TableMap.table` gives the plain table without making one.

The plain values follow :func:`captive._plain.column_values` as they always did from the
DataFrame: a float column's NaN and infinities are None, numbers are Python numbers,
text stays text; ``tests/test_speed.py`` checks both ways give the same reports.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np

from ._plain import to_plain

__all__ = ["Table", "TableMap", "column_kind", "plain_values"]


def column_kind(values: Sequence[Any]) -> str:
    """The dtype kind pandas gives a column made from these Python values.

    ``"b"`` (all bool), ``"i"`` (all int), ``"f"`` (numbers with at least one float, or numbers
    and None: None becomes NaN), ``"O"`` anything else (text, None alone, bool with None).
    """
    has_float = has_int = has_none = has_bool = False
    for v in values:
        t = type(v)
        if t is float or t is np.float64 or t is np.float32:
            has_float = True
        elif t is bool or t is np.bool_:
            has_bool = True
        elif t is int or t is np.int64 or t is np.int32:
            has_int = True
        elif v is None:
            has_none = True
        else:
            return "O"
    if has_bool:
        return "b" if not (has_float or has_int or has_none) else "O"
    if has_float or (has_int and has_none):
        return "f"
    if has_int:
        return "i"
    return "O"


def plain_values(values: Any, kind: str) -> list[Any]:
    """A column's values as the report writers state them (see the module docstring)."""
    if isinstance(values, np.ndarray):
        if kind == "f":
            arr = values.astype(float, copy=False)
            if np.isfinite(arr).all():
                return arr.tolist()
            return [v if v == v and v not in (math.inf, -math.inf) else None
                    for v in arr.tolist()]
        out = values.tolist()
    else:
        out = list(values)
    if kind == "f":
        return [None if v is None or v != v or v in (math.inf, -math.inf) else float(v)
                for v in out]
    if kind == "i":
        return [int(v) for v in out]
    if kind == "b":
        return [bool(v) for v in out]
    if set(map(type, out)) <= {str}:                  # (all text: a quick test, in C)
        return out
    return [to_plain(v) for v in out]


class Table:
    """A table as columns: ``{name: array or list}`` with each column's dtype kind.

    Parameters
    ----------
    columns : mapping
        Column name to values (numpy arrays, or lists of Python values), in table order.
    kinds : mapping, optional
        Column name to dtype kind (``"f"``, ``"i"``, ``"b"``, ``"O"``); by default a numpy
        array's own kind, or :func:`column_kind` of a list.
    build : callable, optional
        Makes the DataFrame (the exact construction of the code that computes the table); by
        default ``pandas.DataFrame(columns)`` with the float columns as float64.
    frame : pandas.DataFrame, optional
        The DataFrame itself, when it exists already (:meth:`from_frame`).
    """

    __slots__ = ("_build", "_frame", "columns", "kinds")

    def __init__(self, columns: Mapping[str, Any], kinds: Mapping[str, str] | None = None, *,
                 build: Callable[[], Any] | None = None, frame: Any = None) -> None:
        self.columns = dict(columns)
        given = dict(kinds or {})
        self.kinds = {name: given.get(name) or _kind_of(values)
                      for name, values in self.columns.items()}
        self._build = build
        self._frame = frame

    @classmethod
    def from_frame(cls, frame: Any) -> Table:
        """The plain table of an existing DataFrame (its columns read once, when needed)."""
        table = cls({}, frame=frame)
        table.columns = None  # type: ignore[assignment]   # read from the frame on demand
        return table

    @classmethod
    def from_rows(cls, rows: Sequence[Mapping[str, Any]], columns: Sequence[str], *,
                  kinds: Mapping[str, str] | None = None,
                  build: Callable[[], Any] | None = None) -> Table:
        """A table of row dicts (a missing key is None), as ``DataFrame(rows, columns=...)``."""
        import pandas as pd

        data = {c: [row.get(c) for row in rows] for c in columns}
        return cls(data, kinds, build=build or (lambda: pd.DataFrame(list(rows),
                                                                    columns=list(columns))))

    @classmethod
    def remade(cls, columns: Mapping[str, Any], kinds: Mapping[str, str], *,
               build: Callable[[], Any] | None = None) -> Table:
        """A table whose ``columns`` mapping makes each column when read, and keeps none (a
        huge campaign's per-run numbers, seldom read): ``kinds`` names every column's."""
        table = cls({}, build=build)
        table.columns = columns  # type: ignore[assignment]   # read through, never copied
        table.kinds = dict(kinds)
        return table

    # --- the plain view -------------------------------------------------------------------
    def _ensure_columns(self) -> None:
        if self.columns is None:
            frame = self._frame
            self.columns = {str(c): frame[c].to_numpy() for c in frame.columns}
            self.kinds = {str(c): frame[c].dtype.kind for c in frame.columns}

    @property
    def names(self) -> list[str]:
        if self.columns is None:
            return [str(c) for c in self._frame.columns]
        return list(self.columns)

    def __len__(self) -> int:
        if self.columns is None:
            return len(self._frame)
        for values in self.columns.values():
            return len(values)
        return 0

    def plain(self) -> list[list[Any]]:
        """Every column as a list of plain values (the writers' view), in order."""
        if self.columns is None:
            from ._plain import column_values

            return [column_values(self._frame[c]) for c in self._frame.columns]
        return [plain_values(v, self.kinds[n]) for n, v in self.columns.items()]

    def drop(self, names: Sequence[str]) -> Table:
        """The table without the columns ``names`` (``DataFrame.drop(columns=names)``)."""
        names = list(names)
        if self.columns is None:
            return Table.from_frame(self._frame.drop(columns=names))
        keep = {k: v for k, v in self.columns.items() if k not in names}
        return Table(keep, self.kinds, build=lambda: self.frame().drop(columns=names))

    def lists(self) -> dict[str, list[Any]]:
        """``DataFrame.to_dict(orient="list")`` of the table: Python values, NaN kept."""
        if self.columns is None:
            return self._frame.to_dict(orient="list")
        out: dict[str, list[Any]] = {}
        for name, values in self.columns.items():
            kind = self.kinds[name]
            if kind == "f":
                out[name] = _floats(values).tolist()
            elif kind == "i":
                out[name] = [int(v) for v in values]
            elif kind == "b":
                out[name] = [bool(v) for v in values]
            else:
                out[name] = values.tolist() if isinstance(values, np.ndarray) else list(values)
        return out

    def float_columns(self) -> list[str]:
        """The columns of float dtype."""
        self._ensure_columns()
        return [n for n, k in self.kinds.items() if k == "f"]

    def not_finite(self, name: str) -> np.ndarray:
        """Which values of a float column are NaN or infinite."""
        self._ensure_columns()
        return ~np.isfinite(_floats(self.columns[name]))

    def first_infinite(self, name: str) -> int | None:
        """The row of a float column's first infinite value, or None."""
        self._ensure_columns()
        values = self.columns[name]
        if isinstance(values, np.ndarray):
            inf = np.isinf(values.astype(float, copy=False))
            return int(np.argmax(inf)) if inf.any() else None
        if math.inf not in values and -math.inf not in values:    # (two scans in C)
            return None
        for i, v in enumerate(values):
            if v is not None and v in (math.inf, -math.inf):
                return i
        return None

    def column(self, name: str) -> Any:
        self._ensure_columns()
        return self.columns[name]

    # --- the DataFrame --------------------------------------------------------------------
    def frame(self) -> Any:
        """The table as a pandas DataFrame (made once)."""
        if self._frame is None:
            if self._build is not None:
                self._frame = self._build()
            else:
                import pandas as pd

                self._frame = pd.DataFrame(
                    {n: (_floats(v) if self.kinds[n] == "f" else v)
                     for n, v in self.columns.items()}, columns=list(self.columns))
        return self._frame


def _kind_of(values: Any) -> str:
    if isinstance(values, np.ndarray):
        kind = values.dtype.kind
        return "O" if kind in "OUS" else kind
    return column_kind(values)


def _floats(values: Any) -> np.ndarray:
    if isinstance(values, np.ndarray) and values.dtype.kind == "f":
        return values
    return np.array([math.nan if v is None else v for v in values], dtype=float)


class TableMap(Mapping[str, Any]):
    """``{name: DataFrame}`` over :class:`Table` objects: an entry's DataFrame is made when it
    is read; :meth:`table` gives the plain table. A DataFrame set in is wrapped as it is."""

    def __init__(self, tables: Mapping[str, Any] | None = None) -> None:
        self._tables: dict[str, Table] = {}
        for name, table in (tables or {}).items():
            self[name] = table

    def __setitem__(self, name: str, table: Any) -> None:
        self._tables[name] = table if isinstance(table, Table) else Table.from_frame(table)

    def __getitem__(self, name: str) -> Any:
        return self._tables[name].frame()

    def __iter__(self) -> Iterator[str]:
        return iter(self._tables)

    def __len__(self) -> int:
        return len(self._tables)

    def __contains__(self, name: object) -> bool:
        return name in self._tables

    def table(self, name: str) -> Table:
        """The plain table (no DataFrame made)."""
        return self._tables[name]

    def tables(self) -> dict[str, Table]:
        """``{name: Table}``."""
        return dict(self._tables)

    def update(self, other: Mapping[str, Any]) -> None:  # type: ignore[override]
        items = other.tables().items() if isinstance(other, TableMap) else other.items()
        for name, table in items:
            self[name] = table

    def get(self, name: str, default: Any = None) -> Any:
        return self[name] if name in self._tables else default

    def __repr__(self) -> str:
        return f"TableMap({', '.join(self._tables)})"


def plain_tables(tables: Mapping[str, Any]) -> dict[str, Table]:
    """``{name: Table}`` of a TableMap (as it is) or of a mapping of DataFrames (wrapped)."""
    if isinstance(tables, TableMap):
        return tables.tables()
    return {name: (t if isinstance(t, Table) else Table.from_frame(t))
            for name, t in tables.items()}
