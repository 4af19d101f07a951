"""Batch refit of an archive: every campaign under a root, a report each, and the batch tables.

- Campaigns are the directories holding a ``campaign.toml`` under the root.
- Each is loaded, fitted and reported in its own task; a bad campaign becomes a row of the
  failures table and never stops the others.
- Tasks run on any :class:`concurrent.futures.Executor` (a process pool by default; a cluster
  engine's executor, e.g. Dask's ``Client.get_executor()``, works the same way).
- Every file is written atomically through a temporary folder inside the output directory, so
  a killed refit leaves the old file or the new one, never a part of one.
- A campaign whose inputs (file contents, model, formats, captive version) hash as at its last
  refit is skipped unless ``force``.

The library never prints: :func:`refit` shows a progress bar (tqdm.auto, ``progress=False``
turns it off) or reports progress to a callback.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import time
import tomllib
import traceback
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import BrokenExecutor, Executor, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from . import __version__
from ._log import get_logger
from ._plain import display_text, to_plain
from ._repr import Brief
from .across import regression_form_columns
from .analysis import analyse
from .atomic import atomic_write_bytes, atomic_write_many
from .campaign import load_campaign
from .errors import BatchError, CaptiveError, OutputLockedError
from .report import batch_report, campaign_report, coefficient_table
from .report.writers import FORMATS, render_files, render_table_csv, write_report

__all__ = ["CampaignOutcome", "RefitSummary", "discover", "discover_all", "input_hash", "refit",
           "TMP_DIR", "STATE_FILE", "LOCK_FILE"]

log = get_logger(__name__)

TMP_DIR = ".captive-tmp"
STATE_FILE = ".refit-state.json"
LOCK_FILE = ".refit.lock"
CAMPAIGNS_DIR = "campaigns"
RUNNING_DIR = "running"            # in TMP_DIR: a marker per campaign task while it runs


@dataclass(frozen=True)
class CampaignJob:
    """One campaign to refit (a plain, picklable description).

    ``options`` holds every fit option (passed to :func:`captive.analysis.analyse`); it is
    hashed whole with the model, the formats and captive's version for the skip decision.
    """

    path: str
    relative: str
    out_dir: str
    model: str
    formats: tuple[str, ...]
    force: bool
    tmp_dir: str
    options: Mapping[str, Any] = field(default_factory=dict)
    index: int = 0
    report: Mapping[str, Any] = field(default_factory=dict)   # campaign_report's runs, residuals


@dataclass(frozen=True, repr=False)
class CampaignOutcome(Brief):
    """What became of one campaign: ``status`` is ``"ok"``, ``"skipped"`` (unchanged since the
    last refit), ``"failed"`` or ``"ignored"`` (not refitted: a folder reached a second time
    through a symlink, or one that cannot be listed; ``error`` says why)."""
    _brief = ("relative", "status", "name", "error", "warnings", "seconds")

    relative: str
    status: str
    name: str = ""
    error: str = ""
    warnings: tuple[str, ...] = ()
    rows: dict[str, list[Any]] = field(default_factory=dict)    # coefficient table, by column
    # coefficient rows of the forms with published regressions, for the across-campaign
    # tables only (captive.across.regression_form_rows), by column
    across_rows: dict[str, list[Any]] = field(default_factory=dict)
    files: tuple[str, ...] = ()
    seconds: float = 0.0


@dataclass(frozen=True, repr=False)
class RefitSummary(Brief):
    """The batch's outcome: per-campaign outcomes and the batch tables written."""
    _brief = ("n_ok", "n_skipped", "n_failed", "n_ignored", "coefficients", "files", "seconds")

    outcomes: tuple[CampaignOutcome, ...]
    coefficients: pd.DataFrame = field(repr=False)
    failures: pd.DataFrame = field(repr=False)
    files: tuple[str, ...] = ()
    seconds: float = 0.0

    @property
    def n_ok(self) -> int:
        return sum(o.status == "ok" for o in self.outcomes)

    @property
    def n_skipped(self) -> int:
        return sum(o.status == "skipped" for o in self.outcomes)

    @property
    def n_failed(self) -> int:
        return sum(o.status == "failed" for o in self.outcomes)

    @property
    def n_ignored(self) -> int:
        return sum(o.status == "ignored" for o in self.outcomes)

    @property
    def exit_code(self) -> int:
        """0 when every campaign succeeded (or was up to date), 1 when some failed."""
        return 1 if self.n_failed else 0


# --- discovery --------------------------------------------------------------------------------

