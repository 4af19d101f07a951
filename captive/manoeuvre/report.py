"""The IMO table of a campaign report, where the campaign has what a ship model needs.

A campaign qualifies when its ``campaign.toml`` has ``[rudder]`` and ``[propeller]`` tables with
the ``ship.toml`` keys, ``[added_mass]`` (or ``added_mass = "clarke1983"`` beside ``mx`` in it),
``[condition] k_zz`` (or ``I_z``) and ``[facility] scale``; the hull is its ``mmg_cubic`` fit.
The table is the nominal prediction at full scale (Froude scaling, no scale-effect correction),
without a Monte-Carlo (``captive imo`` gives the bands).
"""

from __future__ import annotations

import pandas as pd

from ..campaign import Campaign
from ..errors import CaptiveError
from .build import campaign_tables, ship_from_campaign
from .imo import evaluate_imo

__all__ = ["imo_table"]


def imo_table(campaign: Campaign, notes: list[str]) -> dict[str, pd.DataFrame]:
    """``{"imo": table}`` when the campaign qualifies (module docstring), else ``{}``.

    A campaign with a ``[rudder]`` or ``[propeller]`` table that still cannot be simulated gets
    a note saying why.
    """
    if campaign.rudder is None and campaign.propeller is None:
        return {}                  # (validated at load: a campaign.toml without either table)
    tables = campaign_tables(campaign)
    if "rudder" not in tables and "propeller" not in tables:
        return {}
    added = tables.get("added_mass", {})
    formula = added.get("formula") if isinstance(added, dict) else None
    try:
        ship = ship_from_campaign(campaign, added_mass=formula)
        result = evaluate_imo(ship, n_samples=0, progress=False)
    except CaptiveError as exc:
        notes.append(f"IMO table left out: {exc}")
        return {}
    notes.extend(f"IMO: {n}" for n in result.notes)
    table = result.table[["criterion", "description", "value", "limit", "unit", "passed"]]
    return {"imo": table}
