"""Raw records to steady runs: tare, units, steady window, gauges to X Y N, kinematics, flags.

The steps, in the order of the page Raw record to steady run of the documentation
(docs/methods/reduction.rst), each recorded in :attr:`SteadyRun.steps`:

1. Tare: subtract each gauge's mean zero reading (pre-run); a post-run zero checks drift.
   Calibration factor, offset, sign and unit conversion to SI (:class:`captive.io.Channel`).
2. Optional zero-phase low-pass filter (Butterworth, ``scipy.signal.sosfiltfilt``).
3. Steady window: by time, by distance travelled, or detected from the speed channel (speed
   within a tolerance of its plateau for a minimum length).
4. Gauges to forces about midship: ``Y = Y_fore + Y_aft``, ``N = Y_fore x_fore + Y_aft x_aft``;
   a balance at ``x_balance``: ``N = N_P + x_P Y``.
5. Rotating-arm kinematics at midship: from U, beta at the pivot ``x_pivot`` and r (from the
   arm radius, r = U / R, or a yaw-rate channel): ``u = U cos(beta)``,
   ``v_mid = -U sin(beta) - x_pivot r``, then ``beta_mid = atan(-v_mid / u)``, ``U_mid``.
6. Window statistics of every channel: mean, standard deviation, and the standard error of the
   mean ``s / sqrt(n_eff)`` with the effective sample size from the autocorrelation.
7. Quality flags: zero drift, carriage moving in a zero segment, speed not steady, short window,
   saturated or clipped gauge, sample-rate gaps. Flags are listed with the run and in the
   table, never dropped silently.

Rigid-body inertia is not removed here: the table holds readings, as ``runs.csv`` does, and
:meth:`captive.Campaign.from_runs` removes inertia with :mod:`captive.inertia`, the one place it
is done. Given a mass, :func:`reduce_record` also reports the fluid forces through that module.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ._log import get_logger
from ._repr import Brief
from ._warn import warn
from .conventions import drift_angle, velocities
from .errors import RecordError
from .inertia import remove_rigid_body_inertia
from .io import RawRecord, RecordWarning, find_records, load_profile, read_record
from .io._stats import WHOLE_SERIES_LIMIT, effective_sample_size
from .io.profile import Profile
from .io.units import si_factor

log = get_logger(__name__)

__all__ = [
    "Flag",
    "Reduction",
    "SteadyRun",
    "Window",
    "detect_window",
    "effective_sample_size",
    "filter_reach",
    "reduce_directory",
    "reduce_record",
    "window_statistics",
]

FLAG_CODES = {
    "zero_drift": "pre- and post-run zeros of a gauge differ by more than the tolerance",
    "zero_not_at_rest": "the carriage moves during a zero segment of the record",
    "speed_not_steady": "carriage speed varies in the window by more than the tolerance",
    "window_short": "the steady window is shorter than the minimum",
    "saturated": "a gauge reaches its full scale, or sits flat at its extreme (clipped)",
    "sample_gaps": "the time step jumps: samples are missing",
}


@dataclass(frozen=True)
class Flag:
    """A quality flag: ``code`` (a key of ``FLAG_CODES``), ``channel`` and what was seen."""

    code: str
    channel: str
    detail: str

    def __str__(self) -> str:
        return f"{self.code} ({self.channel}: {self.detail})"


@dataclass(frozen=True)
class Window:
    """The steady window of a run.

    Attributes
    ----------
    method : {"detect", "time", "distance"}
    start, end : float
        First and last sample time in the window. [s]
    first, stop : int
        Sample indices: the window is ``[first, stop)``.
    detail : str
        How it was chosen, in words.
    """

    method: str
    start: float
    end: float
    first: int
    stop: int
    detail: str

    @property
    def duration(self) -> float:
        return self.end - self.start

    @property
    def n_samples(self) -> int:
        return self.stop - self.first


@dataclass(frozen=True, repr=False)
class SteadyRun(Brief):
    """One raw record reduced to a steady run.

    Attributes
    ----------
    run : str
    test : {"OTT", "RAT"}
    path : str
    window : Window
    statistics : pandas.DataFrame
        Index: quantity (canonical channels in SI, and ``U, beta, r, X, Y, N`` at midship);
        columns ``mean, std, sem, n, n_eff, unit, sem_window, sem_zero``: ``sem_window`` is the
        window's ``std / sqrt(n_eff)``, ``sem_zero`` what the zero reading adds, ``sem`` both
        in quadrature.
    flags : tuple of Flag
    steps : tuple of str
        Every step taken, in words with numbers.
    row : dict
        The run as a row of the reduced table (see :func:`reduce_directory`).
    """

    run: str
    test: str
    path: str
    window: Window
    statistics: pd.DataFrame = field(repr=False)
    flags: tuple[Flag, ...]
    steps: tuple[str, ...] = field(repr=False)
    row: Mapping[str, Any] = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        """Plain values (``json.dumps`` works)."""
        stats = {q: {k: (v if isinstance(v, str) else float(v)) for k, v in r.items()}
                 for q, r in self.statistics.to_dict(orient="index").items()}
        return {"run": self.run, "test": self.test, "path": self.path,
                "window": {"method": self.window.method, "start": self.window.start,
                           "end": self.window.end, "n_samples": self.window.n_samples,
                           "detail": self.window.detail},
                "flags": [{"code": f.code, "channel": f.channel, "detail": f.detail}
                          for f in self.flags],
                "steps": list(self.steps), "statistics": stats}


@dataclass(frozen=True, repr=False)
class Reduction(Brief):
    """A folder of raw records reduced to steady runs.

    Attributes
    ----------
    runs : tuple of SteadyRun
    table : pandas.DataFrame
        One row a run, in ``runs.csv`` layout plus standard errors and provenance (see
        :func:`reduce_directory`).
    profile : str
    source : str
    skipped : tuple of (str, str)
        ``(file, error)`` of each record left out with ``skip_bad=True``.
    pmm_records : tuple of RawRecord
        Records of oscillatory (PMM) tests, not reduced here: :mod:`captive.pmm` reduces them.
    """

    runs: tuple[SteadyRun, ...]
    table: pd.DataFrame = field(repr=False)
    profile: str
    source: str
    skipped: tuple[tuple[str, str], ...] = ()
    pmm_records: tuple[RawRecord, ...] = field(default=(), repr=False)

    @property
    def flagged(self) -> tuple[SteadyRun, ...]:
        return tuple(r for r in self.runs if r.flags)

    def to_dict(self) -> dict[str, Any]:
        return {"source": self.source, "profile": self.profile, "flag_codes": FLAG_CODES,
                "runs": [r.to_dict() for r in self.runs],
                "skipped": [{"file": f, "error": e} for f, e in self.skipped]}


# --- statistics ---------------------------------------------------------------------------------

def window_statistics(series: Mapping[str, np.ndarray], window: Window,
                      units: Mapping[str, str] | None = None) -> pd.DataFrame:
    """Mean, standard deviation and standard error of each series over a window.

    The standard error is ``std / sqrt(n_eff)`` with :func:`effective_sample_size`.
    A constant quantity (a header value) has std 0 and standard error 0.

    Returns
    -------
    pandas.DataFrame
        Index: the series' names; columns ``mean, std, sem, n, n_eff, unit``.
    """
    names, mean, std, n_eff = _statistics(series, window)
    return pd.DataFrame({"mean": mean, "std": std, "sem": std / np.sqrt(n_eff),
                         "n": window.n_samples, "n_eff": n_eff,
                         "unit": [(units or {}).get(k, "") for k in names]}, index=names)


def _statistics(series: Mapping[str, np.ndarray], window: Window
                ) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray]:
    """Names, means, standard deviations and effective sample sizes over the window."""
    sl = slice(window.first, window.stop)
    n = window.n_samples
    names = list(series)
    mean = np.empty(len(names))
    std = np.zeros(len(names))
    n_eff = np.full(len(names), float(n))
    varying: list[int] = []
    alias: dict[int, int] = {}
    first_of: dict[int, int] = {}           # the same array under two names (X is surge...)
    for i, name in enumerate(names):
        values = np.asarray(series[name], dtype=float)
        j = first_of.setdefault(id(values), i)
        if j != i:
            mean[i], std[i] = mean[j], std[j]
            alias[i] = j
            continue
        if values.size == 1:
            mean[i] = values[0]
            continue
        window_values = values[sl]
        if _constant(window_values):                         # constant: no rounding noise
            mean[i] = window_values[0]
            continue
        mean[i] = window_values.mean()
        std[i] = window_values.std(ddof=1) if n > 1 else 0.0
        varying.append(i)
    # one FFT for all varying series, each distinct series once (X is the surge gauge...)
    distinct: list[int] = []
    same_as: dict[int, int] = {}
    for i in varying:
        a = np.asarray(series[names[i]])
        for j in distinct:
            b = np.asarray(series[names[j]])
            if a is b or (mean[i] == mean[j] and std[i] == std[j]
                          and np.array_equal(a[sl], b[sl])):
                same_as[i] = j
                break
        else:
            distinct.append(i)
    if distinct and n > WHOLE_SERIES_LIMIT:        # long windows: a series at a time
        for i in distinct:
            n_eff[i] = effective_sample_size(np.asarray(series[names[i]], dtype=float)[sl])[0]
    elif distinct:
        block = np.vstack([np.asarray(series[names[i]], dtype=float)[sl] for i in distinct])
        n_eff[distinct] = effective_sample_size(block)
    for i, j in same_as.items():
        n_eff[i] = n_eff[j]
    for i, j in alias.items():
        n_eff[i] = n_eff[j]
    return names, mean, std, n_eff


def _constant(values: np.ndarray) -> bool:
    """All values equal (the first few samples settle most series)."""
    head = values[:64]
    if not (head == head[0]).all():
        return False
    return bool(values.max() == values.min())


# --- the steady window ----------------------------------------------------------------------------

def _moving_average(values: np.ndarray, k: int) -> np.ndarray:
    """Centred moving average over k samples, the ends padded with the end values."""
    if k <= 1:
        return values
    padded = np.pad(values, (k // 2 + 1, k - 1 - k // 2), mode="edge")
    total = np.cumsum(padded)
    return (total[k:] - total[:-k]) / k


def _longest_run(mask: np.ndarray) -> tuple[int, int]:
    """``[first, stop)`` of the longest run of True in ``mask`` (``(0, 0)`` if none)."""
    if not mask.any():
        return 0, 0
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    i = int(np.argmax(stops - starts))
    return int(starts[i]), int(stops[i])


def detect_window(time: np.ndarray, speed: np.ndarray, *, tolerance: float = 0.01,
                  min_duration: float = 5.0, smoothing: float = 0.5, trim: float = 0.0,
                  source: str = "record", dt: float | None = None) -> Window:
    """The longest stretch where the (smoothed) speed stays within a tolerance of its plateau.

    Parameters
    ----------
    time : ndarray
        [s]
    speed : ndarray
        Carriage speed. [m/s]
    tolerance : float
        Allowed deviation from the plateau, as a fraction of it.
    min_duration : float
        Shortest stretch accepted as steady. [s]
    smoothing : float
        Length of the moving average applied to the speed before the test. [s]
    trim : float
        Dropped from each end of the detected stretch. [s]
    source : str
        Names the record in errors.
    dt : float, optional
        The median time step, when the caller has it (default: from ``time``). [s]

    Raises
    ------
    RecordError
        When the carriage never moves, or no stretch of at least ``min_duration`` is steady.
    """
    if dt is None:
        dt = _median_step(time)
    width = smoothing / dt
    if not width <= time.size:          # a moving average longer than the record means nothing
        raise RecordError(f"{source}: [window] smoothing = {smoothing:g} s is longer than the "
                          f"record ({time.size} samples of {dt:.4g} s)")
    n_trim = int(round(trim / dt)) if trim / dt < time.size else time.size
    smooth = _moving_average(np.asarray(speed, dtype=float), max(1, round(width)))
    peak = float(np.max(np.abs(smooth)))
    if not peak > 0:
        raise RecordError(f"{source}: channel speed: empty window: the carriage never moves "
                          "(speed is 0 throughout)")
    moving = np.abs(smooth) >= 0.5 * peak
    plateau = float(np.median(smooth[moving]))
    first, stop = _longest_run(np.abs(smooth - plateau) <= tolerance * abs(plateau))
    if stop > first:        # refine the plateau on the stretch found, once
        plateau = float(np.median(smooth[first:stop]))
        first, stop = _longest_run(np.abs(smooth - plateau) <= tolerance * abs(plateau))
    first, stop = first + n_trim, stop - n_trim
    duration = (time[stop - 1] - time[first]) if stop - first >= 2 else 0.0
    if stop - first < 2 or duration < min_duration:
        raise RecordError(
            f"{source}: channel speed: empty window: no stretch of {min_duration:g} s with speed "
            f"within {100 * tolerance:g} % of its plateau {plateau:.4g} m/s (longest: "
            f"{max(duration, 0.0):.3g} s after trimming {trim:g} s each end)")
    detail = (f"detected from speed: within {100 * tolerance:g} % of plateau {plateau:.5g} m/s "
              f"(moving average {smoothing:g} s), trimmed {trim:g} s each end")
    return Window("detect", float(time[first]), float(time[stop - 1]), first, stop, detail)


def _range_window(values: np.ndarray, start: float, end: float, method: str, unit: str,
                  source: str, time: np.ndarray) -> Window:
    top = values[-1]
    stop_value = end if end >= 0 else top + end
    mask = (values >= start) & (values <= stop_value)
    first, stop = _longest_run(mask)
    what = "time" if method == "time" else "distance travelled"
    if stop - first < 2:
        raise RecordError(f"{source}: channel {'time' if method == 'time' else 'speed'}: empty "
                          f"window: {what} {start:g} to {stop_value:g} {unit} holds "
                          f"{stop - first} sample(s) (the record spans 0 to {top:.4g} {unit})")
    detail = f"by {what}: {start:g} to {stop_value:g} {unit} from the record's start"
    return Window(method, float(time[first]), float(time[stop - 1]), first, stop, detail)


# --- reduction of one record ----------------------------------------------------------------

def _median_step(time: np.ndarray, step: np.ndarray | None = None) -> float:
    """The median time step. [s]"""
    return float(np.median(np.diff(time) if step is None else step))


def _lowpass_sos(cutoff: float, order: int, fs: float, n: int, where: str) -> np.ndarray:
    """The Butterworth sections of the profile's low-pass, checked against a record of ``n``
    samples."""
    from scipy.signal import butter

    if not 0 < cutoff < fs / 2:
        raise RecordError(f"{where}: [window] lowpass = {cutoff:g} Hz must be between 0 and the "
                          f"Nyquist frequency {fs / 2:g} Hz")
    n_sections = (order + 1) // 2
    padlen = 3 * (2 * n_sections + 1)           # what sosfiltfilt pads each end with
    if n <= padlen:
        raise RecordError(f"{where}: [window] lowpass_order = {order} needs a record of more "
                          f"than {padlen} samples to filter forwards and backwards (it has "
                          f"{n})")
    return butter(order, cutoff, fs=fs, output="sos")


def _lowpass(values: np.ndarray, cutoff: float, order: int, fs: float, where: str) -> np.ndarray:
    sos = _lowpass_sos(cutoff, order, fs, values.shape[-1], where)
    return _zero_phase(sos, values)


def _zero_phase(sos: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``scipy.signal.sosfiltfilt(sos, values)`` of one series (odd extension of its default
    length), step for step the same numbers, with two copies of the series alive at a time
    instead of four: each intermediate is let go as soon as the next is made (``values`` too,
    when the caller holds no other reference to it)."""
    from scipy.signal import sosfilt, sosfilt_zi

    ntaps = 2 * len(sos) + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    edge = 3 * ntaps
    ext = np.concatenate((2 * values[:1] - values[edge:0:-1], values,
                          2 * values[-1:] - values[-2:-(edge + 2):-1]))
    del values
    zi = sosfilt_zi(sos)
    forward, _ = sosfilt(sos, ext, zi=zi * ext[:1])
    del ext
    backward, _ = sosfilt(sos, forward[::-1], zi=zi * forward[-1:])
    del forward
    return backward[::-1][edge:-edge]


