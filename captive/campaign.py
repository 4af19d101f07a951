"""Campaigns: a ship in one load condition and its steady captive runs.

On disk a campaign is a directory holding ``campaign.toml`` (particulars) and ``runs.csv`` (one
steady run a row). :func:`load_campaign` validates both and names the file, row and field of
anything wrong; :meth:`Campaign.from_runs` builds the same object from a table in memory.

``runs.csv`` columns (more are kept)::

    run,test,U,beta_deg,r_prime,X,Y,N

``test`` is OTT or RAT; U [m/s]; beta_deg the drift angle at midship [deg]; r_prime = L/R, signed,
0 for OTT; X, Y [N] and N [N m] about midship: dynamometer readings of the force on the model after
tare, in the axes of :mod:`captive.conventions`.

Runs of a propelled model with a rudder may carry ``delta`` (rudder angle [deg], positive to
starboard) and ``n`` (propeller rate [1/s]), complete when given, and, where measured, ``F_N``
(rudder normal force [N]) or ``X_R, Y_R`` (force on the rudder [N]) and ``T`` (thrust [N]); an
empty cell of a measured column means "not measured in this run". ``campaign.toml`` then holds
``[rudder] A_R, H_R, x_R`` (and optionally ``f_alpha``) and ``[propeller] D_p, x_P, k0, k1, k2``
(see :mod:`captive.rudder`).
"""

from __future__ import annotations

import csv
import math
import tomllib
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from numbers import Real
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ._lazy import Deferred, data_of, defer_fields
from ._lazy import replace as _replace
from ._log import get_logger
from ._plain import display_text
from ._repr import Brief
from ._warn import warn
from .conventions import Conventions, mass_scale, nondimensionalise
from .errors import CampaignError, CampaignWarning, CaptiveError
from .inertia import combined_mass, remove_rigid_body_inertia

log = get_logger(__name__)

__all__ = ["Campaign", "LoadCondition", "Ship", "load_campaign", "nominal_levels",
           "RANGES", "REQUIRED_COLUMNS", "R_PRIME_TOLERANCE", "BETA_DEG_TOLERANCE"]

REQUIRED_COLUMNS = ("run", "test", "U", "beta_deg", "r_prime", "X", "Y", "N")
NUMERIC_COLUMNS = ("U", "beta_deg", "r_prime", "X", "Y", "N")
# Rudder and propeller runs (signs in captive.conventions): complete when present ...
RUDDER_COLUMNS = ("delta", "n")
# ... and measured forces, which may be missing (an empty cell) in some runs.
MEASURED_COLUMNS = ("F_N", "X_R", "Y_R", "T")
TEST_TYPES = ("OTT", "RAT")
MASS_TOLERANCE = 0.02          # relative disagreement of mass and rho C_B L B d_m that warns
R_PRIME_TOLERANCE = 0.02       # r' within this of each other: one tested yaw rate
BETA_DEG_TOLERANCE = 0.5       # drift angles within this [deg]: one tested drift angle

# The numerical range captive accepts, in SI units. Any model or full-scale ship lies far inside
# it; at its edges the non-dimensional scales 0.5 rho L d U^2 (and with L, L^2 d) stay normal
# finite doubles (from 5e-37 to 5e35), and so do the forces made non-dimensional with them, the
# rigid-body inertia terms and the fifth powers of r' the model ladders regress on. A value
# outside is refused at validation, naming the field, rather than overflowing later.
RANGES: dict[str, tuple[float, float]] = {
    "L": (1e-6, 1e6), "B": (1e-6, 1e6), "d_m": (1e-6, 1e6),            # [m]
    "C_B": (1e-6, 1.0), "rho": (1e-6, 1e6),                              # [-], [kg/m^3]
    "mass": (1e-12, 1e15), "rig_mass": (0.0, 1e15),                      # [kg]
    "x_G": (-1e6, 1e6), "rig_x_G": (-1e6, 1e6),                          # [m]
    "I_z": (1e-12, 1e27), "k_zz": (1e-3, 1.0),        # [kg m^2]; fraction of L (about 0.25)
    "U": (1e-6, 1e6),                                                    # [m/s]
    "r_prime": (-100.0, 100.0),         # |L/R| < 2 in any rotating arm: 100 is far beyond
    "X": (-1e15, 1e15), "Y": (-1e15, 1e15), "N": (-1e15, 1e15),          # [N], [N m]
}

