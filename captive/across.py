"""Across-campaign tables: one implementation, used by :mod:`captive.compare`, the batch refit
and the reports.

Every table here is made from *coefficient rows* (:func:`coefficient_rows`: one row a
campaign and coefficient, with the campaign's particulars, the fit's model form and
conventions, and the formula values of the sets of the same form), which is what the batch
refit collects from its campaigns and what :mod:`captive.compare` makes from campaigns and
fits. So a table has one definition, whichever way it is reached:

- :func:`linear_derivatives` and :func:`k_regression`: each linear derivative against
  k = 2 d_m / L over the load conditions of each ship and over all ships (the paper's
  Figs 2.2-2.5), with the eq (3-1)/(4-22) values; :func:`k_formula_curves` the formula drawn
  as it is, a curve per hull where it depends on the hull form;
- :func:`nonlinear_derivatives` and :func:`hull_form_regression`: non-linear derivatives
  against d(1 - C_B)/B, C_B B/L and d C_B/B with the regressions of the formula sets that
  publish them (Kijima et al. 1990; Figs 3.1-3.6);
- :func:`trim_ratios`: trimmed-to-even-keel ratios against tau/d_m with the eq (4-22) lines
  (Figs 4.1-4.4, 4.20-4.23).

A line across campaigns is refused (no slope, a ``note``) when its regressor's spread is below
:data:`MIN_RELATIVE_SPREAD` of its largest value, and computed with a warning
(:class:`~captive.errors.RegressionWarning`) below :data:`WARN_RELATIVE_SPREAD` (see
``docs/methods/across-campaigns.rst``).

References
----------
.. [1] S. Inoue, M. Hirano, K. Kijima, "Hydrodynamic derivatives on ship manoeuvring",
   Int. Shipbuilding Progress 28(321), 1981.
.. [2] K. Kijima, T. Katsuno, Y. Nakiri, Y. Furukawa, "On the manoeuvring performance of a ship
   with the parameter of loading condition", J. Soc. Naval Arch. Japan 168, 1990.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from ._distributions import t_ppf
from ._table import Table
from ._warn import warn
from .errors import CaptiveError, RegressionWarning
from .formulas import LINEAR_NAMES, REGISTRY, estimate, hull_sets, inoue1981, kijima1990
from .models import ModelForm, get_model

__all__ = ["CONTEXT_COLUMNS", "MIN_RELATIVE_SPREAD", "PAPER_K_SLOPES", "PARAMETERS",
           "ROW_PARTICULARS", "WARN_RELATIVE_SPREAD", "WITHIN_SHIPS", "coefficient_rows",
           "coefficient_table", "eq_4_22_lines", "hull_form_regression", "hull_form_regressions",
           "k_formula_curves", "k_lines", "k_regression", "linear_derivatives",
           "nonlinear_derivatives", "paper_convention", "regression_form_columns",
           "regression_form_rows", "tables", "trim_ratios"]

#: A regressor whose spread (max - min) is below this fraction of its largest magnitude
#: determines no slope: k = 2 d_m / L of a model is known to about 0.5 % (a draft read to 1 mm
#: on 0.1-0.2 m), so two drafts within 1 % of each other are the same draft.
MIN_RELATIVE_SPREAD = 0.01
#: Below this fraction a slope is given with a warning: 0.5 % errors in two values 5 % apart
#: move the slope by about 14 %.
WARN_RELATIVE_SPREAD = 0.05
_DRAFT_MATCH = 0.05         # an even-keel partner's mean draft within 5 % of the trimmed one's

#: Hull-form parameters of the non-linear regressions, by column name: the key of
#: :func:`captive.formulas.kijima1990.hull_form_parameters`.
PARAMETERS = {label: key for key, label in kijima1990.PARAMETER_LABELS.items()}

#: The paper's findings on the linear derivatives against k (section 2.2): the slope of Y'_b
#: over the load conditions of one ship is about pi/2 (Fig. 2.2); the others lie on one line
#: for all ships (Figs 2.3-2.5), that of eq (3-1) (for N'_r the tangent of 0.54 k - k^2).
PAPER_K_SLOPES = dict(inoue1981.K_SLOPES)

#: Group name of the common-slope line with one intercept a ship (:func:`k_regression`).
WITHIN_SHIPS = "within ships"

#: The particulars every coefficient row carries, in this order.
ROW_PARTICULARS = ["campaign", "ship", "condition", "L", "B", "d_m", "C_B", "trim",
                   "mass_prime", "k", "trim_ratio"]


# --- coefficient rows ----------------------------------------------------------------------------

def coefficient_rows(campaign: Any, result: Any,
                     estimates: Mapping[str, Any] | None = None) -> pd.DataFrame:
    """The tidy coefficient table of one campaign: one row per coefficient, with its context.

    Parameters
    ----------
    campaign : Campaign
    result : FitResult
        The campaign's fit.
    estimates : mapping, optional
        ``{set: Estimate}``; each set of the fit's model form and conventions adds a column
        ``formula_<set>`` (NaN where the set has no such coefficient).

    Returns
    -------
    pandas.DataFrame
        :data:`ROW_PARTICULARS`, ``model, system, basis, added_mass, name, equation, value,
        stderr, ci_low, ci_high, fixed`` and the ``formula_<set>`` columns.
    """
    return coefficient_table(campaign, result, estimates).frame()


#: The columns of :func:`coefficient_rows` that give a coefficient's context (a campaign's
#: report leaves them out: its metadata states them once).
CONTEXT_COLUMNS = (*ROW_PARTICULARS, "model", "system", "basis", "added_mass")


def coefficient_table(campaign: Any, result: Any,
                      estimates: Mapping[str, Any] | None = None) -> Table:
    """:func:`coefficient_rows` as a plain :class:`~captive._table.Table`: the columns from
    the fit's plain numbers, the DataFrame made when asked for (a batch refit needs none)."""
    from .fit import _coefficient_data

    c, r = campaign, result
    estimates = estimates or {}
    data = _coefficient_data(r)
    n = len(data["name"])
    same_form = _same_form_sets(r, estimates)
    context = {
        "campaign": c.name, "ship": c.ship.name, "condition": c.condition.label,
        "L": c.ship.L, "B": c.ship.B, "d_m": c.condition.d_m, "C_B": c.condition.C_B,
        "trim": c.condition.trim,
        "mass_prime": c.mass_prime if c.mass_prime is not None else np.nan,
        "k": c.k, "trim_ratio": c.trim_ratio, "model": r.model,
        "system": r.conventions.system, "basis": r.conventions.basis,
        "added_mass": r.conventions.added_mass}
    columns: dict[str, Any] = {key: [value] * n for key, value in context.items()}
    columns.update({key: list(data[key]) for key in ("name", "equation", "value", "stderr",
                                                      "ci_low", "ci_high")})
    # a fixed coefficient: its value, no stderr or interval (NaN), and this mark
    columns["fixed"] = [bool(v) for v in data["fixed"]]
    for name in same_form:
        values = estimates[name].values
        columns[f"formula_{name}"] = [values.get(k, np.nan) for k in data["name"]]

    def build() -> pd.DataFrame:
        coefs = r.coefficients.reset_index(names="name")
        frame = pd.DataFrame({
            **context, "name": coefs["name"],
            "equation": coefs["equation"], "value": coefs["value"], "stderr": coefs["stderr"],
            "ci_low": coefs["ci_low"], "ci_high": coefs["ci_high"],
            "fixed": coefs["fixed"].astype(bool) if "fixed" in coefs else False,
        })
        for name in same_form:
            values = estimates[name].values
            frame[f"formula_{name}"] = [values.get(k, np.nan) for k in frame["name"]]
        return frame

    return Table(columns, {"name": "O", "equation": "O", "fixed": "b"}, build=build)


