"""Test conditions: the facility, the water, the model-to-tank ratios, Froude and Reynolds numbers.

The ITTC captive-model-test procedure (7.5-02-06-02, sections 2.1.1 and 2.6) asks a tank to
record the conditions a test was run in, and the ratios that decide whether the derivatives are
those of the ship in deep, unrestricted water. A campaign gives them in a ``[facility]`` table::

    [facility]
    name = "No. 1 towing tank"
    water_depth = 3.5          # h [m]
    tank_width = 8.0           # [m]
    offset = 0.0               # model midship from the tank centreline, to starboard [m]
    water = "fresh"            # or "sea" (ITTC standard seawater)
    water_temperature = 15.2   # [deg C]: rho and nu from the ITTC tables when [water] omits them
    scale = 58.0               # model scale ratio (ship length / model length)
    appendages = "bare hull"
    date = 2024-05-14
    deep_water_ratio = 6.0     # the tank's own minimum h/d (optional)
    froude_limit = 0.2         # highest Froude number taken speed-independent (optional)
    max_blockage = 0.02        # the tank's own limit on A(beta)/(W h) (optional)
    min_wall_clearance = 0.5   # the tank's own limit on the wall clearance / L (optional)

:func:`test_conditions` computes per run the Froude number ``Fn = U / sqrt(g L)`` and the
Reynolds number ``Re = U L / nu``, and checks (each a row of ``TestConditions.checks``, and a
:class:`~captive.errors.ConditionsWarning` when it fails):

- deep water: ``h / d_m`` above 4, "the water depth should exceed four times the mean
  draught" (IMO MSC/Circ.1053, Explanatory Notes to the Standards for Ship Manoeuvrability,
  2.1.2), and above the tank's own ``deep_water_ratio`` when given;
- blockage: the model's largest projected cross-section at the drift angles run,
  ``A(beta) = d_m (L |sin beta| + B cos beta)`` (C_M taken as 1, an upper bound), over the
  tank's cross-section ``W h``;
- walls: the clearance between the model's swept half-width at that drift angle and the
  nearer wall, ``(W/2 - |offset| - (L |sin beta| + B cos beta)/2) / L``;
- speed: the highest Froude number against ``froude_limit``.

The procedure (2.1.1.3) asks for small model-to-tank ratios but the numbers of its guidance
could not be taken from a source captive could check; captive therefore checks blockage and
wall clearance against the tank's own limits (``max_blockage``, ``min_wall_clearance``) and
otherwise reports the ratios without a verdict. The Froude limit defaults to 0.2, captive's
choice (the upper end of the speeds captive tests are commonly run at, where wave making starts
to matter), recorded in every check; set ``froude_limit`` to your tank's.

References
----------
.. [1] ITTC, "Captive Model Test", Recommended Procedures and Guidelines 7.5-02-06-02,
   revision 05, 2017 (sections 2.1.1, model-to-tank ratios and water depth; 2.6,
   documentation).
.. [2] IMO, "Explanatory Notes to the Standards for Ship Manoeuvrability", MSC/Circ.1053,
   2002, 2.1.2 (deep, unrestricted water).
.. [3] ITTC, "Fresh Water and Seawater Properties", 7.5-02-01-03, 2011 (see
   :mod:`captive.water`).
"""

from __future__ import annotations

import datetime
import math
import warnings
from collections.abc import Iterator, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd
from scipy.constants import g as STANDARD_GRAVITY

from ._lazy import Deferred, defer_fields
from ._lean import is_large
from ._repr import Brief
from ._warn import warn as warn_caller
from .errors import CampaignError, CaptiveError, ConditionsError, ConditionsWarning
from .water import WATER_KINDS, WaterProperties, water_properties

if TYPE_CHECKING:
    from .campaign import Campaign

__all__ = ["DEEP_WATER_RATIO", "FROUDE_LIMIT", "Facility", "STANDARD_GRAVITY",
           "SPEED_TOLERANCE", "TestConditions", "facility_from_toml", "froude_number",
           "reynolds_number", "speed_dependence", "speed_levels", "test_conditions"]

#: IMO MSC/Circ.1053, 2.1.2: "The water depth should exceed four times the mean draught".
DEEP_WATER_RATIO = 4.0
#: captive's default highest Froude number at which the derivatives are taken
#: speed-independent (a choice, recorded in every check; ``[facility] froude_limit``).
FROUDE_LIMIT = 0.2
#: Runs whose speeds are within 2 % of each other were run at one speed.
SPEED_TOLERANCE = 0.02

