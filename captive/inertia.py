"""Rigid-body inertia in steady turning, removed from dynamometer readings.

In a steady turn the model's own mass needs a centripetal force, which the dynamometer supplies
and so measures. Readings are the force of the water on the model as the dynamometer sees it
(the rig's reaction with its sign reversed), so that in an oblique towing test the reading is the
fluid force. The fluid force on the hull is then (see the Conventions page of the
documentation, docs/conventions.rst, on inertia removal)::

    Y_H = Y_meas + m u r
    N_H = N_meas + m x_G u r
    X_H = X_meas - m v r - m x_G r^2

with u = U cos(beta), v = -U sin(beta) at midship and r = r' U / L. This module is the one place
that does it; raw-record reduction and reduced campaigns both call it.

A moving rig mass m_R that turns with the model at its own centre of gravity x_R (``[records]
rig_mass``, ``rig_x_G``) adds to the mass and to its first moment: the removal uses
``m = m_model + m_R`` and ``m x_G = m_model x_G + m_R x_R`` (a body-fixed point mass at x needs
the force ``-m (v + x r) r`` along x and ``m u r`` along y in steady turning, whose moment about
midship is ``m x u r``).

:func:`check_declaration` checks, after a fit, that the declaration ``[records]
inertia_corrected`` is consistent with the fitted yaw-rate derivatives (see
``docs/methods/inertia-check.rst``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from .conventions import velocities, yaw_rate

__all__ = ["NEAR_ZERO_DRIFT_DEG", "check_declaration", "combined_mass",
           "remove_rigid_body_inertia", "rigid_body_inertia", "unsteady_rigid_body_inertia"]

#: RAT runs at ``|beta|`` up to this [deg] count as turning at beta = 0 for the declaration check.
NEAR_ZERO_DRIFT_DEG = 2.0


def combined_mass(mass: float, x_g: float, rig_mass: float = 0.0,
                  rig_x_g: float | None = None) -> tuple[float, float]:
    """Mass and centre of gravity of the model and a rig mass turning with it.

    Parameters
    ----------
    mass, x_g : float
        Model mass [kg] and centre of gravity from midship, forward positive [m].
    rig_mass : float
        Moving rig mass [kg].
    rig_x_g : float, optional
        The rig mass's centre of gravity from midship, forward positive [m]; default the
        model's x_G.

    Returns
    -------
    (float, float)
        ``m = mass + rig_mass`` and ``x_G = (mass x_g + rig_mass rig_x_g) / m``.
    """
    total = float(mass) + float(rig_mass)
    if total == 0:
        return 0.0, float(x_g)
    rig_x = float(x_g) if rig_x_g is None else float(rig_x_g)
    return total, (float(mass) * float(x_g) + float(rig_mass) * rig_x) / total


def rigid_body_inertia(speed: npt.ArrayLike, beta: npt.ArrayLike, r_prime: npt.ArrayLike, *,
                       length: float, mass: float,
                       x_g: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The parts of the readings that are rigid-body inertia, ``(dX, dY, dN)``.

    ``reading = fluid force + (dX, dY, dN)``, i.e. ``dX = m v r + m x_G r^2``,
    ``dY = -m u r``, ``dN = -m x_G u r``.

    Parameters
    ----------
    speed : array_like
        Speed U at midship. [m/s]
    beta : array_like
        Drift angle at midship. [rad]
    r_prime : array_like
        Non-dimensional yaw rate r' = r L / U.
    length : float
        Length between perpendiculars L. [m]
    mass : float
        Mass that turns with the model (model plus any moving rig mass). [kg]
    x_g : float
        Centre of gravity from midship, positive forward. [m]
    """
    u, v = velocities(speed, beta)
    r = yaw_rate(r_prime, length, speed)
    return mass * v * r + mass * x_g * r**2, -mass * u * r, -mass * x_g * u * r


