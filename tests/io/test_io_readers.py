"""Each reader on a small real-format file in tests/data/raw (made by make_raw_fixtures.py).

The fixtures hold one steady run of known values (U = 1 m/s, beta = 6 deg at the pivot, X = -2 N,
Y = 9 N, N = 3 N m) with gauge noise of 0.02 N; means over a 15 s window at 20 Hz scatter by about
0.005 N, so 0.03 N is a tolerance that a wrong unit, sign or gauge position cannot meet.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from captive.errors import RecordError
from captive.io import (
    load_profile,
    read_csv,
    read_mat,
    read_record,
    read_tdms,
    read_xlsx,
)
from captive.io.profile import profile_from_dict
from captive.reduce import reduce_record

RAW = Path(__file__).resolve().parents[1] / "data" / "raw"
PROFILES = Path(__file__).resolve().parents[2] / "captive" / "profiles"
FORCE_TOL = 0.03            # [N], [N m]: see the module docstring


def kgf_profile(**format_keys: object) -> dict:
    data = tomllib.loads((PROFILES / "example_kgf_csv.toml").read_text())
    data["format"] = dict(format_keys)
    return data


def check_ott(row: dict) -> None:
    assert row["test"] == "OTT"
    assert_allclose(row["U"], 1.0, atol=1e-3)
    assert_allclose(row["beta_deg"], 6.0, atol=1e-9)
    assert_allclose([row["X"], row["Y"], row["N"]], [-2.0, 9.0, 3.0], atol=FORCE_TOL)


def test_csv_semicolon_units_row_comment_header():
    rec = read_csv(RAW / "ott_small.csv", "example_kgf_csv")
    assert rec.run == "7" and rec.test == "OTT"
    assert rec["sway_fore"].unit == "kgf" and rec["speed"].unit == "mm/s"
    assert rec.zero is not None and rec.post_zero is not None and rec.zero.kind == "segment"
    assert_allclose(rec.sample_rate, 20.0)
    run = reduce_record(rec, "example_kgf_csv")
    check_ott(dict(run.row))
    assert run.flags == ()


def test_csv_name_unit_headers_comma_and_captive_profile():
    rec = read_csv(RAW / "captive_layout.csv", "captive")
    assert rec["yaw_moment"].unit == "N mm" and rec["sway"].unit == "kgf"
    assert "sway_fore" not in rec.channels          # optional channels absent from the file
    check_ott(dict(reduce_record(rec, "captive").row))


@pytest.mark.parametrize("delimiter,written", [("\t", "\t"), ("whitespace", "   "), (",", ",")])
def test_csv_other_delimiters_and_decimal_comma(tmp_path, delimiter, written):
    text = (RAW / "ott_small.csv").read_text().splitlines()
    lines = [ln.replace(";", written) if not ln.startswith("#") else ln for ln in text]
    decimal = "."
    if delimiter == "\t":                 # a European file: tab separated, decimal comma
        lines = [ln.replace(".", ",") if not ln.startswith("#") else ln for ln in lines]
        lines[4] = lines[4].replace("mm/s", "mm/s")
        decimal = ","
    path = tmp_path / "r.txt"
    path.write_text("\n".join(lines) + "\n")
    data = kgf_profile(kind="csv", delimiter=delimiter, units_row=True, decimal=decimal)
    prof = profile_from_dict(data)
    check_ott(dict(reduce_record(read_record(path, prof), prof).row))


@pytest.mark.parametrize("row_key", ["header_row", "start_row"])
def test_xlsx_sheet_and_header_row_from_profile(row_key):
    prof = profile_from_dict(kgf_profile(sheet="Run", units_row=True, **{row_key: 4}))
    rec = read_xlsx(RAW / "ott_small.xlsx", prof)
    assert rec.run == "7" and rec.meta["test"] == "OTT"
    check_ott(dict(reduce_record(rec, prof).row))


def test_xlsx_bad_cell_names_cell_and_channel():
    prof = profile_from_dict(kgf_profile(sheet="Run", header_row=4, units_row=True))
    with pytest.raises(RecordError, match=r"bad_cell\.xlsx: channel 'Drift': cell C30: value is "
                                          r"'n/a', not a number"):
        read_xlsx(RAW / "bad_cell.xlsx", prof)


def test_xlsx_missing_sheet():
    prof = profile_from_dict(kgf_profile(sheet="Data", header_row=4))
    with pytest.raises(RecordError,
                       match=r"ott_small\.xlsx: no worksheet 'Data' \(has Notes, Run\)"):
        read_xlsx(RAW / "ott_small.xlsx", prof)


def test_tdms_group_channels_wf_increment_zero_files_and_rat_pivot():
    rec = read_tdms(RAW / "rat_balance.tdms", "example_labview_balance")
    assert rec.run == "31" and rec.test == "RAT"
    assert_allclose(np.diff(rec.time), 0.05)                  # from wf_increment
    assert rec["yaw_moment"].unit == "N mm" and rec["radius"].constant
    assert rec.zero.kind == "file" and rec.post_zero.where.endswith("rat_balance_post.tdms")
    run = reduce_record(rec, "example_labview_balance", length=2.5)
    row = dict(run.row)
    # midship kinematics by hand: U, beta set at the pivot x = 0.25 m of a 10 m arm
    u, r = math.cos(math.radians(6.0)), 1.0 / 10.0
    v = -math.sin(math.radians(6.0)) - 0.25 * r
    assert_allclose(row["U"], math.hypot(u, v), rtol=1e-4)
    assert_allclose(row["beta_deg"], math.degrees(math.atan2(-v, u)), atol=1e-6)
    assert_allclose(row["r_prime"], r * 2.5 / math.hypot(u, v), rtol=1e-4)
    # balance at 0.25 m, y to port, Mz in N mm: back to midship and captive's signs
    assert_allclose([row["X"], row["Y"], row["N"]], [-2.0, 9.0, 3.0], atol=FORCE_TOL)
    assert_allclose(row["rps"], 10.0)                         # 600 rpm
    assert run.flags == ()


def test_tdms_truncated_is_an_error():
    with pytest.raises(RecordError, match=r"truncated\.tdms: truncated TDMS file"):
        read_tdms(RAW / "truncated.tdms", "example_labview_balance")


def test_tdms_missing_group(tmp_path):
    data = tomllib.loads((PROFILES / "example_labview_balance.toml").read_text())
    data["format"]["group"] = "Data"
    with pytest.raises(RecordError, match=r"rat_balance\.tdms: no TDMS group 'Data' "
                                          r"\(groups: Measurement\)"):
        read_tdms(RAW / "rat_balance.tdms", profile_from_dict(data))


def mat_profile() -> dict:
    data = kgf_profile(variable="rec")
    data["run"] = {"id": "header:run", "test": "OTT"}
    del data["channels"]["radius"]
    return data


@pytest.mark.parametrize("name", ["ott_v5.mat", "ott_v73.mat"])
def test_mat_v5_and_v73(name):
    prof = profile_from_dict(mat_profile())
    rec = read_mat(RAW / name, prof)
    assert rec.run == "7" and rec["sway_aft"].unit == "kgf"
    check_ott(dict(reduce_record(rec, prof).row))


def test_mat_v5_and_v73_give_the_same_record():
    prof = profile_from_dict(mat_profile())
    a, b = read_mat(RAW / "ott_v5.mat", prof), read_mat(RAW / "ott_v73.mat", prof)
    assert_allclose(a.time, b.time)
    for name in a.channels:
        assert_allclose(a[name].values, b[name].values, err_msg=name)


def test_mat_not_a_mat_file():
    with pytest.raises(RecordError, match=r"not_a_mat\.mat: not a readable MATLAB file"):
        read_mat(RAW / "not_a_mat.mat", profile_from_dict(mat_profile()))


def test_format_from_extension_and_shipped_profiles_load():
    prof = load_profile("example_kgf_csv")
    assert prof.format_kind("x.csv") == "csv"
    assert load_profile(None).name == "captive"
    assert load_profile("example_labview_balance").geometry["x_balance"] == 0.25


def test_csv_with_byte_order_mark_and_crlf(tmp_path):
    text = (RAW / "ott_small.csv").read_text().replace("\n", "\r\n")
    path = tmp_path / "win.csv"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    check_ott(dict(reduce_record(read_csv(path, "example_kgf_csv")).row))


@pytest.mark.parametrize("name", ["ott_matrix_v5.mat", "ott_matrix_v73.mat"])
def test_mat_matrix_with_names_and_units_cell_arrays(name):
    data = mat_profile()
    data["format"] = {"matrix": "data", "names_variable": "names", "units_variable": "units"}
    data["run"] = {"test": "OTT"}
    prof = profile_from_dict(data)
    rec = read_mat(RAW / name, prof)
    assert rec.run == name[:-4] and rec["sway_fore"].unit == "kgf"
    check_ott(dict(reduce_record(rec, prof).row))


def test_mat_matrix_without_names():
    data = mat_profile()
    data["format"] = {"matrix": "data", "names_variable": "labels"}
    with pytest.raises(RecordError, match=r"ott_matrix_v5\.mat: matrix 'data' needs its channel "
                                          "names, a cell array of strings 'labels'"):
        read_mat(RAW / "ott_matrix_v5.mat", profile_from_dict(data))
