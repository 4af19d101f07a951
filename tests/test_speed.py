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


# --- startup: heavy libraries imported where first needed --------------------------------------

def _python(code: str) -> str:
    env = {**__import__("os").environ, "PYTHONPATH": str(REPO)}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, env=env, cwd=str(REPO.parent)).stdout


HEAVY = ("matplotlib", "statsmodels", "scipy", "pandas")


def test_import_captive_loads_no_heavy_library():
    loaded = _python("import sys, captive\n"
                     f"print(' '.join(m for m in {HEAVY!r} if m in sys.modules))").split()
    assert loaded == []


def test_help_loads_no_heavy_library():
    code = ("import sys, contextlib, io\n"
            "from captive.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    main(['--help']) if False else None\n"
            "    try:\n"
            "        main(['refit', '--help'])\n"
            "    except SystemExit:\n"
            "        pass\n"
            f"print(' '.join(m for m in {HEAVY!r} if m in sys.modules))")
    assert _python(code).split() == []


def test_an_ols_fit_and_analysis_load_neither_statsmodels_nor_matplotlib(tmp_path):
    code = ("import sys, warnings\n"
            "warnings.simplefilter('ignore')\n"
            "import captive\n"
            f"c = captive.load_campaign({str(SAMPLES / 'H-full')!r})\n"
            "captive.analyse(c)\n"
            "print(' '.join(m for m in ('statsmodels', 'matplotlib', 'scipy.stats') "
            "if m in sys.modules))")
    assert _python(code).split() == []


def test_lazy_names_are_the_functions_not_the_modules():
    import captive.bootstrap  # noqa: F401 - the submodules, imported by name
    import captive.fit  # noqa: F401

    assert callable(captive.fit) and captive.fit.__module__ == "captive.fit"
    assert callable(captive.bootstrap) and captive.bootstrap.__name__ == "bootstrap"
    assert set(captive.__all__) <= set(dir(captive))
    for name in captive.__all__:
        assert getattr(captive, name) is not None
    with pytest.raises(AttributeError):
        captive.no_such_name  # noqa: B018


# --- scipy.special in place of scipy.stats: the same numbers, bit for bit ----------------------

def test_distributions_equal_scipy_stats_bit_for_bit():
    from scipy import stats

    from captive import _distributions as d

    q = np.array([0.0, 1e-12, 0.025, 0.5, 0.975, 0.995, 1.0, 1.5, -0.1, np.nan])
    dfs = np.array([0.5, 1, 2.5, 7, 96, 1e6, np.inf, 0, -1])
    for df in dfs:
        np.testing.assert_array_equal(d.t_ppf(q, df), stats.t.ppf(q, df))
        x = np.linspace(-8, 8, 41)
        np.testing.assert_array_equal(d.t_cdf(x, df), stats.t.cdf(x, df))
    np.testing.assert_array_equal(d.norm_ppf(q), stats.norm.ppf(q))
    x = np.concatenate([np.linspace(-40, 40, 81), [np.inf, -np.inf, np.nan]])
    np.testing.assert_array_equal(d.norm_cdf(x), stats.norm.cdf(x))
    F = np.concatenate([np.linspace(-1, 60, 123), [np.inf, np.nan]])
    for a, b in ((1, 10), (3.5, 50), (12, 2), (0, 4), (5, -1)):
        np.testing.assert_array_equal(d.f_sf(F, a, b), stats.f.sf(F, a, b))
    assert isinstance(d.t_ppf(0.975, 10.0), float)


# --- the report writers: plain tables give what the DataFrames gave --------------------------

