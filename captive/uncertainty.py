"""The uncertainty budget of the fitted derivatives, as the ITTC procedures ask (ISO-GUM).

Each derivative's combined standard uncertainty has two parts (ITTC 7.5-02-01-01; GUM 5.1.2):

- the **precision part** (Type A): the regression's standard error of the coefficient, with
  the residual degrees of freedom ``n - p``; with repeat runs (:func:`repeat_runs`) their
  scatter gives the precision limit of a run and a lack-of-fit test of the model form;
- the **bias part** (Type B): the elemental sources given in the campaign's ``[uncertainty]``
  table, each a standard uncertainty with its distribution, propagated to the derivatives.

Sources (``[uncertainty] NAME = {u = ..., distribution = "normal"}``; ``rel`` for a relative
standard uncertainty, ``half_width`` for a uniform or triangular one, ``dof`` for its degrees
of freedom, ``correlation = "systematic"`` or ``"per-run"``):

========================  ==========================================  ========  ===========
name                      what                                        unit      default
========================  ==========================================  ========  ===========
load_X, load_Y, load_N    load-cell calibration (slope: ``rel``;      N, N m    systematic
                          zero: ``u``)
linearity_X, _Y, _N       load-cell non-linearity (calibration SEE)   N, N m    per-run
speed                     carriage speed U                            m/s       systematic
drift_angle               drift-angle setting (alignment)             deg       systematic
yaw_rate                  yaw-rate setting r'                         (r')      systematic
arm_radius                rotating-arm radius R (r' = L / R)          m         systematic
length, draft             model length L, mean draft d_m              m         systematic
mass, x_G                 model mass, centre of gravity               kg, m     systematic
density                   water density rho                           kg/m^3    systematic
pivot                     moment reference (pivot) position           m         systematic
time_base                 time base of the speed measurement (rel)    --        systematic
========================  ==========================================  ========  ===========

A *systematic* source is one error common to every run (a calibration slope, an alignment, a
mis-measured length): it is the bias of the ITTC procedures. A *per-run* source (allowed for the
load channels) is an error independent from run to run, propagated as the ITTC example treats
the calibration's standard error of estimate: a bias of each data point.

**Propagation.** The method used is the law of propagation of uncertainty (GUM 5.1.2) with
sensitivity coefficients found over the whole chain: for each systematic source the delivered
runs are perturbed by plus and minus one standard uncertainty, inertia is removed again, the
forces made non-dimensional again and the model fitted again, and the central difference is
the source's contribution ``c_i u_i``. The per-run sources go through the fit's linear map
``d theta = A d y'`` (exact for OLS and WLS; with the final weights for RLM). The combined
covariance is ``Sigma_A + sum_i g_i g_i^T + A diag(u'^2) A^T`` (``g_i`` the contribution
vector of source i). :func:`monte_carlo` propagates the same sources by drawing them from their
distributions (GUM Supplement 1) through the same chain; ``uncertainty_budget(...,
method="monte-carlo")`` takes the bias covariance from those draws instead, and the tests
check one against the other.

**Combination.** ``u_c^2 = u_A^2 + u_B^2``; effective degrees of freedom by Welch-Satterthwaite
(GUM G.4.1), ``nu_eff = u_c^4 / sum(u_i^4 / nu_i)``; the expanded uncertainty ``U = k u_c``
with ``k = 2`` (ITTC 7.5-02-01-01), raised to Student's ``t_{0.975}(nu_eff)`` where the
degrees of freedom are few (``t > 2`` below ``nu_eff`` of about 60).

References
----------
.. [1] JCGM 100:2008, "Evaluation of measurement data - Guide to the expression of uncertainty
   in measurement" (GUM), sections 4.3 (Type B), 5.1 (propagation), G.4 (Welch-Satterthwaite).
.. [2] JCGM 101:2008, "Propagation of distributions using a Monte Carlo method" (GUM
   Supplement 1).
.. [3] ITTC, "Guide to the Expression of Uncertainty in Experimental Hydrodynamics",
   Recommended Procedures and Guidelines 7.5-02-01-01, 2014.
.. [4] ITTC, "Uncertainty Analysis for Manoeuvring Predictions based on Captive Manoeuvring
   Tests", Recommended Procedures and Guidelines 7.5-02-06-04, 2014.
.. [5] N. R. Draper, H. Smith, "Applied Regression Analysis", 3rd ed., Wiley, 1998, section 2.1
   (pure error and lack of fit).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy import special

from ._distributions import f_sf
from ._lazy import Deferred, defer_fields, deferred
from ._lsq import EquationProblem
from ._memo import tested_levels, tested_speeds
from ._plain import records, to_plain
from ._repr import Brief
from ._warn import warn
from .campaign import BETA_DEG_TOLERANCE, R_PRIME_TOLERANCE, TEST_TYPES, Campaign
from .conventions import force_scale, moment_scale
from .errors import CampaignWarning, UncertaintyError
from .fit import FitResult, fit
from .formulas import paper_linear_derivatives
from .formulas._forces import _linear_term_names

__all__ = ["COVERAGE", "DISTRIBUTIONS", "SOURCES", "MonteCarloResult", "RepeatAnalysis",
           "Source", "UncertaintyBudget", "UncertaintyInputs", "coverage_factor",
           "inputs_from_toml", "monte_carlo", "repeat_runs", "uncertainty_budget",
           "welch_satterthwaite"]

COVERAGE = 0.95
K_DEFAULT = 2.0
#: distribution -> standard uncertainty per unit half-width (GUM 4.3.7, 4.3.9)
DISTRIBUTIONS = {"normal": None, "uniform": 1 / math.sqrt(3), "rectangular": 1 / math.sqrt(3),
                 "triangular": 1 / math.sqrt(6)}
CORRELATIONS = ("systematic", "per-run")

#: name -> (what, unit, default correlation, per-run allowed)
SOURCES: dict[str, tuple[str, str, str, bool]] = {
    "load_X": ("X load-cell calibration", "N", "systematic", True),
    "load_Y": ("Y load-cell calibration", "N", "systematic", True),
    "load_N": ("N load-cell calibration", "N m", "systematic", True),
    "linearity_X": ("X load-cell non-linearity", "N", "per-run", True),
    "linearity_Y": ("Y load-cell non-linearity", "N", "per-run", True),
    "linearity_N": ("N load-cell non-linearity", "N m", "per-run", True),
    "speed": ("carriage speed U", "m/s", "systematic", False),
    "drift_angle": ("drift-angle setting", "deg", "systematic", False),
    "yaw_rate": ("yaw-rate setting r'", "", "systematic", False),
    "arm_radius": ("rotating-arm radius R", "m", "systematic", False),
    "length": ("model length L", "m", "systematic", False),
    "draft": ("mean draft d_m", "m", "systematic", False),
    "mass": ("model mass", "kg", "systematic", False),
    "x_G": ("centre of gravity x_G", "m", "systematic", False),
    "density": ("water density rho", "kg/m^3", "systematic", False),
    "pivot": ("moment reference (pivot) position", "m", "systematic", False),
    "time_base": ("time base of the speed measurement", "", "systematic", False),
}
_RELATIVE_ONLY = ("time_base",)
_ABSOLUTE_ONLY = ("drift_angle", "arm_radius", "pivot", "x_G")
_KEYS = ("u", "rel", "half_width", "rel_half_width", "distribution", "dof", "correlation",
         "note")
_CHANNEL = {"load_X": "X", "load_Y": "Y", "load_N": "N", "linearity_X": "X",
            "linearity_Y": "Y", "linearity_N": "N"}
PRECISION = "precision (regression, Type A)"
PER_RUN_NOTE = "per-run"


# --- inputs ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class Source:
    """One elemental (Type B) uncertainty source.

    Attributes
    ----------
    name : str
        One of :data:`SOURCES`.
    u : float
        Standard uncertainty: absolute in the source's unit, or a fraction when ``relative``.
    relative : bool
    distribution : {"normal", "uniform", "rectangular", "triangular"}
    dof : float
        Degrees of freedom of the estimate of ``u`` (GUM G.4.2); inf when it is taken exact.
    correlation : {"systematic", "per-run"}
    note : str
    """

    name: str
    u: float
    relative: bool = False
    distribution: str = "normal"
    dof: float = math.inf
    correlation: str = "systematic"
    note: str = ""

    @property
    def what(self) -> str:
        return SOURCES[self.name][0]

    @property
    def unit(self) -> str:
        return "relative" if self.relative else SOURCES[self.name][1]

    def draw(self, rng: np.random.Generator, size: Any = None) -> Any:
        """Values of the error with this distribution and standard uncertainty."""
        if self.distribution == "normal":
            return self.u * rng.standard_normal(size)
        if self.distribution in ("uniform", "rectangular"):
            a = self.u * math.sqrt(3)
            return rng.uniform(-a, a, size)
        a = self.u * math.sqrt(6)
        return rng.triangular(-a, 0.0, a, size)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "what": self.what, "u": self.u, "relative": self.relative,
                "unit": self.unit, "distribution": self.distribution,
                "dof": to_plain(self.dof), "correlation": self.correlation, "note": self.note}


@dataclass(frozen=True)
class UncertaintyInputs:
    """The campaign's ``[uncertainty]`` table: its sources, in the order given."""

    sources: tuple[Source, ...] = ()
    origin: str = ""

    def __len__(self) -> int:
        return len(self.sources)

    def to_dict(self) -> dict[str, Any]:
        return {"origin": self.origin, "sources": [s.to_dict() for s in self.sources]}