#: How far the zero-phase filter's memory reaches, as the factor its slowest mode has decayed
#: by (see :func:`filter_reach`).
FILTER_DECAY = 1e-24


def filter_reach(sos: np.ndarray, decay: float = FILTER_DECAY) -> int:
    """Samples beyond which a sample no longer moves the zero-phase filter's output.

    A section's response to a sample decays as ``|p|^k`` after ``k`` samples, ``p`` its
    slowest pole; sosfiltfilt runs the sections forwards and then backwards, so the output at
    a sample depends on samples ``k`` away on either side only through ``|p|^k``. Filtered
    over a stretch reaching ``k`` samples beyond a window on each side, with ``|p|^k <=
    decay``, the window's values are those of the whole record filtered to ``decay`` times the
    record's values (plus the odd extension sosfiltfilt adds at each end, its ``padlen``).

    Parameters
    ----------
    sos : ndarray
        Second-order sections (``scipy.signal.butter(..., output="sos")``).
    decay : float
        Relative size of what is left of the farthest sample's effect.

    Returns
    -------
    int
        ``ceil(log(decay) / log(max |p|)) + padlen``.

    References
    ----------
    .. [1] A. V. Oppenheim, R. W. Schafer, *Discrete-Time Signal Processing*, 3rd ed.,
       Pearson, 2010, sec. 3.4 (the inverse z-transform of a rational system: a sum of
       ``p^k`` terms) and sec. 5.1.
    """
    from scipy.signal import sos2zpk

    _, poles, _ = sos2zpk(sos)
    rho = float(np.max(np.abs(poles))) if poles.size else 0.0
    padlen = 3 * (2 * len(sos) + 1)
    if rho <= 0.0:
        return padlen
    if rho >= 1.0:                              # not a stable filter: its memory is endless
        return 2**62
    return int(math.ceil(math.log(decay) / math.log(rho))) + padlen


