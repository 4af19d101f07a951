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
_SAMPLES_AT_ONCE = 2**15      # samples transformed together (memory: about 1.5 MB)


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
    """``sum_t x_t x_(t+k)`` for k = 0..lags (the autocovariance times n), block by block.

    The series is cut into blocks ``x_b`` of ``w >= lags`` samples, each transformed once with
    ``2 w`` points: ``X_b``. A block's products with the ``lags`` samples after it are the
    correlation of ``x_b`` with ``x_b`` followed by ``x_(b+1)``, whose transform is
    ``X_b + (-1)^f X_(b+1)`` (a shift of ``w`` at ``2 w`` points), so the sum over blocks is
    the inverse transform of ``sum |X_b|^2 + (-1)^f sum conj(X_b) X_(b+1)``: one transform a
    block, one inverse in all, and no copy of the series (cost n log lags, memory a few
    blocks).
    """
    from scipy import fft

    n = x.size
    size = fft.next_fast_len(2 * lags, real=True)
    size += size % 2
    width = size // 2                           # the block: at least lags samples
    blocks = -(-n // width)
    whole = n // width
    power = np.zeros(size // 2 + 1)
    cross = np.zeros(size // 2 + 1, dtype=complex)
    rows = max(2, _SAMPLES_AT_ONCE // width)
    last = None
    for first in range(0, blocks, rows):
        stop = min(first + rows, blocks)
        if stop <= whole:                       # whole blocks: a view of the series
            part = x[first * width:stop * width].reshape(stop - first, width)
        else:                                   # the last, partial block padded with zeros
            part = np.zeros((stop - first, width))
            part.reshape(-1)[:n - first * width] = x[first * width:]
        spec = fft.rfft(part, size, axis=1)
        power += np.einsum("ij,ij->j", spec.real, spec.real)
        power += np.einsum("ij,ij->j", spec.imag, spec.imag)
        cross += np.einsum("ij,ij->j", np.conj(spec[:-1]), spec[1:])
        if last is not None:                    # the pair across two chunks
            cross += np.conj(last) * spec[0]
        last = spec[-1]
    shift = np.ones(size // 2 + 1)
    shift[1::2] = -1.0                          # exp(-i pi f): w samples at 2 w points
    return fft.irfft(power + shift * cross, size)[:lags + 1]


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
