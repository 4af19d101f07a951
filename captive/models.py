"""Manoeuvring model forms as declarative term lists.

Every form, with its equations and sources, is on the Model forms page of the documentation
(docs/models.rst).

Each model is linear in its coefficients: an equation's non-dimensional force is the sum over its
terms of ``coefficient * sign * regressor(beta, r')``. ``sign`` carries a source's printed sign
convention, e.g. the paper's ``- N'_r r'`` (its N'_r is positive). Under (beta, r') -> (-beta, -r')
the Y and N regressors are odd and the X regressors even.

``b`` is the drift angle in radians; ``v' = -sin(beta)``.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from .errors import FitError

__all__ = ["ModelForm", "Term", "TermColumns", "MODELS", "check_form", "declare", "get_model",
           "load_model_spec", "model_from_spec", "parse_term", "register_model"]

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
    factors : tuple of (str, bool, int), optional
        The regressor's factors as printed, ``(variable, in |bars|, power)`` with variable
        ``b``, ``v``, ``r`` or ``1`` (:func:`parse_term` gives them); None for a term with a
        hand-written regressor only. With them, columns of many terms share their factors
        (:class:`TermColumns`).
    """

    name: str
    equation: str
    expression: str
    regressor: Regressor
    sign: float = 1.0
    r_order: int = 0
    beta_order: int = 0
    factors: tuple[tuple[str, bool, int], ...] | None = None

    @property
    def pure_drift(self) -> bool:
        return self.r_order == 0

    def column(self, beta: np.ndarray, r_prime: np.ndarray) -> np.ndarray:
        """The design-matrix column, sign included."""
        if self.factors is not None:
            return TermColumns(beta, r_prime)(self)
        beta = np.asarray(beta, dtype=float)
        r_prime = np.asarray(r_prime, dtype=float)
        values = np.asarray(self.regressor(beta, r_prime), dtype=float)
        if not (values.shape == beta.shape == r_prime.shape):
            shape = np.broadcast_shapes(beta.shape, r_prime.shape)
            if values.shape != shape:                 # a constant term, or one variable only
                values = np.broadcast_to(values, shape)
        return self.sign * values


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

    # (the look-ups below are made once a form: a fit and a comparison ask them many times)
    @cached_property
    def equations(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(t.equation for t in self.terms))

    @cached_property
    def names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.terms)

    @cached_property
    def _by_name(self) -> dict[str, Term]:
        return {t.name: t for t in reversed(self.terms)}      # the first of a name wins

    @cached_property
    def _by_equation(self) -> dict[str, tuple[Term, ...]]:
        return {eq: tuple(t for t in self.terms if t.equation == eq) for eq in self.equations}

    def term(self, name: str) -> Term:
        found = self._by_name.get(name)
        if found is None:
            raise FitError(f"model {self.name!r} has no term {name!r}; its terms are "
                           f"{', '.join(self.names)}")
        return found

    def equation_terms(self, equation: str) -> tuple[Term, ...]:
        return self._by_equation.get(equation, ())

    def subset(self, names: Sequence[str], name: str | None = None) -> ModelForm:
        """The same form restricted to the terms ``names`` (in the form's order).

        Raises
        ------
        FitError
            For a name that is not a term of this form.
        """
        for n in names:
            self.term(n)
        keep = tuple(t for t in self.terms if t.name in set(names))
        return replace(self, name=name or f"{self.name}[{','.join(t.name for t in keep)}]",
                       terms=keep)

    def formula(self, equation: str) -> str:
        """The equation as text, e.g. ``"N' = Nb b - Nr r' + ..."``."""
        parts = []
        for t in self.equation_terms(equation):
            op = "-" if t.sign < 0 else "+"
            parts.append(f"{op} {t.name} {t.expression}")
        text = " ".join(parts)
        return f"{equation}' = " + (text[2:] if text.startswith("+ ") else text)


