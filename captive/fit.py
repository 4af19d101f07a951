"""Regression of a campaign's non-dimensional forces on a model form, to a frozen result.

Each equation (X, Y, N) of the model is a linear regression without intercept of the campaign's
fluid-force coefficients X', Y', N' on the model's regressors:

``"ols"``
    ordinary least squares, the default;
``"wls"``
    weighted least squares with weights ``1 / se'^2`` from the runs' standard errors
    ``X_se, Y_se, N_se`` [N, N, N m], made non-dimensional like the forces. The weights are
    relative: the residual scale is still estimated (``chi2_reduced`` in the diagnostics says
    how well the standard errors explain the scatter);
``"rlm"``
    a robust M-estimate (:class:`statsmodels.api.RLM`, Huber's norm by default); the runs it
    down-weights are listed in ``result.downweighted``.

The numbers of an OLS or WLS fit are computed directly (numpy) and are, by definition and as
the tests check, those of :class:`statsmodels.api.OLS` / :class:`~statsmodels.api.WLS`
(parameters, covariance, AIC, BIC, centred R^2, condition number, PRESS residuals) and of
:func:`statsmodels.stats.outliers_influence.variance_inflation_factor`. Each equation's
statsmodels results object is built on first access from the stored design, response and
weights: ``result.statsmodels["Y"]``.

A fit is joint (every term from every run) or staged (``staged=True``: the pure-drift terms from
the OTT runs alone, then frozen while the r' terms are fitted to the RAT runs; the stage-two
covariance includes the stage-one uncertainty carried through the frozen terms). Coefficients
can be fixed to given values (``fixed={"Yr": 0.05}``): their contribution is subtracted, and they
are reported as fixed, with no standard error and no interval.

Before fitting, the design is checked. When no terms were named, a term whose regressor the runs
cannot determine is left out, with its reason and the runs that would determine it
(``result.omitted``, ``result.runs_to_add``): the r' terms of an OTT-only campaign, the cross
terms of static drift plus yaw at beta = 0, the higher of two terms a matrix cannot separate.
Terms named explicitly (or ``undetermined="raise"``) that the runs cannot determine are an
:class:`~captive.errors.IdentifiabilityError` that names them and says which runs to add.

References
----------
.. [1] S. Seabold, J. Perktold, "statsmodels: Econometric and statistical modeling with
   Python", Proc. 9th Python in Science Conference, 2010 (the definitions matched here).
.. [2] D. A. Belsley, E. Kuh, R. E. Welsch, "Regression Diagnostics", Wiley, 1980 (condition
   number and variance inflation).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property, lru_cache
from typing import Any

import numpy as np
import pandas as pd

from ._distributions import norm_ppf, t_ppf
from ._lazy import Deferred, data_of, defer_fields, deferred
from ._lean import is_large, qr_projection
from ._lsq import EquationProblem, loo_residuals
from ._plain import UNDEFINED_KEY, plain_with_notes, to_plain
from ._repr import Brief
from ._summary import Summary, SummaryTable
from .campaign import Campaign
from .conventions import Conventions, force_scale, moment_scale
from .errors import FitError, IdentifiabilityError, MismatchError
from .models import ModelForm, Term, TermColumns, get_model

__all__ = ["FitResult", "METHODS", "ROBUST_NORMS", "UNDETERMINED", "fit", "design_matrix",
           "check_identifiability", "determinable_terms", "check_same_condition",
           "standard_error_weights", "variance_inflation"]

RESPONSE = {"X": "X_prime", "Y": "Y_prime", "N": "N_prime"}
SE_COLUMN = {"X": "X_se", "Y": "Y_se", "N": "N_se"}
METHODS = ("ols", "wls", "rlm")
UNDETERMINED = ("drop", "raise")


class _RobustNorms(Mapping[str, Any]):
    """``{name: statsmodels norm class}``, statsmodels imported when a norm is first needed."""

    _CLASSES = {"huber": "HuberT", "tukey": "TukeyBiweight", "hampel": "Hampel",
                "andrews": "AndrewWave"}

    def __getitem__(self, name: str) -> Any:
        from statsmodels.robust import norms

        return getattr(norms, self._CLASSES[name])

    def __iter__(self) -> Iterator[str]:
        return iter(self._CLASSES)

    def __len__(self) -> int:
        return len(self._CLASSES)


ROBUST_NORMS: Mapping[str, Any] = _RobustNorms()
_RANK_TOLERANCE = 1e-9        # singular value / largest, columns scaled to unit norm
_FULL_WEIGHT = 1.0 - 1e-9     # a robust weight below this means the run was down-weighted
_PARTICULARS_RTOL = 1e-9      # particulars equal within this: the same ship and condition


@dataclass(frozen=True, repr=False)
class FitResult(Brief):
    """A fitted model: coefficients with uncertainty, diagnostics and the conventions used.

    Attributes
    ----------
    campaign : str
        Campaign name.
    model : str
        Model form name (see :data:`captive.models.MODELS`).
    coefficients : pandas.DataFrame
        Index: coefficient name; columns ``value, stderr, ci_low, ci_high`` (a ``1 - alpha``
        interval: Student's t for OLS and WLS, normal for RLM), ``equation``, ``fixed`` (True for
        a coefficient held at a given value: its ``stderr``, ``ci_low``, ``ci_high`` and
        ``vif`` are NaN, for it was not estimated), ``stage`` (0 joint; 1 or 2 in a staged fit)
        and ``vif``, the variance inflation factor of the term's estimate as statsmodels
        (>= 0.15) computes it: ``variance_inflation_factor(exog, j)`` with its default
        ``standardize=True``, i.e. ``1 / (1 - R_j^2)`` where ``R_j^2`` is that of the term's
        regressor on the other regressors of its equation, all of them centred and scaled to
        unit standard deviation (a constant column is left as it is); 1 for a term alone in its
        equation (or stage). ``exog`` is the design of the runs the term was fitted to.
    diagnostics : pandas.DataFrame
        Index: equation; columns ``n`` (runs), ``p`` (estimated terms), ``df_resid``, ``rmse``
        (root mean square residual), ``sigma`` (residual standard deviation, n - p degrees of
        freedom; a robust scale for RLM), ``r2_centred`` (``1 - ssr / centered_tss`` as
        statsmodels defines them, weighted for WLS; the response is the observed force, the
        fixed terms counting as part of the model; not statsmodels' uncentred ``rsquared`` of
        a no-intercept model, near 1 for any model), ``condition_number`` (statsmodels'
        ``condition_number``: the ratio of the largest to the smallest singular value of the
        design as fitted, ``sqrt(w) X`` for WLS), ``condition_number_scaled`` (the same with
        the design's columns scaled to unit norm: free of the regressors' units), ``max_vif``,
        ``aic`` and ``bic`` (Gaussian likelihood as statsmodels' ``llf``, ``aic``, ``bic``;
        NaN for RLM), ``loo_rmse`` (root mean square leave-one-run-out residual; the
        residuals are statsmodels' PRESS residuals ``resid_press`` for a joint fit) and
        ``chi2_reduced`` (WLS only: weighted residual sum of squares over n - p with the
        absolute weights 1/se'^2; near 1 when the runs' standard errors explain the scatter).
    conventions : Conventions
        Non-dimensional system, derivative basis, inertia removed, added-mass convention.
    omitted : dict
        Terms of the model left out of the fit, with the reason.
    n_runs : int
    method : {"ols", "wls", "rlm"} or str
        The fitting method (a converted result says what it was converted from).
    alpha : float
    covariance : dict of DataFrame
        Parameter covariance of the estimated terms, per equation.
    staged : bool
    robust_norm : str or None
        The M-estimator's norm for RLM.
    downweighted : dict
        RLM only: per equation, ``{run: weight}`` of every run given a weight below 1, lowest
        first.
    residuals : pandas.DataFrame
        Index: run; columns ``test, beta, r_prime`` and per equation ``<eq>_resid`` (observed
        minus fitted), ``<eq>_loo`` (leave-one-run-out residual) and ``<eq>_weight`` (the run's
        weight in the fit, mean 1).
    notes : tuple of str
        What a reader of the numbers should know (approximations made).
    model_form : ModelForm or None
        The form fitted (needed for user-defined forms not in ``MODELS``).
    problems : dict
        The regression solved per equation (for resampling; see :mod:`captive.bootstrap`).
    runs_to_add : dict
        For each term left out because the runs cannot determine it: the runs that would.
    particulars : dict
        The ship and condition fitted (``ship, condition, L, B, d_m, trim, C_B``): a plot or a
        comparison checks them against the campaign it is given.
    """
    _brief = ("campaign", "model", "method", "n_runs", "coefficients", "omitted")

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
    staged: bool = False
    robust_norm: str | None = None
    downweighted: dict[str, dict[str, float]] = field(default_factory=dict, repr=False)
    residuals: pd.DataFrame | None = field(default=None, repr=False, compare=False)
    notes: tuple[str, ...] = ()
    model_form: ModelForm | None = field(default=None, repr=False, compare=False)
    problems: dict[str, EquationProblem] = field(default_factory=dict, repr=False,
                                                 compare=False)
    runs_to_add: dict[str, str] = field(default_factory=dict, repr=False)
    particulars: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def form(self) -> ModelForm:
        return self.model_form if self.model_form is not None else get_model(self.model)

    @property
    def params(self) -> pd.Series:
        """Coefficient values (index: name), fixed ones included."""
        return self.coefficients["value"]

    @property
    def fixed(self) -> dict[str, float]:
        """Coefficients fixed to given values."""
        if "fixed" not in self.coefficients:
            return {}
        rows = self.coefficients[self.coefficients["fixed"].astype(bool)]
        return {str(n): float(v) for n, v in rows["value"].items()}

    @property
    def fits_yaw_rate(self) -> bool:
        """Whether the result has any r' term (estimated or fixed): it can predict at r' != 0."""
        return not self._left_out_r() and any(
            self.form.term(str(n)).r_order > 0 for n in _coefficient_data(self)["name"]
            if str(n) in self.form.names)

    @property
    def correlation(self) -> dict[str, pd.DataFrame]:
        """Correlation of the estimates, per equation (from :attr:`covariance`)."""
        out = {}
        for eq, cov in self.covariance.items():
            sd = np.sqrt(np.diag(cov.to_numpy()))
            with np.errstate(invalid="ignore", divide="ignore"):
                corr = cov.to_numpy() / np.outer(sd, sd)
            out[eq] = pd.DataFrame(corr, index=cov.index, columns=cov.columns)
        return out

    @cached_property
    def statsmodels(self) -> Mapping[str, Any]:
        """Each equation's statsmodels results, built on first access (per equation).

        ``result.statsmodels["Y"]`` is the :class:`~statsmodels.regression.linear_model.
        RegressionResults` (OLS, WLS) or :class:`~statsmodels.robust.robust_linear_model.
        RLMResults` of the Y equation, fitted to the stored design (columns named by term),
        response (the observed force less any fixed terms) and weights; for a staged fit a tuple
        of one results object a stage, the second fitted to the RAT runs with the first
        stage's estimates frozen (its covariance is the stage's own, without the stage-one
        uncertainty that :attr:`covariance` carries). Its numbers are those of this result.

        Raises
        ------
        KeyError
            For an equation that was not fitted, or a result not fitted to runs (converted).
        """
        return _StatsmodelsResults(self)

    def __getitem__(self, name: str) -> float:
        return float(self.coefficients.at[name, "value"])

    def loo_residuals(self) -> pd.DataFrame:
        """Leave-one-run-out residuals per run and equation (columns X, Y, N as fitted).

        Each is the run's response less the prediction of the same fit made without that run
        (for RLM, with the other runs' robust weights held at their full-fit values).

        Raises
        ------
        FitError
            For a result that was not fitted to runs (a converted result).
        """
        if self.residuals is None:
            raise FitError(f"{self.campaign}: this result ({self.method}) has no runs")
        cols = {eq: self.residuals[f"{eq}_loo"] for eq in self.diagnostics.index
                if f"{eq}_loo" in self.residuals}
        return pd.DataFrame(cols)

    def predict(self, beta: Any, r_prime: Any = 0.0, *, degrees: bool = False,
                interval: str | None = None, alpha: float | None = None) -> pd.DataFrame:
        """Predicted non-dimensional forces, optionally with confidence or prediction bands.

        Parameters
        ----------
        beta : array_like
            Drift angle, in radians (or degrees with ``degrees=True``).
        r_prime : array_like
            Non-dimensional yaw rate r'; broadcast against beta.
        interval : {None, "confidence", "prediction"}
            Add ``<col>_low`` and ``<col>_high`` columns: a band for the mean force curve
            (``"confidence"``) or for a new run's force (``"prediction"``: the residual
            variance added; for WLS, of a run with the campaign's mean weight). As
            statsmodels' ``get_prediction(...).summary_frame()`` (``mean_ci_*``,
            ``obs_ci_*``) for a joint fit; a staged fit's bands include the stage-one
            uncertainty.
        alpha : float, optional
            1 - confidence level of the bands; default the fit's.

        Returns
        -------
        pandas.DataFrame
            Columns ``beta`` [rad], ``r_prime`` and ``X_prime``/``Y_prime``/``N_prime`` for each
            fitted equation (and the bands, if asked for).

        Raises
        ------
        FitError
            When asked for r' != 0 from a fit that left out the r' terms, or for an unknown
            interval.
        """
        if interval not in (None, "confidence", "prediction"):
            raise FitError(f"interval must be None, 'confidence' or 'prediction', "
                           f"not {interval!r}")
        level = self.alpha if alpha is None else float(alpha)
        b = np.asarray(beta, dtype=float)
        b = np.deg2rad(b) if degrees else b
        r = np.asarray(r_prime, dtype=float)
        b, r = np.broadcast_arrays(np.atleast_1d(b), np.atleast_1d(r))
        b, r = b.ravel(), r.ravel()
        form = self.form
        if np.any(r != 0) and self._left_out_r():
            raise FitError(f"{self.campaign}: this fit left out every r' term "
                           f"({', '.join(self._left_out_r())}: no RAT runs), so it cannot "
                           "predict at r' != 0")
        out: dict[str, np.ndarray] = {"beta": b, "r_prime": r}
        if interval is None:
            out.update(_predicted(self, b, r))
            return pd.DataFrame(out)
        values = self.params
        for eq in self.diagnostics.index:
            total = np.zeros(b.size)
            for term in form.equation_terms(eq):
                if term.name in values.index:
                    total += values[term.name] * term.column(b, r)
            col = RESPONSE[eq]
            out[col] = total
            cov = self.covariance.get(eq)
            if cov is not None and cov.shape[0]:
                Xe = design_matrix([form.term(n) for n in cov.index], b, r)
                var = np.einsum("ij,jk,ik->i", Xe, cov.to_numpy(), Xe)
            else:
                var = np.zeros(b.size)
            if interval == "prediction":
                var = var + float(self.diagnostics.at[eq, "sigma"]) ** 2
            q = self._quantile(eq, level)
            half = q * np.sqrt(var)
            out[f"{col}_low"], out[f"{col}_high"] = total - half, total + half
        return pd.DataFrame(out)

    def _left_out_r(self) -> list[str]:
        """The r' terms left out when the fit kept none at all (an OTT-only fit)."""
        form = self.form
        with_r = [t.name for t in form.terms if t.r_order > 0]
        fitted = set(_coefficient_data(self)["name"])
        kept = [n for n in with_r if n in fitted]
        return [] if kept or not with_r else [n for n in with_r if n in self.omitted]

    def _quantile(self, eq: str, alpha: float) -> float:
        if self.method.startswith("rlm"):
            return float(norm_ppf(1 - alpha / 2))
        df = float(self.diagnostics.at[eq, "df_resid"]) if "df_resid" in self.diagnostics \
            else np.inf
        return float(t_ppf(1 - alpha / 2, df))

    def to_dict(self) -> dict[str, Any]:
        """Plain values (``json.dumps(..., allow_nan=False)`` works on it).

        A fixed coefficient has ``"fixed": true`` and null ``stderr``, ``ci_low``, ``ci_high``;
        any other number that is not finite (a statistic undefined for this fit) is null too,
        and its place is listed with the reason under ``"undefined"``.
        """
        coefs = {}
        terms = {}
        for name, row in self.coefficients.iterrows():
            is_fixed = bool(row.get("fixed", False))
            coefs[str(name)] = {"value": float(row["value"]),
                                "stderr": None if is_fixed else float(row["stderr"]),
                                "ci_low": None if is_fixed else float(row["ci_low"]),
                                "ci_high": None if is_fixed else float(row["ci_high"]),
                                "fixed": is_fixed}
            terms[str(name)] = {"equation": str(row["equation"]), "fixed": is_fixed,
                                "stage": int(row.get("stage", 0)),
                                "vif": float(row.get("vif", np.nan))}
        diags = {str(eq): {str(c): (int(v) if c in ("n", "p", "df_resid") else float(v))
                           for c, v in row.items()}
                 for eq, row in self.diagnostics.iterrows()}
        payload = {"campaign": self.campaign, "model": self.model, "n_runs": int(self.n_runs),
                "method": self.method, "staged": bool(self.staged),
                "robust_norm": self.robust_norm, "confidence": 1.0 - self.alpha,
                "conventions": self.conventions.to_dict(),
                "particulars": to_plain(dict(self.particulars)),
                "model_form": {"basis": self.form.basis,
                               "equations": {eq: self.form.formula(eq)
                                             for eq in self.form.equations}},
                "coefficients": coefs, "terms": terms, "diagnostics": diags,
                "omitted": dict(self.omitted), "runs_to_add": dict(self.runs_to_add),
                "fixed": self.fixed,
                "downweighted": {eq: {str(k): float(v) for k, v in runs.items()}
                                 for eq, runs in self.downweighted.items()},
                "notes": list(self.notes)}
        plain, undefined = plain_with_notes(payload)     # NaN -> None, its place noted
        if undefined:
            plain[UNDEFINED_KEY] = undefined
        return plain

    def summary(self) -> Summary:
        """The coefficients and diagnostics as a :class:`~captive._summary.Summary`.

        Like statsmodels' ``Summary``: ``print(result.summary())`` or ``.as_text()`` for text,
        ``.as_html()`` (a notebook shows it as a table), ``.as_latex()``. A fixed coefficient
        shows its value and ``fixed``, with no standard error and no interval.
        """
        level = f"{100 * (1 - self.alpha):g} %"
        how = self.method.upper() + (" staged" if self.staged else "")
        c = self.conventions
        title = (f"{self.campaign}: model {self.model}, {self.n_runs} runs, {how}; "
                 f"{c.system} system, derivatives in {c.basis}, {c.added_mass} added-mass "
                 f"convention; inertia removed: {c.inertia_removed}")
        rows = []
        for name, row in self.coefficients.iterrows():
            if bool(row.get("fixed", False)):
                rows.append((str(name), str(row["equation"]), f"{row['value']:.6g}", "", "",
                             "", "", "fixed"))
                continue
            rows.append((str(name), str(row["equation"]), f"{row['value']:.6g}",
                         f"{row['stderr']:.3g}", f"{row['ci_low']:.6g}",
                         f"{row['ci_high']:.6g}", _fmt(row.get("vif", np.nan), ".3g"), ""))
        coefficients = SummaryTable(
            f"coefficients ({level} intervals)",
            ("term", "eq", "value", "stderr", f"CI {level} low", "high", "VIF", ""),
            tuple(rows))
        drows = []
        for eq, d in self.diagnostics.iterrows():
            drows.append((str(eq), str(int(d["n"])), str(int(d["p"])), _fmt(d["rmse"], ".4g"),
                          _fmt(d.get("r2_centred", np.nan), ".5f"),
                          _fmt(d.get("condition_number_scaled",
                                     d.get("condition_number", np.nan)), ".3g"),
                          _fmt(d.get("aic", np.nan), ".2f"), _fmt(d.get("bic", np.nan), ".2f"),
                          _fmt(d.get("loo_rmse", np.nan), ".4g")))
        diagnostics = SummaryTable(
            "diagnostics per equation",
            ("eq", "n", "p", "rmse", "R2 centred", "cond (scaled)", "AIC", "BIC", "LOO rmse"),
            tuple(drows))
        notes = [f"{name} left out: {why}" for name, why in self.omitted.items()]
        for eq, runs in self.downweighted.items():
            if runs:
                listed = ", ".join(f"{k} ({v:.2f})" for k, v in runs.items())
                notes.append(f"{eq}: down-weighted runs: {listed}")
        notes.extend(self.notes)
        return Summary(title=title, tables=(coefficients, diagnostics), notes=tuple(notes))

    def _repr_html_(self) -> str:
        return self.summary().as_html()