def remove_rigid_body_inertia(X: npt.ArrayLike, Y: npt.ArrayLike, N: npt.ArrayLike,
                              speed: npt.ArrayLike, beta: npt.ArrayLike,
                              r_prime: npt.ArrayLike, *, length: float, mass: float,
                              x_g: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fluid forces ``(X_H, Y_H, N_H)`` from dynamometer readings in a steady turn. [N, N, N m]"""
    dx, dy, dn = rigid_body_inertia(speed, beta, r_prime, length=length, mass=mass, x_g=x_g)
    return (np.asarray(X, dtype=float) - dx, np.asarray(Y, dtype=float) - dy,
            np.asarray(N, dtype=float) - dn)


def unsteady_rigid_body_inertia(u: npt.ArrayLike, v: npt.ArrayLike, r: npt.ArrayLike,
                                udot: npt.ArrayLike, vdot: npt.ArrayLike, rdot: npt.ArrayLike,
                                *, mass: float, x_g: float, yaw_inertia: float
                                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The parts of the readings of an oscillating model that are rigid-body inertia.

    ``reading = fluid force + (dX, dY, dN)`` with the body-axis equations of motion at midship
    (Yasukawa & Yoshimura 2015, eq. (4), without the added masses)::

        dX = -m (u' - v r - x_G r^2)
        dY = -m (v' + u r + x_G r')
        dN = -(I_z r' + m x_G (v' + u r))

    (primes: time derivatives). In steady turning (u', v', r' = 0) they are
    :func:`rigid_body_inertia`.

    Parameters
    ----------
    u, v, r : array_like
        Surge and sway velocity at midship [m/s] and yaw rate [rad/s].
    udot, vdot, rdot : array_like
        Their time derivatives. [m/s^2, m/s^2, rad/s^2]
    mass : float
        Mass that moves with the model. [kg]
    x_g : float
        Centre of gravity from midship, positive forward. [m]
    yaw_inertia : float
        Moment of inertia in yaw about midship, I_z = I_zG + m x_G^2. [kg m^2]

    References
    ----------
    .. [1] H. Yasukawa, Y. Yoshimura, "Introduction of MMG standard method for ship maneuvering
       predictions", J. Mar. Sci. Technol. 20, 37-52, 2015.
    """
    u, v, r = (np.asarray(a, dtype=float) for a in (u, v, r))
    udot, vdot, rdot = (np.asarray(a, dtype=float) for a in (udot, vdot, rdot))
    dx = -mass * (udot - v * r - x_g * r**2)
    dy = -mass * (vdot + u * r + x_g * rdot)
    dn = -(yaw_inertia * rdot + mass * x_g * (vdot + u * r))
    return dx, dy, dn
def check_declaration(campaign: Any, result: Any) -> str | None:
    """Warn when the fitted Y'_r, N'_r point to a wrong ``[records] inertia_corrected``.

    In a turning run at beta = 0 the model's own inertia is a force ``-m U r`` in the reading
    (``-m' r'`` non-dimensional) and a moment ``-m x_G U r`` (``-m' x'_G r'``). Readings that
    still hold it but are declared fluid forces (``inertia_corrected = true``) give a fitted
    Y'_r lower than the fluid derivative by m' (for a normal hull m' ~ 2 C_B B/L is several
    times Y'_r, so Y'_r comes out negative, which no bare hull has); fluid forces declared as
    readings (``false``) give it higher by m'. N'_r (the paper's sign) shifts by m' x'_G.

    The check runs when the campaign has at least two RAT runs at ``|beta|`` <=
    :data:`NEAR_ZERO_DRIFT_DEG` and the fit has Y'_r. It reads the fitted Y'_r both ways (as
    declared, and with the inertia term the other way) and compares both with the range of
    the registered formulae's measured-sense Y'_r for the ship: it warns when the other reading
    lies closer to that range by more than half of m' and the declared one is more than three
    standard errors from it.

    Parameters
    ----------
    campaign : Campaign
    result : FitResult
        A fit of the campaign.

    Returns
    -------
    str or None
        The warning's message, or None when nothing is suspicious (or the check cannot run).

    Warns
    -----
    InertiaWarning
        Naming both readings, the fitted and the alternative Y'_r and N'_r, the formulae's range,
        m' and x'_G.
    """
    from ._warn import warn
    from .errors import InertiaWarning
    from .fit import _coefficient_data
    from .formulas import REGISTRY, estimate_all, paper_linear_derivatives

    coefficients = _coefficient_data(result)          # columns of plain values, by name
    fitted = set(coefficients["name"])
    if not getattr(campaign, "has_rat", False) or "Yr" not in _linear_names(result, fitted):
        return None
    near = (campaign.column("test") == "RAT") & (
        np.abs(np.asarray(campaign.column("beta_deg"), dtype=float)) <= NEAR_ZERO_DRIFT_DEG)
    if int(near.sum()) < 2:
        return None
    names = _linear_names(result, fitted)
    values = dict(zip(coefficients["name"], coefficients["value"], strict=True))
    d = paper_linear_derivatives(result.form, values)
    yr, nr = d["Yr"], d["Nr"]
    if not np.isfinite(yr):
        return None
    row = coefficients["name"].index(names["Yr"])
    if bool(coefficients["fixed"][row]):
        return None                                   # the user's value, not the runs'
    se = float(coefficients["stderr"][row])
    se = se if np.isfinite(se) else 0.0
    c = campaign.condition
    mass = c.mass
    m_prime = campaign.mass_prime
    displaced = m_prime is None
    if displaced:
        m_prime = 2.0 * c.C_B * campaign.ship.B / campaign.ship.L
        mass_text = f"m' = {m_prime:.4g} (the displaced mass: no mass given)"
    else:
        rig = float(getattr(campaign, "rig_mass", 0.0) or 0.0)
        m_prime = m_prime * (float(mass) + rig) / float(mass) if mass else m_prime
        mass_text = f"m' = {m_prime:.4g}" + (" (model and rig)" if rig else "")
    xg = (c.x_G or 0.0) / campaign.ship.L
    if c.mass:
        _, x_all = combined_mass(c.mass, c.x_G or 0.0, getattr(campaign, "rig_mass", 0.0),
                                 getattr(campaign, "rig_x_G", None))
        xg = x_all / campaign.ship.L
    moment = m_prime * xg
    declared = bool(campaign.inertia_corrected)
    sign = 1.0 if declared else -1.0          # the other reading: inertia in / not in
    yr_alt, nr_alt = yr + sign * m_prime, nr - sign * moment
    formulas = {}
    for set_name, est in estimate_all(campaign).items():
        f = paper_linear_derivatives(REGISTRY[set_name].model, est.values)
        if np.isfinite(f["Yr"]):
            formulas[set_name] = f
    if not formulas:
        return None
    y_lo = min(f["Yr"] for f in formulas.values())
    y_hi = max(f["Yr"] for f in formulas.values())
    n_lo = min(f["Nr"] for f in formulas.values())
    n_hi = max(f["Nr"] for f in formulas.values())

    def off(value: float) -> float:
        return max(y_lo - value, value - y_hi, 0.0)

    d_declared, d_other = off(yr), off(yr_alt)
    if not (d_other < d_declared - 0.5 * m_prime and d_declared > 3.0 * se):
        return None
    as_declared = ("fluid forces (inertia_corrected = true: nothing removed)" if declared else
                   "readings with the model's inertia in them (inertia_corrected = false: "
                   "m u r and m x_G u r removed)")
    other = ("readings with the model's inertia still in them" if declared else
             "fluid forces already (nothing to remove)")
    message = (
        f"{campaign.name}: [records] inertia_corrected = {str(declared).lower()} looks wrong: "
        f"read as {as_declared}, the runs give Y'r = {yr:.4g} (+- {se:.2g}) and N'r = {nr:.4g} "
        f"(the paper's signs); read as {other}, Y'r = {yr_alt:.4g} and N'r = {nr_alt:.4g}; the "
        f"formulae ({', '.join(formulas)}) give Y'r {y_lo:.4g} to {y_hi:.4g} and N'r "
        f"{n_lo:.4g} to {n_hi:.4g} for this ship ({mass_text}, x'G = {xg:.4g}); evidence: "
        f"{int(near.sum())} RAT runs at |beta| <= {NEAR_ZERO_DRIFT_DEG:g} deg, where Y' = "
        f"Y'r r' + ... and the rigid-body term is m' r'. Check the declaration (a beta = 0 "
        "turning run shows it)")
    warn(message, InertiaWarning)
    return message


def _linear_names(result: Any, fitted: Any = None) -> dict[str, str]:
    """The coefficient names of the fit's linear derivatives (Yb, Yr, Nb, Nr roles);
    ``fitted``: the names of the fit's coefficients, if at hand."""
    form = result.form
    if fitted is None:
        fitted = result.coefficients.index
    out = {}
    for eq, beta_order, r_order, role in (("Y", 1, 0, "Yb"), ("Y", 0, 1, "Yr"),
                                          ("N", 1, 0, "Nb"), ("N", 0, 1, "Nr")):
        for term in form.equation_terms(eq):
            if (term.beta_order, term.r_order) == (beta_order, r_order) \
                    and term.name in fitted:
                out[role] = term.name
                break
    return out
