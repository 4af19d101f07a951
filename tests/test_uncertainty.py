"""The uncertainty budget against an independent chain written out by hand in the test.

The hand chain (readings -> inertia removal -> L*d non-dimensional forces -> least squares on
the Inoue 1981 regressors) shares no code with captive: numpy's lstsq and the equations of
DOMAIN sections 3-4 only.
"""

import json
import math
import warnings

import numpy as np
import pandas as pd
import pytest
import statsmodels.api as sm
import synth
from scipy import stats

import captive
from captive.errors import CampaignWarning, UncertaintyError
from captive.uncertainty import (
    coverage_factor,
    monte_carlo,
    repeat_runs,
    uncertainty_budget,
    welch_satterthwaite,
)

S = synth.SHIP_H
SOURCES = """
[uncertainty]
load_Y = {rel = 0.005}
load_N = {rel = 0.004, distribution = "normal"}
linearity_Y = {u = 0.02, note = "calibration SEE"}
speed = {u = 0.002}
drift_angle = {half_width = 0.1732, distribution = "uniform"}
arm_radius = {u = 0.005}
draft = {u = 0.0005}
mass = {u = 0.2}
density = {u = 0.5}
"""
SYSTEMATIC = ("load_Y", "load_N", "speed", "drift_angle", "arm_radius", "draft", "mass",
              "density")


def _load(tmp_path, table, extra=SOURCES):
    folder = synth.write(tmp_path / "c", table, synth.toml_text(extra=extra))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CampaignWarning)
        return captive.load_campaign(folder)


def hand_fit(t, *, L=S["L"], d=S["d_m"], rho=S["rho"], mass=S["mass"], xg=S["x_G"]):
    """Inoue 1981 fit of readings ``t`` (runs.csv columns), by hand."""
    U = t["U"].to_numpy(float)
    b = np.radians(t["beta_deg"].to_numpy(float))
    r = t["r_prime"].to_numpy(float)
    u, yaw = U * np.cos(b), r * U / L
    Yh = t["Y"].to_numpy(float) + mass * u * yaw
    Nh = t["N"].to_numpy(float) + mass * xg * u * yaw
    q = 0.5 * rho * L * d * U**2
    XY = np.column_stack([b, r, b * abs(b), b * abs(r), r * abs(r)])
    XN = np.column_stack([b, -r, r * abs(r), b * r**2, b**2 * r])
    out = {}
    for X, y, names in ((XY, Yh / q, ("Yb", "Yr", "Ybb", "Ybr", "Yrr")),
                        (XN, Nh / (q * L), ("Nb", "Nr", "Nrr", "Nrrb", "Nbbr"))):
        theta, *_ = np.linalg.lstsq(X, y, rcond=None)
        resid = y - X @ theta
        s2 = resid @ resid / (len(y) - X.shape[1])
        cov = s2 * np.linalg.inv(X.T @ X)
        out.update({n: (theta[i], cov, i, X, q) for i, n in enumerate(names)})
    m_prime = mass / (0.5 * rho * L**2 * d)
    v = {n: out[n][0] for n in out}
    out["C"] = (v["Yb"] * (v["Nr"] + m_prime * xg / L) + v["Nb"] * (v["Yr"] - m_prime),)
    return out


def perturbed(t, name, delta):
    """The readings and particulars had source ``name`` been off by ``delta``."""
    t = t.copy()
    p = {"L": S["L"], "d": S["d_m"], "rho": S["rho"], "mass": S["mass"], "xg": S["x_G"]}
    rat = t["r_prime"] != 0
    if name == "load_Y":
        t["Y"] *= 1 + delta
    elif name == "load_N":
        t["N"] *= 1 + delta
    elif name == "speed":
        t["U"] += delta
    elif name == "drift_angle":
        t["beta_deg"] += delta
    elif name == "arm_radius":                          # R = L / r' measured long by delta
        R = S["L"] / t.loc[rat, "r_prime"].abs()
        t.loc[rat, "r_prime"] = np.sign(t.loc[rat, "r_prime"]) * S["L"] / (R + delta)
    elif name == "draft":
        p["d"] += delta
    elif name == "mass":
        p["mass"] += delta
    elif name == "density":
        p["rho"] += delta
    return hand_fit(t, **p)


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    table = synth.runs(noise=0.004, seed=11)
    c = _load(tmp_path_factory.mktemp("u"), table)
    result = captive.fit(c, "inoue1981")
    return table, c, result, uncertainty_budget(result, c)