# The tables of a fit are made on first access (most readers of a batch never read them):
# ``fit`` gives them as Deferred; results made elsewhere (converted, PMM) give the tables.
defer_fields(FitResult, ("coefficients", "diagnostics", "covariance", "residuals"))


def _coefficient_data(result: FitResult) -> dict[str, list[Any]]:
    """The coefficient table as columns of plain values (``name, value, stderr, ci_low,
    ci_high, equation, fixed, stage, vif``), without making the DataFrame when the fit has
    not made it yet."""
    data = data_of(result, "coefficients")
    if data is not None:
        return data
    table = result.coefficients
    out: dict[str, list[Any]] = {"name": [str(n) for n in table.index]}
    for column in table.columns:
        out[str(column)] = table[column].tolist()
    if "fixed" not in out:
        out["fixed"] = [False] * len(table)
    return out


def _diagnostic_data(result: FitResult) -> dict[str, dict[str, Any]]:
    """``{equation: {diagnostic: value}}`` without making the diagnostics table."""
    diags = data_of(result, "diagnostics")
    if diags is not None:
        return diags
    return {str(eq): dict(row.items()) for eq, row in result.diagnostics.iterrows()}


def _covariance_data(result: FitResult) -> dict[str, tuple[list[str], np.ndarray]]:
    """``{equation: (names, covariance matrix)}`` without making the covariance tables."""
    covs = data_of(result, "covariance")
    if covs is not None:
        return covs
    return {eq: ([str(n) for n in c.index], c.to_numpy()) for eq, c in result.covariance.items()}


