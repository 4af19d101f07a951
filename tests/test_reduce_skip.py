"""A folder with one broken record: an error by default, the rest kept with skip_bad."""

import shutil

import pytest
from conftest import REPO

from captive import RecordError
from captive.cli import main
from captive.io.profile import RecordWarning
from captive.reduce import reduce_directory

SAMPLE = REPO / "sample_runs" / "C-ballast-trim"


@pytest.fixture
def raw_with_one_broken(tmp_path):
    raw = tmp_path / "raw"
    shutil.copytree(SAMPLE / "raw", raw)
    files = sorted(raw.glob("*.csv"))
    lines = files[3].read_text().splitlines()
    files[3].write_text("\n".join(lines[:12]) + "\n")          # cut off after a few samples
    return raw, files[3], len(files)


def test_a_broken_record_stops_the_folder_by_default(raw_with_one_broken):
    raw, broken, _ = raw_with_one_broken
    with pytest.raises(RecordError, match=broken.name):
        reduce_directory(raw, SAMPLE / "profile.toml", length=2.5)


def test_skip_bad_keeps_the_others_and_lists_the_broken_one(raw_with_one_broken, tmp_path,
                                                            capsys):
    raw, broken, n = raw_with_one_broken
    with pytest.warns(RecordWarning, match=rf"1 of {n} records skipped: .*{broken.name}"):
        reduction = reduce_directory(raw, SAMPLE / "profile.toml", length=2.5, skip_bad=True)
    assert len(reduction.runs) == n - 1
    assert [f for f, _ in reduction.skipped] == [str(broken)]
    assert reduction.to_dict()["skipped"][0]["file"] == str(broken)
    out = tmp_path / "runs.csv"
    code = main(["reduce", str(raw), "--profile", str(SAMPLE / "profile.toml"), "--length",
                 "2.5", "--out", str(out), "--skip-bad"])
    err = capsys.readouterr().err
    assert code == 0 and "records skipped" in err and broken.name in err
    assert len(out.read_text().splitlines()) == n          # header + n - 1 runs
    assert main(["reduce", str(raw), "--profile", str(SAMPLE / "profile.toml")]) == 2
