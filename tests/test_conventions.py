import numpy as np
import pytest
from numpy.testing import assert_allclose

from captive import conventions as cv


def test_drift_angle_sign_beta_positive_means_v_negative():
    # DOMAIN.md 2: beta = atan(-v/u); beta > 0 means v < 0.
    assert cv.drift_angle(1.0, -0.1) > 0
    assert_allclose(cv.drift_angle(1.0, -1.0), np.pi / 4)


def test_velocities_round_trip():
    beta = np.radians([-20.0, -3.0, 0.0, 5.0, 30.0])
    u, v = cv.velocities(0.3, beta)
    assert_allclose(u, 0.3 * np.cos(beta))
    assert_allclose(v, -0.3 * np.sin(beta))
    assert_allclose(cv.drift_angle(u, v), beta, atol=1e-15)
    assert_allclose(np.hypot(u, v), 0.3)


def test_yaw_rate_prime_is_l_over_r_in_a_rotating_arm():
    L, R, U = 2.5, 5.0, 0.3
    r = U / R
    assert_allclose(cv.yaw_rate_prime(r, L, U), L / R)
    assert_allclose(cv.r_prime_from_radius(L, -R), -0.5)
    assert_allclose(cv.yaw_rate(0.5, L, U), r)


def test_force_and_moment_scales_by_hand():
    rho, L, d, U = 1000.0, 2.5, 0.171, 0.3
    assert_allclose(cv.force_scale("L*d", rho, L, d, U), 0.5 * 1000 * 2.5 * 0.171 * 0.09)
    assert_allclose(cv.force_scale("L^2", rho, L, d, U), 0.5 * 1000 * 6.25 * 0.09)
    assert_allclose(cv.moment_scale("L*d", rho, L, d, U), 0.5 * 1000 * 6.25 * 0.171 * 0.09)
    assert_allclose(cv.moment_scale("L^2", rho, L, d, U), 0.5 * 1000 * 2.5**3 * 0.09)
    assert_allclose(cv.mass_scale("L*d", rho, L, d), 0.5 * 1000 * 6.25 * 0.171)
    assert_allclose(cv.mass_scale("L^2", rho, L, d), 0.5 * 1000 * 2.5**3)


def test_nondimensionalise_and_convert_agree():
    kw = dict(rho=1000.0, length=7.0, draft=0.46, speed=1.17)
    ld = np.array(cv.nondimensionalise(3.0, 10.0, 25.0, system="L*d", **kw))
    l2 = np.array(cv.nondimensionalise(3.0, 10.0, 25.0, system="L^2", **kw))
    # DOMAIN.md 2: L^2 -> L*d multiplies by L/d (forces, moments, masses, derivatives alike)
    assert_allclose(l2 * 7.0 / 0.46, ld)
    assert_allclose(cv.convert_nondim(l2, "L^2", "L*d", length=7.0, draft=0.46), ld)
    assert_allclose(cv.convert_nondim(ld, "L*d", "L^2", length=7.0, draft=0.46), l2)
    assert_allclose(cv.convert_nondim(ld, "L*d", "L*d", length=7.0, draft=0.46), ld)


def test_first_order_beta_v_conversion_flips_odd_terms_only():
    assert cv.beta_derivative_to_v(0.37, 1) == -0.37      # Y'_v = -Y'_beta
    assert cv.beta_derivative_to_v(0.80, 2) == 0.80       # even in beta: kept
    assert cv.v_derivative_to_beta(-0.37, 1) == 0.37
    # and it is the derivative of Y' = Y_b b at small angle, with v' = -sin(b)
    b = 1e-6
    assert_allclose(0.37 * b / -np.sin(b), cv.beta_derivative_to_v(0.37, 1), rtol=1e-9)


def test_unknown_system_is_an_error():
    with pytest.raises(ValueError, match="unknown non-dimensional system"):
        cv.force_scale("L*B", 1000.0, 2.5, 0.1, 0.3)
    with pytest.raises(ValueError):
        cv.Conventions(system="L^3")
    with pytest.raises(ValueError):
        cv.Conventions(added_mass="whatever")


def test_conventions_record_everything():
    d = cv.Conventions(inertia_removed="m u r").to_dict()
    assert d["system"] == "L*d" and d["basis"] == "beta" and d["added_mass"] == "measured"
    assert "atan(-v/u)" in d["drift_angle"] and "x forward" in d["axes"]