def regression_form_rows(campaign: Any, result: Any,
                         options: Mapping[str, Any] | None = None) -> pd.DataFrame:
    """Coefficient rows of the model forms with published regressions (``kijima1990``) other
    than ``result``'s, each fitted to the terms the runs determine, for
    :func:`nonlinear_derivatives` (the batch refit fits one form; Kijima's regressions are of
    his). A form that cannot be fitted gives no rows.

    Parameters
    ----------
    options : mapping, optional
        The fit options of ``result`` (``method``, ``fixed``, ...); ``fixed`` values of terms
        a form has are held there too.
    """
    return pd.DataFrame(regression_form_columns(campaign, result.model, result.alpha, options))


def regression_form_columns(campaign: Any, model: str, alpha: float,
                            options: Mapping[str, Any] | None = None) -> dict[str, list[Any]]:
    """:func:`regression_form_rows` as ``{column: values}`` (what a batch refit keeps), for a
    campaign fitted with the form ``model`` at significance ``alpha``."""
    from .fit import fit

    out: dict[str, list[Any]] = {}
    opts = dict(options or {})
    for other_model in _regression_sets():
        if other_model == model:
            continue
        try:
            form = get_model(other_model)
            fixed = {k: v for k, v in dict(opts.get("fixed") or {}).items() if k in form.names}
            other = fit(campaign, form, alpha=alpha, method=opts.get("method", "ols"),
                        fixed=fixed, check_inertia=False)
        except (CaptiveError, ValueError, np.linalg.LinAlgError):
            continue                    # extra rows: a form the runs cannot take gives none
        for name, values in coefficient_table(campaign, other).lists().items():
            out.setdefault(name, []).extend(values)
    return out


