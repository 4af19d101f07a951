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

from ._distributions import t_ppf
from ._plain import records
from ._table import Table
from ._warn import warn
from .campaign import R_PRIME_TOLERANCE, Campaign, load_campaign, nominal_levels
from .errors import CampaignError, CaptiveError, RegressionWarning
from .fit import FitResult, fit
from .formulas import (
    LINEAR_NAMES,
    REGISTRY,
    Estimate,
    estimate,
    estimate_all,
    hull_sets,
    inoue1981,
    kijima1990,
    model_forces,
)
from .models import get_model

__all__ = ["Comparison", "KIJIMA_REGRESSIONS", "coefficient_table", "compare",
           "eq_4_22_lines", "fit_forms", "force_curve_rms", "force_curves", "hull_form_regression",
           "k_lines", "k_regression", "linear_derivative_table", "load_campaigns",
           "nonlinear_derivative_table", "records", "curve_domain", "trim_ratio_table",
           "trim_ratios"]
__all__ += ["expanded_comparison"]

N_BETA = 41                 # points of a force curve between the extreme tested drift angles
#: A regressor whose spread (max - min) is below this fraction of its largest magnitude
#: determines no slope: k = 2 d_m / L of a model is known to about 0.5 % (a draft read to 1 mm
#: on 0.1-0.2 m), so two drafts within 1 % of each other are the same draft.
MIN_RELATIVE_SPREAD = 0.01
#: Below this fraction a slope is given with a warning: 0.5 % errors in two values 5 % apart
#: move the slope by about 14 %.
WARN_RELATIVE_SPREAD = 0.05
_DRAFT_MATCH = 0.05         # an even-keel partner's mean draft within 5 % of the trimmed one's

#: Hull-form parameters of Kijima's regressions (docs/formulas.rst), by column name.
PARAMETERS = {"d(1-C_B)/B": "e", "C_B B/L": "x", "d C_B/B": "c"}

#: Kijima et al. (1990) even-keel regressions of the non-linear derivatives of model form
#: ``kijima1990``: ``name: (parameter column, polynomial coefficients, highest power first)``.
KIJIMA_REGRESSIONS: dict[str, tuple[str, tuple[float, ...]]] = {
    "Ybb": ("d(1-C_B)/B", (2.5, 0.5)),
    "Yrr": ("d C_B/B", (0.343, -0.07)),
    "Ybbr": ("d C_B/B", (1.5, -0.65)),
    "Ybrr": ("d(1-C_B)/B", (5.95, 0.0)),
    "Nbb": ("d(1-C_B)/B", (-0.96, 0.066)),
    "Nrr": ("C_B B/L", (0.5, -0.09)),
    "Nbbr": ("C_B B/L", (-57.5, 18.4, -1.6)),
    "Nbrr": ("d C_B/B", (-0.5, 0.05)),
}

