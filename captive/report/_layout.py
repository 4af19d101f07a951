"""The reading order of the human-readable reports: what a tank engineer reads first.

A campaign report opens with the ship, the condition and the coefficient table (each value
with its uncertainty, the digits set by the uncertainty), then the figures, the comparison
with the formulae and course stability (with its interval and the probability of being
stable), then the sections the campaign has (PMM, rudder and propeller, IMO criteria, test
conditions, the uncertainty budget, the slender-body theory), the notes, and the provenance
(metadata, diagnostics, every formula value, the runs) last. A batch report opens with a
derivative-by-campaign table linked to every campaign report, then the across-campaign
figures and lines, the failures and the provenance.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pandas as pd

from .._table import TableMap
from . import Section
from ._display import coefficients_display as coef_display
from ._display import (
    comparison_display,
    curves_display,
    derivatives_by_campaign,
    format_number,
    hull_form_display,
    k_regression_display,
    particulars_display,
    stability_display,
)

__all__ = ["batch_layout", "campaign_layout"]


def _have(tables: Mapping[str, pd.DataFrame], *names: str) -> list[str]:
    """The tables of ``names`` that have rows (read from the plain tables: no DataFrame made)."""
    plain = tables.table if isinstance(tables, TableMap) else tables.__getitem__
    return [n for n in names if n in tables and len(plain(n))]


def _lead(analysis: Any, meta: Mapping[str, Any]) -> str:
    c, r = analysis.campaign, analysis.result
    runs = meta["runs"]
    conv = r.conventions
    trim = (f", trimmed by the stern tau/d_m = {format_number(c.trim_ratio, 3)}"
            if c.condition.trim else ", even keel")
    return (f"Ship {c.ship.name}, {c.condition.label or 'load condition'}{trim}: "
            f"L = {format_number(c.ship.L)} m, B = {format_number(c.ship.B)} m, "
            f"d_m = {format_number(c.condition.d_m)} m, C_B = {format_number(c.condition.C_B)}. "
            f"Model {r.model} fitted by {r.method} to {runs['n']} runs ({runs['n_ott']} OTT, "
            f"{runs['n_rat']} RAT); {conv.system} system, {conv.basis} form, "
            f"{conv.added_mass} (fluid-force) derivatives; inertia removed: "
            f"{conv.inertia_removed}. Intervals at {100 * meta['confidence']:g} % confidence.")


def campaign_layout(analysis: Any, meta: Mapping[str, Any], tables: Mapping[str, pd.DataFrame],
                    has_figures: bool) -> tuple[tuple[Section, ...], dict[str, pd.DataFrame]]:
    """The sections and display tables of a campaign report."""
    conf = float(meta["confidence"])
    display: dict[str, pd.DataFrame] = {
        "particulars": particulars_display(tables["particulars"]),
        "coefficients": coef_display(tables["coefficients"], tables.get("expanded_uncertainty"),
                                     conf)}
    sections = [Section("Ship and condition", (("text", _lead(analysis, meta)),
                                               ("table", "particulars")), "ship"),
                Section("Coefficients", (("table", "coefficients"),), "coefficients")]
    if has_figures:
        sections.append(Section("Figures", (("figures", None),), "figures"))
    blocks: list[tuple[str, Any]] = []
    if _have(tables, "coefficient_comparison"):
        display["coefficient_comparison"] = comparison_display(
            tables["coefficient_comparison"], conf)
        blocks += [("text", "Coefficients against the formula sets of the same model form "
                            "and conventions:"), ("table", "coefficient_comparison")]
    if _have(tables, "force_curves"):
        display["force_curves"] = curves_display(tables["force_curves"])
        blocks += [("text", "Force curves of every formula set against the fit over the tested "
                            "(beta, r') domain (whatever the set's model form):"),
                   ("table", "force_curves")]
    if blocks:
        sections.append(Section("Comparison with the formulae", tuple(blocks), "comparison"))
    if _have(tables, "course_stability"):
        display["course_stability"] = stability_display(
            tables["course_stability"], tables.get("stability_uncertainty"), conf)
        sections.append(Section("Course stability", (
            ("text", "C = Y'b (N'r + m' x'G) + N'b (Y'r - m') (the paper's signs, measured "
                     "derivatives; C > 0: stable on a straight course), with the levers l'_b "
                     "and l'_r (fractions of L forward of midship). The fit's C carries its "
                     "interval and the probability that the ship is stable."),
            ("table", "course_stability")), "stability"))
    optional = [
        ("PMM tests", ("added_mass", "pmm_runs", "pmm_classic", "frequency_dependence",
                       "pmm_harmonics"), "pmm"),
        ("Rudder and propeller", ("rudder_parameters",), "rudder"),
        ("IMO manoeuvring criteria", ("imo",), "imo"),
        ("Uncertainty (ITTC)", ("expanded_uncertainty", "stability_uncertainty",
                                "uncertainty_budget", "comparison_expanded", "repeat_runs",
                                "lack_of_fit"), "uncertainty"),
        ("Test conditions", ("test_conditions", "condition_checks"), "conditions"),
    ]
    for title, names, anchor in optional:
        have = _have(tables, *names)
        if have:
            sections.append(Section(title, tuple(("table", n) for n in have), anchor))
    formulas = tables.get("formulas")
    if formulas is not None and len(formulas) and (formulas["set"] == "slender_body").any():
        display["slender_body"] = formulas[formulas["set"] == "slender_body"][
            ["name", "value"]].assign(value=lambda t: [format_number(v) for v in t["value"]])
        notes = [n for n in analysis.notes if n.startswith("formula set slender_body")]
        sections.append(Section("Slender-body theory", (
            ("text", "The paper's slender-body theory (sections 4.2-4.4) for this hull and "
                     "condition, in the names and signs of inoue1981:"),
            ("table", "slender_body"), *(("text", n) for n in notes)), "slender"))
    return tuple(sections), display


def batch_layout(coefficients: pd.DataFrame, failures: pd.DataFrame,
                 analyses: Mapping[str, pd.DataFrame], meta: Mapping[str, Any],
                 links: Mapping[str, str], files: Mapping[str, str], has_figures: bool
                 ) -> tuple[tuple[Section, ...], dict[str, pd.DataFrame]]:
    """The sections and display tables of a batch report."""
    display: dict[str, pd.DataFrame] = {}
    sections: list[Section] = []
    n, failed = meta["n_campaigns"], meta["n_failed"]
    models = ", ".join(dict.fromkeys(coefficients["model"])) if len(coefficients) else "-"
    lead = (f"{n} campaigns fitted ({models}), {failed} failed. Each value is given with half "
            "its 95 % confidence interval" + ("; the campaign's name links to its report."
                                              if links else "."))
    blocks: list[tuple[str, Any]] = [("text", lead)]
    for eq, what in (("Y", "Y' (sway force)"), ("N", "N' (yaw moment)"), ("X", "X' (surge)")):
        table = derivatives_by_campaign(coefficients, links, eq)
        if len(table):
            display[f"derivatives_{eq}"] = table
            blocks += [("text", f"Derivatives of {what}:"), ("table", f"derivatives_{eq}")]
    sections.append(Section("Derivatives by campaign", tuple(blocks), "derivatives"))
    if has_figures:
        sections.append(Section("Across campaigns: figures", (("figures", None),), "figures"))
    blocks = []
    if _have(analyses, "k_regression"):
        display["k_regression"] = k_regression_display(analyses["k_regression"])
        blocks += [("text", "Linear derivatives against k, per ship, over all ships and with "
                            "one slope within ships (Figs 2.2-2.5):"), ("table", "k_regression")]
    if _have(analyses, "hull_form_regression"):
        display["hull_form_regression"] = hull_form_display(analyses["hull_form_regression"])
        blocks += [("text", "Non-linear derivatives against the parameter of Kijima's "
                            "regression (Figs 3.1-3.6):"), ("table", "hull_form_regression")]
    if blocks:
        sections.append(Section("Across campaigns: lines", tuple(blocks), "lines"))
    if len(failures):
        sections.append(Section("Failures", (("table", "failures"),), "failures"))
    if files:
        display["files"] = pd.DataFrame({
            "table": [(f"{name}.csv", href) for name, href in files.items()],
            "rows": [str(len(analyses.get(name, coefficients if name == "coefficients"
                                              else failures if name == "failures"
                                              else pd.DataFrame())))
                     for name in files]})
        sections.append(Section("Tables", (
            ("text", "Every table of the batch in full, one CSV file each (and in batch.json):"),
            ("table", "files")), "tables"))
    return tuple(sections), display
