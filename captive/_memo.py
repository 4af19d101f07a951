"""What several steps of one campaign's analysis derive from its runs, made once a campaign.

A campaign's runs do not change once loaded, so a value derived from them alone is kept in the
campaign's ``__dict__`` (as :func:`captive.conditions.test_conditions` keeps its result) and
handed out read-only.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any

import numpy as np

from ._lean import is_large
from .campaign import nominal_levels

__all__ = ["campaign_memo", "tested_levels", "tested_speeds"]

_KEY = "_analysis_memo"


def campaign_memo(campaign: Any, key: Hashable, make: Callable[[], np.ndarray]) -> np.ndarray:
    """``make()`` once a campaign (under ``key``), read-only; made afresh for an object
    without a ``__dict__``."""
    cache = getattr(campaign, "__dict__", None)
    if cache is None:
        return make()
    memo = cache.get(_KEY)
    if memo is None:
        memo = cache[_KEY] = {}
    found = memo.get(key)
    if found is None:
        found = make()
        found.flags.writeable = False
        if not is_large(found.size):
            memo[key] = found    # (a huge campaign's is made again: kept, it pins the heap)
    return found


def tested_levels(campaign: Any, column: str, tolerance: float) -> np.ndarray:
    """:func:`captive.campaign.nominal_levels` of a runs column (the repeat-run settings and
    the force-curve domain both group r' so), once a campaign."""
    return campaign_memo(campaign, ("nominal_levels", column, tolerance),
                         lambda: nominal_levels(campaign.column(column), tolerance))


def tested_speeds(campaign: Any) -> np.ndarray:
    """Each run's nominal speed (:func:`captive.conditions.speed_levels` of ``U`` at its
    default tolerance), once a campaign."""
    from .conditions import SPEED_TOLERANCE, speed_levels

    return campaign_memo(campaign, ("speed_levels", SPEED_TOLERANCE),
                         lambda: speed_levels(np.asarray(campaign.column("U"), dtype=float),
                                              SPEED_TOLERANCE))
