"""Synthetic campaign archives for the benchmarks (not measurements, not the tests' generator).

Each campaign is ship H of Inoue, Hirano & Kijima (1981) at full load, already free of inertia
(``inertia_corrected = true``), with 30 % OTT runs (drift angles -20 ... 20 deg, 15 levels)
and 70 % RAT runs (r' in 0.2, 0.4, 0.6, 0.8, -0.4; drift angles -12 ... 12 deg, 14 levels),
the settings repeated in turn for campaigns of more than 100 runs. The forces are the Inoue 1981
polynomials with Gaussian scatter. The 100-run layout is the one the refit benchmark has used
since issue 6, so figures stay comparable.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

TOML = """name = "{name}"
[ship]
name = "{name}"
L = 2.5
B = 0.408
[condition]
label = "full"
d_m = 0.171
trim = 0.0
C_B = 0.773
mass = 135.32
x_G = 0.029
[water]
rho = 1000.0
[records]
inertia_corrected = true
"""

L, D_M, RHO, U = 2.5, 0.171, 1000.0, 0.3


def settings(runs: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(test, beta_deg, r_prime)`` of a campaign of ``runs`` runs."""
    n_ott = max(3, round(0.3 * runs))
    n_rat = runs - n_ott
    beta_ott = np.resize(np.linspace(-20, 20, 15), n_ott)
    r_rat = np.resize(np.repeat([0.2, 0.4, 0.6, 0.8, -0.4], 14), n_rat)
    beta_rat = np.resize(np.tile(np.linspace(-12, 12, 14), 5), n_rat)
    test = np.array(["OTT"] * n_ott + ["RAT"] * n_rat)
    return test, np.concatenate([beta_ott, beta_rat]), np.concatenate([np.zeros(n_ott), r_rat])


def runs_csv(runs: int, seed: int) -> bytes:
    """The ``runs.csv`` of one campaign, as bytes."""
    rng = np.random.default_rng(seed)
    test, beta_deg, r = settings(runs)
    b = np.radians(beta_deg)
    q = 0.5 * RHO * L * D_M * U**2
    y = 0.37 * b + 0.1 * r + 0.8 * b * abs(b) + 0.42 * b * abs(r) + 0.03 * r * abs(r)
    n = 0.13 * b - 0.057 * r - 0.03 * r * abs(r) - 0.1 * b * r**2 - 0.2 * b**2 * r
    X = -0.02 * q + 0.01 * rng.standard_normal(runs)
    Y = (y + 0.004 * rng.standard_normal(runs)) * q
    N = (n + 0.002 * rng.standard_normal(runs)) * q * L
    width = len(str(runs - 1))
    lines = ["run,test,U,beta_deg,r_prime,X,Y,N"]
    lines += [f"R{j:0{width}d},{t},{U!r},{bd!r},{rp!r},{x!r},{yy!r},{nn!r}"
              for j, (t, bd, rp, x, yy, nn) in enumerate(zip(
                  test.tolist(), beta_deg.tolist(), r.tolist(), X.tolist(), Y.tolist(),
                  N.tolist(), strict=True))]
    return ("\n".join(lines) + "\n").encode()


def make_archive(root: Path, n: int, runs: int = 100, seed: int = 1) -> list[Path]:
    """``n`` campaign folders ``ship0000 ...`` of ``runs`` runs each under ``root``."""
    folders = []
    for i in range(n):
        folder = Path(root) / f"ship{i:04d}"
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "campaign.toml").write_text(TOML.format(name=f"ship{i:04d}"))
        (folder / "runs.csv").write_bytes(runs_csv(runs, seed + i))
        folders.append(folder)
    return folders
