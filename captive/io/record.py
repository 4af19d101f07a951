"""The raw record: one run's time series in canonical channels, with its zero readings.

Every reader (:mod:`captive.io.read_csv`, ``read_xlsx``, ``read_tdms``, ``read_mat``) parses its
format into a :class:`Sheet` (columns as the tank named them, their units, header values) and
hands it to :func:`build_record`, which applies the facility profile: it finds each canonical
channel, checks its unit, attaches calibration and sign, builds the time track and takes the zero
readings. So all formats give the same :class:`RawRecord`, and all checks live here once.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._repr import Brief
from ..errors import RecordError
from ._stats import standard_error, standard_errors
from .profile import PMM_TESTS, ChannelSpec, Profile
from .units import KIND_SI, normalise_unit, si_factor, unit_kind

__all__ = ["Channel", "RawRecord", "Sheet", "Zero", "build_record", "split_name_unit"]


@dataclass
class Sheet:
    """What a reader found in a file, before the profile is applied.

    Attributes
    ----------
    path : str
    columns : dict of str to ndarray
        Tank channel name -> values (float).
    units : dict of str to str
        Tank channel name -> unit as written in the file (absent: not stated).
    meta : dict
        Header values (file comments, TDMS properties, MAT scalars).
    channel_meta : dict of str to dict
        Per-channel properties (TDMS channel properties).
    time : ndarray or None
        A time track the format itself carries (TDMS wf_increment). [s]
    locate : callable or None
        ``locate(column, sample) -> str``: where a sample sits in the file ("line 17", "cell
        C17"), for messages.
    """

    path: str
    columns: dict[str, np.ndarray]
    units: dict[str, str] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    channel_meta: dict[str, dict[str, Any]] = field(default_factory=dict)
    time: np.ndarray | None = None
    locate: Callable[[str, int], str] | None = None

    def where(self, column: str, sample: int) -> str:
        if self.locate is not None:
            return self.locate(column, sample)
        return f"sample {sample}"


@dataclass(frozen=True)
class Channel:
    """One canonical channel of a record, raw values plus how to make them physical.

    ``physical = sign * (scale * (raw - zero) + offset)`` in ``unit``; :meth:`si` converts on to
    SI (N, N m, rad, rad/s, m, m/s, 1/s).

    Attributes
    ----------
    name : str
        Canonical name.
    source : str
        Where it came from: the tank's channel name, ``"header <key>"`` or ``"constant"``.
    unit : str
        Unit of the calibrated values.
    values : ndarray
        Raw values; one value for a header or a constant.
    scale, offset, sign : float
    tare : bool
    full_scale : float or None
        [unit]
    """

    name: str
    source: str
    unit: str
    values: np.ndarray = field(repr=False)
    scale: float = 1.0
    offset: float = 0.0
    sign: float = 1.0
    tare: bool = False
    full_scale: float | None = None

    @property
    def constant(self) -> bool:
        return self.values.size == 1

    @property
    def si_unit(self) -> str:
        return KIND_SI[unit_kind(self.unit)]

    def physical(self, raw: np.ndarray | float | None = None, zero: float = 0.0) -> np.ndarray:
        """Calibrated values in :attr:`unit` (of ``raw``, default the channel's values)."""
        raw = self.values if raw is None else raw
        values = np.asarray(raw, dtype=float)
        if values.ndim == 0 or values.size < 2:
            return self.sign * (self.scale * (values - zero) + self.offset)
        # sign (scale (raw - zero) + offset), the same operations in place: one new array
        out = values - zero
        out *= self.scale
        out += self.offset
        out *= self.sign
        return out

    def si(self, raw: np.ndarray | float | None = None, zero: float = 0.0) -> np.ndarray:
        """Calibrated values in SI."""
        values = self.physical(raw, zero)
        if values.ndim and values.size > 1:
            values *= si_factor(self.unit)
            return values
        return values * si_factor(self.unit)

    def si_difference(self, delta_raw: float) -> float:
        """A raw difference (e.g. a zero drift) in SI."""
        return float(self.sign * self.scale * delta_raw * si_factor(self.unit))


@dataclass(frozen=True)
class Zero:
    """A zero (tare) reading: the mean raw value of each tared channel with the model at rest.

    Attributes
    ----------
    kind : {"segment", "file", "header"}
    where : str
        Which samples, file or header keys it came from.
    values : dict of str to float
        Canonical channel -> mean raw value.
    n_samples : int
        Samples averaged (0 for header values).
    sems : dict of str to float
        Standard error of each mean value (raw units; 0 or absent for header values), from the
        effective sample size of the zero samples.
    mask : ndarray of bool or None
        For a segment of the record, which samples it holds.
    """

    kind: str
    where: str
    values: Mapping[str, float]
    n_samples: int = 0
    sems: Mapping[str, float] = field(default_factory=dict)
    mask: np.ndarray | None = field(default=None, repr=False)


@dataclass(frozen=True, repr=False)
class RawRecord(Brief):
    """One run's raw time series in canonical channels.

    Attributes
    ----------
    path : str
        The file it was read from.
    run : str
        Run id.
    test : str or None
        ``"OTT"`` or ``"RAT"`` when the record says; None: decided from the channels.
    time : ndarray
        Sample times, strictly increasing. [s]
    channels : dict of str to Channel
    zero, post_zero : Zero or None
        Zero readings before and after the run.
    geometry : dict of str to float
        ``x_sway_fore``, ``x_sway_aft``, ``x_balance``, ``x_pivot`` from midship, forward
        positive. [m]
    meta : dict
        Header values as read.
    profile : Profile or None
        The facility profile the record was read with (its window and quality settings are
        the reduction's defaults).
    """
    _brief = ("path", "run", "test", "n_samples", "sample_rate", "channels")

    path: str
    run: str
    test: str | None
    time: np.ndarray = field(repr=False)
    channels: Mapping[str, Channel]
    zero: Zero | None = None
    post_zero: Zero | None = None
    geometry: Mapping[str, float] = field(default_factory=dict)
    meta: Mapping[str, Any] = field(default_factory=dict, repr=False)
    profile: Profile | None = field(default=None, repr=False)

    @property
    def n_samples(self) -> int:
        return int(self.time.size)

    @property
    def sample_rate(self) -> float:
        """Median sample rate. [Hz]"""
        return float(1.0 / np.median(np.diff(self.time))) if self.time.size > 1 else float("nan")

    def has(self, name: str) -> bool:
        return name in self.channels

    def __getitem__(self, name: str) -> Channel:
        try:
            return self.channels[name]
        except KeyError:
            raise RecordError(f"{self.path}: no channel {name!r} in this record (has "
                              f"{', '.join(self.channels)})") from None


# --- building a record from a sheet -------------------------------------------------------------

_NAME_UNIT = re.compile(r"^(.*?)\s*[\[(]([^\[\]()]*)[\])]\s*$")


def split_name_unit(text: str) -> tuple[str, str | None]:
    """``"FY1 [kgf]"`` -> ``("FY1", "kgf")``; ``"FY1"`` -> ``("FY1", None)``."""
    text = str(text).strip()
    m = _NAME_UNIT.match(text)
    if m and m.group(1):
        return m.group(1).strip(), m.group(2).strip()
    return text, None


def build_record(sheet: Sheet, profile: Profile, *,
                 zero_sheets: tuple[Sheet | None, Sheet | None] = (None, None)) -> RawRecord:
    """Apply a profile to what a reader found: canonical channels, units, time, zeros.

    Parameters
    ----------
    sheet : Sheet
        The parsed file.
    profile : Profile
    zero_sheets : (Sheet or None, Sheet or None)
        Separate pre- and post-run zero files, when ``[zero] source = "file"``.

    Raises
    ------
    RecordError
        Naming the file and channel (and sample or line) for a missing channel or header value,
        a unit that does not parse or does not fit the channel, a non-finite value, time not
        increasing, or an empty zero segment.
    """
    path = sheet.path
    time = _time_track(sheet, profile)
    channels: dict[str, Channel] = {}
    for name, spec in profile.channels.items():
        if spec.optional and not _present(sheet, spec):
            continue
        channels[name] = _channel(sheet, spec, profile, time.size)
    if not channels:
        raise RecordError(f"{path}: profile {profile.path} maps no channels ([channels.<name>])")

    zero, post_zero = _zeros(sheet, profile, channels, time, zero_sheets)
    return RawRecord(path=path, run=_run_id(sheet, profile), test=_test(sheet, profile),
                     time=time, channels=channels, zero=zero, post_zero=post_zero,
                     geometry=dict(profile.geometry), meta=dict(sheet.meta), profile=profile)


def _present(sheet: Sheet, spec: ChannelSpec) -> bool:
    if spec.source is not None:
        return spec.source in sheet.columns
    if spec.header is not None:
        return spec.header in sheet.meta
    return True


def _first_bad(values: np.ndarray) -> int | None:
    bad = ~np.isfinite(values)
    return int(np.argmax(bad)) if bad.any() else None


def _time_track(sheet: Sheet, profile: Profile) -> np.ndarray:
    path = sheet.path
    spec = profile.time
    n = max((v.size for v in sheet.columns.values()), default=0)
    if "source" in spec:
        name = spec["source"]
        if name not in sheet.columns:
            raise RecordError(f"{path}: time channel {name!r} not found (channels: "
                              f"{', '.join(sheet.columns) or 'none'})")
        unit = spec.get("unit") or _file_unit(sheet, name, "time", path) or "s"
        time = sheet.columns[name].astype(float) * si_factor(unit)
        where = f"channel {name!r}"
    elif sheet.time is not None:
        time, name, where = np.asarray(sheet.time, dtype=float), "time", "time track"
    elif "sample_rate" in spec:
        time = np.arange(n) / spec["sample_rate"]
        name, where = "time", "time"
    else:
        raise RecordError(f"{path}: no time: profile {profile.path} gives neither [time] source "
                          "nor [time] sample_rate, and the file carries no time track")
    if time.size < 2:
        raise RecordError(f"{path}: {where}: {time.size} sample(s); a record needs at least 2")
    bad = _first_bad(time)
    if bad is not None:
        raise RecordError(f"{path}: {where}: {sheet.where(name, bad)}: time is "
                          f"{float(time[bad])!r}, not a finite number")
    step = np.diff(time)
    if (step <= 0).any():
        i = int(np.argmax(step <= 0)) + 1
        raise RecordError(f"{path}: {where}: time not increasing at {sheet.where(name, i)} "
                          f"(sample {i}: {float(time[i - 1])!r} s then {float(time[i])!r} s)")
    return time


def _file_unit(sheet: Sheet, column: str, kind: str | None, path: str) -> str | None:
    text = sheet.units.get(column)
    if text is None or str(text).strip() == "":
        return None
    unit = normalise_unit(text)
    if unit is None:
        raise RecordError(f"{path}: channel {column!r}: unit {text!r} is not a known unit")
    if kind is not None and unit_kind(unit) != kind:
        raise RecordError(f"{path}: channel {column!r}: unit {text!r} is a unit of "
                          f"{unit_kind(unit)}, not of {kind}")
    return unit


def _channel(sheet: Sheet, spec: ChannelSpec, profile: Profile, n: int) -> Channel:
    path, kind = sheet.path, spec.kind
    if spec.source is not None:
        if spec.source not in sheet.columns:
            raise RecordError(f"{path}: channel {spec.source!r} ({spec.name}) not found (channels:"
                              f" {', '.join(sheet.columns) or 'none'})")
        values = np.asarray(sheet.columns[spec.source], dtype=float)
        if values.size != n:
            raise RecordError(f"{path}: channel {spec.source!r} has {values.size} samples, the "
                              f"time track {n}")
        bad = _first_bad(values)
        if bad is not None:
            raise RecordError(f"{path}: channel {spec.source!r}: {sheet.where(spec.source, bad)}: "
                              f"value is {float(values[bad])!r}, not a finite number")
        expected = spec.raw_unit or spec.unit
        file_kind = None if spec.raw_unit else kind
        found = _file_unit(sheet, spec.source, file_kind, path)
        if found is not None and expected is not None and found != expected:
            raise RecordError(f"{path}: channel {spec.source!r}: the file says unit {found!r}, "
                              f"profile {profile.path} says {expected!r}")
        unit = spec.unit or found
        if unit is None:
            raise RecordError(f"{path}: channel {spec.source!r} ({spec.name}): no unit in the "
                              f"file and none in profile {profile.path}")
        source = spec.source
    elif spec.header is not None:
        value = _header_value(sheet, spec.header)
        if value is None:
            raise RecordError(f"{path}: header value {spec.header!r} ({spec.name}) not found "
                              f"(header keys: {', '.join(map(str, sheet.meta)) or 'none'})")
        values = np.array([value])
        unit = spec.unit or _file_unit(sheet, spec.header, kind, path)
        if unit is None:
            raise RecordError(f"{path}: header value {spec.header!r} ({spec.name}): no unit")
        source = f"header {spec.header}"
    else:                   # a constant; the profile checked that it has a unit
        assert spec.value is not None and spec.unit is not None
        values, unit, source = np.array([float(spec.value)]), spec.unit, "constant"
    return Channel(name=spec.name, source=source, unit=unit, values=values, scale=spec.scale,
                   offset=spec.offset, sign=spec.sign, tare=spec.tare,
                   full_scale=spec.full_scale)


def _header_value(sheet: Sheet, key: str, column: str | None = None) -> float | None:
    candidates = []
    if column is not None:
        candidates.append(sheet.channel_meta.get(column, {}))
    candidates.append(sheet.meta)
    for meta in candidates:
        if key in meta:
            try:
                value = float(meta[key])
            except (TypeError, ValueError, OverflowError):
                raise RecordError(f"{sheet.path}: header value {key!r} is {meta[key]!r}, not a "
                                  "number") from None
            if not math.isfinite(value):
                raise RecordError(f"{sheet.path}: header value {key!r} is {meta[key]!r}, not a "
                                  "finite number")
            return value
    return None


def _run_id(sheet: Sheet, profile: Profile) -> str:
    rule = profile.run.get("id", "stem")
    if rule.startswith("header:"):
        key = rule[len("header:"):]
        if key not in sheet.meta:
            raise RecordError(f"{sheet.path}: header value {key!r} (the run id) not found")
        value = sheet.meta[key]
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        return str(value).strip()
    return Path(sheet.path).stem


def _test(sheet: Sheet, profile: Profile) -> str | None:
    rule = profile.run.get("test")
    if not rule:
        return None
    if rule.startswith("header:"):
        key = rule[len("header:"):]
        if key not in sheet.meta:
            raise RecordError(f"{sheet.path}: header value {key!r} (the test type) not found")
        rule = str(sheet.meta[key])
    test = rule.strip().upper()
    if test not in ("OTT", "RAT"):
        if rule.strip().lower() in PMM_TESTS:    # oscillatory tests keep lower-case names
            return rule.strip().lower()
        raise RecordError(f"{sheet.path}: test type is {rule!r}, not OTT, RAT or one of the PMM "
                          f"tests {', '.join(PMM_TESTS)}")
    return test


def _zeros(sheet: Sheet, profile: Profile, channels: dict[str, Channel], time: np.ndarray,
           zero_sheets: tuple[Sheet | None, Sheet | None]) -> tuple[Zero | None, Zero | None]:
    spec = profile.zero
    kind = spec["source"]
    tared = {n: c for n, c in channels.items() if c.tare and not c.constant}
    if kind == "none" or not tared:
        return None, None
    path = sheet.path
    if kind == "segment":
        t = time - time[0]
        pre = _segment_zero(path, tared, t < spec["pre"], f"first {spec['pre']:g} s")
        post = None
        if "post" in spec:
            post = _segment_zero(path, tared, t > t[-1] - spec["post"], f"last {spec['post']:g} s")
        return pre, post
    if kind == "header":
        pre = _header_zero(sheet, tared, spec["key"])
        post = _header_zero(sheet, tared, spec["post_key"]) if "post_key" in spec else None
        return pre, post
    # kind == "file": the reader has read the zero files with this same profile
    out: list[Zero | None] = []
    for zsheet in zero_sheets:
        if zsheet is None:
            out.append(None)
            continue
        values, sems, n = {}, {}, 0
        for name, ch in tared.items():
            if ch.source not in zsheet.columns:
                raise RecordError(f"{zsheet.path}: zero file has no channel {ch.source!r} "
                                  f"({name}) (channels: {', '.join(zsheet.columns)})")
            col = np.asarray(zsheet.columns[ch.source], dtype=float)
            if col.size == 0:
                raise RecordError(f"{zsheet.path}: channel {ch.source!r}: zero file has no "
                                  "samples")
            bad = _first_bad(col)
            if bad is not None:
                raise RecordError(f"{zsheet.path}: channel {ch.source!r}: "
                                  f"{zsheet.where(ch.source, bad)}: value is "
                                  f"{float(col[bad])!r}, not a finite number")
            values[name], sems[name], n = float(col.mean()), standard_error(col), col.size
        out.append(Zero(kind="file", where=zsheet.path, values=values, n_samples=n, sems=sems))
    return out[0], out[1]


def _segment_zero(path: str, tared: dict[str, Channel], mask: np.ndarray, where: str) -> Zero:
    n = int(mask.sum())
    if n == 0:
        raise RecordError(f"{path}: zero segment ({where}) holds no samples")
    values = {name: float(ch.values[mask].mean()) for name, ch in tared.items()}
    sems = dict(zip(tared, standard_errors([ch.values[mask] for ch in tared.values()]),
                    strict=True))
    return Zero(kind="segment", where=f"{where} ({n} samples)", values=values, n_samples=n,
                sems=sems, mask=mask)


def _header_zero(sheet: Sheet, tared: dict[str, Channel], template: str) -> Zero:
    values, keys = {}, []
    for name, ch in tared.items():
        key = template.format(source=ch.source, name=name)
        value = _header_value(sheet, key, ch.source)
        if value is None:
            raise RecordError(f"{sheet.path}: channel {ch.source!r}: zero header value {key!r} "
                              "not found")
        values[name] = value
        keys.append(key)
    return Zero(kind="header", where="header " + ", ".join(keys), values=values)