# [facility] keys: name -> (type, unit, description)
_KEYS: dict[str, tuple[type, str, str]] = {
    "name": (str, "", "facility"),
    "water_depth": (float, "m", "water depth h"),
    "tank_width": (float, "m", "tank width W"),
    "tank_length": (float, "m", "tank length"),
    "offset": (float, "m", "model offset from the tank centreline (to starboard)"),
    "water": (str, "", "water (fresh or sea)"),
    "water_temperature": (float, "deg C", "water temperature"),
    "scale": (float, "", "scale ratio (ship / model)"),
    "appendages": (str, "", "appendages"),
    "date": (str, "", "date of the tests"),
    "deep_water_ratio": (float, "", "the tank's minimum h/d"),
    "froude_limit": (float, "", "highest Froude number taken speed-independent"),
    "max_blockage": (float, "", "the tank's limit on the blockage A(beta)/(W h)"),
    "min_wall_clearance": (float, "", "the tank's limit on the wall clearance / L"),
}
_POSITIVE = ("water_depth", "tank_width", "tank_length", "scale", "deep_water_ratio",
             "froude_limit", "max_blockage")


@dataclass(frozen=True)
class Facility:
    """The ``[facility]`` table of a campaign: where and how the tests were run.

    Every attribute is optional (None when not given); see the module docstring for the keys.
    """

    name: str | None = None
    water_depth: float | None = None
    tank_width: float | None = None
    tank_length: float | None = None
    offset: float | None = None
    water: str = "fresh"
    water_temperature: float | None = None
    scale: float | None = None
    appendages: str | None = None
    date: str | None = None
    deep_water_ratio: float | None = None
    froude_limit: float | None = None
    max_blockage: float | None = None
    min_wall_clearance: float | None = None

    def water_properties(self) -> WaterProperties | None:
        """rho and nu from the ITTC tables at the water temperature (None without one)."""
        if self.water_temperature is None:
            return None
        return water_properties(self.water_temperature, self.water)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def facility_from_toml(meta: Mapping[str, Any], path: str | Path) -> Facility | None:
    """The ``[facility]`` table of a parsed ``campaign.toml`` (None when there is none).

    Raises
    ------
    ConditionsError
        For a value of the wrong type, a non-positive length, an unknown water kind or a
        temperature outside the ITTC tables; the message names the file and key.

    Warns
    -----
    CampaignWarning
        For an unknown key (a typo).
    """
    from .errors import CampaignWarning

    section = meta.get("facility")
    if section is None:
        return None
    if not isinstance(section, Mapping):
        raise ConditionsError(f"{path}: facility must be a table ([facility])")
    values: dict[str, Any] = {}
    for key, value in section.items():
        if key not in _KEYS:
            warn_caller(f"{path}: unknown key [facility] {key} is ignored (known: "
                          f"{', '.join(_KEYS)})", CampaignWarning)
            continue
        kind = _KEYS[key][0]
        where = f"[facility] {key}"
        if key == "date" and isinstance(value, datetime.date | datetime.datetime):
            value = value.isoformat()
        if kind is float:
            if isinstance(value, bool) or not isinstance(value, int | float) \
                    or not math.isfinite(value):
                raise ConditionsError(f"{path}: {where} is {value!r}, not a finite number")
            value = float(value)
            if key in _POSITIVE and not value > 0:
                raise ConditionsError(f"{path}: {where} is {value!r}, must be positive")
        elif not isinstance(value, str):
            raise ConditionsError(f"{path}: {where} is {value!r}, not a string")
        values[key] = value
    if values.get("water", "fresh") not in WATER_KINDS:
        raise ConditionsError(f"{path}: [facility] water is {values['water']!r}, not 'fresh' "
                              "or 'sea'")
    facility = Facility(**values)
    try:
        facility.water_properties()
    except ConditionsError as exc:
        raise ConditionsError(f"{path}: [facility] water_temperature: {exc}") from None
    return facility


# --- per-run numbers ------------------------------------------------------------------------

def froude_number(speed: Any, length: float) -> np.ndarray:
    """``Fn = U / sqrt(g L)`` with the standard gravity g = 9.80665 m/s^2."""
    return np.asarray(speed, dtype=float) / math.sqrt(STANDARD_GRAVITY * length)