def _residual_data(result: FitResult) -> dict[str, np.ndarray] | None:
    """The residual columns (``<eq>_resid, <eq>_loo, <eq>_weight``), or None without runs."""
    raw = result.__dict__.get("residuals")
    if raw is None:
        return None
    data = data_of(result, "residuals")
    if data is not None:
        return data
    table = result.residuals
    assert table is not None
    return {str(c): table[c].to_numpy() for c in table.columns}


def _predicted(result: FitResult, beta: np.ndarray, r_prime: np.ndarray,
               columns: TermColumns | None = None) -> dict[str, np.ndarray]:
    """``{X_prime, Y_prime, N_prime}`` as fitted (:meth:`FitResult.predict` without bands),
    from the fit's plain columns: no table made. ``columns``: the terms' columns at
    ``beta, r_prime``, if made already."""
    if columns is None:
        columns = TermColumns(beta, r_prime)
    data = _coefficient_data(result)
    values = dict(zip(data["name"], data["value"], strict=True))
    diags = data_of(result, "diagnostics")
    equations = list(diags) if diags is not None else list(result.diagnostics.index)
    form = result.form
    out: dict[str, np.ndarray] = {}
    for eq in equations:
        total = np.zeros(beta.size)
        for term in form.equation_terms(eq):
            if term.name in values:
                total += columns.scaled(term, values[term.name])
        out[RESPONSE[eq]] = total
    return out


def _fmt(value: Any, spec: str) -> str:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return ""
    return format(v, spec) if math.isfinite(v) else ""


class _StatsmodelsResults(Mapping[str, Any]):
    """Lazy ``{equation: statsmodels results}`` of a :class:`FitResult`."""

    def __init__(self, result: FitResult) -> None:
        self._result = result
        self._built: dict[str, Any] = {}

    def __getitem__(self, equation: str) -> Any:
        if equation not in self._built:
            self._built[equation] = _statsmodels_of(self._result, equation)
        return self._built[equation]

    def __iter__(self) -> Iterator[str]:
        return iter(self._result.problems)

    def __len__(self) -> int:
        return len(self._result.problems)

    def __repr__(self) -> str:
        return f"<statsmodels results of {self._result.campaign}: {', '.join(self)}>"


def _statsmodels_of(result: FitResult, equation: str) -> Any:
    problem = result.problems.get(equation)
    if problem is None:
        why = ("this result was not fitted to runs" if not result.problems else
               f"equation {equation!r} was not fitted (fitted: {', '.join(result.problems)})")
        raise KeyError(f"{result.campaign}: no statsmodels results: {why}")
    index = (result.residuals.index if result.residuals is not None
             else pd.RangeIndex(problem.n))
    params = result.params.reindex(problem.names).to_numpy(dtype=float)
    out = []
    done: list[int] = []
    base = np.asarray(problem.base_weights if problem.base_weights is not None
                      else problem.weights, dtype=float)
    for cols, rows in problem.stages:
        cols = np.asarray(cols, dtype=int)
        if cols.size == 0:
            continue
        rows = np.asarray(rows, dtype=bool)
        X = problem.X[np.ix_(rows, cols)]
        y = problem.y[rows]
        if done:
            y = y - problem.X[np.ix_(rows, np.asarray(done))] @ params[done]
        names = [problem.names[j] for j in cols]
        exog = pd.DataFrame(X, index=index[rows], columns=names)
        endog = pd.Series(y, index=index[rows], name=RESPONSE[equation])
        import statsmodels.api as sm

        if result.method == "wls":
            res = sm.WLS(endog, exog, weights=base[rows]).fit()
        elif result.method == "rlm":
            res = sm.RLM(endog, exog, M=ROBUST_NORMS[result.robust_norm or "huber"]()).fit()
        else:
            res = sm.OLS(endog, exog).fit()
        out.append(res)
        done.extend(cols.tolist())
    return out[0] if len(out) == 1 else tuple(out)


# --- design and identifiability -------------------------------------------------------------------

def design_matrix(terms: Sequence[Term], beta: np.ndarray, r_prime: np.ndarray) -> np.ndarray:
    """The regressor columns of ``terms`` at the runs' (beta [rad], r')."""
    beta = np.asarray(beta, dtype=float)
    r_prime = np.asarray(r_prime, dtype=float)
    if not terms:
        return np.empty((np.broadcast(beta, r_prime).size, 0))
    columns = TermColumns(beta, r_prime)         # factors shared by the terms
    n = np.broadcast(beta, r_prime).size
    if is_large(n) and beta.ndim <= 1 and r_prime.ndim <= 1:
        # a huge campaign: filled a column at a time (column_stack's C-ordered values, without
        # every column alive beside them)
        X = np.empty((n, len(terms)))
        for j, t in enumerate(terms):
            X[:, j] = columns(t)
        return X
    return np.column_stack([columns(t) for t in terms])


def _design(terms: Sequence[Term], beta: np.ndarray, r_prime: np.ndarray,
            columns: Mapping[str, np.ndarray] | None = None) -> np.ndarray:
    """:func:`design_matrix`, from ``columns`` (each term's column at these runs) if given."""
    if columns is None:
        return design_matrix(terms, beta, r_prime)
    if not terms:
        return np.empty((beta.size, 0))
    return np.column_stack([columns[t.name] for t in terms])


def _matrix_arrays(beta: Any, r_prime: Any, degrees: bool) -> tuple[np.ndarray, np.ndarray]:
    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    beta = np.deg2rad(beta) if degrees else beta
    r_prime = np.atleast_1d(np.asarray(r_prime, dtype=float))
    beta, r_prime = np.broadcast_arrays(beta, r_prime)
    return beta, r_prime


def check_identifiability(model: str | ModelForm, beta: Any, r_prime: Any,
                          terms: Sequence[str] | None = None, *,
                          degrees: bool = False) -> dict[str, str]:
    """Which terms a test matrix cannot determine, and why; empty when all can be.

    Usable before any run is made: pass the planned drift angles and yaw rates, and each term
    the matrix cannot determine is named with the runs to add.

    Parameters
    ----------
    model : str or ModelForm
    beta : array_like
        Drift angle of each (planned) run, in radians (degrees with ``degrees=True``).
    r_prime : array_like
        r' of each run (0 for OTT); broadcast against beta.
    terms : sequence of str, optional
        The terms to check; default all of the model's.

    Returns
    -------
    dict
        ``{term: reason}`` for every term the runs cannot determine.

    See Also
    --------
    determinable_terms : which terms a fit would keep, and the runs that would determine the
        others.
    """
    form = get_model(model)
    names = list(terms) if terms is not None else list(form.names)
    beta, r_prime = _matrix_arrays(beta, r_prime, degrees)
    problems: dict[str, str] = {}
    for eq in form.equations:
        eq_terms = [form.term(n) for n in names if form.term(n).equation == eq]
        problems |= _unidentifiable(eq_terms, beta, r_prime)
    return problems


def determinable_terms(model: str | ModelForm, beta: Any, r_prime: Any,
                       terms: Sequence[str] | None = None, *, degrees: bool = False
                       ) -> tuple[list[str], dict[str, str], dict[str, str]]:
    """The largest set of terms a test matrix determines, and why the others are left out.

    Terms whose regressor is zero in every run are left out first; of the rest, terms are taken
    from the lowest order up (total power of beta and r', then power of r', then the form's
    order) and a term is left out when its regressor is a linear combination of those already
    taken: of two terms the matrix cannot separate, the higher-order one goes.

    Parameters
    ----------
    model : str or ModelForm
    beta, r_prime, terms, degrees
        As for :func:`check_identifiability`.

    Returns
    -------
    kept : list of str
        The terms the runs determine (in the form's order).
    reasons : dict
        ``{term: why it cannot be determined}`` for every term left out.
    runs_to_add : dict
        ``{term: the runs that would determine it}``.
    """
    form = get_model(model)
    names = list(terms) if terms is not None else list(form.names)
    beta, r_prime = _matrix_arrays(beta, r_prime, degrees)
    return _determinable_terms(form, beta, r_prime, names)


def _determinable_terms(form: ModelForm, beta: np.ndarray, r_prime: np.ndarray,
                        names: Sequence[str], columns: Mapping[str, np.ndarray] | None = None
                        ) -> tuple[list[str], dict[str, str], dict[str, str]]:
    """:func:`determinable_terms` of float arrays, with the terms' columns if at hand."""
    kept: list[str] = []
    reasons: dict[str, str] = {}
    advice: dict[str, str] = {}
    for eq in form.equations:
        eq_terms = [form.term(n) for n in names if form.term(n).equation == eq]
        k, why, add = _determinable(eq_terms, beta, r_prime, columns)
        kept += k
        reasons |= why
        advice |= add
    order = {n: i for i, n in enumerate(form.names)}
    return sorted(kept, key=order.__getitem__), reasons, advice


