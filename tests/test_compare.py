"""Measured against formula (captive.compare) on synthetic campaigns with known truth.

The campaigns come from a few-line generator written here from DOMAIN.md section 4 (not from
captive.models or tools.sample_data), with Campaign.from_runs(inertia_corrected=True).
"""

import json
import math

import numpy as np
import pandas as pd
import pytest

from captive.campaign import Campaign, LoadCondition, Ship
from captive.cli import main
from captive.compare import (
    coefficient_table,
    compare,
    curve_domain,
    eq_4_22_lines,
    fit_forms,
    force_curve_rms,
    force_curves,
    hull_form_regression,
    k_lines,
    k_regression,
    linear_derivative_table,
    load_campaigns,
    nonlinear_derivative_table,
    trim_ratio_table,
)
from captive.formulas import estimate, hull_sets, inoue1981, kijima1990

RHO, U, L = 1000.0, 0.30, 2.5
OTT = [0, 2, -2, 4, -4, 6, -6, 8, -8, 10, -10, 12, -12, 16, -16, 20, -20]
RAT_R = [0.2, 0.4, 0.6, 0.8, -0.4]
RAT_B = [-12, -8, -4, 0, 4, 8, 12]


def forces(form, t, b, r):
    """Y', N' written out from DOMAIN.md section 4 (b in radians)."""
    g = t.get
    if form == "inoue1981":
        y = (g("Yb", 0) * b + g("Yr", 0) * r + g("Ybb", 0) * b * abs(b)
             + g("Ybr", 0) * b * abs(r) + g("Yrr", 0) * r * abs(r))
        n = (g("Nb", 0) * b - g("Nr", 0) * r + g("Nrr", 0) * r * abs(r)
             + g("Nrrb", 0) * b * r * r + g("Nbbr", 0) * b * b * r)
    else:                                               # kijima1990: N' = ... + Nr r'
        y = (g("Yb", 0) * b + g("Yr", 0) * r + g("Ybb", 0) * b * abs(b)
             + g("Yrr", 0) * r * abs(r) + (g("Ybbr", 0) * b + g("Ybrr", 0) * r) * b * r)
        n = (g("Nb", 0) * b + g("Nr", 0) * r + g("Nbb", 0) * b * abs(b)
             + g("Nrr", 0) * r * abs(r) + (g("Nbbr", 0) * b + g("Nbrr", 0) * r) * b * r)
    return y, n


def campaign(truth, *, form="inoue1981", B=0.408, d=0.171, C_B=0.773, trim=0.0, ship="H",
             label="full", noise=0.0, seed=1, name=None):
    """A campaign made from ``truth``; ``noise`` is a fraction of each force's range."""
    rows = [("OTT", b, 0.0) for b in OTT] + [("RAT", b, r) for r in RAT_R for b in RAT_B]
    b = np.deg2rad([row[1] for row in rows])
    r = np.array([row[2] for row in rows])
    y, n = forces(form, truth, b, r)
    rng = np.random.default_rng(seed)
    y = y + noise * np.ptp(y) * rng.standard_normal(y.size)
    n = n + noise * np.ptp(n) * rng.standard_normal(n.size)
    q = 0.5 * RHO * L * d * U**2
    runs = pd.DataFrame({"run": [f"R{i:03d}" for i in range(len(rows))],
                         "test": [row[0] for row in rows], "U": U,
                         "beta_deg": [row[1] for row in rows], "r_prime": r,
                         "X": 0.0, "Y": y * q, "N": n * q * L})
    mass = RHO * C_B * L * B * d
    return Campaign.from_runs(
        runs, ship=Ship(ship, L, B),
        condition=LoadCondition(d_m=d, C_B=C_B, trim=trim, mass=mass, x_G=0.03, label=label),
        rho=RHO, name=name or f"{ship}-{label}", inertia_corrected=True)


H_FULL = {"L": L, "B": 0.408, "d_m": 0.171, "C_B": 0.773, "trim": 0.0,
          "mass_prime": 2 * 0.773 * 0.408 / L}
KIJIMA_TRUTH = estimate("kijima1990", H_FULL).values


@pytest.fixture(scope="module")
def kijima_campaign():
    return campaign(KIJIMA_TRUTH, form="kijima1990")