# The keys campaign.toml knows: table -> {key: (type, required)}. Unknown keys warn (typos).
# Tables read elsewhere (not warned here): [facility] and [uncertainty] by captive.conditions
# and captive.uncertainty, [added_mass] by captive.manoeuvre.build.ship_from_campaign.
_OTHER_TABLES = {"facility", "uncertainty", "added_mass"}
_SCHEMA: dict[str, dict[str, tuple[type, bool]]] = {
    "": {"name": (str, False), "description": (str, False)},
    "ship": {"name": (str, True), "L": (float, True), "B": (float, True),
             "sections": (str, False)},
    "condition": {"label": (str, False), "d_m": (float, True), "trim": (float, False),
                  "C_B": (float, True), "mass": (float, False), "x_G": (float, False),
                  "I_z": (float, False), "k_zz": (float, False)},     # yaw inertia (PMM)
    "water": {"rho": (float, False), "nu": (float, False)},
    "records": {"inertia_corrected": (bool, False), "rig_mass": (float, False),
                "runs": (str, False), "raw": (str, False), "profile": (str, False),
                "rig_x_G": (float, False)},
    # rudder and propeller particulars, the keys of the manoeuvring ship.toml (x_R, x_P: fractions
    # of L, positive forward); completeness is checked by _appendages_from_toml
    # the other ship.toml keys of these tables (interaction parameters a tank already knows) are
    # read by captive.manoeuvre.build.ship_from_campaign
    "rudder": {"A_R": (float, False), "H_R": (float, False), "x_R": (float, False),
               "f_alpha": (float, False),
               **{k: (float, False) for k in ("t_R", "a_H", "x_H", "epsilon", "kappa", "l_R",
                                              "gamma_R_minus", "gamma_R_plus")}},
    "propeller": {"D_p": (float, False), "x_P": (float, False), "k0": (float, False),
                  "k1": (float, False), "k2": (float, False),
                  **{k: (float, False) for k in ("w_P0", "t_P", "n", "C1", "C2_plus",
                                                 "C2_minus")}},
}
# The keys a [rudder] or [propeller] table must have when it is given, and those that are > 0.
_APPENDAGE_REQUIRED = {"rudder": ("A_R", "H_R", "x_R"), "propeller": ("D_p", "x_P", "k0", "k1",
                                                                       "k2")}
_APPENDAGE_POSITIVE = ("A_R", "H_R", "D_p", "f_alpha")


def nominal_levels(values: Any, tolerance: float) -> np.ndarray:
    """Each value's tested level: the median of the values within ``tolerance`` of a neighbour.

    Reduced raw records give r' = 0.1992, 0.2003, ... for a yaw rate set to 0.2; the levels group
    them (for plots and force-curve domains) without touching the values fitted. Exact zeros
    (OTT runs, beta = 0) stay a level of their own.
    """
    v = np.asarray(values, dtype=float)
    out = np.zeros_like(v)
    for mask in (v < 0, v > 0):
        idx = np.flatnonzero(mask)
        if idx.size == 0:
            continue
        order = idx[np.argsort(v[idx])]
        ordered = v[order]
        breaks = np.flatnonzero(np.diff(ordered) > tolerance) + 1
        starts = np.concatenate([[0], breaks])
        ends = np.concatenate([breaks, [ordered.size]])
        same = ordered[starts] == ordered[ends - 1]     # a group of equal values: its value
        out[order] = np.repeat(ordered[starts], ends - starts)
        for start, end in zip(starts[~same].tolist(), ends[~same].tolist(), strict=True):
            group = order[start:end]
            out[group] = np.median(v[group])      # exact when the values are equal
    return out


@dataclass(frozen=True)
class Ship:
    """A ship model's hull.

    Attributes
    ----------
    name : str
    L : float
        Length between perpendiculars. [m]
    B : float
        Breadth. [m]
    sections : str or None
        The hull's section table or offsets for the slender-body method: the path of a CSV
        (:func:`captive.slender.read_sections`) or the name of a packaged hull form
        (:func:`captive.slender.packaged_hulls`); None: none given.
    """

    name: str
    L: float
    B: float
    sections: str | None = None


@dataclass(frozen=True)
class LoadCondition:
    """A load condition of a ship model.

    Attributes
    ----------
    d_m : float
        Mean draft. [m]
    C_B : float
        Block coefficient at this draft.
    trim : float
        Trim by the stern, d_aft - d_fore. [m]
    mass : float or None
        Model mass. [kg]
    x_G : float or None
        Centre of gravity from midship, positive forward. [m]
    label : str
        Free text ("full", "ballast", ...).
    I_z : float or None
        Moment of inertia of the model in yaw about midship, for oscillatory (PMM) tests.
        [kg m^2]
    k_zz : float or None
        Radius of gyration in yaw about the centre of gravity, as a fraction of L (used when
        I_z is not given: I_z = m (k_zz L)^2 + m x_G^2).
    """

    d_m: float
    C_B: float
    trim: float = 0.0
    mass: float | None = None
    x_G: float | None = None
    label: str = ""
    I_z: float | None = None
    k_zz: float | None = None