#: The paper's findings on the linear derivatives against k (section 2.2): the slope of Y'_b
#: over the load conditions of one ship is about pi/2 (Fig. 2.2); the others lie on one line
#: for all ships (Figs 2.3-2.5), that of eq (3-1) (for N'_r the tangent of 0.54 k - k^2).
PAPER_K_SLOPES = {"Yb": math.pi / 2, "Yr": math.pi / 4, "Nb": 1.0}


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
    r = nominal_levels(campaign.column("r_prime"), R_PRIME_TOLERANCE)
    b = campaign.column("beta")
    rs, bs = [], []
    for level in np.unique(r):
        if pure_drift_only and level != 0:
            continue
        at = b[r == level]
        grid = np.linspace(at.min(), at.max(), n_beta if at.max() > at.min() else 1)
        rs.append(np.full(grid.size, float(level)))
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
    fitted = _predicted(reference, np.asarray(curve_b, dtype=float),
                        np.asarray(curve_r, dtype=float))
    b, r = campaign.column("beta"), campaign.column("r_prime")
    keep = r == 0 if drift_only else None
    if keep is not None:
        b, r = b[keep], r[keep]
    rows = []
    for set_name, est in estimates.items():
        model = REGISTRY[set_name].model
        at_runs = model_forces(model, est.values, b, r)
        on_curves = model_forces(model, est.values, curve_b, curve_r)
        form = get_model(model)
        for eq in ("Y", "N"):
            col = f"{eq}_prime"
            if col not in fitted or curve_b.size == 0:
                continue
            measured = campaign.column(col)
            if keep is not None:
                measured = measured[keep]
            span = float(measured.max() - measured.min())
            rms = float(np.sqrt(np.mean((on_curves[col] - fitted[col]) ** 2)))
            rms_runs = float(np.sqrt(np.mean((at_runs[f"{eq}_prime"] - measured) ** 2)))
            terms = form.equation_terms(eq)
            rows.append({
                "campaign": campaign.name, "set": set_name, "model": model, "equation": eq,
                "reference": reference.model, "rms": rms, "rms_runs": rms_runs,
                "measured_range": span,
                "relative": rms / span if span > 0 else math.nan,
                "relative_runs": rms_runs / span if span > 0 else math.nan,
                "n_curve_points": int(curve_b.size), "n_runs": len(measured),
                "terms_given": f"{sum(t.name in est.values for t in terms)}/{len(terms)}"})
    return Table.from_rows(rows, _RMS_COLUMNS)


# --- one campaign, all of it --------------------------------------------------------------------

@dataclass(frozen=True)
class Comparison:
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


def _hull(c: Campaign) -> dict[str, float]:
    p = kijima1990.hull_form_parameters(c.ship.L, c.ship.B, c.condition.d_m, c.condition.C_B)
    return {"d(1-C_B)/B": p["e"], "C_B B/L": p["x"], "d C_B/B": p["c"]}


def linear_derivative_table(campaigns: Sequence[Campaign], *, model: str = "inoue1981",
                            alpha: float = 0.05,
                            fits: Mapping[str, FitResult] | None = None) -> pd.DataFrame:
    """The linear derivatives of every campaign, in the paper's convention, against k.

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
        name, value, stderr, ci_low, ci_high, formula`` (eq (3-1) with the (4-22) factors).
        Campaigns the model cannot be fitted to, or derivatives it left out, are not listed.
    """
    form = get_model(model)
    missing = [n for n in LINEAR_NAMES if n not in form.names]
    if missing:
        raise CaptiveError(f"model {model!r} has no {', '.join(missing)}: use a form with the "
                           "paper's linear derivatives (inoue1981 or linear)")
    rows = []
    for c, result in _fits_for(campaigns, model, alpha, fits):
        if result is None:
            continue
        formula = inoue1981.linear_derivatives(c.ship.L, c.ship.B, c.condition.d_m,
                                               c.condition.C_B, c.condition.trim)
        for name in LINEAR_NAMES:
            if name not in result.coefficients.index:
                continue
            row = result.coefficients.loc[name]
            rows.append({"campaign": c.name, "ship": c.ship.name, "condition": c.condition.label,
                         "k": c.k, "trim_ratio": c.trim_ratio, "name": name,
                         "value": float(row["value"]), "stderr": float(row["stderr"]),
                         "ci_low": float(row["ci_low"]), "ci_high": float(row["ci_high"]),
                         "formula": formula[name]})
    columns = ["campaign", "ship", "condition", "k", "trim_ratio", "name", "value", "stderr",
               "ci_low", "ci_high", "formula"]
    return pd.DataFrame(rows, columns=columns)


