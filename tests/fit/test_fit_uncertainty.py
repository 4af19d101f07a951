"""Intervals you can trust: coverage, bands, bootstrap, leave-one-out, diagnostics."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import statsmodels.api as sm
from numpy.testing import assert_allclose
from statsmodels.stats.outliers_influence import variance_inflation_factor

import captive
from captive.bootstrap import bootstrap, resample_counts
from captive.fit import design_matrix

from ._synth import TRUTH, campaign_of, make_campaign, make_runs, run_matrix

NOISE = 0.003     # scatter of X', Y', N': about 1-3 % of the force range (DOMAIN.md section 7)


def _coverage(model: str, seeds: range, **fit_options) -> pd.DataFrame:
    truth = pd.Series(TRUTH[model])
    inside = []
    for seed in seeds:
        c = make_campaign(model, noise=NOISE, seed=seed)
        coefs = captive.fit(c, model, **fit_options).coefficients.loc[truth.index]
        inside.append((coefs["ci_low"] <= truth) & (truth <= coefs["ci_high"]))
    return pd.DataFrame(inside)


@pytest.mark.parametrize("model", ["inoue1981", "mmg_cubic"])
def test_95_percent_intervals_cover_the_truth_93_to_97_percent(model):
    """500 seeds; pooled over the form's 10 or 17 coefficients (5,000 or 8,500 intervals, whose
    binomial sd is 0.3 %), so 93-97 % is a sharp statement; and per coefficient (500 intervals,
    sd 1 %) no term is far off: 90-99 % is beyond 4 sd either side."""
    coverage = _coverage(model, range(10_000, 10_500))
    assert 0.93 <= coverage.to_numpy().mean() <= 0.97
    assert coverage.mean().between(0.90, 0.99).all(), coverage.mean()


@pytest.mark.slow
@pytest.mark.parametrize("model", ["inoue1981", "kijima1990"])
def test_staged_intervals_carry_the_stage_one_uncertainty(model):
    """The staged fit's stage-two intervals include the frozen terms' covariance; without it
    the r' terms that share regressor shape with pure-drift terms would under-cover."""
    coverage = _coverage(model, range(20_000, 20_500), staged=True)
    assert 0.93 <= coverage.to_numpy().mean() <= 0.97
    assert coverage.mean().between(0.90, 0.99).all(), coverage.mean()


def test_confidence_and_prediction_bands_match_statsmodels_get_prediction():
    c = make_campaign("inoue1981", noise=NOISE, seed=4)
    result = captive.fit(c)
    beta, r = np.deg2rad([-15.0, -3.0, 0.0, 7.0, 12.0]), np.array([0.0, 0.4, -0.6, 0.2, 0.8])
    conf = result.predict(beta, r, interval="confidence")
    pred = result.predict(beta, r, interval="prediction", alpha=0.1)
    for eq in "YN":
        terms = [result.form.term(n) for n in result.covariance[eq].index]
        X = design_matrix(terms, c.beta, c.r_prime)
        sm_fit = sm.OLS(c.runs[f"{eq}_prime"].to_numpy(), X).fit()
        frame = sm_fit.get_prediction(design_matrix(terms, beta, r)).summary_frame(alpha=0.05)
        assert_allclose(conf[f"{eq}_prime"], frame["mean"], rtol=1e-10)
        assert_allclose(conf[f"{eq}_prime_low"], frame["mean_ci_lower"], rtol=1e-10)
        assert_allclose(conf[f"{eq}_prime_high"], frame["mean_ci_upper"], rtol=1e-10)
        frame = sm_fit.get_prediction(design_matrix(terms, beta, r)).summary_frame(alpha=0.1)
        assert_allclose(pred[f"{eq}_prime_low"], frame["obs_ci_lower"], rtol=1e-10)
        assert_allclose(pred[f"{eq}_prime_high"], frame["obs_ci_upper"], rtol=1e-10)


