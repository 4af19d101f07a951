"""Reduction of raw records made by an independent generator (tests/io/_rawgen.py).

The generator writes kgf gauges with zero offsets, AR(1) noise, acceleration and stopping ramps;
the reduction must give back the steady values within the standard errors it states.
"""

from __future__ import annotations

import math
import sys
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from captive.errors import RecordError
from captive.io import RecordWarning, Sheet, build_record, read_csv
from captive.io.profile import profile_from_dict
from captive.reduce import effective_sample_size, reduce_directory, reduce_record

# the independent generator lives beside the io tests
sys.path.insert(0, str(Path(__file__).parent / "io"))
import _rawgen  # noqa: E402
from _rawgen import Truth, time_series, write_csv  # noqa: E402

PROFILES = Path(__file__).resolve().parents[1] / "captive" / "profiles"
Z = 4.0                     # |error| / standard error allowed in one-off checks (p ~ 6e-5)


def kgf(**changes: dict) -> dict:
    data = tomllib.loads((PROFILES / "example_kgf_csv.toml").read_text())
    for section, values in changes.items():
        data.setdefault(section, {}).update(values)
    return data


def reduce_truth(tmp_path: Path, truth: Truth, profile: dict | None = None, test: str = "OTT",
                 length: float | None = None, series: dict | None = None):
    prof = profile_from_dict(profile or kgf())
    path = write_csv(tmp_path / f"run{truth.seed}.csv", truth, run=str(truth.seed), test=test,
                     series=series)
    return reduce_record(read_csv(path, prof), prof, length=length)


def test_record_carries_its_profile(tmp_path):
    path = write_csv(tmp_path / "a.csv", Truth(seed=2), run="2")
    record = read_csv(path, "example_kgf_csv")
    assert record.profile.name == "example-kgf-csv"
    assert reduce_record(record).window.detail.startswith("detected from speed: within 1 %")


def test_ott_means_within_stated_uncertainty(tmp_path):
    t = Truth(seed=11)
    run = reduce_truth(tmp_path, t)
    row = run.row
    for name in ("X", "Y", "N"):
        err = row[name] - getattr(t, name)
        assert abs(err) < Z * row[f"{name}_se"], (name, err, row[f"{name}_se"])
    assert_allclose(row["U"], t.U, atol=Z * row["U_se"])
    assert_allclose(row["beta_deg"], t.beta_deg, atol=1e-9)
    assert run.flags == ()
    # the window lies inside the steady part, and covers most of it
    start, end = _rawgen.steady_interval(t)
    assert start <= run.window.start and run.window.end <= end
    assert run.window.duration > 0.8 * t.t_steady


def test_standard_error_matches_ar1_theory(tmp_path):
    """Window SE of one gauge: sigma / sqrt(n) * sqrt((1 + phi) / (1 - phi)) for AR(1)."""
    t = Truth(seed=5, t_steady=60.0, zero={})
    run = reduce_truth(tmp_path, t, kgf(zero={"source": "none"}))
    stats = run.statistics
    n = run.window.n_samples
    expected = t.steady_noise_sd * math.sqrt((1 + t.phi) / (1 - t.phi) / n)
    # the n_eff estimate from one 60 s record scatters by some 10-15 %
    assert_allclose(stats.loc["sway_fore", "sem"], expected, rtol=0.25)
    assert_allclose(stats.loc["surge", "sem"], expected, rtol=0.25)
    assert stats.loc["sway_fore", "sem_zero"] == 0


def test_effective_sample_size():
    rng = np.random.default_rng(0)
    n = 20000
    white = rng.normal(size=n)
    assert_allclose(effective_sample_size(white)[0], n, rtol=0.1)
    phi = 0.9
    e = rng.normal(size=n)
    x = np.empty(n)
    x[0] = e[0]
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    assert_allclose(effective_sample_size(x)[0], n * (1 - phi) / (1 + phi), rtol=0.2)
    assert effective_sample_size(np.ones(50))[0] == 50
    both = effective_sample_size(np.vstack([white, x]))
    assert both[0] > 5 * both[1]


def test_zero_offsets_in_kgf_are_removed(tmp_path):
    """Large zero offsets (0.5-2 kgf, i.e. 5-20 N) must not reach the forces."""
    t = Truth(seed=21, zero={"Fx": 2.0, "FyF": -1.5, "FyA": 0.5})
    row = reduce_truth(tmp_path, t).row
    for name in ("X", "Y", "N"):
        assert abs(row[name] - getattr(t, name)) < Z * row[f"{name}_se"]