def reduce_record(record: RawRecord, profile: str | Path | Profile | None = None, *,
                  length: float | None = None, mass: float | None = None,
                  x_g: float | None = None) -> SteadyRun:
    """Reduce one raw record to a steady run.

    Parameters
    ----------
    record : RawRecord
    profile : str, Path, Profile or None
        Supplies the window, filter and quality settings (default: the profile the record was
        read with).
    length : float, optional
        Length between perpendiculars L, for r' = r L / U. [m]
    mass, x_g : float, optional
        Turning mass [kg] and centre of gravity from midship [m]; when given (with ``length``),
        the row also carries the fluid forces ``X_H, Y_H, N_H`` from :mod:`captive.inertia`.

    Returns
    -------
    SteadyRun

    Raises
    ------
    RecordError
        For a record without the channels a reduction needs, an empty window, or a filter that
        cannot be applied; the message names the file and channel.
    """
    prof = load_profile(profile if profile is not None else record.profile)
    src = record.path
    if "speed" not in record.channels:
        raise RecordError(f"{src}: channel speed: the record has no carriage speed (profile "
                          f"{prof.path} maps {', '.join(record.channels) or 'nothing'})")
    time = record.time
    step = np.diff(time)
    dt = _median_step(time, step)
    # the channels the window and the checks read over the whole record; the others are
    # calibrated (and filtered) over the window only, with the filter's reach either side
    whole = {"speed", "position"} if prof.window["method"] == "distance" else {"speed"}
    si, units, fs, steps, flags, later = _calibrate(record, prof, dt, whole)

    # 4. the steady window; the quality flags (8.) and the arm's checks over the whole record
    speed = np.broadcast_to(si["speed"], time.shape)
    window = _window(record, prof, time, speed, si, dt)
    steps.append(f"window: {window.detail}; {window.start:.6g} to {window.end:.6g} s, "
                 f"{window.n_samples} samples")
    flags.extend(_quality(record, prof, window, speed, time, step, dt))
    del step
    turning = _turning(record, lambda name: si[name] if name in si else later(name, 0,
                                                                              time.size))
    # from here on, every series is the window's (a constant channel: its one value)
    local_window = Window(window.method, window.start, window.end, 0, window.n_samples,
                          window.detail)
    # a long window's series are taken one at a time (as 7. does), each let go when no force
    # or kinematic quantity is made of it: memory for a few series, not all of them
    long = window.n_samples > WHOLE_SERIES_LIMIT
    local: dict[str, np.ndarray] = {}
    alone: dict[str, tuple[float, float, float]] = {}
    series = None
    for name in record.channels:
        if name not in si:
            series = later(name, window.first, window.stop)
        else:
            series = si[name] if si[name].size == 1 else si[name][window.first:window.stop]
        if long:
            alone[name] = _one_series(name, series, local_window)
        if not long or name in _FORCES_AND_KINEMATICS:
            local[name] = series
    del series

    # 5. gauges to forces about midship
    derived, gauge_steps = _forces(record, local)
    steps.extend(gauge_steps)

    # 6. kinematics at midship
    test, kin, kin_steps = _kinematics(record, local, (window.n_samples,), turning)
    derived.update(kin)
    steps.extend(kin_steps)

    # 7. statistics
    if long:
        channel_of = {id(v): q for q, v in local.items()}
        kept = {id(v) for v in derived.values()}
        local = {q: v for q, v in local.items() if id(v) in kept}     # the yaw moment of N...
        for q, v in derived.items():
            alone[q] = (alone[channel_of[id(v)]] if id(v) in channel_of     # X is surge...
                        else _one_series(q, v, local_window))
        names = list(alone)
        mean, std, n_eff = (np.array([alone[q][c] for q in names]) for c in range(3))
    else:
        names, mean, std, n_eff = _statistics({**local, **derived}, local_window)
    sem_window = std / np.sqrt(n_eff)
    steps.append("statistics: mean, std (ddof 1), standard error std/sqrt(n_eff), n_eff from "
                 "the autocorrelation (Geyer initial monotone sequence)")
    # the zero readings' own uncertainty adds to the window's, in quadrature
    tare = _tare_errors(record, derived)
    sem_zero = np.array([tare.get(q, 0.0) for q in names])
    sem = np.hypot(sem_window, sem_zero)
    if tare:
        steps.append("standard errors include the zero readings' standard errors (in "
                     "quadrature; gauges independent)")
    all_units = {**units, "U": "m/s", "beta": "rad", "r": "rad/s", "X": "N", "Y": "N",
                 "N": "N m"}
    stats = pd.DataFrame({"mean": mean, "std": std, "sem": sem, "n": window.n_samples,
                          "n_eff": n_eff, "unit": [all_units.get(q, "") for q in names],
                          "sem_window": sem_window, "sem_zero": sem_zero}, index=names)

    values = {q: (mean[i], sem[i], std[i], n_eff[i]) for i, q in enumerate(names)}
    row = _row(record, test, window, values, flags, length, mass, x_g, steps)
    return SteadyRun(run=record.run, test=test, path=src, window=window, statistics=stats,
                     flags=tuple(flags), steps=tuple(steps), row=row)