def _spread(x: np.ndarray, regressor: str) -> tuple[bool, str]:
    """Whether a regressor varies enough to determine a slope, and a note when it hardly does."""
    if len(x) < 2:
        return False, ""
    spread = float(np.ptp(x))
    scale = float(np.max(np.abs(x)))
    relative = spread / scale if scale > 0 else 0.0
    if relative < MIN_RELATIVE_SPREAD:
        return False, (f"no slope: the spread of {regressor}, {spread:.3g} "
                       f"({100 * relative:.2g} % of its largest value {scale:.4g}), is below "
                       f"{100 * MIN_RELATIVE_SPREAD:g} %, too small to determine a slope")
    if relative < WARN_RELATIVE_SPREAD:
        return True, (f"the spread of {regressor}, {spread:.3g} ({100 * relative:.2g} % of its "
                      f"largest value {scale:.4g}), is small: the slope is sensitive to errors "
                      f"of 0.5 % in {regressor}")
    return True, ""


def _line(x: np.ndarray, y: np.ndarray, alpha: float, degree: int = 1, *,
          regressor: str = "x", what: str = "") -> dict[str, Any]:
    """Least-squares line y = slope x + intercept, with Student-t intervals.

    Refused (NaN, with a ``note``) when x hardly varies (:func:`_spread`); warns
    :class:`~captive.errors.RegressionWarning` when it varies little.
    """
    n = len(x)
    out: dict[str, Any] = {
        "n": n, "slope": math.nan, "slope_stderr": math.nan, "slope_ci_low": math.nan,
        "slope_ci_high": math.nan, "intercept": math.nan, "intercept_stderr": math.nan,
        "intercept_ci_low": math.nan, "intercept_ci_high": math.nan, "rmse": math.nan,
        "note": ""}
    if n < 2 or np.ptp(x) == 0:
        return out
    ok, note = _spread(np.asarray(x, dtype=float), regressor)
    out["note"] = note
    if note:
        warn(f"{what}: {note}" if what else note, RegressionWarning)
    if not ok:
        return out
    X = np.column_stack([x, np.ones(n)])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    resid = y - X @ coef
    out.update(slope=float(coef[0]), intercept=float(coef[1]),
               rmse=float(np.sqrt(np.mean(resid**2))))
    dof = n - 2
    if dof > 0:
        s2 = float(resid @ resid) / dof
        cov = s2 * np.linalg.inv(X.T @ X)
        q = float(t_ppf(1 - alpha / 2, dof))
        for j, key in ((0, "slope"), (1, "intercept")):
            se = math.sqrt(cov[j, j])
            out[f"{key}_stderr"] = se
            out[f"{key}_ci_low"] = float(coef[j]) - q * se
            out[f"{key}_ci_high"] = float(coef[j]) + q * se
    return out


def _within_line(x: np.ndarray, y: np.ndarray, ship: np.ndarray,
                 alpha: float, *, regressor: str = "k") -> dict[str, Any]:
    """One slope for all ships, an intercept per ship (analysis of covariance).

    Only ships whose x spread determines a slope (:func:`_spread`) inform it; ``intercept`` is
    NaN (there is one a ship).
    """
    out = _line(np.array([]), np.array([]), alpha)
    informs = {s: _spread(x[ship == s], regressor)[0] for s in set(ship.tolist())}
    left = sorted(s for s, ok in informs.items() if not ok and np.ptp(x[ship == s]) > 0)
    if left:
        out["note"] = (f"ships {', '.join(map(str, left))} left out: their spread of "
                       f"{regressor} is too small to inform the slope")
    keep = np.array([informs[s] for s in ship], dtype=bool)
    x, y, ship = x[keep], y[keep], ship[keep]
    names = sorted(set(ship.tolist()))
    out["n"] = len(x)
    if not names:
        return out
    X = np.column_stack([x] + [(ship == s).astype(float) for s in names])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    resid = y - X @ coef
    out.update(slope=float(coef[0]), rmse=float(np.sqrt(np.mean(resid**2))))
    dof = len(x) - X.shape[1]
    if dof > 0:
        cov = float(resid @ resid) / dof * np.linalg.inv(X.T @ X)
        se = math.sqrt(cov[0, 0])
        q = float(t_ppf(1 - alpha / 2, dof))
        out.update(slope_stderr=se, slope_ci_low=float(coef[0]) - q * se,
                   slope_ci_high=float(coef[0]) + q * se)
    return out


