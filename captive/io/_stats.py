"""Effective sample size of autocorrelated samples (used for zero readings and steady windows)."""

from __future__ import annotations

import numpy as np

__all__ = ["effective_sample_size", "standard_error"]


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
    if n < 3:
        return np.full(m, float(n))
    x = x - x.mean(axis=1, keepdims=True)
    nfft = 1 << int(2 * n - 1).bit_length()
    spectrum = np.fft.rfft(x, nfft, axis=1)
    acov = np.fft.irfft(spectrum * np.conj(spectrum), nfft, axis=1)[:, :n]
    var = acov[:, :1]
    out = np.full(m, float(n))
    live = var[:, 0] > 0
    if not live.any():
        return out
    rho = acov[live] / var[live]
    n_pairs = n // 2
    pairs = rho[:, 0:2 * n_pairs:2] + rho[:, 1:2 * n_pairs:2]
    positive = pairs > 0
    # initial positive sequence: up to the first non-positive pair
    first_bad = np.where(positive.all(axis=1), n_pairs, np.argmin(positive, axis=1))
    keep = np.arange(n_pairs)[None, :] < first_bad[:, None]
    monotone = np.minimum.accumulate(np.where(keep, pairs, 0.0), axis=1)
    tau = -1.0 + 2.0 * np.where(keep, monotone, 0.0).sum(axis=1)
    out[live] = np.clip(n / np.maximum(tau, 1e-12), 1.0, n)
    return out


def standard_error(values: np.ndarray) -> float:
    """Standard error of the mean of one series, ``std / sqrt(n_eff)`` (0 for one sample)."""
    values = np.asarray(values, dtype=float)
    if values.size < 2:
        return 0.0
    return float(values.std(ddof=1) / np.sqrt(effective_sample_size(values)[0]))