def test_wls_bands_match_statsmodels_with_the_mean_weight():
    runs = make_runs("inoue1981", noise=NOISE, seed=5)
    rng = np.random.default_rng(0)
    q = runs["Y"].abs().max() / 0.5
    runs["Y_se"] = q * rng.uniform(0.001, 0.004, len(runs))
    runs["N_se"] = runs["Y_se"] * 2.5
    c = campaign_of(runs)
    result = captive.fit(c, method="wls")
    terms = [result.form.term(n) for n in result.covariance["Y"].index]
    X = design_matrix(terms, c.beta, c.r_prime)
    scale = 0.5 * 1000.0 * 2.5 * 0.171 * 0.3**2
    w = (scale / runs["Y_se"].to_numpy()) ** 2
    sm_fit = sm.WLS(c.runs["Y_prime"].to_numpy(), X, weights=w / w.mean()).fit()
    assert_allclose(result.params[list(result.covariance["Y"].index)], sm_fit.params, rtol=1e-9)
    assert_allclose(result.covariance["Y"].to_numpy(), sm_fit.cov_params(), rtol=1e-9)
    beta, r = np.deg2rad([-10.0, 5.0]), np.array([0.3, 0.0])
    frame = sm_fit.get_prediction(design_matrix(terms, beta, r)).summary_frame(alpha=0.05)
    pred = result.predict(beta, r, interval="prediction")
    assert_allclose(pred["Y_prime_low"], frame["obs_ci_lower"], rtol=1e-10)
    # the absolute weights say whether the standard errors explain the scatter (se are random
    # here and the scatter is 0.003: chi2/dof is far from 1, and must be the weighted sum)
    resid = c.runs["Y_prime"].to_numpy() - sm_fit.fittedvalues
    assert_allclose(result.diagnostics.at["Y", "chi2_reduced"],
                    np.sum(w * resid**2) / sm_fit.df_resid, rtol=1e-9)


def test_a_staged_band_is_wider_than_the_joint_one_where_stage_one_matters():
    c = make_campaign("inoue1981", noise=NOISE, seed=6)
    joint = captive.fit(c).predict(0.2, 0.5, interval="confidence")
    staged = captive.fit(c, staged=True).predict(0.2, 0.5, interval="confidence")
    width = {k: float(v["Y_prime_high"].iloc[0] - v["Y_prime_low"].iloc[0])
             for k, v in (("joint", joint), ("staged", staged))}
    assert width["staged"] > width["joint"]


def test_bootstrap_and_analytic_intervals_agree_within_10_percent():
    """Well posed: 1,000 runs spread over the tested domain, so no few runs dominate a term.

    (On a small matrix the case bootstrap estimates a heteroscedasticity-robust standard
    error, which for high-leverage terms scatters by 10-20 % about the analytic one; see the
    HC0 check below.)"""
    rng = np.random.default_rng(7)
    n_ott, n_rat = 250, 750
    matrix = [("OTT", b, 0.0) for b in rng.uniform(-20, 20, n_ott)]
    matrix += [("RAT", b, r) for b, r in zip(rng.uniform(-15, 15, n_rat),
                                             rng.choice([-1, 1], n_rat)
                                             * rng.uniform(0.15, 0.8, n_rat), strict=True)]
    result = captive.fit(make_campaign("inoue1981", noise=NOISE, seed=2, matrix=matrix))
    boot = bootstrap(result, 2000, seed=1)
    assert boot.n_failed == 0 and len(boot.samples) == 2000
    analytic = result.coefficients.loc[boot.coefficients.index]
    assert_allclose(boot.coefficients["stderr"], analytic["stderr"], rtol=0.10)
    width_b = boot.coefficients["ci_high"] - boot.coefficients["ci_low"]
    width_a = analytic["ci_high"] - analytic["ci_low"]
    assert_allclose(width_b, width_a, rtol=0.10)
    centre_b = (boot.coefficients["ci_high"] + boot.coefficients["ci_low"]) / 2
    assert (np.abs(centre_b - analytic["value"]) < 0.10 * width_a).all()


def test_bootstrap_standard_errors_are_the_sandwich_standard_errors():
    """The unstratified case bootstrap estimates statsmodels' HC0 covariance (B = 4,000: Monte
    Carlo error of a standard deviation about 1.1 %, so 6 % is beyond 5 sd)."""
    c = make_campaign("inoue1981", noise=NOISE, seed=4, matrix=run_matrix() * 4)
    result = captive.fit(c)
    boot = bootstrap(result, 4000, seed=3, stratify=False)
    for eq in "YN":
        names = list(result.covariance[eq].index)
        X = design_matrix([result.form.term(n) for n in names], c.beta, c.r_prime)
        hc0 = sm.OLS(c.runs[f"{eq}_prime"].to_numpy(), X).fit(cov_type="HC0").bse
        assert_allclose(boot.coefficients.loc[names, "stderr"], hc0, rtol=0.06)