@dataclass(frozen=True, repr=False)
class Discovery(Brief):
    """The campaign folders under a root, and the folders left out with the reason."""

    campaigns: tuple[Path, ...]
    ignored: tuple[tuple[Path, str], ...] = ()


def discover_all(root: str | Path, *, exclude: Iterable[str | Path] = ()) -> Discovery:
    """Every directory under ``root`` (itself included) holding a ``campaign.toml``.

    Symbolic links to folders are followed, each real folder once (so a link loop ends): the
    folders reached without a link first, then those behind links. A campaign reached a second
    time through a link is listed in ``ignored`` with the path it was refitted under, as is a
    folder that cannot be listed. Hidden directories (a name starting with ``.``) and those
    under ``exclude`` (the output directory) are not searched.
    """
    root = Path(root)
    if not root.is_dir():
        raise CaptiveError(f"{display_text(str(root))}: no such directory")
    skip = [os.path.normcase(Path(e).resolve()) for e in exclude]   # (as text: quicker)
    found: list[Path] = []
    ignored: list[tuple[Path, str]] = []
    seen: dict[tuple[int, int], Path] = {}
    behind_links: list[Path] = []

    def visit(here: Path, via_link: bool) -> list[Path]:
        """Record ``here``; its subfolders to visit (links kept aside for later)."""
        try:
            st = os.stat(here)
            real = os.path.normcase(os.path.realpath(here))
            with os.scandir(here) as it:
                entries = sorted(it, key=lambda e: e.name)
        except OSError as exc:
            ignored.append((here, f"cannot be listed: {exc.strerror or exc}"))
            return []
        if any(real == s or real.startswith(s.rstrip(os.sep) + os.sep) for s in skip):
            return []                   # the output folder, or a folder inside it
        key = (st.st_dev, st.st_ino)
        names = {e.name for e in entries}
        if key in seen:
            if via_link and "campaign.toml" in names:
                ignored.append((here, f"the same folder as {display_text(str(seen[key]))} "
                                      "(reached through a symbolic link), refitted once there"))
            return []
        seen[key] = here
        if "campaign.toml" in names:
            found.append(here)
        subfolders = []
        for entry in entries:
            if entry.name.startswith("."):
                continue
            try:
                is_dir = entry.is_dir(follow_symlinks=True)
                is_link = entry.is_symlink()
            except OSError:
                continue
            if is_dir and (is_link and not via_link):
                behind_links.append(here / entry.name)
            elif is_dir:
                subfolders.append(here / entry.name)
        return subfolders

    for start_dirs, via_link in (([root], False), (behind_links, True)):
        stack = list(reversed(start_dirs))
        while stack:
            stack.extend(reversed(visit(stack.pop(), via_link)))
    return Discovery(campaigns=tuple(sorted(found)), ignored=tuple(sorted(ignored)))


def discover(root: str | Path, *, exclude: Iterable[str | Path] = ()) -> list[Path]:
    """Every directory under ``root`` (itself included) holding a ``campaign.toml``, sorted.

    See :func:`discover_all` (which also says what was left out, and why).
    """
    return list(discover_all(root, exclude=exclude).campaigns)


# --- what a campaign reads: the skip decision ----------------------------------------------------

