"""The ``captive`` command line.

Every error becomes one line on stderr and exit code 2, never a traceback (set CAPTIVE_DEBUG=1 to
see one). Warnings from loading go to stderr as ``warning: ...`` lines.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import warnings
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING, Any, NoReturn, TextIO

from . import __version__
from ._plain import display_text, dumps
from .atomic import atomic_write_text
from .errors import CaptiveError
from .models import MODELS

if TYPE_CHECKING:
    from .campaign import Campaign
    from .fit import FitResult

__all__ = ["main"]

EXIT_OK, EXIT_USAGE = 0, 2


# The modules that import pandas, scipy and statsmodels load when a command first needs them,
# so that `captive --help`, `--version` and a usage error answer at once.
def load_campaign(path: Any) -> Campaign:
    from .campaign import load_campaign as load

    return load(path)


def fit(campaign: Campaign, **options: Any) -> FitResult:
    from .fit import fit as fit_campaign

    return fit_campaign(campaign, **options)


def check_fit(result: Any) -> Any:
    from .finite import check_fit as check

    return check(result)


def estimate_all(campaign: Any) -> dict[str, Any]:
    from .formulas import estimate_all as estimate

    return estimate(campaign)


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:           # one line, not usage + error
        raise _UsageError(f"{self.prog}: {message} (see {self.prog} --help)")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="captive", description="Captive model tests to hydrodynamic derivatives.")
    p.add_argument("--version", action="version", version=f"captive {__version__}")
    p.add_argument("-v", "--verbose", action="count", default=0,
                   help="say what is done (-v: each campaign, each folder of records; -vv: "
                        "each load and fit); anywhere on the line")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    f = sub.add_parser("fit", help="fit a model form to a campaign and print the coefficients")
    f.add_argument("path", help="campaign directory (campaign.toml + runs.csv)")
    f.add_argument("--model", default="inoue1981", metavar="NAME|SPEC.toml", type=_model_arg,
                   help=f"model form: one of {', '.join(sorted(MODELS))}, or a .toml term-list "
                        "spec (default: inoue1981)")
    f.add_argument("--method", default="ols", choices=("ols", "wls", "rlm"),
                   help="ordinary, weighted (by the runs' X_se/Y_se/N_se) or robust least "
                        "squares (default: ols)")
    f.add_argument("--staged", action="store_true",
                   help="pure-drift terms from the OTT runs, frozen, then r' terms from RAT")
    f.add_argument("--robust-norm", default="huber",
                   choices=("huber", "tukey", "hampel", "andrews"),
                   help="M-estimator norm for --method rlm (default: huber)")
    f.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                   help="hold a coefficient at a value (repeatable)")
    f.add_argument("--strict", action="store_true",
                   help="fail (IdentifiabilityError) on a term the runs cannot determine, "
                        "instead of leaving it out with its reason")
    f.add_argument("--json", metavar="FILE|-", help="write the result as JSON to FILE, or to "
                   "stdout with '-' (then no table is printed)")

    cm = sub.add_parser("compare-models",
                        help="compare model forms and power ladders by AIC, BIC and "
                             "leave-one-out CV")
    cm.add_argument("path", help="campaign directory (campaign.toml + runs.csv)")
    cm.add_argument("--model", action="append", default=[], metavar="NAME|SPEC.toml",
                    type=_model_arg,
                    help="candidate (repeatable; default: every named form and the ladder "
                         "order1, order2, order3, order2+3, order5)")
    cm.add_argument("--method", default="ols", choices=("ols", "wls"),
                    help="fitting method (default: ols)")
    cm.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                    help="hold a coefficient at a value in every candidate that has it "
                         "(repeatable)")
    cm.add_argument("--json", metavar="FILE|-", help="write JSON to FILE, or to stdout with '-'")

    b = sub.add_parser("refit", help="refit every campaign under ROOT and write reports")
    b.add_argument("root", help="folder searched for campaigns (directories with campaign.toml)")
    b.add_argument("--out", required=True, help="output folder for the reports")
    b.add_argument("--model", default="inoue1981", metavar="NAME|SPEC.toml", type=_model_arg,
                   help=f"model form: one of {', '.join(sorted(MODELS))}, or a .toml "
                        "term-list spec (its contents count in the skip hash; default: "
                        "inoue1981)")
    b.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                   help="hold a coefficient at a value in every campaign (repeatable)")
    b.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                   help="worker processes (default: one per core)")
    b.add_argument("--format", default="csv,json,md,html",
                   help="comma-separated report formats from csv,json,md,html,tex,xlsx "
                        "(default csv,json,md,html)")
    b.add_argument("--force", action="store_true",
                   help="refit campaigns whose inputs did not change")
    b.add_argument("--runs-table", default="auto", choices=("auto", "all", "summary"),
                   help="list each run in the campaign reports (all), summarise the runs "
                        "(summary), or list them up to 1,000 runs and summarise beyond (auto, "
                        "the default)")
    b.add_argument("--residuals", action="store_true",
                   help="add every run's residuals to the campaign reports")

    m = sub.add_parser("formulas", help="evaluate the approximate formulae for a campaign")
    m.add_argument("path", help="campaign directory, or a campaign.toml (or a directory "
                   "holding one without runs.csv) of a ship in one condition")
    m.add_argument("--json", metavar="FILE|-", help="write JSON to FILE, or to stdout with '-'")

    c = sub.add_parser("compare", help="compare fitted derivatives and force curves with the "
                       "approximate formulae; across campaigns, against k, hull form and trim")
    c.add_argument("paths", nargs="+", metavar="PATH",
                   help="campaign directories, or folders holding campaign directories")
    c.add_argument("--reference", default="inoue1981", metavar="NAME|SPEC.toml",
                   type=_model_arg,
                   help="model form whose fit stands for the measured curves, or a .toml "
                        "spec (default: inoue1981)")
    c.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                   help="hold a coefficient at a value in every form that has it "
                        "(repeatable)")
    c.add_argument("--json", metavar="FILE|-", help="write JSON to FILE, or to stdout with '-'")
    rd = sub.add_parser("reduce", help="reduce a folder of raw time-series records to steady "
                        "runs (runs.csv layout, with standard errors and quality flags)")
    rd.add_argument("raw_dir", metavar="RAW_DIR", help="folder of raw records")
    rd.add_argument("--profile", help="facility profile: a TOML file or the name of a "
                    "shipped profile (captive, example_kgf_csv, ...); not needed for a campaign "
                    "directory (it names its own)")
    rd.add_argument("--out", metavar="FILE", help="write the runs table to FILE (CSV) and every "
                    "step taken to FILE with .steps.json; default: the table to stdout")
    rd.add_argument("--length", type=float, metavar="L", help="model length L [m], for "
                    "r' = r L / U of rotating-arm runs")
    rd.add_argument("--skip-bad", action="store_true", help="leave out records that cannot "
                    "be read or reduced (each is listed as a warning) instead of stopping")
    ru = sub.add_parser("rudder", help="MMG rudder and propeller parameters and the hull fit of "
                        "a self-propelled campaign with rudder runs")
    ru.add_argument("path", help="campaign directory (campaign.toml + runs.csv with delta, n, "
                    "F_N or X_R/Y_R, T)")
    ru.add_argument("--model", default="mmg_cubic", metavar="NAME|SPEC.toml", type=_model_arg,
                    help="hull model form (default mmg_cubic)")
    ru.add_argument("--f-alpha", type=float, metavar="VALUE", help="rudder normal-force "
                    "coefficient to use (default [rudder] f_alpha, else Fujii's formula)")
    ru.add_argument("--json", metavar="FILE|-", help="write JSON to FILE, or to stdout with '-'")
    _manoeuvre_parsers(sub)
    _add_ittc_commands(sub)
    pm = sub.add_parser("pmm", help="PMM runs of a campaign: per-run table (test, U, omega', "
                        "amplitudes, harmonics, flags) and the derivatives")
    pm.add_argument("path", help="campaign directory with PMM records or a PMM harmonics table")
    pm.add_argument("--model", default="inoue1981", metavar="NAME|SPEC.toml", type=_model_arg,
                    help="model form of the velocity terms (default: inoue1981)")
    pm.add_argument("--harmonics", type=int, default=3, metavar="K",
                    help="harmonics reported per force (default: 3)")
    pm.add_argument("--json", metavar="FILE|-", help="write JSON to FILE, or to stdout with '-'")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code.

    A closed standard output (``captive fit ... | head``) ends the command quietly with exit
    code 0, as Unix tools do.
    """
    try:
        argv, verbosity = _verbosity(sys.argv[1:] if argv is None else list(argv))
        args = _parser().parse_args(argv)
        with warnings.catch_warnings(record=True) as caught, _logging(verbosity):
            warnings.simplefilter("always")
            try:
                code = _COMMANDS[args.command](args)
                sys.stdout.flush()               # a closed pipe shows here, not at exit
            finally:
                for w in caught:
                    _say(f"warning: {w.message}", sys.stderr)
        return code
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_OK
    except _UsageError as exc:
        _say(str(exc), sys.stderr)
        return EXIT_USAGE
    except CaptiveError as exc:
        _say(f"captive: error: {exc}", sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        _say(f"captive: error: {exc}", sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        _say("captive: interrupted", sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the promise is: no traceback, exit 2
        if os.environ.get("CAPTIVE_DEBUG"):
            raise
        _say(f"captive: internal error: {type(exc).__name__}: {exc} "
             "(set CAPTIVE_DEBUG=1 for a traceback)", sys.stderr)
        return EXIT_USAGE


def _verbosity(argv: list[str]) -> tuple[list[str], int]:
    """``-v``, ``-vv``, ``--verbose`` taken out of the command line wherever they stand."""
    rest, level = [], 0
    for token in argv:
        if token == "--verbose":
            level += 1
        elif len(token) > 1 and token.startswith("-") and set(token[1:]) == {"v"}:
            level += len(token) - 1
        else:
            rest.append(token)
    return rest, level


@contextlib.contextmanager
def _logging(verbosity: int) -> Iterator[None]:
    """Show captive's log on stderr for the command: INFO with ``-v``, DEBUG with ``-vv``."""
    if not verbosity:
        yield
        return
    import logging

    logger = logging.getLogger("captive")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("captive: %(message)s"))
    level = logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.DEBUG if verbosity > 1 else logging.INFO)
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)