#: Group name of the common-slope line with one intercept a ship (:func:`k_regression`).
WITHIN_SHIPS = "within ships"


def k_regression(table: pd.DataFrame, *, alpha: float = 0.05,
                 even_keel_only: bool = True) -> pd.DataFrame:
    """Lines of each linear derivative against k, per ship and over all ships (Figs 2.2-2.5).

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`linear_derivative_table` (columns ``ship, k, trim_ratio, name, value``).
    even_keel_only : bool
        Use only even-keel campaigns (tau = 0), as the paper's chapter 2 does.

    Returns
    -------
    pandas.DataFrame
        One row a (derivative, group): ``name, group`` (a ship's name; ``"all"``, one line
        through every campaign; or ``"within ships"``, one slope common to all ships with an
        intercept per ship, the paper's reading of Fig. 2.2; its intercept is NaN), ``n,
        slope, slope_stderr, slope_ci_low, slope_ci_high, intercept, intercept_stderr,
        intercept_ci_low, intercept_ci_high, rmse, paper_slope`` (pi/2 for Y'_b per ship, the
        slope of eq (3-1) for Y'_r and N'_b over all ships; NaN otherwise),
        ``paper_inside_ci`` and ``note`` (why a line was refused, or that its k spread is
        small; see :data:`MIN_RELATIVE_SPREAD`). A ship with one condition has no line (n = 1,
        NaN); with two, a line without an interval.
    """
    rows = []
    data = table[table["trim_ratio"] == 0] if even_keel_only else table
    for name in LINEAR_NAMES:
        sub = data[data["name"] == name]
        if sub.empty:
            continue
        groups = [(str(s), g) for s, g in sub.groupby("ship", sort=True)] + [("all", sub)]
        for group, g in groups + [(WITHIN_SHIPS, sub)]:
            if group == WITHIN_SHIPS:
                line = _within_line(g["k"].to_numpy(float), g["value"].to_numpy(float),
                                    g["ship"].astype(str).to_numpy(), alpha)
            else:
                line = _line(g["k"].to_numpy(float), g["value"].to_numpy(float), alpha,
                             regressor="k", what=f"{name} against k ({group})")
            paper = math.nan
            if name == "Yb" and group != "all":
                paper = PAPER_K_SLOPES["Yb"]
            elif name in ("Yr", "Nb") and group == "all":
                paper = PAPER_K_SLOPES[name]
            inside = (bool(line["slope_ci_low"] <= paper <= line["slope_ci_high"])
                      if math.isfinite(paper) and math.isfinite(line["slope_ci_low"]) else None)
            rows.append({"name": name, "group": group, **line, "paper_slope": paper,
                         "paper_inside_ci": inside})
    columns = ["name", "group", "n", "slope", "slope_stderr", "slope_ci_low", "slope_ci_high",
               "intercept", "intercept_stderr", "intercept_ci_low", "intercept_ci_high", "rmse",
               "paper_slope", "paper_inside_ci", "note"]
    return pd.DataFrame(rows, columns=columns)


