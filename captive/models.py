"""Manoeuvring model forms as declarative term lists (DOMAIN.md section 4).

Each model is linear in its coefficients: an equation's non-dimensional force is the sum over its
terms of ``coefficient * sign * regressor(beta, r')``. ``sign`` carries a source's printed sign
convention, e.g. the paper's ``- N'_r r'`` (its N'_r is positive). Under (beta, r') -> (-beta, -r')
the Y and N regressors are odd and the X regressors even.

``b`` is the drift angle in radians; ``v' = -sin(beta)``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .errors import FitError

__all__ = ["ModelForm", "Term", "MODELS", "get_model"]

Regressor = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Term:
    """One term of a model equation.

    Attributes
    ----------
    name : str
        Coefficient name, e.g. ``"Ybb"``.
    equation : {"X", "Y", "N"}
    expression : str
        The regressor as printed, e.g. ``"b|b|"``.
    regressor : callable
        ``regressor(beta, r_prime) -> array``; beta in radians.
    sign : float
        +1 or -1: the printed sign in front of the coefficient.
    r_order : int
        Power of r' in the term (0: a pure-drift term, determined by OTT runs alone).
    beta_order : int
        Power of beta (or v') in the term.
    """

    name: str
    equation: str
    expression: str
    regressor: Regressor
    sign: float = 1.0
    r_order: int = 0
    beta_order: int = 0

    @property
    def pure_drift(self) -> bool:
        return self.r_order == 0

    def column(self, beta: np.ndarray, r_prime: np.ndarray) -> np.ndarray:
        """The design-matrix column, sign included."""
        beta = np.asarray(beta, dtype=float)
        r_prime = np.asarray(r_prime, dtype=float)
        return self.sign * np.broadcast_to(self.regressor(beta, r_prime), np.broadcast(
            beta, r_prime).shape).astype(float)


@dataclass(frozen=True)
class ModelForm:
    """A named model: its terms per equation, and what its coefficients are derivatives of.

    Attributes
    ----------
    name : str
    terms : tuple of Term
    basis : {"beta", "v"}
        Whether the coefficients are derivatives in beta or in v' = -sin(beta).
    description : str
    reference : str
    """

    name: str
    terms: tuple[Term, ...]
    basis: str
    description: str
    reference: str = ""

    @property
    def equations(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(t.equation for t in self.terms))

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.terms)

    def term(self, name: str) -> Term:
        for t in self.terms:
            if t.name == name:
                return t
        raise FitError(f"model {self.name!r} has no term {name!r}; its terms are "
                       f"{', '.join(self.names)}")

    def equation_terms(self, equation: str) -> tuple[Term, ...]:
        return tuple(t for t in self.terms if t.equation == equation)

    def formula(self, equation: str) -> str:
        """The equation as text, e.g. ``"N' = Nb b - Nr r' + ..."``."""
        parts = []
        for t in self.equation_terms(equation):
            op = "-" if t.sign < 0 else "+"
            parts.append(f"{op} {t.name} {t.expression}")
        text = " ".join(parts)
        return f"{equation}' = " + (text[2:] if text.startswith("+ ") else text)


def _t(name: str, expression: str, regressor: Regressor, *, sign: float = 1.0,
       beta_order: int, r_order: int) -> Term:
    return Term(name=name, equation=name[0], expression=expression, regressor=regressor,
                sign=sign, beta_order=beta_order, r_order=r_order)


def _v(beta: np.ndarray) -> np.ndarray:
    return -np.sin(beta)


def _beta_terms(prefix: str, spec: Sequence[tuple[str, str, Regressor, int, int, float]]
                ) -> tuple[Term, ...]:
    return tuple(_t(prefix + suffix, expr, fn, sign=sign, beta_order=bo, r_order=ro)
                 for suffix, expr, fn, bo, ro, sign in spec)


_INOUE_Y = (
    ("b", "b", lambda b, r: b, 1, 0, 1.0),
    ("r", "r'", lambda b, r: r, 0, 1, 1.0),
    ("bb", "b|b|", lambda b, r: b * np.abs(b), 2, 0, 1.0),
    ("br", "b|r'|", lambda b, r: b * np.abs(r), 1, 1, 1.0),
    ("rr", "r'|r'|", lambda b, r: r * np.abs(r), 0, 2, 1.0),
)
_INOUE_N = (
    ("b", "b", lambda b, r: b, 1, 0, 1.0),
    ("r", "r'", lambda b, r: r, 0, 1, -1.0),     # the paper's N'_r is positive: N' = ... - N'_r r'
    ("rr", "r'|r'|", lambda b, r: r * np.abs(r), 0, 2, 1.0),
    ("rrb", "b r'^2", lambda b, r: b * r**2, 1, 2, 1.0),
    ("bbr", "b^2 r'", lambda b, r: b**2 * r, 2, 1, 1.0),
)
_KIJIMA = (
    ("b", "b", lambda b, r: b, 1, 0, 1.0),
    ("r", "r'", lambda b, r: r, 0, 1, 1.0),
    ("bb", "b|b|", lambda b, r: b * np.abs(b), 2, 0, 1.0),
    ("rr", "r'|r'|", lambda b, r: r * np.abs(r), 0, 2, 1.0),
    ("bbr", "b^2 r'", lambda b, r: b**2 * r, 2, 1, 1.0),
    ("brr", "b r'^2", lambda b, r: b * r**2, 1, 2, 1.0),
)
_MMG_YN = (
    ("v", "v'", lambda b, r: _v(b), 1, 0, 1.0),
    ("r", "r'", lambda b, r: r, 0, 1, 1.0),
    ("vvv", "v'^3", lambda b, r: _v(b) ** 3, 3, 0, 1.0),
    ("vvr", "v'^2 r'", lambda b, r: _v(b) ** 2 * r, 2, 1, 1.0),
    ("vrr", "v' r'^2", lambda b, r: _v(b) * r**2, 1, 2, 1.0),
    ("rrr", "r'^3", lambda b, r: r**3, 0, 3, 1.0),
)
_MMG_X = (
    ("0", "1", lambda b, r: np.ones_like(b * r), 0, 0, 1.0),
    ("vv", "v'^2", lambda b, r: _v(b) ** 2, 2, 0, 1.0),
    ("vr", "v' r'", lambda b, r: _v(b) * r, 1, 1, 1.0),
    ("rr", "r'^2", lambda b, r: r**2, 0, 2, 1.0),
    ("vvvv", "v'^4", lambda b, r: _v(b) ** 4, 4, 0, 1.0),
)
_LINEAR_Y = _INOUE_Y[:2]
_LINEAR_N = _INOUE_N[:2]

_PAPER = ("S. Inoue, M. Hirano, K. Kijima, Hydrodynamic derivatives on ship manoeuvring, "
          "Int. Shipbuilding Progress 28(321), 1981, eqs (2-1), (2-2), (3-2)")

MODELS: dict[str, ModelForm] = {
    "inoue1981": ModelForm(
        name="inoue1981", basis="beta",
        terms=_beta_terms("Y", _INOUE_Y) + _beta_terms("N", _INOUE_N),
        description="Inoue, Hirano & Kijima 1981: linear terms and |beta|-type 2nd-order terms; "
                    "N' = Nb b - Nr r' + ... with the paper's positive Nr",
        reference=_PAPER),
    "kijima1990": ModelForm(
        name="kijima1990", basis="beta",
        terms=_beta_terms("Y", _KIJIMA) + _beta_terms("N", _KIJIMA),
        description="Kijima, Katsuno, Nakiri & Furukawa 1990: |beta|-type terms and cubic cross "
                    "terms; N' = Nb b + Nr r' + ...",
        reference="K. Kijima, T. Katsuno, Y. Nakiri, Y. Furukawa, On the manoeuvring "
                  "performance of a ship with the parameter of loading condition, "
                  "J. Soc. Naval Arch. Japan 168, 1990"),
    "mmg_cubic": ModelForm(
        name="mmg_cubic", basis="v",
        terms=(_beta_terms("X", _MMG_X) + _beta_terms("Y", _MMG_YN)
               + _beta_terms("N", _MMG_YN)),
        description="MMG standard method: cubic polynomials in v' = -sin(beta) and r'; "
                    "X' = X0 + Xvv v'^2 + Xvr v' r' + Xrr r'^2 + Xvvvv v'^4 (X0 = -R'_0)",
        reference="H. Yasukawa, Y. Yoshimura, Introduction of MMG standard method for ship "
                  "maneuvering predictions, J. Mar. Sci. Technol. 20, 2015"),
    "linear": ModelForm(
        name="linear", basis="beta",
        terms=_beta_terms("Y", _LINEAR_Y) + _beta_terms("N", _LINEAR_N),
        description="Linear derivatives only, the paper's signs: Y' = Yb b + Yr r', "
                    "N' = Nb b - Nr r'",
        reference=_PAPER),
}


def get_model(model: str | ModelForm) -> ModelForm:
    """Look a model form up by name (or pass one through)."""
    if isinstance(model, ModelForm):
        return model
    try:
        return MODELS[model]
    except KeyError:
        raise FitError(f"unknown model {model!r}; known models: {', '.join(MODELS)}") from None