def _quiet_stdout() -> None:
    """Point stdout at the null device, so that the interpreter's last flush cannot fail."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):     # not a real file (tests): nothing to do
        pass


def _say(text: str, stream: TextIO) -> None:
    try:
        print(display_text(" ".join(str(text).split("\n"))), file=stream)
    except BrokenPipeError:                 # stderr closed too: nothing left to tell
        pass


def _print(text: str) -> None:
    """A line on stdout (undecodable bytes of file names escaped)."""
    print(display_text(text))


def _write_json(target: str, payload: dict[str, Any]) -> None:
    """Strict JSON (RFC 8259): a non-finite number is null, listed under "undefined"."""
    text = dumps(payload, indent=2) + "\n"
    if target == "-":
        sys.stdout.write(text)
    else:
        atomic_write_text(target, text)


def _formula_values(campaign: Campaign) -> dict[str, dict[str, float]]:
    return {name: est.values for name, est in estimate_all(campaign).items()}


def _cmd_fit(args: argparse.Namespace) -> int:
    campaign = load_campaign(args.path)
    result: FitResult
    if campaign.pmm is not None:                  # oscillatory runs: the time-domain route
        from .pmm import fit_pmm

        if args.method != "ols":
            raise _UsageError(f"captive fit: {args.path} has PMM runs, which are fitted by "
                              f"the time-domain regression (ols), not --method {args.method}")
        result = fit_pmm(campaign, model=args.model, staged=args.staged,
                         fixed=_fixed_values(args.fix, "fit"))
    else:
        result = fit(campaign, model=args.model, method=args.method, staged=args.staged,
                     fixed=_fixed_values(args.fix, "fit"), robust_norm=args.robust_norm,
                     undetermined="raise" if args.strict else None)
    result = check_fit(result)
    if args.json:
        _write_json(args.json, result.to_dict())
    if args.json != "-":
        _print(_fit_table(campaign, result))
        if campaign.pmm is not None:
            _print(_added_mass_lines(result))
    return EXIT_OK


def _added_mass_lines(result: Any) -> str:
    lines = ["", "added masses (MMG convention, L*d: m'x, m'y over 0.5 rho L^2 d, J'z over "
             "0.5 rho L^4 d):"]
    for key, row in result.added_mass.items():
        lines.append(f"  {key:<3}{row['value']:>11.5f}{row['stderr']:>10.5f}  "
                     f"[{row['ci_low']:>9.5f}, {row['ci_high']:>9.5f}]  ({row['from']})")
    return "\n".join(lines)


def _fit_table(campaign: Campaign, result: FitResult) -> str:
    from .formulas import REGISTRY

    same_form = {n: fs for n, fs in REGISTRY.items() if fs.model == result.model}
    estimates = {n: e for n, e in estimate_all(campaign).items() if n in same_form}
    c = campaign.condition
    level = f"{100 * (1 - result.alpha):g} % CI"
    head = [f"campaign {campaign.name}: ship {campaign.ship.name}, {c.label or 'condition'} "
            f"(d_m = {c.d_m:g} m, trim = {c.trim:g} m, C_B = {c.C_B:g}, k = {campaign.k:.4f})",
            f"model {result.model}: {result.n_runs} runs, "
            f"{result.method.upper()}{' staged' if result.staged else ''}; "
            f"{result.conventions.system} system,"
            f" derivatives in {result.conventions.basis}, {result.conventions.added_mass} "
            "(fluid-force) derivatives",
            f"inertia removed: {result.conventions.inertia_removed}", ""]
    cols = f"{'term':<7}{'value':>11}{'stderr':>10}  {level:^23}"
    cols += "".join(f"{n:>12}" for n in estimates)
    lines = head + [cols]
    for name, row in result.coefficients.iterrows():
        if bool(row.get("fixed", False)):
            line = f"{name:<7}{row['value']:>11.5f}{'':>10}  {'fixed (not estimated)':^23}"
        else:
            line = (f"{name:<7}{row['value']:>11.5f}{row['stderr']:>10.5f}  "
                    f"[{row['ci_low']:>9.5f}, {row['ci_high']:>9.5f}]")
        for est in estimates.values():
            v = est.values.get(str(name))
            line += f"{v:>12.5f}" if v is not None else f"{'':>12}"
        lines.append(line)
    for name, why in result.omitted.items():
        lines.append(f"{name:<7}  left out: {why}")
    for eq, runs in result.downweighted.items():
        if runs:
            lines.append(f"{eq}: down-weighted runs: "
                         + ", ".join(f"{k} ({v:.2f})" for k, v in runs.items()))
    lines += ["", f"{'eq':<4}{'n':>5}{'rmse':>11}{'r2 (centred)':>14}{'cond (scaled)':>15}"]
    for eq, d in result.diagnostics.iterrows():
        lines.append(f"{eq:<4}{int(d['n']):>5}{d['rmse']:>11.3g}{d['r2_centred']:>14.5f}"
                     f"{d.get('condition_number_scaled', d['condition_number']):>15.3g}")
    for est in estimates.values():
        for note in est.notes:
            lines.append(f"note: {note}")
    return "\n".join(lines)


def _model_arg(value: str) -> str:
    """A model name, or the path of a .toml term-list spec (checked when it is loaded)."""
    if value in MODELS or value.endswith(".toml"):
        return value
    raise argparse.ArgumentTypeError(f"invalid choice: {value!r} (choose from "
                                     f"{', '.join(sorted(MODELS))}, or a .toml model spec)")


def _fixed_values(items: Sequence[str], command: str = "fit") -> dict[str, float]:
    fixed = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            fixed[name.strip()] = float(value)
        except ValueError:
            sep = ""
        if not sep or not name.strip():
            raise _UsageError(f"captive {command}: --fix {item!r}: expected NAME=VALUE, "
                              "e.g. --fix Yr=0.05")
    return fixed


def _cmd_compare_models(args: argparse.Namespace) -> int:
    from .selection import compare_models

    campaign = load_campaign(args.path)
    comparison = compare_models(campaign, args.model or None, method=args.method,
                                fixed=_fixed_values(args.fix, "compare-models"))
    if args.json:
        _write_json(args.json, comparison.to_dict())
    if args.json != "-":
        _print(comparison.summary())
    return EXIT_OK


def _cmd_formulas(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .formulas import REGISTRY, load_particulars, particulars_of

    path = Path(args.path)
    folder = path.parent if path.suffix == ".toml" else path
    if path.suffix != ".toml" or path.name == "campaign.toml":
        has_runs = (folder / "runs.csv").is_file()
    else:
        has_runs = False
    if has_runs or not (folder.is_dir() or path.is_file()):
        campaign = load_campaign(args.path)          # (also the error for a missing path)
        name, p = campaign.name, particulars_of(campaign)
    else:
        p = load_particulars(path)
        name = str(p["name"])
    estimates = estimate_all(p)
    if args.json:
        _write_json(args.json, {"campaign": name,
                                "formulas": {n: e.values for n, e in estimates.items()}})
    if args.json != "-":
        _print(f"campaign {name}: ship {p['ship']}, k = {p['k']:.4f}, "
              f"tau/d_m = {p['trim'] / p['d_m']:.3f}")
        for name, est in estimates.items():
            fs = REGISTRY[name]
            _print(f"\n{name}: {fs.source}; eqs {fs.equations}; {fs.system} system, "
                  f"{fs.basis} form, {fs.added_mass} convention")
            for coef, value in est.values.items():
                _print(f"  {coef:<7}{value:>11.5f}")
            for note in est.notes:
                _print(f"  note: {note}")
    return EXIT_OK


def _cmd_refit(args: argparse.Namespace) -> int:
    import signal

    from .batch import refit

    if args.jobs < 1:
        raise _UsageError(f"captive refit: --jobs must be at least 1, not {args.jobs}")
    formats = [f.strip() for f in args.format.split(",") if f.strip()]

    def _terminate(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    fixed = _fixed_values(args.fix, "refit")
    previous = signal.signal(signal.SIGTERM, _terminate)
    bar = _progress_bar()
    try:
        summary = refit(args.root, args.out, model=args.model, formats=formats,
                        force=args.force, jobs=args.jobs, progress=bar,
                        fit_options={"fixed": fixed} if fixed else None,
                        runs=args.runs_table, residuals=args.residuals)
    finally:
        signal.signal(signal.SIGTERM, previous)
        if bar is not None:
            bar.close()
    for outcome in summary.outcomes:
        if outcome.status in ("failed", "ignored"):
            _say(f"{outcome.status}: {outcome.relative}: {outcome.error}", sys.stderr)
        for w in outcome.warnings:
            _say(f"warning: {outcome.relative}: {w}", sys.stderr)
    _print(f"refit {len(summary.outcomes)} campaigns under {args.root} in "
          f"{summary.seconds:.1f} s: {summary.n_ok} fitted, {summary.n_skipped} unchanged "
          f"(skipped), {summary.n_failed} failed"
           + (f", {summary.n_ignored} ignored" if summary.n_ignored else "")
           + f"; reports in {args.out}")
    return summary.exit_code


class _ProgressBar:
    """A tqdm bar on stderr, made on the first call (when the total is known)."""

    def __init__(self) -> None:
        self._bar: Any = None

    def __call__(self, outcome: Any, done: int, total: int) -> None:
        if self._bar is None:
            import shutil

            from tqdm import tqdm

            width = shutil.get_terminal_size((100, 20)).columns     # 100 when it says 0
            self._bar = tqdm(total=total, unit="campaign", file=sys.stderr,
                             ncols=min(width, 120))
        self._bar.set_postfix_str(outcome.relative[-30:], refresh=False)
        self._bar.update(1)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _progress_bar() -> _ProgressBar | None:
    """A progress bar when stderr is a terminal; none in pipes, logs and CI."""
    return _ProgressBar() if sys.stderr.isatty() else None


_COMMANDS = {"fit": _cmd_fit, "formulas": _cmd_formulas, "refit": _cmd_refit}
_COMMANDS["compare-models"] = _cmd_compare_models


def _cmd_compare(args: argparse.Namespace) -> int:
    import pandas as pd

    from .compare import (
        compare,
        hull_form_regression,
        k_regression,
        linear_derivative_table,
        load_campaigns,
        nonlinear_derivative_table,
        records,
        trim_ratio_table,
    )

    campaigns = load_campaigns(args.paths)
    fixed = _fixed_values(args.fix, "compare")
    comparisons = {c.name: compare(c, reference=args.reference, fixed=fixed)
                   for c in campaigns}
    across: dict[str, Any] | None = None
    tables: dict[str, Any] = {}
    if len(campaigns) > 1:
        from .across import hull_form_regressions, paper_convention

        # the linear tables from a form with the paper's linear derivatives (the reference, or
        # the paper's own), the non-linear ones from each form with published regressions
        paper = args.reference if paper_convention(args.reference) else "inoue1981"
        fits = {n: cmp.fits[paper] for n, cmp in comparisons.items() if paper in cmp.fits}
        linear = linear_derivative_table(campaigns, model=paper, fits=fits)
        parts = [nonlinear_derivative_table(
            campaigns, model=m, fits={n: cmp.fits[m] for n, cmp in comparisons.items()
                                      if m in cmp.fits})
            for m in hull_form_regressions()]
        nonlinear = (pd.concat(parts, ignore_index=True) if parts
                     else nonlinear_derivative_table(campaigns, model=paper, fits=fits))
        tables = {"linear_derivatives": linear, "k_regression": k_regression(linear),
                  "nonlinear_derivatives": nonlinear,
                  "hull_form_regression": hull_form_regression(nonlinear),
                  "trim_ratios": trim_ratio_table(campaigns, fits=fits)}
        across = {name: records(t) for name, t in tables.items()}
    if args.json:
        _write_json(args.json, {"campaigns": {n: c.to_dict() for n, c in comparisons.items()},
                                "across": across})
    if args.json != "-":
        _print("\n\n".join(c.summary() for c in comparisons.values()))
        for name, table in tables.items():
            _print(f"\n{name}:")
            _print(table.to_string(index=False, float_format=lambda v: f"{v:.5g}"))
    return EXIT_OK


_COMMANDS["compare"] = _cmd_compare


def _cmd_reduce(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .reduce import reduce_directory

    if (Path(args.raw_dir) / "campaign.toml").is_file():
        return _reduce_campaign(args)
    if args.profile is None:
        raise _UsageError("captive reduce: --profile is needed for a folder of raw records "
                          "(a campaign directory names its own)")
    if args.length is not None and not args.length > 0:
        raise _UsageError(f"captive reduce: --length must be positive, not {args.length}")
    reduction = reduce_directory(args.raw_dir, args.profile, length=args.length,
                                 skip_bad=args.skip_bad)
    if reduction.pmm_records:
        _say(f"warning: {len(reduction.pmm_records)} PMM records not reduced here (they need "
             "the campaign's particulars): give the campaign directory, captive reduce "
             "CAMPAIGN_DIR, or use captive pmm CAMPAIGN_DIR", sys.stderr)
    text = reduction.table.to_csv(index=False, lineterminator="\n")
    if not args.out:
        sys.stdout.write(display_text(text))
        return EXIT_OK
    out = Path(args.out)
    steps = out.with_name(out.stem + ".steps.json")
    atomic_write_text(out, text)
    _write_json(str(steps), reduction.to_dict())
    flagged = reduction.flagged
    n = len(reduction.runs)
    _print(f"reduced {n} record{'s' if n != 1 else ''} in {args.raw_dir} with profile "
          f"{reduction.profile}: {len(flagged)} flagged; runs in {out}, steps in {steps}")
    for run in flagged:
        _print(f"  run {run.run}: {'; '.join(str(f) for f in run.flags)}")
    return EXIT_OK


_COMMANDS["reduce"] = _cmd_reduce


def _cmd_rudder(args: argparse.Namespace) -> int:
    from .rudder import estimate

    if args.f_alpha is not None and not (args.f_alpha > 0 and args.f_alpha < 1e3):
        raise _UsageError(f"captive rudder: --f-alpha must be positive, not {args.f_alpha}")
    result = estimate(load_campaign(args.path), model=args.model, f_alpha=args.f_alpha)
    if args.json:
        _write_json(args.json, result.to_dict())
    if args.json != "-":
        print(result.summary())
        if result.hull is not None:
            print(f"\nhull ({result.hull.model}, totals minus rudder and propeller forces):")
            print(result.hull.summary())
    return EXIT_OK


_COMMANDS["rudder"] = _cmd_rudder

# --- manoeuvring prediction (captive.manoeuvre) ------------------------------------------------

def _manoeuvre_parsers(sub: Any) -> None:
    sh = sub.add_parser("ship", help="write a ship model file (ship.toml) from a campaign's fit "
                        "and the chosen sources for the rest")
    sh.add_argument("path", help="campaign directory")
    sh.add_argument("--out", required=True, metavar="SHIP.toml", help="the ship file to write")
    _ship_source_options(sh)

    sm = sub.add_parser("simulate", help="simulate a manoeuvre (MMG standard method)")
    sm.add_argument("ship", metavar="SHIP", help="a ship.toml, or a campaign directory (the "
                    "hull from its fit)")
    sm.add_argument("--manoeuvre", default="turning", choices=("turning", "zigzag", "spiral",
                                                                "free"))
    sm.add_argument("--rudder", type=float, metavar="DEG", help="rudder angle [deg] (default "
                    "35 turning, 10 zig-zag, 0 free; the largest angle of a spiral)")
    sm.add_argument("--heading", type=float, metavar="DEG", help="zig-zag switching heading "
                    "[deg] (default the rudder angle)")
    sm.add_argument("--speed", type=float, metavar="U", help="approach speed [m/s] (default "
                    "the ship's U)")
    sm.add_argument("--duration", type=float, metavar="S", help="simulated time [s] (a "
                    "spiral: the time at each rudder angle)")
    sm.add_argument("--rudder-rate", type=float, metavar="DEG_S", help="rudder rate [deg/s] "
                    "(default 2.32 at full scale, Froude-scaled at model scale)")
    sm.add_argument("--trajectory", metavar="FILE.csv", help="write the time history (time, "
                    "x0, y0, psi, u, v, r, delta, n) to a CSV file")
    sm.add_argument("--json", metavar="FILE|-", help="write JSON to FILE, or to stdout with '-'")
    _ship_source_options(sm)

    im = sub.add_parser("imo", help="the IMO MSC.137(76) manoeuvrability criteria with their "
                        "Monte-Carlo uncertainty")
    im.add_argument("ship", metavar="SHIP", help="a ship.toml, or a campaign directory")
    im.add_argument("--scale", default="full", choices=("full", "model"),
                    help="simulate the full-scale ship (Froude scaling) or the model "
                    "(default full)")
    im.add_argument("--speed", type=float, metavar="U", help="approach speed of the model "
                    "[m/s] (default the ship's U)")
    im.add_argument("--samples", type=int, default=500, help="Monte-Carlo samples over the "
                    "fit's covariance and the stated uncertainties (0: none; default 500)")
    im.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    im.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="worker processes (default one per core)")
    im.add_argument("--resistance", default="froude", choices=("froude", "ittc1957"),
                    help="scale effect on resistance (default froude: none)")
    im.add_argument("--wake", default="froude", choices=("froude", "ittc1978"),
                    help="scale effect on the wake (default froude: none)")
    im.add_argument("--form-factor", type=float, help="k of (1 + k) C_F, for the corrections")
    im.add_argument("--wetted-surface", type=float, help="model wetted surface S [m^2]")
    im.add_argument("--nu-model", type=float, help="tank water kinematic viscosity [m^2/s]")
    im.add_argument("--nu-ship", type=float, help="sea water kinematic viscosity [m^2/s]")
    im.add_argument("--json", metavar="FILE|-", help="write JSON to FILE, or to stdout with '-'")
    _ship_source_options(im)


def _ship_source_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("sources of a ship built from a campaign")
    g.add_argument("--model", default="mmg_cubic", type=_model_arg, metavar="NAME|SPEC.toml",
                   help="hull model form fitted, converted to mmg_cubic (default mmg_cubic)")
    g.add_argument("--added-mass", metavar="SET", help="added-mass formula set for the keys "
                   "campaign.toml [added_mass] lacks (clarke1983 gives my, Jz)")
    g.add_argument("--mx", type=float, help="m'_x given (L*d prime)")
    g.add_argument("--k-zz", type=float, help="yaw radius of gyration about G, fraction of L")
    g.add_argument("--ship-scale", type=float, metavar="LAMBDA", help="model scale ratio "
                   "(default campaign.toml [facility] scale)")
    g.add_argument("--covariance", choices=("auto", "combined", "fit"), help="hull covariance "
                   "for the Monte-Carlo: combined (bias + precision, the ITTC budget), fit (the "
                   "regression's), auto (combined when campaign.toml has [uncertainty]; the "
                   "default)")


def _load_ship_arg(args: argparse.Namespace) -> Any:
    from pathlib import Path

    from .manoeuvre import load_ship
    from .manoeuvre.build import ship_from_campaign

    path = Path(getattr(args, "ship", None) or args.path)
    if path.is_file() and path.suffix == ".toml" and path.name != "campaign.toml":
        if args.covariance is not None:
            raise _UsageError(f"--covariance applies to a campaign directory; {path} holds its "
                              "own [hull_covariance] (its source: [sources] hull_covariance)")
        return load_ship(path)
    return ship_from_campaign(path, model=args.model, added_mass=args.added_mass, mx=args.mx,
                              k_zz=args.k_zz, scale=args.ship_scale,
                              covariance=args.covariance or "auto")


def _cmd_ship(args: argparse.Namespace) -> int:
    from .manoeuvre import write_ship

    ship = _load_ship_arg(args)
    write_ship(ship, args.out)
    print(f"ship {ship.name}: L = {ship.L:g} m, scale {ship.scale:g}, "
          f"{'with' if ship.has_rudder else 'without'} rudder and propeller; written to "
          f"{args.out}")
    for note in ship.notes:
        print(f"note: {note}")
    print(f"hull covariance: {ship.source('hull_covariance')}")
    return EXIT_OK


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .manoeuvre import simulate

    ship = _load_ship_arg(args)
    result = simulate(ship, args.manoeuvre, rudder=args.rudder, heading=args.heading,
                      speed=args.speed, duration=args.duration, rate=args.rudder_rate)
    if args.trajectory:
        atomic_write_text(args.trajectory,
                          result.trajectory.to_csv(index=False, lineterminator="\n"))
    payload = result.to_dict()
    if args.json:
        _write_json(args.json, payload)
    if args.json != "-":
        print(f"{result.manoeuvre} of {result.ship} at U = {result.speed:.4g} m/s, n = "
              f"{result.propeller_rate:.4g} 1/s ({result.propeller_rate_source}); rudder rate "
              f"{result.rudder_rate:.4g} deg/s; {result.integrator.method} rtol "
              f"{result.integrator.rtol:g}, atol {result.integrator.atol:g}")
        for key, value in result.metrics.items():
            if isinstance(value, float):
                print(f"  {key:<28}{value:.5g}")
            elif isinstance(value, bool | int) or value is None:
                print(f"  {key:<28}{value}")
        for note in result.notes:
            print(f"note: {note}")
    return EXIT_OK


def _cmd_imo(args: argparse.Namespace) -> int:
    from .manoeuvre.imo import evaluate_imo

    if args.samples < 0 or args.samples == 1:
        raise _UsageError(f"captive imo: --samples must be 0 or at least 2, not {args.samples}")
    if args.jobs < 1:
        raise _UsageError(f"captive imo: --jobs must be at least 1, not {args.jobs}")
    ship = _load_ship_arg(args)
    scaling = {"resistance": args.resistance, "wake": args.wake,
               "form_factor": args.form_factor, "wetted_surface": args.wetted_surface,
               "nu_model": args.nu_model, "nu_ship": args.nu_ship}
    result = evaluate_imo(ship, scale=args.scale, speed=args.speed, scaling=scaling,
                          n_samples=args.samples, seed=args.seed, jobs=args.jobs,
                          progress=sys.stderr.isatty())
    if args.json:
        _write_json(args.json, result.to_dict())
    if args.json != "-":
        print(result.summary())
    return EXIT_OK


_COMMANDS["ship"] = _cmd_ship
_COMMANDS["simulate"] = _cmd_simulate
_COMMANDS["imo"] = _cmd_imo


def _add_ittc_commands(sub: Any) -> None:
    """``captive conditions`` and ``captive uncertainty`` (test conditions, ITTC budget)."""
    cd = sub.add_parser("conditions", help="test conditions: facility, water, Froude and "
                        "Reynolds numbers, depth, blockage, wall and speed checks")
    cd.add_argument("path", help="campaign directory (campaign.toml + runs.csv)")
    cd.add_argument("--json", metavar="FILE|-", help="write JSON to FILE, or to stdout with '-'")
    un = sub.add_parser("uncertainty", help="the uncertainty budget of the fitted derivatives: "
                        "precision and bias parts, expanded uncertainty, repeat runs")
    un.add_argument("path", help="campaign directory (campaign.toml + runs.csv)")
    un.add_argument("--model", default="inoue1981", metavar="NAME|SPEC.toml", type=_model_arg,
                    help="model form (default: inoue1981)")
    un.add_argument("--method", default="sensitivity", choices=("sensitivity", "monte-carlo"),
                    help="propagation of the bias sources (default: sensitivity)")
    un.add_argument("--draws", type=int, default=1000, metavar="N",
                    help="Monte-Carlo draws (default 1000)")
    un.add_argument("--seed", type=int, default=None, help="Monte-Carlo seed")
    un.add_argument("--json", metavar="FILE|-", help="write JSON to FILE, or to stdout with '-'")


def _cmd_conditions(args: argparse.Namespace) -> int:
    from .conditions import test_conditions

    campaign = load_campaign(args.path)
    tc = test_conditions(campaign, warn=False)
    if args.json:
        _write_json(args.json, tc.to_dict())
    if args.json != "-":
        print(f"campaign {campaign.name}: test conditions")
        for _, row in tc.table.iterrows():
            if row["value"] is not None and not (isinstance(row["value"], float)
                                                 and row["value"] != row["value"]):
                value = f"{row['value']:.6g}" if isinstance(row["value"], float) else row["value"]
                print(f"  {row['quantity']:<20}{value!s:>16} {row['unit']:<7} {row['source']}")
        for _, row in tc.checks.iterrows():
            mark = {True: "ok  ", False: "FAIL", None: "--  "}[row["passed"]]
            print(f"  [{mark}] {row['check']}: {row['message']} ({row['source']})")
        for note in tc.notes:
            print(f"  note: {note}")
    return EXIT_OK


def _cmd_uncertainty(args: argparse.Namespace) -> int:
    from .uncertainty import uncertainty_budget

    if args.draws < 2:
        raise _UsageError(f"captive uncertainty: --draws must be at least 2, not {args.draws}")
    campaign = load_campaign(args.path)
    result = fit(campaign, model=args.model)
    budget = uncertainty_budget(result, campaign, method=args.method, n_draws=args.draws,
                                seed=args.seed, progress=sys.stderr.isatty())
    if args.json:
        payload = budget.to_dict()
        _write_json(args.json, payload)
    if args.json != "-":
        print(budget.summary())
    return EXIT_OK


_COMMANDS["conditions"] = _cmd_conditions
_COMMANDS["uncertainty"] = _cmd_uncertainty


def _reduce_campaign(args: argparse.Namespace) -> int:
    """``captive reduce CAMPAIGN_DIR``: its steady runs (runs.csv layout) and, for PMM runs,
    the table of harmonics in captive's delivered-table layout (``<out>.pmm.csv``)."""
    from pathlib import Path

    campaign = load_campaign(args.raw_dir)
    runs = campaign.runs.drop(columns=[c for c in ("beta", "X_H", "Y_H", "N_H", "X_prime",
                                                   "Y_prime", "N_prime")
                                       if c in campaign.runs.columns])
    text = runs.to_csv(index=False, lineterminator="\n")
    pmm_text = ""
    if campaign.pmm is not None:
        from .pmm.table import pmm_table

        pmm_text = pmm_table(campaign.pmm.runs).to_csv(index=False, lineterminator="\n",
                                                       float_format="%.10g")
    if not args.out:
        sys.stdout.write(text if campaign.pmm is None or len(runs) else pmm_text)
        return EXIT_OK
    out = Path(args.out)
    atomic_write_text(out, text)
    written = [str(out)]
    if pmm_text:
        pmm_out = out.with_name(out.stem + ".pmm.csv")
        atomic_write_text(pmm_out, pmm_text)
        written.append(str(pmm_out))
    n_pmm = campaign.pmm.n_runs if campaign.pmm is not None else 0
    print(f"reduced campaign {campaign.name}: {len(runs)} steady and {n_pmm} PMM runs; "
          f"written {', '.join(written)}")
    return EXIT_OK


