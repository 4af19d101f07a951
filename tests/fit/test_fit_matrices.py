"""The test matrices tanks run: static drift at several beta plus yaw runs at beta = 0.

Such a matrix determines every term but the cross terms (beta and r' together): each named form
is fitted without them, says why and which runs would determine them, and recovers the other
coefficients exactly; compare, compare-models and refit do the same, with --fix and spec files.
"""

from __future__ import annotations

import json

import pytest

import captive
from captive import IdentifiabilityError
from captive.cli import main
from captive.compare import compare
from captive.fit import determinable_terms
from captive.selection import compare_models

from ._synth import OTT_DEG, TOML, TRUTH, make_campaign, make_runs

# static drift at several beta, and yaw runs at beta = 0 at four |r'| of both signs
DRIFT_AND_YAW = [("OTT", b, 0.0) for b in OTT_DEG] + [
    ("RAT", 0.0, r) for r in (0.2, 0.4, 0.6, 0.8, -0.2, -0.4, -0.6, -0.8)]

CROSS = {"inoue1981": {"Ybr", "Nrrb", "Nbbr"},
         "kijima1990": {"Ybbr", "Ybrr", "Nbbr", "Nbrr"},
         "mmg_cubic": {"Yvvr", "Yvrr", "Nvvr", "Nvrr", "Xvr"},
         "linear": set()}


@pytest.mark.parametrize("model", sorted(CROSS))
def test_every_named_form_fits_what_drift_and_yaw_at_zero_determine(model):
    campaign = make_campaign(model, matrix=DRIFT_AND_YAW)
    result = captive.fit(campaign, model)
    assert set(result.omitted) == CROSS[model] == set(result.runs_to_add)
    for name in CROSS[model]:
        assert "every RAT run is at beta = 0" in result.omitted[name]
        assert "RAT runs at drift angles beta != 0" in result.runs_to_add[name]
    for name, value in TRUTH[model].items():                 # the rest exactly (no noise)
        if name not in CROSS[model]:
            assert result[name] == pytest.approx(value, abs=1e-10), name
    assert result.fits_yaw_rate
    if CROSS[model]:
        with pytest.raises(IdentifiabilityError) as err:
            captive.fit(campaign, model, undetermined="raise")
        assert set(err.value.terms) == CROSS[model]


def test_compare_uses_the_nonlinear_reference_not_a_linear_fallback():
    campaign = make_campaign("inoue1981", matrix=DRIFT_AND_YAW, noise=0.001, seed=2)
    cmp = compare(campaign)
    assert cmp.reference == "inoue1981"
    assert {"inoue1981", "kijima1990", "mmg_cubic", "linear"} <= set(cmp.fits)
    assert not any("reference fit" in n for n in cmp.notes)
    assert any(n.startswith("model kijima1990 fitted without") for n in cmp.notes)
    assert "fit:inoue1981" in set(cmp.stability["source"])
    fixed = compare(campaign, fixed={"Yrr": 0.04})
    assert fixed.fits["inoue1981"].fixed == {"Yrr": 0.04}
    assert fixed.fits["kijima1990"].fixed == {"Yrr": 0.04}
    assert fixed.fits["mmg_cubic"].fixed == {}                # it has no Yrr


def test_compare_models_compares_the_forms_without_their_cross_terms():
    campaign = make_campaign("kijima1990", matrix=DRIFT_AND_YAW, noise=0.001, seed=3)
    comparison = compare_models(campaign, ["linear", "inoue1981", "kijima1990", "mmg_cubic"])
    table = comparison.table.set_index(["equation", "candidate"])
    assert (comparison.table["note"] == "").all()             # every form was fitted
    assert table.at[("Y", "kijima1990"), "left_out"] == "Ybbr, Ybrr"
    assert table.at[("Y", "linear"), "left_out"] == ""
    assert "only linear" not in comparison.answer["Y"]
    assert "kijima1990 without Ybbr, Ybrr" in comparison.answer["Y"]
    assert not comparison.not_fitted


def test_compare_models_says_when_one_form_only_could_be_fitted():
    campaign = make_campaign("inoue1981", matrix=DRIFT_AND_YAW, noise=0.001, seed=3)
    form = captive.get_model("kijima1990")
    comparison = compare_models(campaign, {"linear": "linear",
                                           "kijima-all": (form, form.names)})
    assert "kijima-all" in comparison.not_fitted
    assert comparison.answer["Y"].startswith("Y: only linear")
    assert "criteria compare nothing" in comparison.answer["Y"]
    assert "prefer" not in comparison.answer["Y"]
    with pytest.raises(captive.FitError, match="no candidate has a term Xyz"):
        compare_models(campaign, ["linear"], fixed={"Xyz": 1.0})