def _one_series(name: str, values: np.ndarray, window: Window) -> tuple[float, float, float]:
    """Mean, standard deviation and effective sample size of one series over the window."""
    _, mean, std, n_eff = _statistics({name: values}, window)
    return float(mean[0]), float(std[0]), float(n_eff[0])


#: The channels the forces (5.) and the kinematics (6.) are made of.
_FORCES_AND_KINEMATICS = frozenset({"surge", "sway", "sway_fore", "sway_aft", "yaw_moment",
                                    "speed", "drift_angle", "radius", "yaw_rate"})


def calibrate(record: RawRecord, prof: Profile
              ) -> tuple[dict[str, np.ndarray], dict[str, str], float, list[str], list[Flag]]:
    """Steps 1-3 of a reduction: tare, calibration to SI, zero drift, optional low-pass.

    Returns the channels in SI, their SI units, the sample rate [Hz], the steps taken and the
    zero-drift flags. Shared by :func:`reduce_record` and the oscillatory tests
    (:mod:`captive.pmm`).
    """
    si, units, fs, steps, flags, _ = _calibrate(record, prof, _median_step(record.time), None)
    return si, units, fs, steps, flags


def _calibrate(record: RawRecord, prof: Profile, dt: float, whole: set[str] | None
               ) -> tuple[dict[str, np.ndarray], dict[str, str], float, list[str], list[Flag],
                          Any]:
    """:func:`calibrate` of the channels in ``whole`` (None: all) over the whole record.

    Every channel has its steps (the same words as when all are calibrated) and its zero-drift
    check; the other channels are left to ``later(name, first, stop)``, which calibrates one
    over samples ``[first, stop)`` and low-passes it over those and the filter's reach
    (:func:`filter_reach`) either side: the values the whole record filtered has there, to
    :data:`FILTER_DECAY` of the record's values. A constant channel is not filtered (the
    filter passes a constant unchanged, to rounding); ``later`` gives its one value.
    """
    src = record.path
    steps: list[str] = [f"read {src}: {record.n_samples} samples, "
                        f"{record.time[-1] - record.time[0]:.6g} s; profile {prof.name}"]
    flags: list[Flag] = []
    win, qual = prof.window, prof.quality
    time = record.time
    fs = float(1.0 / dt)
    steps[0] += f"; {fs:.6g} Hz"

    # 1. tare and calibration, in SI
    zero_values = record.zero.values if record.zero is not None else {}
    zeros: dict[str, float] = {}
    varying: set[str] = set()
    si: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}
    for name, ch in record.channels.items():
        raw = ch.values
        zero = zero_values.get(name, 0.0) if ch.tare else 0.0
        if ch.tare and not ch.constant:
            if record.zero is None:
                steps.append(f"tare {name} ({ch.source}): none (profile [zero] source = "
                             f"{prof.zero['source']!r})")
            else:
                steps.append(f"tare {name} ({ch.source}): zero {zero:.6g} raw from "
                             f"{record.zero.kind} {record.zero.where}")
        factor = si_factor(ch.unit)
        cal = f"sign {ch.sign:+g}, scale {ch.scale:g}, offset {ch.offset:g} {ch.unit}"
        steps.append(f"units {name}: {cal}; {ch.unit} x {factor:.6g} -> {ch.si_unit}")
        zeros[name] = zero
        units[name] = ch.si_unit
        if ch.constant or whole is None or name in whole:
            si[name] = ch.si(raw, zero)
        if not ch.constant and not _constant(raw):
            varying.add(name)

    # 2. zero drift between pre- and post-run zeros
    if record.zero is not None and record.post_zero is not None:
        for name, pre in record.zero.values.items():
            post = record.post_zero.values.get(name)
            if post is None:
                continue
            ch = record.channels[name]
            drift = ch.si_difference(post - pre)
            if ch.full_scale is not None:
                limit = qual["zero_drift"] * ch.full_scale * si_factor(ch.unit)
                basis = f"{100 * qual['zero_drift']:g} % of full scale"
            else:
                # calibration is monotone: the record's peak is at a raw extreme
                raw = ch.values
                peak = ch.si(np.array([raw.min(), raw.max()]), zeros[name])
                limit = qual["zero_drift"] * float(np.max(np.abs(peak)))
                basis = f"{100 * qual['zero_drift']:g} % of the record's peak"
            steps.append(f"zero drift {name}: {drift:+.4g} {ch.si_unit} (post - pre; "
                         f"limit {limit:.4g}, {basis})")
            if abs(drift) > limit:
                flags.append(Flag("zero_drift", name, f"post - pre = {drift:+.4g} "
                                  f"{ch.si_unit}, more than {basis} ({limit:.4g})"))

    # 3. optional low-pass filter
    sos = None
    reach = 0
    if "lowpass" in win:
        order = int(win["lowpass_order"])
        names = [n for n, ch in record.channels.items() if not ch.constant]
        if names:
            sos = _lowpass_sos(float(win["lowpass"]), order, fs, time.size, src)
            reach = filter_reach(sos)
        for n in names:           # a channel at a time (the same numbers as all at once)
            if n in si and n in varying:
                si[n] = _lowpass(si[n], float(win["lowpass"]), order, fs, src)
        steps.append(f"low-pass: Butterworth order {order}, {win['lowpass']:g} Hz, zero phase "
                     f"(sosfiltfilt) on {', '.join(names)}")

    def later(name: str, first: int, stop: int) -> np.ndarray:
        ch = record.channels[name]
        if name not in varying:                 # a constant: its one value
            return ch.si(ch.values[first:first + 1], zeros[name])
        if sos is None:
            return ch.si(ch.values[first:stop], zeros[name])
        lo, hi = max(0, first - reach), min(time.size, stop + reach)
        return _zero_phase(sos, ch.si(ch.values[lo:hi], zeros[name]))[first - lo:stop - lo]

    return si, units, fs, steps, flags, later


