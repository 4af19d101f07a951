"""Converting fitted derivatives: to the MMG added-mass convention, and between model forms.

**Added mass.** Measured (fluid-force) derivatives contain the ideal-fluid reactions of steady
turning; the MMG standard method's hull forces do not, its equations of motion carrying
``(m + m_x) u r`` and ``-(m + m_y) v r`` instead (Yasukawa & Yoshimura 2015, eq. 4). In a steady
turn at midship, ``u = U cos(beta)``, ``v = -U sin(beta)``, so::

    Y'_H = Y'_F + m'_x cos(beta) r'        X'_H = X'_F - m'_y v' r'        N'_H = N'_F

The X shift is exactly a ``v' r'`` term; the Y shift is ``m'_x r'`` only to first order:
``cos(beta) = 1 - v'^2/2 - v'^4/8 - ...``, so in a cubic form Y'_vvr moves by ``-m'_x/2`` as
well, and higher terms have no coefficient to go to. :func:`to_mmg_added_mass` therefore converts
the *runs* (each run's force by the exact terms above) and refits the same form the same way
(method, weights, stages, fixed terms): the result is the fit that form gives to the hull forces,
exact for every form; a fit of runs made from an MMG set with these terms converts back to the
set. A result with no runs (a form conversion) gets the coefficient shifts of the series, and a
note that they are approximate.

**Between forms**. Beta-power and v-power bases, and ``|x| x`` and cubic terms, are not exactly
convertible. :func:`convert_form` refits the target form to the source fit's predicted force
curves over the tested domain (the OTT drift-angle range at r' = 0 and, at every tested r', the
RAT drift-angle range) and reports how well it could: the RMS and largest difference of the
curves. The coefficients are a linear map of the source's, so their covariance is carried over;
a target coefficient the map takes from no source coefficient (its regressor has nothing in
common with the source's curves) is a structural zero, reported as exactly 0 with no
uncertainty.

References
----------
.. [1] H. Yasukawa, Y. Yoshimura, "Introduction of MMG standard method for ship maneuvering
   predictions", J. Mar. Sci. Technol. 20, 2015, pp. 37-52 (eq. 4, the equations of motion).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import pandas as pd

from ._distributions import norm_ppf, t_ppf
from .errors import FitError
from .fit import (
    RESPONSE,
    FitResult,
    _EquationArrays,
    _fit_equations,
    design_matrix,
    determinable_terms,
)
from .models import ModelForm, Term, get_model

__all__ = ["convert_form", "domain_grid", "to_mmg_added_mass"]

_STRUCTURAL_ZERO = 1e-10     # |A_ij| ||x_i|| / ||x_j|| below this: no part of the source term
_PROBE_BETA = np.deg2rad(np.array([-17.0, -9.0, -3.0, 0.0, 2.0, 7.0, 13.0]))
_PROBE_R = np.array([-0.7, -0.3, 0.0, 0.2, 0.5, 0.9, 0.4])


def _proportional_to(term: Term, target: np.ndarray, b: np.ndarray, r: np.ndarray
                     ) -> float | None:
    """k when ``term.column == k * target`` at the probe points, else None."""
    col = term.column(b, r)
    k = float(col @ target / (target @ target))
    return k if np.allclose(col, k * target, rtol=1e-12, atol=1e-14) and k != 0 else None


def _find(form: ModelForm, equation: str,
          target: Callable[[np.ndarray, np.ndarray], np.ndarray]) -> tuple[Term, float] | None:
    """The term of ``equation`` whose regressor is a multiple of ``target``, and the multiple."""
    b, r = np.meshgrid(_PROBE_BETA, _PROBE_R)
    b, r = b.ravel(), r.ravel()
    values = target(b, r)
    for t in form.equation_terms(equation):
        k = _proportional_to(t, values, b, r)
        if k is not None:
            return t, k
    return None


def to_mmg_added_mass(result: FitResult, mx_prime: float,
                      my_prime: float | None = None) -> FitResult:
    """Measured (fluid-force) derivatives to the MMG standard's hull derivatives.

    Parameters
    ----------
    result : FitResult
        A fit in the ``"measured"`` added-mass convention.
    mx_prime, my_prime : float
        Non-dimensional added masses m'_x, m'_y in the result's system (L*d). ``my_prime`` is
        needed only when the fit has an X equation.

    Returns
    -------
    FitResult
        ``conventions.added_mass == "mmg"``. For a result fitted to runs: the same form fitted
        the same way to the runs' hull forces ``Y'_F + m'_x cos(beta) r'``, ``X'_F - m'_y v' r'``
        (N' unchanged); fixed coefficients stay fixed, those of r' in Y' and of v' r' in X'
        shifted by m'_x and -m'_y. For a result without runs: the coefficient of r' in Y' raised
        by m'_x (and one of v'^2 r' or beta^2 r' lowered by m'_x/2, where the form has it), that
        of v' r' in X' lowered by m'_y, standard errors unchanged, with a note that the higher
        terms of cos(beta) are left out.

    Raises
    ------
    FitError
        When the result already is in the MMG convention, ``my_prime`` is missing for an X
        equation, or (without runs) the form has no r' term in Y' or no v' r' term in X'.
    """
    if result.conventions.added_mass != "measured":
        raise FitError(f"{result.campaign}: the derivatives already are in the "
                       f"{result.conventions.added_mass!r} added-mass convention")
    eqs = set(result.diagnostics.index)
    if "X" in eqs and my_prime is None:
        raise FitError(f"{result.campaign}: the fit has an X equation; give m'_y too")
    if result.problems and result.residuals is not None:
        return _mmg_from_runs(result, float(mx_prime),
                              None if my_prime is None else float(my_prime))
    return _mmg_from_coefficients(result, float(mx_prime),
                                  None if my_prime is None else float(my_prime))


def _ideal_fluid(equation: str, beta: np.ndarray, r: np.ndarray, mx: float,
                 my: float | None) -> np.ndarray:
    """What turns a run's measured force into the MMG hull force (added to it)."""
    if equation == "Y":
        return mx * np.cos(beta) * r
    if equation == "X":
        return -(my or 0.0) * (-np.sin(beta)) * r
    return np.zeros(beta.size)


def _mmg_from_runs(result: FitResult, mx: float, my: float | None) -> FitResult:
    form = result.form
    runs = result.residuals
    assert runs is not None
    beta = runs["beta"].to_numpy(dtype=float)
    r = runs["r_prime"].to_numpy(dtype=float)
    fixed = dict(result.fixed)
    shifts = _coefficient_shifts(form, mx, my, set(result.diagnostics.index), first_only=True)
    moved = []
    for name, delta in shifts.items():
        if name in fixed:
            fixed[name] += delta
            moved.append(name)
    arrays = {}
    for eq, problem in result.problems.items():
        fix = [t for t in form.equation_terms(eq) if t.name in fixed]
        offset = (design_matrix(fix, beta, r) @ np.array([result.fixed[t.name] for t in fix])
                  if fix else 0.0)
        y_obs = problem.y + offset + _ideal_fluid(eq, beta, r, mx, my)
        weights = (problem.base_weights if problem.base_weights is not None
                   else np.ones(problem.n)) * problem.weight_scale
        arrays[eq] = _EquationArrays(y_obs=y_obs, weights=weights)
    chosen = [n for p in result.problems.values() for n in p.names]
    coef_rows, diags, covs, problems, down, resid_cols = _fit_equations(
        form, chosen, fixed, arrays, beta, r, method=result.method, staged=result.staged,
        robust_norm=result.robust_norm, alpha=result.alpha, campaign=result.campaign,
        run_ids=runs.index)
    coefficients = pd.DataFrame(coef_rows).set_index("name").rename_axis(None)
    coefficients = coefficients[list(result.coefficients.columns)]
    diagnostics = pd.DataFrame.from_dict(diags, orient="index")
    for c in ("n", "p", "df_resid"):
        diagnostics[c] = diagnostics[c].astype(int)
    residuals = pd.DataFrame({"test": runs["test"].to_numpy(), "beta": beta, "r_prime": r,
                              **resid_cols}, index=runs.index)
    note = (f"MMG added-mass convention: the runs' forces converted exactly (Y' + m'_x "
            f"cos(beta) r', m'_x = {mx:g}"
            + (f"; X' - m'_y v' r', m'_y = {my:g}" if "X" in diagnostics.index else "")
            + ") and the form refitted"
            + (f"; fixed {', '.join(moved)} shifted with them" if moved else ""))
    return dataclasses.replace(
        result, coefficients=coefficients, diagnostics=diagnostics, covariance=covs,
        problems=problems, downweighted=down, residuals=residuals, notes=result.notes + (note,),
        conventions=dataclasses.replace(result.conventions, added_mass="mmg"))


def _coefficient_shifts(form: ModelForm, mx: float, my: float | None, eqs: set[str], *,
                        first_only: bool = False) -> dict[str, float]:
    """Coefficient changes of the ideal-fluid terms, to second order in beta for Y'.

    ``m'_x cos(beta) r' = m'_x r' - (m'_x / 2) v'^2 r' + ...`` (or ``beta^2`` for a beta form);
    ``-m'_y v' r'`` exactly. With ``first_only`` only the r' and v' r' terms.
    """
    shifts: dict[str, float] = {}
    if "Y" in eqs:
        found = _find(form, "Y", lambda b, r: r)
        if found is not None:
            shifts[found[0].name] = mx / found[1]
        if not first_only:
            square = (lambda b, r: np.sin(b) ** 2 * r) if form.basis == "v" else \
                (lambda b, r: b**2 * r)
            found2 = _find(form, "Y", square)
            if found2 is not None:
                shifts[found2[0].name] = -0.5 * mx / found2[1]
    if "X" in eqs:
        found = _find(form, "X", lambda b, r: -np.sin(b) * r)
        if found is not None:
            shifts[found[0].name] = -(my or 0.0) / found[1]
    return shifts


def _mmg_from_coefficients(result: FitResult, mx: float, my: float | None) -> FitResult:
    form = result.form
    eqs = set(result.diagnostics.index)
    if "Y" in eqs:
        found = _find(form, "Y", lambda b, r: r)
        if found is None or found[0].name not in result.coefficients.index:
            raise FitError(f"{result.campaign}: model {result.model} has no fitted term in r' "
                           "alone in Y', so m'_x has nowhere to go")
    if "X" in eqs:
        found = _find(form, "X", lambda b, r: -np.sin(b) * r)
        if found is None or found[0].name not in result.coefficients.index:
            raise FitError(f"{result.campaign}: model {result.model} has no fitted v' r' term "
                           "in X' (m'_y v' r' is exact only there); convert the runs' fit "
                           "instead (to_mmg_added_mass of a fit to runs refits any form)")
    shifts = {n: d for n, d in _coefficient_shifts(form, mx, my, eqs).items()
              if n in result.coefficients.index}
    coefficients = result.coefficients.copy()
    for name, delta in shifts.items():
        for col in ("value", "ci_low", "ci_high"):
            coefficients.loc[name, col] = coefficients.loc[name, col] + delta
    notes = result.notes + (
        f"MMG added-mass convention: m'_x = {mx:g}"
        + (f", m'_y = {my:g}" if "X" in eqs else "")
        + f" taken out of {', '.join(shifts)} (coefficients only: the terms of cos(beta) "
          "beyond beta^2 have no coefficient here, so this is approximate; convert a fit "
          "to runs for the exact conversion)",)
    return dataclasses.replace(
        result, coefficients=coefficients, notes=notes, problems={},
        conventions=dataclasses.replace(result.conventions, added_mass="mmg"))


def domain_grid(result: FitResult, n_points: int = 41) -> pd.DataFrame:
    """A grid over the fit's tested (beta, r') domain.

    At r' = 0: ``n_points`` drift angles over the OTT runs' range; at each tested r' value:
    ``n_points`` over the range of the RAT runs at that r'. Columns ``beta`` [rad], ``r_prime``.
    """
    if result.residuals is None:
        raise FitError(f"{result.campaign}: this result has no runs to define a tested domain")
    runs = result.residuals
    parts = []
    for rp, group in runs.groupby(np.round(runs["r_prime"].to_numpy(), 9)):
        lo, hi = float(group["beta"].min()), float(group["beta"].max())
        beta = np.linspace(lo, hi, n_points) if hi > lo else np.array([lo])
        parts.append(pd.DataFrame({"beta": beta, "r_prime": float(rp)}))
    return pd.concat(parts, ignore_index=True)


def convert_form(result: FitResult, target: str | ModelForm, *,
                 n_points: int = 41) -> FitResult:
    """Refit another model form to a fit's force curves over the tested domain.

    Parameters
    ----------
    result : FitResult
        The fit to convert (any form, method, staged or not).
    target : str or ModelForm
        The form to convert to.
    n_points : int
        Drift angles per tested r' in the grid (:func:`domain_grid`).

    Returns
    -------
    FitResult
        Coefficients of the target form with covariance propagated from the source
        (``cov_t = A cov_s A^T``, ``A`` the least-squares map from the source's to the target's
        coefficients on the grid), and diagnostics per equation of the approximation:
        ``rmse`` and ``max_abs_error`` (the target's curves less the source's over the grid),
        ``relative_error`` (the largest difference over the range of the source's curve),
        ``r2_centred`` of the refit, ``condition_number``; ``sigma`` and ``df_resid`` are the
        source's, for prediction bands. The target's r' terms are left out (``omitted``) when
        the domain has no r' != 0.

    Raises
    ------
    IdentifiabilityError
        When the grid cannot determine a target term.
    FitError
        When the result has no runs, or the target shares no equation with it.
    """
    form = get_model(target)
    grid = domain_grid(result, n_points)
    b, r = grid["beta"].to_numpy(), grid["r_prime"].to_numpy()
    src_form = result.form
    source_pred = result.predict(b, r)
    eqs = [eq for eq in form.equations if eq in result.diagnostics.index]
    if not eqs:
        raise FitError(f"{result.campaign}: {form.name} shares no equation with the fitted "
                       f"{result.model} ({', '.join(result.diagnostics.index)})")
    omitted: dict[str, str] = {t.name: f"the source fit ({result.model}) has no {t.equation} "
                               "equation" for t in form.terms if t.equation not in eqs}
    chosen = [t.name for t in form.terms if t.equation in eqs]
    if not np.any(r != 0):
        for t in form.terms:
            if t.r_order > 0 and t.name in chosen:
                omitted[t.name] = "the source fit's tested domain has no r' != 0"
        chosen = [n for n in chosen if n not in omitted]
    chosen, undetermined, _ = determinable_terms(form, b, r, chosen)
    omitted |= {n: f"the source fit's tested domain cannot determine it: {why}"
                for n, why in undetermined.items()}
    rows, diags, covs = [], {}, {}
    zeros: list[str] = []
    for eq in eqs:
        terms = [form.term(n) for n in chosen if form.term(n).equation == eq]
        Xt = design_matrix(terms, b, r)
        y = source_pred[RESPONSE[eq]].to_numpy()
        pinv = np.linalg.pinv(Xt)
        src_names = [t.name for t in src_form.equation_terms(eq)
                     if t.name in result.coefficients.index]
        Xs = design_matrix([src_form.term(n) for n in src_names], b, r)
        A = pinv @ Xs                      # target coefficients per unit source coefficient
        with np.errstate(divide="ignore", invalid="ignore"):
            size = np.abs(A) * np.linalg.norm(Xt, axis=0)[:, None] / np.linalg.norm(Xs,
                                                                                 axis=0)
        A = np.where(np.nan_to_num(size) < _STRUCTURAL_ZERO, 0.0, A)
        theta = A @ result.params.reindex(src_names).to_numpy(dtype=float)
        structural = [t.name for t, row in zip(terms, A, strict=True) if not row.any()]
        zeros += structural
        cov_s = result.covariance.get(eq)
        if cov_s is not None and cov_s.shape[0]:
            cols = [src_names.index(n) for n in cov_s.index]
            A_est = A[:, cols]
            cov = A_est @ cov_s.to_numpy() @ A_est.T
        else:
            cov = np.zeros((len(terms), len(terms)))
        names = [t.name for t in terms]
        covs[eq] = pd.DataFrame(cov, index=names, columns=names)
        d = result.diagnostics.loc[eq]
        df = float(d["df_resid"]) if "df_resid" in d else np.inf
        q = float(norm_ppf(1 - result.alpha / 2) if result.method.startswith("rlm")
                  else t_ppf(1 - result.alpha / 2, df))
        se = np.sqrt(np.clip(np.diag(cov), 0, None))
        for name, v, s in zip(names, theta, se, strict=True):
            rows.append({"name": name, "value": float(v), "stderr": float(s),
                         "ci_low": float(v - q * s), "ci_high": float(v + q * s),
                         "equation": eq, "fixed": False, "stage": 0, "vif": np.nan})
        resid = y - Xt @ theta
        span = float(np.ptp(y))
        ss_tot = float(np.sum((y - y.mean()) ** 2))
        diags[eq] = {"n": int(y.size), "p": len(terms), "df_resid": int(df) if np.isfinite(df)
                     else 0, "rmse": float(np.sqrt(np.mean(resid**2))),
                     "max_abs_error": float(np.max(np.abs(resid))),
                     "relative_error": float(np.max(np.abs(resid)) / span) if span > 0
                     else np.nan,
                     "sigma": float(d["sigma"]),
                     "r2_centred": 1 - float(resid @ resid) / ss_tot if ss_tot > 0 else np.nan,
                     "condition_number": float(np.linalg.cond(Xt / np.linalg.norm(Xt, axis=0)))}
    coefficients = pd.DataFrame(rows).set_index("name").rename_axis(None)
    diagnostics = pd.DataFrame.from_dict(diags, orient="index")
    worst = ", ".join(f"{eq} {100 * diagnostics.at[eq, 'relative_error']:.2g} %"
                      for eq in diagnostics.index)
    note = (f"refit of {result.model} ({result.method}) to {form.name} over the tested domain "
            f"({len(grid)} points); largest difference of the force curves over their range: "
            f"{worst}")
    if zeros:
        note += (f"; structural zeros (no part of the source's curves has their shape, so "
                 f"exactly 0): {', '.join(zeros)}")
    return FitResult(campaign=result.campaign, model=form.name, coefficients=coefficients,
                     diagnostics=diagnostics,
                     conventions=dataclasses.replace(result.conventions, basis=form.basis),
                     omitted=omitted, n_runs=result.n_runs,
                     method=f"{result.method} refit of {result.model}", alpha=result.alpha,
                     covariance=covs, staged=result.staged, robust_norm=result.robust_norm,
                     residuals=None, notes=result.notes + (note,), model_form=form)
