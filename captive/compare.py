"""Measured against formula: coefficients, force curves, load conditions and trim.

For one campaign (:func:`compare`):

- **coefficients**, only where a formula set's model form and conventions (system, basis,
  added-mass convention) are those of a fit: fitted value, its confidence interval, the formula
  value, their difference and ratio, and whether the formula lies inside the interval;
- **force curves** for every formula set (the paper's Figs 3.7-3.14): Y'(beta) and N'(beta) at
  each tested r', fitted and formula-predicted, and their RMS difference over the tested
  (beta, r') domain relative to the measured range. Coefficients of different model forms share
  the non-linearity differently; the curves can be compared whatever the form.

Across campaigns (tidy tables, one row a campaign and derivative, that plots and reports use):

- :func:`linear_derivative_table` and :func:`k_regression`: each linear derivative against
  k = 2 d_m / L over the load conditions of each ship and over all ships (Figs 2.2-2.5);
- :func:`nonlinear_derivative_table` and :func:`hull_form_regression`: non-linear derivatives
  against d(1 - C_B)/B, C_B B/L and d C_B/B with the Kijima (1990) regressions (Figs 3.1-3.6);
- :func:`trim_ratio_table`: trimmed-to-even-keel ratios against tau/d_m with the eq (4-22)
  lines (Figs 4.1-4.4, 4.20-4.23).

A line across campaigns is refused (no slope, a ``note``) when its regressor's spread is below
:data:`MIN_RELATIVE_SPREAD` of its largest value, and computed with a warning
(:class:`~captive.errors.RegressionWarning`) below :data:`WARN_RELATIVE_SPREAD`: two
conditions whose k differ by 2e-5 do not determine a slope of Y'_b in k, however exactly their
Y'_b are known (see ``docs/methods/across-campaigns.rst``).

Formula predictions are built with the model forms of :mod:`captive.models`
(:func:`captive.formulas.model_forces`), never by writing a polynomial again.

References
----------
.. [1] S. Inoue, M. Hirano, K. Kijima, "Hydrodynamic derivatives on ship manoeuvring",
   Int. Shipbuilding Progress 28(321), 1981.
.. [2] K. Kijima, T. Katsuno, Y. Nakiri, Y. Furukawa, "On the manoeuvring performance of a ship
   with the parameter of loading condition", J. Soc. Naval Arch. Japan 168, 1990.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ._memo import tested_levels
from ._plain import records
from ._repr import Brief
from ._table import Table
from .across import (
    MIN_RELATIVE_SPREAD,
    PAPER_K_SLOPES,
    PARAMETERS,
    ROW_PARTICULARS,
    WARN_RELATIVE_SPREAD,
    WITHIN_SHIPS,
    coefficient_rows,
    eq_4_22_lines,
    hull_form_regression,
    hull_form_regressions,
    k_formula_curves,
    k_lines,
    k_regression,
    paper_convention,
    trim_ratios,
)
from .across import linear_derivatives as across_linear
from .across import nonlinear_derivatives as across_nonlinear
from .campaign import R_PRIME_TOLERANCE, Campaign, load_campaign
from .errors import CampaignError, CaptiveError
from .fit import FitResult, fit
from .formulas import (
    LINEAR_NAMES,
    REGISTRY,
    Estimate,
    estimate,
    estimate_all,
    hull_sets,
    model_forces,
)
from .formulas._forces import _model_forces
from .models import ModelForm, TermColumns, get_model

__all__ = ["Comparison", "KIJIMA_REGRESSIONS", "coefficient_table", "compare",
           "eq_4_22_lines", "fit_forms", "force_curve_rms", "force_curves", "hull_form_regression",
           "k_lines", "k_regression", "linear_derivative_table", "load_campaigns",
           "nonlinear_derivative_table", "records", "curve_domain", "trim_ratio_table",
           "trim_ratios"]
__all__ += ["expanded_comparison", "k_formula_curves", "MIN_RELATIVE_SPREAD", "PAPER_K_SLOPES",
            "PARAMETERS", "WARN_RELATIVE_SPREAD", "WITHIN_SHIPS"]

N_BETA = 41                 # points of a force curve between the extreme tested drift angles

#: Kijima et al. (1990) even-keel regressions of the non-linear derivatives of model form
#: ``kijima1990``: ``name: (parameter column, polynomial coefficients, highest power first)``
#: (:data:`captive.formulas.kijima1990.NONLINEAR_REGRESSIONS`, with the parameters' column
#: names).
KIJIMA_REGRESSIONS: dict[str, tuple[str, tuple[float, ...]]] = hull_form_regressions().get(
    "kijima1990", {})


# --- fits of the model forms the formula sets use ----------------------------------------------

def fit_forms(campaign: Campaign, models: Iterable[str] | None = None, *,
              alpha: float = 0.05, fixed: Mapping[str, float] | None = None
              ) -> tuple[dict[str, FitResult], dict[str, str]]:
    """Fit each model form (by default every form a registered formula set uses).

    Each form is fitted to the terms the runs determine (the others are listed in its
    ``omitted``); ``fixed`` holds coefficients at given values in every form that has them. A
    model may be the path of a ``.toml`` spec.

    Returns
    -------
    fits : dict
        ``{model: FitResult}`` of the forms that could be fitted.
    failures : dict
        ``{model: reason}`` for those that could not (e.g. a term the runs cannot determine).
    """
    names = list(dict.fromkeys(models if models is not None
                               else ["inoue1981"] + [fs.model for fs in hull_sets().values()]))
    fits: dict[str, FitResult] = {}
    failures: dict[str, str] = {}
    for name in names:
        try:
            form = get_model(name)
            mine = {k: v for k, v in (fixed or {}).items() if k in form.names}
            fits[name] = fit(campaign, form, alpha=alpha, fixed=mine, check_inertia=False)
        except CaptiveError as exc:
            failures[name] = str(exc)
    return fits, failures


def _estimates(campaign: Campaign, estimates: Mapping[str, Estimate] | None
               ) -> Mapping[str, Estimate]:
    return estimates if estimates is not None else estimate_all(campaign)


# --- coefficients -------------------------------------------------------------------------------

def coefficient_table(campaign: Campaign, fits: Mapping[str, FitResult],
                      estimates: Mapping[str, Estimate] | None = None) -> pd.DataFrame:
    """Fitted against formula coefficients, where model form and conventions match.

    Parameters
    ----------
    campaign : Campaign
    fits : mapping
        ``{model: FitResult}`` (see :func:`fit_forms`).
    estimates : mapping, optional
        Formula estimates for the campaign (default: every registered set).

    Returns
    -------
    pandas.DataFrame
        One row a (set, coefficient): ``campaign, set, model, name, equation, fitted, stderr,
        ci_low, ci_high, formula, difference`` (formula - fitted), ``ratio`` (formula /
        fitted), ``inside_ci`` (None for a fixed coefficient), ``fixed`` and the shared
        ``system, basis, added_mass``. Coefficients the
        fit left out (e.g. r' terms of an OTT-only campaign) or the set does not give are not
        listed.
    """
    return _coefficient_table(campaign, fits, estimates).frame()


_COEFFICIENT_TABLE_COLUMNS = (
    "campaign", "set", "model", "name", "equation", "fitted", "stderr", "ci_low", "ci_high",
    "formula", "difference", "ratio", "inside_ci", "fixed", "system", "basis", "added_mass")


def _coefficient_table(campaign: Campaign, fits: Mapping[str, FitResult],
                       estimates: Mapping[str, Estimate] | None = None) -> Table:
    """:func:`coefficient_table` as a plain table (the DataFrame made when asked for)."""
    from .fit import _coefficient_data

    rows = []
    for set_name, est in _estimates(campaign, estimates).items():
        fs = REGISTRY[set_name]
        result = fits.get(fs.model)
        if result is None:
            continue
        conv = result.conventions
        if (conv.system, conv.basis, conv.added_mass) != (fs.system, fs.basis, fs.added_mass):
            continue
        data = _coefficient_data(result)
        position = {str(n): i for i, n in enumerate(data["name"])}
        for name, value in est.values.items():
            i = position.get(name)
            if i is None:
                continue
            fitted = float(data["value"][i])
            is_fixed = bool(data["fixed"][i]) if "fixed" in data else False
            ci_low, ci_high = data["ci_low"][i], data["ci_high"][i]
            rows.append({
                "campaign": campaign.name, "set": set_name, "model": fs.model, "name": name,
                "equation": str(data["equation"][i]), "fitted": fitted,
                "stderr": float(data["stderr"][i]), "ci_low": float(ci_low),
                "ci_high": float(ci_high), "formula": float(value),
                "difference": float(value) - fitted,
                "ratio": float(value) / fitted if fitted != 0 else math.nan,
                "inside_ci": (None if is_fixed else bool(ci_low <= value <= ci_high)),
                "fixed": is_fixed,
                "system": fs.system, "basis": fs.basis, "added_mass": fs.added_mass})
    return Table.from_rows(rows, _COEFFICIENT_TABLE_COLUMNS)


# --- force curves -------------------------------------------------------------------------------

def curve_domain(campaign: Campaign, n_beta: int = N_BETA) -> pd.DataFrame:
    """The tested (beta, r') domain as curves: each tested r', beta over its tested extremes.

    Returns
    -------
    pandas.DataFrame
        ``r_prime, beta`` [rad], ``beta_deg`` [deg]; ``n_beta`` points per tested r' (one point
        when only one drift angle was run at that r').
    """
    r, b = _domain_arrays(campaign, n_beta)
    return pd.DataFrame({"r_prime": r, "beta": b, "beta_deg": np.rad2deg(b)})


def _domain_arrays(campaign: Campaign, n_beta: int, *, pure_drift_only: bool = False
                   ) -> tuple[np.ndarray, np.ndarray]:
    """``(r', beta)`` of :func:`curve_domain` as arrays (only r' = 0 when asked)."""
    r = tested_levels(campaign, "r_prime", R_PRIME_TOLERANCE)
    b = np.asarray(campaign.column("beta"), dtype=float)
    levels, at_level = np.unique(r, return_inverse=True)
    low = np.full(levels.size, np.inf)
    high = np.full(levels.size, -np.inf)
    np.minimum.at(low, at_level.reshape(-1), b)         # each level's tested extremes
    np.maximum.at(high, at_level.reshape(-1), b)
    keep = np.flatnonzero(levels == 0) if pure_drift_only else np.arange(levels.size)
    spread = keep[high[keep] > low[keep]]
    grids = {}
    if spread.size and n_beta > 1 and np.all((high[spread] - low[spread]) / (n_beta - 1) > 0):
        # one linspace for every level with a spread: each row as the level's own call (no
        # zero step, which linspace would treat apart)
        grids = dict(zip(spread.tolist(), np.linspace(low[spread], high[spread], n_beta,
                                                       axis=1), strict=True))
    rs, bs = [], []
    for k in keep.tolist():
        grid = grids.get(k)
        if grid is None:
            grid = np.linspace(low[k], high[k], n_beta if high[k] > low[k] else 1)
        rs.append(np.full(grid.size, float(levels[k])))
        bs.append(grid)
    if not rs:
        return np.empty(0), np.empty(0)
    return np.concatenate(rs), np.concatenate(bs)


def force_curves(campaign: Campaign, reference: FitResult,
                 estimates: Mapping[str, Estimate] | None = None, *,
                 n_beta: int = N_BETA) -> pd.DataFrame:
    """Fitted and formula-predicted Y', N' over the tested domain (Figs 3.7-3.14).

    Parameters
    ----------
    campaign : Campaign
    reference : FitResult
        The fit that stands for the measurements (its model form need not be a set's).
    estimates : mapping, optional
        Formula estimates (default: every registered set).

    Returns
    -------
    pandas.DataFrame
        Tidy: ``campaign, set, model, r_prime, beta, beta_deg, equation, fitted, formula``
        (L*d system). A set's coefficients are evaluated with its own model form; terms the set
        does not give count as zero (the ``inoue1981`` set is linear only: the paper's
        non-linear charts are lost).
    """
    domain = curve_domain(campaign, n_beta)
    if not reference.fits_yaw_rate:
        domain = domain[domain["r_prime"] == 0]       # the fit cannot predict at r' != 0
    b, r = domain["beta"].to_numpy(), domain["r_prime"].to_numpy()
    fitted = reference.predict(b, r)
    parts = []
    for set_name, est in _estimates(campaign, estimates).items():
        model = REGISTRY[set_name].model
        pred = model_forces(model, est.values, b, r)
        for eq in ("Y", "N"):
            col = f"{eq}_prime"
            if col not in fitted.columns:
                continue
            parts.append(pd.DataFrame({
                "campaign": campaign.name, "set": set_name, "model": model,
                "r_prime": r, "beta": b, "beta_deg": domain["beta_deg"].to_numpy(),
                "equation": eq, "fitted": fitted[col].to_numpy(),
                "formula": pred[col]}))
    columns = ["campaign", "set", "model", "r_prime", "beta", "beta_deg", "equation", "fitted",
               "formula"]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=columns)


def force_curve_rms(campaign: Campaign, reference: FitResult,
                    estimates: Mapping[str, Estimate] | None = None, *,
                    n_beta: int = N_BETA) -> pd.DataFrame:
    """RMS difference of formula-predicted and fitted Y', N' over the tested domain.

    Returns
    -------
    pandas.DataFrame
        One row a (set, equation): ``campaign, set, model, equation, reference`` (the fitted
        model form), ``rms`` (over the curves of :func:`curve_domain`), ``rms_runs`` (formula
        against the measured runs themselves), ``measured_range`` (max - min of the measured
        Y' or N'), ``relative = rms / measured_range``, ``relative_runs``, ``n_curve_points``,
        ``n_runs`` and ``terms_given`` (how many of the model form's terms in that equation the
        set gives).
    """
    return _force_curve_rms(campaign, reference, estimates, n_beta=n_beta).frame()


_RMS_COLUMNS = ("campaign", "set", "model", "equation", "reference", "rms", "rms_runs",
                "measured_range", "relative", "relative_runs", "n_curve_points", "n_runs",
                "terms_given")


def _force_curve_rms(campaign: Campaign, reference: FitResult,
                     estimates: Mapping[str, Estimate] | None = None, *,
                     n_beta: int = N_BETA) -> Table:
    """:func:`force_curve_rms` as a plain table (the DataFrame made when asked for)."""
    from .fit import _predicted

    estimates = _estimates(campaign, estimates)
    drift_only = not reference.fits_yaw_rate
    curve_r, curve_b = _domain_arrays(campaign, n_beta, pure_drift_only=drift_only)
    b, r = campaign.column("beta"), campaign.column("r_prime")
    keep = r == 0 if drift_only else None
    if keep is not None:
        b, r = b[keep], r[keep]
    # every set evaluated at the runs and on the curves together (each term's column made
    # once for all sets, each value as at the runs or the curves alone)
    n_runs = b.size
    both = TermColumns(np.concatenate([b, curve_b]), np.concatenate([r, curve_r]))
    fitted = {col: values[n_runs:] for col, values in
              _predicted(reference, both.beta, both.r_prime, both).items()}
    measured = {}
    for eq in ("Y", "N"):
        values = campaign.column(f"{eq}_prime")
        measured[eq] = values[keep] if keep is not None else values
    sets = []
    for set_name, est in estimates.items():
        model = REGISTRY[set_name].model
        form = get_model(model)
        sets.append((set_name, est, model, form, _model_forces(form, est.values, both)))
    # the RMS of every set at once, a row a set (each row's mean as the set's alone)
    rms: dict[str, list[float]] = {}
    rms_runs: dict[str, list[float]] = {}
    for eq in ("Y", "N"):
        col = f"{eq}_prime"
        if col not in fitted or curve_b.size == 0 or not sets:
            continue
        forces = np.stack([found[col] for *_, found in sets])
        rms[eq] = np.sqrt(np.mean((forces[:, n_runs:] - fitted[col]) ** 2, axis=1)).tolist()
        rms_runs[eq] = np.sqrt(np.mean((forces[:, :n_runs] - measured[eq]) ** 2,
                                       axis=1)).tolist()
    spans = {eq: float(measured[eq].max() - measured[eq].min()) for eq in rms}
    rows = []
    for k, (set_name, est, model, form, _) in enumerate(sets):
        for eq in rms:
            span = spans[eq]
            terms = form.equation_terms(eq)
            rows.append({
                "campaign": campaign.name, "set": set_name, "model": model, "equation": eq,
                "reference": reference.model, "rms": rms[eq][k], "rms_runs": rms_runs[eq][k],
                "measured_range": span,
                "relative": rms[eq][k] / span if span > 0 else math.nan,
                "relative_runs": rms_runs[eq][k] / span if span > 0 else math.nan,
                "n_curve_points": int(curve_b.size), "n_runs": len(measured[eq]),
                "terms_given": f"{sum(t.name in est.values for t in terms)}/{len(terms)}"})
    return Table.from_rows(rows, _RMS_COLUMNS)


# --- one campaign, all of it --------------------------------------------------------------------

@dataclass(frozen=True, repr=False)
class Comparison(Brief):
    """A campaign's measured derivatives and force curves against every formula set.

    Attributes
    ----------
    campaign : str
    reference : str
        Model form of the fit whose curves stand for the measurements.
    coefficients : pandas.DataFrame
        :func:`coefficient_table`.
    curves : pandas.DataFrame
        :func:`force_curves`.
    rms : pandas.DataFrame
        :func:`force_curve_rms`.
    stability : pandas.DataFrame
        :func:`captive.stability.course_stability`.
    estimates : dict of Estimate
    fits : dict of FitResult
    notes : tuple of str
        Formula notes (extrapolation, missing mass) and forms that could not be fitted.
    """
    _brief = ("campaign", "reference", "coefficients", "rms", "stability", "notes")

    campaign: str
    reference: str
    coefficients: pd.DataFrame
    curves: pd.DataFrame = field(repr=False)
    rms: pd.DataFrame
    stability: pd.DataFrame
    estimates: dict[str, Estimate] = field(repr=False)
    fits: dict[str, FitResult] = field(repr=False)
    notes: tuple[str, ...] = ()

    def to_dict(self, curves: bool = False) -> dict[str, Any]:
        """Plain values (``json.dumps`` works on it); the curves only when asked for."""
        out = {"campaign": self.campaign, "reference": self.reference,
               "coefficients": records(self.coefficients), "rms": records(self.rms),
               "stability": records(self.stability),
               "formulas": {n: e.values for n, e in self.estimates.items()},
               "notes": list(self.notes)}
        if curves:
            out["curves"] = records(self.curves)
        return out

    def summary(self) -> str:
        """Plain-text tables: coefficients, force-curve RMS, course stability, notes."""
        lines = [f"campaign {self.campaign}: measured against formula (reference fit: "
                 f"{self.reference}; L*d system, measured (fluid-force) derivatives)", "",
                 "coefficients (same model form and conventions only)",
                 f"{'set':<14}{'term':<7}{'fitted':>10}{'CI low':>10}{'CI high':>10}"
                 f"{'formula':>10}{'diff':>10}{'ratio':>8}  in CI"]
        for _, row in self.coefficients.iterrows():
            if bool(row.get("fixed", False)):
                ci, inside = f"{'fixed':>20}", "fixed"
            else:
                ci = f"{row['ci_low']:>10.5f}{row['ci_high']:>10.5f}"
                inside = "yes" if row["inside_ci"] else "no"
            lines.append(f"{row['set']:<14}{row['name']:<7}{row['fitted']:>10.5f}{ci}"
                         f"{row['formula']:>10.5f}{row['difference']:>10.5f}"
                         f"{row['ratio']:>8.3f}  {inside}")
        lines += ["", "force curves over the tested (beta, r') domain: RMS(formula - fitted) "
                  "and against the runs, relative to the measured range",
                  f"{'set':<14}{'eq':<4}{'rms':>10}{'relative':>10}{'rms runs':>10}"
                  f"{'relative':>10}  terms"]
        for _, row in self.rms.iterrows():
            lines.append(f"{row['set']:<14}{row['equation']:<4}{row['rms']:>10.5f}"
                         f"{row['relative']:>10.3f}{row['rms_runs']:>10.5f}"
                         f"{row['relative_runs']:>10.3f}  {row['terms_given']}")
        lines += ["", "course stability C = Y'b (N'r + m' x'G) + N'b (Y'r - m') "
                  "(paper's signs; C > 0 stable)",
                  f"{'source':<24}{'C':>10}{'l_b':>8}{'l_r':>8}  verdict"]
        for _, row in self.stability.iterrows():
            lines.append(f"{row['source']:<24}{row['C']:>10.5f}{row['l_b']:>8.4f}"
                         f"{row['l_r']:>8.4f}  {row['verdict']}")
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)


def compare(campaign: Campaign, *, reference: str = "inoue1981", alpha: float = 0.05,
            fits: Mapping[str, FitResult] | None = None,
            n_beta: int = N_BETA, fixed: Mapping[str, float] | None = None) -> Comparison:
    """Compare a campaign's fitted derivatives and force curves with every formula set.

    Parameters
    ----------
    campaign : Campaign
    reference : str
        Model form whose fit stands for the measured curves (default ``inoue1981``, the
        paper's), or the path of a ``.toml`` spec; if it cannot be fitted the first form that
        can is used (with a note). Every form is fitted to the terms the runs determine.
    alpha : float
        1 - confidence level of the intervals.
    fits : mapping, optional
        Fits already made, ``{model: FitResult}``; the forms missing are fitted here.
    fixed : mapping of str to float, optional
        Coefficients held at given values in every form that has them.

    Raises
    ------
    CaptiveError
        When no model form at all can be fitted to the campaign.
    """
    from .inertia import check_declaration
    from .stability import course_stability

    given = dict(fits or {})
    wanted = [reference] + [fs.model for fs in hull_sets().values()]
    more, failures = fit_forms(campaign, [m for m in dict.fromkeys(wanted) if m not in given],
                               alpha=alpha, fixed=fixed)
    all_fits = {**given, **more}
    if not all_fits:
        raise CaptiveError(f"{campaign.name}: no model form could be fitted: "
                           + "; ".join(f"{m}: {why}" for m, why in failures.items()))
    ref = all_fits.get(reference) or next(iter(all_fits.values()))
    if reference in all_fits and reference != ref.model:       # a spec file: its form's name
        all_fits = {(ref.model if k == reference else k): v for k, v in all_fits.items()}
    estimates = estimate_all(campaign)
    notes = [f"formula set {e.formula_set}: {n}" for e in estimates.values() for n in e.notes]
    notes += [f"model {m} not fitted: {why}" for m, why in failures.items()]
    if reference not in more and reference not in given:
        notes.append(f"reference fit {reference} failed; curves compared with {ref.model}")
    for m, result in all_fits.items():
        left = [n for n in result.runs_to_add]
        if left:
            notes.append(f"model {m} fitted without {', '.join(left)} (the runs cannot "
                         "determine them)")
    if fixed:
        notes.append("fixed in every form that has them: "
                     + ", ".join(f"{k} = {v:g}" for k, v in fixed.items()))
    inertia = check_declaration(campaign, ref)
    if inertia:
        notes.append(inertia)
    if "linear" in all_fits and any(fs.model == "linear" for fs in REGISTRY.values()):
        notes.append("model form linear is fitted to every run, so its derivatives absorb the "
                     "non-linear forces of the larger drift angles and yaw rates: compare the "
                     "linear-form sets (clarke1983) by their force curves too")
    return Comparison(
        campaign=campaign.name, reference=ref.model,
        coefficients=coefficient_table(campaign, all_fits, estimates),
        curves=force_curves(campaign, ref, estimates, n_beta=n_beta),
        rms=force_curve_rms(campaign, ref, estimates, n_beta=n_beta),
        stability=course_stability(campaign, all_fits, estimates),
        estimates=dict(estimates), fits=all_fits, notes=tuple(notes))


# --- many campaigns -----------------------------------------------------------------------------

def load_campaigns(paths: str | Path | Sequence[str | Path]) -> list[Campaign]:
    """Campaigns from a list of campaign directories and/or folders holding them.

    A path with a ``campaign.toml`` is one campaign; any other directory is searched (at any
    depth) for directories holding ``campaign.toml``, in sorted order.

    Raises
    ------
    CampaignError
        For a path that does not exist, a folder without campaigns, or an invalid campaign.
    """
    if isinstance(paths, str | Path):
        paths = [paths]
    out: list[Campaign] = []
    for p in map(Path, paths):
        if (p / "campaign.toml").is_file() or p.name == "campaign.toml":
            out.append(load_campaign(p))
            continue
        if not p.is_dir():
            raise CampaignError(f"{p}: no such campaign directory or folder")
        found = sorted(t.parent for t in p.rglob("campaign.toml"))
        if not found:
            raise CampaignError(f"{p}: no campaign (no campaign.toml) in this folder")
        out.extend(load_campaign(f) for f in found)
    return out


def _fits_for(campaigns: Sequence[Campaign], model: str, alpha: float,
              fits: Mapping[str, FitResult] | None) -> list[tuple[Campaign, FitResult | None]]:
    pairs = []
    for c in campaigns:
        result = (fits or {}).get(c.name)
        if result is None or result.model != model:
            try:
                result = fit(c, model, alpha=alpha, check_inertia=False)
            except CaptiveError:
                result = None
        pairs.append((c, result))
    return pairs


def _rows(campaigns: Sequence[Campaign], model: str, alpha: float,
          fits: Mapping[str, FitResult] | None,
          estimates: Any = None) -> tuple[pd.DataFrame, ModelForm | None]:
    """Coefficient rows (:func:`captive.across.coefficient_rows`) of ``model`` fitted to each
    campaign (or given in ``fits``); campaigns it cannot be fitted to are left out."""
    parts = []
    form = None
    for c, result in _fits_for(campaigns, model, alpha, fits):
        if result is None:
            continue
        form = result.form
        parts.append(coefficient_rows(c, result, estimates(c) if estimates else None))
    if not parts:
        return pd.DataFrame(columns=[*ROW_PARTICULARS, "model", "name", "value", "stderr",
                                     "ci_low", "ci_high"]), form
    return pd.concat(parts, ignore_index=True), form


def linear_derivative_table(campaigns: Sequence[Campaign], *, model: str = "inoue1981",
                            alpha: float = 0.05,
                            fits: Mapping[str, FitResult] | None = None) -> pd.DataFrame:
    """The linear derivatives of every campaign, in the paper's convention, against k.

    Fits ``model`` where no fit is given and hands the coefficient rows to
    :func:`captive.across.linear_derivatives` (the batch refit's table too).

    Parameters
    ----------
    campaigns : sequence of Campaign
    model : str
        Model form fitted to get them (``inoue1981`` or ``linear``: Y'_b, Y'_r, N'_b, N'_r with
        the paper's positive N'_r).
    fits : mapping, optional
        ``{campaign name: FitResult}`` of that form, to reuse.

    Returns
    -------
    pandas.DataFrame
        Tidy, one row a (campaign, derivative): ``campaign, ship, condition, k, trim_ratio,
        name, value, stderr, ci_low, ci_high, formula`` (eq (3-1) with the (4-22) factors),
        ``model, L, B, d_m, C_B, trim``. Campaigns the model cannot be fitted to, or
        derivatives it left out, are not listed.
    """
    form = get_model(model)
    if not paper_convention(form):
        missing = [n for n in LINEAR_NAMES if n not in form.names]
        raise CaptiveError(f"model {model!r} has no {', '.join(missing) or 'paper-sign'} "
                           "linear derivatives: use a form with the paper's linear "
                           "derivatives (inoue1981 or linear)")
    rows, _ = _rows(campaigns, model, alpha, fits)
    return across_linear(rows)


def nonlinear_derivative_table(campaigns: Sequence[Campaign], *, model: str | None = None,
                               alpha: float = 0.05, even_keel_only: bool = True,
                               fits: Mapping[str, FitResult] | None = None) -> pd.DataFrame:
    """Non-linear derivatives of every campaign against the hull-form parameters (Figs 3.1-3.6).

    Fits ``model`` where no fit is given and hands the coefficient rows to
    :func:`captive.across.nonlinear_derivatives` (the batch refit's table too).

    Parameters
    ----------
    model : str, optional
        The model form fitted (default: the first form with published regressions,
        ``kijima1990``, whose derivatives Kijima's regressions are of; ``inoue1981`` gives the
        paper's eq (3-2) derivatives, which have no published regression, the charts being
        lost).
    even_keel_only : bool
        Leave out trimmed campaigns (the regressions are for even keel).

    Returns
    -------
    pandas.DataFrame
        Tidy, one row a (campaign, derivative): ``campaign, ship, condition, model, k,
        trim_ratio, name, value, stderr, ci_low, ci_high``, the three parameters
        ``d(1-C_B)/B, C_B B/L, d C_B/B``, and ``parameter`` (the one Kijima's regression uses),
        ``parameter_value`` and ``kijima1990`` (the regression's value; NaN for other forms).
    """
    if model is None:
        model = next(iter(hull_form_regressions()), "inoue1981")
    rows, form = _rows(campaigns, model, alpha, fits)
    forms = {form.name: form} if form is not None else None
    return across_nonlinear(rows, even_keel_only=even_keel_only, forms=forms)


def trim_ratio_table(campaigns: Sequence[Campaign], *, model: str = "inoue1981",
                     alpha: float = 0.05,
                     fits: Mapping[str, FitResult] | None = None) -> pd.DataFrame:
    """Trimmed-to-even-keel ratios of the linear derivatives (Figs 4.1-4.4, 4.20-4.23).

    Fits ``model`` where no fit is given and hands the coefficient rows, with the slender-body
    theory's values (``formula_slender_body``), to :func:`captive.across.trim_ratios`.
    """
    rows, _ = _rows(campaigns, model, alpha, fits)
    if rows.empty:
        return trim_ratios(rows.assign(formula_slender_body=pd.Series(dtype=float)))
    theory = {c.name: estimate("slender_body", c).values for c in campaigns
              if c.name in set(rows["campaign"])}
    rows = rows[rows["name"].isin(LINEAR_NAMES)].copy()
    rows["formula_slender_body"] = [theory[c].get(n, math.nan)
                                    for c, n in zip(rows["campaign"], rows["name"], strict=True)]
    return trim_ratios(rows)



# --- expanded uncertainties (ITTC budget, captive.uncertainty) -----------------------------------

def expanded_comparison(table: pd.DataFrame, budget: Any) -> pd.DataFrame:
    """A coefficient comparison with the expanded uncertainty U of each fitted coefficient.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`coefficient_table` of the fit the budget was made for (rows of another model
        form keep NaN).
    budget : captive.uncertainty.UncertaintyBudget

    Returns
    -------
    pandas.DataFrame
        The table with ``u_c, U, k, U_low, U_high`` (``fitted -+ U``) and ``inside_U``
        (the formula within the expanded uncertainty; None where there is no U).
    """
    out = table.copy()
    coefs = budget.coefficients
    same = (out["model"] == budget.model).to_numpy() if len(out) else np.zeros(0, dtype=bool)
    known = out["name"].isin(coefs.index).to_numpy() & same
    pick = out["name"].where(known)
    for col in ("u_c", "U", "k"):
        out[col] = [float(coefs.at[n, col]) if isinstance(n, str) else math.nan for n in pick]
    out["U_low"] = out["fitted"] - out["U"]
    out["U_high"] = out["fitted"] + out["U"]
    out["inside_U"] = [bool(lo <= f <= hi) if math.isfinite(u) else None for lo, f, hi, u in
                       zip(out["U_low"], out["formula"], out["U_high"], out["U"], strict=True)]
    return out


def _expanded_comparison(table: Table, budget: Any) -> Table:
    """:func:`expanded_comparison` of a plain coefficient table, as a plain table."""
    from ._lazy import data_of

    def build() -> pd.DataFrame:
        return expanded_comparison(table.frame(), budget)

    rows = data_of(budget, "coefficients")
    if rows is None or table.columns is None:
        return Table.from_frame(build())
    by_name = {r["name"]: r for r in rows}
    columns = dict(table.columns)
    kinds = dict(table.kinds)
    names, models = columns["name"], columns["model"]
    pick = [n if (m == budget.model and n in by_name) else None
            for n, m in zip(names, models, strict=True)]
    for col in ("u_c", "U", "k"):
        columns[col] = [float(by_name[n][col]) if isinstance(n, str) else math.nan
                        for n in pick]
        kinds[col] = "f"
    fitted = np.asarray(columns["fitted"], dtype=float)
    U = np.asarray(columns["U"], dtype=float)
    columns["U_low"], columns["U_high"] = fitted - U, fitted + U
    kinds["U_low"] = kinds["U_high"] = "f"
    columns["inside_U"] = [bool(lo <= f <= hi) if math.isfinite(u) else None
                           for lo, f, hi, u in zip(columns["U_low"].tolist(),
                                                   columns["formula"], columns["U_high"].tolist(),
                                                   columns["U"], strict=True)]
    kinds.pop("inside_U", None)
    return Table(columns, kinds, build=build)
