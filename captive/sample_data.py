"""Synthetic sample campaigns: the generator behind ``sample_runs/``.

The data are SYNTHETIC, not measurements. Each campaign is made from truth coefficients in the
Inoue 1981 form for Y' and N' and the MMG form for X' (written to ``truth.json`` beside it), a
test matrix such as a tank would run at Froude number 0.06, rigid-body inertia added back into
the RAT readings as a dynamometer would see it, and Gaussian scatter of about 1.5 % of each
force's range. A seed makes it exact: ``python -m captive.sample_data sample_runs`` regenerates
the folder byte for byte.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .atomic import atomic_write_text
from .conventions import force_scale
from .inertia import rigid_body_inertia
from .models import MODELS

__all__ = ["SampleSpec", "SAMPLES", "test_matrix", "synthesise_runs", "write_campaign", "main"]

GRAVITY = 9.81
FROUDE = 0.06
OTT_BETA_DEG = (0, 2, -2, 4, -4, 6, -6, 8, -8, 10, -10, 12, -12, 16, -16, 20, -20, 0)
RAT_R_PRIME = (0.2, 0.4, 0.6, 0.8)
RAT_BETA_DEG = (-12, -8, -4, 0, 4, 8, 12)
SCATTER = 0.015            # standard deviation of the scatter, as a fraction of the force range

HEADER = ("# SYNTHETIC DATA made by captive.sample_data (seed {seed}); not measurements. "
          "Truth coefficients in truth.json.\n")


@dataclass(frozen=True)
class SampleSpec:
    """A synthetic campaign: particulars (a Table 1 row), truth coefficients and a seed."""

    name: str
    ship: str
    label: str
    L: float
    B: float
    d_m: float
    C_B: float
    mass: float
    x_G: float
    trim: float
    truth: Mapping[str, float]
    seed: int
    rho: float = 1000.0
    description: str = ""
    extra: Mapping[str, object] = field(default_factory=dict)


# Ship H of Table 1 at full load (a cargo ship): x_G = -(-0.0116) L. Linear truth within a few
# per cent of eq (3-1); non-linear truth near the Kijima 1990 regressions; X' in the MMG form.
SAMPLES: tuple[SampleSpec, ...] = (
    SampleSpec(
        name="H-full", ship="H", label="full", L=2.5, B=0.408, d_m=0.171, C_B=0.773,
        mass=135.32, x_G=0.029, trim=0.0, seed=20261212,
        description="Ship H of Inoue, Hirano & Kijima (1981) Table 1, full load, even keel",
        truth={"Yb": 0.372, "Yr": 0.101, "Ybb": 0.80, "Ybr": 0.42, "Yrr": 0.035,
               "Nb": 0.131, "Nr": 0.0572, "Nrr": -0.030, "Nrrb": -0.105, "Nbbr": -0.20,
               "X0": -0.021, "Xvv": -0.035, "Xvr": 0.20, "Xrr": 0.012, "Xvvvv": 0.60},
    ),
)


def test_matrix() -> pd.DataFrame:
    """OTT drift sweep and RAT runs, in the order a tank would run them."""
    rows = [("OTT", b, 0.0) for b in OTT_BETA_DEG]
    rows += [("RAT", b, r) for r in RAT_R_PRIME for b in RAT_BETA_DEG]
    frame = pd.DataFrame(rows, columns=["test", "beta_deg", "r_prime"])
    frame.insert(0, "run", [f"{t}{i + 1:03d}" for i, t in enumerate(frame["test"])])
    return frame


def _truth_forces(truth: Mapping[str, float], beta: np.ndarray, r: np.ndarray
                  ) -> dict[str, np.ndarray]:
    out = {}
    for eq, model in (("X", "mmg_cubic"), ("Y", "inoue1981"), ("N", "inoue1981")):
        form = MODELS[model]
        out[eq] = sum((truth[t.name] * t.column(beta, r) for t in form.equation_terms(eq)),
                      start=np.zeros_like(beta))
    return out


def synthesise_runs(spec: SampleSpec, matrix: pd.DataFrame | None = None) -> pd.DataFrame:
    """The runs.csv table of a synthetic campaign: dynamometer readings after tare [N, N m]."""
    matrix = test_matrix() if matrix is None else matrix
    rng = np.random.default_rng(spec.seed)
    n = len(matrix)
    beta = np.deg2rad(matrix["beta_deg"].to_numpy(dtype=float))
    r = matrix["r_prime"].to_numpy(dtype=float)
    speed_nominal = FROUDE * np.sqrt(GRAVITY * spec.L)
    speed = np.round(speed_nominal * (1 + 0.003 * rng.standard_normal(n)), 4)
    clean = _truth_forces(spec.truth, beta, r)
    noisy = {eq: v + SCATTER * np.ptp(v) * rng.standard_normal(n) for eq, v in clean.items()}
    f = force_scale("L*d", spec.rho, spec.L, spec.d_m, speed)
    X, Y, N = noisy["X"] * f, noisy["Y"] * f, noisy["N"] * f * spec.L
    dX, dY, dN = rigid_body_inertia(speed, beta, r, length=spec.L, mass=spec.mass, x_g=spec.x_G)
    table = matrix.copy()
    table["U"] = speed
    table["X"], table["Y"], table["N"] = X + dX, Y + dY, N + dN
    return table[["run", "test", "U", "beta_deg", "r_prime", "X", "Y", "N"]]


def _campaign_toml(spec: SampleSpec) -> str:
    return f"""# SYNTHETIC DATA made by captive.sample_data (seed {spec.seed}); not measurements.
# {spec.description}
name = "{spec.name}"

[ship]
name = "{spec.ship}"
L = {spec.L!r}                  # length between perpendiculars [m]
B = {spec.B!r}                # breadth [m]

[condition]
label = "{spec.label}"
d_m = {spec.d_m!r}              # mean draft [m]
trim = {spec.trim!r}               # trim by the stern, d_aft - d_fore [m]
C_B = {spec.C_B!r}
mass = {spec.mass!r}            # model mass [kg]
x_G = {spec.x_G!r}              # centre of gravity from midship, positive forward [m]

[water]
rho = {spec.rho!r}             # [kg/m^3]

[records]
inertia_corrected = false   # runs.csv holds dynamometer readings: captive removes m u r etc.
"""


def write_campaign(spec: SampleSpec, root: str | Path) -> Path:
    """Write ``campaign.toml``, ``runs.csv`` and ``truth.json`` of one sample under ``root``."""
    folder = Path(root) / spec.name
    runs = synthesise_runs(spec)
    csv = runs.to_csv(index=False, float_format="%.6g", lineterminator="\n")
    atomic_write_text(folder / "runs.csv", HEADER.format(seed=spec.seed) + csv)
    atomic_write_text(folder / "campaign.toml", _campaign_toml(spec))
    truth = {"note": "SYNTHETIC: the coefficients these runs were generated from",
             "seed": spec.seed, "system": "L*d", "Y, N model": "inoue1981 (beta form)",
             "X model": "mmg_cubic (v form), measured convention",
             "scatter": f"{SCATTER:g} of each force's range",
             "coefficients": dict(spec.truth)}
    atomic_write_text(folder / "truth.json", json.dumps(truth, indent=2) + "\n")
    return folder


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m captive.sample_data",
                                     description="Regenerate the synthetic sample campaigns.")
    parser.add_argument("root", nargs="?", default="sample_runs")
    args = parser.parse_args(argv)
    for spec in SAMPLES:
        write_campaign(spec, args.root)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
