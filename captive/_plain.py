"""Plain Python values for JSON: numpy scalars to Python, NaN and inf to None."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

__all__ = ["records", "to_plain"]


def to_plain(value: Any) -> Any:
    """JSON-ready value: numpy scalars to Python, NaN and inf to None."""
    kind = type(value)
    if kind is str or kind is int or kind is bool or value is None:
        return value
    if kind is float:
        return value if value == value and value not in (math.inf, -math.inf) else None
    if isinstance(value, Mapping):
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, Sequence) and not isinstance(value, str):
        return [to_plain(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def records(frame: pd.DataFrame) -> list[dict[str, Any]]:
    """A table as a list of plain dicts (NaN as None), for JSON."""
    return [{str(k): to_plain(v) for k, v in rec.items()}
            for rec in frame.to_dict(orient="records")]
