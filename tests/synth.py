"""An independent few-line generator of campaigns for the tests.

It writes the Inoue 1981 polynomials and the rigid-body inertia out by hand from DOMAIN.md
(sections 3 and 4) and shares no code with captive's models, inertia or sample generator, so a
sign or transcription error in captive cannot cancel against the same error here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

# Ship H of Table 1, full load: L, B, d_m, C_B, mass, x_G = -(-0.0116) * 2.5
SHIP_H = {"L": 2.5, "B": 0.408, "d_m": 0.171, "C_B": 0.773, "mass": 135.32, "x_G": 0.029,
          "rho": 1000.0}

TRUTH = {"Yb": 0.37, "Yr": 0.10, "Ybb": 0.80, "Ybr": 0.42, "Yrr": 0.035,
         "Nb": 0.13, "Nr": 0.057, "Nrr": -0.030, "Nrrb": -0.105, "Nbbr": -0.20}


def inoue_forces(t: dict, b: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Y', N' of Inoue, Hirano & Kijima (1981) eqs (2-1), (2-2), (3-2); b in radians."""
    y = t["Yb"] * b + t["Yr"] * r + t["Ybb"] * b * abs(b) + t["Ybr"] * b * abs(r) \
        + t["Yrr"] * r * abs(r)
    n = t["Nb"] * b - t["Nr"] * r + t["Nrr"] * r * abs(r) + t["Nrrb"] * b * r * r \
        + t["Nbbr"] * b * b * r
    return y, n


def matrix(ott_deg=(0, 2, -2, 4, -4, 6, -6, 8, -8, 10, -10, 14, -14, 20, -20),
           rat_r=(0.2, 0.4, 0.6, 0.8), rat_deg=(-12, -8, -4, 0, 4, 8, 12)) -> pd.DataFrame:
    rows = [("OTT", b, 0.0) for b in ott_deg] + [("RAT", b, r) for r in rat_r for b in rat_deg]
    return pd.DataFrame(rows, columns=["test", "beta_deg", "r_prime"])


def runs(truth: dict = TRUTH, test_matrix: pd.DataFrame | None = None, *, noise: float = 0.0,
         seed: int = 0, ship: dict = SHIP_H, speed: float = 0.3,
         add_inertia: bool = True) -> pd.DataFrame:
    """A runs.csv table: dynamometer readings [N, N m] after tare.

    ``noise`` is the standard deviation of Gaussian scatter added to Y' and N' (L*d system).
    With ``add_inertia`` the RAT readings carry the rigid-body terms the dynamometer sees:
    Y_meas = Y_H - m u r, N_meas = N_H - m x_G u r, X_meas = X_H + m v r + m x_G r^2.
    """
    m = matrix() if test_matrix is None else test_matrix.copy()
    rng = np.random.default_rng(seed)
    b = np.radians(m["beta_deg"].to_numpy(float))
    rp = m["r_prime"].to_numpy(float)
    U = np.full(len(m), speed)
    y, n = inoue_forces(truth, b, rp)
    y = y + noise * rng.standard_normal(len(m))
    n = n + noise * rng.standard_normal(len(m))
    q = 0.5 * ship["rho"] * ship["L"] * ship["d_m"] * U**2
    Y, N = y * q, n * q * ship["L"]
    X = -0.02 * q
    u, v, r = U * np.cos(b), -U * np.sin(b), rp * U / ship["L"]
    if add_inertia:
        mass, xg = ship["mass"], ship["x_G"]
        Y = Y - mass * u * r
        N = N - mass * xg * u * r
        X = X + mass * v * r + mass * xg * r**2
    m.insert(0, "run", [f"R{i:03d}" for i in range(len(m))])
    m["U"], m["X"], m["Y"], m["N"] = U, X, Y, N
    return m[["run", "test", "U", "beta_deg", "r_prime", "X", "Y", "N"]]


def toml_text(ship: dict = SHIP_H, *, name: str | None = "H-full",
              inertia_corrected: bool = False, mass: bool = True, extra: str = "") -> str:
    lines = [f'name = "{name}"'] if name else []
    lines += ["[ship]", 'name = "H"', f"L = {ship['L']}", f"B = {ship['B']}",
              "[condition]", 'label = "full"', f"d_m = {ship['d_m']}", "trim = 0.0",
              f"C_B = {ship['C_B']}"]
    if mass:
        lines += [f"mass = {ship['mass']}", f"x_G = {ship['x_G']}"]
    lines += ["[water]", f"rho = {ship['rho']}", "[records]",
              f"inertia_corrected = {'true' if inertia_corrected else 'false'}"]
    return "\n".join(lines) + "\n" + extra


def write(folder: Path, table: pd.DataFrame, toml: str | None = None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "campaign.toml").write_text(toml if toml is not None else toml_text())
    table.to_csv(folder / "runs.csv", index=False, float_format="%.17g")
    return folder