@dataclass(frozen=True, repr=False)
class Campaign(Brief):
    """A ship in one load condition and its steady runs, validated.

    Attributes
    ----------
    name : str
    ship : Ship
    condition : LoadCondition
    rho : float
        Water density. [kg/m^3]
    runs : pandas.DataFrame
        The runs as delivered (index: run id), with the added columns ``beta`` [rad], the fluid
        forces ``X_H, Y_H, N_H`` [N, N, N m] after inertia removal, and their non-dimensional
        values ``X_prime, Y_prime, N_prime`` in the L*d system.
    inertia_corrected : bool
        True when the delivered X, Y, N already were fluid forces.
    rig_mass : float
        Moving rig mass added to the model mass for inertia removal. [kg]
    rig_x_G : float or None
        Centre of gravity of the moving rig mass from midship, forward positive; None: at the
        model's x_G. [m]
    path : pathlib.Path or None
        The campaign directory, when loaded from disk.
    rudder, propeller : dict or None
        ``[rudder] A_R [m^2], H_R [m], x_R`` (fraction of L), optionally ``f_alpha``, and
        ``[propeller] D_p [m], x_P`` (fraction of L), ``k0, k1, k2`` (open-water K_T(J)), when
        given (see :mod:`captive.rudder`).
    facility : captive.conditions.Facility or None
        The ``[facility]`` table: tank, water depth, temperature, scale... (test conditions).
    uncertainty : captive.uncertainty.UncertaintyInputs or None
        The ``[uncertainty]`` table: the elemental (Type B) sources and their distributions.
    nu : float or None
        Kinematic viscosity [m^2/s]: ``[water] nu``, or the ITTC table's at the facility's
        water temperature.
    rho_given, nu_given : bool
        Whether rho and nu were given in ``[water]`` (else taken from the ITTC tables).
    pmm : captive.pmm.PMMData or None
        The oscillatory (PMM) runs of the campaign, reduced to whole cycles with their
        kinematics and fluid forces (see :mod:`captive.pmm`); None without PMM runs.
    """
    _brief = ("name", "ship", "condition", "rho", "n_runs", "runs")

    name: str
    ship: Ship
    condition: LoadCondition
    rho: float
    runs: pd.DataFrame = field(repr=False)
    inertia_corrected: bool = False
    rig_mass: float = 0.0
    path: Path | None = None
    rudder: Mapping[str, float] | None = None
    propeller: Mapping[str, float] | None = None
    facility: Any = field(default=None, repr=False, compare=False)
    uncertainty: Any = field(default=None, repr=False, compare=False)
    nu: float | None = None
    rho_given: bool = True
    nu_given: bool = False
    pmm: Any = field(default=None, repr=False, compare=False)
    rig_x_G: float | None = None

    # --- derived particulars --------------------------------------------------------------------
    @property
    def k(self) -> float:
        """Aspect ratio k = 2 d_m / L."""
        return 2.0 * self.condition.d_m / self.ship.L

    @property
    def trim_ratio(self) -> float:
        """tau / d_m, trim by the stern positive."""
        return self.condition.trim / self.condition.d_m

    @property
    def mass_prime(self) -> float | None:
        """m' = m / (0.5 rho L^2 d_m), or None without a mass."""
        if self.condition.mass is None:
            return None
        return self.condition.mass / mass_scale("L*d", self.rho, self.ship.L, self.condition.d_m)

    @property
    def n_runs(self) -> int:
        data = data_of(self, "runs")
        return len(data["run"]) if data is not None else len(self.runs)

    def column(self, name: str) -> np.ndarray:
        """One column of :attr:`runs` as an array (without making the table when it is not
        made yet: the validated columns it is made from are kept until then).

        Raises
        ------
        KeyError
            For a column the runs do not have.
        """
        data = data_of(self, "runs")
        if data is not None:
            return data[name]
        return self.runs[name].to_numpy()

    def has_column(self, name: str) -> bool:
        """Whether :attr:`runs` has the column ``name``."""
        data = data_of(self, "runs")
        return name in data if data is not None else name in self.runs.columns

    @cached_property
    def has_rat(self) -> bool:
        return bool((self.column("test") == "RAT").any())

    @cached_property
    def inertia_removed(self) -> str:
        """What rigid-body inertia was taken out of the readings, in words."""
        if not self.has_rat:
            return "none needed (OTT only: r' = 0)"
        if self.inertia_corrected:
            return "none: delivered readings were already fluid forces"
        m, x_g = combined_mass(self.condition.mass or 0.0, self.condition.x_G or 0.0,
                               self.rig_mass, self.rig_x_G)
        rig = (f" (model {self.condition.mass:g} kg at x_G = {self.condition.x_G:g} m, rig "
               f"{self.rig_mass:g} kg at {self.rig_x_G:g} m)"
               if self.rig_mass and self.rig_x_G is not None else "")
        return (f"rigid-body m u r, m x_G u r, m v r + m x_G r^2 with m = {m:g} kg, "
                f"x_G = {x_g:g} m{rig}")

    @property
    def conventions(self) -> Conventions:
        return Conventions(system="L*d", basis="beta", inertia_removed=self.inertia_removed)

    @property
    def beta(self) -> np.ndarray:
        """Drift angle of each run. [rad]"""
        return self.column("beta")

    @property
    def r_prime(self) -> np.ndarray:
        return self.column("r_prime")

    def particulars(self) -> dict[str, Any]:
        """Plain values of the ship and condition (for reports and formulas)."""
        c = self.condition
        return {"ship": self.ship.name, "condition": c.label, "L": self.ship.L, "B": self.ship.B,
                "d_m": c.d_m, "trim": c.trim, "C_B": c.C_B, "mass": c.mass, "x_G": c.x_G,
                "rho": self.rho, "k": self.k, "trim_ratio": self.trim_ratio,
                "mass_prime": self.mass_prime, "sections": self.ship.sections}

    # --- construction ---------------------------------------------------------------------------
    @classmethod
    def from_runs(cls, runs: pd.DataFrame, *, ship: Ship, condition: LoadCondition,
                  rho: float, name: str | None = None, inertia_corrected: bool = False,
                  rig_mass: float = 0.0, source: str = "runs",
                  path: Path | None = None, header_lines: int = 1,
                  particulars_source: str | None = None,
                  rudder: Mapping[str, float] | None = None,
                  propeller: Mapping[str, float] | None = None,
                  rig_x_G: float | None = None, copy: bool = True) -> Campaign:
        """Validate a table of runs (columns as in ``runs.csv``) and build a campaign.

        ``source`` names the table in error messages (a file path when loaded from disk);
        ``header_lines`` is the number of file lines above the first data row, so that errors
        name the file's own line numbers; ``particulars_source`` names where the particulars
        came from (default: ``source``); ``rig_x_G`` is the rig mass's centre of gravity
        (default: the model's x_G); ``copy=False`` uses the table's numeric columns as they
        are, not copies (for a table nobody else holds: :func:`load_campaign`'s own).
        """
        where = particulars_source or source
        _check_particulars(ship, condition, rho, rig_mass, where)
        columns = _validate_runs(runs, source, header_lines, copy=copy)
        has_rat = bool((columns["test"] == "RAT").any())
        if has_rat and not inertia_corrected:
            if condition.mass is None:
                raise CampaignError(
                    f"{where}: RAT runs need inertia removal but [condition] mass is not given "
                    "(give the model mass, or set [records] inertia_corrected = true)")
            if condition.x_G is None:
                raise CampaignError(
                    f"{where}: RAT runs need inertia removal but [condition] x_G is not given")
        _check_mass(ship, condition, rho, where)

        beta = np.deg2rad(columns["beta_deg"])
        X, Y, N = columns["X"], columns["Y"], columns["N"]
        if has_rat and not inertia_corrected:
            mass, x_g = combined_mass(float(condition.mass),  # type: ignore[arg-type]
                                      float(condition.x_G),  # type: ignore[arg-type]
                                      rig_mass, rig_x_G)
            X, Y, N = remove_rigid_body_inertia(
                X, Y, N, columns["U"], beta, columns["r_prime"], length=ship.L,
                mass=mass, x_g=x_g)
        Xp, Yp, Np = nondimensionalise(X, Y, N, rho=rho, length=ship.L, draft=condition.d_m,
                                       speed=columns["U"], system="L*d")
        columns.update({"beta": beta, "X_H": X, "Y_H": Y, "N_H": N,
                        "X_prime": Xp, "Y_prime": Yp, "N_prime": Np})
        for values in columns.values():       # the kept columns are read, never written
            values.flags.writeable = False
        table = Deferred(lambda: pd.DataFrame(columns, index=pd.Index(columns["run"],
                                                                      dtype=object)), columns)
        return cls(name=name or ship.name, ship=ship, condition=condition, rho=float(rho),
                   runs=table, inertia_corrected=bool(inertia_corrected),
                   rig_mass=float(rig_mass), path=path,
                   rudder=dict(rudder) if rudder is not None else None,
                   propeller=dict(propeller) if propeller is not None else None,
                   rig_x_G=None if rig_x_G is None else float(rig_x_G))

    def _repr_html_(self) -> str:
        c = self.condition
        counts = self.runs["test"].value_counts().to_dict()
        return (f"<b>Campaign {_html(self.name)}</b>: ship {_html(self.ship.name)} "
                f"(L = {self.ship.L:g} m, B = {self.ship.B:g} m), {_html(c.label or 'condition')} "
                f"d_m = {c.d_m:g} m, trim = {c.trim:g} m, C_B = {c.C_B:g}, k = {self.k:.4f}; "
                f"{counts.get('OTT', 0)} OTT and {counts.get('RAT', 0)} RAT runs")