def _same_form_sets(result: Any, estimates: Mapping[str, Any]) -> list[str]:
    conv = result.conventions
    return [n for n, fs in REGISTRY.items() if n in estimates and fs.model == result.model
            and fs.system == conv.system and fs.basis == conv.basis]


def _particulars(row: Any) -> dict[str, Any]:
    mass = getattr(row, "mass_prime", math.nan)
    return {"L": float(row.L), "B": float(row.B), "d_m": float(row.d_m), "C_B": float(row.C_B),
            "trim": float(row.trim),
            "mass_prime": float(mass) if mass is not None and math.isfinite(mass) else None}


# --- linear derivatives against k (Figs 2.2-2.5) -------------------------------------------------

def paper_convention(model: str | ModelForm) -> bool:
    """Whether a model form's linear derivatives are the paper's: ``Y' = Yb b + Yr r' + ...``,
    ``N' = Nb b - Nr r' + ...`` in beta (Inoue et al. 1981, eqs (2-1), (2-2))."""
    try:
        form = get_model(model)
    except CaptiveError:
        return False
    if form.basis != "beta":
        return False
    want = {"Yb": (1, 0, 1.0), "Yr": (0, 1, 1.0), "Nb": (1, 0, 1.0), "Nr": (0, 1, -1.0)}
    for name, (bo, ro, sign) in want.items():
        if name not in form.names:
            return False
        t = form.term(name)
        if (t.beta_order, t.r_order, t.sign) != (bo, ro, sign) or t.equation != name[0]:
            return False
    return True


_LINEAR_COLUMNS = ["campaign", "ship", "condition", "k", "trim_ratio", "name", "value",
                   "stderr", "ci_low", "ci_high", "formula", "model", "L", "B", "d_m", "C_B",
                   "trim"]


def linear_derivatives(rows: pd.DataFrame) -> pd.DataFrame:
    """The linear derivatives of every campaign, in the paper's convention, against k.

    Parameters
    ----------
    rows : pandas.DataFrame
        Coefficient rows (:func:`coefficient_rows`, the batch's ``coefficients`` table); rows
        of forms without the paper's linear derivatives (:func:`paper_convention`) are left
        out.

    Returns
    -------
    pandas.DataFrame
        Tidy, one row a (campaign, derivative): ``campaign, ship, condition, k, trim_ratio,
        name, value, stderr, ci_low, ci_high, formula`` (eq (3-1) with the (4-22) factors,
        the registered set ``inoue1981``), ``model, L, B, d_m, C_B, trim``.
    """
    if rows.empty or "model" not in rows:
        return pd.DataFrame(columns=_LINEAR_COLUMNS)
    paper = {m for m in rows["model"].unique() if paper_convention(str(m))}
    sub = rows[rows["name"].isin(LINEAR_NAMES) & rows["model"].isin(paper)]
    out = sub.reindex(columns=[c for c in _LINEAR_COLUMNS if c != "formula"]).reset_index(
        drop=True)
    formula = []
    cache: dict[str, dict[str, float]] = {}
    for row in out.itertuples(index=False):
        if row.campaign not in cache:
            cache[row.campaign] = estimate("inoue1981", _particulars(row)).values
        formula.append(cache[row.campaign].get(row.name, math.nan))
    out.insert(_LINEAR_COLUMNS.index("formula"), "formula", np.asarray(formula, dtype=float))
    return out[_LINEAR_COLUMNS]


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