def _reference_json(report) -> bytes:
    """The JSON writer as it was: every table through its DataFrame, one json.dumps."""
    from captive._plain import column_values as _column_values
    from captive._plain import to_plain

    tables = {}
    undefined = {}
    for name, frame in report.tables.items():
        cols = [_column_values(frame[c]) for c in frame.columns]
        names = [str(c) for c in frame.columns]
        tables[name] = [dict(zip(names, row, strict=True)) for row in zip(*cols, strict=True)]
        for column, series in frame.items():
            if series.dtype.kind == "f" and not np.isfinite(series.to_numpy()).all():
                undefined[f"tables.{name}.{column}"] = (
                    "null where the row has no such number (a formula set without that "
                    "coefficient, a statistic undefined for the fit)")
    payload = {"schema": f"captive.{report.kind}-report",
               "schema_version": report.meta.get("schema_version"), "kind": report.kind,
               "title": report.title, "meta": to_plain(report.meta), "tables": tables,
               "notes": list(report.notes)}
    if undefined:
        payload["undefined"] = undefined
    return (json.dumps(payload, allow_nan=False) + "\n").encode()


def _reference_csv(report) -> bytes:
    """The CSV writer as it was: csv.writer, a row a value, from the DataFrames."""
    import csv
    import io

    from captive._plain import column_values as _column_values
    from captive.report.writers import _csv_value, _flatten, neutralise

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["section", "item", "field", "value"])
    for key, value in _flatten(report.meta):
        writer.writerow(["meta", neutralise(key), "value", _csv_value(value)])
    for name, table in report.tables.items():
        if not len(table.columns):
            continue
        fields = [str(c) for c in table.columns]
        columns = [_column_values(table[c]) for c in table.columns]
        at = fields.index("name") if "name" in fields else 0
        prefix = columns[fields.index("set")] if "set" in fields and "name" in fields else None
        for i, row in enumerate(zip(*columns, strict=True)):
            item = str(row[at]) if prefix is None else f"{prefix[i]}/{row[at]}"
            if isinstance(row[at], str) or prefix is not None:
                item = neutralise(item)
            writer.writerows([name, item, neutralise(f), _csv_value(v)]
                             for f, v in zip(fields, row, strict=True))
    for i, note in enumerate(report.notes):
        writer.writerow(["notes", str(i + 1), "text", neutralise(note)])
    return buf.getvalue().encode("utf-8", errors="backslashreplace")


@pytest.mark.parametrize("name", ["H-full", "A-ballast-trim", "C-ballast-trim",
                                  "S60-4210W-d0.6-trim+0.414", "H-full-pmm"])
def test_reports_from_plain_tables_equal_those_from_dataframes(name, campaigns):
    from captive.analysis import analyse
    from captive.report import campaign_report
    from captive.report.writers import render_files

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        report = campaign_report(analyse(campaigns(name)))
    files = render_files(report, "unused", "x", ("json", "csv"))   # plain tables, no frames
    fast = {p.suffix: data for p, data in files.items()}
    assert fast[".json"] == _reference_json(report)
    assert fast[".csv"] == _reference_csv(report)
    # and each plain table's dtype kinds are its DataFrame's
    from captive._table import plain_tables

    for table_name, table in plain_tables(report.tables).items():
        frame = report.tables[table_name]
        assert table.names == [str(c) for c in frame.columns], table_name
        floats = {str(c) for c in frame.columns if frame[c].dtype.kind == "f"}
        assert set(table.float_columns()) == floats, table_name


@pytest.mark.parametrize("name", ["H-full", "KVLCC2-L7-self-propelled", "H-full-pmm"])
def test_human_readable_formats_from_plain_tables_equal_those_from_dataframes(name, campaigns):
    """Markdown, HTML and LaTeX read the plain tables' cells; a report of the same tables as
    DataFrames gives the same bytes."""
    import dataclasses

    from captive.analysis import analyse
    from captive.report import campaign_report
    from captive.report.writers import render_html, render_latex, render_markdown

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        report = campaign_report(analyse(campaigns(name)))
    frames = dataclasses.replace(report, tables={k: report.tables[k] for k in report.tables})
    for render in (render_markdown, render_html, render_latex):
        assert render(report) == render(frames), render.__name__


