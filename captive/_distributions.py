"""Quantiles and tail probabilities of Student's t, the normal and the F distributions.

``scipy.stats.t.ppf(q, df)``, ``t.cdf(x, df)``, ``norm.ppf(q)``, ``norm.cdf(x)`` and
``f.sf(x, dfn, dfd)`` evaluate ``scipy.special.stdtrit(df, q)``, ``stdtr(df, x)``,
``ndtri(q)``, ``ndtr(x)`` and ``fdtrc(dfn, dfd, x)`` after checking their arguments. Called
here directly, with the same checks (NaN for degrees of freedom that are not positive or a
probability outside [0, 1]; an F tail of 1 below its support), they give the same numbers bit
for bit (``tests/test_speed.py`` checks it) without importing :mod:`scipy.stats` (most of a
second) or paying its argument handling (some 45 microseconds a call, many calls a fit).

References
----------
.. [1] P. Virtanen et al., "SciPy 1.0: fundamental algorithms for scientific computing in
   Python", Nature Methods 17, 261-272, 2020 (scipy.stats and scipy.special).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import special

__all__ = ["f_sf", "norm_cdf", "norm_ppf", "t_cdf", "t_ppf"]


def _out(values: np.ndarray) -> Any:
    return values[()] if values.ndim == 0 else values


def t_ppf(q: Any, df: Any) -> Any:
    """``scipy.stats.t.ppf(q, df)``: the q-quantile of Student's t with df degrees of freedom."""
    q, df = np.asarray(q, dtype=float), np.asarray(df, dtype=float)
    with np.errstate(invalid="ignore"):
        ok = (df > 0) & (q >= 0) & (q <= 1)
        inner = np.where(q == 0, -np.inf, np.where(q == 1, np.inf, special.stdtrit(df, q)))
        return _out(np.where(ok, inner, np.nan))     # (the ends of the support, as stats)


def t_cdf(x: Any, df: Any) -> Any:
    """``scipy.stats.t.cdf(x, df)``."""
    x, df = np.asarray(x, dtype=float), np.asarray(df, dtype=float)
    with np.errstate(invalid="ignore"):
        return _out(np.where(df > 0, special.stdtr(df, x), np.nan))


def norm_ppf(q: Any) -> Any:
    """``scipy.stats.norm.ppf(q)``: the q-quantile of the standard normal distribution."""
    q = np.asarray(q, dtype=float)
    with np.errstate(invalid="ignore"):
        inner = np.where(q == 0, -np.inf, np.where(q == 1, np.inf, special.ndtri(q)))
        return _out(np.where((q >= 0) & (q <= 1), inner, np.nan))


def norm_cdf(x: Any) -> Any:
    """``scipy.stats.norm.cdf(x)``."""
    return _out(special.ndtr(np.asarray(x, dtype=float)))


def f_sf(x: Any, dfn: Any, dfd: Any) -> Any:
    """``scipy.stats.f.sf(x, dfn, dfd)``: the probability that F exceeds x."""
    x, dfn, dfd = (np.asarray(a, dtype=float) for a in (x, dfn, dfd))
    with np.errstate(invalid="ignore"):
        ok = (dfn > 0) & (dfd > 0)
        inside = np.where(x > 0, special.fdtrc(dfn, dfd, np.where(x > 0, x, 1.0)), 1.0)
        return _out(np.where(ok & ~np.isnan(x), inside, np.nan))
