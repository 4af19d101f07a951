import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import warnings
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import openpyxl
import pandas as pd
import pytest
import synth

from captive import load_campaign
from captive.across import regression_form_columns
from captive.analysis import analyse
from captive.batch import refit
from captive.cli import main


def _tree(root, n_good=3, corrupt=True):
    for i in range(n_good):
        synth.write(root / "ships" / f"good{i}", synth.runs(noise=0.003, seed=i),
                    synth.toml_text(name=f"good{i}"))
    if corrupt:
        bad = synth.write(root / "ships" / "bad", synth.runs(), synth.toml_text(name="bad"))
        text = (bad / "runs.csv").read_text().splitlines()
        text[4] = text[4].replace("OTT", "O_T_T")
        (bad / "runs.csv").write_text("\n".join(text) + "\n")
    return root


def _parses(path):
    if path.suffix == ".json":
        json.loads(path.read_text())
    elif path.suffix == ".csv":
        list(csv.reader(path.open()))
    elif path.suffix == ".xlsx":
        openpyxl.load_workbook(path)
    else:
        path.read_text()


def test_refit_with_one_corrupt_campaign_exits_1_and_keeps_the_good(tmp_path, capsys):
    root = _tree(tmp_path / "archive")
    out = tmp_path / "reports"
    code = main(["refit", str(root), "--out", str(out), "--format", "csv,json,md,html,tex,xlsx"])
    _, err = capsys.readouterr()
    assert code == 1
    assert "failed: ships/bad:" in err and "row 4 (line 5)" in err and "Traceback" not in err
    for i in range(3):
        folder = out / "campaigns" / "ships" / f"good{i}"
        for ext in ("csv", "json", "md", "html", "tex", "xlsx"):
            _parses(folder / f"good{i}.{ext}")
    assert not (out / "campaigns" / "ships" / "bad").exists()
    failures = pd.read_csv(out / "failures.csv")
    assert list(failures["path"]) == ["ships/bad"]
    assert "test is 'O_T_T'" in failures["error"][0]
    coefs = pd.read_csv(out / "coefficients.csv")
    assert sorted(coefs["campaign"].unique()) == ["good0", "good1", "good2"]
    assert len(coefs) == 3 * 10 and {"value", "stderr", "ci_low", "ci_high", "system",
                                     "formula_inoue1981"} <= set(coefs.columns)
    batch = json.loads((out / "batch.json").read_text())
    assert batch["meta"]["n_failed"] == 1 and len(batch["tables"]["coefficients"]) == 30
    assert not (out / ".captive-tmp").exists()
    html = (out / "batch.html").read_text()
    # the derivatives against k and the non-linear ones against hull form (no trimmed pair)
    assert html.count('src="data:image/svg+xml;base64,') == 2
    assert "Figs 2.2-2.5" in html and "Figs 3.1-3.6" in html
    campaign_html = (out / "campaigns/ships/good0/good0.html").read_text()
    assert "kijima1990" in campaign_html and "data:image/svg+xml;base64," in campaign_html


def test_rerun_skips_unchanged_campaigns_unless_forced(tmp_path):
    root = _tree(tmp_path / "a", corrupt=False)
    out = tmp_path / "r"
    first = refit(root, out)
    assert (first.n_ok, first.n_skipped, first.exit_code) == (3, 0, 0)
    stamp = (out / "campaigns/ships/good1/good1.json").stat().st_mtime_ns
    second = refit(root, out)
    assert (second.n_ok, second.n_skipped) == (0, 3)
    assert (out / "campaigns/ships/good1/good1.json").stat().st_mtime_ns == stamp
    pd.testing.assert_frame_equal(first.coefficients, second.coefficients)
    table = synth.runs(noise=0.003, seed=99)
    table.to_csv(root / "ships/good1/runs.csv", index=False)          # new content
    third = refit(root, out)
    assert [o.relative for o in third.outcomes if o.status == "ok"] == ["ships/good1"]
    assert refit(root, out, force=True).n_ok == 3
    assert refit(root, out, formats=("json", "md")).n_ok == 3        # other options: refit


