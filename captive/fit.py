"""Regression of a campaign's non-dimensional forces on a model form, to a frozen result.

Each equation (X, Y, N) of the model is an ordinary least-squares regression without intercept
(statsmodels OLS) of the campaign's fluid-force coefficients X', Y', N' on the model's regressors.
Before fitting, the design is checked: a term whose regressor the runs cannot determine is either
left out with its reason (the r' terms of an OTT-only campaign, when no terms were asked for) or an
:class:`~captive.errors.IdentifiabilityError` that names it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
import statsmodels.api as sm

from .campaign import Campaign
from .conventions import Conventions
from .errors import FitError, IdentifiabilityError
from .models import ModelForm, Term, get_model

__all__ = ["FitResult", "fit", "design_matrix", "check_identifiability"]

RESPONSE = {"X": "X_prime", "Y": "Y_prime", "N": "N_prime"}
_RANK_TOLERANCE = 1e-9        # singular value / largest, columns scaled to unit norm


@dataclass(frozen=True)
class FitResult:
    """A fitted model: coefficients with uncertainty, diagnostics and the conventions used.

    Attributes
    ----------
    campaign : str
        Campaign name.
    model : str
        Model form name (see :data:`captive.models.MODELS`).
    coefficients : pandas.DataFrame
        Index: coefficient name; columns ``value, stderr, ci_low, ci_high`` (a ``1 - alpha``
        interval from Student's t), and ``equation``.
    diagnostics : pandas.DataFrame
        Index: equation; columns ``n`` (runs), ``p`` (terms), ``rmse`` (root mean square
        residual), ``sigma`` (residual standard deviation, n - p degrees of freedom),
        ``r2_centred`` (R^2 about the mean of the response, not statsmodels' uncentred R^2 of a
        no-intercept model), ``condition_number`` (of the design matrix with unit-norm columns).
    conventions : Conventions
        Non-dimensional system, derivative basis, inertia removed, added-mass convention.
    omitted : dict
        Terms of the model left out of the fit, with the reason.
    n_runs : int
    method : str
    alpha : float
    covariance : dict of DataFrame
        Parameter covariance per equation.
    """

    campaign: str
    model: str
    coefficients: pd.DataFrame
    diagnostics: pd.DataFrame
    conventions: Conventions
    omitted: dict[str, str]
    n_runs: int
    method: str = "ols"
    alpha: float = 0.05
    covariance: dict[str, pd.DataFrame] = field(default_factory=dict, repr=False)

    @property
    def form(self) -> ModelForm:
        return get_model(self.model)

    @property
    def params(self) -> pd.Series:
        """Coefficient values (index: name)."""
        return self.coefficients["value"]

    def __getitem__(self, name: str) -> float:
        return float(self.coefficients.at[name, "value"])

    def predict(self, beta: Any, r_prime: Any = 0.0, *, degrees: bool = False) -> pd.DataFrame:
        """Predicted non-dimensional forces.

        Parameters
        ----------
        beta : array_like
            Drift angle, in radians (or degrees with ``degrees=True``).
        r_prime : array_like
            Non-dimensional yaw rate r'; broadcast against beta.

        Returns
        -------
        pandas.DataFrame
            Columns ``beta`` [rad], ``r_prime`` and ``X_prime``/``Y_prime``/``N_prime`` for each
            fitted equation.

        Raises
        ------
        FitError
            When asked for r' != 0 from a fit that left out the r' terms.
        """
        b = np.asarray(beta, dtype=float)
        b = np.deg2rad(b) if degrees else b
        r = np.asarray(r_prime, dtype=float)
        b, r = np.broadcast_arrays(np.atleast_1d(b), np.atleast_1d(r))
        form = self.form
        left_out = [n for n in self.omitted if form.term(n).r_order > 0]
        if left_out and np.any(r != 0):
            raise FitError(f"{self.campaign}: this fit left out {', '.join(left_out)} "
                           "(no RAT runs), so it cannot predict at r' != 0")
        out = {"beta": b.ravel(), "r_prime": r.ravel()}
        values = self.params
        for eq in self.diagnostics.index:
            total = np.zeros(b.size)
            for term in form.equation_terms(eq):
                if term.name in values.index:
                    total += values[term.name] * term.column(b.ravel(), r.ravel())
            out[RESPONSE[eq]] = total
        return pd.DataFrame(out)

    def to_dict(self) -> dict[str, Any]:
        """Plain values (``json.dumps`` works on it)."""
        coefs = {name: {c: float(row[c]) for c in ("value", "stderr", "ci_low", "ci_high")}
                 for name, row in self.coefficients.iterrows()}
        diags = {eq: {c: (int(v) if c in ("n", "p") else float(v)) for c, v in row.items()}
                 for eq, row in self.diagnostics.iterrows()}
        return {"campaign": self.campaign, "model": self.model, "n_runs": int(self.n_runs),
                "method": self.method, "confidence": 1.0 - self.alpha,
                "conventions": self.conventions.to_dict(), "coefficients": coefs,
                "diagnostics": diags, "omitted": dict(self.omitted)}

    def summary(self) -> str:
        """A plain-text table of the coefficients and diagnostics."""
        level = f"{100 * (1 - self.alpha):g} %"
        lines = [f"{self.campaign}: model {self.model}, {self.n_runs} runs, {self.method.upper()}, "
                 f"{self.conventions.system} system, derivatives in {self.conventions.basis}",
                 f"{'term':<8}{'value':>12}{'stderr':>12}{'CI ' + level + ' low':>14}"
                 f"{'high':>12}"]
        for name, row in self.coefficients.iterrows():
            lines.append(f"{name:<8}{row['value']:>12.5f}{row['stderr']:>12.5f}"
                         f"{row['ci_low']:>14.5f}{row['ci_high']:>12.5f}")
        for name, why in self.omitted.items():
            lines.append(f"{name:<8}  left out: {why}")
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        import html

        head = html.escape(f"{self.campaign}: {self.model}, {self.n_runs} runs, "
                           f"{self.conventions.system}, inertia removed: "
                           f"{self.conventions.inertia_removed}")
        return (f"<p>{head}</p>" + self.coefficients.to_html(float_format="{:.5f}".format)
                + self.diagnostics.to_html(float_format="{:.4g}".format))


def design_matrix(terms: Sequence[Term], beta: np.ndarray, r_prime: np.ndarray) -> np.ndarray:
    """The regressor columns of ``terms`` at the runs' (beta [rad], r')."""
    beta = np.asarray(beta, dtype=float)
    r_prime = np.asarray(r_prime, dtype=float)
    if not terms:
        return np.empty((beta.size, 0))
    return np.column_stack([t.column(beta, r_prime) for t in terms])


def check_identifiability(model: str | ModelForm, beta: Any, r_prime: Any,
                          terms: Sequence[str] | None = None) -> dict[str, str]:
    """Which terms a test matrix cannot determine, and why; empty when all can be.

    Usable before any run is made: pass the planned drift angles [rad] and yaw rates.
    """
    form = get_model(model)
    names = list(terms) if terms is not None else list(form.names)
    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    r_prime = np.atleast_1d(np.asarray(r_prime, dtype=float))
    problems: dict[str, str] = {}
    for eq in form.equations:
        eq_terms = [form.term(n) for n in names if form.term(n).equation == eq]
        problems |= _unidentifiable(eq_terms, beta, r_prime)
    return problems


def _unidentifiable(terms: Sequence[Term], beta: np.ndarray, r_prime: np.ndarray
                    ) -> dict[str, str]:
    X = design_matrix(terms, beta, r_prime)
    problems: dict[str, str] = {}
    norms = np.linalg.norm(X, axis=0)
    for term, norm in zip(terms, norms, strict=True):
        if norm == 0:
            if term.r_order > 0 and not np.any(r_prime != 0):
                why = "no run has r' != 0 (OTT runs only): add RAT runs"
            else:
                why = f"its regressor {term.expression} is zero in every run"
            problems[term.name] = why
    keep = [j for j, t in enumerate(terms) if t.name not in problems]
    if keep:
        scaled = X[:, keep] / norms[keep]
        _, s, vt = np.linalg.svd(scaled, full_matrices=True)
        s_full = np.zeros(len(keep))
        s_full[: s.size] = s
        null = vt[s_full <= _RANK_TOLERANCE * max(s_full.max(), 1e-300)]
        if null.size:
            involved = [terms[keep[j]] for j in np.flatnonzero(np.any(np.abs(null) > 1e-6,
                                                                       axis=0))]
            names = ", ".join(t.name for t in involved)
            for t in involved:
                problems[t.name] = (f"the runs cannot separate {names}: their regressors are "
                                    "linearly dependent in this test matrix (add runs at more "
                                    "drift angles and yaw rates)")
    return problems


def fit(campaign: Campaign, model: str | ModelForm = "inoue1981", *,
        terms: Sequence[str] | None = None, alpha: float = 0.05) -> FitResult:
    """Fit a model form to a campaign by ordinary least squares.

    Parameters
    ----------
    campaign : Campaign
    model : str or ModelForm
        A name from :data:`captive.models.MODELS` (``"inoue1981"``, ``"kijima1990"``,
        ``"mmg_cubic"``, ``"linear"``) or a :class:`~captive.models.ModelForm`.
    terms : sequence of str, optional
        The terms to fit. By default all of the model's terms, less the r' terms when the
        campaign has no RAT runs (listed in ``result.omitted``). Terms named here that the runs
        cannot determine are an error.
    alpha : float
        1 - confidence level of the intervals.

    Raises
    ------
    IdentifiabilityError
        Naming each term the runs cannot determine.
    FitError
        For an unknown model or term, or too few runs.
    """
    form = get_model(model)
    if not 0 < alpha < 1:
        raise FitError(f"alpha must be between 0 and 1, not {alpha!r}")
    runs = campaign.runs
    beta = runs["beta"].to_numpy()
    r_prime = runs["r_prime"].to_numpy()
    omitted: dict[str, str] = {}
    if terms is None:
        chosen = list(form.names)
        if not np.any(r_prime != 0):
            for t in form.terms:
                if t.r_order > 0:
                    omitted[t.name] = ("no RAT runs: r' = 0 in every run, so the campaign "
                                       "determines only the pure-drift terms")
            chosen = [n for n in chosen if n not in omitted]
    else:
        chosen = list(dict.fromkeys(terms))
        for name in chosen:
            form.term(name)          # unknown names raise FitError
        omitted = {n: "not asked for" for n in form.names if n not in chosen}

    problems = check_identifiability(form, beta, r_prime, chosen)
    if problems:
        detail = "; ".join(f"{n}: {why}" for n, why in problems.items())
        raise IdentifiabilityError(
            f"{campaign.name}: the runs cannot determine {', '.join(problems)} ({detail})",
            terms=tuple(problems))

    rows, diags, covs = [], {}, {}
    for eq in form.equations:
        eq_terms = [form.term(n) for n in chosen if form.term(n).equation == eq]
        if not eq_terms:
            continue
        X = design_matrix(eq_terms, beta, r_prime)
        y = runs[RESPONSE[eq]].to_numpy()
        n, p = X.shape
        if n <= p:
            raise FitError(f"{campaign.name}: equation {eq} has {p} terms but only {n} runs; "
                           "need more runs than terms to estimate the uncertainty")
        res = sm.OLS(y, X).fit()
        ci = np.asarray(res.conf_int(alpha))
        for j, t in enumerate(eq_terms):
            rows.append({"name": t.name, "equation": eq, "value": res.params[j],
                         "stderr": res.bse[j], "ci_low": ci[j, 0], "ci_high": ci[j, 1]})
        resid = res.resid
        ss_tot = float(np.sum((y - y.mean()) ** 2))
        ssr = float(np.sum(resid**2))
        diags[eq] = {"n": n, "p": p, "rmse": np.sqrt(ssr / n), "sigma": np.sqrt(res.scale),
                     "r2_centred": 1.0 - ssr / ss_tot if ss_tot > 0 else np.nan,
                     "condition_number": float(np.linalg.cond(X / np.linalg.norm(X, axis=0)))}
        names = [t.name for t in eq_terms]
        covs[eq] = pd.DataFrame(np.asarray(res.cov_params()), index=names, columns=names)

    coefficients = pd.DataFrame(rows).set_index("name").rename_axis(None)
    coefficients = coefficients[["value", "stderr", "ci_low", "ci_high", "equation"]]
    diagnostics = pd.DataFrame.from_dict(diags, orient="index")
    conventions = Conventions(system="L*d", basis=form.basis,
                              inertia_removed=campaign.inertia_removed, added_mass="measured")
    return FitResult(campaign=campaign.name, model=form.name, coefficients=coefficients,
                     diagnostics=diagnostics, conventions=conventions, omitted=omitted,
                     n_runs=campaign.n_runs, method="ols", alpha=alpha, covariance=covs)