class TermColumns:
    """Terms' design columns at one set of runs (beta [rad], r'), each factor (``|b|``,
    ``v'^2``, ...) and each product of factors computed once for all the terms asked for.

    ``columns(term)`` is ``term.column(beta, r_prime)``, to the last bit: the regressor's
    product ``1 * f1 * f2 ...`` is ``f1 * f2 ...`` (a product by 1 is exact), and each factor
    is computed as the regressor computes it. A term without :attr:`Term.factors` (a
    hand-written regressor) is evaluated by its regressor.
    """

    #: Products of factors are kept up to this many runs (beyond, each is made when asked:
    #: a huge campaign holds its few factors, not a column a term).
    KEEP_PRODUCTS_UP_TO = 1 << 16

    def __init__(self, beta: Any, r_prime: Any) -> None:
        self.beta, self.r_prime = np.broadcast_arrays(np.asarray(beta, dtype=float),
                                                      np.asarray(r_prime, dtype=float))
        self._factors: dict[tuple[str, bool, int], np.ndarray] = {}
        self._products: dict[tuple[tuple[str, bool, int], ...], np.ndarray] = {}
        self._keep = self.beta.size <= self.KEEP_PRODUCTS_UP_TO

    def __call__(self, term: Term) -> np.ndarray:
        if term.factors is None:
            return term.column(self.beta, self.r_prime)
        return term.sign * self._product_of(term.factors)   # (a new array: products shared)

    def _product_of(self, factors: tuple[tuple[str, bool, int], ...]) -> np.ndarray:
        product = self._products.get(factors)
        if product is None:
            product = self._product(factors)
            if self._keep:
                self._products[factors] = product
        return product

    def scaled(self, term: Term, factor: float) -> np.ndarray:
        """``factor * self(term)`` to the last bit, in one product: ``(factor * sign) *
        regressor`` rounds as ``factor * (sign * regressor)`` (the sign is +-1, and rounding
        is symmetric in sign)."""
        if term.factors is None:
            return factor * self(term)
        return (factor * term.sign) * self._product_of(term.factors)

    def _product(self, factors: tuple[tuple[str, bool, int], ...]) -> np.ndarray:
        out = None
        for factor in factors:
            if factor[0] == "1":
                continue
            value = self._factor(factor)
            out = value if out is None else out * value
        return np.ones(self.beta.shape) if out is None else out

    def _factor(self, factor: tuple[str, bool, int]) -> np.ndarray:
        found = self._factors.get(factor)
        if found is None:
            var, absolute, power = factor
            if power != 1:                      # x^n from the factor x (or |x|) itself
                x = self._factor((var, absolute, 1))
                found = x ** power
            elif absolute:
                found = np.abs(self._factor((var, False, 1)))
            else:
                found = (self.beta if var == "b" else _v(self.beta) if var == "v"
                         else self.r_prime)
            self._factors[factor] = found
        return found


MODELS: dict[str, ModelForm] = {}


def _v(beta: np.ndarray) -> np.ndarray:
    """v' = -sin(beta)."""
    return -np.sin(beta)


_PAPER = ("S. Inoue, M. Hirano, K. Kijima, Hydrodynamic derivatives on ship manoeuvring, "
          "Int. Shipbuilding Progress 28(321), 1981, eqs (2-1), (2-2), (3-2)")


def check_form(form: ModelForm) -> ModelForm:
    """Check a model form's terms against port-starboard symmetry.

    Under (beta, r') -> (-beta, -r') every Y and N regressor must change sign and every X
    regressor keep it (a symmetric hull); the orders in beta and r' are those the parser read
    from the printed terms.

    Raises
    ------
    FitError
        For a term that breaks the symmetry, naming it.
    """
    b = np.array([0.05, 0.17, 0.31])
    r = np.array([0.3, -0.2, 0.55])
    for t in form.terms:
        plus, minus = t.column(b, r), t.column(-b, -r)
        want = plus if t.equation == "X" else -plus
        if not np.allclose(minus, want, rtol=1e-12, atol=1e-15):
            kind = "even" if t.equation == "X" else "odd"
            raise FitError(f"model {form.name!r}: term {t.name} = {t.expression} of the "
                           f"{t.equation} equation is not {kind} in (beta, r')")
    return form