@pytest.mark.parametrize("make", [lambda: ThreadPoolExecutor(2),
                                  lambda: ProcessPoolExecutor(2)])
def test_executor_is_pluggable(tmp_path, make):
    root = _tree(tmp_path / "a")
    serial = refit(root, tmp_path / "serial")
    with make() as pool:
        parallel = refit(root, tmp_path / "parallel", executor=pool)
    assert [o.status for o in parallel.outcomes] == [o.status for o in serial.outcomes]
    pd.testing.assert_frame_equal(parallel.coefficients, serial.coefficients)
    a = (tmp_path / "serial/campaigns/ships/good0/good0.json").read_bytes()
    b = (tmp_path / "parallel/campaigns/ships/good0/good0.json").read_bytes()
    assert a == b


def test_progress_callback_and_jobs(tmp_path):
    root = _tree(tmp_path / "a")
    seen = []
    summary = refit(root, tmp_path / "o", jobs=2, progress=lambda o, d, t: seen.append((d, t)))
    assert seen[-1] == (4, 4) and summary.n_failed == 1


def test_usage_errors_exit_2(tmp_path, capsys):
    assert main(["refit", str(tmp_path / "none"), "--out", str(tmp_path / "o")]) == 2
    assert "no such directory" in capsys.readouterr().err
    root = _tree(tmp_path / "a", corrupt=False)
    assert main(["refit", str(root), "--out", str(tmp_path / "o"), "--format", "pdf"]) == 2
    err = capsys.readouterr().err
    assert "unknown report format pdf" in err and len(err.strip().splitlines()) == 1
    assert main(["refit", str(root)]) == 2                          # --out is required