def _canonical(value: Any) -> Any:
    """Options as JSON-able values with a stable order (for hashing)."""
    if isinstance(value, Mapping):
        return {str(k): _canonical(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, list | tuple | set | frozenset):
        items = [_canonical(v) for v in value]
        return sorted(items, key=repr) if isinstance(value, set | frozenset) else items
    if isinstance(value, str | int | bool) or value is None:
        return value
    if isinstance(value, float):
        return repr(value)
    return repr(value)


def _hash_tree(h: Any, path: Path, label: bytes) -> None:
    """Every file under ``path`` (or the file itself): names and contents, in a fixed order."""
    if path.is_file():
        h.update(b"\0file\0" + label + b"\0")
        h.update(path.read_bytes())
        return
    if not path.is_dir():
        h.update(b"\0missing\0" + label + b"\0")
        return
    seen: set[tuple[int, int]] = set()
    for dirpath, dirnames, filenames in os.walk(path, followlinks=True):
        st = os.stat(dirpath)
        if (st.st_dev, st.st_ino) in seen:
            dirnames[:] = []
            continue
        seen.add((st.st_dev, st.st_ino))
        dirnames.sort()
        for name in sorted(filenames):
            file = Path(dirpath) / name
            rel = os.fsencode(file.relative_to(path).as_posix())
            if file.is_file():
                h.update(b"\0file\0" + label + b"/" + rel + b"\0")
                h.update(file.read_bytes())


def _campaign_inputs(campaign_dir: Path) -> list[tuple[str, Path | bytes]]:
    """The files a campaign reads, from its ``campaign.toml``: the toml itself, the runs table,
    the raw records' folder and the facility profile ([records] runs, raw, profile), wherever
    they are (a name starting with a dot, a path outside the campaign folder)."""
    toml = campaign_dir / "campaign.toml"
    inputs: list[tuple[str, Path | bytes]] = [("campaign.toml", toml)]
    try:
        with toml.open("rb") as fh:
            meta = tomllib.load(fh)
        records = meta.get("records", {})
        if not isinstance(records, Mapping):
            records = {}
    except (OSError, ValueError, RecursionError):
        return inputs                                   # it fails to load: nothing else is read
    if "raw" not in records:
        runs = records.get("runs", "runs.csv")
        if isinstance(runs, str):
            inputs.append(("runs", campaign_dir / runs))
    else:
        if isinstance(records["raw"], str):
            inputs.append(("raw", campaign_dir / records["raw"]))
        profile = records.get("profile")
        if isinstance(profile, str):
            local = campaign_dir / profile
            if local.is_file():
                inputs.append(("profile", local))
            else:
                from importlib import resources

                shipped = resources.files("captive") / "profiles" / f"{profile}.toml"
                try:
                    inputs.append(("profile", shipped.read_bytes()))
                except (OSError, ValueError):
                    inputs.append(("profile", local))       # hashed as missing
    for key, value in records.items():                      # any other file a key names
        if key not in ("runs", "raw", "profile") and isinstance(value, str) and value:
            candidate = campaign_dir / value
            if candidate.exists():
                inputs.append((f"records.{key}", candidate))
    return inputs


def input_hash(campaign_dir: str | Path, options: Mapping[str, Any] | str,
               formats: Sequence[str] | None = None) -> str:
    """Content hash of everything a campaign's refit depends on.

    That is: captive's version; the options mapping, whole (model, report formats, fit
    options), with the contents of a model spec file when the model is a path; and the bytes of
    every file the campaign reads (:func:`_campaign_inputs`), with their names. ``options`` may
    also be a model name, with ``formats`` (the older call).
    """
    campaign_dir = Path(campaign_dir)
    if not isinstance(options, Mapping):
        options = {"model": options, "formats": list(formats or ())}
    h = hashlib.sha256(f"captive {__version__}\0".encode())
    h.update(json.dumps(_canonical(options), sort_keys=True).encode())
    model = options.get("model")
    if isinstance(model, str | os.PathLike) and str(model).endswith(".toml"):
        _hash_tree(h, Path(model), b"model-spec")
    for label, source in _campaign_inputs(campaign_dir):
        if isinstance(source, bytes):
            h.update(b"\0bytes\0" + label.encode() + b"\0" + source)
        else:
            _hash_tree(h, source, label.encode())
    return h.hexdigest()


def _one_line(text: str) -> str:
    return display_text(" ".join(str(text).split()))


def _read_state(path: Path) -> dict[str, Any]:
    try:
        state = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return state if isinstance(state, dict) else {}


def _write_state(path: Path, state: Mapping[str, Any], tmp_dir: str) -> None:
    """The campaign's state file: strict JSON, an undefined number as null."""
    atomic_write_bytes(path, _state_bytes(state), fsync=False, tmp_dir=tmp_dir)


def _state_bytes(state: Mapping[str, Any]) -> bytes:
    return json.dumps(to_plain(state), allow_nan=False).encode()


def run_campaign(job: CampaignJob) -> CampaignOutcome:
    """Refit one campaign and write its reports; never raises for a bad campaign.

    A campaign that fails after an earlier refit wrote its reports has them removed: its state
    file is first replaced, in one atomic rename, by one that records the failure and lists the
    old reports as stale; then they are deleted (a refit killed in between leaves them listed
    as stale, and the next refit deletes them).
    """
    start = time.perf_counter()
    src, out = Path(job.path), Path(job.out_dir)
    stem = Path(job.out_dir).name
    state_path = out / STATE_FILE
    options = {"model": job.model, "formats": list(job.formats), "fit": dict(job.options)}
    if job.report:                            # (not the default: hashed only when given)
        options["report"] = dict(job.report)
    try:
        digest = input_hash(src, options)
    except OSError as exc:
        return _failed(job, out, f"{src}: {exc}", (), start)
    expected = [out / f"{stem}{FORMATS[f][0]}" for f in job.formats]
    previous = _read_state(state_path) if state_path.is_file() else {}
    if (not job.force and previous.get("status", "ok") == "ok"
            and previous.get("hash") == digest and all(p.is_file() for p in expected)):
        return CampaignOutcome(job.relative, "skipped", name=str(previous.get("name", "")),
                               warnings=tuple(previous.get("warnings", ())),
                               rows=dict(previous.get("rows", {})),
                               across_rows=dict(previous.get("across_rows", {})),
                               files=tuple(str(p) for p in expected),
                               seconds=time.perf_counter() - start)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            campaign = load_campaign(src)
            analysis = analyse(campaign, model=job.model, **job.options)
            figures = {}
            if "html" in job.formats:
                figures = _figures(analysis)
            rows = coefficient_table(analysis)
            report = campaign_report(analysis, figures=figures, coefficients=rows,
                                     **job.report)
            rendered = render_files(report, out, stem, job.formats)
            # the forms with published regressions, for the batch's across-campaign tables,
            # fitted to the readings the coefficients are of, once the analysis and its
            # report are let go (a huge campaign holds one analysis at a time)
            hull = analysis.fitted or campaign
            model, alpha = analysis.result.model, analysis.result.alpha
            records = {"path": [job.relative] * len(rows), **rows.lists()}
            del analysis, report, figures, rows
            across = regression_form_columns(hull, model, alpha, job.options)
            notes = tuple(_one_line(str(w.message)) for w in caught)
            written = [str(p) for p in rendered]
            state = {"status": "ok", "hash": digest, "name": campaign.name,
                     "warnings": list(notes), "rows": records,
                     "files": [Path(f).name for f in written], "across_rows": across}
            # the reports, then the state that says they are whole: each file renamed into
            # place complete (a killed refit leaves old or new files, never parts), the
            # folders made once a campaign
            atomic_write_many({**rendered, state_path: _state_bytes(state)},
                              tmp_dir=job.tmp_dir)
        except CaptiveError as exc:
            return _failed(job, out, str(exc), caught, start)
        except Exception as exc:  # noqa: BLE001 - one campaign's bug must not stop the batch
            where = traceback.extract_tb(exc.__traceback__)[-1]
            return _failed(job, out, f"{src}: internal error {type(exc).__name__}: {exc} "
                           f"(at {Path(where.filename).name}:{where.lineno})", (), start)
    for name in previous.get("files", []) + previous.get("stale", []):
        old = out / str(name)
        if str(old) not in written and Path(name).name == name:
            old.unlink(missing_ok=True)         # a format no longer asked for: stale
    return CampaignOutcome(job.relative, "ok", name=campaign.name, warnings=notes, rows=records,
                           across_rows=across,
                           files=tuple(written), seconds=time.perf_counter() - start)


def _largest_first(jobs: Sequence[CampaignJob]) -> list[CampaignJob]:
    """The jobs by the bytes in each campaign's folder (its files and subfolders), largest
    first: a cheap estimate of their cost, for the order a pool takes them in.

    A stat a file, no ``campaign.toml`` parsed (this runs before the pool starts): records
    kept outside the campaign's folder are not counted, which only changes the order.
    """
    def size(job: CampaignJob) -> int:
        total = 0
        for dirpath, subfolders, names in os.walk(job.path):
            subfolders[:] = [d for d in subfolders if not d.startswith(".") and not
                             os.path.exists(os.path.join(dirpath, d, "campaign.toml"))]
            for name in names:
                try:
                    total += os.stat(os.path.join(dirpath, name)).st_size
                except OSError:
                    pass                # unreadable: the refit reports it
        return total

    return sorted(jobs, key=size, reverse=True)


def _failed(job: CampaignJob, out: Path, error: str, caught: Iterable[Any],
            start: float) -> CampaignOutcome:
    """The failure's outcome; old reports of the campaign recorded as stale, then removed."""
    message = _one_line(error)
    notes = tuple(_one_line(str(w.message)) for w in caught)
    if out.is_dir():
        state_path = out / STATE_FILE
        previous = _read_state(state_path) if state_path.is_file() else {}
        stale = sorted({str(n) for n in previous.get("files", []) + previous.get("stale", [])}
                       | {p.name for p in out.iterdir() if p.is_file()
                          and not p.name.startswith(".")})
        stale = [n for n in stale if Path(n).name == n]
        try:
            _write_state(state_path, {"status": "failed", "error": message, "stale": stale},
                         job.tmp_dir)
            for name in stale:
                (out / name).unlink(missing_ok=True)
        except OSError as exc:
            message += _one_line(f" (and its old reports could not be removed: {exc})")
    return CampaignOutcome(job.relative, "failed", error=message, warnings=notes,
                           seconds=time.perf_counter() - start)


def _run_job(job: CampaignJob) -> CampaignOutcome:
    """:func:`run_campaign` with a marker file while it runs, so that a worker that dies can be
    told from the workers stopped with it (the marker of a task that did not end remains)."""
    marker = Path(job.tmp_dir) / RUNNING_DIR / str(job.index)
    try:
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.touch()
    except OSError:
        marker = None  # type: ignore[assignment]
    try:
        return run_campaign(job)
    finally:
        if marker is not None:
            marker.unlink(missing_ok=True)


def _figures(analysis: Any) -> dict[str, bytes]:
    """The campaign report's figures (:func:`captive.plot.report.campaign_figures`)."""
    from .plot.report import campaign_figures

    return campaign_figures(analysis)


def _batch_figures(analyses: dict[str, pd.DataFrame]) -> dict[str, bytes]:
    """The batch report's figures (:func:`captive.plot.report.batch_figures`)."""
    from .plot.report import batch_figures

    return batch_figures(analyses)


def refit(root: str | Path, out: str | Path, *, model: str = "inoue1981",
          formats: Sequence[str] = ("json", "csv"), force: bool = False, jobs: int = 1,
          executor: Executor | None = None,
          progress: bool | Callable[[CampaignOutcome, int, int], None] | None = True,
          fit_options: Mapping[str, Any] | None = None, runs: str = "auto",
          residuals: bool = False) -> RefitSummary:
    """Refit every campaign under ``root``, writing reports and batch tables under ``out``.

    Parameters
    ----------
    root : path
        Folder searched for campaigns (directories holding ``campaign.toml``; symbolic links
        followed, each folder once).
    out : path
        Output folder: ``campaigns/<relative path>/<name>.<ext>`` per campaign, and the batch
        tables ``coefficients.csv``, ``failures.csv`` and ``batch.<ext>``. It may lie inside
        ``root`` (it is not searched) but not be ``root`` itself. A lock on it
        (``out/.refit.lock``) keeps a second refit out while this one runs.
    model : str
        Model form fitted to every campaign: a name, or the path of a ``.toml`` spec (whose
        contents count in the skip hash).
    formats : sequence of str
        Report formats (``csv, json, md, html, tex, xlsx``).
    force : bool
        Refit campaigns whose inputs did not change since the last refit.
    jobs : int
        Worker processes when no ``executor`` is given (1: run in this process).
    executor : concurrent.futures.Executor, optional
        Runs the campaign tasks (any Executor: a process pool, Dask's
        ``Client.get_executor()``, ...). It is not shut down here.
    progress : bool or callable
        True (default): a progress bar over the campaigns (tqdm.auto: in a notebook, or a
        terminal; silent in pipes and logs); False or None: none; a callable is called as
        ``progress(outcome, done, total)`` after each campaign.
    fit_options : mapping, optional
        Further options of :func:`captive.fit` (``method``, ``fixed``, ...), the same for every
        campaign; hashed whole with the model for the skip decision.
    runs : {"auto", "all", "summary"}
        Whether the campaign reports list each run, summarise the runs, or list them up to
        :data:`captive.report.sizing.LISTED_RUNS` runs (``"auto"``).
    residuals : bool
        Add every run's residuals to the campaign reports.

    Raises
    ------
    BatchError
        When ``out`` is ``root``.
    OutputLockedError
        When another refit is writing into ``out``.

    Notes
    -----
    A worker process that dies (a crash in native code, the out-of-memory killer) breaks a
    process pool: the pool is rebuilt, the campaigns that were running when it broke are run
    again one at a time in a process of their own, and the one that kills its process again is
    recorded as failed with the signal; the others are refitted as usual.
    """
    start = time.perf_counter()
    formats = tuple(dict.fromkeys(formats))
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        raise CaptiveError(f"unknown report format {', '.join(unknown) or '(none)'}; use "
                           f"{', '.join(FORMATS)}")
    from .models import get_model

    form = get_model(model)                                 # unknown model: usage error
    from .report.sizing import RUNS_CHOICES

    if runs not in RUNS_CHOICES:
        raise CaptiveError(f"runs must be one of {', '.join(RUNS_CHOICES)}, not {runs!r}")
    report_options = {k: v for k, v in (("runs", runs), ("residuals", bool(residuals)))
                      if v != {"runs": "auto", "residuals": False}[k]}
    options = dict(fit_options or {})
    for name in dict(options.get("fixed") or {}):
        form.term(name)                                     # unknown term: usage error
    if model.endswith(".toml"):
        model = str(Path(model).resolve())                  # workers may run elsewhere
    root, out = Path(root), Path(out)
    if root.is_dir() and out.resolve() == root.resolve():
        raise BatchError(f"{display_text(str(out))}: the output folder is the root searched for "
                         "campaigns: give --out a folder of its own (inside the root is fine)")
    found = discover_all(root, exclude=[out])
    out.mkdir(parents=True, exist_ok=True)
    with _locked(out):
        tmp = out / TMP_DIR
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)          # leftovers of a killed refit
        tmp.mkdir(parents=True, exist_ok=True)
        jobs_list = []
        for i, p in enumerate(found.campaigns):
            relative = display_text(p.relative_to(root).as_posix()) if p != root else "."
            target = relative if p != root else display_text(root.resolve().name)
            jobs_list.append(CampaignJob(path=str(p), relative=relative,
                                         out_dir=str(out / CAMPAIGNS_DIR / target), model=model,
                                         formats=formats, force=force, tmp_dir=str(tmp),
                                         options=options, index=i, report=report_options))
        outcomes = [CampaignOutcome(_relative(p, root), "ignored", error=_one_line(why))
                    for p, why in found.ignored]
        done: list[CampaignOutcome] = []
        total = len(jobs_list)
        from ._progress import progress_bar

        bar = progress_bar(total, desc="refit", unit="campaign", enabled=progress is True)

        log.info("refit %d campaigns under %s into %s", total, display_text(str(root)),
                 display_text(str(out)))

        def record(outcome: CampaignOutcome) -> None:
            done.append(outcome)
            bar.update(1)
            log.info("%s: %s%s (%.2f s)", outcome.relative, outcome.status,
                     f": {outcome.error}" if outcome.error else "", outcome.seconds)
            if callable(progress):
                progress(outcome, len(done), total)

        pool = None               # this refit's own pool, kept for the batch reports
        if executor is None and (jobs <= 1 or total <= 1):
            for job in jobs_list:
                record(run_campaign(job))
        else:
            # the largest campaigns first (PMM and raw records take the longest), so that no
            # worker is left with a long one at the end; the outcomes are sorted after
            jobs_list = _largest_first(jobs_list)
            broken = _run_on(executor, jobs_list, record) if executor is not None \
                else list(jobs_list)
            if broken:
                pool = _run_own_pool(broken, max(jobs, 1) if executor is None
                                     else max(jobs, 2), Path(tmp), record,
                                     keep=executor is None)
        bar.close()
        outcomes = sorted(outcomes + done, key=lambda o: o.relative)
        coefficients, failures = _batch_tables(outcomes)
        extra = _across_rows([o.across_rows for o in outcomes
                              if o.status != "failed" and o.across_rows])
        analyses = _across_campaigns(coefficients, {form.name: form}, extra)
        ignored = [{"path": o.relative, "reason": o.error} for o in outcomes
                   if o.status == "ignored"]
        links = {j.relative: f"{Path(j.out_dir).relative_to(out).as_posix()}/"
                             f"{Path(j.out_dir).name}.html" for j in jobs_list}
        reported = {o.relative for o in outcomes if o.status in ("ok", "skipped")}
        links = {k: v for k, v in links.items() if k in reported} if "html" in formats else {}
        try:
            files = _write_batch(out, coefficients, failures, analyses, formats, str(tmp),
                                 ignored, links, pool)
        finally:
            if pool is not None:
                pool.shutdown(wait=True, cancel_futures=True)
        shutil.rmtree(tmp, ignore_errors=True)
    return RefitSummary(outcomes=tuple(outcomes), coefficients=coefficients, failures=failures,
                        files=tuple(files), seconds=time.perf_counter() - start)