def register_model(form: ModelForm) -> ModelForm:
    """Add a model form to :data:`MODELS`, checked (:func:`check_form`), where it is defined:
    the forms below, or a module of one's own (``register_model(declare(...))``)."""
    MODELS[form.name] = check_form(form)
    return form


def declare(name: str, *, description: str, reference: str = "",
            X: Sequence[str] = (), Y: Sequence[str] = (), N: Sequence[str] = ()) -> ModelForm:
    """A model form written as it is printed: each equation's terms as :func:`parse_term`
    reads them, ``"Nr = -r'"``, ``"Nrrb = b r'^2"``; names, signs and orders come from the
    text, nothing is entered twice. The basis is ``v`` when the terms are written in v'."""
    return model_from_spec({"name": name, "description": description, "reference": reference,
                            "X": list(X), "Y": list(Y), "N": list(N)})


def get_model(model: str | ModelForm | Mapping[str, Any]) -> ModelForm:
    """Look a model form up by name, build one from a spec, or pass one through.

    Parameters
    ----------
    model : str, ModelForm or mapping
        A name from :data:`MODELS`; the path of a ``.toml`` model spec; a spec mapping (see
        :func:`model_from_spec`); or a :class:`ModelForm`, returned as it is.

    Raises
    ------
    FitError
        For an unknown name or an invalid spec.
    """
    if isinstance(model, ModelForm):
        return model
    if isinstance(model, Mapping):
        return model_from_spec(model)
    if isinstance(model, str | Path) and str(model) in MODELS:
        return MODELS[str(model)]
    if isinstance(model, str | Path) and str(model).endswith(".toml"):
        return load_model_spec(model)
    raise FitError(f"unknown model {model!r}; known models: {', '.join(MODELS)} "
                   "(or give the path of a .toml model spec)")


# --- user-defined term sets ----------------------------------------------------------------------

_FACTOR = re.compile(r"\|(?P<abs_var>[bvr])'?\|(?:\^(?P<abs_pow>\d+))?"
                     r"|(?P<var>[bvr])'?(?:\^(?P<pow>\d+))?"
                     r"|(?P<one>1)")
_NAMED = re.compile(r"^\s*(?P<name>[XYN][A-Za-z0-9_]*)\s*=\s*(?P<expr>.+)$")


def parse_term(equation: str, text: str) -> Term:
    """One term from its printed form, e.g. ``"b|b|"``, ``"-r'"``, ``"Nbbr = b^2 r'"``.

    Grammar: an optional name (``NAME =``), an optional sign, then factors separated by spaces
    or ``*``. A factor is ``b`` (drift angle beta [rad]), ``v`` (v' = -sin(beta)) or ``r``
    (r'), optionally primed, optionally in absolute-value bars, optionally raised to an
    integer power (``^3``); ``1`` is the constant. Without a name the coefficient is called
    after the equation and the factors, each letter repeated by its power: ``"b r'^2"`` in Y
    is ``Ybrr``, ``"v'^3"`` is ``Yvvv``, ``"1"`` in X is ``X0``.

    Raises
    ------
    FitError
        When the text is not of this form, or mixes b and v.
    """
    if equation not in ("X", "Y", "N"):
        raise FitError(f"unknown equation {equation!r}; use X, Y or N")
    raw = str(text).strip()
    name = None
    named = _NAMED.match(raw)
    if named:
        name, raw = named["name"], named["expr"].strip()
        if name[0] != equation:
            raise FitError(f"term {text!r}: a coefficient of the {equation} equation must be "
                           f"named {equation}..., not {name!r}")
    sign = 1.0
    if raw and raw[0] in "+-":
        sign = -1.0 if raw[0] == "-" else 1.0
        raw = raw[1:].strip()
    factors: list[tuple[str, bool, int]] = []
    pos = 0
    body = raw.replace("*", " ")
    while pos < len(body):
        if body[pos].isspace():
            pos += 1
            continue
        m = _FACTOR.match(body, pos)
        if m is None or m.end() == pos:
            raise FitError(f"term {text!r} of equation {equation}: cannot read {body[pos:]!r} "
                           "(factors are b, v, r, optionally primed, in |bars| and raised to "
                           "^n; 1 is the constant)")
        if m["one"]:
            factors.append(("1", False, 1))
        elif m["abs_var"]:
            factors.append((m["abs_var"], True, int(m["abs_pow"] or 1)))
        else:
            factors.append((m["var"], False, int(m["pow"] or 1)))
        pos = m.end()
    if not factors:
        raise FitError(f"term {text!r} of equation {equation} is empty")
    letters = {f[0] for f in factors}
    if {"b", "v"} <= letters:
        raise FitError(f"term {text!r} mixes b and v; a model's derivatives are in one basis")
    if any(p < 1 for _, _, p in factors):
        raise FitError(f"term {text!r}: powers must be positive integers")
    if "1" in letters and len(factors) > 1:
        raise FitError(f"term {text!r}: the constant 1 stands alone")
    beta_order = sum(p for v, _, p in factors if v in "bv")
    r_order = sum(p for v, _, p in factors if v == "r")
    if name is None:
        name = equation + ("0" if letters == {"1"} else
                           "".join(v * p for v, _, p in factors))
    expression = _joined(factors)
    frozen = tuple(factors)

    def regressor(b: np.ndarray, r: np.ndarray) -> np.ndarray:
        out = np.ones(np.broadcast(b, r).shape)
        for var, absolute, power in frozen:
            if var == "1":
                continue
            x = b if var == "b" else (_v(b) if var == "v" else r)
            out = out * (np.abs(x) if absolute else x) ** power
        return out

    return Term(name=name, equation=equation, expression=expression, regressor=regressor,
                sign=sign, r_order=r_order, beta_order=beta_order, factors=frozen)


