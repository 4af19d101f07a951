"""One campaign's whole analysis: fit, formula estimates, comparison and course stability.

:func:`analyse` computes; reports and plots only format what it returns.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from ._log import get_logger
from ._repr import Brief
from ._table import TableMap
from .campaign import Campaign
from .errors import CaptiveError
from .finite import check_fit, check_tables
from .fit import FitResult, fit
from .formulas import Estimate, estimate_all
from .rudder import estimate as rudder_estimate
from .rudder import has_rudder_runs

log = get_logger(__name__)

__all__ = ["CampaignAnalysis", "analyse"]


@dataclass(frozen=True, repr=False)
class CampaignAnalysis(Brief):
    """Everything a campaign report states.

    Attributes
    ----------
    campaign : Campaign
    result : FitResult
    formulas : dict of Estimate
        Every registered formula set for this ship and condition.
    tables : dict of DataFrame
        Comparison and stability tables by name (``coefficient_comparison``, ``force_curves``,
        ``stability``), where they could be computed.
    notes : tuple of str
        What a reader should know (formula extrapolation, left-out terms, ...).
    ittc : captive.ittc.ITTCPart or None
        Test conditions and the uncertainty budget (``ittc.budget.covariance``: the combined
        covariance per equation).
    fitted : Campaign or None
        The readings the hull coefficients are fitted to when they are not the campaign's own:
        the hull part of a self-propelled campaign (the readings less the estimated rudder and
        propeller forces); None otherwise.
    """
    _brief = ("campaign", "result", "formulas", "tables", "notes")

    campaign: Campaign
    result: FitResult
    formulas: dict[str, Estimate]
    tables: Mapping[str, pd.DataFrame] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    ittc: Any = None
    fitted: Campaign | None = None


def analyse(campaign: Campaign, model: str = "inoue1981", **fit_options: Any) -> CampaignAnalysis:
    """Fit ``model`` to ``campaign`` and gather the formula comparison and course stability.

    A campaign with PMM runs is analysed by :func:`captive.pmm.analysis.analyse_pmm`.
    """
    if getattr(campaign, "pmm", None) is not None:
        from .pmm.analysis import analyse_pmm

        analysis = analyse_pmm(campaign, model=model, **fit_options)
        check_fit(analysis.result)
        check_tables(campaign.name, analysis.tables)
        return analysis
    notes: list[str] = []
    tables = TableMap()              # each DataFrame made when read (reports need none)
    rudder = _rudder_estimate(campaign, notes)
    fitted = campaign
    if rudder is not None:
        # a self-propelled campaign: the hull derivatives are those of the hull part (the
        # readings less the estimated rudder and propeller forces), as in captive rudder
        from .manoeuvre.sources import hull_part_readings

        fitted = hull_part_readings(campaign, campaign, rudder)
        tables["rudder_parameters"] = rudder.table()
        notes.append("hull coefficients of the hull part: the readings less the estimated "
                     "rudder and propeller forces (captive rudder), "
                     f"{fitted.n_runs} of {campaign.n_runs} runs")
    result = check_fit(fit(fitted, model=model, **fit_options))
    log.debug("%s: %s fitted to %d runs", campaign.name, result.model, result.n_runs)
    formulas = estimate_all(campaign)
    for name, why in result.omitted.items():
        notes.append(f"{name} left out: {why}")
    for est in formulas.values():
        notes.extend(f"formula set {est.formula_set}: {n}" for n in est.notes)
    tables.update(_comparison_tables(fitted, result, formulas))
    tables.update(_manoeuvre_tables(campaign, notes))
    from .ittc import ittc_tables  # test conditions and the uncertainty budget (ITTC)

    ittc = ittc_tables(fitted, result, tables.table("coefficient_comparison")
                       if "coefficient_comparison" in tables else None)
    tables.update(ittc.tables)
    notes.extend(ittc.notes)
    check_tables(campaign.name, tables)
    return CampaignAnalysis(campaign=campaign, result=result, formulas=formulas, tables=tables,
                            notes=tuple(notes), ittc=ittc,
                            fitted=fitted if fitted is not campaign else None)


def _comparison_tables(campaign: Campaign, result: FitResult,
                       formulas: Mapping[str, Estimate]) -> dict[str, Any]:
    """The formula comparison and course-stability tables of the one fit made.

    Coefficients are compared only with formula sets of the fit's model form and conventions;
    force curves with every set (:mod:`captive.compare`); C and the levers from the fit and from
    every set (:mod:`captive.stability`).
    """
    from .compare import _coefficient_table, _force_curve_rms
    from .stability import _course_stability

    fits = {result.model: result}
    drop = ["campaign"]
    return {    # plain tables: each DataFrame made when read
        "coefficient_comparison": _coefficient_table(campaign, fits, formulas).drop(drop),
        "force_curves": _force_curve_rms(campaign, result, formulas).drop(drop),
        "course_stability": _course_stability(campaign, fits, formulas).drop(drop),
    }


def _rudder_estimate(campaign: Campaign, notes: list[str]) -> Any:
    """The rudder and propeller estimate (:mod:`captive.rudder`) when the campaign has rudder
    runs, else None (with a note when it cannot be made)."""
    if not has_rudder_runs(campaign):
        return None
    try:
        rudder = rudder_estimate(campaign)
    except CaptiveError as exc:
        notes.append(f"rudder and propeller parameters not estimated: {exc}; the hull "
                     "coefficients are of the TOTAL forces (hull + rudder + propeller)")
        return None
    notes.extend(f"rudder: given {name} = {g['value']:.4g} ({g['source']})"
                 for name, g in rudder.given.items())
    notes.extend(f"rudder: {n}" for n in rudder.notes)
    return rudder


def _manoeuvre_tables(campaign: Campaign, notes: list[str]) -> dict[str, pd.DataFrame]:
    """The IMO MSC.137(76) table, where the campaign has what a ship model needs
    (:func:`captive.manoeuvre.report.imo_table`)."""
    from .manoeuvre.report import imo_table

    return imo_table(campaign, notes)
