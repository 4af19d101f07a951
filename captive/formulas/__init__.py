"""Approximate formulae for hydrodynamic derivatives, one module per source, and their registry.

Each registered :class:`FormulaSet` records its source, equations, the model form and conventions
of its outputs, and the range of hull forms it was derived from; :func:`estimate` notes when a
ship lies outside that range (an extrapolation) and when a quantity a set needs is missing.

=============  ============  ==============================================================
set            model form    outputs (all L*d system, measured / fluid-force convention)
=============  ============  ==============================================================
inoue1981      inoue1981     Yb, Yr, Nb, Nr; beta form, ``N' = Nb b - Nr r'`` (Nr > 0)
kijima1990     kijima1990    Yb ... Nbrr; beta form, ``N' = Nb b + Nr r' + ...`` (Nr < 0)
clarke1983     linear        Yb, Yr, Nb, Nr; published in v form, L^2: converted (see module)
yoshimura2012  mmg_cubic     Yv ... Nrrr, Xvv, Xvvvv; v form
slender_body   inoue1981     Yb, Yr, Nb, Nr from the hull's geometry (paper section 4.2-4.3)
=============  ============  ==============================================================

Beside the hull sets (``kind = "hull"``) the registry holds sets of another kind:
``mmg_interaction`` (``kind = "rudder-propeller"``) gives published estimates of the MMG rudder
and propeller parameters (f_alpha, t_R, a_H, epsilon: :mod:`captive.formulas.mmg_interaction`).
They are not hull derivatives of a model form: :func:`estimate_all` returns the hull sets unless
asked for another kind, and the hull comparisons use :func:`hull_sets`.

Every set reports *measured* derivatives (the fluid force as a captive test measures it, added
mass inside Y'_r), the convention of :func:`captive.fit.fit`. The sense each source publishes
its rotary derivatives in, and why (``docs/methods/formulae-sources.rst``):

=============  ===============  ==========================================================
set            Y'_r published   why
=============  ===============  ==========================================================
inoue1981      measured         fitted to the measured bare-hull forces of RAT runs (sec. 2.2,
                                Figs 2.4-2.5); (2-3)/(3-1) agree with them
kijima1990     MMG              ``Y'_r - (m' + m'_x)`` is regressed: ``(m + m_x) u r`` is on the
                                left of his equations; measured = ``m' - 1.5 C_B B/L``
clarke1983     measured         regression of rotating-arm and PMM measurements of the force
yoshimura2012  MMG              ``Y'_r = m'_x + 0.5 C_B B/L``, the MMG standard's hull force;
                                measured = ``0.5 C_B B/L``
=============  ===============  ==========================================================

N'_r is the same in both senses (the MMG equations carry no ideal-fluid yaw moment in steady
turning). The MMG-sense Y'_r of Kijima, Yoshimura & Masumoto and Inoue is available from their
modules with ``convention="mmg"``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..conventions import mass_scale
from ..errors import FormulaError
from . import clarke1983, inoue1981, kijima1990, mmg_interaction, yoshimura2012
from ._forces import LINEAR_NAMES, model_forces, paper_linear_derivatives

__all__ = ["FormulaSet", "REGISTRY", "Estimate", "LINEAR_NAMES", "TABLE1_RANGE", "estimate",
           "estimate_all", "form_parameters", "hull_sets", "load_particulars", "model_forces",
           "paper_linear_derivatives", "particulars_of", "register"]

# Table 1 of Inoue, Hirano & Kijima (1981): the extremes of its ten ships in all conditions.
TABLE1_RANGE = {"C_B": (0.49, 0.84), "L/B": (4.49, 6.82), "B/d": (2.37, 6.25),
                "tau/d_m": (0.0, 0.70)}
# Eq (4-22) was drawn through the trimmed conditions of Tables 1 and 2 (Figs 4.1-4.4: twelve
# ships, Todd's Series 60 trimmed by the head and by the stern among them).
INOUE_RANGE = {**TABLE1_RANGE, "tau/d_m": (-0.233, 0.933)}
# The same hulls, for formulae published for even keel only.
EVEN_KEEL_RANGE = {**TABLE1_RANGE, "tau/d_m": (0.0, 0.0)}

_TABLE1_NOTE = "Table 1 of Inoue, Hirano & Kijima (1981): ten 2.5 m models A-J, all conditions"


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


@dataclass(frozen=True)
class Estimate:
    """Formula values for one ship and condition, with any notes (out of range, missing data)."""

    formula_set: str
    values: dict[str, float]
    notes: tuple[str, ...] = ()


REGISTRY: dict[str, FormulaSet] = {}


def register(formula_set: FormulaSet) -> FormulaSet:
    """Add a formula set to :data:`REGISTRY` (replacing one of the same name)."""
    REGISTRY[formula_set.name] = formula_set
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


# --- the sets ---------------------------------------------------------------------------------

def _displacement_mass_prime(p: Mapping[str, Any]) -> float:
    # m' of the displaced water: rho C_B L B d / (0.5 rho L^2 d) = 2 C_B B / L
    return 2.0 * p["C_B"] * p["B"] / p["L"]


def _mass_prime(p: Mapping[str, Any]) -> float:
    m = p.get("mass_prime")
    return float(m) if m is not None and math.isfinite(m) else _displacement_mass_prime(p)


def _kijima_notes(p: Mapping[str, Any]) -> list[str]:
    notes = []
    if p.get("mass_prime") is None:
        notes.append(f"kijima1990 Yr = m' - 1.5 C_B B/L needs m', but no mass is given: used "
                     f"the displaced mass, m' = 2 C_B B/L = {_displacement_mass_prime(p):.4g}")
    notes += kijima1990.trim_notes(p["L"], p["B"], p["d_m"], p["C_B"], p.get("trim") or 0.0,
                                   mass_prime=_mass_prime(p))
    return notes


def _yoshimura_notes(p: Mapping[str, Any]) -> list[str]:
    k = 2.0 * p["d_m"] / p["L"]
    return [f"yoshimura2012 Nr = -0.54 k + k^2 = {-0.54 * k + k * k:.4g} (Kijima 1990's, as two "
            f"public implementations have it); one other has -k (0.54 + k) = "
            f"{-k * (0.54 + k):.4g} (see docs/methods/formulae-sources.rst)"]


register(FormulaSet(
    name="inoue1981",
    source="S. Inoue, M. Hirano, K. Kijima, Hydrodynamic derivatives on ship manoeuvring, "
           "Int. Shipbuilding Progress 28(321), 1981",
    equations="(3-1) even keel, (4-22) trim",
    model="inoue1981",
    compute=lambda p: inoue1981.linear_derivatives(p["L"], p["B"], p["d_m"], p["C_B"],
                                                   p.get("trim", 0.0)),
    valid_range=INOUE_RANGE,
    range_source=_TABLE1_NOTE + " (eqs 2-4, 3-1); trim tau/d_m from Tables 1 and 2 "
                 "(eq 4-22, Figs 4.1-4.4: -0.233 to 0.933)",
))

register(FormulaSet(
    name="kijima1990",
    source="K. Kijima, T. Katsuno, Y. Nakiri, Y. Furukawa, On the manoeuvring performance of a "
           "ship with the parameter of loading condition, J. Soc. Naval Arch. Japan 168, 1990",
    equations="even-keel regressions of the linear and non-linear derivatives, trim factors "
              "(Y'_r reported as measured: Kijima's Y'_r - m'_x = m' - 1.5 C_B B/L)",
    model="kijima1990",
    compute=lambda p: kijima1990.derivatives(p["L"], p["B"], p["d_m"], p["C_B"],
                                             p.get("trim", 0.0), mass_prime=_mass_prime(p)),
    valid_range=TABLE1_RANGE,
    range_source=_TABLE1_NOTE + " (Kijima's own data set was not available to check)",
    needs=("mass_prime",),
    notes=_kijima_notes,
))

register(FormulaSet(
    name="clarke1983",
    source="D. Clarke, P. Gedling, G. Hine, The application of manoeuvring criteria in hull "
           "design using linear theory, Trans. RINA 125, 1983",
    equations="linear velocity derivatives Y'_v, Y'_r, N'_v, N'_r (L^2, v form), reported in "
              "model form linear: Yb = -Y'_v L/d, Yr = Y'_r L/d, Nb = -N'_v L/d, "
              "Nr = -N'_r L/d",
    model="linear",
    compute=lambda p: clarke1983.linear_form_derivatives(p["L"], p["B"], p["d_m"], p["C_B"]),
    valid_range=EVEN_KEEL_RANGE,
    range_source="even keel; hull-form range of Table 1 of Inoue et al. (1981) used as a "
                 "stand-in (Clarke's own data range was not available)",
))

register(FormulaSet(
    name="yoshimura2012",
    source="Y. Yoshimura, Y. Masumoto, Hydrodynamic database and manoeuvring prediction method "
           "with medium high-speed merchant ships and fishing vessels, MARSIM 2012",
    equations="MMG hull derivatives to third order in v' and r', X'_vv, X'_vvvv "
              "(Y'_r reported as measured: Y'_r - m'_x = 0.5 C_B B/L)",
    model="mmg_cubic",
    basis="v",
    compute=lambda p: yoshimura2012.derivatives(p["L"], p["B"], p["d_m"], p["C_B"]),
    notes=_yoshimura_notes,
    valid_range=EVEN_KEEL_RANGE,
    range_source="even keel; hull-form range of Table 1 of Inoue et al. (1981) used as a "
                 "stand-in (the database's own range was not available)",
))

register(FormulaSet(
    name="mmg_interaction",
    kind="rudder-propeller",
    source=f"{mmg_interaction.FUJII}; {mmg_interaction.KIJIMA} (as cited by H. Yasukawa, "
           "Y. Yoshimura, Introduction of MMG standard method for ship maneuvering predictions, "
           "J. Mar. Sci. Technol. 20, 2015)",
    equations="f_alpha = 6.13 Lambda/(Lambda + 2.25); 1 - t_R = 0.28 C_B + 0.55; "
              "a_H = 0.627 C_B - 0.153; epsilon = -156.2 x^2 + 41.6 x - 1.76, x = C_B B/L",
    model="mmg_rudder_propeller",
    compute=mmg_interaction.estimates,
    basis="v",
    added_mass="mmg",
    valid_range=EVEN_KEEL_RANGE,
    range_source="even keel; hull-form range of Table 1 of Inoue et al. (1981) used as a "
                 "stand-in (Kijima's own data set was not available to check)",
    needs=("A_R", "H_R"),
    notes=mmg_interaction.notes,
))
from . import slender_body  # noqa: E402,F401  (registers itself: slender-body theory)