def _number(value: Any, where: str, *, positive: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise UncertaintyError(f"{where} is {value!r}, not a finite number")
    if positive and not value > 0:
        raise UncertaintyError(f"{where} is {value!r}, must be positive")
    return float(value)


def _source(name: str, spec: Any, where: str) -> Source:
    if isinstance(spec, int | float) and not isinstance(spec, bool):
        spec = {"u": spec}
    if not isinstance(spec, Mapping):
        raise UncertaintyError(f"{where} is {spec!r}: give a standard uncertainty, e.g. "
                               f"{name} = {{u = 0.01, distribution = \"normal\"}}")
    unknown = [k for k in spec if k not in _KEYS]
    if unknown:
        raise UncertaintyError(f"{where}: unknown key {unknown[0]!r} (known: "
                               f"{', '.join(_KEYS)})")
    dist = spec.get("distribution", "normal")
    if dist not in DISTRIBUTIONS:
        raise UncertaintyError(f"{where}: distribution is {dist!r}, not one of "
                               f"{', '.join(DISTRIBUTIONS)}")
    given = [k for k in ("u", "rel", "half_width", "rel_half_width") if k in spec]
    if len(given) != 1:
        raise UncertaintyError(f"{where}: give exactly one of u, rel, half_width, "
                               f"rel_half_width (found {', '.join(given) or 'none'})")
    key = given[0]
    value = _number(spec[key], f"{where} {key}")
    relative = key.startswith("rel")
    if key.endswith("half_width"):
        factor = DISTRIBUTIONS[dist]
        if factor is None:
            raise UncertaintyError(f"{where}: a half-width needs a uniform or triangular "
                                   "distribution (a normal one takes u, its standard deviation)")
        value *= factor
    if relative and name in _ABSOLUTE_ONLY:
        raise UncertaintyError(f"{where}: give {name} as an absolute u [{SOURCES[name][1]}], "
                               "not relative")
    if not relative and name in _RELATIVE_ONLY:
        raise UncertaintyError(f"{where}: give {name} as a relative uncertainty (rel)")
    corr = spec.get("correlation", SOURCES[name][2])
    if corr not in CORRELATIONS:
        raise UncertaintyError(f"{where}: correlation is {corr!r}, not 'systematic' or "
                               "'per-run'")
    if corr == "per-run" and not SOURCES[name][3]:
        raise UncertaintyError(f"{where}: a per-run {name} error is part of the runs' scatter "
                               "(the precision part); only the load channels take "
                               "correlation = 'per-run'")
    dof = _number(spec["dof"], f"{where} dof") if "dof" in spec else math.inf
    note = spec.get("note", "")
    if not isinstance(note, str):
        raise UncertaintyError(f"{where} note is {note!r}, not a string")
    return Source(name=name, u=value, relative=relative, distribution=dist, dof=dof,
                  correlation=corr, note=note)


def inputs_from_toml(meta: Mapping[str, Any], path: str | Path) -> UncertaintyInputs | None:
    """The ``[uncertainty]`` table of a parsed ``campaign.toml`` (None when there is none).

    ``include = "file.toml"`` reads a tank-wide file's ``[uncertainty]`` table first (relative
    to the campaign's folder); the campaign's own entries override it.

    Raises
    ------
    UncertaintyError
        For a malformed source (naming the file and key).

    Warns
    -----
    CampaignWarning
        For an unknown source name (a typo: it would silently count for nothing).
    """
    import tomllib

    section = meta.get("uncertainty")
    if section is None:
        return None
    path = Path(path)
    if not isinstance(section, Mapping):
        raise UncertaintyError(f"{path}: uncertainty must be a table ([uncertainty])")
    entries: dict[str, tuple[Any, str]] = {}
    origin = str(path)
    if "include" in section:
        inc = section["include"]
        if not isinstance(inc, str):
            raise UncertaintyError(f"{path}: [uncertainty] include is {inc!r}, not a path")
        inc_path = path.parent / inc
        try:
            with inc_path.open("rb") as fh:
                included = tomllib.load(fh).get("uncertainty", {})
        except OSError as exc:
            raise UncertaintyError(f"{path}: [uncertainty] include = {inc!r}: {exc}") from None
        except tomllib.TOMLDecodeError as exc:
            raise UncertaintyError(f"{inc_path}: not valid TOML: {exc}") from None
        if not isinstance(included, Mapping):
            raise UncertaintyError(f"{inc_path}: uncertainty must be a table")
        entries.update({k: (v, str(inc_path)) for k, v in included.items() if k != "include"})
        origin = f"{inc_path}, {path}"
    entries.update({k: (v, str(path)) for k, v in section.items() if k != "include"})
    sources = []
    for name, (spec, where) in entries.items():
        if name not in SOURCES:
            warn(f"{where}: unknown uncertainty source [uncertainty] {name} is ignored "
                          f"(known: {', '.join(SOURCES)})", CampaignWarning)
            continue
        sources.append(_source(name, spec, f"{where}: [uncertainty] {name}"))
    return UncertaintyInputs(sources=tuple(sources), origin=origin)


# --- the chain: delivered runs -> inertia removal -> non-dimensional -> fit -------------------

_DELIVERED_DERIVED = ("beta", "X_H", "Y_H", "N_H", "X_prime", "Y_prime", "N_prime")


def _delivered(campaign: Campaign) -> pd.DataFrame:
    cols = [c for c in campaign.runs.columns if c not in _DELIVERED_DERIVED]
    return campaign.runs[cols].reset_index(drop=True)


def _perturbed(campaign: Campaign, base: pd.DataFrame, sources: Mapping[str, Source],
               systematic: Mapping[str, float], per_run: Mapping[str, np.ndarray]) -> Campaign:
    """The campaign as it would be read had each source's error been the given one."""
    t = base.copy()
    ship, cond, rho = campaign.ship, campaign.condition, campaign.rho
    rat = t["r_prime"].to_numpy(dtype=float) != 0

    def scale(col: str, name: str, delta: Any) -> None:
        values = t[col].to_numpy(dtype=float)
        t[col] = values * (1 + delta) if sources[name].relative else values + delta

    for name, delta in list(systematic.items()) + list(per_run.items()):
        if name in _CHANNEL:
            scale(_CHANNEL[name], name, delta)
    if "pivot" in systematic:                      # N about a point off midship by delta
        t["N"] = t["N"].to_numpy(dtype=float) + systematic["pivot"] * t["Y"].to_numpy(float)
    if "speed" in systematic:
        scale("U", "speed", systematic["speed"])
    if "time_base" in systematic:
        t["U"] = t["U"].to_numpy(dtype=float) * (1 + systematic["time_base"])
    if "drift_angle" in systematic:
        t["beta_deg"] = t["beta_deg"].to_numpy(dtype=float) + systematic["drift_angle"]
    r = t["r_prime"].to_numpy(dtype=float).copy()
    if "yaw_rate" in systematic:
        d = systematic["yaw_rate"]
        r[rat] = r[rat] * (1 + d) if sources["yaw_rate"].relative else \
            r[rat] + d * np.sign(r[rat])
    if "arm_radius" in systematic:                 # r' = L / R with |R| off by delta
        r[rat] = np.sign(r[rat]) * ship.L / (ship.L / np.abs(r[rat]) + systematic["arm_radius"])
    if "length" in systematic:
        d = systematic["length"]
        new_l = ship.L * (1 + d) if sources["length"].relative else ship.L + d
        r[rat] = r[rat] * new_l / ship.L           # r' = L / R with R as measured
        ship = replace(ship, L=new_l)
    t["r_prime"] = r
    if "draft" in systematic:
        d = systematic["draft"]
        cond = replace(cond, d_m=cond.d_m * (1 + d) if sources["draft"].relative
                       else cond.d_m + d)
    if "mass" in systematic and cond.mass is not None:
        d = systematic["mass"]
        cond = replace(cond, mass=cond.mass * (1 + d) if sources["mass"].relative
                       else cond.mass + d)
    if "x_G" in systematic and cond.x_G is not None:
        cond = replace(cond, x_G=cond.x_G + systematic["x_G"])
    if "density" in systematic:
        d = systematic["density"]
        rho = rho * (1 + d) if sources["density"].relative else rho + d
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Campaign.from_runs(t, ship=ship, condition=cond, rho=rho, name=campaign.name,
                                  inertia_corrected=campaign.inertia_corrected,
                                  rig_mass=campaign.rig_mass)


def _estimated(result: FitResult) -> list[str]:
    from .fit import _coefficient_data

    data = _coefficient_data(result)
    return [str(n) for n, fixed in zip(data["name"], data["fixed"], strict=True)
            if not bool(fixed)]


def _params(result: FitResult) -> dict[str, float]:
    """``result.params.to_dict()``, from the fit's plain columns."""
    from .fit import _coefficient_data

    data = _coefficient_data(result)
    return {str(n): float(v) for n, v in zip(data["name"], data["value"], strict=True)}


class _Chain:
    """Refits a campaign the way ``result`` was fitted; returns the estimates and C."""

    def __init__(self, result: FitResult, campaign: Campaign):
        if result.__dict__.get("residuals") is None or not result.problems:
            raise UncertaintyError(f"{result.campaign}: the budget needs a result fitted to "
                                   f"runs ({result.method} was not)")
        self.result, self.campaign = result, campaign
        self.names = _estimated(result)
        self._base: pd.DataFrame | None = None
        self.sources = {s.name: s for s in (campaign.uncertainty.sources
                                            if campaign.uncertainty else ())}

    @property
    def base(self) -> pd.DataFrame:
        """The delivered runs (made when a source perturbs them)."""
        if self._base is None:
            self._base = _delivered(self.campaign)
        return self._base

    def quantities(self, c: Campaign, params: Mapping[str, float]) -> np.ndarray:
        return np.array([float(params[n]) for n in self.names] + [_criterion(
            self.result, params, c)])

    def __call__(self, systematic: Mapping[str, float],
                 per_run: Mapping[str, np.ndarray] | None = None) -> np.ndarray:
        r = self.result
        c = _perturbed(self.campaign, self.base, self.sources, systematic, per_run or {})
        refit = fit(c, r.form, terms=self.names, method=r.method, staged=r.staged,
                    fixed=r.fixed, robust_norm=r.robust_norm or "huber", alpha=r.alpha)
        return self.quantities(c, refit.params.to_dict())


def _criterion(result: FitResult, params: Mapping[str, float], campaign: Campaign) -> float:
    return _criterion_of(result.form, params, *_mass_and_lever(campaign))


def _mass_and_lever(campaign: Campaign) -> tuple[float | None, float | None]:
    """m' and x'_G = x_G / L (None where not given)."""
    c = campaign.condition
    return campaign.mass_prime, (c.x_G / campaign.ship.L if c.x_G is not None else None)


def _criterion_of(form: Any, params: Mapping[str, float], m: float | None,
                  xg: float | None) -> float:
    """C of a form's coefficients ``params`` (NaN without the four linear derivatives)."""
    from .stability import stability_index

    d = paper_linear_derivatives(form, params)
    if not all(math.isfinite(d[k]) for k in ("Yb", "Yr", "Nb", "Nr")):
        return math.nan
    return float(stability_index(d["Yb"], d["Yr"], d["Nb"], d["Nr"], m, xg)["C"])


def _response_map(problem: EquationProblem) -> np.ndarray:
    """The linear map A of the fit, ``theta = A y`` (p x n), stage by stage, fixed weights."""
    n, p = problem.X.shape
    A = np.zeros((p, n))
    done: list[int] = []
    for cols, rows in problem.stages:
        cols = np.asarray(cols, dtype=int)
        if cols.size == 0:
            continue
        idx = np.flatnonzero(np.asarray(rows, dtype=bool))
        Xs = problem.X[np.ix_(idx, cols)]
        w = problem.weights[idx]
        G = Xs.T @ (w[:, None] * Xs)
        E = np.zeros((idx.size, n))
        E[np.arange(idx.size), idx] = 1.0
        if done:
            E = E - problem.X[np.ix_(idx, np.asarray(done))] @ A[done]
        A[cols] = np.linalg.solve(G, Xs.T @ (w[:, None] * E))
        done.extend(cols.tolist())
    return A


# --- combination -------------------------------------------------------------------------

def welch_satterthwaite(contributions: Any, dofs: Any) -> float:
    """Effective degrees of freedom ``u_c^4 / sum(u_i^4 / nu_i)`` (GUM G.4.1, eq G.2b)."""
    u = np.asarray(contributions, dtype=float)
    nu = np.asarray(dofs, dtype=float)
    return _welch_satterthwaite_rows(u.reshape(1, -1), nu.reshape(1, -1))[0]


def _welch_satterthwaite_rows(u: np.ndarray, nu: np.ndarray) -> list[float]:
    """:func:`welch_satterthwaite` of each row of ``u`` (contributions) and ``nu``, in one
    pass: the same numbers as row by row (each row summed on its own)."""
    uc2 = np.sum(u**2, axis=1).tolist()
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(np.isinf(nu) | (u == 0), 0.0, u**4 / nu)
    denoms = np.sum(terms, axis=1).tolist()
    return [math.inf if denom == 0 else c2**2 / denom for c2, denom in zip(uc2, denoms,
                                                                            strict=True)]


@lru_cache(maxsize=4096)       # a pure function of two numbers, asked the same ones often
def coverage_factor(dof: float, coverage: float = COVERAGE) -> float:
    """k = 2 (ITTC, GUM 6.3.3), raised to Student's t for few degrees of freedom.

    ``k = max(2, t_{(1+p)/2}(nu))`` for a 95 % coverage; for another coverage, ``t`` (the
    normal quantile for infinite degrees of freedom).
    """
    t = float(special.ndtri(0.5 + coverage / 2)) if math.isinf(dof) else float(
        special.stdtrit(dof, 0.5 + coverage / 2))
    return max(K_DEFAULT, t) if abs(coverage - COVERAGE) < 1e-12 else t


# --- repeat runs ---------------------------------------------------------------------------

@dataclass(frozen=True, repr=False)
class RepeatAnalysis(Brief):
    """Runs repeated at one setting: their scatter and the lack-of-fit test of the model form.

    Attributes
    ----------
    groups : pandas.DataFrame
        One row a setting run more than once: ``setting, test, U, beta_deg, r_prime, n,
        runs`` and per equation ``<eq>_mean, <eq>_sd`` of the non-dimensional force.
    pure_error : pandas.DataFrame
        Per equation: ``s_pe`` (pooled standard deviation of a run about its setting's mean),
        ``dof_pe``, ``precision_limit`` (``k s_pe``, k as for the expanded uncertainty),
        ``ss_pe, ss_lof, dof_lof, F, p_value`` (lack of fit against pure error) and
        ``verdict``.
    has_repeats : bool
    notes : tuple of str
    """

    groups: pd.DataFrame
    pure_error: pd.DataFrame
    has_repeats: bool
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {"has_repeats": self.has_repeats, "groups": records(self.groups),
                "pure_error": records(self.pure_error.reset_index(names="equation")),
                "notes": list(self.notes)}


def setting_ids(campaign: Campaign) -> np.ndarray:
    """An integer per run, equal for runs at the same setting (test, U, beta, r'), numbered in
    the order the settings first appear."""
    column = campaign.column
    parts = [_test_codes(column("test")),
             _codes(np.round(tested_speeds(campaign), 9)),
             _codes(np.round(tested_levels(campaign, "beta_deg", BETA_DEG_TOLERANCE), 9)),
             _codes(np.round(tested_levels(campaign, "r_prime", R_PRIME_TOLERANCE), 9))]
    combined = np.zeros(campaign.n_runs, dtype=np.int64)
    for codes in parts:
        combined = combined * (int(codes.max()) + 1) + codes
    return _first_seen_codes(combined)


def _codes(values: np.ndarray) -> np.ndarray:
    """Codes 0 ... m-1 of the m distinct values (in any order: only equality counts);
    ``pandas.factorize`` for text, by a sort for numbers (fewer calls for short columns)."""
    values = np.asarray(values)
    if values.dtype.kind not in "fiub":
        return pd.factorize(values)[0]
    return np.unique(values, return_inverse=True)[1].reshape(-1)


def _test_codes(tests: np.ndarray) -> np.ndarray:
    """Codes of the runs' test types: the type's place in ``TEST_TYPES`` (a comparison a
    type), :func:`_codes` for any other text."""
    codes = np.full(len(tests), -1, dtype=np.int64)
    for k, test in enumerate(TEST_TYPES):
        codes[tests == test] = k
    return codes if codes.min(initial=0) >= 0 else _codes(tests)


def _first_seen_codes(values: np.ndarray) -> np.ndarray:
    """``pandas.factorize(values)[0]`` of integers: codes numbered in the order the values
    first appear."""
    _, first, inverse = np.unique(values, return_index=True, return_inverse=True)
    rank = np.empty(first.size, dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(first.size)
    return rank[inverse.reshape(-1)]


_PRIME = {"X": "X_prime", "Y": "Y_prime", "N": "N_prime"}


def repeat_runs(result: FitResult, campaign: Campaign, *, alpha: float = 0.05) -> RepeatAnalysis:
    """Recognise repeat runs; their scatter and the pure-error / lack-of-fit test per equation.

    Runs at one setting are those of one test type whose speeds lie within 2 %, drift angles
    within 0.5 deg and r' within 0.02 of each other. With ``e`` the fit's residuals and ``w``
    its weights, the pure-error sum of squares is ``SS_pe = sum_g sum_i w_i (e_i - ebar_g)^2``
    (``ebar_g`` the weighted mean in setting g) with ``n - m`` degrees of freedom (m settings);
    the lack of fit ``SS_lof = SS_res - SS_pe`` with ``m - p``; ``F = (SS_lof / (m - p)) /
    (SS_pe / (n - m))`` against F(m - p, n - m) (Draper & Smith 1998, section 2.1).
    """
    from .fit import _diagnostic_data, _residual_data

    residuals = _residual_data(result)
    if residuals is None:
        raise UncertaintyError(f"{result.campaign}: repeat runs need a result fitted to runs")
    diagnostics = _diagnostic_data(result)
    ids = setting_ids(campaign)
    counts = np.bincount(ids)
    rep = counts[ids] > 1
    eqs = list(diagnostics)
    group_cols = ["setting", "test", "U", "beta_deg", "r_prime", "n", "runs"] + [
        f"{eq}_{s}" for eq in eqs for s in ("mean", "sd")]
    n_groups = 0
    if rep.any():
        gid, first = np.unique(ids[rep], return_index=True)
        n_groups = int(gid.size)
        codes = np.searchsorted(gid, ids[rep])
        n_g = counts[gid]
        run_ids = np.asarray(campaign.column("run"))[rep]
        if run_ids.dtype.kind != "O":          # (a campaign's ids are its own Python strings:
            run_ids = run_ids.astype(str)       # joined as they are, none made again)
        cols: dict[str, Any] = {
            "setting": gid, "test": np.asarray(campaign.column("test"))[rep][first],
            **{c: np.bincount(codes, np.asarray(campaign.column(c), dtype=float)[rep]) / n_g
               for c in ("U", "beta_deg", "r_prime")},
            "n": n_g, "runs": _joined_by_group(run_ids, codes, gid.size)}
        for eq in eqs:
            y = np.asarray(campaign.column(_PRIME[eq]), dtype=float)[rep]
            mean = np.bincount(codes, y) / n_g
            cols[f"{eq}_mean"] = mean
            cols[f"{eq}_sd"] = np.sqrt(np.bincount(codes, (y - mean[codes]) ** 2) / (n_g - 1))
        groups = Deferred(lambda: pd.DataFrame(cols, columns=group_cols)[group_cols],
                          {c: cols[c] for c in group_cols})
    else:
        groups = Deferred(lambda: pd.DataFrame(columns=group_cols),
                          {c: [] for c in group_cols})
    pe_rows = {}
    notes: list[str] = []
    for eq in eqs:
        resid = np.asarray(residuals[f"{eq}_resid"], dtype=float)
        w = np.asarray(residuals[f"{eq}_weight"], dtype=float)
        used = w > 0
        # the settings of the runs fitted, coded 0 ... m-1 (every run: the ids as they are)
        gi = ids if used.all() else _first_seen_codes(ids[used])
        e, wu = resid[used], w[used]
        ss_res = float(np.sum(wu * e**2))
        sw = np.bincount(gi, weights=wu)
        mean = np.bincount(gi, weights=wu * e) / sw
        ss_pe = float(np.sum(wu * (e - mean[gi]) ** 2))
        n, m, p = int(used.sum()), int(sw.size), int(diagnostics[eq]["p"])
        dof_pe, dof_lof = n - m, m - p
        row = {"n": n, "settings": m, "p": p, "ss_res": ss_res, "ss_pe": ss_pe,
               "dof_pe": dof_pe, "ss_lof": ss_res - ss_pe, "dof_lof": dof_lof,
               "s_pe": math.nan, "precision_limit": math.nan, "F": math.nan,
               "p_value": math.nan, "verdict": "no repeat runs"}
        if dof_pe > 0:
            s_pe = math.sqrt(ss_pe / dof_pe)
            row.update(s_pe=s_pe, precision_limit=coverage_factor(dof_pe) * s_pe)
            if dof_lof > 0 and ss_pe > 0:
                F = (max(ss_res - ss_pe, 0.0) / dof_lof) / (ss_pe / dof_pe)
                pv = float(f_sf(F, dof_lof, dof_pe))
                row.update(F=F, p_value=pv,
                           verdict=("lack of fit: the model form misses a systematic part "
                                    f"(p = {pv:.3g} < {alpha:g})") if pv < alpha else
                           f"no lack of fit shown (p = {pv:.3g})")
            else:
                row["verdict"] = ("no lack-of-fit test: as many parameters as settings"
                                  if dof_lof <= 0 else "no lack-of-fit test: no scatter")
        pe_rows[eq] = row
    pure = Deferred(lambda: pd.DataFrame.from_dict(pe_rows, orient="index"), pe_rows)
    has = bool(rep.any())
    if not has:
        notes.append("no repeat runs: the precision rests on the regression residuals alone "
                     "(no pure-error estimate, no lack-of-fit test)")
    else:
        notes.append(f"{int(rep.sum())} runs at {n_groups} repeated settings: the precision "
                     "limit of a run is k s_pe; the regression standard errors stay the "
                     "precision part of the derivatives")
    return RepeatAnalysis(groups=groups, pure_error=pure, has_repeats=has, notes=tuple(notes))


# the tables are made when first read: a report needs only their plain data
defer_fields(RepeatAnalysis, ("groups", "pure_error"))


def _joined_by_group(ids: np.ndarray, codes: np.ndarray, n_groups: int) -> list[str]:
    """The ids of each group (in their order), joined by ``;``: one sort, not a pass a group."""
    order = np.argsort(codes, kind="stable")
    bounds = np.searchsorted(codes[order], np.arange(n_groups + 1)).tolist()
    ordered = ids[order].tolist()          # Python strings: joined without numpy's per item
    return [";".join(ordered[bounds[k]:bounds[k + 1]]) for k in range(n_groups)]


# --- Monte-Carlo ---------------------------------------------------------------------------

@dataclass(frozen=True, repr=False)
class MonteCarloResult(Brief):
    """Draws of the bias sources through the whole chain.

    Attributes
    ----------
    samples : pandas.DataFrame
        One row a draw; a column per estimated coefficient and ``C`` (stability criterion).
    n_failed : int
        Draws whose refit failed (left out).
    seed : int or None
    """

    samples: pd.DataFrame
    n_failed: int = 0
    seed: int | None = None

    @property
    def std(self) -> pd.Series:
        return self.samples.std(ddof=1)

    @property
    def covariance(self) -> pd.DataFrame:
        return self.samples.cov()


def monte_carlo(result: FitResult, campaign: Campaign, n_draws: int = 1000, *,
                seed: int | None = None, progress: bool = True) -> MonteCarloResult:
    """Propagate the campaign's ``[uncertainty]`` sources by drawing them (GUM Supplement 1).

    Each draw takes every systematic source once and every per-run source once per run from
    its distribution, applies them to the delivered runs, removes inertia, makes the forces
    non-dimensional and refits the model as ``result`` was fitted.

    Parameters
    ----------
    progress : bool
        A progress bar (tqdm.auto: in a notebook, or a terminal); False: none.
    """
    from ._progress import progress_bar

    if n_draws < 2:
        raise UncertaintyError(f"n_draws must be at least 2, not {n_draws!r}")
    chain = _Chain(result, campaign)
    rng = np.random.default_rng(seed)
    n = len(chain.base)
    rows, failed = [], 0
    from .errors import CaptiveError

    bar = progress_bar(n_draws, desc="Monte-Carlo", unit="draw", enabled=progress)
    for _ in range(n_draws):
        bar.update(1)
        sys_d = {s.name: float(s.draw(rng)) for s in chain.sources.values()
                 if s.correlation == "systematic"}
        run_d = {s.name: s.draw(rng, n) for s in chain.sources.values()
                 if s.correlation == "per-run"}
        try:
            rows.append(chain(sys_d, run_d))
        except (CaptiveError, np.linalg.LinAlgError):
            failed += 1
    bar.close()
    samples = pd.DataFrame(rows, columns=chain.names + ["C"])
    return MonteCarloResult(samples=samples, n_failed=failed, seed=seed)


# --- the budget ----------------------------------------------------------------------------

@dataclass(frozen=True, repr=False)
class UncertaintyBudget(Brief):
    """Each derivative's combined and expanded uncertainty, and each source's share.

    Attributes
    ----------
    campaign, model : str
    method : {"sensitivity", "monte-carlo"}
        How the bias part was propagated.
    sources : tuple of Source
    coefficients : pandas.DataFrame
        Index: coefficient (estimated terms) and ``C`` (the course-stability criterion, when
        determinable). Columns ``equation, value, u_A, dof_A, u_B, u_c, dof_eff, k, U, low,
        high`` (``value -+ U``) and ``u_B_sensitivity`` (the sensitivity method's u_B, kept
        in both methods).
    budget : pandas.DataFrame
        Long table, one row a quantity and source: ``name, source, what, distribution,
        correlation, u_source, unit, sensitivity`` (c_i, per unit of u_source),
        ``contribution`` (``|c_i u_i|``), ``dof``, ``share`` (of u_c^2; the shares of a quantity
        sum to 1).
    covariance : dict of DataFrame
        The combined covariance ``Sigma_A + Sigma_B`` of the estimated coefficients, per
        equation (index and columns: coefficient names). For the manoeuvre figures.
    covariance_all : DataFrame
        The combined covariance of all estimated coefficients together (the bias part
        correlates the equations: a density error moves Y and N terms together).
    covariance_A, covariance_B : DataFrame
        Its precision and bias parts.
    repeats : RepeatAnalysis
    monte_carlo : MonteCarloResult or None
        The draws, with ``method="monte-carlo"``.
    coverage : float
    notes : tuple of str
    """

    campaign: str
    model: str
    method: str
    sources: tuple[Source, ...]
    coefficients: pd.DataFrame
    budget: pd.DataFrame
    covariance: dict[str, pd.DataFrame]
    covariance_all: pd.DataFrame
    covariance_A: pd.DataFrame
    covariance_B: pd.DataFrame
    repeats: RepeatAnalysis
    monte_carlo: MonteCarloResult | None = field(default=None, repr=False)
    coverage: float = COVERAGE
    notes: tuple[str, ...] = ()

    @property
    def expanded(self) -> pd.Series:
        """U per quantity."""
        return self.coefficients["U"]

    def to_dict(self) -> dict[str, Any]:
        """Plain values (json.dumps works; NaN and inf as null)."""
        return {"campaign": self.campaign, "model": self.model, "method": self.method,
                "coverage": self.coverage, "sources": [s.to_dict() for s in self.sources],
                "expanded": records(self.coefficients.reset_index(names="name")),
                "budget": records(self.budget),
                "covariance": {eq: {"names": list(c.index), "matrix": to_plain(
                    c.to_numpy().tolist())} for eq, c in self.covariance.items()},
                "repeats": self.repeats.to_dict(), "notes": list(self.notes)}

    def summary(self) -> str:
        """The expanded uncertainties and the largest source of each, as text."""
        lines = [f"{self.campaign}: model {self.model}, uncertainty by {self.method}, "
                 f"{100 * self.coverage:g} % coverage",
                 f"{'name':<6}{'value':>11}{'u_A':>10}{'u_B':>10}{'u_c':>10}{'nu_eff':>8}"
                 f"{'k':>6}{'U':>10}  largest source"]
        for name, r in self.coefficients.iterrows():
            rows = self.budget[self.budget["name"] == name]
            top = rows.loc[rows["share"].idxmax()] if len(rows) and rows["share"].notna().any() \
                else None
            top_text = f"{top['source']} ({100 * top['share']:.0f} %)" if top is not None else ""
            dof = "inf" if math.isinf(r["dof_eff"]) else f"{r['dof_eff']:.0f}"
            lines.append(f"{name:<6}{r['value']:>11.5f}{r['u_A']:>10.5f}{r['u_B']:>10.5f}"
                         f"{r['u_c']:>10.5f}{dof:>8}{r['k']:>6.2f}{r['U']:>10.5f}  {top_text}")
        lines.extend(f"note: {n}" for n in self.notes + self.repeats.notes)
        return "\n".join(lines)


def _dofs_of(result: FitResult, names: list[str]) -> list[float]:
    """The residual degrees of freedom of each coefficient's equation (NaN where none)."""
    from .fit import _coefficient_data, _diagnostic_data

    data = _coefficient_data(result)
    equation_of = dict(zip(data["name"], data["equation"], strict=True))
    diagnostics = _diagnostic_data(result)
    dofs = {eq: float(diagnostics[eq]["df_resid"]) for eq in diagnostics}
    return [dof if dof > 0 else math.nan for dof in (dofs[str(equation_of[n])] for n in names)]


def uncertainty_budget(result: FitResult, campaign: Campaign, *, method: str = "sensitivity",
                       n_draws: int = 1000, seed: int | None = None, progress: bool = True,
                       coverage: float = COVERAGE) -> UncertaintyBudget:
    """The uncertainty budget of a fit: precision and bias parts, combined and expanded.

    Parameters
    ----------
    result : FitResult
        A fit of ``campaign`` (any method; staged and fixed coefficients as fitted).
    campaign : Campaign
        Its ``uncertainty`` (the ``[uncertainty]`` table) gives the bias sources; without one
        the budget holds the precision part alone, and says so.
    method : {"sensitivity", "monte-carlo"}
        Propagate the bias sources by sensitivity coefficients over the whole chain (the
        default), or by ``n_draws`` Monte-Carlo draws through it.
    coverage : float
        Coverage probability of the expanded uncertainty (0.95: ``k = max(2, t)``).

    Returns
    -------
    UncertaintyBudget

    Raises
    ------
    UncertaintyError
        For an unknown method, or a result not fitted to runs.
    """
    if method not in ("sensitivity", "monte-carlo"):
        raise UncertaintyError(f"unknown method {method!r}; use 'sensitivity' or "
                               "'monte-carlo'")
    if not 0 < coverage < 1:
        raise UncertaintyError(f"coverage must be between 0 and 1, not {coverage!r}")
    from .fit import _coefficient_data, _covariance_data

    chain = _Chain(result, campaign)
    names = chain.names
    quantities = names + ["C"]
    params = _params(result)
    q0 = chain.quantities(campaign, params)
    p = len(names)
    notes: list[str] = []
    covs = _covariance_data(result)
    data = _coefficient_data(result)
    equation_of = dict(zip(data["name"], data["equation"], strict=True))

    # precision part: the fit's covariance, equation blocks
    cov_a = np.zeros((p, p))
    position = {n: i for i, n in enumerate(names)}
    for cov_names, cov in covs.values():
        sel = [k for k, n in enumerate(cov_names) if n in position]
        idx = [position[cov_names[k]] for k in sel]
        if not sel:
            continue
        if sel == list(range(len(cov_names))) and idx == list(range(idx[0], idx[0] + len(idx))):
            cov_a[idx[0]:idx[0] + len(idx), idx[0]:idx[0] + len(idx)] = cov   # a block as it is
        else:
            cov_a[np.ix_(idx, idx)] = cov[np.ix_(sel, sel)]
    grad_c = _criterion_gradient(chain, campaign, result, np.sqrt(np.diag(cov_a)), params)
    u_a = np.append(np.sqrt(np.diag(cov_a)),
                    math.sqrt(max(float(grad_c @ cov_a @ grad_c), 0.0))
                    if np.isfinite(grad_c).all() else math.nan)
    dof_a = np.array(_dofs_of(result, names) + [_dof_c(result, grad_c, cov_a)])

    # bias part, source by source
    contrib: dict[str, np.ndarray] = {}
    cov_b = np.zeros((p, p))
    var_c_b = 0.0
    sensitivity_per_unit: dict[str, np.ndarray] = {}
    for s in chain.sources.values():
        if s.correlation == "systematic":
            up, down = chain({s.name: s.u}), chain({s.name: -s.u})
            g = (up - down) / 2.0
            contrib[s.name] = np.abs(g)
            sensitivity_per_unit[s.name] = g / s.u
            cov_b += np.outer(g[:p], g[:p])
            var_c_b += g[p] ** 2 if math.isfinite(g[p]) else math.nan
        else:
            cov_s = _per_run_covariance(result, campaign, s, names)
            cov_b += cov_s
            u_s = np.sqrt(np.diag(cov_s))
            var_cs = float(grad_c @ cov_s @ grad_c) if np.isfinite(grad_c).all() else math.nan
            contrib[s.name] = np.append(u_s, math.sqrt(max(var_cs, 0.0))
                                        if math.isfinite(var_cs) else math.nan)
            sensitivity_per_unit[s.name] = contrib[s.name] / s.u
            var_c_b += var_cs
    u_b_sens = np.append(np.sqrt(np.diag(cov_b)), math.sqrt(var_c_b)
                         if math.isfinite(var_c_b) else math.nan)
    mc = None
    u_b = u_b_sens
    if method == "monte-carlo" and chain.sources:
        mc = monte_carlo(result, campaign, n_draws, seed=seed, progress=progress)
        cov_b = mc.samples[names].cov().to_numpy()
        u_b = mc.samples[quantities].std(ddof=1).to_numpy()
        notes.append(f"bias part from {len(mc.samples)} Monte-Carlo draws through the whole "
                     "chain; the shares from the sensitivity coefficients")
    if not chain.sources:
        notes.append("no [uncertainty] sources given: the expanded uncertainty rests on the "
                     "precision part (regression) alone; the bias part is not assessed")
    if result.method == "rlm":
        notes.append("robust fit: the per-run sources use the fit's final robust weights")

    rows, budget_rows = [], []
    all_parts, parts_ws = [], []
    for j in range(len(quantities)):
        ua, ub = float(u_a[j]), float(u_b[j])
        parts = [(PRECISION, ua, dof_a[j])] + [
            (s.name, float(contrib[s.name][j]), s.dof) for s in chain.sources.values()]
        all_parts.append(parts)
        if method == "monte-carlo" and chain.sources:      # WS on the sensitivity parts, scaled
            parts_ws.append([(PRECISION, ua, dof_a[j]),
                             ("bias", ub, _bias_dof(chain, contrib, j))])
        else:
            parts_ws.append(parts)
    # every quantity's Welch-Satterthwaite at once (a quantity's parts are a row)
    dofs_ws = _welch_satterthwaite_rows(
        np.array([[x[1] for x in parts] for parts in parts_ws], dtype=float),
        np.array([[x[2] if math.isfinite(x[2]) else math.inf for x in parts]
                  for parts in parts_ws], dtype=float))
    for j, name in enumerate(quantities):
        ua, ub = float(u_a[j]), float(u_b[j])
        parts = all_parts[j]
        uc = math.sqrt(ua**2 + ub**2) if math.isfinite(ua) and math.isfinite(ub) else math.nan
        dof_eff = dofs_ws[j] if math.isfinite(uc) else math.nan
        k = math.nan if math.isnan(dof_eff) else coverage_factor(dof_eff, coverage)
        value = float(q0[j])
        U = k * uc
        rows.append({"name": name, "equation": (str(equation_of[name])
                                                if name != "C" else "Y,N"),
                     "value": value, "u_A": ua, "dof_A": float(dof_a[j]), "u_B": ub, "u_c": uc,
                     "dof_eff": dof_eff, "k": k, "U": U, "low": value - U, "high": value + U,
                     "u_B_sensitivity": float(u_b_sens[j])})
        total = sum(x[1] ** 2 for x in parts)
        for src, u_i, nu_i in parts:
            s = chain.sources.get(src)
            budget_rows.append({
                "name": name, "source": src, "what": s.what if s else "regression scatter",
                "distribution": s.distribution if s else "t",
                "correlation": s.correlation if s else "",
                "u_source": s.u if s else math.nan, "unit": s.unit if s else "",
                "sensitivity": float(sensitivity_per_unit[src][j]) if s else math.nan,
                "contribution": u_i, "dof": nu_i,
                "share": u_i**2 / total if total > 0 and math.isfinite(total) else math.nan})
    with_c = math.isfinite(float(rows[-1]["value"]))   # type: ignore[arg-type]  # C's row
    if not with_c:
        notes.append("course-stability criterion C not in the budget (needs Yb, Yr, Nb, Nr, "
                     "the mass and x_G)")
    kept = [r for r in rows if with_c or r["name"] != "C"]
    kept_names = {r["name"] for r in kept}
    kept_budget = [r for r in budget_rows if r["name"] in kept_names]

    def coefficients() -> pd.DataFrame:
        table = pd.DataFrame(rows).set_index("name").rename_axis(None)
        return table if with_c else table.drop(index="C")

    def budget() -> pd.DataFrame:
        table = pd.DataFrame(budget_rows)
        return table[table["name"].isin(kept_names)].reset_index(drop=True)

    cov_total = cov_a + cov_b

    def covariance() -> dict[str, pd.DataFrame]:
        out = {}
        for eq, c in result.covariance.items():
            idx = [position[n] for n in c.index]
            out[eq] = pd.DataFrame(cov_total[np.ix_(idx, idx)], index=c.index, columns=c.index)
        return out

    repeats = repeat_runs(result, campaign)
    return UncertaintyBudget(
        campaign=result.campaign, model=result.model, method=method,
        sources=tuple(chain.sources.values()), coefficients=Deferred(coefficients, kept),
        budget=Deferred(budget, kept_budget), covariance=deferred(covariance),
        covariance_all=Deferred(lambda: pd.DataFrame(cov_total, index=names, columns=names)),
        covariance_A=Deferred(lambda: pd.DataFrame(cov_a, index=names, columns=names)),
        covariance_B=Deferred(lambda: pd.DataFrame(cov_b, index=names, columns=names)),
        repeats=repeats, monte_carlo=mc, coverage=coverage, notes=tuple(notes))


# The tables are made when first read: a report needs only their plain data.
defer_fields(UncertaintyBudget, ("coefficients", "budget", "covariance", "covariance_all",
                                 "covariance_A", "covariance_B"))


def _bias_dof(chain: _Chain, contrib: Mapping[str, np.ndarray], j: int) -> float:
    parts = [(float(contrib[s.name][j]), s.dof) for s in chain.sources.values()]
    return welch_satterthwaite([u for u, _ in parts], [d for _, d in parts])


def _criterion_gradient(chain: _Chain, campaign: Campaign, result: FitResult,
                        steps: np.ndarray, params: Mapping[str, float] | None = None
                        ) -> np.ndarray:
    """dC / d theta at the fitted values (C is bilinear in the derivatives: exact)."""
    params = dict(params) if params is not None else _params(result)
    grad = np.zeros(len(chain.names))
    form = result.form
    linear = _linear_term_names(form)
    m, xg = _mass_and_lever(campaign)
    at_fit = None
    for j, name in enumerate(chain.names):
        if name not in linear:
            # C does not depend on it: the difference below would be C - C, exactly 0 (NaN
            # when C is)
            if at_fit is None:
                at_fit = _criterion_of(form, params, m, xg)
            grad[j] = 0.0 if math.isfinite(at_fit) else math.nan
            continue
        h = float(steps[j]) if steps[j] > 0 else 1e-6
        up, down = dict(params), dict(params)
        up[name] += h
        down[name] -= h
        grad[j] = (_criterion_of(form, up, m, xg) - _criterion_of(form, down, m, xg)) / (2 * h)
    return grad


def _dof_c(result: FitResult, grad: np.ndarray, cov_a: np.ndarray) -> float:
    """Welch-Satterthwaite over the equations' precision parts of C."""
    from .fit import _covariance_data, _diagnostic_data

    if not np.isfinite(grad).all():
        return math.nan
    names = _estimated(result)
    diagnostics = _diagnostic_data(result)
    parts, dofs = [], []
    for eq, (cov_names, _) in _covariance_data(result).items():
        idx = [names.index(n) for n in cov_names if n in names]
        g = grad[idx]
        var = float(g @ cov_a[np.ix_(idx, idx)] @ g)
        if var > 0:
            parts.append(math.sqrt(var))
            dofs.append(float(diagnostics[eq]["df_resid"]))
    return welch_satterthwaite(parts, dofs) if parts else math.inf


def _per_run_covariance(result: FitResult, campaign: Campaign, source: Source,
                        names: list[str]) -> np.ndarray:
    """Covariance of the estimates from a load channel's error independent from run to run."""
    eq = _CHANNEL[source.name]
    p = len(names)
    out = np.zeros((p, p))
    if eq not in result.problems:
        return out
    problem = result.problems[eq]
    A = _response_map(problem)
    U = np.asarray(campaign.column("U"), dtype=float)
    scale_fn: Callable[..., np.ndarray] = moment_scale if eq == "N" else force_scale
    q = scale_fn("L*d", campaign.rho, campaign.ship.L, campaign.condition.d_m, U)
    reading = np.abs(np.asarray(campaign.column(eq), dtype=float))
    u_run = (source.u * reading if source.relative else np.full(U.size, source.u)) / q
    cov = (A * u_run**2) @ A.T
    idx = [names.index(n) for n in problem.names]
    out[np.ix_(idx, idx)] = cov
    return out
