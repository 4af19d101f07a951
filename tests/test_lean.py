"""A huge campaign's memory-lean routes (captive._lean) give the whole-array calls' numbers, bit
for bit, on campaigns bigger than one chunk (issue 17: the memory of a 10^6-run refit).

Each test runs the same arithmetic twice: with the lean routes (the campaign is above
``LARGE_RUNS``) and with them turned off (``LARGE_RUNS`` raised above the campaign), and
compares the bytes. The campaigns come from the independent generator in ``tests/synth.py``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest
import synth

import captive._lean as lean
from captive.analysis import analyse
from captive.campaign import Campaign, LoadCondition, Ship
from captive.fit import _residual_data, design_matrix, fit, variance_inflation
from captive.models import get_model

N_RUNS = lean.LARGE_RUNS + 4_321          # above the threshold, not a whole number of chunks


def _big_table(seed: int = 7) -> pd.DataFrame:
    """The generator's test matrix repeated to N_RUNS runs with scatter, and standard errors."""
    base = synth.matrix()
    reps = -(-N_RUNS // len(base))
    matrix = pd.concat([base] * reps, ignore_index=True).iloc[:N_RUNS]
    table = synth.runs(test_matrix=matrix, noise=2e-3, seed=seed, add_inertia=False)
    rng = np.random.default_rng(seed + 1)
    for col in ("X_se", "Y_se", "N_se"):
        table[col] = rng.uniform(0.005, 0.05, len(table))
    return table


@pytest.fixture(scope="module")
def big() -> Campaign:
    h = synth.SHIP_H
    return Campaign.from_runs(
        _big_table(), ship=Ship(name="H", L=h["L"], B=h["B"]),
        condition=LoadCondition(label="full", d_m=h["d_m"], trim=0.0, C_B=h["C_B"],
                                mass=h["mass"], x_G=h["x_G"]),
        rho=h["rho"], name="H-big", inertia_corrected=True)


@pytest.fixture
def whole(monkeypatch: pytest.MonkeyPatch) -> None:
    """The whole-array routes for every campaign."""
    monkeypatch.setattr(lean, "LARGE_RUNS", 10 ** 12)


def test_the_campaign_takes_the_lean_routes(big: Campaign) -> None:
    assert lean.is_large(big.n_runs) and big.n_runs % lean.CHUNK != 0
    assert big.n_runs > lean.CHUNK                 # more than one chunk of runs


@pytest.mark.parametrize("p", [1, 5, 6])
@pytest.mark.parametrize("weighted", [False, True])
def test_qr_projection_is_numpy_qr_bit_for_bit(p: int, weighted: bool) -> None:
    rng = np.random.default_rng(p)
    X = rng.standard_normal((N_RUNS, p)) * rng.uniform(0.01, 10.0, p)
    y = rng.standard_normal(N_RUNS)
    sw = np.sqrt(rng.uniform(0.2, 5.0, N_RUNS)) if weighted else np.ones(N_RUNS)
    q, r = np.linalg.qr(X * sw[:, None])
    projected, r_lean = lean.qr_projection(X, sw, y * sw)
    assert (q.T @ (y * sw)).tobytes() == projected.tobytes()
    assert r.tobytes() == np.ascontiguousarray(r_lean).tobytes()


def test_chunks_cover_the_runs_once() -> None:
    parts = list(lean.chunks(N_RUNS))
    assert parts[0].start == 0 and parts[-1].stop == N_RUNS and len(parts) == 2
    assert all(a.stop == b.start for a, b in zip(parts, parts[1:], strict=False))
    assert all(s.stop - s.start <= lean.CHUNK for s in parts)


def test_design_matrix_and_vif_as_whole_arrays(big: Campaign,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    form = get_model("kijima1990")
    terms = form.equation_terms("N")
    b, r = big.column("beta"), big.column("r_prime")
    X = design_matrix(terms, b, r)
    vif = variance_inflation(X)
    monkeypatch.setattr(lean, "LARGE_RUNS", 10 ** 12)
    X_whole = design_matrix(terms, b, r)
    assert X.tobytes() == X_whole.tobytes() and X.flags.c_contiguous
    assert vif.tobytes() == variance_inflation(X_whole).tobytes()


def _fit_numbers(result) -> dict:
    out = {"dict": result.to_dict(), "residuals": {k: np.asarray(v).tobytes() for k, v in
                                                     (_residual_data(result) or {}).items()}}
    out["X"] = {eq: p.X.tobytes() for eq, p in result.problems.items()}
    out["y"] = {eq: p.y.tobytes() for eq, p in result.problems.items()}
    return out


@pytest.mark.parametrize("options", [{}, {"method": "wls"}, {"fixed": {"Yrr": 0.035}},
                                     {"model": "kijima1990"}])
def test_fit_as_whole_arrays(big: Campaign, options: dict,
                             monkeypatch: pytest.MonkeyPatch) -> None:
    lean_numbers = _fit_numbers(fit(big, **options))
    monkeypatch.setattr(lean, "LARGE_RUNS", 10 ** 12)
    assert _fit_numbers(fit(big, **options)) == lean_numbers


def test_staged_estimates_as_whole_arrays(big: Campaign,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    """A staged fit's estimates and covariance (its leave-one-out residuals are n refits, an
    n x n count matrix: not made for a huge campaign here)."""
    from captive.fit import _coefficient_data, _covariance_data

    def numbers(result):
        covs = {eq: (names, cov.tobytes()) for eq, (names, cov) in
                _covariance_data(result).items()}
        data = _coefficient_data(result)
        return {k: data[k] for k in ("name", "value", "stderr", "ci_low", "ci_high")}, covs

    lean_numbers = numbers(fit(big, staged=True))
    monkeypatch.setattr(lean, "LARGE_RUNS", 10 ** 12)
    assert numbers(fit(big, staged=True)) == lean_numbers


def test_a_huge_fit_keeps_no_design(big: Campaign) -> None:
    """The result's regression problems make their design again when read (not kept)."""
    from captive._lazy import Deferred

    result = fit(big)
    for problem in result.problems.values():
        assert type(problem.__dict__["X"]) is Deferred
    assert result.problems["Y"].n == big.n_runs and result.problems["Y"].p == 5


def _analysis_tables(campaign: Campaign) -> dict:
    from captive._table import plain_tables

    analysis = analyse(campaign)
    tables = {name: {c: np.asarray(t.column(c), dtype=float).tobytes() if t.kinds[c] == "f"
                     else list(t.column(c)) for c in t.columns}
              for name, t in plain_tables(analysis.tables).items()}
    assert "force_curves" in tables and "coefficient_comparison" in tables
    conditions = analysis.ittc.conditions if hasattr(analysis.ittc, "conditions") else None
    return {"tables": tables, "notes": analysis.notes, "result": _fit_numbers(analysis.result),
            "conditions": None if conditions is None else conditions.runs.to_numpy().tobytes()}


def test_analysis_as_whole_arrays(big: Campaign, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every table of the analysis (the force-curve RMS a chunk at a time among them), the fit
    and the test conditions' per-run numbers: the same bytes both ways."""
    from captive.conditions import test_conditions

    lean_tables = _analysis_tables(big)
    lean_runs = test_conditions(big, warn=False).runs.to_numpy().tobytes()
    monkeypatch.setattr(lean, "LARGE_RUNS", 10 ** 12)
    fresh = Campaign.from_runs(big.runs.reset_index(drop=True), ship=big.ship,
                               condition=big.condition, rho=big.rho, name=big.name,
                               inertia_corrected=True)
    assert _analysis_tables(fresh) == lean_tables
    assert test_conditions(fresh, warn=False).runs.to_numpy().tobytes() == lean_runs


def test_refit_reports_as_whole_arrays(tmp_path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The batch refit's reports (JSON and CSV) and its tables: the same bytes both ways (the
    per-run residuals are compared in ``test_fit_as_whole_arrays``)."""
    from captive.batch import refit

    synth.write(tmp_path / "in" / "big", _big_table(), synth.toml_text(inertia_corrected=True))

    def files(out):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            summary = refit(tmp_path / "in", out, formats=("json", "csv"), force=True,
                            progress=False)
        assert summary.n_failed == 0
        return {p.relative_to(out).as_posix(): p.read_bytes() for p in sorted(out.rglob("*"))
                if p.is_file() and not p.name.startswith(".refit")}

    lean_files = files(tmp_path / "lean")
    monkeypatch.setattr(lean, "LARGE_RUNS", 10 ** 12)
    whole_files = files(tmp_path / "whole")
    assert lean_files.keys() == whole_files.keys() and len(lean_files) > 3
    assert b"force_curves" in lean_files["campaigns/big/big.csv"]
    for name, data in lean_files.items():
        assert data == whole_files[name], name