def _tare_errors(record: RawRecord, derived: Mapping[str, np.ndarray]) -> dict[str, float]:
    """Standard error [SI] that the zero reading adds to each tared channel and to X, Y, N."""
    if record.zero is None or not record.zero.sems:
        return {}
    out = {name: abs(record.channels[name].si_difference(sem))
           for name, sem in record.zero.sems.items()}
    geo = record.geometry
    if "surge" in out:
        out["X"] = out["surge"]
    if "sway_fore" in out and "sway_aft" in out:
        f, a = out["sway_fore"], out["sway_aft"]
        out["Y"] = math.hypot(f, a)
        out["N"] = math.hypot(f * geo["x_sway_fore"], a * geo["x_sway_aft"])
    elif "sway" in out:
        out["Y"] = out["sway"]
        out["N"] = math.hypot(out.get("yaw_moment", 0.0), geo.get("x_balance", 0.0) * out["sway"])
    return {k: v for k, v in out.items() if k in derived or k in record.channels}


def _window(record: RawRecord, prof: Profile, time: np.ndarray, speed: np.ndarray,
            si: Mapping[str, np.ndarray], dt: float | None = None) -> Window:
    win = prof.window
    src = record.path
    method = win["method"]
    if method == "detect":
        return detect_window(time, speed, tolerance=win["tolerance"],
                             min_duration=win["min_duration"], smoothing=win["smoothing"],
                             trim=win["trim"], source=src, dt=dt)
    if method == "time":
        return _range_window(time - time[0], win["start"], win["end"], "time", "s", src, time)
    if "position" in si and si["position"].size > 1:
        distance = np.abs(si["position"] - si["position"][0])
    else:
        step = 0.5 * (speed[1:] + speed[:-1]) * np.diff(time)
        distance = np.concatenate(([0.0], np.cumsum(np.abs(step))))
    return _range_window(distance, win["start"], win["end"], "distance", "m", src, time)