# The runs table is made when first read; until then Campaign.column reads the validated columns.
defer_fields(Campaign, ("runs",))


def _html(text: str) -> str:
    import html

    return html.escape(str(text))


# --- loading from disk ----------------------------------------------------------------------------

def load_campaign(path: str | Path) -> Campaign:
    """Load and validate a campaign directory (``campaign.toml`` and ``runs.csv``).

    Parameters
    ----------
    path : str or Path
        The campaign directory, or its ``campaign.toml``.

    Raises
    ------
    CampaignError
        For a missing file, key or column, a non-numeric or missing value, U <= 0,
        ``|beta| >= 90 deg``, an OTT run with r_prime != 0, RAT runs needing inertia removal
        without a mass, or duplicate run ids; the message names the file, row and field.

    Warns
    -----
    CampaignWarning
        When the mass and rho C_B L B d_m disagree by more than 2 %, and for unknown keys.
    """
    path = Path(path)
    if path.name == "campaign.toml":
        path = path.parent
    if not path.exists():
        raise CampaignError(f"{path}: no such campaign directory")
    if not path.is_dir():
        raise CampaignError(f"{path}: not a directory (a campaign is a directory holding "
                            "campaign.toml and runs.csv)")
    toml_path = path / "campaign.toml"
    meta = _read_toml(toml_path)
    ship, condition, rho, records, name = _particulars_from_toml(meta, toml_path)
    appendages = _appendages_from_toml(meta, toml_path)
    if "raw" in records:
        campaign = _campaign_from_raw(path, toml_path, records, ship, condition, rho,
                                      name or display_text(path.resolve().name), appendages)
    else:
        runs_path = path / records.get("runs", "runs.csv")
        runs, header_lines = _read_runs_csv(runs_path)
        campaign = Campaign.from_runs(
            runs, ship=ship, condition=condition, rho=rho,
            name=name or display_text(path.resolve().name),
            inertia_corrected=records.get("inertia_corrected", False),
            rig_mass=records.get("rig_mass", 0.0), source=str(runs_path), path=path,
            header_lines=header_lines, particulars_source=str(toml_path),
            rig_x_G=records.get("rig_x_G"), copy=False,
            **appendages)
    campaign = _with_conditions(campaign, meta, toml_path)
    log.debug("loaded %s from %s: %d runs", campaign.name, toml_path, campaign.n_runs)
    return campaign


