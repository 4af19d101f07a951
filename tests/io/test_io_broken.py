"""Broken files and profiles give precise errors naming the file and channel (and line)."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from captive.errors import RecordError
from captive.io import RecordWarning, load_profile, read_csv
from captive.io.profile import profile_from_dict
from captive.io.units import normalise_unit
from captive.reduce import reduce_record

RAW = Path(__file__).resolve().parents[1] / "data" / "raw"


def test_units_row_that_does_not_parse():
    with pytest.raises(RecordError, match=r"bad_units\.csv: channel 'FyF': unit 'furlongs' is "
                                          "not a known unit"):
        read_csv(RAW / "bad_units.csv", "example_kgf_csv")


def test_missing_channel_lists_what_is_there():
    with pytest.raises(RecordError, match=r"missing_channel\.csv: channel 'FyA' \(sway_aft\) not "
                                          r"found \(channels: Time, Vcarr, .*FyF\)"):
        read_csv(RAW / "missing_channel.csv", "example_kgf_csv")


def test_time_not_increasing_names_line_and_sample():
    with pytest.raises(RecordError, match=r"time_backwards\.csv: channel 'Time': time not "
                                          r"increasing at line 106 \(sample 100: 4\.95 s then "
                                          r"4\.5 s\)"):
        read_csv(RAW / "time_backwards.csv", "example_kgf_csv")


def test_value_that_is_not_a_number_names_line():
    with pytest.raises(RecordError, match=r"bad_number\.csv: channel 'FyF': line 206: '1,234' "
                                          "is not a number"):
        read_csv(RAW / "bad_number.csv", "example_kgf_csv")


def test_truncated_last_line(tmp_path):
    text = (RAW / "ott_small.csv").read_text().rstrip("\n")
    path = tmp_path / "cut.csv"
    path.write_text(text[: text.rfind(";")] + "\n")        # last line loses its FyA field
    n_lines = text.count("\n") + 1
    with pytest.raises(RecordError, match=rf"cut\.csv: channel 'FyA': line {n_lines}: value is "
                                          "nan, not a finite number"):
        read_csv(path, "example_kgf_csv")


def test_empty_window_when_the_carriage_never_moves():
    rec = read_csv(RAW / "never_moves.csv", "example_kgf_csv")
    with pytest.raises(RecordError, match=r"never_moves\.csv: channel speed: empty window"):
        reduce_record(rec, "example_kgf_csv")


def test_empty_time_window(tmp_path):
    data = {"time": {"source": "Time"}, "format": {"units_row": True, "delimiter": ";"},
            "channels": {"speed": {"source": "Vcarr", "unit": "mm/s"},
                         "drift_angle": {"source": "Drift", "unit": "deg"},
                         "surge": {"source": "Fx", "unit": "kgf"},
                         "sway_fore": {"source": "FyF", "unit": "kgf"},
                         "sway_aft": {"source": "FyA", "unit": "kgf"}},
            "geometry": {"x_sway_fore": 0.8, "x_sway_aft": -0.8},
            "window": {"method": "time", "start": 40.0, "end": 50.0}}
    prof = profile_from_dict(data)
    rec = read_csv(RAW / "ott_small.csv", prof)
    with pytest.raises(RecordError, match=r"ott_small\.csv: channel time: empty window: time 40 "
                                          r"to 50 s holds 0 sample\(s\)"):
        reduce_record(rec, prof)


def test_profile_unit_disagrees_with_file(tmp_path):
    text = (RAW / "ott_small.csv").read_text().replace("s;mm/s;deg;m;kgf;kgf;kgf",
                                                       "s;mm/s;deg;m;kgf;N;kgf")
    path = tmp_path / "n.csv"
    path.write_text(text)
    with pytest.raises(RecordError, match=r"n\.csv: channel 'FyF': the file says unit 'N', "
                                          "profile .* says 'kgf'"):
        read_csv(path, "example_kgf_csv")


def test_unit_of_the_wrong_kind(tmp_path):
    text = (RAW / "ott_small.csv").read_text().replace("s;mm/s;deg;m;kgf;kgf;kgf",
                                                       "s;mm/s;deg;m;kgf;N mm;kgf")
    path = tmp_path / "m.csv"
    path.write_text(text)
    with pytest.raises(RecordError, match=r"m\.csv: channel 'FyF': unit 'N mm' is a unit of "
                                          "moment, not of force"):
        read_csv(path, "example_kgf_csv")


def test_empty_file(tmp_path):
    path = tmp_path / "e.csv"
    path.write_text("# run = 1\n")
    with pytest.raises(RecordError, match=r"e\.csv: empty file"):
        read_csv(path, "example_kgf_csv")


@pytest.mark.parametrize("data,message", [
    ({"channels": {"sway_middle": {"source": "F"}}}, r"unknown canonical channel 'sway_middle'"),
    ({"channels": {"surge": {"source": "F", "unit": "furlongs"}}},
     r"\[channels.surge\] unit is 'furlongs', not a known unit"),
    ({"channels": {"surge": {"source": "F", "unit": "deg"}}},
     r"\[channels.surge\] unit is 'deg', a unit of angle, but this needs a unit of force"),
    ({"channels": {"surge": {"source": "F", "sign": 2}}}, r"sign is 2.0, must be 1 or -1"),
    ({"channels": {"surge": {"source": "F", "header": "G"}}}, r"needs exactly one of source"),
    ({"window": {"method": "guess"}}, r"\[window\] method is 'guess'"),
    ({"window": {"method": "time", "start": 1.0}}, r"method = 'time' needs end"),
    ({"zero": {"source": "segment"}}, r"needs pre"),
    ({"format": {"kind": "docx"}}, r"\[format\] kind is 'docx'"),
    ({"geometry": {"x_sway_fore": "0.8"}}, r"\[geometry\] x_sway_fore is '0.8', not a number"),
])
def test_profile_errors_name_the_key(data, message):
    with pytest.raises(RecordError, match=message):
        profile_from_dict(data, source="p.toml")


def test_profile_unknown_key_warns():
    with pytest.warns(RecordWarning, match=r"p\.toml: unknown key \[window\] tolerence"):
        profile_from_dict({"window": {"tolerence": 0.02}}, source="p.toml")


def test_profile_not_found():
    with pytest.raises(RecordError, match=r"no-such-tank: no such profile file, and not a shipped "
                                          "profile"):
        load_profile("no-such-tank")


def test_profile_invalid_toml(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("[window\nmethod = 1\n")
    with pytest.raises(RecordError, match=r"p\.toml: not valid TOML"):
        load_profile(path)


@pytest.mark.parametrize("text,unit", [("N*mm", "N mm"), ("N.mm", "N mm"), ("Nmm", "N mm"),
                                       ("[kgf]", "kgf"), ("kgf.m", "kgf m"), ("Nm", "N m"),
                                       ("deg/s", "deg/s"), ("°", "deg"), ("rps", "1/s"),
                                       ("mN", "mN"), ("g", "g"), ("mm", "mm")])
def test_unit_spellings(text, unit):
    assert normalise_unit(text) == unit


def test_no_warning_for_a_good_profile():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in ("captive", "example_kgf_csv", "example_labview_balance",
                     "kvlcc2_hmri_table"):
            load_profile(name)


def test_missing_zero_file(tmp_path):
    import shutil

    shutil.copy(RAW / "rat_balance.tdms", tmp_path / "r.tdms")
    from captive.io import read_tdms

    with pytest.raises(RecordError, match=r"r\.tdms: zero file r_zero\.tdms not found beside it"):
        read_tdms(tmp_path / "r.tdms", "example_labview_balance")


def test_no_time_at_all(tmp_path):
    data = {"format": {"delimiter": ";", "units_row": True},
            "channels": {"speed": {"source": "Vcarr", "unit": "mm/s"}}}
    with pytest.raises(RecordError, match=r"ott_small\.csv: no time: profile p\.toml gives "
                                          r"neither \[time\] source nor \[time\] sample_rate"):
        read_csv(RAW / "ott_small.csv", profile_from_dict(data, source="p.toml"))
    data["time"] = {"sample_rate": 20.0}
    rec = read_csv(RAW / "ott_small.csv", profile_from_dict(data, source="p.toml"))
    assert rec.time[1] == 0.05 and rec.n_samples == 560