def _forces(record: RawRecord, si: Mapping[str, np.ndarray]
            ) -> tuple[dict[str, np.ndarray], list[str]]:
    src, geo = record.path, record.geometry
    out: dict[str, np.ndarray] = {}
    steps: list[str] = []
    if "surge" in si:
        out["X"] = si["surge"]
        steps.append("X = surge gauge")
    has_pair = "sway_fore" in si or "sway_aft" in si
    has_balance = "sway" in si
    if has_pair and has_balance:
        raise RecordError(f"{src}: the profile maps both sway gauges (sway_fore, sway_aft) and a "
                          "balance (sway): use one or the other")
    if has_pair:
        for name, key in (("sway_fore", "x_sway_fore"), ("sway_aft", "x_sway_aft")):
            if name not in si:
                raise RecordError(f"{src}: channel {name}: a fore and aft pair needs both gauges")
            if key not in geo:
                raise RecordError(f"{src}: channel {name}: its position [geometry] {key} from "
                                  "midship is not given")
        xf, xa = geo["x_sway_fore"], geo["x_sway_aft"]
        out["Y"] = si["sway_fore"] + si["sway_aft"]
        out["N"] = si["sway_fore"] * xf + si["sway_aft"] * xa
        steps.append(f"Y = sway_fore + sway_aft; N = sway_fore * ({xf:g} m) + sway_aft * "
                     f"({xa:g} m) about midship")
    elif has_balance:
        out["Y"] = si["sway"]
        if "yaw_moment" not in si:
            raise RecordError(f"{src}: channel yaw_moment: a Y/N balance needs its yaw moment")
        x_p = geo.get("x_balance", 0.0)
        out["N"] = si["yaw_moment"] + x_p * si["sway"]
        steps.append(f"Y = balance sway; N = N_P + x_P Y with x_P = {x_p:g} m (balance "
                     "reference point to midship)")
    else:
        raise RecordError(f"{src}: channel sway: the record has no sway gauges (sway_fore and "
                          "sway_aft) and no balance (sway, yaw_moment)")
    if "X" not in out:
        raise RecordError(f"{src}: channel surge: the record has no surge gauge")
    return out, steps


def _turning(record: RawRecord, full: Any) -> tuple[bool, bool]:
    """Over the whole record: is the arm radius 0 anywhere, and does the model turn anywhere
    (r not 0)? ``full(name)``: a channel in SI over the whole record."""
    if record.test == "OTT":
        return False, False
    if "yaw_rate" in record.channels:
        return False, bool(np.any(full("yaw_rate") != 0))
    if "radius" in record.channels:
        radius = full("radius")
        if np.any(radius == 0):
            return True, True
        return False, bool(np.any(full("speed") / radius != 0))
    return False, False


def _kinematics(record: RawRecord, si: Mapping[str, np.ndarray], shape: tuple[int, ...],
                turning: tuple[bool, bool] | None = None
                ) -> tuple[str, dict[str, np.ndarray], list[str]]:
    """U, beta and r at midship from ``si``; ``turning``: :func:`_turning` of the whole record
    when ``si`` holds only a window (default: from ``si``)."""
    src = record.path
    speed_p = si["speed"]
    beta_p = si["drift_angle"] if "drift_angle" in si else None
    if beta_p is None:
        raise RecordError(f"{src}: channel drift_angle: no drift angle (a channel, a header "
                          "value or a constant)")
    declared = record.test
    steps: list[str] = []
    r: np.ndarray | None = None
    if declared != "OTT":
        if "yaw_rate" in si:
            r = si["yaw_rate"]
            steps.append("r from the yaw-rate channel")
        elif "radius" in si:
            radius = si["radius"]
            if np.any(radius == 0) if turning is None else turning[0]:
                raise RecordError(f"{src}: channel radius: arm radius 0")
            r = speed_p / radius
            steps.append("r = U / R at the pivot (arm radius signed, > 0 to starboard)")
    if r is None:
        if declared == "RAT":
            raise RecordError(f"{src}: channel radius: a RAT record needs the arm radius or the "
                              "yaw rate")
        test = "OTT"
        r = np.zeros(1)
    else:
        turns = np.any(np.asarray(r) != 0) if turning is None else turning[1]
        test = "RAT" if declared == "RAT" or turns else "OTT"
    x_p = float(record.geometry.get("x_pivot", 0.0))
    if test == "OTT":               # r = 0: every point of the hull moves alike
        speed, beta = speed_p, beta_p
    else:
        u, v_p = velocities(speed_p, beta_p)
        v = v_p - x_p * r
        speed = np.hypot(u, v)
        beta = drift_angle(u, v)
    if test == "RAT" and x_p != 0:
        steps.append(f"kinematics: drift angle set at the pivot x = {x_p:g} m: u = U cos(beta), "
                     "v_mid = -U sin(beta) - x_pivot r, beta_mid = atan(-v_mid/u), U_mid = "
                     "|(u, v_mid)|")
    else:
        steps.append("kinematics: U and beta at midship as measured" +
                     (" (OTT: r = 0)" if test == "OTT" else " (pivot at midship)"))
    out = {"U": np.broadcast_to(speed, shape) if speed.size == 1 and len(shape) else speed,
           "beta": beta, "r": r}
    return test, out, steps