def _with_conditions(campaign: Campaign, meta: Mapping[str, Any], toml_path: Path) -> Campaign:
    """Attach [facility], the water's viscosity and [uncertainty]; check the test conditions."""
    from .conditions import facility_from_toml, test_conditions
    from .uncertainty import inputs_from_toml

    facility = facility_from_toml(meta, toml_path)
    water = meta.get("water", {})
    props = facility.water_properties() if facility is not None else None
    nu = water.get("nu", props.nu if props is not None else None)
    if isinstance(nu, bool) or (nu is not None and not (isinstance(nu, int | float)
                                                        and math.isfinite(nu) and nu > 0)):
        raise CampaignError(f"{toml_path}: [water] nu is {nu!r}, must be a positive number")
    if props is not None and "rho" in water and abs(water["rho"] - props.rho) > 0.005 * props.rho:
        warn(f"{toml_path}: [water] rho = {water['rho']:g} kg/m^3 differs from the "
                      f"ITTC table's {props.rho:.6g} kg/m^3 for {props.kind} water at "
                      f"{props.temperature:g} deg C by more than 0.5 %", CampaignWarning)
    inputs = inputs_from_toml(meta, toml_path)
    campaign = _replace(
        campaign, facility=facility, uncertainty=inputs,
        nu=float(nu) if nu is not None else None, rho_given="rho" in water,
        nu_given="nu" in water)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        test_conditions(campaign, warn=True)
    for w in caught:                       # re-issued here so that they point at the caller
        warn(str(w.message), w.category)
    return campaign


def _campaign_from_raw(path: Path, toml_path: Path, records: Mapping[str, Any], ship: Ship,
                       condition: LoadCondition, rho: float, name: str,
                       appendages: Mapping[str, Any] | None = None) -> Campaign:
    """``[records] raw``: reduce a folder of raw records (or read a tank's reduced table) with
    ``[records] profile``, then validate the runs like ``runs.csv``. The reduced runs keep
    their standard errors (``X_se``, ``Y_se``, ``N_se`` ...) and quality flags as columns."""
    from .io import load_profile, read_table  # io and reduce sit above campaign: import late
    from .reduce import reduce_directory

    if "profile" not in records:
        raise CampaignError(f"{toml_path}: [records] raw needs [records] profile, the facility "
                            "profile that says how to read the records")
    local = path / records["profile"]
    profile = load_profile(local if local.is_file() else records["profile"])
    raw = path / records["raw"]
    inertia_corrected = records.get("inertia_corrected", False)
    if raw.is_file() and profile.table and profile.table.get("kind") == "pmm":
        from .pmm.campaign import pmm_campaign  # a delivered table of PMM harmonics
        return pmm_campaign(path, toml_path, raw, profile, None, (), ship=ship,
                            condition=condition, rho=rho, name=name,
                            inertia_corrected=inertia_corrected,
                            rig_mass=records.get("rig_mass", 0.0))
    if raw.is_file() and profile.table:
        runs = read_table(raw, profile, rho=rho, length=ship.L, draft=condition.d_m)
        inertia_corrected = inertia_corrected or runs.attrs["inertia_corrected"]
    elif raw.is_dir():
        reduction = reduce_directory(raw, profile, length=ship.L, progress=False)
        if reduction.pmm_records:                  # oscillatory records: captive.pmm
            from .pmm.campaign import pmm_campaign
            return pmm_campaign(path, toml_path, raw, profile, reduction.table,
                                reduction.pmm_records, ship=ship, condition=condition,
                                rho=rho, name=name, inertia_corrected=inertia_corrected,
                                rig_mass=records.get("rig_mass", 0.0))
        runs = reduction.table
    else:
        raise CampaignError(f"{toml_path}: [records] raw = {records['raw']!r}: {raw} is not a "
                            "directory of raw records (nor a table, for a profile with [table])")
    return Campaign.from_runs(runs, ship=ship, condition=condition, rho=rho, name=name,
                              inertia_corrected=inertia_corrected,
                              rig_mass=records.get("rig_mass", 0.0), source=str(raw), path=path,
                              rig_x_G=records.get("rig_x_G"), **(appendages or {}))


def _short(value: Any, limit: int = 40) -> str:
    """``repr(value)`` cut to ``limit`` characters, for messages about huge values."""
    text = repr(value) if not isinstance(value, int) or abs(value) < 10**limit else (
        f"an integer of {len(str(abs(value)))} digits")
    return text if len(text) <= limit + 10 else text[:limit] + "..."


