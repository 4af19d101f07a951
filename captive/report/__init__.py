"""Coefficient reports: one campaign or a batch, in CSV, JSON, Markdown, HTML, LaTeX and xlsx.

A :class:`Report` is plain data (metadata and named tables) made from a
:class:`~captive.analysis.CampaignAnalysis` by :func:`campaign_report`, or from many by
:func:`batch_report`. The writers in :mod:`captive.report.writers` only format it. Reports are
reproducible byte for byte: no timestamps unless asked for.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from .. import __version__
from .._plain import to_plain
from .._table import Table, TableMap
from ..analysis import CampaignAnalysis
from ..campaign import R_PRIME_TOLERANCE, nominal_levels
from ..formulas import REGISTRY

__all__ = ["Report", "SCHEMA_VERSION", "batch_report", "campaign_report", "coefficient_rows",
           "coefficient_table", "schema", "to_plain"]

SCHEMA_VERSION = "1.0"


def schema() -> dict[str, Any]:
    """The JSON Schema of the JSON reports (``schema_version`` 1.0)."""
    import json
    from importlib.resources import files

    return json.loads(files(__package__).joinpath("schema.json").read_text())


@dataclass(frozen=True)
class Report:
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
        PNG images by caption (HTML embeds them; other formats ignore them).
    """

    kind: str
    title: str
    meta: Mapping[str, Any]
    tables: Mapping[str, pd.DataFrame]
    notes: tuple[str, ...] = ()
    figures: Mapping[str, bytes] = field(default_factory=dict)


def coefficient_rows(analysis: CampaignAnalysis) -> pd.DataFrame:
    """The tidy coefficient table of one campaign: one row per coefficient, with its context."""
    return coefficient_table(analysis).frame()


#: The columns of :func:`coefficient_rows` that give a coefficient's context (the campaign
#: report leaves them out: its metadata states them once).
CONTEXT_COLUMNS = ("campaign", "ship", "condition", "L", "B", "d_m", "C_B", "trim",
                   "mass_prime", "k", "trim_ratio", "model", "system", "basis", "added_mass")


def coefficient_table(analysis: CampaignAnalysis) -> Table:
    """:func:`coefficient_rows` as a plain :class:`~captive._table.Table` (its DataFrame made
    when asked for)."""
    from ..fit import _coefficient_data

    c, r = analysis.campaign, analysis.result
    data = _coefficient_data(r)
    n = len(data["name"])
    same_form = [n for n, fs in REGISTRY.items() if fs.model == r.model
                 and fs.system == r.conventions.system and fs.basis == r.conventions.basis]
    context = {
        "campaign": c.name, "ship": c.ship.name, "condition": c.condition.label,
        "L": c.ship.L, "B": c.ship.B, "d_m": c.condition.d_m, "C_B": c.condition.C_B,
        "trim": c.condition.trim,
        "mass_prime": c.mass_prime if c.mass_prime is not None else np.nan,
        "k": c.k, "trim_ratio": c.trim_ratio, "model": r.model,
        "system": r.conventions.system, "basis": r.conventions.basis,
        "added_mass": r.conventions.added_mass}
    columns: dict[str, Any] = {key: [value] * n for key, value in context.items()}
    columns.update({key: list(data[key]) for key in ("name", "equation", "value", "stderr",
                                                      "ci_low", "ci_high")})
    # a fixed coefficient: its value, no stderr or interval (NaN), and this mark
    columns["fixed"] = [bool(v) for v in data["fixed"]]
    for name in same_form:
        values = analysis.formulas[name].values
        columns[f"formula_{name}"] = [values.get(k, np.nan) for k in data["name"]]

    def build() -> pd.DataFrame:
        coefs = r.coefficients.reset_index(names="name")
        frame = pd.DataFrame({
            **context, "name": coefs["name"],
            "equation": coefs["equation"], "value": coefs["value"], "stderr": coefs["stderr"],
            "ci_low": coefs["ci_low"], "ci_high": coefs["ci_high"],
            "fixed": coefs["fixed"].astype(bool) if "fixed" in coefs else False,
        })
        for name in same_form:
            values = analysis.formulas[name].values
            frame[f"formula_{name}"] = [values.get(k, np.nan) for k in frame["name"]]
        return frame

    return Table(columns, {"name": "O", "equation": "O", "fixed": "b"}, build=build)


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


def _formula_table(analysis: CampaignAnalysis) -> Table:
    rows = []
    for name, est in analysis.formulas.items():
        fs = REGISTRY[name]
        for coef, value in est.values.items():
            rows.append({"set": name, "model": fs.model, "system": fs.system,
                         "basis": fs.basis, "added_mass": fs.added_mass, "name": coef,
                         "value": value})
    return Table.from_rows(rows, ["set", "model", "system", "basis", "added_mass", "name",
                                  "value"])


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
    return Report(kind="campaign", title=title, meta=meta, tables=tables,
                  notes=analysis.notes, figures=dict(figures or {}))


def batch_report(coefficients: pd.DataFrame, failures: pd.DataFrame,
                 analyses: Mapping[str, pd.DataFrame] | None = None, *,
                 title: str = "captive refit",
                 figures: Mapping[str, bytes] | None = None) -> Report:
    """The batch report: all coefficients of all campaigns, failures, across-campaign tables."""
    meta = {"schema_version": SCHEMA_VERSION, "captive_version": __version__,
            "n_campaigns": int(coefficients["campaign"].nunique()) if len(coefficients) else 0,
            "n_failed": int(len(failures))}
    tables = {"coefficients": coefficients, "failures": failures}
    tables.update(analyses or {})
    return Report(kind="batch", title=title, meta=meta, tables=tables,
                  figures=dict(figures or {}))
