"""How much of a campaign's runs a report lists: every run, or a summary of them.

A report lists every run (the ``runs`` and ``run_conditions`` tables, one row a run) up to
:data:`LISTED_RUNS` runs; a larger campaign's report summarises them instead, so that its size
and its cost follow what a reader can use, not the number of runs:

``runs_summary``
    One row a test type and tested r' (:func:`captive.campaign.nominal_levels`): ``test,
    r_prime, n, beta_deg_min, beta_deg_max, n_beta_levels, U_min, U_max`` and the range of each
    fitted force coefficient (``Y_prime_min, Y_prime_max, ...``).
``run_conditions_summary``
    One row a speed and water depth: ``U, n, Fn_min, Fn_max, Re_min, Re_max, water_depth,
    h_over_d``.

The repeated settings of ``repeat_runs`` then name their first runs only (``runs``: the first
:data:`LISTED_REPEATS` ids and the count). ``runs="all"`` lists every run whatever the size,
``runs="summary"`` summarises whatever the size. ``residuals=True`` adds the table of every
run's residuals (``residuals``: ``run, test, beta_deg, r_prime`` and per equation
``<eq>_resid, <eq>_loo, <eq>_weight``), which reports otherwise leave out.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .._table import Table, TableMap
from ..campaign import BETA_DEG_TOLERANCE, R_PRIME_TOLERANCE, nominal_levels

__all__ = ["LISTED_REPEATS", "LISTED_RUNS", "RUNS_CHOICES", "runs_listed", "size_tables"]

#: Runs a report lists one by one; beyond, it summarises them (``runs="auto"``).
LISTED_RUNS = 1000
#: Run ids a summarised report gives for each repeated setting.
LISTED_REPEATS = 10
RUNS_CHOICES = ("auto", "all", "summary")


def runs_listed(n_runs: int, runs: str = "auto") -> bool:
    """Whether a report of a campaign of ``n_runs`` runs lists each run.

    Raises
    ------
    ValueError
        For a ``runs`` not in :data:`RUNS_CHOICES`.
    """
    if runs not in RUNS_CHOICES:
        raise ValueError(f"runs must be one of {', '.join(RUNS_CHOICES)}, not {runs!r}")
    return runs == "all" or (runs == "auto" and n_runs <= LISTED_RUNS)


def size_tables(tables: TableMap, analysis: Any, *, runs: str = "auto",
                residuals: bool = False) -> dict[str, Any]:
    """Apply the choice to a campaign report's tables (in place); the ``runs`` metadata to add.

    Returns
    -------
    dict
        ``{"listed": "summary", "listed_limit": LISTED_RUNS}`` for a report that summarises
        its runs; empty for one that lists them (as reports always did).
    """
    campaign = analysis.campaign
    listed = runs_listed(campaign.n_runs, runs)
    if not listed:
        order = list(tables)
        replaced = dict(tables.tables())
        if "runs" in replaced:
            replaced["runs"] = _runs_summary(campaign, analysis.result)
        if "run_conditions" in replaced and analysis.ittc is not None:
            replaced["run_conditions"] = _conditions_summary(analysis.ittc.conditions)
        if "repeat_runs" in replaced:
            replaced["repeat_runs"] = _short_repeats(replaced["repeat_runs"])
        names = {"runs": "runs_summary", "run_conditions": "run_conditions_summary"}
        rebuilt = TableMap({names.get(n, n): replaced[n] for n in order})
        tables._tables.clear()  # noqa: SLF001 - the mapping is rebuilt in its own order
        tables.update(rebuilt)
    if residuals and analysis.result.__dict__.get("residuals") is not None:
        tables["residuals"] = _residual_table(campaign, analysis.result)
    return {} if listed else {"listed": "summary", "listed_limit": LISTED_RUNS}


def _groups(first: np.ndarray, second: np.ndarray
            ) -> tuple[list[Any], list[Any], np.ndarray]:
    """The distinct (first, second) pairs in sorted order, and each row's pair index."""
    a_values, a_codes = np.unique(first, return_inverse=True)
    b_values, b_codes = np.unique(second, return_inverse=True)
    pairs, codes = np.unique(a_codes * b_values.size + b_codes, return_inverse=True)
    return (a_values[pairs // b_values.size].tolist(), b_values[pairs % b_values.size].tolist(),
            codes.astype(np.intp))


def _group_extremes(codes: np.ndarray, n_groups: int, values: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    low = np.full(n_groups, np.inf)
    high = np.full(n_groups, -np.inf)
    np.minimum.at(low, codes, values)
    np.maximum.at(high, codes, values)
    return low, high


def _runs_summary(campaign: Any, result: Any) -> Table:
    test = np.asarray(campaign.column("test"))
    level = nominal_levels(np.asarray(campaign.column("r_prime"), dtype=float),
                           R_PRIME_TOLERANCE)
    beta_deg = np.asarray(campaign.column("beta_deg"), dtype=float)
    tests, levels, codes = _groups(test.astype(str), np.round(level, 6))
    g = len(tests)
    n = np.bincount(codes, minlength=g)
    columns: dict[str, Any] = {"test": tests, "r_prime": levels, "n": n}
    columns["beta_deg_min"], columns["beta_deg_max"] = _group_extremes(codes, g, beta_deg)
    _, beta_codes = np.unique(np.round(nominal_levels(beta_deg, BETA_DEG_TOLERANCE), 6),
                              return_inverse=True)
    width = int(beta_codes.max()) + 1
    distinct = np.unique(codes.astype(np.int64) * width + beta_codes)
    columns["n_beta_levels"] = np.bincount(distinct // width, minlength=g)
    columns["U_min"], columns["U_max"] = _group_extremes(
        codes, g, np.asarray(campaign.column("U"), dtype=float))
    fitted = [eq for eq in ("X", "Y", "N") if eq in _equations(result)]
    for eq in fitted:
        low, high = _group_extremes(codes, g, np.asarray(campaign.column(f"{eq}_prime"),
                                                         dtype=float))
        columns[f"{eq}_prime_min"], columns[f"{eq}_prime_max"] = low, high
    return Table(columns, {"test": "O", "r_prime": "f"})


def _equations(result: Any) -> list[str]:
    from ..fit import _diagnostic_data

    return list(_diagnostic_data(result))


def _conditions_summary(conditions: Any) -> Table:
    from .._lazy import data_of

    per_run = data_of(conditions, "runs")
    if per_run is None:
        per_run = {c: conditions.runs[c].to_numpy() for c in conditions.runs.columns}
    speed = np.round(np.asarray(per_run["speed_level"], dtype=float), 6)
    depth = np.asarray(per_run["water_depth"], dtype=float)
    depth_key = np.where(np.isnan(depth), -1.0, np.round(depth, 6))
    speeds, depths, codes = _groups(speed, depth_key)
    g = len(speeds)
    columns: dict[str, Any] = {"U": speeds, "n": np.bincount(codes, minlength=g)}
    for name in ("Fn", "Re"):
        values = np.asarray(per_run[name], dtype=float)
        if np.isnan(values).all():
            columns[f"{name}_min"] = columns[f"{name}_max"] = np.full(g, np.nan)
        else:
            columns[f"{name}_min"], columns[f"{name}_max"] = _group_extremes(codes, g, values)
    columns["water_depth"] = [None if h < 0 else h for h in depths]
    _, first = np.unique(codes, return_index=True)
    columns["h_over_d"] = np.asarray(per_run["h_over_d"], dtype=float)[first]
    return Table(columns, {"U": "f", "water_depth": "f"})


def _short_repeats(table: Table) -> Table:
    """The repeated settings with the first :data:`LISTED_REPEATS` run ids of each."""
    if table.columns is None or "runs" not in table.columns:
        return table
    columns: Mapping[str, Any] = table.columns
    runs = []
    for ids in columns["runs"]:
        parts = str(ids).split(";")
        runs.append(ids if len(parts) <= LISTED_REPEATS else
                    ";".join(parts[:LISTED_REPEATS]) + f";... ({len(parts)} runs)")
    return Table({**columns, "runs": runs}, table.kinds)


def _residual_table(campaign: Any, result: Any) -> Table:
    from ..fit import _residual_data

    data = _residual_data(result) or {}
    columns: dict[str, Any] = {c: campaign.column(c)
                               for c in ("run", "test", "beta_deg", "r_prime")}
    for eq in _equations(result):
        for part in ("resid", "loo", "weight"):
            key = f"{eq}_{part}"
            if key in data:
                columns[key] = np.asarray(data[key], dtype=float)
    return Table(columns, {"run": "O", "test": "O"})
