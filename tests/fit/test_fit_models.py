"""Model forms as term lists: the named forms as DOMAIN.md prints them, and user specs."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import captive
from captive import FitError
from captive.models import MODELS, get_model, load_model_spec, model_from_spec, parse_term

from ._synth import TRUTH, forces, make_campaign

NAMES = {
    "inoue1981": "Yb Yr Ybb Ybr Yrr Nb Nr Nrr Nrrb Nbbr",
    "kijima1990": "Yb Yr Ybb Yrr Ybbr Ybrr Nb Nr Nbb Nrr Nbbr Nbrr",
    "mmg_cubic": "X0 Xvv Xvr Xrr Xvvvv Yv Yr Yvvv Yvvr Yvrr Yrrr Nv Nr Nvvv Nvvr Nvrr Nrrr",
    "linear": "Yb Yr Nb Nr",
}


@pytest.mark.parametrize("model", sorted(NAMES))
def test_named_forms_have_the_issues_terms(model):
    assert set(MODELS[model].names) == set(NAMES[model].split())


@pytest.mark.parametrize("model", sorted(NAMES))
def test_term_columns_reproduce_the_printed_equations(model):
    """Each form's terms, summed with the truth, give DOMAIN.md's polynomials."""
    rng = np.random.default_rng(1)
    b, r = rng.uniform(-0.4, 0.4, 50), rng.uniform(-0.9, 0.9, 50)
    form = MODELS[model]
    expected = dict(zip("XYN", forces(model, TRUTH[model], b, r), strict=True))
    for eq in form.equations:
        total = sum(TRUTH[model][t.name] * t.column(b, r) for t in form.equation_terms(eq))
        assert_allclose(total, expected[eq], rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("model", sorted(NAMES))
def test_port_starboard_symmetry(model):
    """Y and N terms are odd, X terms even under (beta, r') -> (-beta, -r')."""
    b, r = np.array([0.1, 0.3, -0.2]), np.array([0.5, -0.2, 0.7])
    for t in MODELS[model].terms:
        parity = 1 if t.equation == "X" else -1
        assert_allclose(t.column(-b, -r), parity * t.column(b, r), atol=1e-15)


def test_parse_term_names_orders_and_signs():
    t = parse_term("N", "Nbbr = -b^2 r'")
    assert (t.name, t.sign, t.beta_order, t.r_order) == ("Nbbr", -1.0, 2, 1)
    t = parse_term("Y", "b|r'|")
    assert (t.name, t.beta_order, t.r_order) == ("Ybr", 1, 1)
    assert_allclose(t.column(np.array([0.2]), np.array([-0.5])), [0.1])
    t = parse_term("Y", "v'^3")
    assert t.name == "Yvvv"
    assert_allclose(t.column(np.array([0.3]), np.array([0.0])), [-np.sin(0.3) ** 3])
    assert parse_term("X", "1").name == "X0"
    assert parse_term("Y", "b*r'^2").name == "Ybrr"


@pytest.mark.parametrize(("text", "match"), [
    ("b + r", "cannot read"), ("b v", "mixes b and v"), ("1 b", "constant 1 stands alone"),
    ("Nb = b", "must be named Y"), ("", "empty"), ("b^0", "positive integers"),
])
def test_parse_term_errors(text, match):
    with pytest.raises(FitError, match=match):
        parse_term("Y", text)


def test_user_defined_form_fits_like_a_named_one():
    """inoue1981 rewritten as a spec fits the same numbers."""
    spec = {"name": "inoue-by-hand",
            "Y": ["b", "r'", "b|b|", "b|r'|", "r'|r'|"],
            "N": ["b", "-r'", "r'|r'|", "Nrrb = b r'^2", "b^2 r'"]}
    form = model_from_spec(spec)
    assert form.basis == "beta" and form.names == tuple(MODELS["inoue1981"].names)
    campaign = make_campaign("inoue1981", noise=0.002, seed=1)
    mine, named = captive.fit(campaign, spec), captive.fit(campaign, "inoue1981")
    assert_allclose(mine.params[named.params.index], named.params, rtol=1e-12)
    assert mine.model == "inoue-by-hand"
    assert mine.to_dict()["model_form"]["equations"]["N"].startswith("N' = Nb b - Nr r'")
    # and it predicts (the form travels with the result, it is not looked up by name)
    assert_allclose(mine.predict(0.1, 0.2)["N_prime"], named.predict(0.1, 0.2)["N_prime"])


def test_spec_from_toml_and_noise_free_recovery_of_a_quintic(tmp_path):
    path = tmp_path / "quintic.toml"
    path.write_text('description = "pure-drift quintic"\nY = ["b", "b^3", "b^5"]\n'
                    'N = ["v", "v^3"]\n', encoding="utf-8")
    with pytest.raises(FitError, match="both b and v"):
        load_model_spec(path)
    path.write_text('Y = ["b", "b^3", "b^5"]\nN = ["b", "b|b|"]\n', encoding="utf-8")
    form = get_model(str(path))
    assert form.name == "quintic" and form.names == ("Yb", "Ybbb", "Ybbbbb", "Nb", "Nbb")
    truth = {"Yb": 0.3, "Ybbb": 2.0, "Ybbbbb": -5.0, "Nb": 0.1, "Nbb": 0.04}
    b = np.deg2rad(np.array([0, 2, -2, 5, -5, 8, -8, 12, -12, 16, -16, 20, -20], dtype=float))
    runs = _ott_runs(b, 0.3 * b + 2 * b**3 - 5 * b**5, 0.1 * b + 0.04 * b * np.abs(b))
    result = captive.fit(runs, str(path))
    for name, value in truth.items():
        assert abs(result[name] - value) < 1e-9


def _ott_runs(b, y, n):
    import pandas as pd

    from ._synth import RHO, D, L, U, campaign_of
    q = 0.5 * RHO * L * D * U**2
    table = pd.DataFrame({"run": [f"o{i}" for i in range(b.size)], "test": "OTT", "U": U,
                          "beta_deg": np.rad2deg(b), "r_prime": 0.0, "X": 0.0, "Y": y * q,
                          "N": n * q * L})
    return campaign_of(table)


def test_spec_errors(tmp_path):
    with pytest.raises(FitError, match="'name'"):
        model_from_spec({"Y": ["b"]})
    with pytest.raises(FitError, match="no terms"):
        model_from_spec({"name": "x"})
    with pytest.raises(FitError, match="both named 'Ybr'"):
        model_from_spec({"name": "x", "Y": ["b|r'|", "|b| r'"]})
    with pytest.raises(FitError, match="unknown keys Z"):
        model_from_spec({"name": "x", "Z": ["b"]})
    bad = tmp_path / "bad.toml"
    bad.write_text("Y = [", encoding="utf-8")
    with pytest.raises(FitError, match="not valid TOML"):
        get_model(str(bad))
    with pytest.raises(FitError, match="no such model spec"):
        get_model(str(tmp_path / "missing.toml"))


def test_subset_is_a_term_subset():
    sub = MODELS["kijima1990"].subset(["Yb", "Ybb", "Nb"])
    assert sub.names == ("Yb", "Ybb", "Nb")
    with pytest.raises(FitError, match="no term 'Yq'"):
        MODELS["kijima1990"].subset(["Yq"])


def test_built_in_forms_are_declared_as_printed_and_checked():
    """The built-in forms come from their printed terms (orders and signs read, not typed)."""
    from captive.models import MODELS, check_form, declare

    inoue = MODELS["inoue1981"]
    assert inoue.formula("N") == "N' = Nb b - Nr r' + Nrr r'|r'| + Nrrb b r'^2 + Nbbr b^2 r'"
    nrrb = inoue.term("Nrrb")
    assert (nrrb.beta_order, nrrb.r_order, nrrb.sign) == (1, 2, 1.0)
    assert MODELS["mmg_cubic"].basis == "v" and MODELS["mmg_cubic"].term("Xvvvv").beta_order == 4
    for form in MODELS.values():
        assert check_form(form) is form
    with pytest.raises(captive.FitError, match="Ybb = b\\^2 of the Y equation is not odd"):
        check_form(declare("bad", description="", Y=("Yb = b", "Ybb = b^2")))
    with pytest.raises(captive.FitError, match="X equation is not even"):
        check_form(declare("bad", description="", X=("Xv = v'",)))


@pytest.mark.parametrize("keep", [True, False])
def test_term_columns_are_each_terms_regressor_to_the_last_bit(keep, monkeypatch):
    """TermColumns shares factors between terms; each column must still be the regressor's
    own ``sign * 1 * f1 * f2 ...``, bit for bit (zeros of both signs and NaN included), and a
    term without factors falls back to its regressor."""
    from dataclasses import replace

    from captive.models import MODELS, TermColumns

    if not keep:                                  # a huge campaign: products not kept
        monkeypatch.setattr(TermColumns, "KEEP_PRODUCTS_UP_TO", 10)
    rng = np.random.default_rng(7)
    beta = np.r_[rng.normal(0, 0.3, 200), 0.0, -0.0, np.nan, 0.2]
    r_prime = np.r_[rng.normal(0, 0.5, 200), -0.0, 0.0, 0.4, np.nan]
    columns = TermColumns(beta, r_prime)
    for form in MODELS.values():
        for term in form.terms:
            by_regressor = term.sign * np.ones(beta.shape) * term.regressor(beta, r_prime)
            assert columns(term).tobytes() == by_regressor.tobytes(), term.name
            bare = replace(term, factors=None)
            assert columns(bare).tobytes() == by_regressor.tobytes(), term.name
    assert np.shares_memory(columns(MODELS["linear"].term("Yb")), beta) is False
    assert bool(columns._products) is keep
