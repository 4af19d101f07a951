"""The reporting boundary's check: no coefficient, standard error, interval or force that is not
a finite number leaves captive as a number.

Validation (:mod:`captive.campaign`, :mod:`captive.io.profile`) keeps inputs inside ranges
where the arithmetic stays finite; this is the second line: a result that still holds a
non-finite number where a number must be is a :class:`~captive.errors.FitError` naming the
campaign, the coefficient (or equation) and the field, before any report is written.

A statistic that is genuinely undefined (``chi2_reduced`` of an OLS fit, ``aic`` of a robust
fit, the variance inflation of a fixed coefficient) is NaN in the result and ``null`` with a note
in JSON (:func:`captive._plain.dumps`); it is not an error.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from .errors import FitError

__all__ = ["check_fit", "check_tables"]

COEFFICIENT_FIELDS = ("value", "stderr", "ci_low", "ci_high")
# diagnostics that must be numbers; the others may be undefined (NaN) but never infinite
REQUIRED_DIAGNOSTICS = ("rmse", "sigma", "condition_number")


def check_fit(result: Any) -> Any:
    """Raise :class:`FitError` when a fit's numbers are not all finite; return the result.

    Checked: every coefficient's value, standard error and interval; the residual statistics
    (``rmse``, ``sigma``, ``condition_number``) of every equation; no diagnostic infinite
    (``loo_rmse`` may be undefined: a PMM fit has none, a run whose removal makes the design
    singular has none).
    """
    from ._lazy import data_of

    data = data_of(result, "coefficients")      # a fit's plain columns, if its table is not made
    if data is not None:
        fields = [c for c in COEFFICIENT_FIELDS if c in data]
        values = np.array([data[c] for c in fields], dtype=float).T.reshape(-1, len(fields))
        fixed = np.asarray(data["fixed"], dtype=bool)
        index: Any = data["name"]
    else:
        coefficients: pd.DataFrame = result.coefficients
        fields = [c for c in COEFFICIENT_FIELDS if c in coefficients.columns]
        values = coefficients[fields].to_numpy(dtype=float)
        fixed = (coefficients["fixed"].to_numpy(dtype=bool) if "fixed" in coefficients.columns
                 else np.zeros(len(coefficients), dtype=bool))
        index = coefficients.index
    ok = np.isfinite(values)
    # a fixed coefficient has a value and no standard error or interval (NaN: undefined)
    undefined = np.array([f != "value" for f in fields], dtype=bool)
    ok |= fixed[:, None] & undefined[None, :] & np.isnan(values)
    if not ok.all():
        i, j = (int(k[0]) for k in np.nonzero(~ok))
        raise FitError(
            f"{result.campaign}: coefficient {index[i]}: {fields[j]} is "
            f"{float(values[i, j])!r}, not a finite number (the runs' values are beyond what "
            "the fit can resolve: check their magnitudes and units)")
    diags = data_of(result, "diagnostics")      # {equation: {name: value}}, if not made
    if diags is not None:
        eqs = list(diags)
        names = list(next(iter(diags.values()))) if diags else []
        table = np.array([[diags[eq][c] for c in names] for eq in eqs],
                         dtype=float).reshape(len(eqs), len(names))
    else:
        diagnostics: pd.DataFrame = result.diagnostics
        eqs = list(diagnostics.index)
        try:
            table = diagnostics.to_numpy(dtype=float)
            names = list(diagnostics.columns)
        except (TypeError, ValueError):              # a column of text: the numeric ones
            numeric = [c for c, s in diagnostics.items() if s.dtype.kind in "fiu"]
            table, names = diagnostics[numeric].to_numpy(dtype=float), numeric
    required = np.array([c in REQUIRED_DIAGNOSTICS for c in names], dtype=bool)
    bad = np.isinf(table) | (np.isnan(table) & required)
    if bad.any():
        i, j = (int(k[0]) for k in np.nonzero(bad))
        raise FitError(f"{result.campaign}: equation {eqs[i]}: {names[j]} is "
                       f"{float(table[i, j])!r}, not a finite number (the runs' values are beyond "
                       "what the fit can resolve)")
    return result


def check_tables(campaign: str, tables: Mapping[str, pd.DataFrame]) -> None:
    """Raise :class:`FitError` for an infinite number in any table of a report.

    NaN is a cell with nothing to say (a formula set without that coefficient); infinity is
    a number gone wrong.
    """
    from ._table import plain_tables

    for name, table in plain_tables(tables).items():
        for column in table.float_columns():
            i = table.first_infinite(column)
            if i is not None:
                value = float(np.asarray(table.column(column), dtype=float)[i])
                raise FitError(f"{campaign}: table {name}: row {i + 1}, column {column} is "
                               f"{value!r}, not a finite number")
