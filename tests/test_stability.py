"""Course stability (DOMAIN.md section 6): C and the levers, by hand and on a known campaign."""

import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from captive.campaign import Campaign, LoadCondition, Ship
from captive.compare import fit_forms
from captive.formulas import estimate, paper_linear_derivatives
from captive.stability import course_stability, stability_index

RHO, U, L, B, D, CB, XG = 1000.0, 0.3, 2.5, 0.408, 0.171, 0.773, 0.029


def test_ship_H_full_by_hand():
    """Eq (3-1) derivatives of ship H full with m' = 135.32 / (0.5 1000 2.5^2 0.171), x'_G =
    0.0116: C = Yb (Nr + m' xG) + Nb (Yr - m')."""
    yb, yr, nb, nr = 0.3914999775, 0.1074424688, 0.1368, 0.05515776
    m, xg = 135.32 / (0.5 * 1000 * 2.5**2 * 0.171), 0.0116
    s = stability_index(yb, yr, nb, nr, m, xg)
    c = yb * (nr + m * xg) + nb * (yr - m)
    assert s["C"] == pytest.approx(c, rel=1e-12)
    assert s["l_b"] == pytest.approx(nb / yb) and s["l_r"] == pytest.approx(
        (nr + m * xg) / (m - yr))
    # by hand: m' = 0.253232, m' x'_G = 0.0029375; C = 0.3915 * 0.0580953 - 0.1368 * 0.145790
    assert s["C"] == pytest.approx(0.0028005, abs=1e-6)
    assert s["stable"] is True and s["verdict"] == "stable"


@settings(max_examples=200, deadline=None)
@given(st.floats(0.1, 0.6), st.floats(0.0, 0.2), st.floats(0.03, 0.2), st.floats(0.01, 0.1),
       st.floats(0.1, 0.4), st.floats(-0.05, 0.05))
def test_levers_decide_the_sign(yb, yr, nb, nr, m, xg):
    assume(abs(m - yr) > 1e-3)                 # l'_r is undefined at m' = Y'_r
    s = stability_index(yb, yr, nb, nr, m, xg)
    assert s["C"] == pytest.approx(yb * (m - yr) * (s["l_r"] - s["l_b"]), rel=1e-9, abs=1e-15)
    if m > yr and abs(s["l_r"] - s["l_b"]) > 1e-9:
        assert (s["C"] > 0) == (s["l_r"] > s["l_b"])


def test_missing_mass_or_centre_of_gravity():
    s = stability_index(0.4, 0.1, 0.14, 0.05, None, 0.01)
    assert math.isnan(s["C"]) and s["stable"] is None and "m'" in s["verdict"]
    assert stability_index(0.4, 0.1, 0.14, 0.05, 0.25, None)["verdict"].startswith("unknown")


def _campaign(truth, mass=135.32, x_g=XG):
    """Inoue 1981 form (DOMAIN.md section 4) written out; forces are fluid forces already."""
    beta = [0, 4, -4, 8, -8, 12, -12, 16, -16] + [-8, 0, 8] * 4
    r = [0.0] * 9 + [0.2] * 3 + [0.4] * 3 + [0.6] * 3 + [-0.4] * 3
    b, rr = np.deg2rad(beta), np.array(r)
    y = truth["Yb"] * b + truth["Yr"] * rr + 0.8 * b * abs(b) + 0.4 * b * abs(rr)
    n = truth["Nb"] * b - truth["Nr"] * rr - 0.03 * rr * abs(rr) - 0.2 * b * b * rr
    q = 0.5 * RHO * L * D * U**2
    runs = pd.DataFrame({"run": [f"r{i}" for i in range(len(b))],
                         "test": ["OTT" if v == 0 else "RAT" for v in r], "U": U,
                         "beta_deg": beta, "r_prime": r, "X": 0.0, "Y": y * q, "N": n * q * L})
    return Campaign.from_runs(runs, ship=Ship("H", L, B),
                              condition=LoadCondition(d_m=D, C_B=CB, mass=mass, x_G=x_g),
                              rho=RHO, name="H", inertia_corrected=True)


def test_course_stability_from_fit_and_formulas():
    truth = {"Yb": 0.37, "Yr": 0.10, "Nb": 0.13, "Nr": 0.057}
    c = _campaign(truth)
    fits, _ = fit_forms(c, ["inoue1981"])
    table = course_stability(c, fits).set_index("source")
    m, xg = c.mass_prime, XG / L
    want = truth["Yb"] * (truth["Nr"] + m * xg) + truth["Nb"] * (truth["Yr"] - m)
    assert table.at["fit:inoue1981", "C"] == pytest.approx(want, rel=1e-6)   # exact data
    assert table.at["fit:inoue1981", "sign"] == math.copysign(1.0, want)
    # Kijima's N'_r is negative in its own form: C uses the paper's positive N'_r
    k = estimate("kijima1990", c).values
    lin = paper_linear_derivatives("kijima1990", k)
    assert lin["Nr"] == -k["Nr"] > 0
    hand = lin["Yb"] * (lin["Nr"] + m * xg) + lin["Nb"] * (lin["Yr"] - m)
    assert table.at["formula:kijima1990", "C"] == pytest.approx(hand, rel=1e-12)
    y = estimate("yoshimura2012", c).values            # v form: Yb = -Yv, Nb = -Nv
    hand = -y["Yv"] * (-y["Nr"] + m * xg) + (-y["Nv"]) * (y["Yr"] - m)
    assert table.at["formula:yoshimura2012", "C"] == pytest.approx(hand, rel=1e-12)
    assert set(table["verdict"]) <= {"stable", "unstable"}


def test_trim_by_the_stern_stabilises_by_eq_4_22():
    """The paper's point: trim changes course stability. With eq (3-1)/(4-22) for ship H at
    ballast draft, trimming by the stern raises C (N'_b falls, N'_r and Y'_b grow)."""
    from captive.formulas import inoue1981

    m = 51.80 / (0.5 * 1000 * 2.5**2 * 0.071)
    even = inoue1981.linear_derivatives(2.5, 0.408, 0.071, 0.715)
    trim = inoue1981.linear_derivatives(2.5, 0.408, 0.071, 0.715, 0.7 * 0.071)
    c_even = stability_index(**even, mass_prime=m, xg_prime=0.025)["C"]
    c_trim = stability_index(**trim, mass_prime=m, xg_prime=-0.0156)["C"]
    assert c_trim > c_even
