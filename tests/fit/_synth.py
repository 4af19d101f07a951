"""An independent few-line generator of captive runs, straight from DOMAIN.md section 4.

It does not use captive's term lists: each model's forces are written out here as printed, so a
fitter that got a regressor or a sign wrong cannot agree with it by construction.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from captive.campaign import Campaign, LoadCondition, Ship

RHO, L, B, D, U = 1000.0, 2.5, 0.408, 0.171, 0.3

#: The campaign.toml of a synthetic campaign (``TOML.format(name=...)``), readings free of
#: inertia as the generator writes them.
TOML = f"""name = "{{name}}"
[ship]
name = "H"
L = {L}
B = {B}
[condition]
d_m = {D}
C_B = 0.8
[water]
rho = {RHO}
[records]
inertia_corrected = true
"""

TRUTH = {
    "inoue1981": {"Yb": 0.40, "Yr": 0.08, "Ybb": 1.10, "Ybr": 0.35, "Yrr": 0.04,
                  "Nb": 0.14, "Nr": 0.055, "Nrr": -0.03, "Nrrb": -0.25, "Nbbr": -0.60},
    "kijima1990": {"Yb": 0.40, "Yr": 0.08, "Ybb": 1.10, "Yrr": 0.04, "Ybbr": -0.40,
                   "Ybrr": 0.60, "Nb": 0.14, "Nr": -0.055, "Nbb": 0.05, "Nrr": -0.03,
                   "Nbbr": -0.60, "Nbrr": -0.10},
    "mmg_cubic": {"X0": -0.022, "Xvv": -0.04, "Xvr": 0.002, "Xrr": -0.003, "Xvvvv": 0.77,
                  "Yv": -0.40, "Yr": 0.05, "Yvvv": -1.60, "Yvvr": 0.38, "Yvrr": -0.39,
                  "Yrrr": 0.008, "Nv": -0.14, "Nr": -0.05, "Nvvv": -0.03, "Nvvr": -0.29,
                  "Nvrr": 0.055, "Nrrr": -0.013},
    "linear": {"Yb": 0.40, "Yr": 0.08, "Nb": 0.14, "Nr": 0.055},
}


def forces(model: str, c: dict[str, float], b: np.ndarray, r: np.ndarray):
    """X', Y', N' of a model form at drift angle b [rad] and r', as DOMAIN.md prints them."""
    a = np.abs
    if model == "inoue1981":
        Y = c["Yb"] * b + c["Yr"] * r + c["Ybb"] * b * a(b) + c["Ybr"] * b * a(r) \
            + c["Yrr"] * r * a(r)
        N = c["Nb"] * b - c["Nr"] * r + c["Nrr"] * r * a(r) + c["Nrrb"] * b * r**2 \
            + c["Nbbr"] * b**2 * r
        return np.zeros_like(b), Y, N
    if model == "kijima1990":
        out = []
        for e in "YN":
            out.append(c[e + "b"] * b + c[e + "r"] * r + c[e + "bb"] * b * a(b)
                       + c[e + "rr"] * r * a(r) + (c[e + "bbr"] * b + c[e + "brr"] * r) * b * r)
        return np.zeros_like(b), out[0], out[1]
    if model == "mmg_cubic":
        v = -np.sin(b)
        X = c["X0"] + c["Xvv"] * v**2 + c["Xvr"] * v * r + c["Xrr"] * r**2 + c["Xvvvv"] * v**4
        out = [c[e + "v"] * v + c[e + "r"] * r + c[e + "vvv"] * v**3 + c[e + "vvr"] * v**2 * r
               + c[e + "vrr"] * v * r**2 + c[e + "rrr"] * r**3 for e in "YN"]
        return X, out[0], out[1]
    if model == "linear":
        return np.zeros_like(b), c["Yb"] * b + c["Yr"] * r, c["Nb"] * b - c["Nr"] * r
    raise KeyError(model)


OTT_DEG = [0, 2, -2, 4, -4, 6, -6, 8, -8, 10, -10, 12, -12, 16, -16, 20, -20]
RAT_R = [0.2, 0.4, 0.6, 0.8, -0.2, -0.4, -0.6, -0.8]
RAT_DEG = [-12, -8, -4, 0, 4, 8, 12]


def run_matrix(ott_deg=OTT_DEG, rat_r=RAT_R, rat_deg=RAT_DEG):
    """(test, beta_deg, r') of every run: OTT sweep, then RAT at each r' and drift angle."""
    rows = [("OTT", bd, 0.0) for bd in ott_deg]
    rows += [("RAT", bd, rp) for rp in rat_r for bd in rat_deg]
    return rows


def make_runs(model="inoue1981", truth=None, matrix=None, noise=0.0, seed=0, se=None):
    """A runs table (newtons) for the model, with Gaussian scatter of ``noise`` (in X', Y', N')."""
    truth = TRUTH[model] if truth is None else truth
    matrix = run_matrix() if matrix is None else matrix
    test = [m[0] for m in matrix]
    bdeg = np.array([m[1] for m in matrix], dtype=float)
    rp = np.array([m[2] for m in matrix], dtype=float)
    X, Y, N = forces(model, truth, np.deg2rad(bdeg), rp)
    rng = np.random.default_rng(seed)
    sd = np.broadcast_to(np.asarray(noise, dtype=float), bdeg.shape)
    X, Y, N = (f + sd * rng.standard_normal(bdeg.size) for f in (X, Y, N))
    q = 0.5 * RHO * L * D * U**2
    runs = pd.DataFrame({"run": [f"r{i:03d}" for i in range(bdeg.size)], "test": test, "U": U,
                         "beta_deg": bdeg, "r_prime": rp, "X": X * q, "Y": Y * q,
                         "N": N * q * L})
    if se is not None:
        runs["X_se"] = runs["Y_se"] = sd * q
        runs["N_se"] = sd * q * L
    return runs


def campaign_of(runs, name="synthetic"):
    return Campaign.from_runs(runs, ship=Ship("H", L, B), condition=LoadCondition(d_m=D, C_B=0.8),
                              rho=RHO, name=name, inertia_corrected=True)


def make_campaign(model="inoue1981", **kwargs):
    """``make_campaign(model, noise=..., seed=..., matrix=..., truth=...) -> Campaign``."""
    return campaign_of(make_runs(model, **kwargs))


def ideal_fluid_measured(truth, mx, my, matrix=None, noise=0.0, seed=0):
    """Runs whose forces are an MMG hull set plus the exact ideal-fluid reactions of a turn.

    A captive test measures the whole fluid force; in a steady turn at midship (u = U cos b,
    v = -U sin b) that is the MMG hull force with ``- m_x u r`` in Y and ``+ m_y v r`` in X
    (Yasukawa & Yoshimura 2015, eq. 4 moved to the right-hand side), written out here:
    ``Y'_F = Y'_H - m'_x cos(b) r'``, ``X'_F = X'_H + m'_y v' r'``, ``N'_F = N'_H``.
    """
    matrix = run_matrix() if matrix is None else matrix
    bdeg = np.array([m[1] for m in matrix], dtype=float)
    b, r = np.deg2rad(bdeg), np.array([m[2] for m in matrix], dtype=float)
    X, Y, N = forces("mmg_cubic", truth, b, r)
    Y = Y - mx * np.cos(b) * r
    X = X + my * (-np.sin(b)) * r
    rng = np.random.default_rng(seed)
    X, Y, N = (f + noise * rng.standard_normal(b.size) for f in (X, Y, N))
    q = 0.5 * RHO * L * D * U**2
    return pd.DataFrame({"run": [f"r{i:03d}" for i in range(b.size)],
                         "test": [m[0] for m in matrix], "U": U, "beta_deg": bdeg,
                         "r_prime": r, "X": X * q, "Y": Y * q, "N": N * q * L})