def _relative(path: Path, root: Path) -> str:
    try:
        return display_text(path.relative_to(root).as_posix()) or "."
    except ValueError:
        return display_text(str(path))


@contextmanager
def _locked(out: Path) -> Iterator[None]:
    """Hold the output folder's lock (``out/.refit.lock``) for the block.

    Raises
    ------
    OutputLockedError
        When another process holds it.
    """
    path = out / LOCK_FILE
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            _lock_fd(fd)
        except OSError:
            try:
                os.lseek(fd, 0, os.SEEK_SET)
                holder = os.read(fd, 64).decode("ascii", "replace").strip()
            except OSError:
                holder = ""
            raise OutputLockedError(
                f"{display_text(str(out))}: another refit is writing into this folder"
                f"{f' (process {holder})' if holder.isdigit() else ''}; wait for it to end, or "
                "give another --out") from None
        os.ftruncate(fd, 0)
        os.lseek(fd, 0, os.SEEK_SET)
        os.write(fd, str(os.getpid()).encode())         # for the message of a second refit
        yield
    finally:
        os.close(fd)                                     # closing releases the lock


def _lock_fd(fd: int) -> None:
    try:
        import fcntl
    except ImportError:                                  # pragma: no cover - Windows
        import msvcrt

        msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)  # type: ignore[attr-defined]
        return
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)


