"""Benchmark: the batch refit against a floor measured in the same run, at every campaign size.

    python benchmarks/bench_refit.py                      # sizes 20 ... 100,000 runs, --jobs 1
    python benchmarks/bench_refit.py --sizes 100 --campaigns 1000 --jobs 2
    python benchmarks/bench_refit.py --sizes 100 --memory 1000000

The archives are made by ``benchmarks/archive.py`` (synthetic ship H campaigns). For each size,
on the same files, in this process, it times

- the floor: parse ``campaign.toml`` (tomllib), ``pandas.read_csv`` of ``runs.csv`` and a numpy
  ``lstsq`` of the same model (the ``inoue1981`` Y and N regressors written out here), for
  every campaign: the cost of reading the files and doing the arithmetic once;
- ``captive.batch.refit`` with JSON and CSV reports (``force``: every campaign refitted, the
  batch tables and reports included).

Each figure is the best of ``--repeat`` passes, as CPU time of this process (``--jobs 1``; the
machine is shared, and CPU time is what the work costs) and as wall time; the ratio is refit
over floor. With ``--jobs N`` (N > 1) the 100-run archive (or the first size) is also refitted
on N processes and the wall-clock speed-up over one process is printed. ``--memory RUNS``
refits one campaign of that many runs in a fresh process and prints its peak memory above the
process's own after the imports, against the runs table's own size (pandas' deep
``memory_usage`` of ``runs.csv`` read by ``read_csv``).

Targets (issue 17): >= 250 campaigns/s at 100 runs on one core; within 5x of the floor at every
size; >= 1.8x with ``--jobs 2``; a 10^6-run campaign within 3x of its table's size.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).parent))
from archive import D_M, RHO, L, make_archive  # noqa: E402

DEFAULT_SIZES = (20, 100, 1000, 10_000, 100_000)
RUNS_BUDGET = 200_000           # runs per size (campaigns = budget / runs, 2 to 400)


def floor_pass(folders: list[Path]) -> None:
    """toml + read_csv + lstsq of the inoue1981 Y and N regressions, for every campaign."""
    for folder in folders:
        with (folder / "campaign.toml").open("rb") as fh:
            tomllib.load(fh)
        runs = pd.read_csv(folder / "runs.csv")
        b = np.radians(runs["beta_deg"].to_numpy())
        r = runs["r_prime"].to_numpy()
        q = 0.5 * RHO * L * D_M * runs["U"].to_numpy() ** 2
        y_design = np.column_stack([b, r, b * np.abs(b), b * np.abs(r), r * np.abs(r)])
        n_design = np.column_stack([b, -r, r * np.abs(r), b * r * r, b * b * r])
        np.linalg.lstsq(y_design, runs["Y"].to_numpy() / q, rcond=None)
        np.linalg.lstsq(n_design, runs["N"].to_numpy() / (q * L), rcond=None)


def timed(f, repeat: int) -> tuple[float, float]:
    """Best CPU and best wall time of ``repeat`` calls."""
    cpu, wall = [], []
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        f()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return min(cpu), min(wall)


def refit_pass(root: Path, out: Path, jobs: int = 1) -> None:
    from captive.batch import refit

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        summary = refit(root, out, formats=("json", "csv"), force=True, jobs=jobs)
    assert summary.n_failed == 0, summary.failures


def memory(runs: int, tmp: Path) -> None:
    folder = tmp / f"memory{runs}"
    make_archive(folder, 1, runs)
    table = subprocess.run(
        [sys.executable, "-c", "import pandas as pd, sys; t = pd.read_csv(sys.argv[1]); "
         "print(t.memory_usage(deep=True).sum())", str(folder / "ship0000" / "runs.csv")],
        capture_output=True, text=True, check=True)
    size = int(table.stdout)
    script = (
        "import sys, time, warnings\n"
        "import captive.batch, captive.analysis, captive.report.writers\n"
        "def status(key):   # VmHWM: this process image's peak (ru_maxrss keeps the parent's)\n"
        "    for line in open('/proc/self/status'):\n"
        "        if line.startswith(key): return int(line.split()[1]) * 1024\n"
        "base = status('VmRSS')\n"
        "t0 = time.perf_counter()\n"
        "warnings.simplefilter('ignore')\n"
        "captive.batch.refit(sys.argv[1], sys.argv[2], formats=('json', 'csv'), force=True)\n"
        "peak = status('VmHWM')\n"
        "print(base, peak, time.perf_counter() - t0)\n")
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    res = subprocess.run([sys.executable, "-c", script, str(folder), str(tmp / "memout")],
                         capture_output=True, text=True, check=True, env=env,
                         cwd=tempfile.gettempdir())
    base, peak, seconds = (float(v) for v in res.stdout.split())
    reports = sum(p.stat().st_size for p in (tmp / "memout").rglob("*") if p.is_file())
    print(f"memory, one campaign of {runs:,} runs: runs table {size / 1e6:.0f} MB; refit "
          f"peak {(peak - base) / 1e6:.0f} MB above the process after its imports "
          f"({peak / 1e6:.0f} MB in all): {(peak - base) / size:.2f}x the table (target <= 3); "
          f"{seconds:.1f} s; reports {reports / 1e6:.2f} MB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default=",".join(str(s) for s in DEFAULT_SIZES),
                        help="runs a campaign, comma-separated (default 20,...,100000)")
    parser.add_argument("--campaigns", type=int, help="campaigns a size (default: "
                        f"{RUNS_BUDGET:,} runs a size, 2 to 400 campaigns)")
    parser.add_argument("--jobs", type=int, default=2, help="also time N processes (1: not)")
    parser.add_argument("--repeat", type=int, default=3, help="passes; the best counts")
    parser.add_argument("--memory", type=int, metavar="RUNS", help="also measure the memory "
                        "of a campaign of RUNS runs (1000000 for the issue's figure)")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",") if s]
    tmp = Path(tempfile.mkdtemp(prefix="captive-bench-refit-"))
    try:
        print(f"refit with JSON+CSV reports against the floor (toml + read_csv + lstsq), "
              f"CPU time of one process, best of {args.repeat} (cpus: {os.cpu_count()}, load "
              f"{os.getloadavg()[0]:.2f})")
        print(f"{'runs':>8} {'campaigns':>9} {'floor ms':>10} {'refit ms':>10} {'ratio':>7} "
              f"{'campaigns/s':>12} {'wall ratio':>10}")
        archives = {}
        for runs in sizes:
            n = args.campaigns or max(2, min(400, RUNS_BUDGET // runs))
            root = tmp / f"r{runs}"
            folders = make_archive(root, n, runs)
            archives[runs] = (root, n)
            refit_pass(root, tmp / "warm")                       # imports, caches, page cache
            floor_cpu, floor_wall = timed(lambda f=folders: floor_pass(f), args.repeat)
            cpu, wall = timed(lambda r=root: refit_pass(r, tmp / "out"), args.repeat)
            print(f"{runs:>8,} {n:>9} {1e3 * floor_cpu / n:>10.3f} {1e3 * cpu / n:>10.3f} "
                  f"{cpu / floor_cpu:>7.1f} {n / cpu:>12.1f} {wall / floor_wall:>10.1f}")
            shutil.rmtree(tmp / "out", ignore_errors=True)
        if args.jobs > 1:
            runs = 100 if 100 in archives else sizes[0]
            root, n = archives[runs]
            one = timed(lambda: refit_pass(root, tmp / "out1"), args.repeat)[1]
            many = timed(lambda: refit_pass(root, tmp / "outN", args.jobs), args.repeat)[1]
            print(f"--jobs {args.jobs} on {n} campaigns of {runs} runs: {n / many:.1f} "
                  f"campaigns/s against {n / one:.1f} on one process (wall): "
                  f"{one / many:.2f}x (target >= 1.8 with 2; load "
                  f"{os.getloadavg()[0]:.2f}: other work on the machine takes its share)")
        if args.memory:
            memory(args.memory, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