def test_zero_drift_flagged(tmp_path):
    t = Truth(seed=3, zero_drift={"FyF": 0.5})     # 0.5 kgf, more than 2 % of 10 kgf
    run = reduce_truth(tmp_path, t)
    codes = {(f.code, f.channel) for f in run.flags}
    assert codes == {("zero_drift", "sway_fore")}
    assert "zero_drift" in run.row["flags"] and "sway_fore" in run.row["flag_details"]


def test_speed_not_steady_flagged(tmp_path):
    t = Truth(seed=4)
    s = time_series(t)
    start, end = _rawgen.steady_interval(t)
    inside = (s["Time"] >= start) & (s["Time"] <= end)
    s["Vcarr"][inside] *= 1 + 0.03 * np.sin(2 * np.pi * s["Time"][inside] / 10)
    prof = kgf(window={"method": "time", "start": 10.0, "end": 35.0})
    run = reduce_truth(tmp_path, t, prof, series=s)
    assert [f.code for f in run.flags] == ["speed_not_steady"]


def test_window_shorter_than_minimum_flagged(tmp_path):
    t = Truth(seed=6, t_steady=12.0)
    run = reduce_truth(tmp_path, t, kgf(quality={"min_window": 20.0}))
    assert [f.code for f in run.flags] == ["window_short"]


def test_detected_window_too_short_is_an_error(tmp_path):
    t = Truth(seed=6, t_steady=6.0)
    with pytest.raises(RecordError, match=r"run6\.csv: channel speed: empty window: no stretch of "
                                          r"8 s"):
        reduce_truth(tmp_path, t)


def test_clipped_gauge_flagged(tmp_path):
    t = Truth(seed=7)
    s = time_series(t)
    top = np.quantile(s["FyF"], 0.9)
    s["FyF"] = np.minimum(s["FyF"], top)             # the amplifier saturates
    run = reduce_truth(tmp_path, t, series=s)
    assert [(f.code, f.channel) for f in run.flags] == [("saturated", "sway_fore")]
    assert "clipped" in run.flags[0].detail


def test_full_scale_flagged(tmp_path):
    t = Truth(seed=8, Y=200.0, N=40.0)    # fore gauge 12.7 kgf (10 kgf range), aft 7.6 kgf
    run = reduce_truth(tmp_path, t)
    assert {f.channel for f in run.flags if f.code == "saturated"} == {"sway_fore"}


def test_sample_gaps_flagged(tmp_path):
    t = Truth(seed=9)
    s = time_series(t)
    keep = np.ones(s["Time"].size, bool)
    keep[3000:3040] = False                          # 0.2 s lost at t = 15 s
    run = reduce_truth(tmp_path, t, series={k: v[keep] for k, v in s.items()})
    assert [f.code for f in run.flags] == ["sample_gaps"]
    assert "largest 0.205 s" in run.flags[0].detail


def test_window_by_time_and_by_distance(tmp_path):
    t = Truth(seed=10)
    by_time = reduce_truth(tmp_path, t, kgf(window={"method": "time", "start": 10.0,
                                                    "end": 30.0}))
    assert_allclose([by_time.window.start, by_time.window.end], [10.0, 30.0], atol=0.006)
    # distance: 2.4 m during the 4 s ramp at 1.2 m/s, then 1.2 m/s; 6 m to 30 m -> 11 s to 31 s
    by_distance = reduce_truth(tmp_path, t, kgf(window={"method": "distance", "start": 6.0,
                                                        "end": 30.0}))
    assert_allclose([by_distance.window.start, by_distance.window.end],
                    [4.0 + 4.0 + (6.0 - 2.4) / 1.2, 4.0 + 4.0 + (30.0 - 2.4) / 1.2], atol=0.02)
    for run in (by_time, by_distance):
        assert abs(run.row["Y"] - t.Y) < Z * run.row["Y_se"]


def test_lowpass_filter_keeps_mean_and_cuts_noise(tmp_path):
    t = Truth(seed=12, phi=0.0, noise=0.5)
    plain = reduce_truth(tmp_path, t)
    filtered = reduce_truth(tmp_path, t, kgf(window={"lowpass": 2.0}))
    assert filtered.statistics.loc["Y", "std"] < 0.3 * plain.statistics.loc["Y", "std"]
    # the mean moves by far less than its standard error, and the SE barely changes:
    # filtering does not add information
    assert abs(filtered.row["Y"] - plain.row["Y"]) < 0.5 * plain.row["Y_se"]
    assert_allclose(filtered.row["Y_se"], plain.row["Y_se"], rtol=0.3)
    assert any("sosfiltfilt" in s for s in filtered.steps)


def test_lowpass_above_nyquist_is_an_error(tmp_path):
    with pytest.raises(RecordError, match=r"lowpass = 150 Hz must be between 0 and the Nyquist "
                                          "frequency 100 Hz"):
        reduce_truth(tmp_path, Truth(seed=1), kgf(window={"lowpass": 150.0}))


