"""Clarke, Gedling & Hine (1983), by hand; its L^2 -> L*d and v -> beta reporting."""

import math

import pytest
from numpy.testing import assert_allclose

from captive.formulas import clarke1983

from ._table1 import particulars


@pytest.mark.parametrize("ship, condition", [("H", "full"), ("C", "ballast"), ("I", "half")])
def test_published_form_by_hand(ship, condition):
    p = particulars(ship, condition)
    L, B, d, cb = p["L"], p["B"], p["d_m"], p["C_B"]
    s = math.pi * (d / L) ** 2
    got = clarke1983.linear_derivatives(L, B, d, cb)
    assert_allclose(got["Yv"], -s * (1 + 0.40 * cb * B / d), rtol=1e-12)
    assert_allclose(got["Yr"], -s * (-0.5 + 2.2 * B / L - 0.080 * B / d), rtol=1e-12)
    assert_allclose(got["Nv"], -s * (0.5 + 2.4 * d / L), rtol=1e-12)
    assert_allclose(got["Nr"], -s * (0.25 + 0.039 * B / d - 0.56 * B / L), rtol=1e-12)
    lstar = clarke1983.linear_derivatives(L, B, d, cb, system="L*d")
    for name in got:
        assert_allclose(lstar[name], got[name] * L / d, rtol=1e-12)


def test_ship_H_full_in_the_linear_form_written_out():
    """S = pi (0.171/2.5)^2 = 0.0146981; L/d = 14.6199; B/d = 2.385965; C_B B/d = 1.844351."""
    got = clarke1983.linear_form_derivatives(2.5, 0.408, 0.171, 0.773)
    s, ld = 0.01469813, 2.5 / 0.171
    assert_allclose(got["Yb"], s * (1 + 0.40 * 1.844351) * ld, rtol=1e-6)
    assert_allclose(got["Yr"], -s * (-0.5 + 2.2 * 0.1632 - 0.08 * 2.385965) * ld, rtol=1e-6)
    assert_allclose(got["Nb"], s * (0.5 + 2.4 * 0.0684) * ld, rtol=1e-6)
    assert_allclose(got["Nr"], s * (0.25 + 0.039 * 2.385965 - 0.56 * 0.1632) * ld, rtol=1e-6)
    assert all(v > 0 for v in got.values())      # the paper's signs for a normal hull