def nonlinear_derivative_table(campaigns: Sequence[Campaign], *, model: str = "kijima1990",
                               alpha: float = 0.05, even_keel_only: bool = True,
                               fits: Mapping[str, FitResult] | None = None) -> pd.DataFrame:
    """Non-linear derivatives of every campaign against the hull-form parameters (Figs 3.1-3.6).

    Parameters
    ----------
    model : str
        The model form fitted (default ``kijima1990``, whose derivatives Kijima's regressions
        are of; ``inoue1981`` gives the paper's eq (3-2) derivatives, which have no published
        regression, the charts being lost).
    even_keel_only : bool
        Leave out trimmed campaigns (the regressions are for even keel).

    Returns
    -------
    pandas.DataFrame
        Tidy, one row a (campaign, derivative): ``campaign, ship, condition, k, trim_ratio,
        name, value, stderr, ci_low, ci_high``, the three parameters ``d(1-C_B)/B, C_B B/L,
        d C_B/B``, and ``parameter`` (the one Kijima's regression uses), ``parameter_value``
        and ``kijima1990`` (the regression's value; NaN for other forms).
    """
    form = get_model(model)
    nonlinear = [t.name for t in form.terms
                 if t.equation in ("Y", "N") and t.beta_order + t.r_order > 1]
    rows = []
    for c, result in _fits_for(campaigns, model, alpha, fits):
        if result is None or (even_keel_only and c.condition.trim != 0):
            continue
        hull = _hull(c)
        for name in nonlinear:
            if name not in result.coefficients.index:
                continue
            row = result.coefficients.loc[name]
            parameter, poly = KIJIMA_REGRESSIONS.get(name, ("", ())) \
                if model == "kijima1990" else ("", ())
            rows.append({"campaign": c.name, "ship": c.ship.name, "condition": c.condition.label,
                         "k": c.k, "trim_ratio": c.trim_ratio, "name": name,
                         "value": float(row["value"]), "stderr": float(row["stderr"]),
                         "ci_low": float(row["ci_low"]), "ci_high": float(row["ci_high"]),
                         **hull, "parameter": parameter,
                         "parameter_value": hull[parameter] if parameter else math.nan,
                         "kijima1990": float(np.polyval(poly, hull[parameter]))
                         if parameter else math.nan})
    columns = ["campaign", "ship", "condition", "k", "trim_ratio", "name", "value", "stderr",
               "ci_low", "ci_high", *PARAMETERS, "parameter", "parameter_value", "kijima1990"]
    return pd.DataFrame(rows, columns=columns)


def hull_form_regression(table: pd.DataFrame, *, alpha: float = 0.05) -> pd.DataFrame:
    """Lines of each non-linear derivative against the parameter of Kijima's regression.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`nonlinear_derivative_table` of model form ``kijima1990``.

    Returns
    -------
    pandas.DataFrame
        One row a derivative: ``name, parameter, n, slope ... rmse`` (as :func:`k_regression`)
        and Kijima's ``kijima_slope, kijima_intercept`` (NaN for N'_bbr, quadratic in C_B B/L)
        with ``kijima_slope_inside_ci``.
    """
    rows = []
    for name, (parameter, poly) in KIJIMA_REGRESSIONS.items():
        # rows of model form kijima1990 only (other forms' terms of the same name differ)
        sub = table[(table["name"] == name) & (table["parameter"] == parameter)]
        if sub.empty:
            continue
        line = _line(sub[parameter].to_numpy(float), sub["value"].to_numpy(float), alpha,
                     regressor=parameter, what=f"{name} against {parameter}")
        slope, intercept = (poly if len(poly) == 2 else (math.nan, math.nan))
        inside = (bool(line["slope_ci_low"] <= slope <= line["slope_ci_high"])
                  if math.isfinite(slope) and math.isfinite(line["slope_ci_low"]) else None)
        rows.append({"name": name, "parameter": parameter, **line, "kijima_slope": slope,
                     "kijima_intercept": intercept, "kijima_slope_inside_ci": inside})
    columns = ["name", "parameter", "n", "slope", "slope_stderr", "slope_ci_low",
               "slope_ci_high", "intercept", "intercept_stderr", "intercept_ci_low",
               "intercept_ci_high", "rmse", "kijima_slope", "kijima_intercept",
               "kijima_slope_inside_ci", "note"]
    return pd.DataFrame(rows, columns=columns)


