"""Issue 17 (raw reduction speed and memory): the shortcuts give the numbers of the long way.

The low-pass over a window and the filter's reach equals the whole record filtered; the
zero-phase filter with fewer copies is scipy's sosfiltfilt bit for bit; a long window's series
taken one at a time give the numbers of all at once; the CSV reader's header=0 parse gives the
columns of the names= parse; the effective sample size of a long series costs transforms of a
few blocks, never one of the whole series.
"""

from __future__ import annotations

import math
import sys
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import fft
from scipy.signal import butter, sosfiltfilt

import captive.reduce as reduce_module
from captive.io import _stats, csv, read_csv
from captive.io.profile import profile_from_dict
from captive.reduce import FILTER_DECAY, filter_reach, reduce_record

sys.path.insert(0, str(Path(__file__).parent / "io"))
from _rawgen import Truth, write_csv  # noqa: E402

PROFILES = Path(__file__).resolve().parents[1] / "captive" / "profiles"


def kgf(**changes: dict) -> dict:
    data = tomllib.loads((PROFILES / "example_kgf_csv.toml").read_text())
    for section, values in changes.items():
        data.setdefault(section, {}).update(values)
    return data


def _ar1(n: int, phi: float, rng) -> np.ndarray:
    """x_t = phi x_(t-1) + e_t, written out here (scipy's lfilter), started stationary."""
    from scipy.signal import lfilter

    e = rng.standard_normal(n)
    e[0] /= math.sqrt(1 - phi * phi)
    return lfilter([1.0], [1.0, -phi], e)


# --- the zero-phase filter ----------------------------------------------------------------------

@pytest.mark.parametrize("order", [1, 2, 3, 4, 5, 8])
@pytest.mark.parametrize("cutoff", [0.002, 0.05, 0.4])
def test_zero_phase_is_sosfiltfilt_bit_for_bit(order, cutoff):
    sos = butter(order, cutoff, output="sos")
    x = 50.0 + np.cumsum(np.random.default_rng(order).standard_normal(4000))
    assert np.array_equal(reduce_module._zero_phase(sos, x.copy()), sosfiltfilt(sos, x))


def test_filter_reach_is_the_slowest_poles_decay():
    """4 Hz, order 4 at 1 kHz: the slowest analog pole has real part -2 pi 4 sin(pi / 8)
    (Butterworth poles on a circle); its digital image decays by exp(-that / fs) a sample."""
    sos = butter(4, 4.0, fs=1000.0, output="sos")
    rho = math.exp(-2 * math.pi * 4.0 * math.sin(math.pi / 8) / 1000.0)
    padlen = 3 * (2 * 2 + 1)
    expected = math.log(FILTER_DECAY) / math.log(rho) + padlen
    # the bilinear transform's prewarping moves the pole by a part in 1e4 at 4 Hz / 1 kHz
    assert filter_reach(sos) == pytest.approx(expected, rel=1e-3)


# butter(8, 0.004) warns of its numerator's conditioning (tiny b coefficients); the sections
# are what sosfiltfilt uses either way
@pytest.mark.filterwarnings("ignore::scipy.signal.BadCoefficients")
@pytest.mark.parametrize("order", [1, 2, 4, 8])
@pytest.mark.parametrize("cutoff", [0.004, 0.02, 0.2])
def test_filtered_over_the_reach_is_the_whole_record_filtered(order, cutoff):
    """Inside the window the two differ by no more than the whole record filtered differs
    from itself filtered backwards (the same zero-phase filter; a low cutoff's recursion
    amplifies rounding, up to thousands of eps at 0.004): what is left is rounding, not the
    start. With a reach of only sosfiltfilt's own padding they differ visibly."""
    rng = np.random.default_rng(order)
    n = 200_000
    x = 100.0 + np.cumsum(rng.standard_normal(n)) * 0.01 + rng.standard_normal(n)
    sos = butter(order, cutoff, output="sos")
    whole = sosfiltfilt(sos, x)
    first, stop = 90_000, 110_000
    scale = np.max(np.abs(x))

    def over(reach):
        lo, hi = max(0, first - reach), min(n, stop + reach)
        return sosfiltfilt(sos, x[lo:hi])[first - lo:stop - lo]

    reach = filter_reach(sos)
    assert reach < first                       # the test filters a part, not the record
    rounding = np.max(np.abs(sosfiltfilt(sos, x[::-1])[::-1] - whole)[first:stop])
    assert np.max(np.abs(over(reach) - whole[first:stop])) <= max(rounding, 4e-16 * scale)
    short = 3 * (2 * len(sos) + 1)
    assert np.max(np.abs(over(short) - whole[first:stop])) > 1e-9 * scale