def test_inputs_parsed_with_distribution(case):
    _, c, _, _ = case
    src = {s.name: s for s in c.uncertainty.sources}
    assert src["drift_angle"].u == pytest.approx(0.1732 / math.sqrt(3))   # GUM 4.3.7
    assert src["load_Y"].relative and src["linearity_Y"].correlation == "per-run"
    assert src["speed"].correlation == "systematic" and math.isinf(src["speed"].dof)


def test_precision_part_is_the_regression_standard_error(case):
    table, _, result, budget = case
    hand = hand_fit(table)
    for name in ("Yb", "Nr", "Nbbr"):
        theta, cov, i, *_ = hand[name]
        assert budget.coefficients.at[name, "value"] == pytest.approx(theta, rel=1e-9)
        assert budget.coefficients.at[name, "u_A"] == pytest.approx(math.sqrt(cov[i, i]),
                                                                    rel=1e-8)
    assert budget.coefficients.at["Yb", "dof_A"] == len(table) - 5


@pytest.mark.parametrize("source", SYSTEMATIC)
def test_each_systematic_contribution_against_the_hand_chain(case, source):
    """(f(+u) - f(-u)) / 2 through the hand chain, every coefficient and C."""
    table, c, _, budget = case
    u = {s.name: s.u for s in c.uncertainty.sources}[source]
    up, down = perturbed(table, source, u), perturbed(table, source, -u)
    rows = budget.budget[budget.budget["source"] == source].set_index("name")
    for name in ("Yb", "Yr", "Ybb", "Nb", "Nr", "Nrrb", "C"):
        expected = abs(up[name][0] - down[name][0]) / 2
        assert rows.at[name, "contribution"] == pytest.approx(expected, rel=1e-6, abs=1e-12)


def test_density_contribution_analytic(case):
    """All forces scale as 1/rho: each coefficient moves by theta rho (1/(rho-u) - 1/(rho+u))/2."""
    _, _, _, budget = case
    rows = budget.budget[budget.budget["source"] == "density"].set_index("name")
    rho, u = S["rho"], 0.5
    for name in ("Yb", "Nbbr"):
        theta = budget.coefficients.at[name, "value"]
        assert rows.at[name, "contribution"] == pytest.approx(
            abs(theta) * rho * (1 / (rho - u) - 1 / (rho + u)) / 2, rel=1e-9)


def test_per_run_linearity_through_the_linear_map(case):
    table, _, _, budget = case
    _, _, i, X, q = hand_fit(table)["Ybr"]
    A = np.linalg.pinv(X)
    expected = math.sqrt(np.sum(A[i] ** 2 * (0.02 / q) ** 2))
    rows = budget.budget[budget.budget["source"] == "linearity_Y"].set_index("name")
    assert rows.at["Ybr", "contribution"] == pytest.approx(expected, rel=1e-9)
    assert rows.at["Nb", "contribution"] == 0.0               # a Y gauge error leaves N alone


def test_combined_and_expanded_by_hand(case):
    """u_c^2 = u_A^2 + sum (c_i u_i)^2; nu_eff by Welch-Satterthwaite; k = max(2, t)."""
    table, _, _, budget = case
    for name in ("Yb", "Nrr", "C"):
        row = budget.coefficients.loc[name]
        parts = budget.budget[budget.budget["name"] == name]
        ub2 = float(np.sum(parts.loc[parts["source"] != parts["source"].iloc[0],
                                     "contribution"] ** 2))
        assert row["u_B"] ** 2 == pytest.approx(ub2, rel=1e-9)
        uc = math.sqrt(row["u_A"] ** 2 + ub2)
        assert row["u_c"] == pytest.approx(uc, rel=1e-12)
        nu = uc**4 / (row["u_A"] ** 4 / row["dof_A"])          # the bias parts: infinite dof
        assert row["dof_eff"] == pytest.approx(nu, rel=1e-9)
        k = max(2.0, stats.t.ppf(0.975, nu))
        assert row["k"] == pytest.approx(k, rel=1e-9)
        assert row["U"] == pytest.approx(k * uc, rel=1e-9)
        assert parts["share"].sum() == pytest.approx(1.0, abs=1e-12)