def trim_ratio_table(campaigns: Sequence[Campaign], *, model: str = "inoue1981",
                     alpha: float = 0.05,
                     fits: Mapping[str, FitResult] | None = None) -> pd.DataFrame:
    """Trimmed-to-even-keel ratios of the linear derivatives (Figs 4.1-4.4, 4.20-4.23).

    Fits ``model`` where no fit is given and hands the derivatives to :func:`trim_ratios`.
    """
    rows = []
    for c, result in _fits_for(campaigns, model, alpha, fits):
        if result is None:
            continue
        for name in LINEAR_NAMES:
            if name in result.coefficients.index:
                rows.append({**_particulars_row(c), "name": name,
                             "value": float(result.coefficients.at[name, "value"]),
                             "stderr": float(result.coefficients.at[name, "stderr"]),
                             "formula_slender_body": estimate("slender_body", c).values[name]})
    return trim_ratios(pd.DataFrame(rows, columns=[*_PARTICULARS, "name", "value", "stderr",
                                                   "formula_slender_body"]))


_PARTICULARS = ["campaign", "ship", "L", "B", "d_m", "C_B", "trim", "trim_ratio", "mass_prime"]


def _particulars_row(c: Campaign) -> dict[str, Any]:
    return {"campaign": c.name, "ship": c.ship.name, "L": c.ship.L, "B": c.ship.B,
            "d_m": c.condition.d_m, "C_B": c.condition.C_B, "trim": c.condition.trim,
            "trim_ratio": c.trim_ratio,
            "mass_prime": c.mass_prime if c.mass_prime is not None else math.nan}


def trim_ratios(table: pd.DataFrame) -> pd.DataFrame:
    """Trimmed-to-even-keel ratios from a tidy table of linear derivatives.

    Each trimmed campaign is paired with the even-keel campaign of the same ship whose mean
    draft is nearest, within 5 % (the paper trims at fixed mean draft and displacement).

    Parameters
    ----------
    table : pandas.DataFrame
        One row a (campaign, derivative), the paper's convention: ``campaign, ship, L, B, d_m,
        C_B, trim, trim_ratio, mass_prime`` (NaN: unknown), ``name, value, stderr`` (e.g. the
        batch's coefficient table).

    Returns
    -------
    pandas.DataFrame
        One row a (trimmed campaign, derivative): ``ship, campaign, even_keel, trim_ratio,
        name, value, even_value, ratio, ratio_stderr`` (first-order propagation of the two
        standard errors, the campaigns independent), ``eq_4_22`` (the (4-22) factor, for
        N'_b with the measured even-keel lever l_b = N'_b(0)/Y'_b(0)), ``eq_4_22_formula_lb``
        (with the lever of eq (3-1), as in section 5) and ``kijima1990`` (Kijima's trimmed /
        even-keel ratio; for Y'_r with the measured convention, m' from the campaign or, when
        unknown, the displaced mass 2 C_B B / L) and, where the table has the column
        ``formula_slender_body`` (the batch's coefficient rows, :func:`trim_ratio_table`),
        ``slender_body``: the slender-body theory's trimmed / even-keel ratio
        (:mod:`captive.slender`).
    """
    columns = ["ship", "campaign", "even_keel", "trim_ratio", "name", "value", "even_value",
               "ratio", "ratio_stderr", "eq_4_22", "eq_4_22_formula_lb", "kijima1990"]
    data = table[table["name"].isin(LINEAR_NAMES)]
    theory = ({(r.campaign, r.name): float(r.formula_slender_body)
               for r in data.itertuples(index=False)}
              if "formula_slender_body" in data.columns else None)
    if theory is not None:
        columns.append("slender_body")
    values = {(r.campaign, r.name): (float(r.value), float(r.stderr))
              for r in data.itertuples(index=False)}
    camps = data.drop_duplicates("campaign").set_index("campaign", drop=False)
    even_keel = camps[camps["trim"] == 0]
    rows = []
    for c in camps[camps["trim"] != 0].itertuples(index=False):
        partners = even_keel[(even_keel["ship"] == c.ship)
                             & ((even_keel["d_m"] / c.d_m - 1).abs() <= _DRAFT_MATCH)]
        if partners.empty:
            continue
        even = partners.loc[(partners["d_m"] / c.d_m - 1).abs().idxmin()]
        geometry = (c.L, c.B, c.d_m, c.C_B)
        yb0, nb0 = values.get((even.campaign, "Yb")), values.get((even.campaign, "Nb"))
        lever = nb0[0] / yb0[0] if yb0 and nb0 and yb0[0] != 0 else None
        ino_measured = inoue1981.trim_factors(*geometry, c.trim, lever=lever) if lever else None
        ino_formula = inoue1981.trim_factors(*geometry, c.trim)
        m = c.mass_prime if math.isfinite(c.mass_prime) else 2 * c.C_B * c.B / c.L
        k_trim = kijima1990.derivatives(*geometry, c.trim, mass_prime=m)
        k_even = kijima1990.derivatives(*geometry, 0.0, mass_prime=m)
        for name in LINEAR_NAMES:
            if (c.campaign, name) not in values or (even.campaign, name) not in values:
                continue
            a, sa = values[(c.campaign, name)]
            b, sb = values[(even.campaign, name)]
            ratio = a / b if b != 0 else math.nan
            se = abs(ratio) * math.hypot(sa / a, sb / b) if a != 0 and b != 0 else math.nan
            rows.append({"ship": c.ship, "campaign": c.campaign, "even_keel": even.campaign,
                         "trim_ratio": c.trim_ratio, "name": name, "value": a,
                         "even_value": b, "ratio": ratio, "ratio_stderr": se,
                         "eq_4_22": ino_measured[name] if ino_measured else math.nan,
                         "eq_4_22_formula_lb": ino_formula[name],
                         "kijima1990": k_trim[name] / k_even[name],
                         **({"slender_body": _ratio(theory, c.campaign, even.campaign, name)}
                            if theory is not None else {})})
    return pd.DataFrame(rows, columns=columns)