def test_short_window_of_a_long_record_reduces_as_with_the_whole_record_filtered(
        tmp_path, monkeypatch):
    """A 20 s window in a 110 s record, 2 Hz low-pass: the run's numbers with the window
    filtered over its reach equal those with every channel filtered over the whole record
    (means to 1e-12; standard deviations, a thousandth of the values, to 1e-10)."""
    prof = profile_from_dict(kgf(window={"lowpass": 2.0}))
    path = write_csv(tmp_path / "long.csv", Truth(seed=21, t_rest=40.0, t_steady=20.0),
                     run="21")
    record = read_csv(path, prof)
    part = reduce_record(record, prof)
    monkeypatch.setattr(reduce_module, "filter_reach", lambda sos: 2**40)
    whole = reduce_record(record, prof)
    assert part.window == whole.window
    assert part.window.n_samples < 0.25 * record.n_samples
    a, b = part.statistics, whole.statistics
    assert list(a.index) == list(b.index)
    np.testing.assert_allclose(a["mean"], b["mean"], rtol=1e-12, atol=0)
    np.testing.assert_allclose(a["std"], b["std"], rtol=1e-10, atol=1e-300)
    np.testing.assert_allclose(a["n_eff"], b["n_eff"], rtol=1e-8)     # IMS sums of those
    assert part.flags == whole.flags


def test_constant_channel_is_not_filtered(tmp_path):
    """The drift angle is written constant: through the low-pass it stays its value, with
    std 0 and n_eff n (not the filter's rounding noise)."""
    prof = profile_from_dict(kgf(window={"lowpass": 2.0}))
    path = write_csv(tmp_path / "c.csv", Truth(seed=4, beta_deg=8.0), run="4")
    run = reduce_record(read_csv(path, prof), prof)
    drift = run.statistics.loc["drift_angle"]
    assert drift["mean"] == math.radians(8.0)
    assert drift["std"] == 0.0 and drift["n_eff"] == run.window.n_samples


# --- a long window: one series at a time --------------------------------------------------------

def test_long_window_series_one_at_a_time_give_the_numbers_of_all_at_once(tmp_path,
                                                                         monkeypatch):
    prof = profile_from_dict(kgf())
    path = write_csv(tmp_path / "l.csv", Truth(seed=8, t_steady=400.0, fs=200.0), run="8")
    record = read_csv(path, prof)
    alone = reduce_record(record, prof)
    assert alone.window.n_samples > reduce_module.WHOLE_SERIES_LIMIT
    monkeypatch.setattr(reduce_module, "WHOLE_SERIES_LIMIT", 10**12)     # all at once
    together = reduce_record(record, prof)
    assert alone.statistics.equals(together.statistics)
    assert pd.Series(alone.row).equals(pd.Series(together.row))


# --- the CSV reader's parse ---------------------------------------------------------------------

def test_csv_header_parse_gives_the_columns_of_the_names_parse(tmp_path, monkeypatch):
    path = write_csv(tmp_path / "h.csv", Truth(seed=3), run="3")
    prof = profile_from_dict(kgf())
    fast = csv.read_csv_sheet(path, prof)
    monkeypatch.setattr(csv, "_parse_fast", lambda *args: None)
    names = csv.read_csv_sheet(path, prof)
    assert list(fast.columns) == list(names.columns)
    for key in fast.columns:
        assert np.array_equal(fast.columns[key], names.columns[key])
    assert fast.units == names.units and fast.meta == names.meta


def test_csv_header_pandas_reads_otherwise_is_left_to_the_names_parse(tmp_path):
    """A trailing delimiter: pandas names the empty cell, the reader does not: no fast parse,
    and the file reads as before."""
    path = tmp_path / "t.csv"
    path.write_text("Time;Vcarr;\ns;mm/s;\n0.0;1.0;\n0.1;2.0;\n")
    kwargs = dict(sep=";", header=None, names=["Time", "Vcarr", ""], skiprows=2,
                  decimal=".", encoding="utf-8-sig", skip_blank_lines=True, engine="c")
    assert csv._parse_fast(path, kwargs, 0, True, ["Time", "Vcarr", ""]) is None


# --- the effective sample size: bounded cost ----------------------------------------------------

@pytest.mark.parametrize("phi", [0.5, 0.99])
def test_effective_sample_size_of_a_long_series_transforms_blocks_not_the_series(phi,
                                                                                monkeypatch):
    """2^20 samples: every transform is of a few thousand points, and all of them together
    take each sample at most a few times (one pass a lag range tried); the estimate is the
    whole-series FFT's (the coverage is tested in test_speed.py)."""
    x = _ar1(2**20, phi, np.random.default_rng(7))
    sizes: list[tuple[int, int]] = []
    real_rfft = fft.rfft

    def spy(a, n=None, axis=-1, **kw):
        a = np.asarray(a)
        sizes.append((a.shape[0] if a.ndim == 2 else 1, n or a.shape[axis]))
        return real_rfft(a, n, axis=axis, **kw)

    monkeypatch.setattr(fft, "rfft", spy)
    blocks = _stats.effective_sample_size(x)[0]
    monkeypatch.setattr(fft, "rfft", real_rfft)
    assert max(size for _, size in sizes) <= 2**15
    transformed = sum(rows * size / 2 for rows, size in sizes)    # half of each is padding
    assert transformed <= 4 * x.size
    monkeypatch.setattr(_stats, "WHOLE_SERIES_LIMIT", 10**12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        whole = _stats.effective_sample_size(x)[0]
    assert blocks == pytest.approx(whole, rel=1e-10)     # rounding of two FFT routes