def test_stability_criterion_precision_part_by_the_delta_method(case):
    table, _, result, budget = case
    hand = hand_fit(table)
    v = {n: hand[n][0] for n in ("Yb", "Yr", "Nb", "Nr")}
    m = S["mass"] / (0.5 * S["rho"] * S["L"] ** 2 * S["d_m"])
    xg = S["x_G"] / S["L"]
    assert budget.coefficients.at["C", "value"] == pytest.approx(hand["C"][0], rel=1e-9)
    gy = np.array([v["Nr"] + m * xg, v["Nb"]])                  # dC/d(Yb, Yr)
    gn = np.array([v["Yr"] - m, v["Yb"]])                       # dC/d(Nb, Nr)
    cy, cn = hand["Yb"][1][:2, :2], hand["Nb"][1][:2, :2]
    u_a = math.sqrt(gy @ cy @ gy + gn @ cn @ gn)
    assert budget.coefficients.at["C", "u_A"] == pytest.approx(u_a, rel=1e-6)
    from captive.stability import stability_uncertainty

    row = stability_uncertainty(budget).iloc[0]
    c = budget.coefficients.loc["C"]
    assert row["p_stable"] == pytest.approx(stats.t.cdf(c["value"] / c["u_c"], c["dof_eff"]))


def test_combined_covariance_per_equation(case):
    _, _, _, budget = case
    cov = budget.covariance["Y"]
    assert list(cov.index) == ["Yb", "Yr", "Ybb", "Ybr", "Yrr"]
    assert np.sqrt(np.diag(cov.to_numpy())) == pytest.approx(
        budget.coefficients.loc[list(cov.index), "u_c"].to_numpy(), rel=1e-9)
    # a density error moves the Y and N derivatives together: the equations correlate
    assert budget.covariance_B.at["Yb", "Nb"] != 0
    assert np.allclose(budget.covariance_all.to_numpy(), budget.covariance_all.to_numpy().T)


def test_monte_carlo_agrees_with_the_sensitivities(case):
    """200 draws: a standard deviation's sampling error is 1/sqrt(2 * 200) = 5 %; 20 % = 4 s.e."""
    _, c, result, budget = case
    mc = monte_carlo(result, c, 200, seed=7)
    assert mc.n_failed == 0 and len(mc.samples) == 200
    for name in ("Yb", "Ybb", "Nb", "Nr", "Nbbr", "C"):
        assert mc.std[name] == pytest.approx(budget.coefficients.at[name, "u_B"], rel=0.20)
    mcb = uncertainty_budget(result, c, method="monte-carlo", n_draws=50, seed=1)
    assert mcb.method == "monte-carlo" and mcb.monte_carlo is not None


def test_no_sources_rests_on_the_precision_part(tmp_path):
    c = _load(tmp_path, synth.runs(noise=0.004), extra="")
    b = uncertainty_budget(captive.fit(c), c)
    assert (b.coefficients["u_B"] == 0).all()
    assert b.coefficients["u_c"].to_numpy() == pytest.approx(b.coefficients["u_A"].to_numpy())
    assert any("precision part (regression) alone" in n for n in b.notes)


def test_budget_json_is_strict(case):
    _, _, _, budget = case
    json.dumps(budget.to_dict(), allow_nan=False)


@pytest.mark.parametrize("entry, message", [
    ("speed = {half_width = 0.01}", "half-width needs a uniform or triangular"),
    ("speed = {u = 0.01, rel = 0.01}", "exactly one of"),
    ("speed = {u = -0.01}", "must be positive"),
    ("speed = {u = 0.01, correlation = 'per-run'}", "precision part"),
    ("speed = {u = 0.01, distribution = 'cauchy'}", "distribution is 'cauchy'"),
    ("drift_angle = {rel = 0.01}", "absolute u"),
    ("time_base = {u = 0.01}", "relative uncertainty"),
    ("speed = {u = 0.01, sigma = 2}", "unknown key 'sigma'"),
])
def test_bad_inputs_name_file_and_source(tmp_path, entry, message):
    with pytest.raises(UncertaintyError, match=message) as info:
        _load(tmp_path, synth.runs(), extra=f"[uncertainty]\n{entry}\n")
    assert "campaign.toml: [uncertainty]" in str(info.value)


