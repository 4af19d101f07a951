import filecmp

import pandas as pd
from conftest import REPO

import captive
from captive import sample_data

SAMPLES = REPO / "sample_runs"


def test_generator_regenerates_sample_runs_exactly(tmp_path):
    sample_data.main([str(tmp_path)])
    for spec in sample_data.SAMPLES:
        for name in ("campaign.toml", "runs.csv", "truth.json"):
            assert filecmp.cmp(tmp_path / spec.name / name, SAMPLES / spec.name / name,
                               shallow=False), f"{spec.name}/{name} differs from the generator"


def test_sample_says_it_is_synthetic_and_fits_near_its_truth():
    for spec in sample_data.SAMPLES:
        folder = SAMPLES / spec.name
        assert "SYNTHETIC" in (folder / "runs.csv").read_text().splitlines()[0]
        assert "SYNTHETIC" in (folder / "campaign.toml").read_text()
        result = captive.fit(captive.load_campaign(folder))
        truth = pd.Series(spec.truth)[result.coefficients.index]
        z = (result.coefficients["value"] - truth) / result.coefficients["stderr"]
        assert (z.abs() < 4).all(), z            # 4 standard errors: a loose, honest bound