def test_rat_with_pivot_ahead_of_midship(tmp_path):
    """Drift set at a pivot 0.4 m forward: beta_mid from v_mid = v_pivot - x_pivot r."""
    t = Truth(seed=13, radius=5.0, beta_deg=-4.0)
    run = reduce_truth(tmp_path, t, kgf(geometry={"x_pivot": 0.4}), test="RAT", length=2.5)
    r = t.U / t.radius
    u = t.U * math.cos(math.radians(t.beta_deg))
    v = -t.U * math.sin(math.radians(t.beta_deg)) - 0.4 * r
    U_mid = math.hypot(u, v)
    assert run.test == "RAT"
    assert_allclose(run.row["beta_deg"], math.degrees(math.atan2(-v, u)), atol=0.01)
    assert_allclose(run.row["U"], U_mid, rtol=1e-3)
    assert_allclose(run.row["r_prime"], r * 2.5 / U_mid, rtol=1e-3)
    assert_allclose(run.row["R"], U_mid / r, rtol=1e-3)


def test_rat_inertia_through_captive_inertia(tmp_path):
    t = Truth(seed=14, radius=5.0, beta_deg=0.0)
    prof = profile_from_dict(kgf())
    path = write_csv(tmp_path / "r.csv", t, run="1", test="RAT")
    run = reduce_record(read_csv(path, prof), prof, length=2.5, mass=100.0, x_g=0.05)
    u, r = t.U, t.U / t.radius                       # beta = 0: v = 0
    assert_allclose(run.row["Y_H"], run.row["Y"] + 100.0 * u * r, rtol=1e-3)
    assert_allclose(run.row["N_H"], run.row["N"] + 100.0 * 0.05 * u * r, rtol=1e-3)
    assert_allclose(run.row["X_H"], run.row["X"] - 100.0 * 0.05 * r**2, rtol=1e-3)


def balance_sheet(x_balance: float) -> tuple[Sheet, dict]:
    """A Y/N balance at x_balance reading N about itself, built in memory."""
    n = 4000
    time = np.arange(n) / 100.0
    speed = np.where((time > 3) & (time < 37), 1.0, 0.0)
    Y, N_mid = 10.0, 2.0
    sheet = Sheet(path="mem.csv", columns={
        "t": time, "v": speed, "b": np.full(n, 5.0), "fx": -1.0 * speed,
        "fy": Y * speed / 9.80665, "mz": (N_mid - x_balance * Y) * speed * 1e3},
        units={"t": "s", "v": "m/s", "b": "deg", "fx": "N", "fy": "kgf", "mz": "N mm"})
    data = {"time": {"source": "t"}, "window": {"smoothing": 0.1},
            "channels": {"speed": {"source": "v"}, "drift_angle": {"source": "b"},
                         "surge": {"source": "fx"}, "sway": {"source": "fy"},
                         "yaw_moment": {"source": "mz"}},
            "geometry": {"x_balance": x_balance}}
    return sheet, data


@pytest.mark.parametrize("x_balance", [0.0, 0.3, -0.45])
def test_balance_moment_transfer_to_midship(x_balance):
    sheet, data = balance_sheet(x_balance)
    prof = profile_from_dict(data)
    run = reduce_record(build_record(sheet, prof), prof)
    assert_allclose([run.row["X"], run.row["Y"], run.row["N"]], [-1.0, 10.0, 2.0], rtol=1e-9)


def test_header_zero_and_header_drift_angle():
    sheet, data = balance_sheet(0.0)
    sheet.columns["fy"] = sheet.columns["fy"] + 0.3
    sheet.meta.update({"zero fx": 0.0, "zero fy": 0.3, "zero mz": 0.0, "beta": 5.0})
    data["channels"]["drift_angle"] = {"header": "beta", "unit": "deg"}
    data["zero"] = {"source": "header"}
    prof = profile_from_dict(data)
    rec = build_record(sheet, prof)
    assert rec.zero.kind == "header" and rec["drift_angle"].constant
    run = reduce_record(rec, prof)
    assert_allclose([run.row["Y"], run.row["beta_deg"]], [10.0, 5.0], rtol=1e-9)