def test_machine_formats_make_neither_the_layout_nor_dataframes():
    """A JSON+CSV report never makes the sections and display tables of the human-readable
    formats, nor the DataFrames of its tables."""
    from captive._lazy import Deferred
    from captive.analysis import analyse
    from captive.report import campaign_report
    from captive.report.writers import render_files

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        report = campaign_report(analyse(load_campaign(SAMPLES / "H-full")))
    render_files(report, "unused", "x", ("json", "csv"))
    assert type(report.__dict__["sections"]) is Deferred
    assert type(report.__dict__["display"]) is Deferred
    made = [n for n, t in report.tables.tables().items() if t._frame is not None]
    assert made == [], made
    assert report.sections                  # made when read, as before
    assert "coefficients" in report.display


def test_csv_fields_quoted_as_the_csv_module_quotes_them():
    import csv
    import io

    from captive.report.writers import _csv_field

    rng = np.random.default_rng(7)
    alphabet = list('ab ,"\n\r\t\';=-+@\\x\u00e9\u2028')
    for _ in range(2000):
        text = "".join(rng.choice(alphabet, size=rng.integers(0, 9)))
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow([text, "x"])
        assert _csv_field(text) + ",x\n" == buf.getvalue(), repr(text)


# --- reports sized by what a reader needs -------------------------------------------------------

def test_reports_beyond_the_limit_summarise_the_runs(campaigns, monkeypatch):
    import jsonschema
    import pandas as pd

    from captive.analysis import analyse
    from captive.report import campaign_report, schema, sizing
    from captive.report.writers import render

    c = campaigns("H-full")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        analysis = analyse(c)
    listed = campaign_report(analysis)
    assert "runs" in listed.tables and "runs_summary" not in listed.tables
    assert "listed" not in listed.meta["runs"]             # as reports always were
    monkeypatch.setattr(sizing, "LISTED_RUNS", c.n_runs - 1)
    report = campaign_report(analysis)
    assert "runs" not in report.tables and "run_conditions" not in report.tables
    assert report.meta["runs"]["listed"] == "summary"
    jsonschema.validate(json.loads(render(report, "json")), schema())
    # the summary against the runs, grouped here by hand (r' levels are exact in this sample)
    raw = pd.read_csv(SAMPLES / "H-full" / "runs.csv", comment="#")
    summary = report.tables["runs_summary"]
    expected = raw.groupby(["test", "r_prime"]).agg(n=("run", "size"), lo=("beta_deg", "min"),
                                                     hi=("beta_deg", "max")).reset_index()
    assert summary["n"].sum() == len(raw)
    assert list(summary["test"]) == list(expected["test"])
    np.testing.assert_allclose(summary["r_prime"], expected["r_prime"], atol=1e-6)
    np.testing.assert_array_equal(summary["n"], expected["n"])
    np.testing.assert_array_equal(summary["beta_deg_min"], expected["lo"])
    np.testing.assert_array_equal(summary["beta_deg_max"], expected["hi"])
    conditions = report.tables["run_conditions_summary"]
    assert conditions["n"].sum() == len(raw)
    full = campaign_report(analysis, runs="all")
    assert "runs" in full.tables and len(full.tables["runs"]) == c.n_runs
    with pytest.raises(ValueError, match="runs must be one of"):
        campaign_report(analysis, runs="some")


def test_the_residual_table_on_request(campaigns):
    from captive.analysis import analyse
    from captive.report import campaign_report

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        analysis = analyse(campaigns("H-full"))
    assert "residuals" not in campaign_report(analysis).tables
    table = campaign_report(analysis, residuals=True).tables["residuals"]
    expected = analysis.result.residuals
    assert list(table["run"]) == list(expected.index)
    for eq in ("Y", "N"):
        for part in ("resid", "loo", "weight"):
            np.testing.assert_array_equal(table[f"{eq}_{part}"], expected[f"{eq}_{part}"])