def reynolds_number(speed: Any, length: float, nu: float) -> np.ndarray:
    """``Re = U L / nu``."""
    return np.asarray(speed, dtype=float) * length / nu


def speed_levels(speed: Any, tolerance: float = SPEED_TOLERANCE) -> np.ndarray:
    """Each run's nominal speed: speeds within ``tolerance`` (relative) of a neighbour are one."""
    from .campaign import nominal_levels

    u = np.asarray(speed, dtype=float)
    return np.exp(nominal_levels(np.log(u), tolerance))


# --- the checks ----------------------------------------------------------------------------

@dataclass(frozen=True, repr=False)
class TestConditions(Brief):
    """A campaign's test conditions, its per-run numbers and the checks made.

    Attributes
    ----------
    campaign : str
    facility : Facility or None
    water : dict
        ``rho``, ``nu`` (None when unknown), ``temperature``, ``kind`` and ``source`` (where
        rho and nu came from).
    table : pandas.DataFrame
        The conditions as ``quantity, value, unit, source`` rows (for reports).
    runs : pandas.DataFrame
        Per run (index: run): ``U, Fn, Re`` (NaN without a viscosity), ``water_depth``,
        ``h_over_d`` (NaN without a depth) and ``speed_level``.
    checks : pandas.DataFrame
        One row a check: ``check, value, limit, source, passed`` (True, False or None when it
        could not be made), ``message``.
    notes : tuple of str
    """

    __test__ = False          # not a pytest class, whatever its name

    campaign: str
    facility: Facility | None
    water: Mapping[str, Any]
    table: pd.DataFrame
    runs: pd.DataFrame
    checks: pd.DataFrame
    notes: tuple[str, ...] = ()
    failed: tuple[str, ...] = field(default=())

    def to_dict(self) -> dict[str, Any]:
        from ._plain import records, to_plain

        return {"campaign": self.campaign,
                "facility": to_plain(self.facility.to_dict()) if self.facility else None,
                "water": to_plain(dict(self.water)),
                "conditions": records(self.table), "checks": records(self.checks),
                "runs": records(self.runs.reset_index(names="run")),
                "notes": list(self.notes)}


def _water(campaign: Campaign) -> dict[str, Any]:
    fac = campaign.facility
    props = fac.water_properties() if fac is not None else None
    nu = campaign.nu
    if props is not None:
        src = props.source
        rho_source = "[water] rho" if campaign.rho_given else src
        nu_source = "[water] nu" if campaign.nu_given else src
        return {"kind": props.kind, "temperature": props.temperature, "rho": campaign.rho,
                "nu": nu, "rho_source": rho_source, "nu_source": nu_source,
                "table_rho": props.rho, "table_nu": props.nu}
    return {"kind": fac.water if fac else None, "temperature": None, "rho": campaign.rho,
            "nu": nu, "rho_source": "[water] rho",
            "nu_source": "[water] nu" if nu is not None else None,
            "table_rho": None, "table_nu": None}


def test_conditions(campaign: Campaign, *, warn: bool = True) -> TestConditions:
    """The campaign's test conditions, Froude and Reynolds numbers, and the ITTC/IMO checks.

    Parameters
    ----------
    campaign : Campaign
    warn : bool
        Issue a :class:`~captive.errors.ConditionsWarning` for each failed check.
    """
    cache = getattr(campaign, "__dict__", {})
    conditions = cache.get("_test_conditions")
    if conditions is None:                  # made once a campaign (its inputs cannot change)
        conditions = _test_conditions(campaign)
        cache["_test_conditions"] = conditions
    if warn:
        for text in conditions.failed:
            warn_caller(text, ConditionsWarning)
    return conditions


def _run_index(campaign: Campaign) -> pd.Index:
    """The runs table's index (the run ids), without making the table when it is not made."""
    from ._lazy import data_of

    if data_of(campaign, "runs") is None:
        return campaign.runs.index
    return pd.Index(campaign.column("run"), dtype=object)


def _nan_extreme(values: np.ndarray, which: str) -> float:
    """min or max over the values that are not NaN (NaN when none), as pandas reduces."""
    finite = ~np.isnan(values)
    if not finite.any():
        return math.nan
    return float(values[finite].min() if which == "min" else values[finite].max())