def _distinct(values: np.ndarray) -> np.ndarray:
    return np.unique(np.round(values, 9))


def _advice(involved: Sequence[Term], beta: np.ndarray, r_prime: np.ndarray) -> str:
    """Which runs would separate the terms ``involved``."""
    rat = r_prime != 0
    hints = []
    if any(t.r_order > 0 for t in involved) and not rat.any():
        return "add RAT runs (r' != 0)"
    if any(t.r_order > 0 and t.beta_order > 0 for t in involved) and rat.any():
        rat_beta = _distinct(np.abs(beta[rat]))
        if rat_beta.size < 2:
            hints.append(f"the RAT runs are all at |beta| = {np.rad2deg(rat_beta[0]):.3g} deg: "
                         "add RAT runs at several drift angles for each r'")
    if any(t.r_order > 0 for t in involved) and rat.any():
        levels = _distinct(np.abs(r_prime[rat]))
        need = max(t.r_order for t in involved)
        if levels.size < need:
            hints.append(f"the RAT runs are at {levels.size} |r'| value(s): add RAT runs at "
                         f"more r' values (at least {need})")
    if any(t.r_order == 0 for t in involved):
        ott = ~rat
        levels = _distinct(np.abs(beta[ott]))
        need = max(t.beta_order for t in involved if t.r_order == 0)
        if levels.size < need + 1:
            hints.append(f"the OTT runs are at {levels.size} |beta| value(s): add OTT runs at "
                         "more drift angles")
    return "; ".join(hints) or "add runs at more drift angles and yaw rates"


def _zero_reason(term: Term, beta: np.ndarray, r_prime: np.ndarray) -> tuple[str, str]:
    """Why a term whose regressor is zero in every run is undetermined, and what to add."""
    rat = r_prime != 0
    if term.r_order > 0 and not rat.any():
        add = "RAT runs (r' != 0)"
        if term.r_order > 1:
            add += f" at {term.r_order} or more |r'| values"
        if term.beta_order > 0:
            add += ", each at several drift angles beta != 0"
        return ("no RAT runs: r' = 0 in every run, so the campaign determines only the "
                "pure-drift terms"), add
    if term.r_order > 0 and term.beta_order > 0 and not np.any(rat & (beta != 0)):
        return (f"its regressor {term.expression} is zero in every run (every RAT run is at "
                "beta = 0)"), ("RAT runs at drift angles beta != 0 (several, of both signs, "
                               "at each r')")
    if term.beta_order > 0 and not np.any(beta != 0):
        return (f"its regressor {term.expression} is zero in every run (every run is at "
                "beta = 0)"), "runs at drift angles beta != 0"
    return f"its regressor {term.expression} is zero in every run", \
        "runs where its regressor is not zero"


def _determinable(terms: Sequence[Term], beta: np.ndarray, r_prime: np.ndarray,
                  columns: Mapping[str, np.ndarray] | None = None
                  ) -> tuple[list[str], dict[str, str], dict[str, str]]:
    if not terms:
        return [], {}, {}
    X = _design(terms, beta, r_prime, columns)
    lean = is_large(X.shape[0])          # (a huge campaign's design, scaled in place there)
    if not _unidentifiable(terms, beta, r_prime, X, scale_in_place=lean):
        return [t.name for t in terms], {}, {}
    if lean:
        X = _design(terms, beta, r_prime, columns)
    norms = np.linalg.norm(X, axis=0)
    reasons: dict[str, str] = {}
    advice: dict[str, str] = {}
    for t, norm in zip(terms, norms, strict=True):
        if norm == 0:
            reasons[t.name], advice[t.name] = _zero_reason(t, beta, r_prime)
    order = sorted((j for j, t in enumerate(terms) if norms[j] > 0),
                   key=lambda j: (terms[j].beta_order + terms[j].r_order, terms[j].r_order, j))
    kept: list[int] = []
    for j in order:
        trial = kept + [j]
        scaled = X[:, trial] / norms[trial]
        s = np.linalg.svd(scaled, compute_uv=False)
        full = len(trial) <= scaled.shape[0] and s.min() > _RANK_TOLERANCE * s.max()
        if full:
            kept.append(j)
            continue
        t = terms[j]
        if kept:
            coef, *_ = np.linalg.lstsq(X[:, kept] / norms[kept], X[:, j] / norms[j],
                                       rcond=None)
            involved = [terms[kept[i]] for i in np.flatnonzero(np.abs(coef) > 1e-6)]
        else:
            involved = []
        names = ", ".join(i.name for i in involved) or "the other terms"
        reasons[t.name] = (f"the runs cannot separate it from {names}: its regressor "
                           f"{t.expression} is a linear combination of theirs in this test "
                           "matrix")
        advice[t.name] = _advice([t, *involved], beta, r_prime)
    return [terms[j].name for j in sorted(kept)], reasons, advice


def _unidentifiable(terms: Sequence[Term], beta: np.ndarray, r_prime: np.ndarray,
                    X: np.ndarray | None = None, *, scale_in_place: bool = False
                    ) -> dict[str, str]:
    """The terms ``X`` (their design) cannot determine, and why; ``scale_in_place``: ``X``
    may be overwritten (a huge campaign's design made for this check)."""
    if X is None:
        X = design_matrix(terms, beta, r_prime)
    problems: dict[str, str] = {}
    norms = np.linalg.norm(X, axis=0)
    for term, norm in zip(terms, norms, strict=True):
        if norm == 0:
            if term.r_order > 0 and not np.any(r_prime != 0):
                why = "no run has r' != 0 (OTT runs only): add RAT runs"
            elif term.r_order > 0 and term.beta_order > 0 and not np.any(
                    (r_prime != 0) & (beta != 0)):
                why = (f"its regressor {term.expression} is zero in every run (no RAT run has "
                       "beta != 0): add RAT runs at non-zero drift angles")
            else:
                why = f"its regressor {term.expression} is zero in every run"
            problems[term.name] = why
    keep = [j for j, t in enumerate(terms) if t.name not in problems]
    if keep:
        # (every column: the same values without the selection's copy; the singular values
        # depend on the values alone, LAPACK's copy of them being Fortran-ordered either way)
        if len(keep) < X.shape[1]:
            scaled = X[:, keep] / norms[keep]
        elif scale_in_place:
            scaled = np.divide(X, norms, out=X)
        else:
            scaled = X / norms
        if scaled.shape[0] >= scaled.shape[1]:
            # the singular values alone first: V (and the U that comes with it, the size of
            # the design) only when some are small enough to make a null space
            s = np.linalg.svd(scaled, compute_uv=False)
            if s.min() > 10 * _RANK_TOLERANCE * max(s.max(), 1e-300):
                return problems
        # the full V is needed only when there are fewer runs than terms (the U it would also
        # build costs milliseconds at 100 runs)
        _, s, vt = np.linalg.svd(scaled, full_matrices=scaled.shape[0] < scaled.shape[1])
        s_full = np.zeros(len(keep))
        s_full[: s.size] = s
        null = vt[s_full <= _RANK_TOLERANCE * max(s_full.max(), 1e-300)]
        if null.size:
            involved = [terms[keep[j]] for j in np.flatnonzero(np.any(np.abs(null) > 1e-6,
                                                                       axis=0))]
            names = ", ".join(t.name for t in involved)
            advice = _advice(involved, beta, r_prime)
            for t in involved:
                problems[t.name] = (f"the runs cannot separate {names}: their regressors are "
                                    f"linearly dependent in this test matrix ({advice})")
    return problems


def _raise_unidentifiable(campaign: str, problems: Mapping[str, str]) -> None:
    if problems:
        detail = "; ".join(f"{n}: {why}" for n, why in problems.items())
        raise IdentifiabilityError(
            f"{campaign}: the runs cannot determine {', '.join(problems)} ({detail})",
            terms=tuple(problems))


# --- the same ship and condition ------------------------------------------------------------------

def _particulars(campaign: Campaign) -> dict[str, Any]:
    c = campaign.condition
    return {"ship": campaign.ship.name, "condition": c.label, "L": campaign.ship.L,
            "B": campaign.ship.B, "d_m": c.d_m, "trim": c.trim, "C_B": c.C_B}


def check_same_condition(result: FitResult, campaign: Campaign, *, what: str = "plot") -> None:
    """Raise unless ``result`` was fitted to this ship in this load condition.

    The ship's name, L and B and the condition's d_m, trim and C_B must agree (to 1e-9). A
    result without recorded particulars (a hand-made one) passes.

    Raises
    ------
    MismatchError
        Naming every particular that differs.
    """
    mine = result.particulars
    if not mine:
        return
    theirs = _particulars(campaign)
    differ = []
    for key, value in mine.items():
        other = theirs.get(key)
        if isinstance(value, float) and isinstance(other, float):
            same = math.isclose(value, other, rel_tol=_PARTICULARS_RTOL, abs_tol=1e-12)
        else:
            same = value == other
        if not same:
            differ.append(f"{key} {value!r} (fit) against {other!r} (campaign)")
    if differ:
        raise MismatchError(
            f"{what}: the fit of {result.campaign} and the campaign {campaign.name} are of "
            f"different ships or conditions ({'; '.join(differ)}); pass mismatch_ok=True to "
            "draw them together anyway")


# --- weights --------------------------------------------------------------------------------------