def test_refit_report_options_count_in_the_skip_hash(tmp_path):
    import shutil

    from captive.batch import refit

    shutil.copytree(SAMPLES / "H-full", tmp_path / "in" / "H-full")
    out = tmp_path / "out"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        first = refit(tmp_path / "in", out, runs="summary", residuals=True)
        again = refit(tmp_path / "in", out, runs="summary", residuals=True)
        default = refit(tmp_path / "in", out)
    assert first.n_ok == 1 and again.n_skipped == 1 and default.n_ok == 1
    doc = json.loads((out / "campaigns" / "H-full" / "H-full.json").read_text())
    assert "runs" in doc["tables"] and "residuals" not in doc["tables"]
    with pytest.raises(captive.CaptiveError, match="runs must be one of"):
        refit(tmp_path / "in", out, runs="every")


def test_atomic_write_many_renames_only_whole_files(tmp_path):
    from captive.atomic import atomic_write_many

    tmp = tmp_path / "tmp"
    paths = atomic_write_many({tmp_path / "a" / "x.json": b"1", tmp_path / "b.csv": b"2"},
                              tmp_dir=tmp)
    assert [p.read_bytes() for p in paths] == [b"1", b"2"]
    assert list(tmp.iterdir()) == []
    with pytest.raises(TypeError):         # the second cannot be written: nothing is replaced
        atomic_write_many({tmp_path / "b.csv": b"new", tmp_path / "c": "not bytes"},
                          tmp_dir=tmp)
    assert (tmp_path / "b.csv").read_bytes() == b"2"
    assert not (tmp_path / "c").exists() and list(tmp.iterdir()) == []


# --- the effective sample size: bounded in cost, the same statistic ---------------------------

def _ar1(n: int, phi: float, rng) -> np.ndarray:
    """An AR(1) series written out here: x_t = phi x_(t-1) + e_t, started stationary."""
    from scipy.signal import lfilter

    e = rng.standard_normal(n)
    e[0] /= math.sqrt(1 - phi * phi) if phi < 1 else 1.0
    return lfilter([1.0], [1.0, -phi], e)


def test_lag_sums_are_the_autocovariance():
    from captive.io import _stats

    x = np.random.default_rng(3).standard_normal(30_000)
    x -= x.mean()
    direct = np.array([x[: x.size - k] @ x[k:] for k in range(513)])
    # sums of 30,000 products: a few units of 1e-16 of the largest term
    np.testing.assert_allclose(_stats._lag_sums(x, 512), direct, rtol=0, atol=1e-12 * direct[0])


@pytest.mark.parametrize("phi", [0.0, 0.5, 0.9, 0.99, 0.999])
def test_long_series_get_the_whole_series_estimate(phi, monkeypatch):
    """Past WHOLE_SERIES_LIMIT the lag sums come block by block (cost n log L, memory a few
    blocks); the estimate is the one the whole-series FFT gives, to rounding."""
    from captive.io import _stats

    x = _ar1(_stats.WHOLE_SERIES_LIMIT + 5_000, phi, np.random.default_rng(int(phi * 1000)))
    blocks = _stats.effective_sample_size(x)[0]
    monkeypatch.setattr(_stats, "WHOLE_SERIES_LIMIT", 10**12)
    whole = _stats.effective_sample_size(x)[0]
    assert blocks == pytest.approx(whole, rel=1e-10)     # rounding of two FFT routes


@pytest.mark.slow
@pytest.mark.parametrize("n", [4_000, 70_000])
def test_standard_error_coverage(n):
    """mean -+ 1.96 se covers the true mean (0) of AR(1) series about 95 % of the time, below
    the limit (whole-series FFT) and above it (blocks): the statistic did not change."""
    from captive.io._stats import standard_error

    rng = np.random.default_rng(n)
    trials = 400
    for phi in (0.3, 0.8):
        hits = sum(abs(x.mean()) <= 1.96 * standard_error(x)
                   for x in (_ar1(n, phi, rng) for _ in range(trials)))
        # binomial: 0.95 +- 3 sd over 400 trials is 0.917 to 0.983
        assert 0.917 <= hits / trials <= 0.983, (n, phi, hits / trials)