def _run_on(executor: Executor, jobs_list: Sequence[CampaignJob],
            record: Callable[[CampaignOutcome], None]) -> list[CampaignJob]:
    """Run the jobs on an executor; the jobs it could not run because it broke (returned)."""
    futures = {executor.submit(_run_job, job): job for job in jobs_list}
    broken: list[CampaignJob] = []
    try:
        for fut in as_completed(futures):
            job = futures[fut]
            try:
                outcome = fut.result()
            except BrokenExecutor:
                broken.append(job)
                continue
            except Exception as exc:  # noqa: BLE001 - a task failed: record, go on
                outcome = CampaignOutcome(job.relative, "failed",
                                          error=_one_line(f"worker failed: {exc!r}"))
            record(outcome)
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    return sorted(broken, key=lambda j: j.index)


def _run_own_pool(jobs_list: Sequence[CampaignJob], jobs: int, tmp: Path,
                  record: Callable[[CampaignOutcome], None],
                  keep: bool = False) -> ProcessPoolExecutor | None:
    """Run the jobs on a process pool of this refit's own, rebuilt whenever a worker dies.

    ``keep``: return the pool, whole, when the last jobs ran on it without a worker dying (the
    caller shuts it down); else None.
    """
    pending = list(jobs_list)
    while pending:
        pool = ProcessPoolExecutor(max_workers=min(jobs, len(pending)),
                                   initializer=_worker_init)
        try:
            broken = _run_on(pool, pending, record)
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        if not broken:
            if keep:
                return pool
            pool.shutdown(wait=True, cancel_futures=True)
            return None
        pool.shutdown(wait=True, cancel_futures=True)
        # the tasks that were running when the pool broke left their markers behind: one of
        # them killed its worker, the others were stopped with it
        running = [j for j in broken if (tmp / RUNNING_DIR / str(j.index)).exists()]
        suspects = running or broken
        for job in suspects:
            (tmp / RUNNING_DIR / str(job.index)).unlink(missing_ok=True)
            record(_run_alone(job))
        pending = [j for j in broken if j not in suspects]
    return None