def _test_conditions(campaign: Campaign) -> TestConditions:
    fac = campaign.facility or Facility()
    L, B, d = campaign.ship.L, campaign.ship.B, campaign.condition.d_m
    U = np.asarray(campaign.column("U"), dtype=float)
    beta = np.abs(np.asarray(campaign.column("beta"), dtype=float))
    index: Any = None                       # the campaign's run index (made when needed)
    depth = (np.asarray(campaign.column("water_depth"), dtype=float)
             if campaign.has_column("water_depth")
             else np.full(campaign.n_runs, fac.water_depth if fac.water_depth else np.nan))
    if campaign.pmm is not None and campaign.pmm.n_runs:
        # PMM runs: the carriage speed, and the largest drift angle of the oscillation
        pmm = campaign.pmm.run_table(L)
        U = np.concatenate([U, pmm["U"].to_numpy(dtype=float)])
        swing = np.arcsin(np.clip(np.abs(pmm["v_prime_amp"].to_numpy(dtype=float)), 0, 1))
        beta = np.concatenate([beta, np.abs(np.deg2rad(pmm["drift_deg"].to_numpy(dtype=float)))
                               + swing])
        index = pd.Index(list(_run_index(campaign)) + list(pmm["run"]), dtype=object)
        depth = np.concatenate([depth, np.full(len(pmm), fac.water_depth if fac.water_depth
                                               else np.nan)])
    water = _water(campaign)
    nu = water["nu"]
    fn = froude_number(U, L)
    per_run_columns: Mapping[str, np.ndarray] = {
        "U": U, "Fn": fn,
        "Re": reynolds_number(U, L, nu) if nu else np.full(len(U), np.nan),
        "water_depth": depth, "h_over_d": depth / d, "speed_level": speed_levels(U),
    }

    beta_max = float(np.max(beta)) if beta.size else 0.0
    swept = L * abs(math.sin(beta_max)) + B * math.cos(beta_max)       # projected width
    checks: list[dict[str, Any]] = []

    def check(name: str, value: float | None, limit: float | None, source: str,
              passed: bool | None, message: str) -> None:
        checks.append({"check": name, "value": value, "limit": limit, "source": source,
                       "passed": None if passed is None else bool(passed),
                       "message": message})

    # deep water
    h_d = (_nan_extreme(per_run_columns["h_over_d"], "min") if np.isfinite(depth).any()
           else None)
    for limit, source in ((DEEP_WATER_RATIO, "IMO MSC/Circ.1053 2.1.2 (h > 4 d_m)"),
                          (fac.deep_water_ratio, "[facility] deep_water_ratio (the tank's)")):
        if limit is None:
            continue
        if h_d is None:
            check("deep water h/d_m", None, limit, source, None,
                  "water depth not given ([facility] water_depth): deep water not shown")
        else:
            ok = h_d > limit
            check("deep water h/d_m", h_d, limit, source, ok,
                  f"h/d_m = {h_d:.3g} {'>' if ok else '<='} {limit:g}"
                  + ("" if ok else ": shallow water, the derivatives are not deep-water ones"))
    # blockage and walls
    W, h = fac.tank_width, fac.water_depth
    if W is not None and h is not None:
        blockage = d * swept / (W * h)
        lim = fac.max_blockage
        within = None if lim is None else bool(blockage <= lim)
        check("blockage A(beta_max)/(W h)", blockage, lim,
              "[facility] max_blockage (the tank's)" if lim is not None else
              "ITTC 7.5-02-06-02 2.1.1.3 (no number held: give [facility] max_blockage)",
              within, f"blockage {blockage:.3g} at |beta| = {math.degrees(beta_max):.3g} deg "
              "(C_M taken as 1)" + ("" if within is not False else f" exceeds {lim:g}"))
    else:
        check("blockage A(beta_max)/(W h)", None, fac.max_blockage, "ITTC 7.5-02-06-02 2.1.1.3",
              None, "tank width or water depth not given: blockage not known")
    if W is not None:
        clearance = (W / 2 - abs(fac.offset or 0.0) - swept / 2) / L
        lim = fac.min_wall_clearance
        ok = (clearance > 0) if lim is None else clearance >= lim
        check("wall clearance / L", clearance, lim if lim is not None else 0.0,
              "[facility] min_wall_clearance (the tank's)" if lim is not None else
              "geometry (the model must clear the walls); ITTC 7.5-02-06-02 2.1.1.3", ok,
              f"the model at |beta| = {math.degrees(beta_max):.3g} deg clears the nearer wall "
              f"by {clearance:.3g} L" + ("" if ok else
                                          " : too close to the wall (or through it)"))
        if fac.offset is None:
            checks[-1]["message"] += " (offset from the centreline not given: taken as 0)"
    # speed
    fn_limit = fac.froude_limit if fac.froude_limit is not None else FROUDE_LIMIT
    fn_max = _nan_extreme(fn, "max")
    ok = fn_max <= fn_limit
    check("Froude number (speed-independent)", fn_max, fn_limit,
          "[facility] froude_limit" if fac.froude_limit is not None
          else "captive's default (set [facility] froude_limit)", ok,
          f"Fn up to {fn_max:.3g}" + ("" if ok else f" exceeds {fn_limit:g}: the derivatives "
                                      "may depend on speed (wave making)"))
    failed = tuple(f"{campaign.name}: {r['check']}: {r['message']}" for r in checks
                   if r["passed"] is False)

    notes: list[str] = []
    n_speeds = len(set(np.round(per_run_columns["speed_level"], 6)))
    n_depths = len(set(np.round(depth[np.isfinite(depth)], 6)))
    if n_speeds > 1 or n_depths > 1:
        notes.append(f"the campaign spans {n_speeds} speed(s) and {max(n_depths, 1)} depth(s): "
                     "see the speed_dependence table")
    if nu is None:
        notes.append("no viscosity: give [facility] water_temperature (ITTC tables) or "
                     "[water] nu for the Reynolds numbers")
    table_rows = _table_rows(campaign, fac, water, per_run_columns, swept, beta_max)
    if is_large(len(U)) and index is None:
        # a huge campaign keeps how its per-run numbers are made, not the arrays: each made
        # again (the same values) when a report reads it
        per_run_columns = _PerRunColumns(U, L, nu, d, campaign, fac.water_depth)
    return TestConditions(
        campaign=campaign.name, facility=campaign.facility, water=water,
        table=Deferred(lambda: pd.DataFrame(table_rows, columns=list(_TABLE_COLUMNS)).astype(
            {"value": object}), table_rows),
        runs=Deferred(lambda: pd.DataFrame(dict(per_run_columns), index=(
            _run_index(campaign) if index is None else index)), per_run_columns),
        checks=Deferred(lambda: pd.DataFrame(checks, columns=list(_CHECK_COLUMNS)).astype(
            {"passed": object}), checks),
        notes=tuple(notes), failed=failed)