def _quality(record: RawRecord, prof: Profile, window: Window, speed: np.ndarray,
             time: np.ndarray, step: np.ndarray | None = None,
             median: float | None = None) -> list[Flag]:
    qual = prof.quality
    if step is None:
        step = np.diff(time)
    if median is None:
        median = _median_step(time, step)
    flags: list[Flag] = []
    if window.duration < qual["min_window"]:
        flags.append(Flag("window_short", "speed", f"{window.duration:.3g} s, minimum "
                          f"{qual['min_window']:g} s"))
    sl = slice(window.first, window.stop)
    w_speed, w_time = speed[sl], time[sl]
    mean = float(np.mean(w_speed))
    tol = qual["speed_tolerance"] * abs(mean)
    spread = float(np.std(w_speed))
    dt = w_time - w_time.mean()
    slope = float(dt @ (w_speed - mean) / (dt @ dt)) if w_time.size > 2 else 0.0
    change = abs(slope) * window.duration
    if spread > tol or change > tol:
        flags.append(Flag("speed_not_steady", "speed",
                          f"std {spread:.3g} m/s, change over window {change:.3g} m/s; tolerance "
                          f"{100 * qual['speed_tolerance']:g} % of {mean:.4g} m/s"))
    for name, ch in record.channels.items():
        if not ch.tare or ch.constant:
            continue
        raw = ch.values[sl]
        low, high = raw.min(), raw.max()
        # calibration is monotone: no sample reaches full scale unless an extreme does
        if ch.full_scale is not None and np.max(np.abs(ch.physical(np.array([low, high])))
                                                ) >= ch.full_scale:
            phys = np.abs(ch.physical(raw))
            n_sat = int(np.count_nonzero(phys >= ch.full_scale))
            if n_sat:
                flags.append(Flag("saturated", name, f"{n_sat} samples at or beyond full scale "
                                  f"{ch.full_scale:g} {ch.unit}"))
                continue
        for extreme, what in ((high, "maximum"), (low, "minimum")):
            at = raw == extreme
            # a stretch of clip_samples needs at least as many samples at the extreme
            first, stop = (_longest_run(at) if high == low or np.count_nonzero(at)
                           >= qual["clip_samples"] else (0, 0))
            if stop - first >= qual["clip_samples"] and high > low:
                flags.append(Flag("saturated", name, f"clipped: {stop - first} consecutive "
                                  f"samples at its {what} {extreme:.6g} (raw) from t = "
                                  f"{w_time[first]:.4g} s"))
                break
            if high == low:
                flags.append(Flag("saturated", name, f"flat: all {raw.size} window samples "
                                  f"equal {extreme:.6g} (raw): dead or saturated gauge"))
                break
    for zero, when in ((record.zero, "pre-run"), (record.post_zero, "post-run")):
        if zero is None or zero.mask is None:
            continue
        moving = float(np.max(np.abs(speed[zero.mask])))
        if moving > qual["speed_tolerance"] * abs(mean):
            flags.append(Flag("zero_not_at_rest", "speed", f"{when} zero {zero.where}: speed up "
                              f"to {moving:.3g} m/s, more than {100 * qual['speed_tolerance']:g}"
                              f" % of {mean:.4g} m/s"))
    gaps = np.flatnonzero(step > qual["gap_factor"] * median)
    if gaps.size:
        worst = int(gaps[np.argmax(step[gaps])])
        flags.append(Flag("sample_gaps", "time", f"{gaps.size} gap(s) over "
                          f"{qual['gap_factor']:g} x the {median:.4g} s step; largest "
                          f"{step[worst]:.4g} s after t = {time[worst]:.6g} s"))
    return flags


def _row(record: RawRecord, test: str, window: Window,
         values: Mapping[str, tuple[float, float, float, float]], flags: Sequence[Flag],
         length: float | None, mass: float | None, x_g: float | None,
         steps: list[str]) -> dict[str, Any]:
    """The run as a table row; ``values``: quantity -> (mean, sem, std, n_eff)."""
    mean = {q: float(v[0]) for q, v in values.items()}
    sem = {q: float(v[1]) for q, v in values.items()}
    std = {q: float(v[2]) for q, v in values.items()}
    for what, table in (("mean", mean), ("standard error", sem), ("standard deviation", std)):
        for q, v in table.items():
            if not math.isfinite(v):
                raise RecordError(f"{record.path}: {q}: the window's {what} is {v!r}, not a "
                                  "finite number (calibration or values out of range)")
    U, beta, r = mean["U"], mean["beta"], mean["r"]
    if not U > 0:
        raise RecordError(f"{record.path}: channel speed: the carriage is not moving in the "
                          f"steady window (mean speed U = {U:g} m/s from {window.start:g} to "
                          f"{window.end:g} s)")
    if test == "OTT":
        r_prime = 0.0
    elif length is not None:
        r_prime = r * length / U
    else:
        r_prime = float("nan")
    row: dict[str, Any] = {
        "run": record.run, "test": test, "U": U, "beta_deg": math.degrees(beta),
        "r_prime": r_prime, "X": float(mean["X"]), "Y": float(mean["Y"]), "N": float(mean["N"]),
        "U_se": float(sem["U"]), "beta_deg_se": math.degrees(float(sem["beta"])),
        "X_se": float(sem["X"]), "Y_se": float(sem["Y"]), "N_se": float(sem["N"]),
        "X_sd": float(std["X"]), "Y_sd": float(std["Y"]), "N_sd": float(std["N"]),
        "r": r, "R": U / r if r != 0 else float("nan"),     # OTT: no radius (empty cell)
    }
    if "rudder_angle" in mean:
        row["rudder_deg"] = math.degrees(float(mean["rudder_angle"]))
    if "propeller_rate" in mean:
        row["rps"] = float(mean["propeller_rate"])
    if mass is not None and length is not None and x_g is not None:
        X_H, Y_H, N_H = remove_rigid_body_inertia(row["X"], row["Y"], row["N"], U, beta,
                                                  r_prime if test == "RAT" else 0.0,
                                                  length=length, mass=mass, x_g=x_g)
        row.update({"X_H": float(X_H), "Y_H": float(Y_H), "N_H": float(N_H)})
        steps.append(f"inertia: fluid forces X_H, Y_H, N_H with m = {mass:g} kg, x_G = {x_g:g} m "
                     "(captive.inertia)")
    row.update({"window_start": window.start, "window_end": window.end,
                "window_method": window.method, "n_samples": window.n_samples,
                "n_eff_Y": float(values["Y"][3]),
                "flags": " ".join(dict.fromkeys(f.code for f in flags)),
                "flag_details": "; ".join(str(f) for f in flags),
                "file": Path(record.path).name})
    return row