def _alone(job: CampaignJob, conn: Any) -> None:
    _worker_init()
    conn.send(run_campaign(job))
    conn.close()


def _run_alone(job: CampaignJob) -> CampaignOutcome:
    """Run one job in a process of its own; a process that dies makes the job's failure."""
    import multiprocessing

    ctx = multiprocessing.get_context()
    receive, send = ctx.Pipe(duplex=False)
    process = ctx.Process(target=_alone, args=(job, send), daemon=True)
    process.start()
    send.close()
    try:
        outcome = receive.recv()
    except EOFError:
        outcome = None
    finally:
        receive.close()
        process.join()
    if isinstance(outcome, CampaignOutcome):
        return outcome
    code = process.exitcode
    how = (f"signal {signal.Signals(-code).name}" if code is not None and code < 0
           and -code in signal.valid_signals() else f"exit status {code}")
    error = (f"{display_text(job.path)}: the worker process died refitting this campaign "
             f"({how}): a crash in native code or the machine's memory exhausted; the other "
             "campaigns were refitted")
    return _failed(job, Path(job.out_dir), error, (), time.perf_counter())


def _worker_init() -> None:
    """Let a pool worker die with the refit that started it (Linux), not run on as an orphan."""
    import signal
    import sys

    signal.signal(signal.SIGTERM, signal.SIG_DFL)    # not the parent's handler, if it has one
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            libc = ctypes.CDLL("libc.so.6", use_errno=True)
            libc.prctl(1, signal.SIGTERM)            # PR_SET_PDEATHSIG
        except OSError:
            pass
    signal.signal(signal.SIGINT, signal.SIG_IGN)     # Ctrl-C: the parent stops the pool


