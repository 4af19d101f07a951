"""Coefficient reports: one campaign or a batch, in CSV, JSON, Markdown, HTML, LaTeX and xlsx.

A :class:`Report` is plain data (metadata and named tables) made from a
:class:`~captive.analysis.CampaignAnalysis` by :func:`campaign_report`, or from many by
:func:`batch_report`. The writers in :mod:`captive.report.writers` only format it. Reports are
reproducible byte for byte: no timestamps unless asked for.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from .. import __version__
from .._lazy import defer_fields, deferred
from .._plain import to_plain
from .._repr import Brief
from .._table import Table, TableMap
from ..across import CONTEXT_COLUMNS
from ..analysis import CampaignAnalysis
from ..campaign import R_PRIME_TOLERANCE, nominal_levels
from ..formulas import REGISTRY

__all__ = ["Report", "SCHEMA_VERSION", "Section", "batch_report", "campaign_report",
           "coefficient_rows", "coefficient_table", "schema", "to_plain"]

SCHEMA_VERSION = "1.0"


def schema() -> dict[str, Any]:
    """The JSON Schema of the JSON reports (``schema_version`` 1.0)."""
    import json
    from importlib.resources import files

    return json.loads(files(__package__).joinpath("schema.json").read_text())


@dataclass(frozen=True)
class Section:
    """A section of a human-readable report (HTML, Markdown, LaTeX), in reading order.

    Attributes
    ----------
    title : str
    blocks : tuple of (kind, value)
        ``("text", str)``: a paragraph; ``("table", name)``: the report's display table of
        that name (else its data table); ``("figures", None)``: the report's figures.
    anchor : str
        The section's id (links within the page).
    """

    title: str
    blocks: tuple[tuple[str, Any], ...]
    anchor: str = ""


@dataclass(frozen=True, repr=False)
class Report(Brief):
    """A report as data.

    Attributes
    ----------
    kind : {"campaign", "batch"}
    title : str
    meta : dict
        Plain values: ship, condition, model, conventions, runs used, ...
    tables : dict of DataFrame
        Named tables in reading order.
    notes : tuple of str
    figures : dict of bytes
        SVG or PNG images by caption (HTML embeds them; other formats ignore them).
    sections : tuple of Section
        The reading order of the human-readable formats (HTML, Markdown, LaTeX): what comes
        first, with the display tables; the metadata and every table not shown in a section
        follow under "Provenance". Empty: every table in order (the machine formats, JSON,
        CSV and xlsx, always hold every table in full).
    display : dict of DataFrame
        Tables of formatted text for the sections (:mod:`captive.report._display`: values
        with the digits their uncertainty sets).
    provenance : tuple of str or None
        The tables the human-readable formats give under "Provenance" (None: every table no
        section shows). A batch report gives none there: its tables are files of their own.
    """
    _brief = ("kind", "title", "tables", "figures", "notes")

    kind: str
    title: str
    meta: Mapping[str, Any]
    tables: Mapping[str, pd.DataFrame]
    notes: tuple[str, ...] = ()
    figures: Mapping[str, bytes] = field(default_factory=dict)
    sections: tuple[Section, ...] = ()
    display: Mapping[str, pd.DataFrame] = field(default_factory=dict)
    provenance: tuple[str, ...] | None = None


defer_fields(Report, ("sections", "display"))


def coefficient_rows(analysis: CampaignAnalysis) -> pd.DataFrame:
    """The tidy coefficient table of one campaign: one row per coefficient, with its context
    (:func:`captive.across.coefficient_rows`)."""
    return coefficient_table(analysis).frame()


def coefficient_table(analysis: CampaignAnalysis) -> Table:
    """:func:`coefficient_rows` as a plain :class:`~captive._table.Table` (its DataFrame made
    when asked for; :func:`captive.across.coefficient_table`)."""
    from ..across import coefficient_table as table

    return table(analysis.campaign, analysis.result, analysis.formulas)


def _without_context(table: Table) -> Table:
    """The coefficient table without its context columns (for the campaign report)."""
    return table.drop(CONTEXT_COLUMNS)


def _particulars_table(analysis: CampaignAnalysis) -> Table:
    p = analysis.campaign.particulars()
    units = {"L": "m", "B": "m", "d_m": "m", "trim": "m", "mass": "kg", "x_G": "m",
             "rho": "kg/m^3"}
    rows = [(k, v, units.get(k, "")) for k, v in p.items() if k not in ("ship", "condition")]
    return Table({"quantity": [r[0] for r in rows], "value": [r[1] for r in rows],
                  "unit": [r[2] for r in rows]},
                 build=lambda: pd.DataFrame(rows, columns=["quantity", "value", "unit"]))


RUNS_COLUMNS = ("run", "test", "U", "beta_deg", "r_prime", "X_prime", "Y_prime", "N_prime")


def _runs_table(analysis: CampaignAnalysis) -> Table:
    c = analysis.campaign
    cols = list(RUNS_COLUMNS)
    return Table({col: c.column(col) for col in cols},
                 build=lambda: c.runs[cols].reset_index(drop=True))


def _diagnostics_table(result: Any) -> Table:
    from .._lazy import data_of

    diags = data_of(result, "diagnostics")

    def build() -> pd.DataFrame:
        return result.diagnostics.reset_index(names="equation")

    if diags is None:
        return Table.from_frame(build())
    eqs = list(diags)
    names = list(next(iter(diags.values())))
    columns: dict[str, Any] = {"equation": eqs}
    columns.update({c: [diags[eq][c] for eq in eqs] for c in names})
    kinds = {c: ("i" if c in ("n", "p", "df_resid") else "f") for c in names}
    return Table(columns, {"equation": "O", **kinds}, build=build)


_FORMULA_COLUMNS = ("set", "model", "system", "basis", "added_mass", "name", "value")


def _formula_table(analysis: CampaignAnalysis) -> Table:
    columns: dict[str, list[Any]] = {c: [] for c in _FORMULA_COLUMNS}
    for name, est in analysis.formulas.items():
        fs = REGISTRY[name]
        n = len(est.values)
        for column, value in (("set", name), ("model", fs.model), ("system", fs.system),
                              ("basis", fs.basis), ("added_mass", fs.added_mass)):
            columns[column] += [value] * n
        columns["name"] += list(est.values)
        columns["value"] += list(est.values.values())

    def build() -> pd.DataFrame:           # (as from the rows, one dict a formula value)
        return pd.DataFrame([dict(zip(_FORMULA_COLUMNS, row, strict=True))
                             for row in zip(*columns.values(), strict=True)],
                            columns=list(_FORMULA_COLUMNS))

    return Table(columns, build=build)


def _extremes(values: Any) -> list[float]:
    """[min, max] as pandas reduces (NaN over no values)."""
    v = np.asarray(values, dtype=float)
    v = v[~np.isnan(v)]
    return [float(v.min()), float(v.max())] if v.size else [float("nan"), float("nan")]


def campaign_report(analysis: CampaignAnalysis, *,
                    figures: Mapping[str, bytes] | None = None,
                    coefficients: pd.DataFrame | Table | None = None,
                    runs: str = "auto", residuals: bool = False) -> Report:
    """The report of one campaign's analysis.

    ``coefficients`` may pass in :func:`coefficient_rows` (or :func:`coefficient_table`) of
    the same analysis, if already made. ``runs``: list every run (``"all"``), summarise them
    (``"summary"``) or list them up to :data:`captive.report.sizing.LISTED_RUNS` runs
    (``"auto"``); ``residuals``: add every run's residuals (see :mod:`captive.report.sizing`).
    """
    c, r = analysis.campaign, analysis.result
    test = c.column("test")
    is_rat = test == "RAT"
    meta = {
        "schema_version": SCHEMA_VERSION, "captive_version": __version__,
        "campaign": c.name, "ship": c.ship.name, "condition": c.condition.label,
        "model": r.model, "method": r.method, "confidence": 1.0 - r.alpha,
        "conventions": r.conventions.to_dict(),
        "runs": {"n": int(c.n_runs), "n_ott": int(np.count_nonzero(test == "OTT")),
                 "n_rat": int(np.count_nonzero(is_rat)),
                 "beta_deg_range": _extremes(c.column("beta_deg")),
                 "r_prime_values": sorted({round(float(v), 4) for v in np.unique(nominal_levels(
                     np.asarray(c.column("r_prime"))[is_rat], R_PRIME_TOLERANCE))})},
        "omitted": dict(r.omitted),
    }
    if analysis.ittc is not None:          # test conditions and uncertainty (ITTC)
        meta["test_conditions"] = analysis.ittc.meta
    if coefficients is None:
        coefficients = coefficient_table(analysis)
    tables = TableMap({
        "particulars": _particulars_table(analysis),
        "coefficients": (_without_context(coefficients) if isinstance(coefficients, Table)
                         else coefficients.drop(columns=list(CONTEXT_COLUMNS))),
        "diagnostics": _diagnostics_table(r),
        "formulas": _formula_table(analysis),
    })
    tables.update(analysis.tables)
    tables["runs"] = _runs_table(analysis)
    from .sizing import size_tables  # how many runs the report lists (huge campaigns)

    runs_meta: dict[str, Any] = meta["runs"]  # type: ignore[assignment]
    runs_meta.update(size_tables(tables, analysis, runs=runs, residuals=residuals))
    title = f"{c.name}: ship {c.ship.name}, {c.condition.label or 'condition'}, model {r.model}"
    from ._layout import campaign_layout

    return Report(kind="campaign", title=title, meta=meta, tables=tables,
                  notes=analysis.notes, figures=dict(figures or {}),
                  **_deferred_layout(lambda: campaign_layout(analysis, meta, tables,
                                                             bool(figures))))


def batch_report(coefficients: pd.DataFrame, failures: pd.DataFrame,
                 analyses: Mapping[str, pd.DataFrame] | None = None, *,
                 title: str = "captive refit",
                 figures: Mapping[str, bytes] | None = None,
                 links: Mapping[str, str] | None = None,
                 files: Mapping[str, str] | None = None,
                 ignored: Sequence[Mapping[str, str]] = ()) -> Report:
    """The batch report: all coefficients of all campaigns, failures, across-campaign tables.

    Parameters
    ----------
    links : mapping, optional
        ``{campaign path: address}`` of each campaign's HTML report, relative to the batch
        report (the derivative-by-campaign tables link to them).
    files : mapping, optional
        ``{table name: address}`` of the batch's CSV tables, linked from the report.
    ignored : sequence of mapping, optional
        Folders the refit did not take (symlink aliases, unreadable), listed in the metadata
        under ``ignored``.
    """
    meta = {"schema_version": SCHEMA_VERSION, "captive_version": __version__,
            "n_campaigns": int(coefficients["campaign"].nunique()) if len(coefficients) else 0,
            "n_failed": int(len(failures))}
    tables = {"coefficients": coefficients, "failures": failures}
    tables.update(analyses or {})
    from ._layout import batch_layout

    if ignored:                         # folders not refitted (symlink aliases, unreadable)
        meta["ignored"] = [dict(i) for i in ignored]
    return Report(kind="batch", title=title, meta=meta, tables=tables,
                  figures=dict(figures or {}), provenance=(),
                  **_deferred_layout(lambda: batch_layout(
                      coefficients, failures, dict(analyses or {}), meta, dict(links or {}),
                      dict(files or {}), bool(figures))))


def _deferred_layout(make: Any) -> dict[str, Any]:
    """``sections`` and ``display`` of a report, made by ``make()`` when a human-readable
    format first reads either (a JSON+CSV report never makes them, nor the DataFrames they are
    made from)."""
    made: list[Any] = []

    def part(i: int) -> Any:
        if not made:
            made.extend(make())
        return made[i]

    return {"sections": deferred(lambda: part(0)), "display": deferred(lambda: part(1))}