def test_coefficients_only_between_same_form_and_convention(kijima_campaign):
    fits, failures = fit_forms(kijima_campaign)
    assert failures == {}
    table = coefficient_table(kijima_campaign, fits)
    model_of = {"inoue1981": "inoue1981", "kijima1990": "kijima1990", "clarke1983": "linear",
                "yoshimura2012": "mmg_cubic", "slender_body": "inoue1981"}
    assert set(table["set"]) == set(model_of)
    for name, rows in table.groupby("set"):
        assert set(rows["model"]) == {model_of[name]}
    k = table[table["set"] == "kijima1990"].set_index("name")
    assert set(k.index) == set(kijima1990.NAMES)
    # the campaign IS the formula: fitted = formula, to round-off (no noise)
    assert np.allclose(k["fitted"], k["formula"], rtol=0, atol=1e-9)
    assert np.allclose(k["ratio"], 1.0, atol=1e-6)
    assert set(k["system"]) == {"L*d"} and set(k["added_mass"]) == {"measured"}
    # the difference is formula - fitted
    row = table.iloc[0]
    assert row["difference"] == pytest.approx(row["formula"] - row["fitted"])


def test_inside_ci_with_scatter():
    """With 1 % scatter the planted (= formula) kijima1990 values lie inside the 95 % CIs for
    most terms; a deliberately wrong formula value lies outside."""
    c = campaign(KIJIMA_TRUTH, form="kijima1990", noise=0.01, seed=7)
    fits, _ = fit_forms(c, ["kijima1990"])
    table = coefficient_table(c, fits).set_index("name")
    assert table["inside_ci"].mean() >= 0.75          # 12 terms at 95 %: P(< 9 inside) ~ 0.2 %
    wrong = {"kijima1990": estimate("kijima1990", c)}
    wrong["kijima1990"].values["Yb"] = 2 * KIJIMA_TRUTH["Yb"]
    assert not coefficient_table(c, fits, wrong).set_index("name").at["Yb", "inside_ci"]


def test_force_curves_against_the_truth_and_the_domain(kijima_campaign):
    fits, _ = fit_forms(kijima_campaign, ["inoue1981"])
    curves = force_curves(kijima_campaign, fits["inoue1981"])
    k = curves[curves["set"] == "kijima1990"]
    y, n = forces("kijima1990", KIJIMA_TRUTH, k["beta"].to_numpy(), k["r_prime"].to_numpy())
    eq = k["equation"].to_numpy()
    assert np.allclose(k["formula"][eq == "Y"], y[eq == "Y"], atol=1e-12)
    assert np.allclose(k["formula"][eq == "N"], n[eq == "N"], atol=1e-12)
    ref = fits["inoue1981"].predict(k["beta"], k["r_prime"])
    assert np.allclose(k["fitted"][eq == "Y"], ref["Y_prime"][eq == "Y"])
    domain = curve_domain(kijima_campaign)
    assert sorted(domain["r_prime"].unique()) == sorted([0.0] + RAT_R)
    at_r = domain[domain["r_prime"] == 0.4]
    assert at_r["beta_deg"].min() == pytest.approx(-12) and at_r["beta_deg"].max() == \
        pytest.approx(12)
    assert domain[domain["r_prime"] == 0.0]["beta_deg"].max() == pytest.approx(20)


def test_force_curve_rms_ranks_the_true_formula_first(kijima_campaign):
    fits, _ = fit_forms(kijima_campaign, ["kijima1990"])
    rms = force_curve_rms(kijima_campaign, fits["kijima1990"]).set_index(["set", "equation"])
    # the kijima1990 set is the truth and the reference fit reproduces it exactly
    assert rms.loc[("kijima1990", "Y"), "rms"] < 1e-9
    assert rms.loc[("kijima1990", "N"), "rms_runs"] < 1e-9
    for other in ("inoue1981", "clarke1983", "yoshimura2012"):
        for eq in ("Y", "N"):
            assert rms.loc[(other, eq), "relative"] > 1e-3
    y = kijima_campaign.runs["Y_prime"]
    assert rms.loc[("clarke1983", "Y"), "measured_range"] == pytest.approx(y.max() - y.min())
    assert rms.loc[("inoue1981", "Y"), "terms_given"] == "2/5"


