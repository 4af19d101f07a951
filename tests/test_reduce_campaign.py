"""Raw records through the campaign loader and the command line; a tank's reduced table."""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

import captive
from captive.cli import main
from captive.errors import CampaignError, ConditionsWarning, RecordError
from captive.io import read_table
from captive.io.profile import profile_from_dict
from captive.reduce import reduce_directory

# the independent generator lives beside the io tests
sys.path.insert(0, str(Path(__file__).parent / "io"))
from _rawgen import Truth, write_csv  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
KVLCC2 = REPO / ".." / "shared" / "data" / "kvlcc2-hmri-drift" / "captive.csv"
RAW = REPO / "tests" / "data" / "raw"

TOML = """name = "raw-demo"
[ship]
name = "demo"
L = 2.5
B = 0.408
[condition]
d_m = 0.171
C_B = 0.773
mass = 134.8
x_G = 0.029
[water]
rho = 1000.0
[records]
raw = "raw/"
profile = "{profile}"
"""


def write_campaign(root: Path, profile: str = "example_kgf_csv") -> Path:
    raw = root / "raw"
    raw.mkdir(parents=True)
    for i, beta in enumerate((-8.0, -4.0, 0.0, 4.0, 8.0)):
        write_csv(raw / f"ott{i}.csv", Truth(seed=i, beta_deg=beta, Y=1.5 * beta, N=0.5 * beta),
                  run=f"O{i}", test="OTT")
    write_csv(raw / "rat0.csv", Truth(seed=9, beta_deg=0.0, radius=5.0, Y=6.0, N=-2.0),
              run="R0", test="RAT")
    (root / "campaign.toml").write_text(TOML.format(profile=profile))
    return root


def test_load_campaign_reduces_raw_records(tmp_path):
    with pytest.warns(ConditionsWarning, match="Froude number"):   # the demo runs at Fn 0.24
        camp = captive.load_campaign(write_campaign(tmp_path / "c"))
    runs = camp.runs
    assert camp.n_runs == 6 and camp.has_rat
    assert {"Y_se", "N_se", "X_se", "flags", "window_start"} <= set(runs.columns)
    assert (runs["Y_se"] > 0).all()
    rat = runs.loc["R0"]
    assert_allclose(rat["r_prime"], 2.5 / 5.0, rtol=1e-3)       # r' = L / R, pivot at midship
    # inertia removed by the campaign (captive.inertia): Y_H = Y + m u r
    assert_allclose(rat["Y_H"], rat["Y"] + 134.8 * rat["U"] * (rat["U"] / 5.0), rtol=1e-3)
    ott = runs[runs["test"] == "OTT"].sort_values("beta_deg")
    assert_allclose(ott["Y"], 1.5 * ott["beta_deg"], atol=4 * ott["Y_se"].max())


def test_load_campaign_with_a_local_profile_file(tmp_path):
    root = write_campaign(tmp_path / "c", profile="tank.toml")
    text = (REPO / "captive" / "profiles" / "example_kgf_csv.toml").read_text()
    (root / "tank.toml").write_text(text.replace("x_sway_fore = 0.8", "x_sway_fore = 0.9"))
    with pytest.warns(ConditionsWarning, match="Froude number"):
        local = captive.load_campaign(root)
    (root / "campaign.toml").write_text(TOML.format(profile="example_kgf_csv"))
    with pytest.warns(ConditionsWarning, match="Froude number"):
        shipped = captive.load_campaign(root)
    # same gauges, the fore gauge 0.1 m further forward: N grows by 0.1 m x Y_fore
    assert not np.allclose(local.runs["N"], shipped.runs["N"])
    assert_allclose(local.runs["Y"], shipped.runs["Y"])


def test_load_campaign_raw_without_profile(tmp_path):
    root = write_campaign(tmp_path / "c")
    (root / "campaign.toml").write_text(TOML.replace('profile = "{profile}"\n', ""))
    with pytest.raises(CampaignError, match=r"campaign\.toml: \[records\] raw needs \[records\] "
                                            "profile"):
        captive.load_campaign(root)


def test_load_campaign_broken_record_names_file(tmp_path):
    root = write_campaign(tmp_path / "c")
    (root / "raw" / "bad.csv").write_text((RAW / "bad_number.csv").read_text())
    with pytest.raises(RecordError, match=r"bad\.csv: channel 'FyF': line 206"):
        captive.load_campaign(root)


