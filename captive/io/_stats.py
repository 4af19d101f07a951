"""Effective sample size of autocorrelated samples (used for zero readings and steady windows)."""

from __future__ import annotations

import numpy as np

__all__ = ["effective_sample_size", "standard_error", "standard_errors"]


def effective_sample_size(series: np.ndarray) -> np.ndarray:
    """Effective sample size of the mean of autocorrelated samples, ``n / tau``.

    ``tau = 1 + 2 sum rho_k`` is the integrated autocorrelation time, estimated with Geyer's
    initial monotone positive sequence (sums of pairs of autocorrelations, truncated where they
    stop being positive and decreasing), from an FFT autocorrelation.

    Parameters
    ----------
    series : ndarray
        One series ``(n,)`` or several ``(m, n)``.

    Returns
    -------
    ndarray
        ``n_eff`` for each series, between 1 and n (n for a constant series).

    References
    ----------
    .. [1] C. J. Geyer, "Practical Markov chain Monte Carlo", Statistical Science 7(4), 1992.
    """
    x = np.atleast_2d(np.asarray(series, dtype=float))
    m, n = x.shape
    out = np.full(m, float(n))
    if n < 3:
        return out
    x = x - x.mean(axis=1, keepdims=True)
    # lags up to max_lag need only n + max_lag of zero padding; most sequences end early,
    # the rest are redone with every lag
    max_lag = min(n - 1, max(256, n // 8))
    tau, done = _tau(x, n, max_lag)
    if not done.all() and max_lag < n - 1:
        redo = ~done
        tau[redo], _ = _tau(x[redo], n, n - 1)
    live = np.isfinite(tau)
    out[live] = np.clip(n / np.maximum(tau[live], 1e-12), 1.0, n)
    return out


def _tau(x: np.ndarray, n: int, max_lag: int) -> tuple[np.ndarray, np.ndarray]:
    """Integrated autocorrelation time of each row from lags 0..max_lag, and whether the
    initial positive sequence ended within them (NaN for a constant row)."""
    from scipy import fft

    nfft = fft.next_fast_len(n + max_lag + 1, real=True)
    spectrum = fft.rfft(x, nfft, axis=1)
    acov = fft.irfft(spectrum.real**2 + spectrum.imag**2, nfft, axis=1)[:, :max_lag + 1]
    var = acov[:, :1]
    tau = np.full(x.shape[0], np.nan)
    live = var[:, 0] > 0
    done = np.ones(x.shape[0], dtype=bool)
    if not live.any():
        return tau, done
    rho = acov[live] / var[live]
    n_pairs = (max_lag + 1) // 2
    pairs = rho[:, 0:2 * n_pairs:2] + rho[:, 1:2 * n_pairs:2]
    positive = pairs > 0
    # initial positive sequence: up to the first non-positive pair
    ended = ~positive.all(axis=1)
    first_bad = np.where(ended, np.argmin(positive, axis=1), n_pairs)
    keep = np.arange(n_pairs)[None, :] < first_bad[:, None]
    monotone = np.minimum.accumulate(np.where(keep, pairs, 0.0), axis=1)
    tau[live] = -1.0 + 2.0 * np.where(keep, monotone, 0.0).sum(axis=1)
    done[live] = ended
    return tau, done


def standard_error(values: np.ndarray) -> float:
    """Standard error of the mean of one series, ``std / sqrt(n_eff)`` (0 for one sample)."""
    values = np.asarray(values, dtype=float)
    if values.size < 2:
        return 0.0
    return float(values.std(ddof=1) / np.sqrt(effective_sample_size(values)[0]))


def standard_errors(series: list[np.ndarray]) -> list[float]:
    """:func:`standard_error` of several series of one length, in one FFT."""
    if not series:
        return []
    block = np.vstack(series)
    if block.shape[1] < 2:
        return [0.0] * len(series)
    std = block.std(axis=1, ddof=1)
    return [float(v) for v in std / np.sqrt(effective_sample_size(block))]
