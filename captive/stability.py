"""Linear straight-line course stability from fitted or formula derivatives.

See the page Comparisons and course stability of the documentation, docs/stability.rst.

With measured (fluid-force) derivatives in beta form and the paper's signs (N'_r positive)::

    C = Y'_b (N'_r + m' x'_G) + N'_b (Y'_r - m')

C > 0: the bare hull is stable on a straight course. With the levers (fractions of L, forward of
midship positive)::

    l'_b = N'_b / Y'_b                         (drift force)
    l'_r = (N'_r + m' x'_G) / (m' - Y'_r)      (yaw damping over the net centripetal force)

``C = Y'_b (m' - Y'_r)(l'_r - l'_b)``: stable when l'_r > l'_b (for Y'_b > 0, m' > Y'_r). The
derivatives of any model form are brought to this convention by
:func:`captive.formulas.paper_linear_derivatives`.

References
----------
.. [1] S. Inoue, M. Hirano, K. Kijima, "Hydrodynamic derivatives on ship manoeuvring",
   Int. Shipbuilding Progress 28(321), 1981 (section 1: course stability differs markedly
   between even keel and trimmed conditions).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from ._table import Table
from .campaign import Campaign
from .fit import FitResult
from .formulas import REGISTRY, Estimate, estimate_all, paper_linear_derivatives
from .formulas._forces import _linear_term_names

__all__ = ["course_stability", "criterion_interval", "stability_index", "stability_uncertainty"]


def stability_index(Yb: float, Yr: float, Nb: float, Nr: float, mass_prime: float | None,
                    xg_prime: float | None) -> dict[str, Any]:
    """The stability criterion C and the levers l'_b, l'_r.

    Parameters
    ----------
    Yb, Yr, Nb, Nr : float
        Linear derivatives, L*d system, beta form, the paper's signs (``N' = N'_b b - N'_r r'``,
        N'_r > 0), measured (fluid-force) convention.
    mass_prime : float or None
        m' = m / (0.5 rho L^2 d_m).
    xg_prime : float or None
        x'_G = x_G / L, positive forward of midship.

    Returns
    -------
    dict
        ``C``, ``l_b``, ``l_r`` (NaN where m' or x'_G is missing), ``stable`` (True, False, or
        None when C is not finite) and ``verdict`` (``"stable"``, ``"unstable"``,
        ``"neutral"`` or ``"unknown: ..."``).
    """
    l_b = Nb / Yb if Yb != 0 else math.nan
    if mass_prime is None or xg_prime is None:
        missing = " and ".join(n for n, v in (("m'", mass_prime), ("x'_G", xg_prime))
                               if v is None)
        return {"C": math.nan, "l_b": l_b, "l_r": math.nan, "stable": None,
                "verdict": f"unknown: {missing} not given (give the condition's mass and x_G)"}
    damping = Nr + mass_prime * xg_prime
    c = Yb * damping + Nb * (Yr - mass_prime)
    arm = mass_prime - Yr
    l_r = damping / arm if arm != 0 else math.nan
    if not math.isfinite(c):
        return {"C": c, "l_b": l_b, "l_r": l_r, "stable": None,
                "verdict": "unknown: a derivative is missing"}
    verdict = "stable" if c > 0 else "unstable" if c < 0 else "neutral"
    return {"C": c, "l_b": l_b, "l_r": l_r, "stable": c > 0 if c != 0 else None,
            "verdict": verdict}


def criterion_interval(result: FitResult, mass_prime: float | None,
                       xg_prime: float | None) -> dict[str, float]:
    """C of a fit with its standard error, (1 - alpha) interval and P(stable), from the fit's
    covariance.

    C is bilinear in the derivatives, so its gradient by central differences is exact; the
    equations' estimates are independent (each equation is its own regression), so the
    variance is the sum over equations of ``g' Sigma g``, and the degrees of freedom are
    Welch-Satterthwaite's over the equations (GUM G.4). ``P(stable) = P(C > 0)`` from Student's
    t about the fitted C. The precision part only: the Type B sources are in
    :func:`stability_uncertainty` (:func:`captive.uncertainty.uncertainty_budget`).

    Returns
    -------
    dict
        ``C, C_stderr, C_dof, C_low, C_high, p_stable``; NaN where C or its variance is not
        defined (no mass or x_G, or a fit without Y'_r, N'_r).
    """
    from ._distributions import norm_cdf, norm_ppf, t_cdf, t_ppf
    from .fit import _coefficient_data, _covariance_data, _diagnostic_data
    from .uncertainty import welch_satterthwaite

    nan = {"C": math.nan, "C_stderr": math.nan, "C_dof": math.nan, "C_low": math.nan,
           "C_high": math.nan, "p_stable": math.nan}
    data = _coefficient_data(result)      # the fit's plain numbers: no DataFrame made
    params = {str(n): float(v) for n, v in zip(data["name"], data["value"], strict=True)}

    def criterion(values: Mapping[str, float]) -> float:
        d = paper_linear_derivatives(result.form, values)
        return float(stability_index(d["Yb"], d["Yr"], d["Nb"], d["Nr"], mass_prime,
                                     xg_prime)["C"])

    c = criterion(params)
    if not math.isfinite(c):
        return nan
    linear = _linear_term_names(result.form)
    diagnostics = _diagnostic_data(result)
    parts, dofs = [], []
    for eq, (cov_names, cov) in _covariance_data(result).items():
        where = [i for i, n in enumerate(cov_names) if n in params]
        if not where:
            continue
        names = [cov_names[i] for i in where]
        grad = np.zeros(len(names))
        for j, name in enumerate(names):
            if name not in linear:
                continue        # C does not depend on it: C - C below, exactly 0 (C is finite)
            h = max(abs(params[name]) * 1e-3, 1e-6)
            up, down = dict(params), dict(params)
            up[name] += h
            down[name] -= h
            grad[j] = (criterion(up) - criterion(down)) / (2 * h)
        # column-major, as the DataFrame gave it: the product rounds the same to the last bit
        sub = np.asfortranarray(np.asarray(cov, dtype=float)[np.ix_(where, where)])
        var = float(grad @ sub @ grad)
        if var > 0:
            parts.append(math.sqrt(var))
            dofs.append(float(diagnostics[eq]["df_resid"]))
    if not parts:
        return {**nan, "C": c}
    se = math.sqrt(sum(p * p for p in parts))
    dof = welch_satterthwaite(parts, dofs)
    q = float(norm_ppf(1 - result.alpha / 2) if math.isinf(dof)
              else t_ppf(1 - result.alpha / 2, dof))
    p = float(norm_cdf(c / se) if math.isinf(dof) else t_cdf(c / se, dof))
    return {"C": c, "C_stderr": se, "C_dof": dof, "C_low": c - q * se, "C_high": c + q * se,
            "p_stable": p}


def course_stability(campaign: Campaign, fits: Mapping[str, FitResult] | None = None,
                     estimates: Mapping[str, Estimate] | None = None) -> pd.DataFrame:
    """C and the levers from every fit given and every formula set, for one campaign.

    Parameters
    ----------
    campaign : Campaign
        Gives m' (:attr:`Campaign.mass_prime`, needs the condition's mass) and x'_G = x_G / L.
    fits : mapping, optional
        ``{model: FitResult}``; each fit's linear derivatives are used (a fit that left out
        Y'_r, N'_r, e.g. OTT only, gives C = NaN).
    estimates : mapping, optional
        Formula estimates (default: every registered set).

    Returns
    -------
    pandas.DataFrame
        One row a source: ``campaign, source`` (``fit:<model>`` or ``formula:<set>``),
        ``Yb, Yr, Nb, Nr`` (paper's convention), ``mass_prime, xg_prime, C, sign`` (+1, -1, 0 or
        NaN), ``l_b, l_r, stable, verdict`` and, for a fit, C's ``C_stderr, C_low, C_high``
        (its (1 - alpha) interval) and ``p_stable`` (:func:`criterion_interval`; NaN for a
        formula).
    """
    return _course_stability(campaign, fits, estimates).frame()


_STABILITY_COLUMNS = ("campaign", "source", "Yb", "Yr", "Nb", "Nr", "mass_prime", "xg_prime",
                      "C", "sign", "l_b", "l_r", "stable", "verdict", "C_stderr", "C_low",
                      "C_high", "p_stable")


def _course_stability(campaign: Campaign, fits: Mapping[str, FitResult] | None = None,
                      estimates: Mapping[str, Estimate] | None = None) -> Table:
    """:func:`course_stability` as a plain table (the DataFrame made when asked for)."""
    from .fit import _coefficient_data

    m = campaign.mass_prime
    xg = campaign.condition.x_G / campaign.ship.L if campaign.condition.x_G is not None else None
    sources: list[tuple[str, dict[str, float]]] = []
    intervals: dict[str, dict[str, float]] = {}
    for model, result in (fits or {}).items():
        data = _coefficient_data(result)
        params = dict(zip(data["name"], data["value"], strict=True))
        sources.append((f"fit:{model}", paper_linear_derivatives(result.form, params)))
        intervals[f"fit:{model}"] = criterion_interval(result, m, xg)
    for name, est in (estimates if estimates is not None else estimate_all(campaign)).items():
        sources.append((f"formula:{name}",
                        paper_linear_derivatives(REGISTRY[name].model, est.values)))
    rows = []
    for source, d in sources:
        s = stability_index(d["Yb"], d["Yr"], d["Nb"], d["Nr"], m, xg)
        c = s["C"]
        rows.append({"campaign": campaign.name, "source": source, **d,
                     "mass_prime": m if m is not None else math.nan,
                     "xg_prime": xg if xg is not None else math.nan, "C": c,
                     "sign": math.copysign(1.0, c) if math.isfinite(c) and c != 0
                     else (0.0 if c == 0 else math.nan),
                     "l_b": s["l_b"], "l_r": s["l_r"], "stable": s["stable"],
                     "verdict": s["verdict"],
                     **{k: intervals.get(source, {}).get(k, math.nan)
                        for k in ("C_stderr", "C_low", "C_high", "p_stable")}})
    return Table.from_rows(rows, _STABILITY_COLUMNS)


def _stability_uncertainty(budget: Any) -> Table:
    """:func:`stability_uncertainty` as a plain table (the DataFrame made when asked for)."""
    from ._lazy import data_of

    rows = data_of(budget, "coefficients")
    if rows is None:
        return Table.from_frame(stability_uncertainty(budget))
    row = next((r for r in rows if r["name"] == "C"), None)
    if row is None:
        return Table.from_frame(stability_uncertainty(budget))
    out = _stability_row(row)
    return Table({k: [v] for k, v in out.items()}, build=lambda: stability_uncertainty(budget))


def _stability_row(r: Any) -> dict[str, Any]:
    from ._distributions import norm_cdf, t_cdf

    c, uc, dof = float(r["value"]), float(r["u_c"]), float(r["dof_eff"])
    if uc > 0 and math.isfinite(uc):
        z = c / uc
        p = float(norm_cdf(z) if math.isinf(dof) else t_cdf(z, dof))
    else:
        p = 1.0 if c > 0 else 0.0 if c < 0 else 0.5
    if r["low"] > 0:
        verdict = f"stable beyond the expanded uncertainty (P(stable) = {p:.3f})"
    elif r["high"] < 0:
        verdict = f"unstable beyond the expanded uncertainty (P(stable) = {p:.3f})"
    else:
        verdict = f"not decided: C = 0 lies within C -+ U (P(stable) = {p:.3f})"
    return {"C": c, "u_A": float(r["u_A"]), "u_B": float(r["u_B"]), "u_c": uc,
            "dof_eff": dof, "k": float(r["k"]), "U": float(r["U"]),
            "low": float(r["low"]), "high": float(r["high"]), "p_stable": p,
            "verdict": verdict}


def stability_uncertainty(budget: Any) -> pd.DataFrame:
    """C with its combined and expanded uncertainty and the probability that the ship is stable.

    Parameters
    ----------
    budget : captive.uncertainty.UncertaintyBudget
        Its ``C`` row: the criterion from the fitted derivatives, its precision part (the
        fit's covariance through dC/dtheta), its bias part (each source through the whole
        chain, m' and x'_G included).

    Returns
    -------
    pandas.DataFrame
        One row: ``C, u_A, u_B, u_c, dof_eff, k, U, low, high, p_stable`` (``P(C > 0)``, from
        Student's t with the effective degrees of freedom about the fitted C: the
        probability, given the measurement, that the true criterion is positive) and
        ``verdict``. Empty when the budget has no C (a fit without Y'_r, N'_r, or no mass).
    """
    columns = ["C", "u_A", "u_B", "u_c", "dof_eff", "k", "U", "low", "high", "p_stable",
               "verdict"]
    coefs = budget.coefficients
    if "C" not in coefs.index:
        return pd.DataFrame(columns=columns)
    return pd.DataFrame([_stability_row(coefs.loc["C"])], columns=columns)