def test_cli_reduce_writes_runs_and_steps(tmp_path, capsys):
    root = write_campaign(tmp_path / "c")
    out = tmp_path / "runs.csv"
    code = main(["reduce", str(root / "raw"), "--profile", "example_kgf_csv", "--out", str(out),
                 "--length", "2.5"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    table = pd.read_csv(out)
    assert len(table) == 6 and "Y_se" in table.columns
    assert_allclose(table.set_index("run").loc["R0", "r_prime"], 0.5, rtol=1e-3)
    steps = (tmp_path / "runs.steps.json").read_text()
    assert "window: detected from speed" in steps
    assert "reduced 6 records" in captured.out


def test_cli_reduce_to_stdout(tmp_path, capsys):
    root = write_campaign(tmp_path / "c")
    code = main(["reduce", str(root / "raw"), "--profile", "example_kgf_csv"])
    captured = capsys.readouterr()
    assert code == 0
    assert captured.out.splitlines()[0].startswith("run,test,U,beta_deg,r_prime,X,Y,N,")
    assert "RAT runs have r_prime NaN" in captured.err         # no --length: said, not silent


def test_cli_reduce_errors_are_one_line(tmp_path, capsys):
    code = main(["reduce", str(tmp_path / "nowhere"), "--profile", "example_kgf_csv"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "no such directory" in err
    (tmp_path / "raw").mkdir()
    (tmp_path / "raw" / "x.csv").write_text((RAW / "time_backwards.csv").read_text())
    code = main(["reduce", str(tmp_path / "raw"), "--profile", "example_kgf_csv"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "x.csv: channel 'Time': time not increasing at line 106" in err
    code = main(["reduce", str(tmp_path / "raw"), "--profile", "nope"])
    assert code == 2 and "nope: no such profile file" in capsys.readouterr().err


def test_reduce_directory_api_matches_campaign(tmp_path):
    root = write_campaign(tmp_path / "c")
    table = reduce_directory(root / "raw", "example_kgf_csv", length=2.5).table
    with pytest.warns(ConditionsWarning, match="Froude number"):
        camp = captive.load_campaign(root)
    assert_allclose(camp.runs.loc[table["run"], "Y"].to_numpy(), table["Y"].to_numpy())


# --- a tank's reduced table (item 8) ---------------------------------------------------------

needs_kvlcc2 = pytest.mark.skipif(not KVLCC2.is_file(), reason="shared KVLCC2 data absent")
L, B, D = 7.0, 1.27, 0.46


@needs_kvlcc2
def test_kvlcc2_table_through_profile():
    runs = read_table(KVLCC2, "kvlcc2_hmri_table", rho=1000.0, length=L, draft=D)
    assert len(runs) == 18 and set(runs["test"]) == {"OTT"}
    assert runs["beta_deg"].min() == -30 and runs["beta_deg"].max() == 30
    assert runs.attrs["nondimensional"] == "L^2"
    # by hand from the file: Y = Y' 0.5 rho L^2 U^2, N = N' 0.5 rho L^3 U^2
    with KVLCC2.open() as fh:
        rows = [r for r in csv.DictReader(fh) if r["test type"] == "drift angle"]
    first = rows[0]
    U = float(first["Speed(m/s)"])
    mine = runs.set_index("run").loc[first["Run No."]]
    assert_allclose(mine["Y"], float(first["Y'"]) * 0.5 * 1000 * L**2 * U**2, rtol=1e-12)
    assert_allclose(mine["N"], float(first["N'"]) * 0.5 * 1000 * L**3 * U**2, rtol=1e-12)


@needs_kvlcc2
def test_kvlcc2_table_to_campaign_in_l_d_system():
    runs = read_table(KVLCC2, "kvlcc2_hmri_table", rho=1000.0, length=L, draft=D)
    camp = captive.Campaign.from_runs(
        runs, ship=captive.Ship("KVLCC2", L, B),
        condition=captive.LoadCondition(d_m=D, C_B=0.81, mass=3270.0, x_G=0.244),
        rho=1000.0, inertia_corrected=runs.attrs["inertia_corrected"])
    # the L^2 values times L/d are the L*d values (DOMAIN.md section 2)
    assert_allclose(camp.runs["Y_prime"], runs["Y_delivered"] * L / D, rtol=1e-12)
    assert_allclose(camp.runs["N_prime"], runs["N_delivered"] * L / D, rtol=1e-12)
    # beta > 0 gives Y' > 0 and N' > 0 in this table (its README)
    pos = camp.runs[camp.runs["beta_deg"] > 0]
    assert (pos["Y_prime"] > 0).all() and (pos["N_prime"] > 0).all()


@needs_kvlcc2
def test_kvlcc2_table_through_load_campaign(tmp_path):
    root = tmp_path / "kvlcc2"
    root.mkdir()
    (root / "campaign.toml").write_text(
        f'[ship]\nname = "KVLCC2"\nL = {L}\nB = {B}\n[condition]\nd_m = {D}\nC_B = 0.81\n'
        'mass = 3270.0\nx_G = 0.244\n[water]\nrho = 1000.0\n'
        f'[records]\nraw = "{KVLCC2.resolve()}"\nprofile = "kvlcc2_hmri_table"\n')
    camp = captive.load_campaign(root)
    assert camp.n_runs == 18 and camp.inertia_corrected


@needs_kvlcc2
def test_kvlcc2_all_labels_and_unmapped_label():
    import tomllib

    text = (REPO / "captive" / "profiles" / "kvlcc2_hmri_table.toml").read_text()
    data = tomllib.loads(text)
    del data["table"]["include"]
    runs = read_table(KVLCC2, profile_from_dict(data), rho=1000.0, length=L, draft=D)
    assert len(runs) == 81 and "rudder_deg" in runs.columns
    del data["table"]["tests"]["rudder angle"]
    with pytest.raises(RecordError, match=r"test label 'rudder angle' is not mapped"):
        read_table(KVLCC2, profile_from_dict(data), rho=1000.0, length=L, draft=D)
    data["table"]["columns"]["Y"] = "Yprime"
    data["table"]["tests"]["rudder angle"] = "OTT"
    with pytest.raises(RecordError, match=r"captive\.csv: missing column 'Yprime' \(Y\)"):
        read_table(KVLCC2, profile_from_dict(data), rho=1000.0, length=L, draft=D)


def test_table_bad_value_names_row(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("Run No.,beta(deg),delta(deg),r,Speed(m/s),rps,X',Y',N',RX',RY',TX',test type\n"
                    "1,0,0,0,1.0,9.9,0.1,0.2,0.3,0,0,0,drift angle\n"
                    "2,abc,0,0,1.0,9.9,0.1,0.2,0.3,0,0,0,drift angle\n")
    with pytest.raises(RecordError, match=r"t\.csv: row 2 \(line 3\): column 'beta\(deg\)' "
                                          r"\(beta_deg\) is 'abc', not a number"):
        read_table(path, "kvlcc2_hmri_table", rho=1000.0, length=L, draft=D)


def test_raw_campaign_to_weighted_fit(tmp_path):
    """Raw RAT and OTT records -> load_campaign (inertia removed) -> WLS fit weighted by the
    reduced standard errors, recovering the linear derivatives the records were made from."""
    L_, d, rho, m, x_g = 2.5, 0.171, 1000.0, 134.8, 0.029
    Yb, Yr, Nb, Nr = 0.30, 0.07, 0.13, 0.05            # Y' = Yb b + Yr r', N' = Nb b - Nr r'
    U = 0.9
    q = 0.5 * rho * L_ * d * U**2
    raw = tmp_path / "c" / "raw"
    raw.mkdir(parents=True)
    runs = [(b, 0.0) for b in (-12, -8, -4, 0, 4, 8, 12)]
    runs += [(b, rp) for rp in (0.2, 0.4) for b in (-8, 0, 8)]
    for i, (b_deg, rp) in enumerate(runs):
        b = math.radians(b_deg)
        r = rp * U / L_
        Y_H, N_H = q * (Yb * b + Yr * rp), q * L_ * (Nb * b - Nr * rp)
        u = U * math.cos(b)
        # readings = fluid force minus what the inertia removal adds back (DOMAIN.md 3.5)
        t = Truth(seed=100 + i, U=U, beta_deg=b_deg, X=-1.0, Y=Y_H - m * u * r,
                  N=N_H - m * x_g * u * r, radius=L_ / rp if rp else 0.0, fs=50.0,
                  t_steady=25.0)
        write_csv(raw / f"r{i:02d}.csv", t, run=str(i), test="RAT" if rp else "OTT")
    (raw.parent / "campaign.toml").write_text(
        TOML.format(profile="example_kgf_csv").replace("mass = 134.8", f"mass = {m}"))
    camp = captive.load_campaign(raw.parent)
    result = captive.fit(camp, model="linear", method="wls")
    coef = result.coefficients
    for name, truth in {"Yb": Yb, "Yr": Yr, "Nb": Nb, "Nr": Nr}.items():
        error = coef.loc[name, "value"] - truth
        assert abs(error) < 4 * coef.loc[name, "stderr"], (name, error)
        assert abs(error) < 0.1 * truth, (name, error)  # and the stderr itself is small
