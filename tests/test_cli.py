import json
import math
import subprocess
import sys

import pytest
import synth
from conftest import REPO

from captive.cli import main

SAMPLE = REPO / "sample_runs" / "H-full"


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_fit_prints_a_table_with_formula_estimates(capsys):
    code, out, err = run(["fit", str(SAMPLE)], capsys)
    assert code == 0 and err == ""
    assert "model inoue1981" in out and "95 % CI" in out and "inoue1981" in out
    yb = next(line for line in out.splitlines() if line.startswith("Yb "))
    assert "0.39150" in yb                    # eq (3-1) for ship H beside the fitted value
    assert "inertia removed: rigid-body" in out


def test_fit_json_to_stdout_has_the_promised_shape(capsys):
    code, out, err = run(["fit", str(SAMPLE), "--json", "-"], capsys)
    assert code == 0
    d = json.loads(out)
    assert d["campaign"] == "H-full" and d["model"] == "inoue1981" and d["n_runs"] == 46
    assert list(d["coefficients"]) == ["Yb", "Yr", "Ybb", "Ybr", "Yrr", "Nb", "Nr", "Nrr",
                                       "Nrrb", "Nbbr"]
    for c in d["coefficients"].values():
        assert set(c) >= {"value", "stderr", "ci_low", "ci_high"}
        assert c["ci_low"] < c["value"] < c["ci_high"]
    assert set(d["diagnostics"]) == {"Y", "N"}
    assert {"n", "rmse", "r2_centred", "condition_number"} <= set(d["diagnostics"]["Y"])


def test_fit_json_to_file_is_written(tmp_path, capsys):
    target = tmp_path / "out" / "fit.json"
    code, out, _ = run(["fit", str(SAMPLE), "--model", "inoue1981", "--json", str(target)],
                       capsys)
    assert code == 0 and "Yb" in out
    assert json.loads(target.read_text())["model"] == "inoue1981"
    assert [p.name for p in target.parent.iterdir()] == ["fit.json"]     # no temporary left


def _campaign_dir(tmp_path, name, L, B, d, C_B, mass, xg_aft, trim_ratio=0.0):
    ship = {"L": L, "B": B, "d_m": d, "C_B": C_B, "mass": mass, "x_G": -xg_aft * L,
            "rho": 1000.0}
    toml = synth.toml_text(ship, name=name).replace("trim = 0.0", f"trim = {trim_ratio * d!r}")
    return synth.write(tmp_path / name, synth.runs(ship=ship), toml)


def test_formulas_json_against_hand_computation_for_three_ships(tmp_path, capsys):
    """Eqs (3-1) and (4-22) by hand from Table 1 rows (ships C full, A ballast, H ballast-trim)."""
    pi = math.pi
    cases = [
        ("C-full", 2.5, 0.466, 0.156, 0.835, 151.26, -0.0268, 0.0),
        ("A-ballast", 2.5, 0.482, 0.111, 0.491, 65.90, 0.0126, 0.0),
        ("H-ballast-trim", 2.5, 0.408, 0.071, 0.715, 51.80, 0.0156, 0.700),
    ]
    results = {}
    for args in cases:
        name, L, B, d, CB, _, _, t = args
        folder = _campaign_dir(tmp_path, *args)
        code, out, err = run(["formulas", str(folder), "--json", "-"], capsys)
        assert code == 0, err
        got = results[name] = json.loads(out)
        assert got["campaign"] == name and list(got["formulas"]["inoue1981"]) == [
            "Yb", "Yr", "Nb", "Nr"]
        k = 2 * d / L
        yb0, yr0, nb0, nr0 = pi * k / 2 + 1.4 * CB * B / L, pi * k / 4, k, 0.54 * k - k * k
        want = {"Yb": yb0 * (1 + 2 * t / 3), "Yr": yr0 * (1 + 0.8 * t),
                "Nb": nb0 * (1 - 0.27 * t / (nb0 / yb0)), "Nr": nr0 * (1 + 0.3 * t)}
        for key, value in want.items():
            assert got["formulas"]["inoue1981"][key] == pytest.approx(value, rel=1e-12), key
    # one number worked out on paper, as a reader would check it: ship C, full load, Y'_b =
    # pi 0.1248 / 2 + 1.4 * 0.835 * 0.466 / 2.5 = 0.196035 + 0.217902
    assert results["C-full"]["formulas"]["inoue1981"]["Yb"] == pytest.approx(0.413937, abs=1e-6)


def test_errors_are_one_line_and_exit_2(tmp_path, capsys):
    code, out, err = run(["fit", str(tmp_path / "missing")], capsys)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "no such campaign directory" in err
    bad = synth.write(tmp_path / "bad", synth.runs())
    text = (bad / "runs.csv").read_text().splitlines()
    text[3] = text[3].replace("OTT", "XYZ")
    (bad / "runs.csv").write_text("\n".join(text) + "\n")
    code, _, err = run(["fit", str(bad)], capsys)
    assert code == 2 and "row 3 (line 4)" in err and "test is 'XYZ'" in err
    assert "Traceback" not in err


def test_unidentifiable_request_and_usage_errors_exit_2(tmp_path, capsys):
    ott = synth.write(tmp_path / "ott", synth.runs(test_matrix=synth.matrix(rat_r=())))
    code, out, err = run(["fit", str(ott), "--json", "-"], capsys)
    assert code == 0 and "omitted" in json.loads(out)
    code, _, err = run(["fit", str(ott), "--model", "nonsense"], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "invalid choice" in err
    code, _, err = run([], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1


def test_warnings_go_to_stderr(tmp_path, capsys):
    folder = synth.write(tmp_path / "w", synth.runs(),
                         synth.toml_text().replace("mass = 135.32", "mass = 160.0"))
    code, out, err = run(["fit", str(folder)], capsys)
    assert code == 0 and err.startswith("warning: ") and "disagrees" in err


def test_console_script_runs_without_traceback(tmp_path):
    exe = [sys.executable, "-m", "captive.cli"]
    ok = subprocess.run(exe + ["fit", str(SAMPLE), "--json", "-"], capture_output=True,
                        text=True, check=False)
    assert ok.returncode == 0 and json.loads(ok.stdout)["n_runs"] == 46
    bad = subprocess.run(exe + ["formulas", str(tmp_path)], capture_output=True, text=True,
                         check=False)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert "campaign.toml: missing file" in bad.stderr
