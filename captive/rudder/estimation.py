"""Estimation of the MMG rudder and propeller parameters from captive runs with rudder.

The runs of a self-propelled campaign carry the total fluid forces X, Y, N (hull + rudder +
propeller), the rudder angle ``delta``, the propeller rate ``n`` and, where measured, the rudder
normal force ``F_N`` (or the force on the rudder ``X_R, Y_R``: ``F_N = -(X_R sin(delta) + Y_R
cos(delta))``, its normal component) and the thrust ``T``. With F'_N = F_N / (0.5 rho L d U^2),
T' likewise, the MMG standard method (Yasukawa & Yoshimura 2015; :mod:`captive.rudder.mmg`) makes
the totals linear in the interaction factors::

    X' = X'_H(v', r') + (1 - t_R) (-F'_N sin(delta)) + (1 - t_P) T'
    Y' = Y'_H(v', r') + (1 + a_H) (-F'_N cos(delta))
    N' = N'_H(v', r') + (x'_R + a_H x'_H) (-F'_N cos(delta))

with the hull forces X'_H, Y'_H, N'_H the polynomials of a model form (``mmg_cubic`` by default).
Each equation is one least-squares regression (statsmodels OLS) of the totals on the hull terms
and the rudder (and thrust) regressors: t_R, a_H, t_P and x'_H = (c_N - x'_R) / a_H follow,
with standard errors (for x'_H by the delta method, the Y and N residuals taken as independent).
The hull part is then the total minus the rudder and propeller parts, fitted by
:func:`captive.fit.fit`; its coefficients are those of the joint regression (Frisch-Waugh), its
standard errors leave out the uncertainty of the interaction factors.

The propeller inflow follows from the thrust identity: K_T = T / (rho n^2 D_p^4), J_P from the
open-water curve, ``1 - w_P = J_P n D_p / u`` per run; w_P0 is its mean over the runs at
beta_P = beta - x'_P r' = 0.

The rudder normal force then gives, by non-linear least squares (scipy ``least_squares``) of
``F_N`` on the model ``0.5 rho A_R U_R^2 f_alpha sin(alpha_R)``, epsilon, kappa (when the
propeller loading varies between runs), gamma_R for beta_R < 0 and > 0 (from runs on each side)
and l'_R (from yaw with rudder). F_N depends on f_alpha and epsilon only through f_alpha
epsilon^2, and on gamma_R only through gamma_R / epsilon: scaling (f_alpha, epsilon, gamma_R) by
(1/c^2, c, c) leaves every F_N unchanged, so captive runs with the hull cannot determine f_alpha.
It is taken as given (``[rudder] f_alpha``, e.g. from a rudder open-water test) or, failing that,
from Fujii's formula, and the result says which; the combinations it does determine are reported
too (``combinations``).

References
----------
.. [1] H. Yasukawa, Y. Yoshimura, "Introduction of MMG standard method for ship maneuvering
   predictions", J. Mar. Sci. Technol. 20, 37-52, 2015.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from .._distributions import t_ppf
from .._plain import records, to_plain
from .._repr import Brief
from ..campaign import BETA_DEG_TOLERANCE, Campaign
from ..conventions import (
    PROPELLER_RATE_DEFINITION,
    RUDDER_ANGLE_DEFINITION,
    RUDDER_FORCE_DEFINITION,
    force_scale,
)
from ..errors import FitError, IdentifiabilityError
from ..fit import FitResult, _unidentifiable, design_matrix, fit
from ..formulas import mmg_interaction
from ..models import get_model
from . import mmg

__all__ = ["PARAMETERS", "Parameter", "RudderResult", "estimate", "has_rudder_runs"]

#: The parameters estimated, in the order of the MMG standard method's tables.
PARAMETERS = ("f_alpha", "t_R", "a_H", "x_H", "epsilon", "kappa", "gamma_R_minus",
              "gamma_R_plus", "l_R", "w_P0", "t_P")

_RANK_TOLERANCE = 1e-9      # singular value / largest, unit-norm columns (as captive.fit)
_VARIATION = 1e-6           # relative spread below which a quantity is "the same in every run"


@dataclass(frozen=True)
class Parameter:
    """One estimate: value, standard error and interval (None when it cannot be given)."""

    value: float
    stderr: float | None
    ci_low: float | None
    ci_high: float | None
    runs: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        return to_plain({"value": self.value, "stderr": self.stderr, "ci_low": self.ci_low,
                         "ci_high": self.ci_high, "runs": list(self.runs)})


@dataclass(frozen=True, repr=False)
class RudderResult(Brief):
    """The rudder and propeller parameters of one campaign, and its hull fit.

    Attributes
    ----------
    campaign : str
    parameters : dict of Parameter
        By name (:data:`PARAMETERS`), the ones the runs determine.
    not_determined : dict of str
        ``{name: reason}`` for the others.
    hull : FitResult or None
        The hull part (totals minus rudder and propeller parts) fitted with captive.fit.
    given : dict
        Values used but not estimated: ``{name: {"value", "source"}}`` (f_alpha, x_R, x_P ...).
    combinations : dict of Parameter
        What F_N determines whatever f_alpha is: ``f_alpha*epsilon^2``, ``gamma_R_minus/epsilon``,
        ``gamma_R_plus/epsilon``, and ``c_N`` = x'_R + a_H x'_H.
    propeller : pandas.DataFrame
        Per run with thrust: ``run, beta_P, K_T, J_P, w_P``.
    hull_forces : pandas.DataFrame
        Per run: ``run, X, Y, N`` of the hull [N, N, N m] (totals minus rudder and propeller).
    alpha : float
        1 - confidence level of the intervals.
    notes : tuple of str
    """

    campaign: str
    parameters: dict[str, Parameter]
    not_determined: dict[str, str]
    hull: FitResult | None
    given: dict[str, dict[str, Any]]
    combinations: dict[str, Parameter] = field(default_factory=dict)
    propeller: pd.DataFrame = field(default_factory=pd.DataFrame, repr=False)
    hull_forces: pd.DataFrame = field(default_factory=pd.DataFrame, repr=False)
    alpha: float = 0.05
    notes: tuple[str, ...] = ()

    @property
    def conventions(self) -> dict[str, str]:
        """The conventions of the parameters (and of the hull fit)."""
        base = self.hull.conventions.to_dict() if self.hull is not None else {}
        return {**base, "rudder_angle": RUDDER_ANGLE_DEFINITION,
                "rudder_force": RUDDER_FORCE_DEFINITION,
                "propeller_rate": PROPELLER_RATE_DEFINITION,
                "lengths": "x_H, l_R, x_R, x_P as fractions of L from midship, forward "
                           "positive", "hull_forces": "total fluid force minus the MMG rudder "
                           "and propeller forces X_R, Y_R, N_R, X_P"}

    def table(self) -> pd.DataFrame:
        """One row per parameter of :data:`PARAMETERS`: value, stderr, interval, or why not."""
        rows = []
        for name in PARAMETERS:
            p = self.parameters.get(name)
            if p is not None:
                rows.append({"name": name, "value": p.value, "stderr": p.stderr,
                             "ci_low": p.ci_low, "ci_high": p.ci_high, "n_runs": len(p.runs),
                             "note": ""})
            else:
                rows.append({"name": name, "value": np.nan, "stderr": np.nan, "ci_low": np.nan,
                             "ci_high": np.nan, "n_runs": 0,
                             "note": self.not_determined.get(name, "")})
        return pd.DataFrame(rows)

    def to_dict(self) -> dict[str, Any]:
        """Plain values (NaN as None): the JSON of ``captive rudder``."""
        return to_plain({
            "campaign": self.campaign,
            "parameters": {n: p.to_dict() for n, p in self.parameters.items()},
            "hull": self.hull.to_dict() if self.hull is not None else None,
            "not_determined": dict(self.not_determined),
            "given": self.given,
            "combinations": {n: p.to_dict() for n, p in self.combinations.items()},
            "confidence": 1.0 - self.alpha,
            "conventions": self.conventions,
            "propeller": records(self.propeller),
            "notes": list(self.notes),
        })

    def summary(self) -> str:
        """A plain-text table of the parameters."""
        level = f"{100 * (1 - self.alpha):g} % CI"
        lines = [f"campaign {self.campaign}: MMG rudder and propeller parameters ({level})"]
        for name in PARAMETERS:
            p = self.parameters.get(name)
            if p is None:
                lines.append(f"  {name:<14}not determined: {self.not_determined.get(name, '')}")
                continue
            se = "" if p.stderr is None else f" +- {p.stderr:.3g}"
            ci = ("" if p.ci_low is None else f"  [{p.ci_low:.4g}, {p.ci_high:.4g}]")
            lines.append(f"  {name:<14}{p.value:>10.4f}{se}{ci}  ({len(p.runs)} runs)")
        for name, g in self.given.items():
            lines.append(f"  given {name} = {g['value']:.4g}: {g['source']}")
        lines += [f"  note: {n}" for n in self.notes]
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        return (f"<b>{self.campaign}</b>: MMG rudder and propeller parameters"
                + self.table().to_html(index=False, na_rep=""))


def has_rudder_runs(campaign: Campaign) -> bool:
    """True when the runs carry a rudder angle and a measured rudder force."""
    return campaign.has_column("delta") and any(
        campaign.has_column(c) and np.isfinite(np.asarray(campaign.column(c), dtype=float)).any()
        for c in ("F_N", "Y_R"))


# --- helpers ------------------------------------------------------------------------------

def _interval(value: float, stderr: float | None, df: float, alpha: float,
              runs: Any) -> Parameter:
    runs = tuple(str(r) for r in runs)
    if stderr is None or not math.isfinite(stderr) or not df > 0:
        return Parameter(float(value), None, None, None, runs)
    q = float(t_ppf(1 - alpha / 2, df))
    return Parameter(float(value), float(stderr), float(value - q * stderr),
                     float(value + q * stderr), runs)


def _column(runs: pd.DataFrame, name: str) -> np.ndarray:
    if name not in runs.columns:
        return np.full(len(runs), np.nan)
    return runs[name].to_numpy(dtype=float)


def _normal_force(runs: pd.DataFrame, delta: np.ndarray) -> np.ndarray:
    """F_N per run: measured, or the normal component of the measured X_R, Y_R; NaN if neither."""
    f_n = _column(runs, "F_N")
    from_parts = -(_column(runs, "X_R") * np.sin(delta) + _column(runs, "Y_R") * np.cos(delta))
    return np.where(np.isfinite(f_n), f_n, from_parts)


def _dependent(X: np.ndarray) -> np.ndarray:
    """Columns of X involved in a linear dependence (after scaling to unit norm)."""
    norms = np.linalg.norm(X, axis=0)
    involved = norms == 0
    keep = ~involved
    if keep.any():
        scaled = X[:, keep] / norms[keep]
        _, s, vt = np.linalg.svd(scaled, full_matrices=scaled.shape[0] < scaled.shape[1])
        s_full = np.zeros(int(keep.sum()))
        s_full[: s.size] = s
        null = vt[s_full <= _RANK_TOLERANCE * max(s_full.max(), 1e-300)]
        if null.size:
            idx = np.flatnonzero(keep)[np.any(np.abs(null) > 1e-6, axis=0)]
            involved[idx] = True
    return involved


# --- the estimate --------------------------------------------------------------------------------

def estimate(campaign: Campaign, *, model: str = "mmg_cubic", f_alpha: float | None = None,
             alpha: float = 0.05) -> RudderResult:
    """Estimate the MMG rudder and propeller parameters of a campaign with rudder runs.

    Parameters
    ----------
    campaign : Campaign
        Runs with ``delta`` [deg] and, where measured, ``F_N`` or ``X_R, Y_R`` [N], ``T`` [N]
        and ``n`` [1/s]; ``campaign.rudder`` (``A_R, H_R, x_R``) and ``campaign.propeller``
        (``D_p, x_P, k0, k1, k2``) where the parameters need them.
    model : str
        The hull model form (default the MMG standard method's ``mmg_cubic``).
    f_alpha : float, optional
        The rudder normal-force coefficient to use (the runs cannot determine it); default
        ``[rudder] f_alpha``, else Fujii's formula from A_R and H_R.
    alpha : float
        1 - confidence level of the intervals.

    Returns
    -------
    RudderResult

    Raises
    ------
    FitError
        When the runs carry no rudder angle ``delta``.
    IdentifiabilityError
        When the hull terms of ``model`` cannot be determined by the runs.
    """
    if not 0 < alpha < 1:
        raise FitError(f"alpha must be between 0 and 1, not {alpha!r}")
    runs = campaign.runs
    if "delta" not in runs.columns:
        raise FitError(f"{campaign.name}: the runs carry no rudder angle (column delta [deg]): "
                       "not a campaign with rudder runs")
    L, d, rho = campaign.ship.L, campaign.condition.d_m, campaign.rho
    ids = runs.index.to_numpy()
    U = runs["U"].to_numpy(dtype=float)
    beta = runs["beta"].to_numpy(dtype=float)
    r_prime = runs["r_prime"].to_numpy(dtype=float)
    delta = np.deg2rad(runs["delta"].to_numpy(dtype=float))
    u = U * np.cos(beta)
    scale = force_scale("L*d", rho, L, d, U)
    f_n = _normal_force(runs, delta)
    thrust = _column(runs, "T")
    rate = _column(runs, "n")
    rudder = dict(campaign.rudder or {})
    prop = dict(campaign.propeller or {})

    params: dict[str, Parameter] = {}
    missing: dict[str, str] = {}
    given: dict[str, dict[str, Any]] = {}
    combos: dict[str, Parameter] = {}
    notes: list[str] = []

    has_fn = np.isfinite(f_n)
    has_t = np.isfinite(thrust)
    if not has_fn.any():
        why = ("no rudder force measured: the runs need F_N or X_R, Y_R (the rudder "
               "dynamometer) to separate the rudder from the hull")
        for name in ("t_R", "a_H", "x_H", "epsilon", "kappa", "gamma_R_minus",
                     "gamma_R_plus", "l_R"):
            missing[name] = why
    if "x_R" in rudder:
        given["x_R"] = {"value": rudder["x_R"], "source": "[rudder] x_R (fraction of L)"}

    # --- 1. totals = hull terms + rudder and propeller regressors --------------------------------
    form = get_model(model)
    if form.basis != "v" and model == "mmg_cubic":      # pragma: no cover (guard)
        raise FitError("mmg_cubic must be a v-basis form")
    use = has_fn if has_fn.any() else np.ones(len(runs), dtype=bool)
    with_thrust = use & has_t
    x_runs = with_thrust if with_thrust.any() else use
    if has_t.any() and not with_thrust.any():
        notes.append("no run has both the rudder force and the thrust: t_P not estimated")
    g_y = np.where(has_fn, -f_n * np.cos(delta), 0.0) / scale
    g_x = np.where(has_fn, -f_n * np.sin(delta), 0.0) / scale
    t_prime = np.where(has_t, thrust, 0.0) / scale
    ott_only = not np.any(r_prime[use] != 0)
    coef: dict[str, tuple[float, float, float, np.ndarray]] = {}   # value, se, df, runs mask
    subtract = {"X": np.zeros(len(runs)), "Y": np.zeros(len(runs)), "N": np.zeros(len(runs))}
    for eq, mask in (("X", x_runs), ("Y", use), ("N", use)):
        terms = [t for t in form.terms if t.equation == eq]
        if ott_only:
            terms = [t for t in terms if t.r_order == 0]
        problems = _unidentifiable(terms, beta[mask], r_prime[mask])
        if problems:
            detail = "; ".join(f"{n}: {why}" for n, why in problems.items())
            raise IdentifiabilityError(
                f"{campaign.name}: the runs cannot determine the hull terms "
                f"{', '.join(problems)} of {form.name} ({detail})", terms=tuple(problems))
        hull_cols = design_matrix(terms, beta[mask], r_prime[mask])
        extra: list[tuple[str, np.ndarray]] = []
        if has_fn.any():
            extra.append(("rudder", (g_x if eq == "X" else g_y)[mask]))
        if eq == "X" and with_thrust.any():
            extra.append(("thrust", t_prime[mask]))
        if not extra:
            continue
        design = np.column_stack([hull_cols] + [c for _, c in extra])
        dependent = _dependent(design)[hull_cols.shape[1]:]
        keep = [j for j, bad in enumerate(dependent) if not bad]
        for (what, column), bad in zip(extra, dependent, strict=True):
            if bad:
                missing[_param_of(eq, what)] = _why_dependent(eq, what, column)
        if not keep:
            continue
        cols = np.column_stack([hull_cols] + [extra[j][1] for j in keep])
        y = runs[f"{eq}_prime"].to_numpy(dtype=float)[mask]
        import statsmodels.api as sm

        res = sm.OLS(y, cols).fit()
        df = float(res.df_resid)
        for pos, j in enumerate(keep):
            k = hull_cols.shape[1] + pos
            what, column = extra[j]
            se = float(res.bse[k]) if df > 0 else math.nan
            full_mask = mask.copy()
            full_mask[mask] = column != 0
            coef[f"{eq}:{what}"] = (float(res.params[k]), se, df, full_mask)

    if "Y:rudder" in coef:
        b, se, df, m = coef["Y:rudder"]
        params["a_H"] = _interval(b - 1.0, se, df, alpha, ids[m])
        subtract["Y"] = b * g_y * scale
    if "X:rudder" in coef:
        b, se, df, m = coef["X:rudder"]
        params["t_R"] = _interval(1.0 - b, se, df, alpha, ids[m])
        subtract["X"] = subtract["X"] + b * g_x * scale
    if "X:thrust" in coef:
        b, se, df, m = coef["X:thrust"]
        params["t_P"] = _interval(1.0 - b, se, df, alpha, ids[m])
        subtract["X"] = subtract["X"] + b * t_prime * scale
    elif not has_t.any():
        missing["t_P"] = "no thrust T measured"
        if has_fn.any():
            notes.append("no thrust measured: the hull X' includes the propeller thrust")
    if "N:rudder" in coef:
        b, se, df, m = coef["N:rudder"]
        combos["c_N = x_R + a_H x_H"] = _interval(b, se, df, alpha, ids[m])
        subtract["N"] = b * g_y * scale * L
        if "x_R" not in rudder:
            missing["x_H"] = "needs the rudder position [rudder] x_R"
        elif "a_H" not in params:
            missing["x_H"] = "needs a_H, which the runs do not determine"
        else:
            a_h, se_a = params["a_H"].value, coef["Y:rudder"][1]
            x_h = (b - rudder["x_R"]) / a_h
            if not se_a > 0 or abs(a_h) > 2 * se_a:
                var = se**2 / a_h**2 + (b - rudder["x_R"]) ** 2 * se_a**2 / a_h**4
                params["x_H"] = _interval(x_h, math.sqrt(var), min(df, coef["Y:rudder"][2]),
                                          alpha, ids[m])
            else:
                missing["x_H"] = (f"a_H = {a_h:.3g} is not distinguishable from 0 (stderr "
                                  f"{se_a:.2g}): x_H = (c_N - x_R) / a_H is undetermined")

    # --- 2. hull: totals minus rudder and propeller parts, fitted with captive.fit --------------
    hull_mask = x_runs if "X:thrust" in coef else use
    hull_forces = pd.DataFrame({
        "run": ids, "X": runs["X_H"].to_numpy(dtype=float) - subtract["X"],
        "Y": runs["Y_H"].to_numpy(dtype=float) - subtract["Y"],
        "N": runs["N_H"].to_numpy(dtype=float) - subtract["N"]})[hull_mask]
    hull_runs = runs.loc[hull_mask, ["test", "U", "beta_deg", "r_prime"]].reset_index(drop=True)
    table = pd.concat([hull_forces.reset_index(drop=True)[["run"]], hull_runs,
                       hull_forces.reset_index(drop=True)[["X", "Y", "N"]]], axis=1)
    hull_campaign = Campaign.from_runs(
        table, ship=campaign.ship, condition=campaign.condition, rho=rho,
        name=campaign.name, inertia_corrected=True, source=f"{campaign.name} (hull part)")
    hull = fit(hull_campaign, model=form, alpha=alpha)     # its .omitted names the r' terms

    # --- 3. propeller: thrust identity -> J_P, w_P; w_P0 at beta_P = 0 ---------------------------
    propeller = pd.DataFrame(columns=["run", "beta_P", "K_T", "J_P", "w_P"])
    kt = jp = u_p = np.full(len(runs), np.nan)
    have_curve = all(k in prop for k in ("D_p", "k0", "k1", "k2"))
    if not has_t.any():
        for name in ("w_P0",):
            missing[name] = "no thrust T measured"
    elif not have_curve:
        missing["w_P0"] = ("needs the propeller diameter and open-water curve "
                           "([propeller] D_p, k0, k1, k2)")
    else:
        ok = has_t & (rate > 0)
        D = prop["D_p"]
        kt = np.where(ok, thrust / (rho * np.where(ok, rate, 1.0) ** 2 * D**4), np.nan)
        jp = mmg.advance_ratio_from_thrust(kt, prop["k0"], prop["k1"], prop["k2"])
        bad = ok & ~np.isfinite(jp)
        if bad.any():
            notes.append(f"runs {', '.join(map(str, ids[bad]))}: the thrust is outside the "
                         "open-water K_T(J) curve: left out of the propeller analysis")
        u_p = jp * rate * D
        w_p = 1.0 - u_p / u
        x_p = prop.get("x_P", 0.0)
        beta_p = beta - x_p * r_prime
        if "x_P" in prop:
            given["x_P"] = {"value": x_p, "source": "[propeller] x_P (fraction of L)"}
        valid = np.isfinite(w_p)
        propeller = pd.DataFrame({"run": ids[valid], "beta_P": beta_p[valid],
                                  "K_T": kt[valid], "J_P": jp[valid], "w_P": w_p[valid]})
        straight = valid & (np.abs(np.rad2deg(beta_p)) <= BETA_DEG_TOLERANCE)
        if np.any(r_prime[valid] != 0) and "x_P" not in prop:
            missing["w_P0"] = "needs [propeller] x_P for beta_P = beta - x_P r' of the yaw runs"
        elif not straight.any():
            missing["w_P0"] = ("no run with thrust at beta_P = 0 (a straight run, drift and "
                               "yaw zero)")
        else:
            values = w_p[straight]
            m = values.size
            se_w = float(np.std(values, ddof=1) / math.sqrt(m)) if m > 1 else None
            params["w_P0"] = _interval(float(values.mean()), se_w, m - 1, alpha, ids[straight])
            if m == 1:
                notes.append("w_P0 from one straight run: no standard error")

    # --- 4. rudder normal force: epsilon, kappa, gamma_R, l_R ------------------------------------
    need = [k for k in ("A_R", "H_R") if k not in rudder]
    if has_fn.any():
        if need:
            why = f"needs the rudder particulars [rudder] {', '.join(need)}"
        elif not np.isfinite(u_p).any():
            why = ("needs the propeller inflow u_P = u (1 - w_P), from the thrust T, the "
                   "propeller rate n and the open-water curve ([propeller] D_p, k0, k1, k2)")
        else:
            why = ""
        if why:
            for name in ("epsilon", "kappa", "gamma_R_minus", "gamma_R_plus", "l_R"):
                missing[name] = why
        else:
            fa, source = _f_alpha(f_alpha, rudder)
            given["f_alpha"] = {"value": fa, "source": source}
            missing["f_alpha"] = (
                "F_N depends on f_alpha and epsilon only through f_alpha epsilon^2 (and on "
                "gamma_R through gamma_R/epsilon): captive runs with the hull cannot separate "
                f"them; used f_alpha = {fa:.4g} ({source})")
            _fit_normal_force(
                runs=dict(ids=ids, U=U, beta=beta, r=r_prime, delta=delta, f_n=f_n, kt=kt,
                          jp=jp, u_p=u_p),
                rho=rho, area=rudder["A_R"], eta=prop["D_p"] / rudder["H_R"], f_alpha=fa,
                alpha=alpha, params=params, missing=missing, combos=combos, notes=notes)
    else:
        missing.setdefault("f_alpha", "no rudder force measured")
    for name in PARAMETERS:
        if name not in params and name not in missing:
            missing[name] = "not determined by these runs"
    return RudderResult(campaign=campaign.name, parameters=params,
                        not_determined={n: missing[n] for n in PARAMETERS if n in missing},
                        hull=hull, given=given, combinations=combos, propeller=propeller,
                        hull_forces=hull_forces.reset_index(drop=True), alpha=alpha,
                        notes=tuple(notes))


def _param_of(eq: str, what: str) -> str:
    return {"X:rudder": "t_R", "X:thrust": "t_P", "Y:rudder": "a_H",
            "N:rudder": "x_H"}[f"{eq}:{what}"]


def _why_dependent(eq: str, what: str, column: np.ndarray) -> str:
    if not np.any(column != 0):
        if what == "thrust":
            return "the thrust is zero in every run"
        return ("F_N sin(delta) is zero in every run (no run with the rudder deflected)"
                if eq == "X" else "F_N cos(delta) is zero in every run")
    if what == "thrust":
        return ("the runs cannot separate (1 - t_P) T' from the hull's X' terms: T' does not "
                "vary independently of them (add runs at other speeds or propeller rates)")
    return (f"the runs cannot separate the rudder force from the hull's {eq}' terms (add "
            "rudder-angle runs at several delta)")


def _f_alpha(value: float | None, rudder: Mapping[str, float]) -> tuple[float, str]:
    if value is not None:
        return float(value), "given to captive.rudder.estimate"
    if "f_alpha" in rudder:
        return float(rudder["f_alpha"]), "[rudder] f_alpha of campaign.toml"
    return (mmg_interaction.fujii_normal_force_coefficient(rudder["A_R"], rudder["H_R"]),
            "Fujii's formula from [rudder] A_R, H_R (no [rudder] f_alpha given)")


_NF_NAMES = ("epsilon", "kappa", "gamma_R_minus", "gamma_R_plus", "l_R")
_START = {"epsilon": 1.0, "kappa": 0.5, "gamma_R_minus": 0.5, "gamma_R_plus": 0.5,
          "l_R": -1.0}   # optimiser starting point only, not an estimate


def _fit_normal_force(*, runs: dict[str, np.ndarray], rho: float, area: float, eta: float,
                      f_alpha: float, alpha: float, params: dict[str, Parameter],
                      missing: dict[str, str], combos: dict[str, Parameter],
                      notes: list[str]) -> None:
    """Non-linear least squares of F_N on the MMG rudder model (f_alpha given)."""
    ok = np.isfinite(runs["f_n"]) & np.isfinite(runs["u_p"]) & np.isfinite(runs["kt"])
    sel = {k: v[ok] for k, v in runs.items()}
    ids = sel["ids"]
    if ids.size == 0:
        for name in _NF_NAMES:
            missing[name] = "no run has both the rudder force and the propeller inflow"
        return
    s = np.sqrt(1.0 + 8.0 * sel["kt"] / (np.pi * sel["jp"] ** 2))
    free = list(_NF_NAMES)
    fixed = {"kappa": 0.0, "l_R": 0.0}
    if not np.any(sel["r"] != 0):
        free.remove("l_R")
        missing["l_R"] = ("no run with r' != 0 (yaw with rudder): beta_R = beta - l'_R r' does "
                          "not depend on l'_R")
    if np.ptp(s) <= _VARIATION * np.max(s):
        free.remove("kappa")
        free.remove("epsilon")
        why = ("the propeller loading K_T/J_P^2 is the same in every run: epsilon and kappa "
               "enter u_R only together (add rudder runs at other speeds or propeller rates)")
        missing["kappa"] = missing["epsilon"] = why
        fixed["kappa"] = 0.0            # u_R = c u_P: c is then a free "epsilon"
        free.insert(0, "_c")
    scale = 0.5 * rho * area * sel["U"] ** 2

    def model(theta: np.ndarray) -> np.ndarray:
        v = dict(fixed, **dict(zip(free, theta, strict=True)))
        eps = v.get("epsilon", v.get("_c", 1.0))
        u_r, v_r = mmg.rudder_inflow(sel["U"], sel["beta"], sel["r"], sel["u_p"], sel["kt"],
                                     sel["jp"], epsilon=eps, kappa=v["kappa"], eta=eta,
                                     gamma_minus=v.get("gamma_R_minus", 0.0),
                                     gamma_plus=v.get("gamma_R_plus", 0.0), l_r=v["l_R"])
        return mmg.normal_force(rho, area, f_alpha, u_r, v_r, sel["delta"])

    def residual(theta: np.ndarray) -> np.ndarray:
        return (model(theta) - sel["f_n"]) / scale

    start = np.array([_START.get(n, 1.0) for n in free])
    n_obs, n_par = ids.size, len(free)
    method = "lm" if n_obs >= n_par else "trf"
    from scipy import optimize

    sol = optimize.least_squares(residual, start, method=method, xtol=1e-15, ftol=1e-15,
                                 gtol=1e-15, max_nfev=20000)
    theta = sol.x
    v = dict(fixed, **dict(zip(free, theta, strict=True)))
    beta_r = sel["beta"] - v["l_R"] * sel["r"]
    sides = {"gamma_R_minus": beta_r < 0, "gamma_R_plus": beta_r > 0}
    jac = sol.jac
    dependent = _dependent(jac)
    for j, name in enumerate(free):
        if name in sides and not sides[name].any():
            missing[name] = (f"no run with beta_R {'<' if name.endswith('minus') else '>'} 0 "
                             "(drift or yaw with the rudder on that side)")
            dependent[j] = True
    bad = [n for j, n in enumerate(free) if dependent[j]]
    for name in bad:
        missing.setdefault(name, f"the runs cannot separate {', '.join(bad)}: their effects on "
                                 "F_N are linearly dependent in this test matrix")
    good = [j for j, n in enumerate(free) if not dependent[j]]
    df = n_obs - len(good)
    cov = None
    if good and df > 0:
        sub = jac[:, good]
        s2 = float(np.sum(sol.fun**2)) / df
        try:
            cov = np.linalg.inv(sub.T @ sub) * s2
        except np.linalg.LinAlgError:      # pragma: no cover (rank checked above)
            cov = None
    rms = float(np.sqrt(np.mean(sol.fun**2)))
    notes.append(f"F_N fit: {n_obs} runs, RMS residual {rms:.3g} of 0.5 rho A_R U^2 "
                 f"({'converged' if sol.success else 'not converged: ' + sol.message})")
    ses = {}
    for pos, j in enumerate(good):
        name = free[j]
        se = math.sqrt(cov[pos, pos]) if cov is not None else None
        ses[name] = se
        if name == "_c":
            continue
        who = {"gamma_R_minus": ids[sides["gamma_R_minus"]],
               "gamma_R_plus": ids[sides["gamma_R_plus"]],
               "l_R": ids[sel["r"] != 0]}.get(name, ids)
        params[name] = _interval(theta[j], se, df, alpha, who)
    if "epsilon" in ses:
        eps, se = v["epsilon"], ses["epsilon"]
        combos["f_alpha*epsilon^2"] = _interval(
            f_alpha * eps**2, None if se is None else 2 * f_alpha * abs(eps) * se, df, alpha, ids)
        for name in ("gamma_R_minus", "gamma_R_plus"):
            if name in params:
                combos[f"{name}/epsilon"] = _interval(params[name].value / eps, None, df, alpha,
                                                      params[name].runs)