def _batch_tables(outcomes: Sequence[CampaignOutcome]) -> tuple[pd.DataFrame, pd.DataFrame]:
    columns: dict[str, list[Any]] = {}
    n = 0
    for o in outcomes:
        if o.status == "failed" or not o.rows:
            continue
        size = len(next(iter(o.rows.values())))
        for name in o.rows:
            if name not in columns:                   # a column new in this campaign
                columns[name] = [None] * n
        for name, values in columns.items():
            values.extend(o.rows.get(name, [None] * size))
        n += size
    coefficients = pd.DataFrame(columns)
    failures = pd.DataFrame([{"path": o.relative, "error": o.error} for o in outcomes
                             if o.status == "failed"], columns=["path", "error"])
    return coefficients, failures


def _across_rows(parts: Sequence[Mapping[str, list[Any]]]) -> list[pd.DataFrame]:
    """The campaigns' rows of the regression forms as DataFrames: one made from the joined
    columns where every campaign has the same columns (a DataFrame a campaign otherwise)."""
    if not parts:
        return []
    names = list(parts[0])
    if any(list(p) != names for p in parts):
        return [pd.DataFrame(p) for p in parts]
    return [pd.DataFrame({n: [v for p in parts for v in p[n]] for n in names})]


def _across_campaigns(coefficients: pd.DataFrame,
                      forms: Mapping[str, Any] | None = None,
                      extra: Sequence[pd.DataFrame] = ()) -> dict[str, pd.DataFrame]:
    """Across-campaign tables made from the batch's coefficient rows (no refitting):
    :func:`captive.across.tables`, the implementation :mod:`captive.compare` uses too.
    ``extra``: each campaign's rows of the forms with published regressions (for the
    non-linear derivatives against hull form with Kijima's regressions)."""
    from .across import tables

    rows = pd.concat([coefficients, *extra], ignore_index=True) if len(extra) else coefficients
    return tables(rows, forms)