def test_output_inside_the_root_is_not_taken_for_campaigns(tmp_path):
    root = _tree(tmp_path / "a", corrupt=False)
    refit(root, root / "reports")
    again = refit(root, root / "reports")
    assert len(again.outcomes) == 3


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_interrupted_refit_leaves_no_partial_files_and_a_rerun_completes(tmp_path, sig):
    root = tmp_path / "a"
    for i in range(60):
        synth.write(root / f"c{i:03d}", synth.runs(seed=i), synth.toml_text(name=f"c{i:03d}"))
    out = tmp_path / "o"
    cmd = [sys.executable, "-m", "captive.cli", "refit", str(root), "--out", str(out),
           "--format", "json,csv,md,tex,xlsx"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline:                 # wait until it is part-way through
        done = list((out / "campaigns").glob("*/*.xlsx")) if out.exists() else []
        if len(done) >= 5:
            break
        time.sleep(0.02)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode != 0
    assert "Traceback" not in err
    written = [p for p in out.rglob("*") if p.is_file()
               and not any(part.startswith(".") for part in p.relative_to(out).parts)]
    assert 0 < len(written) < 60 * 5 + 5, "the refit was not interrupted part-way"
    for path in written:                           # every visible file is whole
        _parses(path)
    assert not [p for p in out.rglob("*.tmp") if ".captive-tmp" not in p.parts]
    rerun = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert rerun.returncode == 0, rerun.stderr
    assert len(list((out / "campaigns").glob("*/c*.json"))) == 60
    assert not (out / ".captive-tmp").exists()
    assert os.path.getsize(out / "coefficients.csv") > 0


def test_the_regression_forms_of_a_self_propelled_campaign_are_of_its_hull_part(tmp_path):
    """The batch's Kijima rows of a campaign with rudder runs are fitted to the same readings
    as its coefficients: the hull part (readings less the rudder and propeller forces)."""
    src = Path(__file__).resolve().parents[1] / "sample_runs" / "KVLCC2-L7-self-propelled"
    shutil.copytree(src, tmp_path / "in" / src.name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        analysis = analyse(load_campaign(tmp_path / "in" / src.name))
        summary = refit(tmp_path / "in", tmp_path / "out", formats=("json",), progress=False)
    assert analysis.fitted is not None
    (outcome,) = summary.outcomes
    of_hull = regression_form_columns(analysis.fitted, "inoue1981", 0.05)
    of_readings = regression_form_columns(analysis.campaign, "inoue1981", 0.05)
    assert outcome.across_rows["value"] == pytest.approx(of_hull["value"], rel=1e-12)
    assert outcome.across_rows["value"] != pytest.approx(of_readings["value"], rel=1e-6)


def test_a_pool_takes_the_largest_campaigns_first(tmp_path):
    # the order comes from the bytes in each campaign's folder (raw records in a subfolder
    # count; a campaign nested inside another is not counted in it)
    from captive.batch import CampaignJob, _largest_first

    for name in ("small", "raw", "big"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "campaign.toml").write_text("x")
    (tmp_path / "small" / "runs.csv").write_bytes(b"x" * 10)
    (tmp_path / "big" / "runs.csv").write_bytes(b"x" * 3000)
    (tmp_path / "raw" / "records").mkdir()
    (tmp_path / "raw" / "records" / "r1.csv").write_bytes(b"x" * 5000)
    (tmp_path / "small" / "nested").mkdir()                 # another campaign, inside
    (tmp_path / "small" / "nested" / "campaign.toml").write_text("x")
    (tmp_path / "small" / "nested" / "runs.csv").write_bytes(b"x" * 9000)
    jobs = [CampaignJob(str(tmp_path / n), n, "", "inoue1981", ("json",), False, "")
            for n in ("small", "raw", "big")]
    assert [j.relative for j in _largest_first(jobs)] == ["raw", "big", "small"]


def _files(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name != ".refit.lock"}


def test_jobs_2_writes_the_batch_report_on_its_pool_with_the_same_bytes(tmp_path):
    # --jobs 2: the batch report's formats are written by the pool's workers (JSON, CSV and
    # the rest with the figures); every file must be the one a single process writes
    root = _tree(tmp_path / "a")
    formats = ("csv", "json", "md", "html", "tex")
    one = refit(root, tmp_path / "one", formats=formats, jobs=1, progress=False)
    two = refit(root, tmp_path / "two", formats=formats, jobs=2, progress=False)
    assert _files(tmp_path / "one") == _files(tmp_path / "two")
    assert [Path(f).relative_to(tmp_path / "one") for f in one.files] == \
        [Path(f).relative_to(tmp_path / "two") for f in two.files]
    assert "Figure (in the HTML report)" in (tmp_path / "two" / "batch.md").read_text()


_PARENT: list[int] = []


def _dies_in_a_worker(*args):
    """``captive.batch._batch_report_files`` that kills the pool worker it runs in."""
    import captive.batch as batch

    if os.getpid() != _PARENT[0]:
        os._exit(3)                                       # a worker killed mid-task
    return batch.__dict__["_batch_report_files_original"](*args)


@pytest.mark.skipif(sys.platform != "linux", reason="forks the pool's workers (Linux)")
def test_a_worker_dying_on_the_batch_report_leaves_it_to_the_refit(tmp_path, monkeypatch):
    import multiprocessing

    import captive.batch as batch

    if multiprocessing.get_start_method() != "fork":
        pytest.skip("the patch reaches the workers only when they are forked")
    _PARENT[:] = [os.getpid()]
    monkeypatch.setattr(batch, "_batch_report_files_original", batch._batch_report_files,
                        raising=False)
    monkeypatch.setattr(batch, "_batch_report_files", _dies_in_a_worker)
    root = _tree(tmp_path / "a", corrupt=False)
    summary = refit(root, tmp_path / "o", formats=("csv", "json"), jobs=2, progress=False)
    assert summary.n_failed == 0
    monkeypatch.undo()
    refit(root, tmp_path / "ref", formats=("csv", "json"), jobs=1, progress=False)
    assert _files(tmp_path / "o") == _files(tmp_path / "ref")