def _cmd_pmm(args: argparse.Namespace) -> int:
    from ._plain import records as plain_records
    from .conventions import PMM_PHASE_CONVENTION
    from .errors import CampaignError
    from .pmm import classic_table, fit_pmm, frequency_dependence, harmonic_table

    if args.harmonics < 1:
        raise _UsageError(f"captive pmm: --harmonics must be at least 1, not {args.harmonics}")
    campaign = load_campaign(args.path)
    if campaign.pmm is None:
        raise CampaignError(f"{args.path}: no PMM runs (records whose header says test = "
                            "pure_sway, pure_yaw, yaw_drift or combined, or a [table] kind = "
                            "'pmm' table)")
    c = campaign
    geo: dict[str, Any] = {"rho": c.rho, "length": c.ship.L, "draft": c.condition.d_m}
    runs = c.pmm.run_table(c.ship.L)
    harmonics = harmonic_table(c.pmm.runs, n_harmonics=args.harmonics, **geo)
    classic = classic_table(c.pmm.runs, **geo)
    result = fit_pmm(c, model=args.model)
    freq = frequency_dependence(c, model=args.model)
    if args.json:
        payload = {"campaign": c.name, "model": result.model,
                   "phase_convention": PMM_PHASE_CONVENTION,
                   "inertia_removed": c.pmm.inertia_removed,
                   "runs": plain_records(runs), "harmonics": plain_records(harmonics),
                   "classic": plain_records(classic), "fit": result.to_dict(),
                   "added_mass": result.added_mass,
                   "frequency_dependence": plain_records(freq)}
        _write_json(args.json, payload)
    if args.json != "-":
        cols = ["run", "test", "U", "omega_prime", "n_cycles", "y0_amp", "psi_amp_deg",
                "v_prime_amp", "r_prime_amp", "drift_deg", "flags"]
        print(f"campaign {c.name}: {c.pmm.n_runs} PMM runs ({c.pmm.origin}); inertia removed: "
              f"{c.pmm.inertia_removed}")
        print(runs[cols].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        print(f"\nharmonics of the fluid forces, non-dimensional on U_c (L*d); "
              f"{PMM_PHASE_CONVENTION}")
        hcols = ["run", "equation", "mean_prime"] + [f"{w}_{k}_prime" for k in
                                                     range(1, args.harmonics + 1)
                                                     for w in ("in", "out")]
        print(harmonics[hcols].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        print("\nclassic (first-harmonic) linear derivatives per run, L*d on U_c, v' basis:")
        print(classic.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        print("\ntime-domain fit:")
        print(_fit_table(c, result))
        print(_added_mass_lines(result))
    return EXIT_OK


_COMMANDS["pmm"] = _cmd_pmm


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
