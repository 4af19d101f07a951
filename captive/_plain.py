"""Plain Python values: the one place where numpy and pandas values become Python values.

- :func:`scalar`: a numpy scalar as the Python one (NaN stays NaN): for values captive keeps
  (a record's header);
- :func:`to_plain`, :func:`column_values`, :func:`records`: JSON-ready values, NaN and inf to
  None (JSON, RFC 8259, has no NaN or infinity);
- :func:`plain_with_notes` and :func:`dumps`: strict JSON, where a number that is not finite
  becomes ``null`` and its place is listed, with the reason where captive knows it, under the
  payload's ``"undefined"`` key.

Everything captive writes as JSON, CSV or xlsx goes through here.
"""

from __future__ import annotations

import json
import math
import os
import sys
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["UNDEFINED_KEY", "column_values", "display_text", "dumps", "plain_with_notes",
           "records", "scalar", "to_plain"]

UNDEFINED_KEY = "undefined"

# Why a statistic captive computes can be undefined, by its name (the last key of its place).
_REASONS = {
    "chi2_reduced": "defined for WLS fits only (weights from the runs' standard errors)",
    "aic": "no Gaussian likelihood for this fit (RLM)",
    "bic": "no Gaussian likelihood for this fit (RLM)",
    "vif": "not estimated (a fixed coefficient)",
    "max_vif": "no estimated term in this equation",
    "r2_centred": "the response is constant over the runs",
    "R": "no turning (an OTT run): the radius is infinite",
    "sample_rate": "fewer than two samples",
    **dict.fromkeys(("dof", "dof_A", "dof_eff"),
                    "infinite degrees of freedom (an uncertainty taken as exactly known, "
                    "ISO-GUM G.4.2), or undefined"),
}


def scalar(value: Any) -> Any:
    """A numpy scalar as the Python one (``np.float64(nan)`` is ``nan``); anything else as it
    is."""
    return value.item() if isinstance(value, np.generic) else value


_ATOMS = frozenset((str, int, bool, type(None)))
_FLOAT = frozenset((float,))


def to_plain(value: Any) -> Any:
    """JSON-ready value: numpy scalars to Python, NaN and inf to None."""
    kind = type(value)
    if kind is str or kind is int or kind is bool or value is None:
        return value
    if kind is float:
        return value if value == value and value not in (math.inf, -math.inf) else None
    if kind is list or kind is tuple:
        # (quick ways for the usual lists: of text, ints, bools and None, or of finite floats;
        # a sum of floats is finite only if every float is)
        types = set(map(type, value))
        if types <= _ATOMS or (types <= _FLOAT and math.isfinite(sum(value))):
            return list(value)
        return [to_plain(v) for v in value]
    if kind is dict:
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, Mapping):
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, Sequence) and not isinstance(value, str):
        return [to_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return [to_plain(v) for v in value.tolist()]
    value = scalar(value)
    if _is_missing(value):
        return None
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def column_values(column: pd.Series) -> list[Any]:
    """A table column as JSON-ready values (:func:`to_plain`; fast for numeric columns)."""
    values = column.tolist()                       # numpy scalars -> Python scalars
    kind = column.dtype.kind
    if kind == "f":
        return [None if v != v or v in (math.inf, -math.inf) else v for v in values]
    if kind in "iub":
        return values
    if set(map(type, values)) <= {str}:              # (all text: a quick test, in C)
        return values
    return [to_plain(v) for v in values]


def _is_missing(value: Any) -> bool:
    """pandas' NA or NaT (which only exist once pandas is imported: not imported for them)."""
    pd = sys.modules.get("pandas")
    return pd is not None and (value is pd.NA or value is pd.NaT)


def _why(path: str, value: float) -> str:
    what = "NaN" if value != value else ("+inf" if value > 0 else "-inf")
    reason = _REASONS.get(path.rsplit(".", 1)[-1])
    return f"{what}: {reason}" if reason else f"{what}: not a finite number"


def plain_with_notes(value: Any, path: str = "") -> tuple[Any, dict[str, str]]:
    """:func:`to_plain`, and ``{place: reason}`` for every number it turned into None.

    Places are dotted key paths (``diagnostics.Y.chi2_reduced``; list items by index).
    """
    notes: dict[str, str] = {}

    def walk(v: Any, where: str) -> Any:
        kind = type(v)
        if kind is str or kind is int or kind is bool or v is None:
            return v
        if isinstance(v, Mapping):
            return {str(k): walk(x, f"{where}.{k}" if where else str(k)) for k, x in v.items()}
        if isinstance(v, np.ndarray):
            v = v.tolist()
        if isinstance(v, Sequence) and not isinstance(v, str | bytes):
            return [walk(x, f"{where}.{i}") for i, x in enumerate(v)]
        if isinstance(v, np.generic):
            v = v.item()
        if _is_missing(v):
            notes[where] = "missing"
            return None
        if isinstance(v, float) and not math.isfinite(v):
            notes[where] = _why(where, v)
            return None
        return v

    return walk(value, path), notes


def dumps(payload: Any, **kwargs: Any) -> str:
    """Strict JSON text (RFC 8259) of ``payload``: no NaN or Infinity tokens, ever.

    Non-finite numbers become ``null``; when ``payload`` is a mapping, their places and reasons
    are listed under ``"undefined"`` (``{"diagnostics.Y.chi2_reduced": "NaN: defined for WLS
    fits only ..."}``). Other keyword arguments go to :func:`json.dumps`.
    """
    plain, notes = plain_with_notes(payload)
    if notes and isinstance(plain, dict):
        plain[UNDEFINED_KEY] = {**plain.get(UNDEFINED_KEY, {}), **notes}
    return json.dumps(plain, allow_nan=False, **kwargs)


def display_text(text: str) -> str:
    """Text that encodes as UTF-8: the undecodable bytes of a file name (which Python holds as
    lone surrogates) as backslash escapes, ``caf\\xe9`` for the Latin-1 byte 0xE9."""
    try:
        text.encode("utf-8")
        return text
    except UnicodeEncodeError:
        pass
    try:
        return os.fsencode(text).decode("utf-8", errors="backslashreplace")
    except UnicodeEncodeError:
        return text.encode("utf-8", errors="backslashreplace").decode("utf-8")


def records(frame: pd.DataFrame) -> list[dict[str, Any]]:
    """A table as a list of plain dicts (NaN as None), for JSON."""
    return [{str(k): to_plain(v) for k, v in rec.items()}
            for rec in frame.to_dict(orient="records")]
