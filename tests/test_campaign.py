import warnings

import numpy as np
import pandas as pd
import pytest
import synth
from numpy.testing import assert_allclose

import captive
from captive import CampaignError, CampaignWarning, load_campaign


@pytest.fixture
def good(tmp_path):
    return synth.write(tmp_path / "H-full", synth.runs())


def _edit_runs(folder, row, column, value):
    """Set one cell of runs.csv as text (row 0 is the first data row)."""
    table = pd.read_csv(folder / "runs.csv", dtype=str, keep_default_na=False)
    table.loc[row, column] = value
    table.to_csv(folder / "runs.csv", index=False)


def test_loads_and_non_dimensionalises_in_the_paper_system(good):
    c = load_campaign(good)
    assert c.name == "H-full" and c.ship.name == "H" and c.n_runs == len(synth.runs())
    assert c.condition.x_G == 0.029 and c.rho == 1000.0 and c.path == good
    ott = c.runs[c.runs["test"] == "OTT"]
    q = 0.5 * 1000 * 2.5 * 0.171 * ott["U"] ** 2           # 0.5 rho L d U^2, by hand
    assert_allclose(ott["Y_prime"], ott["Y"] / q)
    assert_allclose(ott["N_prime"], ott["N"] / (q * 2.5))
    assert_allclose(c.runs["beta"], np.radians(c.runs["beta_deg"]))
    assert_allclose(c.k, 2 * 0.171 / 2.5)
    assert_allclose(c.mass_prime, 135.32 / (0.5 * 1000 * 2.5**2 * 0.171))


def test_rat_inertia_removed_by_hand(good):
    c = load_campaign(good)
    run = c.runs[c.runs["test"] == "RAT"].iloc[5]
    m, xg, L = 135.32, 0.029, 2.5
    U, b = run["U"], np.radians(run["beta_deg"])
    u, v, r = U * np.cos(b), -U * np.sin(b), run["r_prime"] * U / L
    assert_allclose(run["Y_H"], run["Y"] + m * u * r)          # DOMAIN.md 3 step 5
    assert_allclose(run["N_H"], run["N"] + m * xg * u * r)
    assert_allclose(run["X_H"], run["X"] - m * v * r - m * xg * r**2)


def test_inertia_corrected_twin_gives_the_same_coefficients(tmp_path):
    raw = load_campaign(synth.write(tmp_path / "a", synth.runs(noise=0.004, seed=3)))
    twin_table = synth.runs(noise=0.004, seed=3, add_inertia=False)
    twin = load_campaign(synth.write(tmp_path / "b", twin_table,
                                     synth.toml_text(inertia_corrected=True)))
    assert "rigid-body" in raw.inertia_removed and "already" in twin.inertia_removed
    a, b = captive.fit(raw), captive.fit(twin)
    assert_allclose(a.coefficients["value"], b.coefficients["value"], rtol=1e-10, atol=1e-13)
    # and without removal the Yr estimate would be off by about m' (the centripetal force)
    assert abs(a["Yr"] - synth.TRUTH["Yr"]) < 0.01


def test_name_defaults_to_directory_and_extra_columns_are_kept(tmp_path):
    table = synth.runs()
    table["rudder_deg"] = 0.0
    table["operator"] = "KT"
    c = load_campaign(synth.write(tmp_path / "my-campaign", table, synth.toml_text(name=None)))
    assert c.name == "my-campaign"
    assert list(c.runs["operator"].unique()) == ["KT"]
    assert "rudder_deg" in c.runs.columns