def test_force_curves_of_a_fit_without_r_terms_stay_at_r_zero(kijima_campaign):
    from captive.fit import fit

    pure = fit(kijima_campaign, "inoue1981", terms=["Yb", "Ybb", "Nb"])
    rms = force_curve_rms(kijima_campaign, pure)
    assert (rms["n_runs"] == len(OTT)).all() and len(rms) == 2 * len(hull_sets())
    assert set(force_curves(kijima_campaign, pure)["r_prime"]) == {0.0}


def test_compare_bundles_everything_and_serialises(kijima_campaign):
    cmp = compare(kijima_campaign)
    assert cmp.reference == "inoue1981"
    assert set(cmp.rms["set"]) == set(hull_sets())
    assert {"fit:inoue1981", "formula:kijima1990"} <= set(cmp.stability["source"])
    text = json.dumps(cmp.to_dict(curves=True))
    assert "NaN" not in text
    assert "kijima1990" in cmp.summary()


def test_ott_only_campaign_compares_pure_drift_terms():
    c = campaign(KIJIMA_TRUTH, form="kijima1990")
    ott = Campaign.from_runs(c.runs[c.runs["test"] == "OTT"][
        ["run", "test", "U", "beta_deg", "r_prime", "X", "Y", "N"]].reset_index(drop=True),
        ship=c.ship, condition=c.condition, rho=RHO, name="ott", inertia_corrected=True)
    cmp = compare(ott)
    names = set(cmp.coefficients[cmp.coefficients["set"] == "kijima1990"]["name"])
    assert names == {"Yb", "Ybb", "Nb", "Nbb"}
    assert set(cmp.curves["r_prime"]) == {0.0}
    assert cmp.stability.set_index("source").loc["fit:inoue1981", "verdict"].startswith(
        "unknown")


# --- across campaigns -----------------------------------------------------------------------

SHIPS = {"P": (0.40, 0.75, 0.02), "Q": (0.45, 0.55, -0.03), "R": (0.38, 0.65, 0.05)}
DRAFTS = (0.08, 0.12, 0.16)


def _planted(k, offset):
    """Y'_b with slope pi/2 in k per ship; the others on one line for all ships."""
    return {"Yb": math.pi / 2 * k + 0.18 + offset, "Yr": 0.8 * k, "Nb": 1.1 * k - 0.01,
            "Nr": 0.40 * k, "Ybb": 0.8, "Ybr": 0.4, "Yrr": 0.03, "Nrr": -0.03, "Nrrb": -0.1,
            "Nbbr": -0.2}


@pytest.fixture(scope="module")
def fleet():
    out = []
    for i, (ship, (B, cb, offset)) in enumerate(SHIPS.items()):
        for j, d in enumerate(DRAFTS):
            out.append(campaign(_planted(2 * d / L, offset), B=B, d=d, C_B=cb, ship=ship,
                                label=f"d{j}", noise=0.001, seed=10 * i + j))
    return out


def test_k_regression_recovers_the_planted_slopes(fleet):
    table = linear_derivative_table(fleet)
    assert len(table) == 4 * len(fleet)
    assert set(table.columns) >= {"ship", "k", "name", "value", "ci_low", "ci_high", "formula"}
    reg = k_regression(table).set_index(["name", "group"])
    for ship in SHIPS:
        row = reg.loc[("Yb", ship)]
        assert row["n"] == 3
        assert row["slope_ci_low"] <= math.pi / 2 <= row["slope_ci_high"]
        assert row["slope"] == pytest.approx(math.pi / 2, abs=0.1)    # 0.1 % scatter
        assert row["paper_inside_ci"]
    within = reg.loc[("Yb", "within ships")]
    assert within["n"] == 9 and within["slope_ci_low"] <= math.pi / 2 <= within["slope_ci_high"]
    assert within["slope_stderr"] < reg.loc[("Yb", "P"), "slope_stderr"]
    assert math.isnan(within["intercept"])
    # over all ships Y'_b is no line (offsets), Y'_r and N'_b are
    assert reg.loc[("Yr", "all"), "slope"] == pytest.approx(0.8, abs=0.05)
    assert reg.loc[("Nb", "all"), "slope"] == pytest.approx(1.1, abs=0.05)
    assert reg.loc[("Nb", "all"), "intercept"] == pytest.approx(-0.01, abs=0.005)
    assert reg.loc[("Yb", "all"), "rmse"] > 5 * reg.loc[("Yb", "P"), "rmse"]


