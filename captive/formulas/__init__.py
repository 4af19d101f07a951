"""Approximate formulae for hydrodynamic derivatives, one module per source, and their registry.

Each registered :class:`FormulaSet` records its source, equations, the model form and conventions
of its outputs, and the range of hull forms it was derived from; :func:`estimate` warns when a
ship lies outside that range.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ..errors import CaptiveError
from . import inoue1981

__all__ = ["FormulaSet", "REGISTRY", "Estimate", "estimate", "estimate_all", "register"]

# Table 1 of Inoue, Hirano & Kijima (1981): the extremes of its ten ships in all conditions.
TABLE1_RANGE = {"C_B": (0.49, 0.84), "L/B": (4.49, 6.82), "B/d": (2.37, 6.25),
                "tau/d_m": (0.0, 0.70)}


@dataclass(frozen=True)
class FormulaSet:
    """A registered set of approximate formulae.

    ``compute(particulars)`` takes a mapping with ``L, B, d_m, C_B, trim`` (and, where a set needs
    them, ``mass_prime``, ``x_G``) and returns ``{coefficient name: value}``.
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

    def out_of_range(self, particulars: Mapping[str, Any]) -> list[str]:
        """Descriptions of the hull-form parameters outside the set's range."""
        values = _form_parameters(particulars)
        notes = []
        for key, (lo, hi) in self.valid_range.items():
            v = values[key]
            if not lo <= v <= hi:
                notes.append(f"{key} = {v:.3g} is outside {lo:g}-{hi:g}, the range {self.name} "
                             "was derived from: the estimate is an extrapolation")
        return notes


@dataclass(frozen=True)
class Estimate:
    """Formula values for one ship and condition, with any out-of-range notes."""

    formula_set: str
    values: dict[str, float]
    notes: tuple[str, ...] = ()


REGISTRY: dict[str, FormulaSet] = {}


def register(formula_set: FormulaSet) -> FormulaSet:
    REGISTRY[formula_set.name] = formula_set
    return formula_set


def _form_parameters(p: Mapping[str, Any]) -> dict[str, float]:
    return {"C_B": p["C_B"], "L/B": p["L"] / p["B"], "B/d": p["B"] / p["d_m"],
            "tau/d_m": p.get("trim", 0.0) / p["d_m"]}


def _particulars(source: Any) -> Mapping[str, Any]:
    if hasattr(source, "particulars"):
        return source.particulars()
    return source


def estimate(name: str, source: Any) -> Estimate:
    """Evaluate one registered formula set for a campaign (or a mapping of particulars)."""
    try:
        fs = REGISTRY[name]
    except KeyError:
        raise CaptiveError(f"unknown formula set {name!r}; known: {', '.join(REGISTRY)}") from None
    p = _particulars(source)
    return Estimate(name, fs.compute(p), tuple(fs.out_of_range(p)))


def estimate_all(source: Any) -> dict[str, Estimate]:
    """Every registered formula set for a campaign (or a mapping of particulars)."""
    return {name: estimate(name, source) for name in REGISTRY}


register(FormulaSet(
    name="inoue1981",
    source="S. Inoue, M. Hirano, K. Kijima, Hydrodynamic derivatives on ship manoeuvring, "
           "Int. Shipbuilding Progress 28(321), 1981",
    equations="(3-1) even keel, (4-22) trim",
    model="inoue1981",
    compute=lambda p: inoue1981.linear_derivatives(p["L"], p["B"], p["d_m"], p["C_B"],
                                                   p.get("trim", 0.0)),
    valid_range=TABLE1_RANGE,
))