class _PerRunColumns(Mapping[str, np.ndarray]):
    """The per-run columns of :func:`test_conditions` (``U, Fn, Re, water_depth, h_over_d,
    speed_level``), each made when read, as :func:`_test_conditions` makes it, and not kept
    (a huge campaign's: five arrays of its size)."""

    _KEYS = ("U", "Fn", "Re", "water_depth", "h_over_d", "speed_level")

    def __init__(self, speed: np.ndarray, length: float, nu: float | None, draft: float,
                 campaign: Campaign, water_depth: float | None) -> None:
        self._speed, self._length, self._nu, self._draft = speed, length, nu, draft
        self._campaign, self._water_depth = campaign, water_depth

    def _depth(self) -> np.ndarray:
        campaign = self._campaign
        if campaign.has_column("water_depth"):
            return np.asarray(campaign.column("water_depth"), dtype=float)
        return np.full(campaign.n_runs, self._water_depth if self._water_depth else np.nan)

    def __getitem__(self, key: str) -> np.ndarray:
        U = self._speed
        if key == "U":
            return U
        if key == "Fn":
            return froude_number(U, self._length)
        if key == "Re":
            return (reynolds_number(U, self._length, self._nu) if self._nu
                    else np.full(len(U), np.nan))
        if key == "water_depth":
            return self._depth()
        if key == "h_over_d":
            return self._depth() / self._draft
        if key == "speed_level":
            return speed_levels(U)
        raise KeyError(key)

    def __iter__(self) -> Iterator[str]:
        return iter(self._KEYS)

    def __len__(self) -> int:
        return len(self._KEYS)


_TABLE_COLUMNS = ("quantity", "value", "unit", "source")
_CHECK_COLUMNS = ("check", "value", "limit", "source", "passed", "message")


test_conditions.__test__ = False        # type: ignore[attr-defined]  # not a pytest test

# The tables are made when first read: loading a campaign computes its conditions for the
# warnings alone.
defer_fields(TestConditions, ("table", "runs", "checks"))


