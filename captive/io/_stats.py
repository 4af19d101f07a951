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
    if n > WHOLE_SERIES_LIMIT:
        # long series: the same estimator from lag sums made block by block, each row alone
        for i in range(m):
            out[i] = _long_series(x[i])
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


#: Series longer than this (samples) get their autocovariance from lag sums made block by
#: block (cost n log L for the L lags the sequence needs, memory a few blocks) instead of one
#: FFT of the whole series (cost n log n, memory a few times the series).
WHOLE_SERIES_LIMIT = 2**16
_FIRST_LAGS = 512             # lags tried first; four times more until the sequence ends
_BLOCKS_AT_ONCE = 64          # blocks transformed together (memory: 64 x 8 L samples)


def _long_series(row: np.ndarray) -> float:
    """:func:`effective_sample_size` of one long series."""
    n = row.size
    x = row - row.mean()
    lags = _FIRST_LAGS
    while lags < n // 4:
        acov = _lag_sums(x, lags)
        tau, done = _ims_tau(acov[None, :])
        if done[0] or not np.isfinite(tau[0]):
            break
        lags *= 4
    else:                                       # the sequence runs on: every lag, as before
        tau, _ = _tau(x[None, :], n, n - 1)
    if not np.isfinite(tau[0]):
        return float(n)
    return float(np.clip(n / max(float(tau[0]), 1e-12), 1.0, n))


def _lag_sums(x: np.ndarray, lags: int) -> np.ndarray:
    """``sum_t x_t x_(t+k)`` for k = 0..lags (the autocovariance times n), from blocks of
    ``7 lags`` samples each correlated with its next ``8 lags`` (FFTs of 8 lags points)."""
    from scipy import fft

    n = x.size
    size = fft.next_fast_len(8 * lags, real=True)
    hop = size - lags                           # a block and the lags after it fit one FFT
    blocks = -(-n // hop)
    padded = np.zeros(blocks * hop + lags)
    padded[:n] = x
    out = np.zeros(lags + 1)
    for first in range(0, blocks, _BLOCKS_AT_ONCE):
        last = min(first + _BLOCKS_AT_ONCE, blocks)
        starts = np.arange(first, last) * hop
        ext = np.lib.stride_tricks.sliding_window_view(padded, hop + lags)[starts]
        head = ext[:, :hop]
        spec = fft.rfft(ext, size, axis=1)
        spec *= np.conj(fft.rfft(head, size, axis=1))
        out += fft.irfft(spec, size, axis=1)[:, :lags + 1].sum(axis=0)
    return out


def _tau(x: np.ndarray, n: int, max_lag: int) -> tuple[np.ndarray, np.ndarray]:
    """Integrated autocorrelation time of each row from lags 0..max_lag, and whether the
    initial positive sequence ended within them (NaN for a constant row)."""
    from scipy import fft

    nfft = fft.next_fast_len(n + max_lag + 1, real=True)
    spectrum = fft.rfft(x, nfft, axis=1)
    acov = fft.irfft(spectrum.real**2 + spectrum.imag**2, nfft, axis=1)[:, :max_lag + 1]
    return _ims_tau(acov)


def _ims_tau(acov: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Geyer's initial monotone sequence estimate of tau from each row's autocovariances at
    lags 0..max_lag, and whether the sequence ended within them (NaN for a constant row)."""
    max_lag = acov.shape[1] - 1
    var = acov[:, :1]
    tau = np.full(acov.shape[0], np.nan)
    live = var[:, 0] > 0
    done = np.ones(acov.shape[0], dtype=bool)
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
