"""The batched least-squares engine against plain lstsq on explicitly repeated runs."""

from __future__ import annotations

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from captive._lsq import EquationProblem, batched_estimates

RNG = np.random.default_rng(0)
N_OTT, N_RAT = 12, 20
BETA = np.concatenate([RNG.uniform(-0.35, 0.35, N_OTT), RNG.uniform(-0.2, 0.2, N_RAT)])
R = np.concatenate([np.zeros(N_OTT), RNG.choice([-1, 1], N_RAT) * RNG.uniform(0.2, 0.8, N_RAT)])
X = np.column_stack([BETA, BETA * np.abs(BETA), R, R * np.abs(R), BETA**2 * R])
Y = X @ [0.4, 1.1, 0.08, 0.04, -0.4] + 0.003 * RNG.standard_normal(BETA.size)
W = RNG.uniform(0.5, 2.0, BETA.size)
OTT = R == 0


def _joint() -> EquationProblem:
    return EquationProblem("Y", tuple("abcde"), X, Y, W, ((np.arange(5), np.ones(Y.size, bool)),))


def _staged() -> EquationProblem:
    return EquationProblem("Y", tuple("abcde"), X, Y, W,
                           ((np.array([0, 1]), OTT), (np.array([2, 3, 4]), ~OTT)))


def _wls(rows: np.ndarray, cols: list[int], y: np.ndarray) -> np.ndarray:
    sw = np.sqrt(W[rows])
    return np.linalg.lstsq(X[np.ix_(rows, cols)] * sw[:, None], y[rows] * sw, rcond=None)[0]


counts_strategy = st.lists(st.integers(0, 3), min_size=Y.size, max_size=Y.size)


@settings(max_examples=40, deadline=None)
@given(counts_strategy)
def test_joint_estimates_equal_lstsq_on_repeated_runs(counts):
    c = np.array(counts)
    rows = np.repeat(np.arange(Y.size), c)
    theta = batched_estimates(_joint(), c[None, :])[0]
    design = X[rows]
    if design.shape[0] < 5 or np.linalg.matrix_rank(design) < 5:
        assert np.isnan(theta).all()            # a singular resample is a failure, not numbers
        return
    assume(np.linalg.cond(design) < 1e5)        # between the two, the verdict is a tolerance
    assert_allclose(theta, _wls(rows, [0, 1, 2, 3, 4], Y), rtol=1e-7, atol=1e-10)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(1, 3), min_size=Y.size, max_size=Y.size))
def test_staged_estimates_equal_two_lstsq_stages(counts):
    c = np.array(counts)
    rows = np.repeat(np.arange(Y.size), c)
    theta = batched_estimates(_staged(), c[None, :])[0]
    ott, rat = rows[OTT[rows]], rows[~OTT[rows]]
    first = _wls(ott, [0, 1], Y)
    second = _wls(rat, [2, 3, 4], Y - X[:, :2] @ first)
    assert_allclose(theta, np.concatenate([first, second]), rtol=1e-7, atol=1e-10)


def test_a_resample_without_rat_runs_fails_cleanly():
    c = np.ones(Y.size)
    c[~OTT] = 0
    theta = batched_estimates(_joint(), np.vstack([c, np.ones(Y.size)]))
    assert np.isnan(theta[0]).all() and np.isfinite(theta[1]).all()


def test_a_fits_diagnostics_are_made_when_read_and_equal_the_eager_ones(monkeypatch):
    """fit() makes the VIF, diagnostics and residuals (leave-one-out included) when first
    read; the coefficients and covariance are there without them, and the numbers made later
    are, to the last bit, those of the eager path (_fit_equations, as a conversion uses)."""
    import importlib

    from captive._lazy import data_of

    fit_module = importlib.import_module("captive.fit")   # (captive.fit is also the function)

    from ._synth import make_campaign

    campaign = make_campaign("inoue1981", noise=0.002, seed=3)
    calls = []
    original = fit_module.loo_residuals
    monkeypatch.setattr(fit_module, "loo_residuals",
                        lambda problem: calls.append(problem.equation) or original(problem))
    result = fit_module.fit(campaign, "inoue1981")
    data = fit_module._coefficient_data(result)
    values, stderr = list(data["value"]), list(data["stderr"])
    assert fit_module._covariance_data(result)["Y"][1].shape == (5, 5)
    assert calls == []                           # nothing read that needs them
    diagnostics = data_of(result, "diagnostics")
    assert diagnostics["Y"]["loo_rmse"] > 0 and calls == ["Y", "N"]

    form = result.form
    beta, r = campaign.column("beta"), campaign.column("r_prime")
    arrays = {eq: fit_module._EquationArrays(np.asarray(campaign.column(f"{eq}_prime")),
                                             np.ones(beta.size)) for eq in ("Y", "N")}
    rows, diags, _, _, _, resid = fit_module._fit_equations(
        form, list(form.names), {}, arrays, beta, r, method="ols", staged=False,
        robust_norm=None, alpha=0.05, campaign="c", run_ids=None)
    assert [row["value"] for row in rows] == values
    assert [row["stderr"] for row in rows] == stderr
    assert [row["vif"] for row in rows] == list(data["vif"])
    assert {eq: dict(d) for eq, d in diagnostics.items()} == diags
    for name, column in resid.items():
        assert column.tobytes() == np.asarray(result.residuals[name]).tobytes()


def test_a_choice_of_terms_is_kept_by_test_matrix_and_given_as_a_copy():
    """The terms chosen for a test matrix are kept (a programme's campaigns share one), keyed
    by the form, the candidates and the matrix itself: another matrix or other candidates are
    chosen afresh, and changing what a fit was given leaves the kept choice alone."""
    import importlib

    fit_module = importlib.import_module("captive.fit")
    from ._synth import make_campaign

    fit_module._CHOSEN.clear()
    full = make_campaign("inoue1981", noise=0.002, seed=3)
    ott = full.runs[full.runs["test"] == "OTT"]
    beta = np.asarray(full.column("beta"))
    r = np.asarray(full.column("r_prime"))
    form = fit_module.get_model("inoue1981")
    names = list(form.names)
    first = fit_module._choose_terms(form, "a", beta, r, names, False, True)
    assert len(fit_module._CHOSEN) == 1
    first[0].clear()
    again = fit_module._choose_terms(form, "b", beta, r, names, False, True)
    assert again[0] == names and len(fit_module._CHOSEN) == 1
    b_ott = np.deg2rad(ott["beta_deg"].to_numpy())
    drift = fit_module._choose_terms(form, "c", b_ott, np.zeros(b_ott.size), names, False, True)
    assert "Yr" not in drift[0] and "Yr" in drift[1] and len(fit_module._CHOSEN) == 2
    fewer = fit_module._choose_terms(form, "d", beta, r, names[1:], False, True)
    assert fewer[0] == names[1:] and len(fit_module._CHOSEN) == 3
