"""The IMO table of a campaign report, where the campaign has what a ship model needs.

A campaign qualifies when its ``campaign.toml`` has a ``[rudder]`` or ``[propeller]`` table
and :func:`~captive.manoeuvre.build.ship_from_campaign` can build a ship from it without help:
the rudder and propeller parameters from its rudder runs, its tables or the published
estimates, the added masses from its PMM runs or ``[added_mass]`` (values, or ``formula =
"clarke1983"`` beside ``mx``), ``[condition] k_zz`` (or ``I_z``) and ``[facility] scale``.

The table is the prediction at full scale (Froude scaling, no scale-effect correction) with a
Monte-Carlo of :data:`REPORT_SAMPLES` samples (seed 0, so the report is reproducible): each
criterion's value, limit and verdict, its 95 % interval, the probability that it passes and,
in column ``hull_covariance``, which covariance the hull derivatives were drawn from (``combined``:
the ITTC budget's bias + precision covariance, used when the campaign has ``[uncertainty]``
sources; ``fit``: the fit's). ``captive imo`` gives more samples. A second table,
``ship_model``, lists every value of the ship with its source and stated standard uncertainty.
"""

from __future__ import annotations

import math

import pandas as pd

from ..campaign import Campaign
from ..errors import CaptiveError
from .build import campaign_tables, ship_from_campaign
from .imo import evaluate_imo
from .ship import ShipModel
from .sources import covariance_kind

__all__ = ["REPORT_SAMPLES", "imo_table", "ship_table"]

#: Monte-Carlo samples of the report's IMO table (a rough band; ``captive imo`` takes 500).
REPORT_SAMPLES = 100


def ship_table(ship: ShipModel) -> pd.DataFrame:
    """Every value of ``ship``: ``key, value, unit, source, u`` (u: stated standard
    uncertainty, NaN where none is stated; hull values: the square root of the covariance's
    diagonal)."""
    from .ship import _UNITS

    cov = ship.hull_covariance
    rows = []
    for key in ship._keys() + (["ship.U"] if ship.U is not None else []):
        table, _, name = key.partition(".")
        u = ship.uncertainty.get(key, math.nan)
        if table == "hull" and cov is not None and name in cov.index:
            u = math.sqrt(max(float(cov.at[name, name]), 0.0))
        rows.append({"key": key, "value": ship.value(key), "unit": _UNITS.get(name, ""),
                     "source": ship.source(key), "u": u})
    rows.append({"key": "hull_covariance", "value": math.nan, "unit": "",
                 "source": ship.source("hull_covariance"), "u": math.nan})
    return pd.DataFrame(rows)


def imo_table(campaign: Campaign, notes: list[str], *, n_samples: int | None = None
              ) -> dict[str, pd.DataFrame]:
    """``{"imo": table, "ship_model": values}`` when the campaign qualifies (module
    docstring), else ``{}``; ``n_samples`` Monte-Carlo samples (default
    :data:`REPORT_SAMPLES`, 0 for none).

    A campaign with a ``[rudder]`` or ``[propeller]`` table that still cannot be simulated gets
    a note saying why.
    """
    if campaign.rudder is None and campaign.propeller is None:
        return {}                  # (validated at load: a campaign.toml without either table)
    tables = campaign_tables(campaign)
    if "rudder" not in tables and "propeller" not in tables:
        return {}
    if n_samples is None:
        n_samples = REPORT_SAMPLES
    try:
        ship = ship_from_campaign(campaign)
        result = evaluate_imo(ship, n_samples=n_samples, jobs=1, progress=False, seed=0)
    except CaptiveError as exc:
        notes.append(f"IMO table left out: {exc}")
        return {}
    notes.extend(f"ship model: {n}" for n in ship.notes)
    notes.extend(f"IMO: {n}" for n in result.notes)
    if result.covariance_source is not None:
        notes.append(f"IMO: hull covariance sampled: {result.covariance_source}")
    table = result.table[["criterion", "description", "value", "limit", "unit", "passed",
                          "ci_low", "ci_high", "p_pass"]].copy()
    kind = covariance_kind(ship) if n_samples else ""
    table["hull_covariance"] = [kind if v == v else "" for v in table["value"]]   # NaN: n/a
    return {"imo": table, "ship_model": ship_table(ship)}
