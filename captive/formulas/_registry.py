"""The registry of formula sets: :class:`FormulaSet`, :func:`register`, :func:`estimate`.

Each formula module registers its set where it is defined (``register(FormulaSet(...))`` at
the end of the module); :mod:`captive.formulas` imports every module of the package, so a new
set is a new module and nothing else.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._repr import Brief
from ..conventions import mass_scale
from ..errors import FormulaError

__all__ = ["EVEN_KEEL_RANGE", "Estimate", "FormulaSet", "INOUE_RANGE", "REGISTRY",
           "TABLE1_NOTE", "TABLE1_RANGE", "displacement_mass_prime", "estimate", "estimate_all",
           "form_parameters", "hull_sets", "load_particulars", "mass_prime_or_displaced",
           "particulars_of", "register"]

# Table 1 of Inoue, Hirano & Kijima (1981): the extremes of its ten ships in all conditions.
TABLE1_RANGE = {"C_B": (0.49, 0.84), "L/B": (4.49, 6.82), "B/d": (2.37, 6.25),
                "tau/d_m": (0.0, 0.70)}
# Eq (4-22) was drawn through the trimmed conditions of Tables 1 and 2 (Figs 4.1-4.4: twelve
# ships, Todd's Series 60 trimmed by the head and by the stern among them).
INOUE_RANGE = {**TABLE1_RANGE, "tau/d_m": (-0.233, 0.933)}
# The same hulls, for formulae published for even keel only.
EVEN_KEEL_RANGE = {**TABLE1_RANGE, "tau/d_m": (0.0, 0.0)}

TABLE1_NOTE = "Table 1 of Inoue, Hirano & Kijima (1981): ten 2.5 m models A-J, all conditions"


@dataclass(frozen=True)
class FormulaSet:
    """A registered set of approximate formulae.

    Attributes
    ----------
    name : str
    source : str
        The publication.
    equations : str
        Equation numbers or a description of the formulae used.
    model : str
        The model form (:data:`captive.models.MODELS`) whose names and signs the outputs use.
    compute : callable
        ``compute(particulars) -> {coefficient name: value}``; ``particulars`` is a mapping with
        ``L, B, d_m, C_B, trim`` and, where a set needs it, ``mass_prime``.
    system : {"L*d", "L^2"}
        Non-dimensional system of the outputs.
    basis : {"beta", "v"}
        Derivatives with respect to beta [rad] or to v' = -sin(beta).
    added_mass : {"measured", "mmg"}
        Convention of Y'_r (and X'_vr).
    valid_range : mapping
        ``{parameter: (low, high)}`` over ``C_B, L/B, B/d, tau/d_m``: the hull forms the set
        was derived from.
    range_source : str
        Where ``valid_range`` comes from.
    needs : tuple of str
        Particulars beyond ``L, B, d_m, C_B, trim`` the set uses (e.g. ``"mass_prime"``).
    notes : callable, optional
        ``notes(particulars) -> list of str``: remarks on this estimate (a missing quantity
        replaced, a formula applied beyond its kind of ship...).
    kind : {"hull", "rudder-propeller"}
        ``"hull"``: derivatives of the model form ``model``; ``"rudder-propeller"``: MMG
        rudder and propeller parameters (``model`` then names no model form).
    rank : int
        The set's place in every listing (the registry is ordered by rank, then name): 0 for
        the founding paper's own set, 100 for the others.
    regressions : mapping
        Published regressions of derivatives on one hull-form parameter, ``{name: (parameter,
        polynomial coefficients, highest power first)}`` with the parameter a key of
        :func:`captive.formulas.kijima1990.hull_form_parameters` (``x, e, c``): the across-
        campaign table and figure of the non-linear derivatives draw them
        (:func:`captive.across.nonlinear_derivatives`).
    """

    name: str
    source: str
    equations: str
    model: str
    compute: Callable[[Mapping[str, Any]], dict[str, float]]
    system: str = "L*d"
    basis: str = "beta"
    added_mass: str = "measured"
    valid_range: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    range_source: str = ""
    needs: tuple[str, ...] = ()
    notes: Callable[[Mapping[str, Any]], list[str]] | None = None
    kind: str = "hull"
    rank: int = 100
    regressions: Mapping[str, tuple[str, tuple[float, ...]]] = field(default_factory=dict)

    def out_of_range(self, particulars: Mapping[str, Any]) -> list[str]:
        """Descriptions of the hull-form parameters outside the set's range."""
        values = form_parameters(particulars)
        notes = []
        for key, (lo, hi) in self.valid_range.items():
            v = values[key]
            if not lo - 1e-12 <= v <= hi + 1e-12:
                if lo == hi:
                    notes.append(f"{key} = {v:.3g}, but {self.name} was derived for {key} = "
                                 f"{lo:g} only: the estimate is an extrapolation")
                else:
                    notes.append(f"{key} = {v:.3g} is outside {lo:g}-{hi:g}, the range "
                                 f"{self.name} was derived from: the estimate is an "
                                 "extrapolation")
        return notes


@dataclass(frozen=True, repr=False)
class Estimate(Brief):
    """Formula values for one ship and condition, with any notes (out of range, missing data)."""

    formula_set: str
    values: dict[str, float]
    notes: tuple[str, ...] = ()


REGISTRY: dict[str, FormulaSet] = {}