# --- the xlsx writer: openpyxl's workbook, without openpyxl ------------------------------------

def _openpyxl_workbook(report) -> bytes:
    """The xlsx writer as it was: openpyxl's object model, the zip rewritten with fixed dates."""
    import datetime
    import io
    import re
    import zipfile

    from openpyxl import Workbook

    from captive.report.writers import FIXED_DATE, _excel_value, _flatten, _sheet_name

    wb = Workbook()
    sheet = wb.active
    used: set[str] = set()
    sheet.title = _sheet_name("meta", used)
    sheet.append(["key", "value"])
    for key, value in _flatten(report.meta):
        sheet.append([key, _excel_value(value)])
    for note in report.notes:
        sheet.append(["note", _excel_value(note)])
    for name, table in report.tables.items():
        ws = wb.create_sheet(_sheet_name(name, used))
        ws.append([_excel_value(str(c)) for c in table.columns])
        for row in table.itertuples(index=False, name=None):
            ws.append([_excel_value(v) for v in row])
    fixed = datetime.datetime(*FIXED_DATE)
    wb.properties.created = wb.properties.modified = fixed
    wb.properties.creator = "captive"
    raw = io.BytesIO()
    wb.save(raw)
    stamp = fixed.strftime("%Y-%m-%dT%H:%M:%SZ").encode()
    src = zipfile.ZipFile(io.BytesIO(raw.getvalue()))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            content = src.read(info.filename)
            if info.filename == "docProps/core.xml":
                content = re.sub(rb"(<dcterms:(created|modified)[^>]*>)[^<]*(</dcterms:)",
                                 rb"\g<1>" + stamp + rb"\g<3>", content)
            entry = zipfile.ZipInfo(info.filename, date_time=FIXED_DATE)
            entry.compress_type = zipfile.ZIP_DEFLATED
            entry.external_attr = 0o600 << 16
            dst.writestr(entry, content)
    return out.getvalue()


def test_xlsx_is_openpyxls_workbook_part_for_part(campaigns):
    import dataclasses
    import io
    import zipfile

    import pandas as pd
    from openpyxl import load_workbook

    from captive.analysis import analyse
    from captive.report import campaign_report
    from captive.report.writers import render

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        report = campaign_report(analyse(campaigns("H-full")))
    awkward = ["a<b>&c\"d'e", " lead", "trail ", "line\nbreak", "tab\tx", "cr\rx", " ",
               "\u00e9\u2028", "=1+1", "bell\x07", "", "x" * 40000, "caf\udce9"]
    table = pd.DataFrame({"text": awkward, "number": np.arange(len(awkward)) * 0.1 - 0.3,
                          "flag": [True, False] * 6 + [True]})
    table.loc[3, "number"] = np.nan
    report = dataclasses.replace(report, tables={**report.tables, "awkward": table},
                                 notes=report.notes + (" a note, with a comma ",))
    new, old = render(report, "xlsx"), _openpyxl_workbook(report)
    a, b = zipfile.ZipFile(io.BytesIO(new)), zipfile.ZipFile(io.BytesIO(old))
    assert [i.filename for i in a.infolist()] == [i.filename for i in b.infolist()]
    for name in a.namelist():
        if name != "docProps/app.xml":           # the application: captive, not openpyxl
            assert a.read(name) == b.read(name), name
    assert b"<Application>captive" in a.read("docProps/app.xml")
    book = load_workbook(io.BytesIO(new))
    assert book.sheetnames[0] == "meta" and book.sheetnames[-1] == "awkward"
    cells = [row[0] for row in book["awkward"].iter_rows(min_row=2, values_only=True)]
    assert cells[0] == awkward[0] and cells[8] == "'=1+1" and cells[9] == "bell\\x07"