def test_unknown_source_warns_and_include_is_overridden(tmp_path):
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "tank.toml").write_text("[uncertainty]\nspeed = {u = 0.01}\n"
                                              "density = {u = 0.3}\n")
    extra = "[uncertainty]\ninclude = 'tank.toml'\nspeed = {u = 0.002}\nsped = {u = 1}\n"
    folder = synth.write(tmp_path / "c", synth.runs(), synth.toml_text(extra=extra))
    with pytest.warns(CampaignWarning, match="unknown uncertainty source .* sped"):
        c = captive.load_campaign(folder)
    src = {s.name: s.u for s in c.uncertainty.sources}
    assert src == {"speed": 0.002, "density": 0.3}


# --- repeat runs -----------------------------------------------------------------------------

def _with_repeats(seed=3):
    """The matrix with every OTT setting run three times and RAT ones twice (exact settings)."""
    m = synth.matrix()
    rep = pd.concat([m[m.test == "OTT"]] * 3 + [m[m.test == "RAT"]] * 2, ignore_index=True)
    return synth.runs(test_matrix=rep, noise=0.004, seed=seed)


def test_repeat_statistics_against_textbook_definitions(tmp_path):
    table = _with_repeats()
    c = _load(tmp_path, table)
    result = captive.fit(c)
    rep = repeat_runs(result, c)
    assert rep.has_repeats and len(rep.groups) == 15 + 28
    # pooled standard deviation: sqrt(sum (n_g - 1) s_g^2 / sum (n_g - 1)) of Y' in each setting
    y = c.runs["Y_prime"]
    key = [c.runs["test"], c.runs["beta_deg"].round(6), c.runs["r_prime"].round(6)]
    g = y.groupby(key)
    pooled = math.sqrt(float(((g.count() - 1) * g.var(ddof=1)).sum() / (g.count() - 1).sum()))
    row = rep.pure_error.loc["Y"]
    assert row["s_pe"] == pytest.approx(pooled, rel=1e-9)
    assert row["dof_pe"] == len(table) - 43
    assert row["precision_limit"] == pytest.approx(max(2, stats.t.ppf(0.975, len(table) - 43))
                                                   * pooled, rel=1e-9)
    # lack of fit: F against the saturated cell-means model (statsmodels' anova_lm)
    b, r = np.radians(c.runs["beta_deg"].to_numpy()), c.runs["r_prime"].to_numpy()
    X = np.column_stack([b, r, b * abs(b), b * abs(r), r * abs(r)])
    reduced = sm.OLS(y.to_numpy(), X).fit()
    cells = pd.get_dummies(pd.Series(list(zip(*[k.to_numpy() for k in key], strict=True))
                                     ).astype(str)).to_numpy(float)
    full = sm.OLS(y.to_numpy(), cells).fit()
    table_f = sm.stats.anova_lm(reduced, full)
    assert row["F"] == pytest.approx(table_f["F"].iloc[1], rel=1e-9)
    assert row["p_value"] == pytest.approx(table_f["Pr(>F)"].iloc[1], rel=1e-7)
    assert row["dof_lof"] == 43 - 5


def test_lack_of_fit_detected_for_a_wrong_form(tmp_path):
    """A linear form fitted to the non-linear truth: the repeats show the lack of fit."""
    c = _load(tmp_path, _with_repeats())
    rep = repeat_runs(captive.fit(c, "linear"), c)
    assert rep.pure_error.loc["Y", "p_value"] < 1e-6
    assert rep.pure_error.loc["Y", "verdict"].startswith("lack of fit")


def test_no_repeats_says_so(tmp_path):
    m = synth.matrix()
    m = m[~((m.test == "OTT") & (m.beta_deg == 0))].reset_index(drop=True)   # every setting once
    c = _load(tmp_path, synth.runs(test_matrix=m, noise=0.004))
    rep = repeat_runs(captive.fit(c), c)
    assert not rep.has_repeats and rep.groups.empty
    assert "regression residuals alone" in rep.notes[0]


def test_welch_satterthwaite_and_coverage_factor():
    """GUM G.4.1 example figures: u = (1, 1), nu = (10, inf) -> nu_eff = 4 * 10 = 40."""
    assert welch_satterthwaite([1.0, 1.0], [10, math.inf]) == pytest.approx(40.0)
    assert math.isinf(welch_satterthwaite([1.0], [math.inf]))
    assert coverage_factor(math.inf) == 2.0 and coverage_factor(100) == 2.0
    assert coverage_factor(5) == pytest.approx(stats.t.ppf(0.975, 5))


# --- coverage of the expanded uncertainty -------------------------------------------------