def standard_error_weights(campaign: Campaign, equation: str) -> np.ndarray:
    """Least-squares weights ``1 / se'^2`` of the runs, for one equation.

    The standard errors ``X_se, Y_se`` [N] and ``N_se`` [N m] of the runs' steady means are made
    non-dimensional with the forces' scales (:func:`captive.conventions.force_scale`,
    :func:`~captive.conventions.moment_scale`) at each run's speed, in the L*d system.

    Raises
    ------
    FitError
        When the column is missing, or a value is missing, not a number or not positive.
    """
    col = SE_COLUMN[equation]
    runs = campaign.runs
    if col not in runs:
        have = ", ".join(c for c in SE_COLUMN.values() if c in runs) or "none of them"
        raise FitError(f"{campaign.name}: method 'wls' needs the runs' standard errors "
                       f"X_se, Y_se, N_se; column {col} is missing (the runs have {have}); fit "
                       "with method 'ols' or reduce the raw records first")
    se = pd.to_numeric(runs[col], errors="coerce").to_numpy(dtype=float)
    bad = ~(np.isfinite(se) & (se > 0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise FitError(f"{campaign.name}: run {runs.index[i]}: {col} is {runs[col].iloc[i]}; "
                       "a standard error must be a positive number")
    scale = (moment_scale if equation == "N" else force_scale)(
        "L*d", campaign.rho, campaign.ship.L, campaign.condition.d_m, runs["U"].to_numpy())
    return (scale / se) ** 2


# --- diagnostics as statsmodels defines them -----------------------------------------------------

def variance_inflation(X: np.ndarray) -> np.ndarray:
    """Variance inflation factors of a design's columns, as statsmodels >= 0.15 computes them.

    ``statsmodels.stats.outliers_influence.variance_inflation_factor(X, j)`` with its default
    ``standardize=True``: the columns are centred and scaled to unit standard deviation (a
    column of standard deviation 1e-10 or less, a constant, is left as it is); ``VIF_j =
    1 / (1 - R_j^2)`` with ``R_j^2`` the (uncentred) R^2 of column j regressed on the others
    without a constant, clipped to [0, 1 - 1e-15]. A design of one column has VIF 1 (statsmodels
    cannot compute it).

    Parameters
    ----------
    X : ndarray, shape (n, p)

    Returns
    -------
    ndarray, shape (p,)
    """
    X = np.asarray(X, dtype=float)
    p = X.shape[1]
    if p == 0:
        return np.empty(0)
    if p == 1:
        return np.ones(1)
    stds = X.std(axis=0)
    safe = stds > 1e-10
    Z = X.copy()
    if is_large(X.shape[0]) and X.flags.c_contiguous:
        # the arithmetic below in place on the one copy: X[:, safe] is Fortran-ordered, so its
        # means are each column's alone, summed as a contiguous column (the tests check the
        # bits)
        for j in np.flatnonzero(safe).tolist():
            column = Z[:, j]
            column -= np.ascontiguousarray(X[:, j]).mean()
            column /= stds[j]
    else:
        centred = X[:, safe]             # (the same arithmetic in place: one copy, not four)
        centred -= centred.mean(axis=0)
        centred /= stds[safe]
        Z[:, safe] = centred
        del centred
    G = Z.T @ Z
    diag = np.diag(G)
    out = np.empty(p)
    if np.all(diag > 0) and _condition_number(G) < 1e10:     # (numpy.linalg.cond's number)
        # ssr of z_j on the others = 1 / (G^-1)_jj, so 1 - R_j^2 = 1 / ((G^-1)_jj G_jj)
        ratio = np.diag(np.linalg.inv(G)) * diag
        clipped = np.clip(1.0 - 1.0 / ratio, 0.0, 1.0 - 1e-15)
        return np.asarray(1.0 / (1.0 - clipped), dtype=float)
    for j in range(p):
        others = np.delete(Z, j, axis=1)
        coef, *_ = np.linalg.lstsq(others, Z[:, j], rcond=None)
        resid = Z[:, j] - others @ coef
        tss = float(Z[:, j] @ Z[:, j])
        rsq = 1.0 - float(resid @ resid) / tss if tss > 0 else 0.0
        out[j] = 1.0 / (1.0 - min(max(rsq, 0.0), 1.0 - 1e-15))
    return out


def _condition_number(A: np.ndarray) -> float:
    """Largest over smallest singular value (statsmodels' ``condition_number``)."""
    if A.shape[1] == 0:
        return 1.0
    s = np.linalg.svd(A, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else math.inf


# --- fitting --------------------------------------------------------------------------------------

@dataclass
class _Solved:
    params: np.ndarray
    cov: np.ndarray
    df: np.ndarray          # residual degrees of freedom behind each parameter's interval
    weights: np.ndarray     # final weight of every run (0 for runs outside every stage)
    sigma: float


@dataclass
class _Stage:
    params: np.ndarray
    cov: np.ndarray
    df_resid: float
    weights: np.ndarray
    sigma: float


def _least_squares(y: np.ndarray, X: np.ndarray | Deferred, w: np.ndarray,
                   unit_weights: bool = False) -> _Stage:
    """Weighted least squares as statsmodels' WLS (OLS for unit weights), by QR.

    ``unit_weights``: every weight is 1 (OLS), and the products by ``sqrt(w)`` and ``w``,
    exact, are left out (the same numbers: a product keeps its operand's memory layout).
    ``X`` may be a huge campaign's design as made when needed.
    """
    sw: np.ndarray | None
    if unit_weights:
        sw, y_w = None, y
    else:
        sw = np.sqrt(w)
        y_w = y * sw
    design: np.ndarray
    if isinstance(X, Deferred):
        # a huge campaign's design, made for the QR (two copies of it, where numpy's qr holds
        # six: the same bits) and let go, then made again for the residuals
        projected, r = qr_projection(X.build(), sw, y_w)
        params = np.linalg.solve(r, projected)
        design = X.build()
    elif is_large(X.shape[0]):
        projected, r = qr_projection(X, sw, y_w)
        params = np.linalg.solve(r, projected)
        design = X
    else:
        A = X if sw is None else X * sw[:, None]
        q, r = np.linalg.qr(A)
        params = np.linalg.solve(r, q.T @ y_w)
        design = X
    resid = y - design @ params
    n, p = design.shape
    df = n - p
    scale = float(np.sum(resid**2 if unit_weights else w * resid**2) / df)
    r_inv = np.linalg.solve(r, np.eye(p))
    return _Stage(params=params, cov=scale * (r_inv @ r_inv.T), df_resid=float(df),
                  weights=w, sigma=math.sqrt(scale))


def _solve(method: str, y: np.ndarray, X: np.ndarray, w: np.ndarray, norm: Any) -> _Stage:
    if method in ("ols", "wls"):
        return _least_squares(y, X, w, unit_weights=method == "ols")
    import statsmodels.api as sm

    res = sm.RLM(y, X, M=norm()).fit()
    weights = np.asarray(res.weights, dtype=float)
    if weights.ndim == 0:
        weights = np.full(y.size, float(weights))
    return _Stage(params=np.asarray(res.params, dtype=float),
                  cov=np.asarray(res.cov_params(), dtype=float), df_resid=float(res.df_resid),
                  weights=weights, sigma=float(res.scale))


def _fit_stages(method: str, X: np.ndarray, y: np.ndarray, w: np.ndarray,
                stages: Sequence[tuple[np.ndarray, np.ndarray]], norm: Any,
                equation: str, campaign: str) -> _Solved:
    n, p = X.shape
    if len(stages) == 1 and len(stages[0][0]) == p and bool(np.all(stages[0][1])):
        # a joint fit of every term to every run: no selection to make
        return _fit_joint(method, X, y, w, norm, equation, campaign, n, p)
    params = np.zeros(p)
    cov = np.zeros((p, p))
    df = np.zeros(p)
    final_w = np.zeros(n)
    done: list[int] = []
    sigma = np.nan
    for cols, rows in stages:
        cols = np.asarray(cols, dtype=int)
        if cols.size == 0:
            continue
        Xs = X[np.ix_(rows, cols)]
        n_s = int(rows.sum())
        if n_s <= cols.size:
            raise FitError(f"{campaign}: equation {equation} has {cols.size} terms to fit to "
                           f"{n_s} runs; need more runs than terms to estimate the uncertainty")
        done_idx = np.asarray(done, dtype=int)
        ys = y[rows] - (X[np.ix_(rows, done_idx)] @ params[done_idx] if done else 0.0)
        try:
            res = _solve(method, ys, Xs, w[rows], norm)
        except (np.linalg.LinAlgError, ValueError, FloatingPointError) as exc:
            raise FitError(f"{campaign}: equation {equation}: the {method.upper()} fit failed "
                           f"({type(exc).__name__}: {exc})") from None
        ws = res.weights
        params[cols] = res.params
        c_s = res.cov
        if done:
            # frozen earlier-stage terms: theta_s = A^-1 Xs'W (y - Xd theta_d), so
            # d theta_s / d theta_d = -A^-1 Xs'W Xd carries their covariance into this stage
            Xd = X[np.ix_(rows, done_idx)]
            A = Xs.T @ (ws[:, None] * Xs)
            G = -np.linalg.solve(A, Xs.T @ (ws[:, None] * Xd))
            c_d = cov[np.ix_(done_idx, done_idx)]
            cov[np.ix_(cols, cols)] = c_s + G @ c_d @ G.T
            cross = G @ c_d
            cov[np.ix_(cols, done_idx)] = cross
            cov[np.ix_(done_idx, cols)] = cross.T
        else:
            cov[np.ix_(cols, cols)] = c_s
        df[cols] = res.df_resid
        final_w[rows] = ws
        sigma = res.sigma
        done.extend(cols.tolist())
    if len(stages) > 1:
        used = final_w > 0
        resid = y - X @ params
        dof = max(int(used.sum()) - p, 1)
        if method == "rlm":
            from statsmodels.robust.scale import mad

            sigma = float(mad(resid[used]))
        else:
            sigma = float(np.sqrt(np.sum(final_w[used] * resid[used] ** 2) / dof))
    return _Solved(params=params, cov=cov, df=df, weights=final_w, sigma=sigma)


def _fit_joint(method: str, X: np.ndarray | Deferred, y: np.ndarray, w: np.ndarray, norm: Any,
               equation: str, campaign: str, n: int, p: int) -> _Solved:
    """A joint fit of every term to every run (``X``: for OLS and WLS, may be the design as
    made when needed)."""
    if n <= p:
        raise FitError(f"{campaign}: equation {equation} has {p} terms to fit to {n} "
                       "runs; need more runs than terms to estimate the uncertainty")
    try:
        res = (_least_squares(y, X, w, unit_weights=method == "ols")
               if isinstance(X, Deferred) else _solve(method, y, X, w, norm))
    except (np.linalg.LinAlgError, ValueError, FloatingPointError) as exc:
        raise FitError(f"{campaign}: equation {equation}: the {method.upper()} fit failed "
                       f"({type(exc).__name__}: {exc})") from None
    # (the weights may be ``w`` itself: read, never written, they are shared)
    return _Solved(params=np.array(res.params, dtype=float), cov=np.array(res.cov),
                   df=np.full(p, res.df_resid), weights=np.asarray(res.weights, dtype=float),
                   sigma=res.sigma)


@dataclass
class _EquationArrays:
    y_obs: np.ndarray       # observed non-dimensional force of every run
    weights: np.ndarray     # absolute weights (1/se'^2 for WLS, 1 otherwise)


def _fit_equations(form: ModelForm, chosen: Sequence[str], fixed: Mapping[str, float],
                   arrays: Mapping[str, _EquationArrays], beta: np.ndarray,
                   r_prime: np.ndarray, *, method: str, staged: bool, robust_norm: str | None,
                   alpha: float, campaign: str, run_ids: Any) -> tuple[
                       list[dict[str, Any]], dict[str, dict[str, Any]], dict[str, pd.DataFrame],
                       dict[str, EquationProblem], dict[str, dict[str, float]],
                       dict[str, np.ndarray]]:
    """Solve every equation: coefficient rows, diagnostics, covariances, problems, residuals."""
    coef_rows, diags, covs, problems, down, resid_cols = _solve_equations(
        form, chosen, fixed, arrays, beta, r_prime, method=method, staged=staged,
        robust_norm=robust_norm, alpha=alpha, campaign=campaign, run_ids=run_ids)
    return coef_rows, diags, _covariance_frames(covs), problems, down, resid_cols


def _covariance_frames(covs: Mapping[str, tuple[list[str], np.ndarray]]
                       ) -> dict[str, pd.DataFrame]:
    return {eq: pd.DataFrame(cov, index=names, columns=names)
            for eq, (names, cov) in covs.items()}


def _solve_equations(form: ModelForm, chosen: Sequence[str], fixed: Mapping[str, float],
                     arrays: Mapping[str, _EquationArrays], beta: np.ndarray,
                     r_prime: np.ndarray, *, method: str, staged: bool,
                     robust_norm: str | None, alpha: float, campaign: str, run_ids: Any,
                     columns: dict[str, np.ndarray] | None = None
                     ) -> tuple[list[dict[str, Any]], dict[str, dict[str, Any]],
                                dict[str, tuple[list[str], np.ndarray]],
                                dict[str, EquationProblem], dict[str, dict[str, float]],
                                dict[str, np.ndarray]]:
    """:func:`_fit_equations` with each covariance as ``(names, matrix)``; ``run_ids`` (the
    run ids, for RLM's down-weighted runs) may be a callable that gives them; ``columns``:
    each term's regressor at the runs, if made already."""
    solution = _solve_estimates(form, chosen, fixed, arrays, beta, r_prime, method=method,
                                staged=staged, robust_norm=robust_norm, alpha=alpha,
                                campaign=campaign, run_ids=run_ids, columns=columns)
    vif, diags, resid_cols = solution.summaries()
    coef_rows = [{**row, "vif": value} for row, value in zip(solution.coef_rows, vif,
                                                             strict=True)]
    return (coef_rows, diags, solution.covs, solution.problems, solution.down, resid_cols)


@dataclass
class _EquationFit:
    """One equation as solved, with what its diagnostics and residuals are made from."""
    X: np.ndarray | None     # None: made again by ``design`` when read (a huge campaign)
    y: np.ndarray
    y_obs: np.ndarray
    w: np.ndarray
    w_abs: np.ndarray
    solved: _Solved
    problem: EquationProblem
    stages: tuple[tuple[np.ndarray, np.ndarray], ...]
    used: np.ndarray
    design: Deferred | None = None


@dataclass
class _Solution:
    """The estimates of every equation (``coef_rows`` without their ``vif``, ``covs``,
    ``problems``, ``down``); :meth:`summaries` makes the rest."""
    coef_rows: list[dict[str, Any]]
    covs: dict[str, tuple[list[str], np.ndarray]]
    problems: dict[str, EquationProblem]
    down: dict[str, dict[str, float]]
    equations: dict[str, _EquationFit]
    method: str
    staged: bool

    def summaries(self) -> tuple[list[float], dict[str, dict[str, Any]],
                                 dict[str, np.ndarray]]:
        """Each coefficient row's VIF, the diagnostics per equation and the residual columns
        (``<eq>_resid, <eq>_loo, <eq>_weight``)."""
        vifs: dict[str, np.ndarray] = {}
        diags: dict[str, dict[str, Any]] = {}
        resid_cols: dict[str, np.ndarray] = {}
        for eq, part in self.equations.items():
            vifs[eq], diags[eq], resid, loo = _equation_summary(part, self.method, self.staged)
            resid_cols[f"{eq}_resid"] = resid
            resid_cols[f"{eq}_loo"] = loo
            resid_cols[f"{eq}_weight"] = part.solved.weights
        position = {eq: {n: j for j, n in enumerate(part.problem.names)}
                    for eq, part in self.equations.items()}
        vif = [float(vifs[row["equation"]][position[row["equation"]][row["name"]]])
               if not row["fixed"] else np.nan for row in self.coef_rows]
        return vif, diags, resid_cols


def _solve_estimates(form: ModelForm, chosen: Sequence[str], fixed: Mapping[str, float],
                     arrays: Mapping[str, _EquationArrays], beta: np.ndarray,
                     r_prime: np.ndarray, *, method: str, staged: bool,
                     robust_norm: str | None, alpha: float, campaign: str, run_ids: Any,
                     columns: dict[str, np.ndarray] | None = None) -> _Solution:
    """The estimates and their covariance, equation by equation (:func:`_solve_equations`
    without the diagnostics: :meth:`_Solution.summaries` makes them when asked)."""
    norm = ROBUST_NORMS[robust_norm or "huber"] if method == "rlm" else None
    is_ott = r_prime == 0
    rows_all = np.ones(beta.size, dtype=bool)
    coef_rows: list[dict[str, Any]] = []
    covs: dict[str, tuple[list[str], np.ndarray]] = {}
    problems_out: dict[str, EquationProblem] = {}
    down: dict[str, dict[str, float]] = {}
    parts: dict[str, _EquationFit] = {}
    designs = {}
    lean = is_large(beta.size)       # a huge campaign: each design made when it is solved

    def design_of(eq: str) -> tuple[list[Term], list[Term], np.ndarray | None,
                                    np.ndarray | None]:
        est = [form.term(n) for n in chosen if form.term(n).equation == eq]
        fix = [t for t in form.equation_terms(eq) if t.name in fixed]
        joint = lean and not staged and method != "rlm" and columns is None
        made = (est, fix, None if joint else _design(est, beta, r_prime, columns),
                _design(fix, beta, r_prime, columns) if fix else None)
        if lean and columns is not None:
            for t in est + fix:
                columns.pop(t.name, None)
        return made

    if not lean:
        designs = {eq: design_of(eq) for eq in arrays}
        if columns is not None:
            columns.clear()      # made for this fit: the designs hold what is needed of them
    for eq, arr in arrays.items():
        est, fix, X, X_fix = designs.pop(eq) if eq in designs else design_of(eq)
        y_obs = arr.y_obs
        # (without fixed terms the response as observed: y - 0.0 is y, to the bit)
        y = y_obs - X_fix @ np.array([fixed[t.name] for t in fix]) if fix else y_obs
        w_abs = arr.weights
        mean_weight = w_abs.mean()
        # (unit weights as they are: a division by 1 is exact)
        w = w_abs if mean_weight == 1.0 else w_abs / mean_weight
        stages: tuple[tuple[np.ndarray, np.ndarray], ...]
        if staged:
            stages = (
                (np.array([j for j, t in enumerate(est) if t.r_order == 0], dtype=int), is_ott),
                (np.array([j for j, t in enumerate(est) if t.r_order > 0], dtype=int), ~is_ott))
        else:
            stages = ((np.arange(len(est)), rows_all),)
        # a huge campaign's design is made again when read (from the runs' beta and r'), not
        # kept beside the other equations' and the campaign
        remade = _remade_design(est, beta, r_prime) if lean else None
        n, p = beta.size, len(est)
        if p and X is None:          # (a huge campaign's joint OLS or WLS fit)
            assert remade is not None
            solved = _fit_joint(method, remade, y, w, norm, eq, campaign, n, p)
        elif p:
            assert X is not None
            solved = _fit_stages(method, X, y, w, stages, norm, eq, campaign)
        else:
            solved = _Solved(np.zeros(0), np.zeros((0, 0)), np.zeros(0), w.copy(),
                             float(np.sqrt(np.mean(y**2))))
        used = np.zeros(beta.size, dtype=bool)
        for cols, rows in stages:
            if len(cols) or not p:
                used |= rows
        problem = EquationProblem(equation=eq, names=tuple(t.name for t in est),
                                  X=X if remade is None else remade,  # type: ignore[arg-type]
                                  y=y,
                                  weights=solved.weights, stages=tuple(stages),
                                  base_weights=w, weight_scale=float(mean_weight))
        problems_out[eq] = problem
        parts[eq] = _EquationFit(X=X if remade is None else None, y=y, y_obs=y_obs, w=w,
                                 w_abs=w_abs, solved=solved, problem=problem, stages=stages,
                                 used=used, design=remade)
        del X

        # each parameter's quantile (its stage's degrees of freedom)
        qs = ([float(norm_ppf(1 - alpha / 2))] * p if method == "rlm"
              else [_t_quantile(1 - alpha / 2, float(df)) for df in solved.df])
        se = np.sqrt(np.diag(solved.cov))
        stage_of = {j: (0 if not staged else (1 if est[j].r_order == 0 else 2))
                    for j in range(p)}
        by_name = {t.name: j for j, t in enumerate(est)}
        for t in form.equation_terms(eq):
            if t.name in by_name:
                j = by_name[t.name]
                v, s = float(solved.params[j]), float(se[j])
                qj = qs[j]
                coef_rows.append({"name": t.name, "value": v, "stderr": s,
                                  "ci_low": v - qj * s, "ci_high": v + qj * s,
                                  "equation": eq, "fixed": False, "stage": stage_of[j]})
            elif t.name in fixed:
                coef_rows.append({"name": t.name, "value": fixed[t.name], "stderr": np.nan,
                                  "ci_low": np.nan, "ci_high": np.nan, "equation": eq,
                                  "fixed": True, "stage": 0})
        names = [t.name for t in est]
        covs[eq] = (names, solved.cov)
        if method == "rlm":
            low = solved.weights < _FULL_WEIGHT
            order = np.argsort(solved.weights[low], kind="stable")
            ids = (run_ids() if callable(run_ids) else run_ids)[low][order]
            down[eq] = {str(k): float(v) for k, v in zip(ids, solved.weights[low][order],
                                                         strict=True)}
    if columns is not None:
        columns.clear()
    return _Solution(coef_rows=coef_rows, covs=covs, problems=problems_out, down=down,
                     equations=parts, method=method, staged=staged)


def _remade_design(terms: Sequence[Term], beta: np.ndarray, r_prime: np.ndarray) -> Deferred:
    """A huge campaign's design of ``terms``, made again each time it is asked for (the same
    values: :func:`design_matrix`)."""
    return Deferred(lambda: _design(terms, beta, r_prime))


@lru_cache(maxsize=1024)
def _t_quantile(probability: float, df: float) -> float:
    """Student's t quantile (:func:`captive._distributions.t_ppf`), kept for the few degrees of
    freedom a batch of campaigns asks again and again."""
    return float(t_ppf(probability, df))


def _equation_summary(part: _EquationFit, method: str, staged: bool
                      ) -> tuple[np.ndarray, dict[str, Any], np.ndarray, np.ndarray]:
    """One equation's VIF per estimated term, diagnostics, residuals and leave-one-out
    residuals."""
    y, y_obs, w, w_abs, solved = part.y, part.y_obs, part.w, part.w_abs, part.solved
    X = part.X
    problem = part.problem
    if X is None:                            # a huge campaign's design, made again for this
        assert part.design is not None
        X = part.design.build()
        problem = replace(problem, X=X)      # (the result's problem keeps none)
    used, stages = part.used, part.stages
    n, p = X.shape
    n_used = int(used.sum())
    every = n_used == n                      # every run in the fit: no selection to make
    resid = y - X @ solved.params
    loo = loo_residuals(problem) if p else resid.copy()
    vif = np.full(p, np.nan)
    if not staged and p:
        vif[:] = variance_inflation(X)
    for cols, rows in stages if staged else ():
        cols = np.asarray(cols, dtype=int)
        if cols.size:
            vif[cols] = variance_inflation(X[np.ix_(np.asarray(rows, dtype=bool), cols)])
    r_used = resid if every else resid[used]
    ss_res = float(np.sum(r_used**2))
    y_used = y_obs if every else y_obs[used]
    wn = w if every else w[used]
    if method == "wls":
        mean_w = float(np.sum(wn * y_used) / np.sum(wn))
        ss_tot = float(np.sum(wn * (y_used - mean_w) ** 2))
        ss_fit = float(np.sum(wn * r_used**2))
    else:
        ss_tot = float(np.sum((y_used - y_used.mean()) ** 2))
        ss_fit = ss_res
    dof = n_used - p
    # (unit weights but for WLS: their weighted sums are the plain ones, their logs 0)
    weighted = method == "wls"
    ssr_w = float(np.sum(wn * r_used**2)) if weighted else ss_res
    if method == "rlm" or ssr_w <= 0:
        aic = bic = np.nan
    else:
        llf = (-0.5 * n_used * (np.log(2 * np.pi) + np.log(ssr_w / n_used) + 1)
               + 0.5 * (float(np.sum(np.log(wn))) if weighted else 0.0))
        aic, bic = -2 * llf + 2 * p, -2 * llf + p * np.log(n_used)
    loo_used = loo if every else loo[used]
    design = X if every and method != "wls" else (
        X[used] * (np.sqrt(wn)[:, None] if method == "wls" else 1.0))
    condition_number = _condition_number(design)
    if p:
        norms = np.linalg.norm(design, axis=0)
        # (a design of this call's own, a huge campaign's made again or a weighted copy,
        # scaled in place: the same values)
        own = design is not X or part.X is None
        del X
        condition_scaled = _condition_number(np.divide(design, norms, out=design) if own
                                             else design / norms)
    diag = {
        "n": n_used, "p": p, "df_resid": dof, "rmse": np.sqrt(ss_res / n_used),
        "sigma": solved.sigma,
        "r2_centred": 1.0 - ss_fit / ss_tot if ss_tot > 0 else np.nan,
        "condition_number": condition_number,
        "condition_number_scaled": condition_scaled if p else 1.0,
        "max_vif": (float(vif.max()) if not np.isnan(vif).any() else float(np.nanmax(vif)))
        if p else np.nan,
        "aic": aic, "bic": bic,
        "loo_rmse": float(np.sqrt(np.mean(loo_used**2))),
        "chi2_reduced": (float(np.sum(w_abs[used] * r_used**2) / dof)
                         if method == "wls" and dof > 0 else np.nan)}
    return vif, diag, resid, loo


_COEFFICIENT_COLUMNS = ("value", "stderr", "ci_low", "ci_high", "equation", "fixed", "stage",
                        "vif")


def _coefficient_columns(coef_rows: Sequence[Mapping[str, Any]]) -> dict[str, list[Any]]:
    return {key: [row[key] for row in coef_rows] for key in ("name", *_COEFFICIENT_COLUMNS)}


def _coefficient_frame(coef_rows: Sequence[Mapping[str, Any]]) -> pd.DataFrame:
    """The coefficient table (the frame ``DataFrame(rows).set_index("name")`` gives, made
    from columns: the same dtypes and values, in a sixth of the time)."""
    return _columns_frame(_coefficient_columns(coef_rows))


def _columns_frame(columns: Mapping[str, list[Any]]) -> pd.DataFrame:
    """The coefficient table of :func:`_coefficient_columns`."""
    return pd.DataFrame({k: columns[k] for k in _COEFFICIENT_COLUMNS},
                        index=pd.Index(columns["name"]))


class _Later:
    """A value made by ``make()`` on the first call, and kept."""

    def __init__(self, make: Callable[[], Any]) -> None:
        self._make: Callable[[], Any] | None = make
        self._value: Any = None

    def __call__(self) -> Any:
        if self._make is not None:
            self._value = self._make()
            self._make = None
        return self._value


class _LazyMapping(Mapping[str, Any]):
    """A mapping made by ``make()`` when first read (a fit's diagnostics, its residual
    columns)."""

    def __init__(self, make: Callable[[], Mapping[str, Any]]) -> None:
        self._made = _Later(make)

    def __getitem__(self, key: str) -> Any:
        return self._made()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._made())

    def __len__(self) -> int:
        return len(self._made())

    def __repr__(self) -> str:
        return repr(self._made())


class _LazyColumns(Mapping[str, list[Any]]):
    """Columns of plain values, one of them (``later``) made by ``make()`` when first read:
    the coefficient columns, whose VIF a batch's second fit never reads."""

    def __init__(self, columns: dict[str, list[Any]], later: str,
                 make: Callable[[], list[Any]]) -> None:
        self._columns = columns
        self._later = later
        self._make = _Later(make)

    def __getitem__(self, key: str) -> list[Any]:
        if key == self._later:
            return self._make()
        return self._columns[key]

    def __iter__(self) -> Iterator[str]:
        yield from self._columns
        yield self._later

    def __len__(self) -> int:
        return len(self._columns) + 1

    def __repr__(self) -> str:
        return repr(dict(self))


_INTEGER_DIAGNOSTICS = ("n", "p", "df_resid")


def _diagnostic_frame(diags: Mapping[str, Mapping[str, Any]]) -> pd.DataFrame:
    """The diagnostics table (``DataFrame.from_dict(diags, orient="index")`` with the counts
    as integers, made from columns)."""
    eqs = list(diags)
    names = list(next(iter(diags.values()))) if diags else []
    columns = {n: np.array([diags[eq][n] for eq in eqs],
                           dtype=int if n in _INTEGER_DIAGNOSTICS else float) for n in names}
    return pd.DataFrame(columns, index=pd.Index(eqs))


def _residual_frame(campaign: Campaign, beta: np.ndarray, r_prime: np.ndarray,
                    resid_cols: Mapping[str, np.ndarray]) -> pd.DataFrame:
    runs = campaign.runs
    columns = {"test": runs["test"].to_numpy(), "beta": beta, "r_prime": r_prime, **resid_cols}
    return pd.DataFrame(columns, index=runs.index.astype(str))


#: Terms chosen (:func:`_choose_terms`) by form, candidates and test matrix: the campaigns of a
#: test programme are mostly run at one matrix, and the choice depends on nothing else.
_CHOSEN: dict[tuple[Any, ...], tuple[list[str], dict[str, str], dict[str, str]]] = {}
_CHOSEN_SIZE = 256


def _choice_key(form: ModelForm, beta: np.ndarray, r_prime: np.ndarray,
                candidates: Sequence[str], staged: bool) -> tuple[Any, ...] | None:
    """What a choice of terms depends on: the terms as printed, the candidates and a digest
    of the test matrix; None for a form with a hand-written regressor (not kept)."""
    import hashlib

    if any(t.factors is None for t in form.terms):
        return None
    digest = hashlib.blake2b(digest_size=16)
    for values in (beta, r_prime):
        digest.update(np.ascontiguousarray(values, dtype=float).tobytes())
    terms = tuple((t.name, t.equation, t.factors, t.sign, t.r_order, t.beta_order)
                  for t in form.terms)
    return terms, tuple(candidates), staged, beta.shape, digest.digest()


def _choose_terms(form: ModelForm, campaign: str, beta: np.ndarray, r_prime: np.ndarray,
                  candidates: list[str], staged: bool, drop: bool,
                  columns: Mapping[str, np.ndarray] | None = None
                  ) -> tuple[list[str], dict[str, str], dict[str, str]]:
    """The terms to estimate; those left out with their reasons and the runs to add (a choice
    made before for the same form, candidates and test matrix is taken as it was)."""
    key = _choice_key(form, beta, r_prime, candidates, staged) if drop else None
    found = _CHOSEN.get(key) if key is not None else None
    if found is None:
        found = _chosen_terms(form, campaign, beta, r_prime, candidates, staged, drop, columns)
        if key is not None:
            if len(_CHOSEN) >= _CHOSEN_SIZE:
                _CHOSEN.clear()
            _CHOSEN[key] = found
    kept, reasons, advice = found
    return list(kept), dict(reasons), dict(advice)


def _chosen_terms(form: ModelForm, campaign: str, beta: np.ndarray, r_prime: np.ndarray,
                  candidates: list[str], staged: bool, drop: bool,
                  columns: Mapping[str, np.ndarray] | None = None
                  ) -> tuple[list[str], dict[str, str], dict[str, str]]:
    is_ott = r_prime == 0
    if staged:
        pure = [n for n in candidates if form.term(n).r_order == 0]
        with_r = [n for n in candidates if form.term(n).r_order > 0]
        parts = [(pure, is_ott, "OTT"), (with_r, ~is_ott, "RAT")]
    else:
        parts = [(candidates, np.ones(beta.size, dtype=bool), "")]
    if not drop:
        problems: dict[str, str] = {}
        for names, rows, label in parts:
            found = check_identifiability(form, beta[rows], r_prime[rows], names)
            if label:
                found = {n: f"{why} (staged fit: {label} runs only)" for n, why in found.items()}
            problems |= found
        _raise_unidentifiable(campaign, problems)
        return candidates, {}, {}
    kept: list[str] = []
    reasons: dict[str, str] = {}
    advice: dict[str, str] = {}
    for names, rows, label in parts:
        if label:
            k, why, add = determinable_terms(form, beta[rows], r_prime[rows], names)
        else:                                   # every run: the columns made once serve
            k, why, add = _determinable_terms(form, beta, r_prime, names, columns)
        kept += k
        if label:
            why = {n: f"{w} (staged fit: {label} runs only)" for n, w in why.items()}
        reasons |= why
        advice |= add
    order = {n: i for i, n in enumerate(form.names)}
    return sorted(kept, key=order.__getitem__), reasons, advice


def fit(campaign: Campaign, model: str | ModelForm | Mapping[str, Any] = "inoue1981", *,
        terms: Sequence[str] | None = None, method: str = "ols", staged: bool = False,
        fixed: Mapping[str, float] | None = None, robust_norm: str = "huber",
        alpha: float = 0.05, undetermined: str | None = None,
        check_inertia: bool = True) -> FitResult:
    """Fit a model form to a campaign.

    Parameters
    ----------
    campaign : Campaign
    model : str, ModelForm or mapping
        A name from :data:`captive.models.MODELS` (``"inoue1981"``, ``"kijima1990"``,
        ``"mmg_cubic"``, ``"linear"``), a :class:`~captive.models.ModelForm`, a spec mapping or
        the path of a ``.toml`` spec (see :func:`captive.models.model_from_spec`).
    terms : sequence of str, optional
        The terms to fit. By default all of the model's that the runs determine.
    method : {"ols", "wls", "rlm"}
        Ordinary, weighted (weights from the runs' ``X_se, Y_se, N_se``) or robust least squares.
    staged : bool
        Fit the pure-drift terms to the OTT runs, freeze them, then the r' terms to the RAT runs.
    fixed : mapping of str to float, optional
        Coefficients held at given values instead of estimated.
    robust_norm : {"huber", "tukey", "hampel", "andrews"}
        The M-estimator's norm for ``method="rlm"``.
    alpha : float
        1 - confidence level of the intervals.
    undetermined : {"drop", "raise"}, optional
        What to do with terms the runs cannot determine: leave them out, each listed in
        ``result.omitted`` with its reason and in ``result.runs_to_add`` with the runs that
        would determine it (``"drop"``, the default when ``terms`` is not given), or raise
        :class:`~captive.errors.IdentifiabilityError` (``"raise"``, the default when it is).
    check_inertia : bool
        Check the campaign's ``inertia_corrected`` declaration against the fitted Y'_r and N'_r
        when RAT runs at or near beta = 0 exist (:func:`captive.inertia.check_declaration`);
        warns :class:`~captive.errors.InertiaWarning`.

    Returns
    -------
    FitResult

    Raises
    ------
    IdentifiabilityError
        With ``undetermined="raise"`` (or terms named), naming each term the runs cannot
        determine (and the runs to add).
    FitError
        For an unknown model, term, method or norm, too few runs, missing standard errors for
        WLS, or a staged fit without both OTT and RAT runs.
    """
    if getattr(campaign, "pmm", None) is not None:     # PMM runs: the time-domain route
        if str(method).lower() != "ols":
            raise FitError(f"{campaign.name}: PMM runs are fitted by the time-domain regression "
                           f"(ols), not {method!r}")
        from .pmm.fit import fit_pmm

        return fit_pmm(campaign, model, terms=terms, staged=staged, fixed=fixed, alpha=alpha)
    form = get_model(model)
    if not 0 < alpha < 1:
        raise FitError(f"alpha must be between 0 and 1, not {alpha!r}")
    method = str(method).lower()
    if method not in METHODS:
        raise FitError(f"unknown method {method!r}; use one of {', '.join(METHODS)}")
    if method == "rlm" and robust_norm not in ROBUST_NORMS:
        raise FitError(f"unknown robust norm {robust_norm!r}; use one of "
                       f"{', '.join(ROBUST_NORMS)}")
    if undetermined is None:
        undetermined = "drop" if terms is None else "raise"
    if undetermined not in UNDETERMINED:
        raise FitError(f"undetermined must be one of {', '.join(UNDETERMINED)}, not "
                       f"{undetermined!r}")
    fixed = {str(k): float(v) for k, v in (fixed or {}).items()}
    for name, value in fixed.items():
        form.term(name)
        if not np.isfinite(value):
            raise FitError(f"fixed coefficient {name} = {value!r} is not a finite number")

    beta = np.asarray(campaign.column("beta"), dtype=float)
    r_prime = np.asarray(campaign.column("r_prime"), dtype=float)
    is_ott = r_prime == 0
    omitted: dict[str, str] = {}
    if terms is None:
        candidates = [n for n in form.names if n not in fixed]
    else:
        candidates = list(dict.fromkeys(terms))
        for name in candidates:
            form.term(name)          # unknown names raise FitError
        both = [n for n in candidates if n in fixed]
        if both:
            raise FitError(f"{', '.join(both)}: asked both to fit and to fix")
        omitted = {n: "not asked for" for n in form.names
                   if n not in candidates and n not in fixed}
    if staged and (is_ott.all() or not is_ott.any()):
        raise FitError(f"{campaign.name}: a staged fit needs both OTT runs (for the "
                       "pure-drift terms) and RAT runs (for the r' terms); this campaign has "
                       f"{int(is_ott.sum())} OTT and {int((~is_ott).sum())} RAT runs")
    columns: dict[str, np.ndarray] | None = None
    if not is_large(beta.size):  # (a huge campaign: each design made when needed, not kept)
        at_runs = TermColumns(beta, r_prime)
        columns = {t.name: at_runs(t) for t in form.terms}
        del at_runs             # (its factors: the columns hold what the fit needs)
    chosen, left_out, runs_to_add = _choose_terms(form, campaign.name, beta, r_prime,
                                                  candidates, staged, undetermined == "drop",
                                                  columns)
    for name, why in left_out.items():
        add = runs_to_add.get(name)
        omitted[name] = f"{why} (to determine it: {add})" if add else why
    omitted = {n: omitted[n] for n in form.names if n in omitted}

    equations = [eq for eq in form.equations
                 if any(form.term(n).equation == eq for n in chosen + list(fixed))]
    notes: list[str] = []
    arrays: dict[str, _EquationArrays] = {}
    ones = None if method == "wls" else np.ones(beta.size)   # (read only: shared)
    if ones is not None:
        ones.flags.writeable = False
    for eq in equations:
        if ones is None:
            w_abs = standard_error_weights(campaign, eq)
        else:
            w_abs = ones
        arrays[eq] = _EquationArrays(y_obs=np.asarray(campaign.column(RESPONSE[eq]),
                                                      dtype=float), weights=w_abs)
    solution = _solve_estimates(form, chosen, fixed, arrays, beta, r_prime, method=method,
                                staged=staged, robust_norm=robust_norm, alpha=alpha,
                                campaign=campaign.name,
                                run_ids=lambda: campaign.runs.index.astype(str),
                                columns=columns)
    coef_rows, covs, problems_out, down = (solution.coef_rows, solution.covs,
                                           solution.problems, solution.down)
    # the VIF, the diagnostics and the residuals (leave-one-out included) made when first
    # read: a batch's second fit of a campaign reads none of them
    summaries = _Later(solution.summaries)
    coefficient_columns = _LazyColumns(
        {key: [row[key] for row in coef_rows] for key in ("name", *_COEFFICIENT_COLUMNS)
         if key != "vif"}, "vif", lambda: summaries()[0])
    diags = _LazyMapping(lambda: summaries()[1])
    resid_cols = _LazyMapping(lambda: summaries()[2])
    if not coef_rows:
        raise FitError(f"{campaign.name}: nothing to fit (no terms chosen)")
    if staged:
        notes.append("staged fit: pure-drift terms from the OTT runs, frozen; r' terms from the "
                     "RAT runs; stage-two covariance includes the stage-one uncertainty")
    if method == "rlm":
        notes.append(f"robust fit ({robust_norm} norm): intervals are asymptotic (normal); "
                     "leave-one-out residuals hold the robust weights at their full-fit values")
    if method == "wls":
        notes.append("WLS weights 1/se'^2 from the runs' standard errors, relative (residual "
                     "scale estimated)")
    if left_out and terms is None and not is_ott.all():
        notes.append("left out as the test matrix cannot determine them: "
                     + ", ".join(left_out))

    conventions = Conventions(system="L*d", basis=form.basis,
                              inertia_removed=campaign.inertia_removed, added_mass="measured")
    result = FitResult(campaign=campaign.name, model=form.name,
                       coefficients=Deferred(lambda: _columns_frame(coefficient_columns),
                                              coefficient_columns),
                       diagnostics=Deferred(lambda: _diagnostic_frame(diags), diags),
                       conventions=conventions, omitted=omitted,
                       n_runs=campaign.n_runs, method=method, alpha=alpha,
                       covariance=deferred(lambda: _covariance_frames(covs), covs),
                       staged=bool(staged),
                       robust_norm=robust_norm if method == "rlm" else None,
                       downweighted=down,
                       residuals=Deferred(lambda: _residual_frame(campaign, beta, r_prime,
                                                                   resid_cols), resid_cols),
                       notes=tuple(notes), model_form=form, problems=problems_out,
                       runs_to_add={n: runs_to_add[n] for n in omitted if n in runs_to_add},
                       particulars=_particulars(campaign))
    if check_inertia:
        from .inertia import check_declaration

        check_declaration(campaign, result)
    return result