# --- a folder of records --------------------------------------------------------------------

def reduce_directory(raw_dir: str | Path, profile: str | Path | Profile | None = None, *,
                     length: float | None = None, mass: float | None = None,
                     x_g: float | None = None, skip_bad: bool = False,
                     progress: bool = True) -> Reduction:
    """Reduce every raw record of a folder to a steady run.

    With ``skip_bad`` a record that cannot be read or reduced is left out, listed in
    ``Reduction.skipped`` and in a :class:`RecordWarning`, and the others are kept; by default
    it is an error.

    Parameters
    ----------
    raw_dir : str or Path
        Folder of records (the files matching the profile's ``[format] pattern``).
    profile : str, Path, Profile or None
        Facility profile (a path or a shipped profile's name).
    length : float, optional
        L [m], for r'. Without it RAT runs have r_prime NaN (and a warning).
    mass, x_g : float, optional
        See :func:`reduce_record`.
    progress : bool
        A progress bar over the records (tqdm.auto: in a notebook, or a terminal); False:
        none.

    Returns
    -------
    Reduction
        ``table`` columns: ``run, test, U [m/s], beta_deg [deg], r_prime, X, Y [N], N [N m]``
        (tared readings about midship, as ``runs.csv``); standard errors ``U_se, beta_deg_se,
        X_se, Y_se, N_se`` and standard deviations ``X_sd, Y_sd, N_sd``; ``r`` [rad/s] and ``R``
        [m] at midship (``R`` empty for OTT runs); ``rudder_deg`` and ``rps`` when recorded;
        the window (``window_start``, ``window_end`` [s], ``window_method``, ``n_samples``,
        ``n_eff_Y``); ``flags`` (codes) and ``flag_details``; ``file``.

    Raises
    ------
    RecordError
        For an empty folder, duplicate run ids, or any record that cannot be reduced (the
        message names the file and channel).

    Warns
    -----
    RecordWarning
        Listing the flagged runs, and when RAT runs lack r' for want of ``length``.
    """
    prof = load_profile(profile)
    files = find_records(raw_dir, prof)
    if not files:
        raise RecordError(f"{raw_dir}: no raw records matching {prof.pattern!r} (profile "
                          f"{prof.path})")
    runs: list[SteadyRun] = []
    seen: dict[str, str] = {}
    skipped: list[tuple[str, str]] = []
    pmm_records: list[RawRecord] = []
    from ._progress import progress_bar

    bar = progress_bar(len(files), desc="records", unit="record", enabled=progress)
    for path in files:
        bar.update(1)
        try:
            record = read_record(path, prof)
            if _is_pmm(record):
                pmm_records.append(record)     # oscillatory: captive.pmm reduces it
                continue
            run = reduce_record(record, prof, length=length, mass=mass, x_g=x_g)
        except RecordError as exc:
            if not skip_bad:
                raise
            skipped.append((str(path), str(exc)))
            continue
        if run.run in seen:
            raise RecordError(f"{path}: run id {run.run!r} is also the run id of {seen[run.run]}")
        seen[run.run] = str(path)
        runs.append(run)
    bar.close()
    log.info("%s: %d records reduced with profile %s (%d skipped, %d PMM)", raw_dir, len(runs),
             prof.name, len(skipped), len(pmm_records))
    if skipped:
        warn(f"{raw_dir}: {len(skipped)} of {len(files)} records skipped: "
             + "; ".join(error for _, error in skipped), RecordWarning)
    if not runs and not pmm_records:
        raise RecordError(f"{raw_dir}: no record could be reduced ({len(skipped)} skipped)")
    table = pd.DataFrame([r.row for r in runs])
    if not runs:                                  # PMM records only
        table = pd.DataFrame(columns=["run", "test", "U", "beta_deg", "r_prime", "X", "Y", "N"])
    flagged = [r for r in runs if r.flags]
    if flagged:
        listing = "; ".join(f"run {r.run}: {', '.join(str(f) for f in r.flags)}"
                            for r in flagged)
        warn(f"{raw_dir}: {len(flagged)} of {len(runs)} runs flagged: {listing}",
                      RecordWarning)
    if length is None and (table["test"] == "RAT").any():
        warn(f"{raw_dir}: RAT runs have r_prime NaN: give the model length L to "
                      "compute r' = r L / U", RecordWarning)
    return Reduction(runs=tuple(runs), table=table, profile=prof.name, source=str(raw_dir),
                     skipped=tuple(skipped), pmm_records=tuple(pmm_records))


def _is_pmm(record: RawRecord) -> bool:
    """A record of an oscillatory test: its profile's test type or its header ``test`` says."""
    from .io.profile import PMM_TESTS

    test = record.test if record.test is not None else record.meta.get("test")
    return str(test).strip().lower() in PMM_TESTS
