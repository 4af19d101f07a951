"""The pieces of issue 10 one at a time: reading limits, the isolated reader, strict JSON, the
reporting boundary's finite check, validation ranges, profile values, formula neutralisation,
atomic file modes and the refit's input hash. (The issue's reproducers are in
tests/test_regressions.py, the fuzzers in tests/fuzz/.)"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import re
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import synth
from fuzz import _gen

from captive import fit, load_campaign
from captive._plain import display_text, dumps, plain_with_notes
from captive.atomic import atomic_write_bytes
from captive.batch import input_hash
from captive.campaign import RANGES, Campaign, LoadCondition, Ship
from captive.errors import CampaignError, FitError, ReadLimitError, RecordError
from captive.finite import check_fit
from captive.io import _isolate, read_record
from captive.io.limits import ReadLimits, read_limits
from captive.io.profile import profile_from_dict
from captive.plot import plain_text
from captive.reduce import reduce_record
from captive.report.writers import neutralise, render_table_csv

SHIP = synth.SHIP_H


def _campaign(runs=None, **ship_changes) -> Campaign:
    s = {**SHIP, **ship_changes}
    return Campaign.from_runs(synth.runs(noise=0.003) if runs is None else runs,
                              ship=Ship("H", s["L"], s["B"]),
                              condition=LoadCondition(s["d_m"], s["C_B"], mass=s["mass"],
                                                      x_G=s["x_G"]), rho=s["rho"])


# --- reading limits and the isolated reader ---------------------------------------------------

def _record(tmp_path: Path, kind: str) -> tuple[Path, object]:
    path = _gen.write_record(tmp_path / f"r{_gen.SUFFIX[kind]}", kind, _gen.series(1))
    return path, profile_from_dict(_gen.profile(kind))


@pytest.mark.parametrize("kind", ["csv", "xlsx", "tdms", "mat"])
def test_a_file_larger_than_the_limit_is_refused_before_it_is_read(tmp_path, kind):
    path, profile = _record(tmp_path, kind)
    with read_limits(max_file_bytes=1000), pytest.raises(
            ReadLimitError, match=r"the file is \d+\.?\d* KiB, more than the 1000 bytes"):
        read_record(path, profile)


@pytest.mark.parametrize("kind", ["csv", "xlsx"])
def test_rows_beyond_the_limit_are_refused(tmp_path, kind):
    path, profile = _record(tmp_path, kind)
    with read_limits(max_rows=100), pytest.raises(ReadLimitError, match="100 rows"):
        read_record(path, profile)
    record = read_record(path, profile)                       # the defaults read it
    assert record.n_samples == 560


def test_limits_are_checked_when_changed():
    with pytest.raises(ValueError, match="max_seconds must be a positive number"):
        ReadLimits(max_seconds=0)
    with pytest.raises(TypeError):
        ReadLimits(isolate="yes")       # type: ignore[arg-type]


@pytest.mark.skipif(not _isolate.supported(), reason="no isolated readers on this platform")
def test_a_reader_that_hangs_is_stopped_at_the_time_limit(tmp_path):
    fifo = tmp_path / "fifo.mat"
    os.mkfifo(fifo)                     # opening it for reading waits for a writer: forever
    profile = profile_from_dict(_gen.profile("mat"))
    limits = dataclasses.replace(ReadLimits(), max_seconds=1.0)
    with pytest.raises(ReadLimitError, match="the MATLAB reader took more than 1 s and was "
                                             "stopped"):
        _isolate.call("captive.io.mat", "parse_mat_sheet", str(fifo), profile, None,
                      what="MATLAB reader", limits=limits)
    path, profile = _record(tmp_path, "mat")                  # a fresh reader after it
    assert read_record(path, profile).n_samples == 560


@pytest.mark.skipif(not _isolate.supported(), reason="no isolated readers on this platform")
def test_a_reader_that_needs_more_memory_than_allowed_is_a_read_limit_error(tmp_path):
    import scipy.io

    path = tmp_path / "big.mat"
    scipy.io.savemat(path, {"rec": {"Time": np.arange(4_000_000.0)}}, do_compression=True)
    profile = profile_from_dict(_gen.profile("mat"))
    with read_limits(max_memory_bytes=8 << 20), pytest.raises(
            ReadLimitError, match="needed more than the 8 MiB of memory"):
        read_record(path, profile)


def test_isolated_reading_can_be_turned_off(tmp_path):
    path, profile = _record(tmp_path, "mat")
    with read_limits(isolate=False):
        assert read_record(path, profile).n_samples == 560


def test_only_captive_readers_run_isolated():
    with pytest.raises(ValueError, match="not a captive reader"):
        _isolate.call("os", "system", "true")


# --- strict JSON ----------------------------------------------------------------------------------

def test_dumps_writes_null_and_says_why():
    text = dumps({"diagnostics": {"Y": {"chi2_reduced": float("nan"), "rmse": 0.1}},
                  "x": [1.0, float("inf"), np.float64("-inf")], "n": pd.NA})
    payload = json.loads(text, parse_constant=lambda c: pytest.fail(c))
    assert payload["diagnostics"]["Y"] == {"chi2_reduced": None, "rmse": 0.1}
    assert payload["x"] == [1.0, None, None]
    assert payload["undefined"] == {
        "diagnostics.Y.chi2_reduced": "NaN: defined for WLS fits only (weights from the "
                                      "runs' standard errors)",
        "x.1": "+inf: not a finite number", "x.2": "-inf: not a finite number", "n": "missing"}
    assert plain_with_notes([1, 2.5, "a"]) == ([1, 2.5, "a"], {})


def test_display_text_escapes_the_bytes_of_a_name():
    assert display_text(os.fsdecode(b"caf\xe9")) == "caf\\xe9"
    assert display_text("caf\u00e9") == "caf\u00e9"


# --- the reporting boundary ---------------------------------------------------------------------

def test_a_fit_with_a_number_that_is_not_finite_is_a_fit_error():
    result = fit(_campaign())
    assert check_fit(result) is result
    coefficients = result.coefficients.copy()
    coefficients.loc["Ybb", "stderr"] = math.inf
    bad = dataclasses.replace(result, coefficients=coefficients)
    with pytest.raises(FitError, match=r"^H: coefficient Ybb: stderr is inf, not a "
                                       "finite number"):
        check_fit(bad)


def test_a_statsmodels_failure_is_a_fit_error(monkeypatch):
    monkeypatch.setitem(RANGES, "U", (1e-300, 1e6))          # let the hostile value through
    runs = synth.runs(noise=0.003)
    runs.loc[3, "U"] = 1e-160
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")                       # numpy's overflow warnings
        campaign = _campaign(runs)
        with pytest.raises(FitError, match="equation Y: the RLM fit failed"):
            fit(campaign, method="rlm")
        with pytest.raises(FitError, match="not a finite number"):
            check_fit(fit(campaign))


# --- validation ranges ----------------------------------------------------------------------------

PARTICULARS = {"L": "[ship] L", "B": "[ship] B", "d_m": "[condition] d_m",
               "rho": "[water] rho", "mass": "[condition] mass", "x_G": "[condition] x_G"}


@pytest.mark.parametrize("key", PARTICULARS)
@pytest.mark.parametrize("side", [0, 1])
def test_particulars_outside_the_range_are_refused_naming_the_field(key, side):
    low, high = RANGES[key]
    bad = low / 10 if side == 0 else high * 10
    if key == "x_G":
        bad = high * 10 * (-1 if side == 0 else 1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(CampaignError, match=re.escape(PARTICULARS[key])):
            _campaign(**{key: bad})


@pytest.mark.parametrize(("column", "value"), [("U", 2e6), ("U", 1e-7), ("r_prime", 150.0),
                                               ("X", 2e15), ("Y", -2e15), ("N", 5e15)])
def test_run_values_outside_the_range_are_refused_naming_the_row(column, value):
    runs = synth.runs(noise=0.003)
    row = 30 if column == "r_prime" else 3
    runs.loc[row, column] = value
    with pytest.raises(CampaignError, match=rf"row {row + 1} .*: {column} is .*outside the "
                                            "range captive accepts"):
        _campaign(runs)


def test_the_edges_of_the_ranges_load_and_fit_finite():
    runs = synth.runs(noise=0.003)
    runs["X"], runs["Y"], runs["N"] = runs["X"] * 1e9, runs["Y"] * 1e9, runs["N"] * 1e9
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = check_fit(fit(_campaign(runs)))
    assert np.isfinite(result.coefficients[["value", "stderr"]].to_numpy(float)).all()


def test_particulars_that_are_not_numbers_are_a_campaign_error():
    with pytest.raises(CampaignError, match=r"\[ship\] L is '2.5', not a number"):
        Campaign.from_runs(synth.runs(), ship=Ship("H", "2.5", 0.4),       # type: ignore
                           condition=LoadCondition(0.17, 0.77, mass=135.0, x_G=0.03),
                           rho=1000.0)


def test_a_toml_number_too_long_to_read_is_a_campaign_error(tmp_path):
    folder = synth.write(tmp_path / "c", synth.runs())
    text = (folder / "campaign.toml").read_text().replace("L = 2.5", "L = " + "9" * 5000)
    (folder / "campaign.toml").write_text(text)
    with pytest.raises(CampaignError, match="not valid TOML: ValueError: Exceeds the limit"):
        load_campaign(folder)


# --- profile values -----------------------------------------------------------------------------

@pytest.mark.parametrize(("section", "key", "value", "message"), [
    ("format", "pattern", "../*.csv", r"\[format\] pattern is '../\*.csv'"),
    ("format", "decimal", ";", r"\[format\] decimal is ';'"),
    ("format", "encoding", "base64", r"\[format\] encoding is 'base64', not a text encoding"),
    ("run", "id", "header:", r"\[run\] id is 'header:'"),
    ("time", "sample_rate", 1e12, r"\[time\] sample_rate is 1000000000000.0 Hz, must be at "
                                  r"least 1e-06 and at most 1e\+09"),
    ("window", "tolerance", 0.0, r"\[window\] tolerance is 0.0, must be above 0"),
    ("quality", "gap_factor", 1.0, r"\[quality\] gap_factor is 1.0, must be above 1"),
    ("geometry", "x_pivot", 1e5, r"\[geometry\] x_pivot \(magnitude\) is 100000.0 m"),
    ("zero", "key", "{stem}", r"\[zero\] key = '\{stem\}': \{stem\} is not a placeholder"),
])
def test_profile_values_out_of_range_name_the_key(section, key, value, message):
    data = _gen.profile("csv")
    data[section][key] = value
    if section == "zero":
        data["zero"] = {"source": "header", "key": value}
    with pytest.raises(RecordError, match=message):
        profile_from_dict(data)


def test_filter_and_smoothing_widths_are_bounded_by_the_record(tmp_path):
    path, _ = _record(tmp_path, "csv")
    data = _gen.profile("csv")
    data["window"]["smoothing"] = 100.0                       # the record is 28 s long
    profile = profile_from_dict(data)
    with pytest.raises(RecordError, match=r"\[window\] smoothing = 100 s is longer than the "
                                          "record"):
        reduce_record(read_record(path, profile), profile)
    data = _gen.profile("csv")
    data["window"].update(lowpass=2.0, lowpass_order=32)
    data["zero"] = {"source": "none"}
    short = tmp_path / "short.csv"
    lines = path.read_text().splitlines()
    short.write_text("\n".join(lines[:4 + 60]) + "\n")        # 60 samples
    profile = profile_from_dict(data)
    with pytest.raises(RecordError, match=r"lowpass_order = 32 needs a record of more than 99 "
                                          "samples"):
        reduce_record(read_record(short, profile), profile)


# --- reports ------------------------------------------------------------------------------------

@pytest.mark.parametrize(("text", "safe"), [
    ("=1+1", "'=1+1"), ("+x", "'+x"), ("-x", "'-x"), ("@SUM(A1)", "'@SUM(A1)"),
    ("\tx", "'\tx"), ("\rx", "'\rx"), ("H-full", "H-full"), ("", ""), (" =x", " =x")])
def test_neutralise_follows_the_owasp_rule(text, safe):
    assert neutralise(text) == safe


def test_the_wide_csv_keeps_numbers_and_neutralises_text():
    table = pd.DataFrame({"campaign": ["=cmd", "-x", "ok"], "value": [-0.5, 1.0, math.inf],
                          "n": [1, -2, 3]})
    text = render_table_csv(table).decode()
    assert text.splitlines() == ["campaign,value,n", "'=cmd,-0.5,1", "'-x,1.0,-2", "ok,,3"]


def test_names_are_literal_in_plot_labels():
    assert plain_text("$\\frac$") == "\\$\\frac\\$"
    import matplotlib

    with matplotlib.rc_context({"text.usetex": True}):
        assert plain_text("a_b & $c$ 50%") == r"a\_b \& \$c\$ 50\%"


# --- files ---------------------------------------------------------------------------------------

def test_atomic_writes_take_the_umask_and_leave_no_temporary(tmp_path):
    old = os.umask(0o077)
    try:
        path = atomic_write_bytes(tmp_path / "a.txt", b"x")
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o600
    assert os.listdir(tmp_path) == ["a.txt"]
    atomic_write_bytes(tmp_path / ("n" * 250), b"y")              # a long name still works


# --- the refit's input hash ---------------------------------------------------------------------

def test_the_input_hash_covers_options_spec_files_and_every_file_read(tmp_path):
    folder = synth.write(tmp_path / "c", synth.runs())
    base = {"model": "inoue1981", "formats": ["json"], "fit": {}}
    first = input_hash(folder, base)
    assert input_hash(folder, base) == first
    assert input_hash(folder, {**base, "fit": {"method": "wls"}}) != first
    assert input_hash(folder, {**base, "fit": {"fixed": {"Yr": 0.05}}}) != first
    spec = tmp_path / "mine.toml"
    spec.write_text('name = "mine"\nY = ["b"]\n')
    with_spec = input_hash(folder, {**base, "model": str(spec)})
    spec.write_text('name = "mine"\nY = ["b", "r\'"]\n')
    assert input_hash(folder, {**base, "model": str(spec)}) != with_spec
    (folder / "notes.txt").write_text("not read by the campaign")
    assert input_hash(folder, base) == first



def test_report_json_lists_the_columns_with_null_numbers(tmp_path):
    from captive import analyse
    from captive.report import campaign_report
    from captive.report.writers import render

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        report = campaign_report(analyse(_campaign()))
    payload = json.loads(render(report, "json"), parse_constant=lambda c: pytest.fail(c))
    assert "tables.diagnostics.chi2_reduced" in payload["undefined"]
    assert all(row["chi2_reduced"] is None for row in payload["tables"]["diagnostics"])

