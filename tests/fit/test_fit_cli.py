"""captive fit --method/--staged/--fix for every form, and captive compare-models."""

from __future__ import annotations

import json

import pytest

from captive.cli import main
from captive.models import MODELS

from ._synth import TOML, make_runs

SHAPE = {"campaign", "model", "n_runs", "coefficients", "diagnostics"}


@pytest.fixture
def campaign_dir(tmp_path):
    def _write(model="mmg_cubic", **kwargs):
        path = tmp_path / model
        path.mkdir(exist_ok=True)
        (path / "campaign.toml").write_text(TOML.format(name="synthetic"), encoding="utf-8")
        make_runs(model, noise=0.002, seed=1, **kwargs).to_csv(path / "runs.csv", index=False)
        return path
    return _write


def run(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("model", sorted(MODELS))
@pytest.mark.parametrize("options", [[], ["--method", "rlm"], ["--staged"],
                                     ["--method", "wls", "--staged"]])
def test_fit_json_has_the_first_fits_shape_for_every_form_and_method(model, options,
                                                                      campaign_dir, capsys):
    path = campaign_dir(model, se=True)
    code, out, err = run(["fit", path, "--model", model, *options, "--json", "-"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert set(d) >= SHAPE
    assert d["model"] == model and d["n_runs"] == 73
    assert set(d["coefficients"]) == set(MODELS[model].names)
    for entry in d["coefficients"].values():
        assert set(entry) == {"value", "stderr", "ci_low", "ci_high", "fixed"}
        assert entry["fixed"] is False
    assert d["staged"] == ("--staged" in options)
    assert d["method"] == (options[1] if options and options[0] == "--method" else "ols")


def test_fit_table_says_method_fixed_and_downweighted(campaign_dir, capsys):
    path = campaign_dir("inoue1981")
    code, out, _ = run(["fit", path, "--method", "rlm", "--fix", "Yr=0.08"], capsys)
    assert code == 0
    yr = [line for line in out.splitlines() if line.startswith("Yr ")]
    assert len(yr) == 1, out                                   # listed once, as fixed
    assert "0.08000" in yr[0] and "fixed (not estimated)" in yr[0] and "[" not in yr[0]
    assert "RLM" in out
    assert "down-weighted runs" in out
    code, out, _ = run(["fit", path, "--staged", "--json", str(path / "fit.json")], capsys)
    assert code == 0 and "OLS staged" in out
    assert json.loads((path / "fit.json").read_text())["staged"] is True


def test_fit_errors_are_one_line_exit_2(campaign_dir, capsys):
    path = campaign_dir("inoue1981")
    for argv, match in [(["--method", "wls"], "needs the runs' standard errors"),
                        (["--fix", "Yr"], "expected NAME=VALUE"),
                        (["--fix", "Yzz=1"], "no term 'Yzz'"),
                        (["--model", "bogus"], "invalid choice")]:
        code, out, err = run(["fit", path, *argv], capsys)
        assert code == 2 and len(err.strip().splitlines()) == 1 and match in err, err


def test_fit_a_user_spec_from_the_command_line(campaign_dir, tmp_path, capsys):
    path = campaign_dir("inoue1981")
    spec = tmp_path / "mine.toml"
    spec.write_text('Y = ["b", "r\'", "b|b|"]\nN = ["b", "-r\'"]\n', encoding="utf-8")
    code, out, err = run(["fit", path, "--model", spec, "--json", "-"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["model"] == "mine" and set(d["coefficients"]) == {"Yb", "Yr", "Ybb", "Nb", "Nr"}


def test_compare_models_prints_the_table_and_json(campaign_dir, capsys):
    path = campaign_dir("mmg_cubic")
    code, out, err = run(["compare-models", path], capsys)
    assert code == 0, err
    assert "order3" in out and "BIC" in out and out.strip().splitlines()[-1].startswith("N:")
    code, out, err = run(["compare-models", path, "--model", "inoue1981", "--model",
                          "mmg_cubic", "--json", "-"], capsys)
    d = json.loads(out)
    assert {row["candidate"] for row in d["table"]} == {"inoue1981", "mmg_cubic"}
    assert d["best"]["Y"]["bic"] == "mmg_cubic"