def _write(folder, name="drift-yaw", model="kijima1990"):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "campaign.toml").write_text(TOML.format(name=name), encoding="utf-8")
    make_runs(model, matrix=DRIFT_AND_YAW, noise=0.001, seed=4).to_csv(folder / "runs.csv",
                                                                       index=False)
    return folder


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_fit_leaves_the_cross_terms_out_and_strict_refuses(tmp_path, capsys):
    path = _write(tmp_path / "c")
    code, out, err = _run(["fit", path, "--model", "kijima1990"], capsys)
    assert code == 0, err
    left = [line for line in out.splitlines() if "left out" in line]
    assert {line.split()[0] for line in left} == CROSS["kijima1990"]
    assert all("to determine it: RAT runs at drift angles beta != 0" in x for x in left)
    code, out, err = _run(["fit", path, "--model", "kijima1990", "--strict"], capsys)
    assert code == 2 and "cannot determine Ybbr" in err and len(err.splitlines()) == 1


def test_cli_compare_and_compare_models_take_fix_and_specs(tmp_path, capsys):
    path = _write(tmp_path / "c")
    spec = tmp_path / "mine.toml"
    spec.write_text('Y = ["b", "r\'", "b|b|", "r\'|r\'|"]\nN = ["b", "-r\'", "r\'|r\'|"]\n',
                    encoding="utf-8")
    code, out, err = _run(["compare", path, "--reference", spec, "--fix", "Yrr=0.04",
                           "--json", "-"], capsys)
    assert code == 0, err
    d = json.loads(out)["campaigns"]["drift-yaw"]
    assert d["reference"] == "mine"
    assert any("fixed in every form that has them: Yrr = 0.04" in n for n in d["notes"])
    code, out, err = _run(["compare-models", path, "--model", "kijima1990", "--model", spec,
                           "--fix", "Nb=0.14", "--json", "-"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["fixed"] == {"Nb": 0.14} and {r["candidate"] for r in d["table"]} == {
        "kijima1990", "mine"}
    code, _, err = _run(["compare-models", path, "--fix", "Nb"], capsys)
    assert code == 2 and "captive compare-models: --fix 'Nb'" in err


def test_refit_takes_a_spec_and_fix_and_hashes_the_spec_contents(tmp_path, capsys):
    root = tmp_path / "archive"
    _write(root / "a", name="a")
    spec = tmp_path / "mine.toml"
    spec.write_text('Y = ["b", "r\'", "b|b|"]\nN = ["b", "-r\'"]\n', encoding="utf-8")
    out = tmp_path / "reports"
    argv = ["refit", root, "--out", out, "--model", spec, "--fix", "Nb=0.14", "--jobs", "1",
            "--format", "json"]
    code, text, err = _run(argv, capsys)
    assert code == 0, err
    report = json.loads((out / "campaigns" / "a" / "a.json").read_text())
    rows = {r["name"]: r for r in report["tables"]["coefficients"]}
    assert rows["Nb"]["fixed"] is True and rows["Nb"]["stderr"] is None
    assert report["meta"]["model"] == "mine"
    code, text, _ = _run(argv, capsys)
    assert "1 unchanged (skipped)" in text
    spec.write_text('Y = ["b", "r\'", "b|b|", "r\'|r\'|"]\nN = ["b", "-r\'"]\n',
                    encoding="utf-8")                      # the spec changed: refitted
    code, text, _ = _run(argv, capsys)
    assert "1 fitted, 0 unchanged" in text
    code, text, _ = _run(argv[:-4] + ["--fix", "Nb=0.15", "--jobs", "1", "--format", "json"],
                         capsys)
    assert "1 fitted, 0 unchanged" in text                 # so did the fixed value
    code, _, err = _run(["refit", root, "--out", out, "--fix", "Nzz=1"], capsys)
    assert code == 2 and "no term 'Nzz'" in err


def test_check_identifiability_and_determinable_terms_plan_the_same_matrix():
    beta = [m[1] for m in DRIFT_AND_YAW]
    r = [m[2] for m in DRIFT_AND_YAW]
    kept, why, add = determinable_terms("kijima1990", beta, r, degrees=True)
    assert set(why) == CROSS["kijima1990"] == set(add)
    assert set(kept) == set(captive.get_model("kijima1990").names) - CROSS["kijima1990"]
    assert set(captive.check_identifiability("kijima1990", beta, r, degrees=True)) == set(why)