def k_regression(table: pd.DataFrame, *, alpha: float = 0.05,
                 even_keel_only: bool = True) -> pd.DataFrame:
    """Lines of each linear derivative against k, per ship and over all ships (Figs 2.2-2.5).

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`linear_derivatives` (columns ``ship, k, trim_ratio, name, value``).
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
        k = sub["k"].to_numpy(float)
        value = sub["value"].to_numpy(float)
        ship = sub["ship"].astype(str).to_numpy()
        # a line a ship (in the ships' sorted order, as groupby gives them), over all ships,
        # and one slope within ships; each group's runs in the table's order
        groups = [(s, ship == s) for s in sorted(set(ship.tolist()))] + [("all", None)]
        for group, rows_of in groups + [(WITHIN_SHIPS, None)]:
            if group == WITHIN_SHIPS:
                line = _within_line(k, value, ship, alpha)
            else:
                x, y = (k, value) if rows_of is None else (k[rows_of], value[rows_of])
                line = _line(x, y, alpha, regressor="k", what=f"{name} against k ({group})")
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


def k_formula_curves(table: pd.DataFrame, formula_set: str = "inoue1981", *,
                     n_points: int = 41) -> pd.DataFrame:
    """A formula set's linear derivatives against k, drawn as the formula gives them.

    For each ship the formula is evaluated over its range of mean drafts at even keel (L and B
    the ship's; C_B interpolated linearly in d_m between its tested conditions, held beyond
    them): a curve per hull. Where the curves of all ships coincide (the formula depends on k
    alone, as eq (3-1) gives Y'_r, N'_b and N'_r), one curve over the whole k range is given
    instead, with ``ship`` ``"all"``.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`linear_derivatives` (``ship, name, L, B, d_m, C_B, trim_ratio``).
    formula_set : str
        A registered set in the paper's convention (its model form: :func:`paper_convention`).

    Returns
    -------
    pandas.DataFrame
        ``set, name, ship, k, value``; empty without even-keel rows.
    """
    columns = ["set", "name", "ship", "k", "value"]
    fs = REGISTRY.get(formula_set)
    if fs is None or not paper_convention(fs.model):
        raise CaptiveError(f"formula set {formula_set!r} does not give the paper's linear "
                           "derivatives (Yb, Yr, Nb, Nr in beta, N' = Nb b - Nr r')")
    even = table[table["trim_ratio"] == 0] if "trim_ratio" in table else table
    if even.empty or not {"L", "B", "d_m", "C_B"} <= set(even.columns):
        return pd.DataFrame(columns=columns)
    camps = even.drop_duplicates("campaign")
    per_ship: dict[str, tuple[np.ndarray, dict[str, np.ndarray]]] = {}
    for ship, sub in camps.groupby("ship", sort=True):
        sub = sub.sort_values("d_m")
        d = sub["d_m"].to_numpy(float)
        grid = np.linspace(d.min(), d.max(), n_points) if np.ptp(d) > 0 else d[:1]
        cb = np.interp(grid, d, sub["C_B"].to_numpy(float))
        length, breadth = float(sub["L"].iloc[0]), float(sub["B"].iloc[0])
        lists: dict[str, list[float]] = {n: [] for n in LINEAR_NAMES}
        for dm, c in zip(grid, cb, strict=True):
            est = estimate(formula_set, {"L": length, "B": breadth, "d_m": float(dm),
                                         "C_B": float(c), "trim": 0.0}).values
            for n in LINEAR_NAMES:
                lists[n].append(est.get(n, math.nan))
        per_ship[str(ship)] = (2.0 * grid / length,
                               {n: np.asarray(v, dtype=float) for n, v in lists.items()})
    parts = []
    for name in LINEAR_NAMES:
        if name not in set(even["name"]):
            continue
        if _k_only(formula_set, name, per_ship):
            k = np.concatenate([kk for kk, _ in per_ship.values()])
            grid = np.linspace(k.min(), k.max(), n_points) if np.ptp(k) > 0 else k[:1]
            ref = next(iter(camps.itertuples(index=False)))
            vals = [estimate(formula_set, {"L": float(ref.L), "B": float(ref.B),
                                           "d_m": float(kk * ref.L / 2.0), "C_B": float(ref.C_B),
                                           "trim": 0.0}).values.get(name, math.nan)
                    for kk in grid]
            parts.append(pd.DataFrame({"set": formula_set, "name": name, "ship": "all",
                                       "k": grid, "value": vals}))
            continue
        for ship, (k, values) in per_ship.items():
            parts.append(pd.DataFrame({"set": formula_set, "name": name, "ship": ship, "k": k,
                                       "value": values[name]}))
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=columns)


def _k_only(formula_set: str, name: str,
            per_ship: Mapping[str, tuple[np.ndarray, Mapping[str, np.ndarray]]]) -> bool:
    """Whether a derivative of a set depends on k alone: two different hulls at one k agree."""
    probe = [{"L": 2.5, "B": 0.35, "d_m": 0.12, "C_B": 0.55, "trim": 0.0},
             {"L": 4.0, "B": 0.70, "d_m": 0.192, "C_B": 0.82, "trim": 0.0}]
    a, b = (estimate(formula_set, p).values.get(name, math.nan) for p in probe)
    return bool(math.isfinite(a) and math.isfinite(b) and abs(a - b) <= 1e-12 * max(abs(a), 1))


def k_lines() -> dict[str, tuple[str, float, float]]:
    """Straight lines of the paper against k, ``{name: (label, slope, intercept)}``.

    Y'_b: slope pi/2 (Fig. 2.2; each ship has its own intercept, 1.4 C_B B/L by eq (2-4), so
    the line given is through the origin: :func:`k_formula_curves` draws each ship's);
    Y'_r = pi k / 4 and N'_b = k by eq (3-1). N'_r = 0.54 k - k^2 is not straight and has no
    line here (:func:`k_formula_curves` gives its curve).
    """
    s = inoue1981.K_SLOPES
    return {"Yb": ("slope pi/2 (Fig. 2.2)", s["Yb"], 0.0),
            "Yr": ("eq (3-1): pi k/4", s["Yr"], 0.0),
            "Nb": ("eq (3-1): k", s["Nb"], 0.0)}


# --- non-linear derivatives against hull form (Figs 3.1-3.6) ------------------------------------

def hull_form_regressions() -> dict[str, dict[str, tuple[str, tuple[float, ...]]]]:
    """The published regressions of non-linear derivatives on one hull-form parameter, by model
    form: ``{model: {name: (parameter column, polynomial coefficients, highest power first)}}``,
    from every registered formula set that gives them (``FormulaSet.regressions``)."""
    out: dict[str, dict[str, tuple[str, tuple[float, ...]]]] = {}
    for fs in hull_sets().values():
        if fs.regressions:
            out.setdefault(fs.model, {}).update(
                {n: (kijima1990.PARAMETER_LABELS[p], tuple(poly))
                 for n, (p, poly) in fs.regressions.items()})
    return out


def _regression_sets() -> dict[str, str]:
    """``{model: set name}`` of the sets with published regressions."""
    return {fs.model: name for name, fs in hull_sets().items() if fs.regressions}


def _nonlinear_names(form: ModelForm) -> list[str]:
    return [t.name for t in form.terms
            if t.equation in ("Y", "N") and t.beta_order + t.r_order > 1]


def nonlinear_derivatives(rows: pd.DataFrame, *, even_keel_only: bool = True,
                          forms: Mapping[str, ModelForm] | None = None) -> pd.DataFrame:
    """Non-linear derivatives of every campaign against the hull-form parameters (Figs 3.1-3.6).

    Parameters
    ----------
    rows : pandas.DataFrame
        Coefficient rows (:func:`coefficient_rows`).
    even_keel_only : bool
        Leave out trimmed campaigns (the regressions are for even keel).
    forms : mapping, optional
        ``{model name: ModelForm}`` for forms that are not registered by name (a spec file).

    Returns
    -------
    pandas.DataFrame
        Tidy, one row a (campaign, derivative): ``campaign, ship, condition, model, k,
        trim_ratio, name, value, stderr, ci_low, ci_high``, the three parameters
        ``d(1-C_B)/B, C_B B/L, d C_B/B``, ``parameter`` (the one the published regression of
        that form's derivative uses; empty for forms without one), ``parameter_value`` and a
        column per set with regressions (``kijima1990``: the regression's value; NaN for
        other forms).
    """
    sets = _regression_sets()
    regressions = hull_form_regressions()
    columns = ["campaign", "ship", "condition", "model", "k", "trim_ratio", "name", "value",
               "stderr", "ci_low", "ci_high", *PARAMETERS, "parameter", "parameter_value",
               *sets.values()]
    if rows.empty:
        return pd.DataFrame(columns=columns)
    names = set()
    for m in rows["model"].unique():
        form = (forms or {}).get(m)
        try:
            form = form or get_model(str(m))
        except CaptiveError:
            continue
        names |= {(m, n) for n in _nonlinear_names(form)}
    keep = np.array([(m, n) in names for m, n in zip(rows["model"].tolist(),
                                                      rows["name"].tolist(), strict=True)],
                    dtype=bool)
    if even_keel_only:
        keep &= (rows["trim"] == 0).to_numpy()
    sub = rows[keep].reset_index(drop=True)
    if sub.empty:
        return pd.DataFrame(columns=columns)
    hull = kijima1990.hull_form_parameters(sub["L"].to_numpy(float), sub["B"].to_numpy(float),
                                           sub["d_m"].to_numpy(float),
                                           sub["C_B"].to_numpy(float))
    table = sub[["campaign", "ship", "condition", "model", "k", "trim_ratio", "name", "value",
                 "stderr", "ci_low", "ci_high"]].copy()
    for label, key in PARAMETERS.items():
        table[label] = np.asarray(hull[key], dtype=float)
    parameter = np.full(len(table), "", dtype=object)
    value = np.full(len(table), math.nan)
    published = {s: np.full(len(table), math.nan) for s in sets.values()}
    model, name = table["model"].to_numpy(), table["name"].to_numpy()
    for m, n in dict.fromkeys(zip(model, name, strict=True)):    # each derivative at once
        p, poly = regressions.get(m, {}).get(n, ("", ()))
        if p:
            at = (model == m) & (name == n)
            parameter[at] = p
            value[at] = table[p].to_numpy(float)[at]
            published[sets[m]][at] = np.polyval(poly, value[at])
    table["parameter"] = list(parameter)
    table["parameter_value"] = value
    for s, v in published.items():
        table[s] = v
    return table[columns]


def hull_form_regression(table: pd.DataFrame, *, alpha: float = 0.05) -> pd.DataFrame:
    """Lines of each non-linear derivative against the parameter of its published regression.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`nonlinear_derivatives`: only rows with a ``parameter`` (a form with published
        regressions, ``kijima1990``) count.

    Returns
    -------
    pandas.DataFrame
        One row a derivative: ``name, parameter, n, slope ... rmse`` (as :func:`k_regression`)
        and Kijima's ``kijima_slope, kijima_intercept`` (NaN for N'_bbr, quadratic in C_B B/L)
        with ``kijima_slope_inside_ci``.
    """
    rows = []
    for name, (parameter, poly) in hull_form_regressions().get("kijima1990", {}).items():
        # rows of model form kijima1990 only (other forms' terms of the same name differ)
        sub = table[(table["name"] == name) & (table["parameter"] == parameter)]
        if "model" in sub:
            sub = sub[sub["model"] == "kijima1990"]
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


# --- trimmed over even keel (Figs 4.1-4.4) -------------------------------------------------------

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
        (with the lever of eq (3-1), as in section 5), ``kijima1990`` (Kijima's trimmed /
        even-keel ratio; for Y'_r with the measured convention, m' from the campaign or, when
        unknown, the displaced mass 2 C_B B / L), ``l_b`` (the measured even-keel lever of
        the pair, NaN without Y'_b and N'_b) and, where the table has the column
        ``formula_slender_body`` (the batch's coefficient rows, :func:`captive.compare.
        trim_ratio_table`), ``slender_body``: the slender-body theory's trimmed / even-keel
        ratio (:mod:`captive.slender`).
    """
    columns = ["ship", "campaign", "even_keel", "trim_ratio", "name", "value", "even_value",
               "ratio", "ratio_stderr", "eq_4_22", "eq_4_22_formula_lb", "kijima1990"]
    data = table[table["name"].isin(LINEAR_NAMES)]
    keys = list(zip(data["campaign"].tolist(), data["name"].tolist(), strict=True))
    theory = ({k: float(v) for k, v in zip(keys, data["formula_slender_body"].tolist(),
                                           strict=True)}
              if "formula_slender_body" in data.columns else None)
    if theory is not None:
        columns.append("slender_body")
    columns.append("l_b")
    values = {k: (float(v), float(s)) for k, v, s in zip(
        keys, data["value"].tolist(), data["stderr"].tolist(), strict=True)}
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
                            if theory is not None else {}),
                         "l_b": lever if lever is not None else math.nan})
    return pd.DataFrame(rows, columns=columns)