def _table_rows(campaign: Campaign, fac: Facility, water: Mapping[str, Any],
                per_run: Mapping[str, np.ndarray], swept: float, beta_max: float
                ) -> list[tuple[str, Any, str, str]]:
    rows: list[tuple[str, Any, str, str]] = []
    for key, (_, unit, _what) in _KEYS.items():
        value = getattr(fac, key)
        if key == "water" and campaign.facility is None:
            value = None
        rows.append((key, value, unit, "[facility]" if value is not None else "not given"))
    rows += [("rho", water["rho"], "kg/m^3", water["rho_source"] or ""),
             ("nu", water["nu"], "m^2/s", water["nu_source"] or "not given"),
             ("Fn_min", _nan_extreme(per_run["Fn"], "min"), "", "U / sqrt(g L)"),
             ("Fn_max", _nan_extreme(per_run["Fn"], "max"), "", "U / sqrt(g L)"),
             ("Re_min", _finite(_nan_extreme(per_run["Re"], "min")), "", "U L / nu"),
             ("Re_max", _finite(_nan_extreme(per_run["Re"], "max")), "", "U L / nu"),
             ("h_over_d", _finite(_nan_extreme(per_run["h_over_d"], "min")), "",
              "water_depth / d_m"),
             ("W_over_L", fac.tank_width / campaign.ship.L if fac.tank_width else None, "",
              "tank_width / L"),
             ("swept_width_over_L", swept / campaign.ship.L, "",
              f"(L |sin beta| + B cos beta) / L at |beta| = {math.degrees(beta_max):.3g} deg")]
    return rows


def _finite(value: Any) -> float | None:
    v = float(value)
    return v if math.isfinite(v) else None


# --- speed and depth dependence ----------------------------------------------------------------

def speed_dependence(campaign: Campaign, model: str = "linear", *, alpha: float = 0.05
                     ) -> pd.DataFrame:
    """The model fitted separately at each speed (and water depth) the campaign was run at.

    Parameters
    ----------
    campaign : Campaign
    model : str
        The form fitted to each group (default the linear derivatives).

    Returns
    -------
    pandas.DataFrame
        One row a group and coefficient: ``U, Fn, water_depth, h_over_d, n_runs, name,
        value, stderr, ci_low, ci_high`` (or ``note`` why the group could not be fitted).
        Empty when the campaign was run at one speed and one depth.
    """
    from .campaign import Campaign as _Campaign
    from .fit import fit

    tc = test_conditions(campaign, warn=False)
    per = tc.runs
    depth = per["water_depth"].fillna(-1.0).round(6)
    speed = per["speed_level"].round(6)
    keys = sorted(set(zip(speed, depth, strict=True)))
    columns = ["U", "Fn", "water_depth", "h_over_d", "n_runs", "name", "value", "stderr",
               "ci_low", "ci_high", "note"]
    if len(keys) < 2:
        return pd.DataFrame(columns=columns)
    rows = []
    base = [c for c in campaign.runs.columns if c not in _DERIVED]
    for u, h in keys:
        mask = ((speed == u) & (depth == h)).to_numpy()
        hh = None if h < 0 else float(h)
        head = {"U": float(u), "Fn": float(froude_number(u, campaign.ship.L)),
                "water_depth": hh, "h_over_d": hh / campaign.condition.d_m if hh else None,
                "n_runs": int(mask.sum())}
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sub = _Campaign.from_runs(
                    campaign.runs.loc[mask, base].reset_index(drop=True), ship=campaign.ship,
                    condition=campaign.condition, rho=campaign.rho, name=campaign.name,
                    inertia_corrected=campaign.inertia_corrected, rig_mass=campaign.rig_mass)
                res = fit(sub, model, alpha=alpha)
        except (CaptiveError, CampaignError) as exc:
            rows.append({**head, "note": str(exc)})
            continue
        for name, r in res.coefficients.iterrows():
            rows.append({**head, "name": name, "value": r["value"], "stderr": r["stderr"],
                         "ci_low": r["ci_low"], "ci_high": r["ci_high"], "note": ""})
    return pd.DataFrame(rows, columns=columns)


# columns Campaign.from_runs adds to the delivered table (not passed back in)
_DERIVED = ("beta", "X_H", "Y_H", "N_H", "X_prime", "Y_prime", "N_prime")