@pytest.mark.slow
def test_expanded_uncertainty_covers_the_truth_over_seeds(tmp_path):
    """Each seed a new 'tank': its gauge slope, speed and drift alignment errors drawn from the
    stated distributions, readings made with them, plus scatter. U covers the truth in about
    95 % of 200 seeds (binomial s.e. 1.5 %: accept 90-99.5 %)."""
    rng = np.random.default_rng(2024)
    extra = ("[uncertainty]\nload_Y = {rel = 0.01}\nload_N = {rel = 0.01}\n"
             "speed = {u = 0.003}\ndrift_angle = {half_width = 0.3, distribution = 'uniform'}\n")
    hits = {"Yb": 0, "Nb": 0, "Ybb": 0}
    n_seeds = 200
    for seed in range(n_seeds):
        e_y, e_n = 0.01 * rng.standard_normal(2)
        e_u = 0.003 * rng.standard_normal()
        e_b = rng.uniform(-0.3, 0.3)
        m = synth.matrix()
        m["beta_deg"] = m["beta_deg"] + e_b                       # the true drift angles
        true = synth.runs(test_matrix=m, noise=0.004, seed=seed, speed=0.3 + e_u)
        read = true.copy()                                        # what the tank recorded
        read["beta_deg"] -= e_b
        read["U"] = 0.3
        read["Y"] = true["Y"] / (1 + e_y)
        read["N"] = true["N"] / (1 + e_n)
        c = _load(tmp_path / str(seed), read, extra=extra)
        b = uncertainty_budget(captive.fit(c), c)
        for name in hits:
            row = b.coefficients.loc[name]
            hits[name] += abs(row["value"] - synth.TRUTH[name]) <= row["U"]
    for name, h in hits.items():
        assert 0.90 <= h / n_seeds <= 0.995, (name, h)


@pytest.mark.parametrize("options", [{}, {"staged": True}, {"fixed": {"Yrr": 0.03}}])
def test_linear_map_reproduces_the_fit(case, options):
    """theta = A y for the fit's own response: the map the per-run sources go through."""
    from captive.uncertainty import _response_map

    _, c, _, _ = case
    result = captive.fit(c, **options)
    for eq, problem in result.problems.items():
        theta = _response_map(problem) @ problem.y
        assert theta == pytest.approx(result.params[list(problem.names)].to_numpy(),
                                      rel=1e-9, abs=1e-12), eq


def test_setting_ids_number_the_settings_as_they_first_appear():
    """setting_ids against pandas grouping the (test, U, beta, r') levels by hand: the same
    settings, numbered in the order they first appear (the repeat table's order)."""
    from captive.campaign import BETA_DEG_TOLERANCE, R_PRIME_TOLERANCE, nominal_levels
    from captive.conditions import SPEED_TOLERANCE, speed_levels
    from captive.uncertainty import setting_ids

    rng = np.random.default_rng(5)
    n = 60
    r = rng.choice([0.0, 0.2, -0.4, 0.6], n) + rng.normal(0, 0.002, n)
    runs = pd.DataFrame({
        "run": [f"R{i:02d}" for i in range(n)], "test": np.where(r == 0, "OTT", "RAT"),
        "U": rng.choice([0.3, 0.5], n) * (1 + rng.normal(0, 0.002, n)),
        "beta_deg": rng.choice([-10.0, 0.0, 5.0, 10.0], n), "r_prime": r,
        "X": 0.0, "Y": rng.normal(size=n), "N": rng.normal(size=n)})
    from captive.campaign import LoadCondition, Ship

    campaign = captive.Campaign.from_runs(
        runs, ship=Ship("H", 2.5, 0.408),
        condition=LoadCondition(d_m=0.171, C_B=0.773), rho=1000.0, inertia_corrected=True)
    keys = pd.DataFrame({
        "test": runs["test"],
        "U": np.round(speed_levels(runs["U"].to_numpy(), SPEED_TOLERANCE), 9),
        "beta": np.round(nominal_levels(runs["beta_deg"].to_numpy(), BETA_DEG_TOLERANCE), 9),
        "r": np.round(nominal_levels(runs["r_prime"].to_numpy(), R_PRIME_TOLERANCE), 9)})
    expected = pd.factorize(pd.MultiIndex.from_frame(keys))[0]
    assert setting_ids(campaign).tolist() == expected.tolist()
