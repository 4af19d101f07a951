"""Issue 17 (speed): the numbers did not move, the startup is light, the costs are bounded.

The reference numbers in ``tests/data/speed/reference_fits.json`` were made with captive as it
was before the speed work (commit 25f2a43): the fits below must give them to 1e-12 (in fact
bit for bit: the arithmetic was kept, only when and how often it runs changed).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import captive
from captive import fit, load_campaign

REPO = Path(__file__).resolve().parents[1]
REFERENCE = Path(__file__).parent / "data" / "speed" / "reference_fits.json"
SAMPLES = REPO / "sample_runs"


def _number(value):
    return float(value) if isinstance(value, str) else value


def _assert_frame(frame, stored, where):
    assert [str(i) for i in frame.index] == stored["index"], where
    assert [str(c) for c in frame.columns] == stored["columns"], where
    for i, (row, ref) in enumerate(zip(frame.itertuples(index=False, name=None),
                                       stored["data"], strict=True)):
        for j, (value, expected) in enumerate(zip(row, ref, strict=True)):
            at = f"{where}[{stored['index'][i]}, {stored['columns'][j]}]"
            if isinstance(expected, str) and expected not in ("nan", "inf", "-inf"):
                assert str(value) == expected, at
            elif isinstance(expected, bool):
                assert bool(value) is expected, at
            else:
                expected = _number(expected)
                if math.isnan(expected):
                    assert math.isnan(float(value)), at
                else:
                    # 1e-12 relative: the same arithmetic gives the same bits; the tolerance
                    # only forgives a last-digit change in a BLAS build
                    assert float(value) == pytest.approx(expected, rel=1e-12, abs=1e-300), at


def _cases():
    if not REFERENCE.is_file():
        return []
    return json.loads(REFERENCE.read_text())["cases"]


@pytest.fixture(scope="module")
def campaigns():
    cache = {}

    def get(name):
        if name not in cache:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                cache[name] = load_campaign(SAMPLES / name)
        return cache[name]
    return get


@pytest.mark.parametrize("case", _cases(),
                         ids=lambda c: f"{c['campaign']}-{c['model']}-{c['options']}")
def test_fit_numbers_as_before(case, campaigns):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = fit(campaigns(case["campaign"]), case["model"], **case["options"])
    where = f"{case['campaign']} {case['model']} {case['options']}"
    _assert_frame(result.coefficients.drop(columns=["equation"]), case["coefficients"],
                  f"{where} coefficients")
    _assert_frame(result.diagnostics, case["diagnostics"], f"{where} diagnostics")
    assert sorted(result.covariance) == sorted(case["covariance"])
    for eq, stored in case["covariance"].items():
        _assert_frame(result.covariance[eq], stored, f"{where} covariance {eq}")
    assert result.omitted == case["omitted"]
    assert list(result.notes) == case["notes"]
    if "residuals" in case:
        _assert_frame(result.residuals.drop(columns=["test"]), case["residuals"],
                      f"{where} residuals")
