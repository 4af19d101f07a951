"""Forces from a set of coefficients in a model form, and the paper's linear derivatives.

Both work through the term lists of :mod:`captive.models` (``Term.column``), so that a formula
set's coefficients are evaluated exactly as a fit of the same model form would be, signs
included, and no polynomial is written twice.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..conventions import v_derivative_to_beta
from ..models import ModelForm, TermColumns, get_model

__all__ = ["LINEAR_NAMES", "model_forces", "paper_linear_derivatives"]

RESPONSE = {"X": "X_prime", "Y": "Y_prime", "N": "N_prime"}

#: The paper's linear derivatives, eqs (2-1), (2-2): Y' = Yb b + Yr r', N' = Nb b - Nr r'.
LINEAR_NAMES = ("Yb", "Yr", "Nb", "Nr")


def model_forces(model: str | ModelForm, coefficients: Mapping[str, float], beta: Any,
                 r_prime: Any = 0.0) -> dict[str, np.ndarray]:
    """Non-dimensional forces of a model form with the given coefficients.

    Parameters
    ----------
    model : str or ModelForm
        A model form of :data:`captive.models.MODELS`.
    coefficients : mapping
        ``{term name: value}``; terms of the model that are missing count as zero.
    beta : array_like
        Drift angle. [rad]
    r_prime : array_like
        Non-dimensional yaw rate r' = r L / U; broadcast against beta.

    Returns
    -------
    dict
        ``Y_prime``, ``N_prime`` (and ``X_prime`` when the model has an X equation and any X
        coefficient is given), each an array of the broadcast shape.
    """
    return _model_forces(get_model(model), coefficients, TermColumns(beta, r_prime))


def _model_forces(form: ModelForm, coefficients: Mapping[str, float],
                  columns: TermColumns) -> dict[str, np.ndarray]:
    """:func:`model_forces` at the runs of ``columns`` (the terms' columns there, shared by
    the forms evaluated at the same runs)."""
    out: dict[str, np.ndarray] = {}
    for eq in form.equations:
        terms = form.equation_terms(eq)
        if eq == "X" and not any(t.name in coefficients for t in terms):
            continue
        total = np.zeros(columns.beta.shape)
        for term in terms:
            value = coefficients.get(term.name)
            if value is not None:
                total = total + columns.scaled(term, float(value))
        out[RESPONSE[eq]] = total
    return out


def paper_linear_derivatives(model: str | ModelForm,
                             coefficients: Mapping[str, float]) -> dict[str, float]:
    """The linear derivatives of any model form in the paper's convention.

    Inoue, Hirano & Kijima (1981) eqs (2-1), (2-2): derivatives with respect to beta [rad],
    ``Y' = Y'_b b + Y'_r r' + ...`` and ``N' = N'_b b - N'_r r' + ...`` (N'_r positive for a
    normal hull). A term's printed sign comes from the model form; a v-form derivative converts
    to beta form by :func:`captive.conventions.v_derivative_to_beta` (exact for linear terms).
    The non-dimensional system and the added-mass convention are not changed.

    Returns
    -------
    dict
        ``Yb, Yr, Nb, Nr``; NaN for a derivative the model or the coefficients do not have.
    """
    form = get_model(model)
    out: dict[str, float] = {}
    for name, beta_order, candidates in _linear_terms(form):
        value = float("nan")
        for term_name, sign in candidates:
            if term_name in coefficients:
                value = float(coefficients[term_name]) * sign
                if form.basis == "v":
                    value = float(v_derivative_to_beta(value, beta_order))
                break
        if name == "Nr":
            value = -value            # the paper writes N' = ... - N'_r r'
        out[name] = value
    return out


_LINEAR_TERMS: dict[int, tuple[ModelForm, Any]] = {}


def _linear_term_names(form: ModelForm) -> frozenset[str]:
    """The terms :func:`paper_linear_derivatives` may read: no other coefficient of the form
    moves the linear derivatives (or C, which is made of them)."""
    return frozenset(name for _, _, candidates in _linear_terms(form)
                     for name, _ in candidates)


def _linear_terms(form: ModelForm) -> tuple[tuple[str, int, tuple[tuple[str, float], ...]], ...]:
    """Per linear derivative: its name, power of beta, and the form's terms of those powers
    (name and printed sign, in the form's order); kept per form object (hashing a form hashes
    every term)."""
    found = _LINEAR_TERMS.get(id(form))
    if found is not None and found[0] is form:
        return found[1]
    value = _linear_terms_of(form)
    if len(_LINEAR_TERMS) > 256:
        _LINEAR_TERMS.clear()
    _LINEAR_TERMS[id(form)] = (form, value)
    return value


def _linear_terms_of(form: ModelForm
                     ) -> tuple[tuple[str, int, tuple[tuple[str, float], ...]], ...]:
    out = []
    for eq, beta_order, r_order, name in (("Y", 1, 0, "Yb"), ("Y", 0, 1, "Yr"),
                                          ("N", 1, 0, "Nb"), ("N", 0, 1, "Nr")):
        out.append((name, beta_order, tuple(
            (term.name, term.sign) for term in form.equation_terms(eq)
            if (term.beta_order, term.r_order) == (beta_order, r_order))))
    return tuple(out)