def test_k_lines_are_eq_3_1():
    lines = k_lines()
    d = inoue1981.linear_derivatives(L, 0.408, 0.171, 0.773)
    for name in ("Yr", "Nb"):
        _, slope, intercept = lines[name]
        assert slope * (2 * 0.171 / L) + intercept == pytest.approx(d[name], rel=1e-12)
    assert lines["Yb"][1] == pytest.approx(math.pi / 2) and "Nr" not in lines


def test_k_regression_of_a_hand_table():
    """Exact data: the line through (0.1, 0.3), (0.2, 0.5), (0.3, 0.7) is 2 k + 0.1."""
    table = pd.DataFrame({"ship": "S", "k": [0.1, 0.2, 0.3], "trim_ratio": 0.0, "name": "Nb",
                          "value": [0.3, 0.5, 0.7]})
    row = k_regression(table).set_index("group").loc["S"]
    assert row["slope"] == pytest.approx(2.0) and row["intercept"] == pytest.approx(0.1)
    assert row["slope_stderr"] == pytest.approx(0.0, abs=1e-9)


def test_nonlinear_table_and_kijima_regressions():
    """Kijima truth for Table-1-like hulls: the fitted lines recover Kijima's regressions."""
    hulls = [(0.482, 0.134, 0.522), (0.419, 0.140, 0.698), (0.466, 0.156, 0.835),
             (0.386, 0.130, 0.566), (0.408, 0.171, 0.773), (0.466, 0.076, 0.802)]
    fleet = []
    for i, (B, d, cb) in enumerate(hulls):
        p = {"L": L, "B": B, "d_m": d, "C_B": cb, "trim": 0.0, "mass_prime": 2 * cb * B / L}
        fleet.append(campaign(estimate("kijima1990", p).values, form="kijima1990", B=B, d=d,
                              C_B=cb, ship=f"S{i}", noise=0.002, seed=i))
    table = nonlinear_derivative_table(fleet)
    assert set(table["name"]) == {"Ybb", "Yrr", "Ybbr", "Ybrr", "Nbb", "Nrr", "Nbbr", "Nbrr"}
    row = table[(table["name"] == "Ybb") & (table["ship"] == "S0")].iloc[0]
    e = 0.134 * (1 - 0.522) / 0.482
    assert row["parameter"] == "d(1-C_B)/B" and row["d(1-C_B)/B"] == pytest.approx(e)
    assert row["kijima1990"] == pytest.approx(2.5 * e + 0.5)
    reg = hull_form_regression(table).set_index("name")
    for name, slope in (("Ybb", 2.5), ("Nrr", 0.5), ("Ybrr", 5.95)):
        assert reg.at[name, "slope"] == pytest.approx(slope, rel=0.1), name
    assert reg.at["Ybb", "kijima_slope_inside_ci"]
    assert math.isnan(reg.at["Nbbr", "kijima_slope"])          # quadratic in C_B B/L
    other = nonlinear_derivative_table(fleet, model="inoue1981")
    assert {"Ybr", "Nrrb"} <= set(other["name"]) and other["kijima1990"].isna().all()
    assert hull_form_regression(other).empty                    # not Kijima's form


