"""Benchmark: the report figures, and the default refit of sample_runs/ with them.

    python benchmarks/bench_figures.py               # the figures, then the refit (2 jobs)
    python benchmarks/bench_figures.py --no-refit    # the figures only

(a) Every campaign of ``sample_runs/`` is analysed once; then, each the best of ``--repeat``
passes: the **floor**, computing what the campaign figure draws (the fit's curves with their
bands and the formula curves at every tested level, and the residuals:
``captive.plot._data``), and the **figures**, drawing and writing them
(``captive.plot.report.campaign_figures``, SVG). It prints the milliseconds a campaign of each
and their ratio, figures over floor, and the same for the batch figures against the
across-campaign tables they draw. (b) The default refit, ``captive refit sample_runs --out
DIR`` (formats ``csv,json,md,html``, ``--jobs`` 2, every campaign refitted), and the same
without HTML, so without figures: the seconds of each and what the figures add. The target of
the refit is at most 5 s on 2 cores.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from timing import best  # noqa: E402

REPO = Path(__file__).resolve().parents[1]




def figures(repeat: int) -> None:
    import captive
    from captive.across import tables
    from captive.analysis import analyse
    from captive.plot._data import force_curve_levels, residual_points
    from captive.plot.report import batch_figures, campaign_figures, curve_formula_sets
    from captive.report import coefficient_rows

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        folders = sorted(p.parent for p in (REPO / "sample_runs").glob("*/campaign.toml"))
        analyses = [analyse(captive.load_campaign(f)) for f in folders]
        steady = [a for a in analyses if getattr(a.campaign, "pmm", None) is None]

        def floor() -> None:
            for a in steady:
                formulas = curve_formula_sets(a.formulas)
                for eq in ("Y", "N"):
                    force_curve_levels(a.result, a.campaign, eq, "beta", formulas)
                residual_points(a.result, a.campaign)

        def draw() -> None:
            for a in steady:
                campaign_figures(a)

        n = len(steady)
        t_floor, t_draw = best(floor, repeat, warm=False), best(draw, repeat, warm=False)
        print(f"campaign figure ({n} steady campaigns): {1e3 * t_draw / n:.1f} ms a campaign, "
              f"floor (its data) {1e3 * t_floor / n:.1f} ms: ratio {t_draw / t_floor:.2f}")
        pmm = [a for a in analyses if a not in steady]
        if pmm:
            t_pmm = best(lambda: [campaign_figures(a) for a in pmm], repeat, warm=False)
            print(f"PMM campaign figures ({len(pmm)}): {1e3 * t_pmm / len(pmm):.1f} ms a campaign")
        rows = __import__("pandas").concat([coefficient_rows(a) for a in analyses],
                                           ignore_index=True)
        t_tables = best(lambda: tables(rows), repeat, warm=False)
        across = tables(rows)
        t_batch = best(lambda: batch_figures(across), repeat, warm=False)
        print(f"batch figures ({len(batch_figures(across))}): {1e3 * t_batch:.1f} ms, floor "
              f"(the across-campaign tables) {1e3 * t_tables:.1f} ms: ratio "
              f"{t_batch / t_tables:.2f}")


def refit(jobs: int, repeat: int) -> None:
    import resource

    def run(formats: str) -> tuple[float, float]:
        out = Path(tempfile.mkdtemp(prefix="captive-bench-"))
        try:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "captive", "refit", str(REPO / "sample_runs"),
                            "--out", str(out / "reports"), "--jobs", str(jobs), "--format",
                            formats], check=True, capture_output=True, cwd=REPO)
            wall = time.perf_counter() - start
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
            return wall, cpu
        finally:
            shutil.rmtree(out, ignore_errors=True)

    # alternate the two, so that a change in the machine's load falls on both
    runs: dict[str, list[tuple[float, float]]] = {"html": [], "none": []}
    for _ in range(repeat):
        runs["html"].append(run("csv,json,md,html"))
        runs["none"].append(run("csv,json,md"))
    (w1, c1), (w0, c0) = (min(runs["html"]), min(runs["none"]))
    print(f"refit of sample_runs/, --jobs {jobs}: {w1:.2f} s with HTML (the default; "
          f"{c1:.2f} s of CPU), {w0:.2f} s without figures ({c0:.2f} s of CPU): the figures "
          f"and HTML add {c1 - c0:.2f} s of CPU (ratio {c1 / c0:.2f}); target: at most 5 s "
          "wall-clock on 2 cores")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="passes; the best counts")
    parser.add_argument("--jobs", type=int, default=2, help="refit worker processes")
    parser.add_argument("--no-refit", action="store_true", help="time the figures only")
    args = parser.parse_args()
    figures(args.repeat)
    if not args.no_refit:
        refit(args.jobs, args.repeat)


if __name__ == "__main__":
    main()