def test_reduce_directory_table_and_warning(tmp_path):
    for seed, drift in ((1, {}), (2, {"FyA": 0.6}), (3, {})):
        write_csv(tmp_path / f"r{seed}.csv", Truth(seed=seed, zero_drift=drift), run=str(seed))
    with pytest.warns(RecordWarning, match=r"1 of 3 runs flagged: run 2: zero_drift \(sway_aft"):
        red = reduce_directory(tmp_path, "example_kgf_csv")
    table = red.table
    assert list(table["run"]) == ["1", "2", "3"]
    for col in ("run", "test", "U", "beta_deg", "r_prime", "X", "Y", "N", "X_se", "Y_se",
                "N_se", "window_start", "window_end", "flags", "file"):
        assert col in table.columns, col
    assert list(table["flags"]) == ["", "zero_drift", ""]
    assert (table["Y_se"] > 0).all()
    assert red.to_dict()["runs"][1]["flags"][0]["channel"] == "sway_aft"


def test_reduce_directory_duplicate_run_ids(tmp_path):
    write_csv(tmp_path / "a.csv", Truth(seed=1), run="5")
    write_csv(tmp_path / "b.csv", Truth(seed=2), run="5")
    with pytest.raises(RecordError, match=r"b\.csv: run id '5' is also the run id of .*a\.csv"):
        reduce_directory(tmp_path, "example_kgf_csv")


def test_reduce_directory_empty(tmp_path):
    with pytest.raises(RecordError, match=r"no raw records matching '\*\.csv'"):
        reduce_directory(tmp_path, "example_kgf_csv")


def test_rat_without_length_warns(tmp_path):
    write_csv(tmp_path / "a.csv", Truth(seed=1, radius=5.0), run="1", test="RAT")
    with pytest.warns(RecordWarning, match="r_prime NaN"):
        red = reduce_directory(tmp_path, "example_kgf_csv")
    assert math.isnan(red.table["r_prime"][0])


@pytest.mark.slow
def test_coverage_of_the_standard_error(tmp_path):
    """About 95 % of 2-sigma intervals cover the truth over many seeds (zero errors included)."""
    hits, total = 0, 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for seed in range(120):
            t = Truth(seed=1000 + seed, t_steady=20.0)
            row = reduce_truth(tmp_path, t).row
            for name in ("X", "Y", "N"):
                hits += abs(row[name] - getattr(t, name)) < 1.96 * row[f"{name}_se"]
                total += 1
    # binomial: 360 trials at p = 0.95 have sd 1.1 %; allow 0.90-0.99
    assert 0.90 <= hits / total <= 0.99, hits / total


def test_zero_segment_while_moving_flagged(tmp_path):
    t = Truth(seed=15, t_rest=1.5)                   # the profile's zero segment is 3 s long
    run = reduce_truth(tmp_path, t)
    assert "zero_not_at_rest" in {f.code for f in run.flags}


def test_voltage_channels_with_calibration_factor_offset_and_sign():
    """Gauges written in V: physical = sign (scale (raw - zero) + offset), then to SI."""
    n = 3000
    time = np.arange(n) / 100.0
    moving = (time > 2) & (time < 28)
    speed = np.where(moving, 1.5, 0.0)
    zero_v = 0.012
    # surge: 2.5 kgf per V, sign -1; sway: 40 N per V; yaw: 8000 N mm per V
    sheet = Sheet(path="volts.csv", columns={
        "t": time, "v": speed, "b": np.full(n, 0.1),
        "fx": zero_v + moving * (4.0 / 9.80665 / 2.5),          # X = -4 N read with sign -1
        "fy": zero_v + moving * (12.0 / 40.0), "mz": zero_v + moving * (3.0e3 / 8000.0)},
        units={"t": "s", "v": "m/s", "b": "V", "fx": "V", "fy": "V", "mz": "V"})
    data = {"time": {"source": "t"}, "window": {"smoothing": 0.1},
            "channels": {"speed": {"source": "v"},
                         "drift_angle": {"source": "b", "raw_unit": "V", "unit": "deg",
                                         "scale": 10.0, "offset": 1.0},     # 0.1 V -> 2 deg
                         "surge": {"source": "fx", "raw_unit": "V", "unit": "kgf",
                                   "scale": 2.5, "sign": -1},
                         "sway": {"source": "fy", "raw_unit": "V", "unit": "N", "scale": 40.0},
                         "yaw_moment": {"source": "mz", "raw_unit": "V", "unit": "N mm",
                                        "scale": 8000.0}},
            "zero": {"source": "segment", "pre": 1.5}}
    prof = profile_from_dict(data)
    run = reduce_record(build_record(sheet, prof), prof)
    assert_allclose([run.row["X"], run.row["Y"], run.row["N"], run.row["beta_deg"]],
                    [-4.0, 12.0, 3.0, 2.0], rtol=1e-9)
    data["channels"]["sway"]["raw_unit"] = "mV"
    with pytest.raises(RecordError, match=r"volts\.csv: channel 'fy': the file says unit 'V', "
                                          "profile .* says 'mV'"):
        build_record(sheet, profile_from_dict(data))