def test_trim_ratios_against_eq_4_22():
    """Ship H ballast even keel and trimmed 0.7 d_m, truths from (3-1) and (3-1) x (4-22)."""
    d, B, cb = 0.071, 0.408, 0.715
    nl = {"Ybb": 0.8, "Ybr": 0.4, "Yrr": 0.03, "Nrr": -0.03, "Nrrb": -0.1, "Nbbr": -0.2}
    even = {**inoue1981.linear_derivatives(L, B, d, cb), **nl}
    trimmed = {**inoue1981.linear_derivatives(L, B, d, cb, 0.7 * d), **nl}
    camps = [campaign(even, B=B, d=d, C_B=cb, label="ballast", noise=0.003, seed=3),
             campaign(trimmed, B=B, d=d, C_B=cb, trim=0.7 * d, label="ballast_trim",
                      noise=0.003, seed=4),
             campaign(even, B=B, d=0.171, C_B=0.773, label="full", seed=5)]
    table = trim_ratio_table(camps).set_index("name")
    assert set(table["even_keel"]) == {"H-ballast"} and len(table) == 4
    assert table.at["Yb", "trim_ratio"] == pytest.approx(0.7)
    assert table.at["Yb", "eq_4_22"] == pytest.approx(1 + 2 * 0.7 / 3)
    for name, row in table.iterrows():
        assert abs(row["ratio"] - row["eq_4_22_formula_lb"]) < 4 * row["ratio_stderr"], name
    assert table.at["Nb", "eq_4_22"] == pytest.approx(table.at["Nb", "eq_4_22_formula_lb"],
                                                      rel=0.05)
    assert np.isfinite(table["kijima1990"]).all()
    lines = eq_4_22_lines(lever=0.25)
    for name, (_, slope, intercept) in lines.items():   # the lines pass through the points
        assert intercept + slope * 0.7 == pytest.approx(
            inoue1981.trim_factors(L, B, d, cb, 0.7 * d, lever=0.25)[name])
    assert "Nb" not in eq_4_22_lines()


def test_load_campaigns_and_cli_compare(tmp_path, fleet, capsys):
    for c in fleet[:3]:
        folder = tmp_path / "tank" / c.name
        folder.mkdir(parents=True)
        runs = c.runs[["run", "test", "U", "beta_deg", "r_prime", "X", "Y", "N"]]
        runs.to_csv(folder / "runs.csv", index=False)
        (folder / "campaign.toml").write_text(
            f'name = "{c.name}"\n[ship]\nname = "{c.ship.name}"\nL = {c.ship.L}\n'
            f'B = {c.ship.B}\n[condition]\nlabel = "{c.condition.label}"\n'
            f'd_m = {c.condition.d_m}\nC_B = {c.condition.C_B}\nmass = {c.condition.mass}\n'
            f'x_G = 0.03\n[water]\nrho = 1000.0\n[records]\ninertia_corrected = true\n')
    assert [c.name for c in load_campaigns(tmp_path / "tank")] == [c.name for c in fleet[:3]]
    assert main(["compare", str(tmp_path / "tank"), "--json", "-"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert set(got["campaigns"]) == {c.name for c in fleet[:3]}
    assert {"linear_derivatives", "k_regression", "nonlinear_derivatives", "trim_ratios"} <= \
        set(got["across"])
    one = str(tmp_path / "tank" / fleet[0].name)
    assert main(["compare", one]) == 0
    out = capsys.readouterr().out
    assert "course stability" in out and "kijima1990" in out
    assert main(["compare", str(tmp_path / "nothing")]) == 2
    assert "no such campaign" in capsys.readouterr().err


def test_the_curve_domain_is_each_levels_own_linspace_to_the_last_bit():
    """_domain_arrays makes every level's grid in one linspace; each must be the level's own
    ``linspace(min, max, n)`` (one point for a level run at a single drift angle), levels in
    ascending order, r' = 0 alone when asked."""
    from captive.campaign import R_PRIME_TOLERANCE, nominal_levels
    from captive.compare import _domain_arrays

    base = campaign(KIJIMA_TRUTH, noise=0.01)
    table = base.runs.reset_index()
    single = table[table["test"] == "RAT"].iloc[[0]].copy()
    single["r_prime"] = 0.95                      # a level run at one drift angle only
    single["run"] = "single"
    camp = Campaign.from_runs(pd.concat([table, single], ignore_index=True), ship=base.ship,
                              condition=base.condition, rho=RHO, inertia_corrected=True)
    r = nominal_levels(camp.column("r_prime"), R_PRIME_TOLERANCE)
    b = camp.column("beta")
    for drift_only in (False, True):
        levels = [0.0] if drift_only else sorted(set(r.tolist()))
        grids = [np.linspace(b[r == v].min(), b[r == v].max(),
                             25 if b[r == v].max() > b[r == v].min() else 1) for v in levels]
        got_r, got_b = _domain_arrays(camp, 25, pure_drift_only=drift_only)
        assert got_b.tobytes() == np.concatenate(grids).tobytes()
        assert got_r.tolist() == [v for v, g in zip(levels, grids, strict=True) for _ in g]