def _ratio(values: Mapping[tuple[str, str], float], trimmed: str, even: str,
           name: str) -> float:
    a, b = values.get((trimmed, name), math.nan), values.get((even, name), math.nan)
    return a / b if b and math.isfinite(a) and math.isfinite(b) else math.nan


def k_lines() -> dict[str, tuple[str, float, float]]:
    """Straight lines of the paper against k, ``{name: (label, slope, intercept)}``.

    Y'_b: slope pi/2 (Fig. 2.2; each ship has its own intercept, 1.4 C_B B/L by eq (2-4), so
    the line drawn is through the origin); Y'_r = pi k / 4 and N'_b = k by eq (3-1). N'_r =
    0.54 k - k^2 is not straight and has no line here.
    """
    return {"Yb": ("slope pi/2 (Fig. 2.2)", math.pi / 2, 0.0),
            "Yr": ("eq (3-1): pi k/4", math.pi / 4, 0.0),
            "Nb": ("eq (3-1): k", 1.0, 0.0)}


def eq_4_22_lines(lever: float | None = None) -> dict[str, tuple[str, float, float]]:
    """The eq (4-22) ratios as lines in t = tau/d_m, ``{name: (label, slope, intercept)}``.

    Parameters
    ----------
    lever : float, optional
        l_b = N'_b(0) / Y'_b(0) of the ship (fraction of L); N'_b's line needs it and is left
        out without it.
    """
    lines = {"Yb": ("eq (4-22): 1 + 2t/3", 2.0 / 3.0, 1.0),
             "Yr": ("eq (4-22): 1 + 0.80 t", 0.80, 1.0),
             "Nr": ("eq (4-22): 1 + 0.30 t", 0.30, 1.0)}
    if lever:
        lines["Nb"] = (f"eq (4-22): 1 - 0.27 t / {lever:.3g}", -0.27 / lever, 1.0)
    return lines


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