def _read_toml(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise CampaignError(f"{path}: missing file (a campaign directory needs campaign.toml)")
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise CampaignError(f"{path}: not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise CampaignError(f"{path}: not valid UTF-8 text: {exc}") from None
    except OSError as exc:
        raise CampaignError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    except (ValueError, RecursionError) as exc:     # a 5,000-digit number, nesting too deep
        raise CampaignError(f"{path}: not valid TOML: {type(exc).__name__}: "
                            f"{str(exc)[:200]}") from None


def _particulars_from_toml(meta: Mapping[str, Any], path: Path
                           ) -> tuple[Ship, LoadCondition, float, dict[str, Any], str | None]:
    values: dict[str, dict[str, Any]] = {}
    for table, keys in _SCHEMA.items():
        section = meta if table == "" else meta.get(table, {})
        if table and table not in meta and any(req for _, req in keys.values()):
            raise CampaignError(f"{path}: missing table [{table}]")
        if not isinstance(section, Mapping):
            raise CampaignError(f"{path}: {table} must be a table ([{table}])")
        values[table] = {}
        for key, (kind, required) in keys.items():
            where = f"[{table}] {key}" if table else key
            if key not in section:
                if required:
                    raise CampaignError(f"{path}: missing key {where}")
                continue
            values[table][key] = _typed(section[key], kind, path, where)
        known = set(keys) | (set(_SCHEMA) - {""} | _OTHER_TABLES if table == ""
                             else set())
        for key in section:
            if key not in known:
                where = f"[{table}] {key}" if table else key
                warn(f"{path}: unknown key {where} is ignored", CampaignWarning)
    ship = Ship(name=values["ship"]["name"], L=values["ship"]["L"], B=values["ship"]["B"],
                sections=_sections_key(values["ship"].get("sections"), path))
    cond = values["condition"]
    condition = LoadCondition(d_m=cond["d_m"], C_B=cond["C_B"], trim=cond.get("trim", 0.0),
                              mass=cond.get("mass"), x_G=cond.get("x_G"),
                              label=cond.get("label", ""), I_z=cond.get("I_z"),
                              k_zz=cond.get("k_zz"))
    rho = values["water"].get("rho")
    if rho is None:
        rho = _rho_from_facility(meta, path)
    return ship, condition, rho, values["records"], values[""].get("name")


def _rho_from_facility(meta: Mapping[str, Any], path: Path) -> float:
    """[water] rho left out: the ITTC table's at [facility] water_temperature."""
    from .conditions import facility_from_toml

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # warned when the campaign reads [facility]
        facility = facility_from_toml(meta, path)
    props = facility.water_properties() if facility is not None else None
    if props is None:
        what = "key [water] rho" if "water" in meta else "table [water] (with rho)"
        raise CampaignError(f"{path}: missing {what} (or give [facility] water_temperature "
                            "for the ITTC fresh/sea water tables)")
    return props.rho


def _appendages_from_toml(meta: Mapping[str, Any], path: Path
                          ) -> dict[str, dict[str, float] | None]:
    """``{"rudder": ..., "propeller": ...}``: the validated tables, None where not given."""
    out: dict[str, dict[str, float] | None] = {}
    for table, required in _APPENDAGE_REQUIRED.items():
        section = meta.get(table)
        if not isinstance(section, Mapping):     # absent (a non-table was reported already)
            out[table] = None
            continue
        missing = [k for k in required if k not in section]
        if missing:
            raise CampaignError(f"{path}: [{table}] lacks {', '.join(missing)} (a [{table}] "
                                f"table needs {', '.join(required)})")
        values = {k: _typed(section[k], float, path, f"[{table}] {k}")
                  for k in _SCHEMA[table] if k in section}
        for key, value in values.items():
            if key in _APPENDAGE_POSITIVE and value <= 0:
                raise CampaignError(f"{path}: [{table}] {key} is {value!r}, must be positive")
        for key in ("x_R", "x_P"):
            if key in values and not -1.0 <= values[key] <= 1.0:
                raise CampaignError(f"{path}: [{table}] {key} is {values[key]!r}: it is a "
                                    "fraction of L from midship (e.g. -0.5), not metres")
        out[table] = values
    return out


def _sections_key(value: str | None, path: Path) -> str | None:
    """``[ship] sections``: a packaged hull name, or a CSV path relative to campaign.toml."""
    if value is None:
        return None
    from .slender.geometry import packaged_hulls  # geometry sits beside, not below, campaign

    if value in packaged_hulls():
        return value
    target = path.parent / value
    if not target.is_file():
        raise CampaignError(f"{path}: [ship] sections = {value!r}: {target} is not a file nor "
                            f"a packaged hull form ({', '.join(packaged_hulls())})")
    return str(target)


def _typed(value: Any, kind: type, path: Path, where: str) -> Any:
    if kind is bool:
        if not isinstance(value, bool):
            raise CampaignError(f"{path}: {where} is {value!r}, not true or false")
        return value
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise CampaignError(f"{path}: {where} is {_short(value)}, not a number")
        try:
            number = float(value)
        except OverflowError:
            raise CampaignError(f"{path}: {where} is {_short(value)}, too large a number") from None
        if not math.isfinite(number):
            raise CampaignError(f"{path}: {where} is {value!r}, not a finite number")
        return number
    if not isinstance(value, str):
        raise CampaignError(f"{path}: {where} is {value!r}, not a string")
    return value


def _read_runs_csv(path: Path) -> tuple[pd.DataFrame, int]:
    """The runs table as text, and the number of file lines above its first data row.

    Lines starting with ``#`` before the header are comments (a file header).
    """
    if not path.is_file():
        raise CampaignError(f"{path}: missing file (a campaign directory needs runs.csv)")
    try:
        with path.open(encoding="utf-8-sig", newline="") as fh:
            comments = 0
            header_line = ""
            for line in fh:
                if not line.lstrip().startswith("#"):
                    header_line = line
                    break
                comments += 1
        header = next(csv.reader([header_line]), []) if header_line.strip() else []
        _check_duplicate_columns([c.strip() for c in header], f"{path}: line {comments + 1}")
        options = dict(keep_default_na=False, skipinitialspace=True, skiprows=comments,
                       encoding="utf-8-sig")
        # Fast path: the numeric columns parse as numbers, run and test as text. Anything
        # else (an empty cell or a word among numbers; run ids that look like numbers) is read
        # again, as text where it must be quoted as written. (Letting pandas infer the types
        # and checking them is quicker than naming the text columns' dtype.)
        frame = pd.read_csv(path, **options)
        kinds = {c: t.kind for c, t in zip(frame.columns, frame.dtypes, strict=True)}
        if not all(kinds.get(c) in ("f", "i", "u", "b") for c in NUMERIC_COLUMNS) or not all(
                np.isfinite(frame[c].to_numpy(dtype=float)).all()
                for c in NUMERIC_COLUMNS if kinds[c] == "f"):
            frame = pd.read_csv(path, dtype=str, **options)
        elif kinds.get("run", "O") != "O" or kinds.get("test", "O") != "O":
            # (run and test as object: the text as read, not pandas string arrays)
            frame = pd.read_csv(path, dtype={"run": object, "test": object}, **options)
    except pd.errors.EmptyDataError:
        raise CampaignError(f"{path}: empty file (expected a header row "
                            f"{','.join(REQUIRED_COLUMNS)} and one row a run)") from None
    except (pd.errors.ParserError, UnicodeDecodeError, csv.Error) as exc:
        raise CampaignError(f"{path}: cannot be read as CSV: "
                            f"{' '.join(str(exc).split())}") from None
    except (CaptiveError, KeyboardInterrupt):
        raise
    except Exception as exc:  # noqa: BLE001 - whatever else pandas raises for a damaged file
        raise CampaignError(f"{path}: cannot be read as CSV: {type(exc).__name__}: "
                            f"{' '.join(str(exc).split())}") from None
    return frame, comments + 1


def _check_duplicate_columns(names: list[str], where: str) -> None:
    seen: dict[str, int] = {}
    for j, name in enumerate(names):
        if name in seen and name != "":
            raise CampaignError(f"{where}: column {name!r} appears twice (columns "
                                f"{seen[name] + 1} and {j + 1}): which one holds the values?")
        seen[name] = j


# --- validation ------------------------------------------------------------------------------

def _check_particulars(ship: Ship, condition: LoadCondition, rho: float, rig_mass: float,
                       source: str) -> None:
    numbers = {"[ship] L": ship.L, "[ship] B": ship.B, "[condition] d_m": condition.d_m,
               "[condition] C_B": condition.C_B, "[condition] trim": condition.trim,
               "[condition] mass": condition.mass, "[condition] x_G": condition.x_G,
               "[water] rho": rho, "[records] rig_mass": rig_mass}
    for where, value in numbers.items():
        if value is None and where in ("[condition] mass", "[condition] x_G"):
            continue
        if isinstance(value, bool) or not isinstance(value, Real):
            raise CampaignError(f"{source}: {where} is {_short(value)}, not a number")
        if not math.isfinite(value):
            raise CampaignError(f"{source}: {where} is {value!r}, not a finite number")
    positive = {"[ship] L": ship.L, "[ship] B": ship.B, "[condition] d_m": condition.d_m,
                "[condition] C_B": condition.C_B, "[water] rho": rho}
    if condition.mass is not None:
        positive["[condition] mass"] = condition.mass
    for key in ("I_z", "k_zz"):
        if getattr(condition, key) is not None:
            positive[f"[condition] {key}"] = getattr(condition, key)
    for where, value in positive.items():
        if not (value > 0 and math.isfinite(value)):
            raise CampaignError(f"{source}: {where} is {value!r}, must be positive")
    if condition.C_B > 1:
        raise CampaignError(f"{source}: [condition] C_B is {condition.C_B!r}, must be at most 1")
    if rig_mass < 0:
        raise CampaignError(f"{source}: [records] rig_mass is {rig_mass!r}, must not be negative")
    values = {**positive, "[records] rig_mass": rig_mass}
    if condition.x_G is not None:
        values["[condition] x_G"] = condition.x_G
    for where, value in values.items():
        _check_range(value, where.split()[-1], source, where)
    if abs(condition.trim) >= 2 * condition.d_m:
        raise CampaignError(f"{source}: [condition] trim is {condition.trim!r} m, which puts one "
                            f"end out of the water at d_m = {condition.d_m!r} m")


def _check_range(value: float, key: str, source: str, where: str, unit: str = "") -> None:
    """A value inside :data:`RANGES` (what keeps the non-dimensional scales finite)."""
    low, high = RANGES[key]
    if not low <= value <= high:
        raise CampaignError(f"{source}: {where} is {value!r}{unit}, outside the range captive "
                            f"accepts, {low:g} to {high:g}{unit} (beyond it the non-dimensional "
                            "scales would overflow or underflow)")


def _check_mass(ship: Ship, condition: LoadCondition, rho: float, source: str) -> None:
    if condition.mass is None:
        return
    displacement = rho * condition.C_B * ship.L * ship.B * condition.d_m
    if abs(condition.mass - displacement) > MASS_TOLERANCE * displacement:
        warn(
            f"{source}: [condition] mass = {condition.mass:g} kg disagrees with "
            f"rho C_B L B d_m = {displacement:.4g} kg by "
            f"{100 * (condition.mass / displacement - 1):+.1f} % (more than "
            f"{100 * MASS_TOLERANCE:g} %): check the particulars", CampaignWarning)


def _validate_runs(runs: pd.DataFrame, source: str, header_lines: int = 1, *,
                   copy: bool = True) -> dict[str, np.ndarray]:
    """The validated columns of a runs table (numbers as float arrays), in their order."""
    if not isinstance(runs, pd.DataFrame):
        raise CampaignError(f"{source}: runs must be a table (pandas DataFrame)")

    def _row_label(i: int) -> str:     # i: 0-based data row
        return f"row {i + 1} (line {i + 1 + header_lines})"

    table = runs
    names = [str(c).strip() for c in table.columns]
    _check_duplicate_columns(names, source)
    missing = [c for c in REQUIRED_COLUMNS if c not in names]
    if missing:
        raise CampaignError(f"{source}: missing column{'s' if len(missing) > 1 else ''} "
                            f"{', '.join(missing)} (need {','.join(REQUIRED_COLUMNS)})")
    if len(table) == 0:
        raise CampaignError(f"{source}: no runs")
    if table.columns.is_unique:              # (after the check above: column by column)
        columns: dict[str, np.ndarray] = {
            name: values.to_numpy() for name, (_, values) in zip(names, table.items(),
                                                                  strict=True)}
    else:
        columns = {name: table.iloc[:, j].to_numpy() for j, name in enumerate(names)}

    run_list = [str(v).strip() for v in columns["run"]]
    distinct = set(run_list)                     # (one pass in C: the checks below are rare)
    if "" in distinct or not distinct.isdisjoint(_NAN_SPELLINGS):
        for i, r in enumerate(run_list):
            if r == "" or r.lower() == "nan":
                raise CampaignError(f"{source}: {_row_label(i)}: run is empty")
    run = np.array(run_list, dtype=object)
    columns["run"] = run
    for col in NUMERIC_COLUMNS:
        columns[col] = _numeric_column(columns[col], col, run, source, _row_label, copy=copy)
    for col in RUDDER_COLUMNS + MEASURED_COLUMNS:
        if col in columns:
            columns[col] = _numeric_column(columns[col], col, run, source, _row_label,
                                           allow_missing=col in MEASURED_COLUMNS)

    raw_tests = columns["test"]
    tests = _test_types(raw_tests)
    if not set(tests) <= set(TEST_TYPES):
        for i, test in enumerate(tests):
            if test not in TEST_TYPES:
                raise CampaignError(f"{source}: {_row_label(i)} (run {run[i]}): test is "
                                    f"{raw_tests[i]!r}, not OTT or RAT")
    columns["test"] = tests

    if len(distinct) < len(run_list):
        dup = pd.Series(run).duplicated(keep=False).to_numpy()
        first = run[dup][0]
        rows = [_row_label(int(i)) for i in np.flatnonzero(run == first)]
        raise CampaignError(f"{source}: duplicate run id {first!r} in {' and '.join(rows)}")

    U, beta_deg, r_prime = columns["U"], columns["beta_deg"], columns["r_prime"]
    checks = [
        (U <= 0, "U is {v!r} m/s, must be positive", U),
        (np.abs(beta_deg) >= 90, "beta_deg is {v!r}, |beta| must be below 90 deg", beta_deg),
        ((tests == "OTT") & (r_prime != 0), "r_prime is {v!r} in an OTT run, must be 0",
         r_prime),
        ((tests == "RAT") & (r_prime == 0),
         "r_prime is 0 in a RAT run (L/R of a rotating arm is never 0)", r_prime),
    ]
    if "delta" in columns:
        checks.append((np.abs(columns["delta"]) >= 90,
                       "delta is {v!r} deg, |delta| must be below 90 deg", columns["delta"]))
    for bad, message, values in checks:
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise CampaignError(f"{source}: {_row_label(i)} (run {run[i]}): "
                                + message.format(v=float(values[i])))
    for col, unit in (("U", " m/s"), ("r_prime", ""), ("X", " N"), ("Y", " N"), ("N", " N m")):
        low, high = RANGES[col]
        values = columns[col]
        bad = (values < low) | (values > high)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            _check_range(float(values[i]), col, f"{source}: {_row_label(i)} (run {run[i]})", col,
                         unit)
    return columns


# "nan" in any case, as a run id (what an empty cell reads as): refused
_NAN_SPELLINGS = frozenset("".join(c) for c in __import__("itertools").product(
    *zip("nan", "NAN", strict=True)))


def _test_types(raw: np.ndarray) -> np.ndarray:
    """Each run's test type as written, stripped and in capitals (an object array of str)."""
    codes, uniques = pd.factorize(raw, use_na_sentinel=False)  # few distinct values: map them
    mapped = np.array([str(v).strip().upper() for v in uniques], dtype=object)
    return mapped[codes]


def _numeric_column(values: np.ndarray, name: str, run_ids: np.ndarray, source: str,
                    row_label: Callable[[int], str], allow_missing: bool = False,
                    copy: bool = True) -> np.ndarray:
    if values.dtype.kind in "fiu":                 # numbers already (not bool, not text)
        values = values.astype(float, copy=copy)
        if not allow_missing and np.isfinite(values).all():
            return values
        column = pd.Series(values)
    else:
        column = pd.Series(values)
        values = pd.to_numeric(column, errors="coerce").to_numpy(dtype=float)
    bad = ~np.isfinite(values)
    if allow_missing:           # an empty cell (or NaN in memory): not measured in that run
        empty = column.isna().to_numpy() | (column.astype(str).str.strip() == "").to_numpy()
        bad &= ~empty
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raw = column.iloc[i]
        what = "empty" if str(raw).strip() == "" else f"{raw!r}, not a finite number"
        raise CampaignError(f"{source}: {row_label(i)} (run {run_ids[i]}): {name} is {what}")
    return values