def register(formula_set: FormulaSet) -> FormulaSet:
    """Add a formula set to :data:`REGISTRY` (replacing one of the same name), in the order of
    the sets' ``rank``, then name."""
    REGISTRY[formula_set.name] = formula_set
    ordered = sorted(REGISTRY.values(), key=lambda fs: (fs.rank, fs.name))
    REGISTRY.clear()
    REGISTRY.update((fs.name, fs) for fs in ordered)
    return formula_set


def form_parameters(p: Mapping[str, Any]) -> dict[str, float]:
    """``C_B``, ``L/B``, ``B/d``, ``tau/d_m`` of a mapping of particulars."""
    return {"C_B": p["C_B"], "L/B": p["L"] / p["B"], "B/d": p["B"] / p["d_m"],
            "tau/d_m": (p.get("trim") or 0.0) / p["d_m"]}


def particulars_of(source: Any) -> dict[str, Any]:
    """The particulars of a campaign, or a mapping completed with ``mass_prime`` and ``k``.

    A mapping needs ``L, B, d_m, C_B`` [m, m, m, -]; ``trim`` [m] defaults to 0; ``mass_prime``
    is taken as given or made from ``mass`` [kg] and ``rho`` [kg/m^3].
    """
    p = dict(source.particulars() if hasattr(source, "particulars") else source)
    missing = [k for k in ("L", "B", "d_m", "C_B") if p.get(k) is None]
    if missing:
        raise FormulaError(f"particulars lack {', '.join(missing)} (need L, B, d_m, C_B)")
    p.setdefault("trim", 0.0)
    p["trim"] = p["trim"] or 0.0
    if p.get("mass_prime") is None and p.get("mass") is not None and p.get("rho"):
        p["mass_prime"] = p["mass"] / mass_scale("L*d", p["rho"], p["L"], p["d_m"])
    p.setdefault("mass_prime", None)
    p.setdefault("k", 2.0 * p["d_m"] / p["L"])
    return p


def load_particulars(path: str | Path) -> dict[str, Any]:
    """Particulars of a ship in one condition from a ``campaign.toml`` (runs not needed).

    ``path`` is the TOML file or a directory holding ``campaign.toml``; its ``[ship]``,
    ``[condition]`` and ``[water]`` tables are read and validated as for a campaign.
    """
    from ..campaign import _particulars_from_toml, _read_toml  # one schema, one validation

    path = Path(path)
    toml_path = path / "campaign.toml" if path.is_dir() else path
    meta = _read_toml(toml_path)
    ship, condition, rho, _, name = _particulars_from_toml(meta, toml_path)
    return particulars_of({
        "name": name or (path.name if path.is_dir() else path.stem),
        "ship": ship.name, "condition": condition.label, "L": ship.L, "B": ship.B,
        "d_m": condition.d_m, "trim": condition.trim, "C_B": condition.C_B,
        "mass": condition.mass, "x_G": condition.x_G, "rho": rho,
        "trim_ratio": condition.trim / condition.d_m, "sections": ship.sections})


def estimate(name: str, source: Any) -> Estimate:
    """Evaluate one registered formula set for a campaign (or a mapping of particulars)."""
    try:
        fs = REGISTRY[name]
    except KeyError:
        raise FormulaError(f"unknown formula set {name!r}; known: {', '.join(REGISTRY)}") from None
    p = particulars_of(source)
    values = {k: float(v) for k, v in fs.compute(p).items()}
    notes = list(fs.notes(p)) if fs.notes is not None else []
    notes += fs.out_of_range(p)
    return Estimate(name, values, tuple(notes))


def estimate_all(source: Any, kind: str = "hull") -> dict[str, Estimate]:
    """Every registered formula set of ``kind`` for a campaign (or a mapping of particulars).

    A campaign's estimates are made once and kept with it (its particulars cannot change);
    each call returns them with their own ``values`` dicts.
    """
    cache = _campaign_cache(source)
    key = (kind, tuple((name, id(fs)) for name, fs in REGISTRY.items()))
    if cache is None or key not in cache:
        found = {name: estimate(name, source) for name, fs in REGISTRY.items()
                 if fs.kind == kind}
        if cache is None:
            return found
        cache[key] = found
    return {name: Estimate(e.formula_set, dict(e.values), e.notes)
            for name, e in cache[key].items()}


def _campaign_cache(source: Any) -> dict[Any, Any] | None:
    """The formula-estimate cache kept in a campaign's ``__dict__`` (None for a mapping)."""
    from ..campaign import Campaign

    if not isinstance(source, Campaign):
        return None
    return source.__dict__.setdefault("_formula_estimates", {})


def hull_sets() -> dict[str, FormulaSet]:
    """The registered sets of hull derivatives (``kind == "hull"``)."""
    return {name: fs for name, fs in REGISTRY.items() if fs.kind == "hull"}


def displacement_mass_prime(p: Mapping[str, Any]) -> float:
    """m' of the displaced water: rho C_B L B d / (0.5 rho L^2 d) = 2 C_B B / L."""
    return 2.0 * p["C_B"] * p["B"] / p["L"]


def mass_prime_or_displaced(p: Mapping[str, Any]) -> float:
    """The particulars' m' when known, else that of the displaced water."""
    m = p.get("mass_prime")
    return float(m) if m is not None and math.isfinite(m) else displacement_mass_prime(p)