def _joined(factors: Sequence[tuple[str, bool, int]]) -> str:
    """Factors as printed: ``b|b|``, ``b r'^2``, ``v'^2 r'`` (no space before a |factor|)."""
    out = ""
    for var, absolute, power in factors:
        text = _printed(var, absolute, power)
        out += text if not out or absolute else " " + text
    return out


def _printed(var: str, absolute: bool, power: int) -> str:
    if var == "1":
        return "1"
    core = var if var == "b" else var + "'"
    core = f"|{core}|" if absolute else core
    return core + (f"^{power}" if power > 1 else "")


def model_from_spec(spec: Mapping[str, Any]) -> ModelForm:
    """A model form from a small declarative spec (no code).

    Parameters
    ----------
    spec : mapping
        ``name`` (str), optional ``description``, ``reference``, and for each equation fitted a
        key ``X``, ``Y`` or ``N`` holding a list of terms in the form :func:`parse_term` reads,
        e.g. ``{"name": "mine", "Y": ["b", "r'", "b|b|", "b^3"], "N": ["b", "-r'"]}``.
        The basis is ``"v"`` when the terms are written in v, else ``"beta"``.

    Raises
    ------
    FitError
        For a missing name, no terms, an unreadable term, duplicate coefficient names, or terms
        in both b and v.
    """
    if not isinstance(spec, Mapping):
        raise FitError("a model spec must be a mapping (a TOML table)")
    unknown = set(spec) - {"name", "description", "reference", "X", "Y", "N"}
    if unknown:
        raise FitError(f"model spec: unknown keys {', '.join(sorted(unknown))} (use name, "
                       "description, reference, X, Y, N)")
    name = spec.get("name")
    if not isinstance(name, str) or not name.strip():
        raise FitError("model spec: 'name' (a non-empty string) is required")
    terms: list[Term] = []
    for eq in ("X", "Y", "N"):
        entries = spec.get(eq, [])
        if isinstance(entries, str):
            entries = [e for e in entries.split(",") if e.strip()]
        if not isinstance(entries, Sequence):
            raise FitError(f"model spec {name!r}: {eq} must be a list of terms")
        terms.extend(parse_term(eq, str(e)) for e in entries)
    if not terms:
        raise FitError(f"model spec {name!r}: no terms (give lists X, Y and/or N)")
    seen: dict[str, str] = {}
    for t in terms:
        if t.name in seen:
            raise FitError(f"model spec {name!r}: two terms are both named {t.name!r} "
                           f"({seen[t.name]} and {t.expression}); name one explicitly, e.g. "
                           f"'{t.name}2 = {t.expression}'")
        seen[t.name] = t.expression
    uses_v = any("v'" in t.expression for t in terms)
    uses_b = any(re.search(r"\bb\b", t.expression) for t in terms)
    if uses_v and uses_b:
        raise FitError(f"model spec {name!r}: terms use both b and v'; choose one basis")
    return ModelForm(name=name.strip(), terms=tuple(terms), basis="v" if uses_v else "beta",
                     description=str(spec.get("description", "user-defined term set")),
                     reference=str(spec.get("reference", "")))