def _write_batch(out: Path, coefficients: pd.DataFrame, failures: pd.DataFrame,
                 analyses: dict[str, pd.DataFrame], formats: Sequence[str],
                 tmp: str, ignored: Sequence[Mapping[str, str]] = (),
                 links: Mapping[str, str] | None = None,
                 pool: ProcessPoolExecutor | None = None) -> list[str]:
    """The batch tables (CSV) and the batch report in ``formats``.

    With the refit's own ``pool`` (``--jobs`` above 1) each format of the report is written by
    a worker while this process writes the tables: the batch's last step takes its share of
    the cores too. A worker that dies leaves its format to this process.
    """
    tables = {"coefficients": coefficients, "failures": failures, **analyses}
    names = {name: f"{name}.csv" for name in tables}
    args = (out, coefficients, failures, analyses, tmp, ignored, links, names)
    drawn = "html" in formats                   # the figures, and their captions elsewhere
    # a task for JSON, one for CSV (they list no figures) and one for the other formats,
    # which draws the figures once for all of them
    rest = tuple(f for f in formats if f not in ("json", "csv"))
    groups = ([rest] if rest else []) + [(f,) for f in formats if f in ("json", "csv")]
    futures = [pool.submit(_batch_report_files, *args, group, drawn and group == rest)
               for group in groups] if pool is not None else []
    files = [atomic_write_bytes(out / f"{name}.csv", render_table_csv(table), fsync=False,
                                tmp_dir=tmp) for name, table in tables.items()]
    if pool is None:
        return [str(f) for f in files + _batch_report_files(*args, formats, drawn)]
    written: dict[str, Path] = {}
    for group, future in zip(groups, futures, strict=True):
        try:
            paths = future.result()
        except BrokenExecutor:                  # the worker died: this process writes it
            paths = _batch_report_files(*args, group, drawn and group == rest)
        written.update({p.suffix: p for p in paths})
    return [str(f) for f in files] + [str(written[FORMATS[f][0]]) for f in formats]


def _batch_report_files(out: Path, coefficients: pd.DataFrame, failures: pd.DataFrame,
                        analyses: dict[str, pd.DataFrame], tmp: str,
                        ignored: Sequence[Mapping[str, str]], links: Mapping[str, str] | None,
                        files: Mapping[str, str], formats: Sequence[str],
                        drawn: bool) -> list[Path]:
    """Write the batch report (``out/batch.<ext>``) in ``formats``; ``drawn``: with its
    figures (drawn here)."""
    figures = _batch_figures(analyses) if drawn else {}
    report = batch_report(coefficients, failures, analyses, figures=figures, links=links,
                          files=files, ignored=ignored)
    return write_report(report, out, "batch", formats, tmp_dir=tmp)