def test_comment_header_and_lowercase_test_labels(good):
    text = (good / "runs.csv").read_text().replace(",OTT,", ",ott,")
    (good / "runs.csv").write_text("# synthetic\n# second comment\n" + text)
    c = load_campaign(good / "campaign.toml")
    assert set(c.runs["test"]) == {"OTT", "RAT"}
    lines = (good / "runs.csv").read_text().splitlines()
    fields = lines[5].split(",")          # file line 6: the third data row
    fields[2] = "abc"                     # U
    lines[5] = ",".join(fields)
    (good / "runs.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(CampaignError, match=r"row 3 \(line 6\) \(run R002\): U is 'abc'"):
        load_campaign(good)


@pytest.mark.parametrize("row, column, value, message", [
    (4, "beta_deg", "abc", r"runs\.csv: row 5 \(line 6\) \(run R004\): beta_deg is 'abc', not a"),
    (2, "Y", "", r"row 3 \(line 4\) \(run R002\): Y is empty"),
    (7, "N", "nan", r"row 8 \(line 9\) \(run R007\): N is 'nan', not a finite number"),
    (3, "U", "0", r"row 4 \(line 5\) \(run R003\): U is 0\.0 m/s, must be positive"),
    (3, "U", "-0.3", r"row 4 .*U is -0\.3 m/s, must be positive"),
    (1, "beta_deg", "90", r"row 2 .*beta_deg is 90\.0, \|beta\| must be below 90 deg"),
    (1, "beta_deg", "-95", r"row 2 .*beta_deg is -95\.0"),
    (0, "r_prime", "0.2", r"row 1 \(line 2\) \(run R000\): r_prime is 0\.2 in an OTT run"),
    (0, "test", "PMM", r"row 1 .*test is 'PMM', not OTT or RAT"),
    (30, "r_prime", "0", r"row 31 .*r_prime is 0 in a RAT run"),
    (6, "run", "R001", r"duplicate run id 'R001' in row 2 \(line 3\) and row 7 \(line 8\)"),
    (6, "run", "", r"row 7 \(line 8\): run is empty"),
])
def test_bad_runs_name_file_row_and_field(good, row, column, value, message):
    _edit_runs(good, row, column, value)
    with pytest.raises(CampaignError, match=message) as err:
        load_campaign(good)
    assert str(good / "runs.csv") in str(err.value)


def test_missing_column(good):
    table = pd.read_csv(good / "runs.csv").drop(columns=["N", "r_prime"])
    table.to_csv(good / "runs.csv", index=False)
    with pytest.raises(CampaignError, match=r"runs\.csv: missing columns r_prime, N"):
        load_campaign(good)


def test_missing_files(tmp_path, good):
    with pytest.raises(CampaignError, match="no such campaign directory"):
        load_campaign(tmp_path / "nowhere")
    (tmp_path / "plain.txt").write_text("x")
    with pytest.raises(CampaignError, match="not a directory"):
        load_campaign(tmp_path / "plain.txt")
    (good / "runs.csv").unlink()
    with pytest.raises(CampaignError, match=r"runs\.csv: missing file"):
        load_campaign(good)
    (good / "campaign.toml").unlink()
    with pytest.raises(CampaignError, match=r"campaign\.toml: missing file"):
        load_campaign(good)


def test_empty_runs_file(good):
    (good / "runs.csv").write_text("")
    with pytest.raises(CampaignError, match=r"runs\.csv: empty file"):
        load_campaign(good)
    (good / "runs.csv").write_text(",".join(captive.campaign.REQUIRED_COLUMNS) + "\n")
    with pytest.raises(CampaignError, match=r"runs\.csv: no runs"):
        load_campaign(good)


@pytest.mark.parametrize("old, new, message", [
    ("L = 2.5", "", r"campaign\.toml: missing key \[ship\] L"),
    ("rho = 1000.0", "", r"missing key \[water\] rho"),
    ("C_B = 0.773", 'C_B = "high"', r"\[condition\] C_B is 'high', not a number"),
    ("d_m = 0.171", "d_m = -0.171", r"\[condition\] d_m is -0\.171, must be positive"),
    ("C_B = 0.773", "C_B = 1.3", r"C_B is 1\.3, must be at most 1"),
    ("inertia_corrected = false", 'inertia_corrected = "no"', r"not true or false"),
    ("[ship]", "[ship\n", r"campaign\.toml: not valid TOML"),
    ("[water]\nrho = 1000.0", "", r"missing table \[water\]"),
])
def test_bad_toml_names_file_and_key(good, old, new, message):
    text = (good / "campaign.toml").read_text()
    assert old in text
    (good / "campaign.toml").write_text(text.replace(old, new))
    with pytest.raises(CampaignError, match=message) as err:
        load_campaign(good)
    assert "campaign.toml" in str(err.value)


def test_rat_without_mass_is_an_error_but_ott_only_is_fine(tmp_path):
    folder = synth.write(tmp_path / "c", synth.runs(), synth.toml_text(mass=False))
    with pytest.raises(CampaignError, match=r"RAT runs need inertia removal but \[condition\] "
                                            r"mass is not given"):
        load_campaign(folder)
    ott = synth.runs(test_matrix=synth.matrix(rat_r=()))
    c = load_campaign(synth.write(tmp_path / "d", ott, synth.toml_text(mass=False)))
    assert not c.has_rat and c.mass_prime is None
    twin = synth.write(tmp_path / "e", synth.runs(add_inertia=False),
                       synth.toml_text(mass=False, inertia_corrected=True))
    assert load_campaign(twin).has_rat


def test_mass_disagreeing_with_displacement_warns(good):
    text = (good / "campaign.toml").read_text().replace("mass = 135.32", "mass = 150.0")
    (good / "campaign.toml").write_text(text)
    with pytest.warns(CampaignWarning, match=r"mass = 150 kg disagrees with rho C_B L B d_m = "
                                             r"134\.8 kg by \+11\.3 %"):
        load_campaign(good)


def test_consistent_particulars_do_not_warn(good):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_campaign(good)


def test_unknown_key_warns(good):
    text = (good / "campaign.toml").read_text().replace("[water]", "[water]\ntemperature = 15")
    (good / "campaign.toml").write_text(text)
    with pytest.warns(CampaignWarning, match=r"unknown key \[water\] temperature"):
        load_campaign(good)


def test_from_runs_in_memory_matches_disk(good):
    disk = load_campaign(good)
    mem = captive.Campaign.from_runs(
        synth.runs(), ship=disk.ship, condition=disk.condition, rho=1000.0, name="H-full")
    assert_allclose(mem.runs["Y_prime"], disk.runs["Y_prime"], rtol=1e-12)
    assert mem.path is None and mem.name == "H-full"


def test_nominal_levels_group_reduced_yaw_rates_and_keep_zero_apart():
    from captive.campaign import nominal_levels

    r = np.array([0.0, 0.1992, 0.2003, 0.0, 0.3981, 0.4014, -0.2, -0.2008, 0.8])
    levels = nominal_levels(r, 0.02)
    assert_allclose(levels, [0.0, 0.19975, 0.19975, 0.0, 0.39975, 0.39975, -0.2004, -0.2004,
                             0.8])
    assert len(set(levels)) == 5
    assert_allclose(nominal_levels([0.2, 0.4, 0.6], 0.02), [0.2, 0.4, 0.6])   # untouched


@pytest.mark.parametrize("ids", [["001", "002", "010"], ["1", "2", "3"], ["True", "False", "x"],
                                 ["1.50", "2", "3"]])
def test_run_ids_that_look_like_numbers_keep_their_text(tmp_path, ids):
    # the fast read lets pandas infer the types; ids it takes for numbers are read again as text
    table = synth.runs().iloc[:3].copy()
    table["run"] = ids
    c = load_campaign(synth.write(tmp_path / "ids", table))
    assert list(c.runs.index) == ids
    assert list(c.column("run")) == ids