def load_model_spec(path: str | Path) -> ModelForm:
    """A model form from a TOML file holding a :func:`model_from_spec` spec.

    Raises
    ------
    FitError
        For a missing or unreadable file, or an invalid spec (the message names the file).
    """
    path = Path(path)
    if not path.is_file():
        raise FitError(f"{path}: no such model spec file")
    try:
        with path.open("rb") as fh:
            spec = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise FitError(f"{path}: not valid TOML: {exc}") from None
    spec.setdefault("name", path.stem)
    try:
        return model_from_spec(spec)
    except FitError as exc:
        raise FitError(f"{path}: {exc}") from None


# --- the built-in forms, declared as printed ---------------------------------------------------

register_model(declare(
    "inoue1981",
    Y=("Yb = b", "Yr = r'", "Ybb = b|b|", "Ybr = b|r'|", "Yrr = r'|r'|"),
    # the paper's N'_r is positive: N' = ... - N'_r r'
    N=("Nb = b", "Nr = -r'", "Nrr = r'|r'|", "Nrrb = b r'^2", "Nbbr = b^2 r'"),
    description="Inoue, Hirano & Kijima 1981: linear terms and |beta|-type 2nd-order terms; "
                "N' = Nb b - Nr r' + ... with the paper's positive Nr",
    reference=_PAPER))

register_model(declare(
    "kijima1990",
    Y=("Yb = b", "Yr = r'", "Ybb = b|b|", "Yrr = r'|r'|", "Ybbr = b^2 r'", "Ybrr = b r'^2"),
    N=("Nb = b", "Nr = r'", "Nbb = b|b|", "Nrr = r'|r'|", "Nbbr = b^2 r'", "Nbrr = b r'^2"),
    description="Kijima, Katsuno, Nakiri & Furukawa 1990: |beta|-type terms and cubic cross "
                "terms; N' = Nb b + Nr r' + ...",
    reference="K. Kijima, T. Katsuno, Y. Nakiri, Y. Furukawa, On the manoeuvring "
              "performance of a ship with the parameter of loading condition, "
              "J. Soc. Naval Arch. Japan 168, 1990"))

register_model(declare(
    "mmg_cubic",
    X=("X0 = 1", "Xvv = v'^2", "Xvr = v' r'", "Xrr = r'^2", "Xvvvv = v'^4"),
    Y=("Yv = v'", "Yr = r'", "Yvvv = v'^3", "Yvvr = v'^2 r'", "Yvrr = v' r'^2",
       "Yrrr = r'^3"),
    N=("Nv = v'", "Nr = r'", "Nvvv = v'^3", "Nvvr = v'^2 r'", "Nvrr = v' r'^2",
       "Nrrr = r'^3"),
    description="MMG standard method: cubic polynomials in v' = -sin(beta) and r'; "
                "X' = X0 + Xvv v'^2 + Xvr v' r' + Xrr r'^2 + Xvvvv v'^4 (X0 = -R'_0)",
    reference="H. Yasukawa, Y. Yoshimura, Introduction of MMG standard method for ship "
              "maneuvering predictions, J. Mar. Sci. Technol. 20, 2015"))

register_model(declare(
    "linear",
    Y=("Yb = b", "Yr = r'"),
    N=("Nb = b", "Nr = -r'"),
    description="Linear derivatives only, the paper's signs: Y' = Yb b + Yr r', "
                "N' = Nb b - Nr r'",
    reference=_PAPER))