def _ratio(values: Mapping[tuple[str, str], float], trimmed: str, even: str,
           name: str) -> float:
    a, b = values.get((trimmed, name), math.nan), values.get((even, name), math.nan)
    return a / b if b and math.isfinite(a) and math.isfinite(b) else math.nan


def eq_4_22_lines(lever: float | None = None) -> dict[str, tuple[str, float, float]]:
    """The eq (4-22) ratios as lines in t = tau/d_m, ``{name: (label, slope, intercept)}``.

    Parameters
    ----------
    lever : float, optional
        l_b = N'_b(0) / Y'_b(0) of the ship (fraction of L); N'_b's line needs it and is left
        out without it.
    """
    s = inoue1981.TRIM_SLOPES
    lines = {"Yb": ("eq (4-22): 1 + 2t/3", s["Yb"], 1.0),
             "Yr": (f"eq (4-22): 1 + {s['Yr']:.2f} t", s["Yr"], 1.0),
             "Nr": (f"eq (4-22): 1 + {s['Nr']:.2f} t", s["Nr"], 1.0)}
    if lever:
        c = inoue1981.NB_TRIM_COEFFICIENT
        lines["Nb"] = (f"eq (4-22): 1 - {c:.2f} t / {lever:.3g}", -c / lever, 1.0)
    return lines


# --- all of them, from the batch's rows ----------------------------------------------------------

def tables(rows: pd.DataFrame, forms: Mapping[str, ModelForm] | None = None,
           *, alpha: float = 0.05) -> dict[str, pd.DataFrame]:
    """Every across-campaign table from coefficient rows (the batch refit's).

    ``linear_derivatives``, ``k_regression`` and ``trim_ratios`` where some form has the
    paper's linear derivatives; ``nonlinear_derivatives`` for every form, and
    ``hull_form_regression`` where a form has published regressions.
    """
    if rows.empty:
        return {}
    out: dict[str, pd.DataFrame] = {}
    linear = linear_derivatives(rows)
    if not linear.empty:
        out["linear_derivatives"] = linear
        out["k_regression"] = k_regression(linear, alpha=alpha)
        paper = rows[rows["model"].isin(set(linear["model"]))]
        out["trim_ratios"] = trim_ratios(paper)
    nonlinear = nonlinear_derivatives(rows, forms=forms)
    if not nonlinear.empty:
        out["nonlinear_derivatives"] = nonlinear
        if (nonlinear["parameter"] != "").any():
            out["hull_form_regression"] = hull_form_regression(nonlinear, alpha=alpha)
    return out
