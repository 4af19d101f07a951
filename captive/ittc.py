"""The ITTC part of a campaign's analysis: test conditions, uncertainty budget, repeat runs.

:func:`ittc_tables` gathers, for :func:`captive.analysis.analyse` and the reports, the tables
the ITTC captive-model-test procedure (7.5-02-06-02, 2.6) and its uncertainty analysis
(7.5-02-06-04) ask a report to show. It computes nothing itself: it calls
:mod:`captive.conditions`, :mod:`captive.uncertainty`, :func:`captive.compare.expanded_comparison`
and :func:`captive.stability.stability_uncertainty`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from ._lazy import data_of
from ._repr import Brief
from ._table import Table, TableMap
from .campaign import Campaign
from .conditions import TestConditions, speed_dependence, test_conditions
from .fit import FitResult
from .uncertainty import UncertaintyBudget, uncertainty_budget

__all__ = ["ITTCPart", "ittc_tables"]


@dataclass(frozen=True, repr=False)
class ITTCPart(Brief):
    """Test conditions, the uncertainty budget and their report tables."""

    conditions: TestConditions
    budget: UncertaintyBudget
    tables: Mapping[str, pd.DataFrame] = field(default_factory=TableMap)
    notes: tuple[str, ...] = ()
    meta: Mapping[str, Any] = field(default_factory=dict)


def ittc_tables(campaign: Campaign, result: FitResult,
                coefficient_comparison: pd.DataFrame | Table | None = None) -> ITTCPart:
    """The test-condition and uncertainty tables of one campaign's fit.

    Tables: ``test_conditions`` (quantity, value, unit, source), ``condition_checks``,
    ``run_conditions`` (U, Fn, Re, h/d per run), ``speed_dependence`` (when the campaign spans
    several speeds or depths), ``expanded_uncertainty`` (value, u_A, u_B, u_c, nu_eff, k, U per
    derivative and C), ``uncertainty_budget`` (each source's contribution and share),
    ``repeat_runs`` and ``lack_of_fit`` (pure error against lack of fit, per equation),
    ``comparison_expanded`` (the formula comparison with U) and ``stability_uncertainty``
    (C -+ U and P(stable)).
    """

    from .compare import _expanded_comparison
    from .stability import _stability_uncertainty

    conditions = test_conditions(campaign, warn=False)
    budget = uncertainty_budget(result, campaign, progress=False)
    tables = TableMap({       # plain tables: each DataFrame made when read
        "test_conditions": _conditions_table(conditions),
        "condition_checks": _checks_table(conditions),
        "run_conditions": _run_conditions_table(conditions, campaign),
    })
    dependence = speed_dependence(campaign) if conditions.notes and any(
        "speed(s)" in n for n in conditions.notes) else None
    if dependence is not None and len(dependence):
        tables["speed_dependence"] = dependence
    tables["expanded_uncertainty"] = _expanded_table(budget)
    tables["uncertainty_budget"] = _budget_table(budget)
    tables["repeat_runs"] = _repeat_table(budget.repeats)
    tables["lack_of_fit"] = _pure_error_table(budget.repeats)
    if coefficient_comparison is not None:
        comparison = (coefficient_comparison if isinstance(coefficient_comparison, Table)
                      else Table.from_frame(coefficient_comparison))
        tables["comparison_expanded"] = _expanded_comparison(comparison, budget)
    tables["stability_uncertainty"] = _stability_uncertainty(budget)
    notes = tuple(f"test conditions: {m}" for m in conditions.failed) + conditions.notes \
        + budget.notes + budget.repeats.notes
    meta = {"facility": campaign.facility.name if campaign.facility else None,
            "checks_failed": len(conditions.failed),
            "uncertainty": {"method": budget.method, "coverage": budget.coverage,
                            "n_sources": len(budget.sources),
                            "repeat_runs": budget.repeats.has_repeats}}
    return ITTCPart(conditions=conditions, budget=budget, tables=tables, notes=notes,
                    meta=meta)


def _finite_dof(table: Any) -> Any:
    """The table with infinite degrees of freedom as NaN (null in JSON, an empty CSV cell).

    ISO-GUM takes a Type B standard uncertainty given without degrees of freedom as exactly
    known (nu = infinity, G.4.2); a report never writes infinity as a number, so such a cell is
    empty, with the reason in the JSON's ``"undefined"`` notes.
    """
    out = table.copy()
    for col in [c for c in out.columns if str(c).startswith("dof")]:
        values = pd.to_numeric(out[col], errors="coerce")
        out[col] = values.where(~np.isinf(values), np.nan)
    return out


# --- the report tables, as plain tables (each DataFrame as made before, when read) -------------

def _conditions_table(conditions: TestConditions) -> Table:
    rows = data_of(conditions, "table")
    if rows is None:
        return Table.from_frame(conditions.table)
    names = ("quantity", "value", "unit", "source")
    return Table({n: [r[i] for r in rows] for i, n in enumerate(names)}, {"value": "O"},
                 build=lambda: conditions.table)


def _checks_table(conditions: TestConditions) -> Table:
    rows = data_of(conditions, "checks")
    if rows is None:
        return Table.from_frame(conditions.checks)
    return Table.from_rows(rows, ("check", "value", "limit", "source", "passed", "message"),
                           kinds={"passed": "O"}, build=lambda: conditions.checks)


def _run_conditions_table(conditions: TestConditions, campaign: Campaign) -> Table:
    def build() -> pd.DataFrame:
        return conditions.runs.drop(columns=["speed_level"]).reset_index(names="run")

    per_run = data_of(conditions, "runs")
    if per_run is None or len(per_run["U"]) != campaign.n_runs \
            or (campaign.pmm is not None and campaign.pmm.n_runs):
        return Table.from_frame(build())
    columns = {"run": campaign.column("run")}
    columns.update({k: v for k, v in per_run.items() if k != "speed_level"})
    return Table(columns, {"run": "O"}, build=build)


def _without_infinite_dof(rows: Any) -> list[dict[str, Any]]:
    """:func:`_finite_dof` of row dicts (a row with nothing to change is passed on as it
    is)."""
    dof_keys: dict[tuple[str, ...], list[str]] = {}      # the ``dof...`` keys of each layout
    out = []
    for row in rows:
        layout = tuple(row)
        keys = dof_keys.get(layout)
        if keys is None:
            keys = dof_keys[layout] = [k for k in layout if k.startswith("dof")]
        infinite = [k for k in keys if isinstance(row[k], float) and math.isinf(row[k])]
        out.append({**row, **dict.fromkeys(infinite, math.nan)} if infinite else row)
    return out


def _expanded_table(budget: UncertaintyBudget) -> Table:
    return _dof_table(budget, "coefficients",
                      lambda: _finite_dof(budget.coefficients.reset_index(names="name")))


def _budget_table(budget: UncertaintyBudget) -> Table:
    return _dof_table(budget, "budget", lambda: _finite_dof(budget.budget))


def _dof_table(budget: UncertaintyBudget, name: str, build: Any) -> Table:
    """The budget's table ``name`` from its row dicts, infinite degrees of freedom as NaN
    (``build`` makes the DataFrame, and the table when no rows are kept)."""
    rows = data_of(budget, name)
    if rows is None or not rows:
        return Table.from_frame(build())
    rows = _without_infinite_dof(rows)
    return Table.from_rows(rows, list(rows[0]), build=build)


def _repeat_table(repeats: Any) -> Table:
    columns = data_of(repeats, "groups")
    if columns is None:
        return Table.from_frame(repeats.groups)
    return Table(columns, build=lambda: repeats.groups)


def _pure_error_table(repeats: Any) -> Table:
    def build() -> pd.DataFrame:
        return repeats.pure_error.reset_index(names="equation")

    rows = data_of(repeats, "pure_error")
    if rows is None or not rows:
        return Table.from_frame(build())
    names = list(next(iter(rows.values())))
    columns: dict[str, Any] = {"equation": list(rows)}
    columns.update({n: [row[n] for row in rows.values()] for n in names})
    return Table(columns, build=build)