def test_bootstrap_is_reproducible_stratified_and_keeps_fixed_terms_fixed():
    c = make_campaign("inoue1981", noise=NOISE, seed=8)
    result = captive.fit(c, fixed={"Yrr": TRUTH["inoue1981"]["Yrr"]})
    a = bootstrap(result, 50, seed=11)
    b = bootstrap(result, 50, seed=11)
    pd.testing.assert_frame_equal(a.samples, b.samples)
    assert "Yrr" not in a.samples and a.stratified
    counts = resample_counts(result.residuals["test"].to_numpy(), 200,
                             np.random.default_rng(0))
    ott = (result.residuals["test"] == "OTT").to_numpy()
    assert (counts[:, ott].sum(axis=1) == ott.sum()).all()
    assert (counts[:, ~ott].sum(axis=1) == (~ott).sum()).all()
    assert counts.std() > 0


def test_bootstrap_of_a_staged_fit_matches_refitting_by_hand():
    c = make_campaign("kijima1990", noise=NOISE, seed=9)
    result = captive.fit(c, "kijima1990", staged=True)
    boot = bootstrap(result, 5, seed=2)
    counts = resample_counts(result.residuals["test"].to_numpy(), 5, np.random.default_rng(2))
    for i in range(5):
        idx = np.repeat(np.arange(c.n_runs), counts[i].astype(int))
        again = captive.fit(campaign_of(_resampled(c, idx)), "kijima1990", staged=True)
        assert_allclose(boot.samples.iloc[i], again.params[boot.samples.columns], rtol=1e-8)


def _resampled(campaign, idx):
    runs = campaign.runs.iloc[idx].reset_index(drop=True)
    runs["run"] = [f"b{i}" for i in range(len(runs))]
    return runs[["run", "test", "U", "beta_deg", "r_prime", "X", "Y", "N"]]


def test_leave_one_out_residuals_are_the_press_residuals():
    c = make_campaign("mmg_cubic", noise=NOISE, seed=10)
    result = captive.fit(c, "mmg_cubic")
    loo = result.loo_residuals()
    for eq in "XYN":
        names = list(result.covariance[eq].index)
        X = design_matrix([result.form.term(n) for n in names], c.beta, c.r_prime)
        fit = sm.OLS(c.runs[f"{eq}_prime"].to_numpy(), X).fit()
        h = fit.get_influence().hat_matrix_diag
        assert_allclose(loo[eq], fit.resid / (1 - h), rtol=1e-8)
        assert_allclose(result.diagnostics.at[eq, "loo_rmse"],
                        np.sqrt(np.mean((fit.resid / (1 - h)) ** 2)), rtol=1e-8)
        assert result.diagnostics.at[eq, "loo_rmse"] > result.diagnostics.at[eq, "rmse"]


def test_leave_one_out_of_a_staged_fit_refits_without_the_run():
    c = make_campaign("inoue1981", noise=NOISE, seed=12)
    result = captive.fit(c, staged=True)
    loo = result.loo_residuals()
    for i in (0, 5, 40):                       # two OTT runs, one RAT run
        keep = np.delete(np.arange(c.n_runs), i)
        again = captive.fit(campaign_of(_resampled(c, keep)), staged=True)
        predicted = again.predict(c.beta[i], c.r_prime[i])
        for eq in "YN":
            expected = c.runs[f"{eq}_prime"].iloc[i] - predicted[f"{eq}_prime"].iloc[0]
            assert_allclose(loo[eq].iloc[i], expected, rtol=1e-8)


def test_diagnostics_vif_aic_bic_correlation_match_statsmodels():
    c = make_campaign("kijima1990", noise=NOISE, seed=13)
    result = captive.fit(c, "kijima1990")
    for eq in "YN":
        names = list(result.covariance[eq].index)
        X = design_matrix([result.form.term(n) for n in names], c.beta, c.r_prime)
        fit = sm.OLS(c.runs[f"{eq}_prime"].to_numpy(), X).fit()
        vif = [variance_inflation_factor(X, j) for j in range(X.shape[1])]
        assert_allclose(result.coefficients.loc[names, "vif"], vif, rtol=1e-8)
        d = result.diagnostics.loc[eq]
        assert_allclose([d["aic"], d["bic"]], [fit.aic, fit.bic], rtol=1e-10)
        assert d["max_vif"] == pytest.approx(max(vif))
        cov = np.asarray(fit.cov_params())
        corr = cov / np.outer(np.sqrt(np.diag(cov)), np.sqrt(np.diag(cov)))
        assert_allclose(result.correlation[eq].to_numpy(), corr, rtol=1e-9, atol=1e-12)
    # b and b|b| are strongly collinear over +-20 deg: the diagnostics must show it
    assert result.correlation["Y"].at["Yb", "Ybb"] < -0.8
    assert result.coefficients.at["Ybb", "vif"] > 5
