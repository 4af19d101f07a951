"""Benchmark: reducing raw CSV records against pandas.read_csv parsing the same files.

    python benchmarks/bench_reduce.py            # 1,000 records of 60 s at 200 Hz, 8 channels
    python benchmarks/bench_reduce.py --n 100    # a quicker look

Writes the records (time plus 8 channels, the layout of the shipped ``example_kgf_csv``
profile: ``;``-separated, comment header, units row, kgf gauges) to a temporary folder, then
times, on a warm file cache, (a) ``pandas.read_csv`` alone parsing every file to floats and (b)
``captive.reduce.reduce_directory`` doing everything: reading, tare, window detection, gauges,
statistics with effective sample sizes, flags. It prints both times and their ratio (the target
is at most 3). Each is the best of ``--repeat`` passes.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from captive.reduce import reduce_directory

KGF = 9.80665
NAMES = ["Time", "Vcarr", "Drift", "Rarm", "Fx", "FyF", "FyA", "Rudder", "Prop"]
UNITS = ["s", "mm/s", "deg", "m", "kgf", "kgf", "kgf", "deg", "rpm"]


def body(seed: int, seconds: float = 60.0, fs: float = 200.0) -> bytes:
    """One record's data lines: rest, ramp, steady, stop, rest, with gauge noise."""
    rng = np.random.default_rng(seed)
    n = int(seconds * fs)
    t = np.arange(n) / fs
    frac = np.clip((t - 5) / 5, 0, 1) * (t < 50) + np.clip((55 - t) / 5, 0, 1) * (t >= 50)
    speed = 1200.0 * frac + rng.normal(0, 1.0, n) * (frac > 0)
    load = frac**2
    cols = [t, speed, np.full(n, 6.0), np.zeros(n),
            0.2 * load + 0.1 + rng.normal(0, 0.02, n),
            0.8 * load - 0.3 + rng.normal(0, 0.03, n),
            0.3 * load + 0.2 + rng.normal(0, 0.03, n),
            np.zeros(n), 600.0 + rng.normal(0, 2.0, n)]
    fmt = ["%.3f", "%.2f", "%.2f", "%.1f", "%.5f", "%.5f", "%.5f", "%.2f", "%.1f"]
    lines = ["\n".join(";".join(f % v for f, v in zip(fmt, row, strict=True))
                       for row in np.column_stack(cols))]
    return (lines[0] + "\n").encode()


def write_records(folder: Path, n: int) -> list[Path]:
    bodies = [body(seed) for seed in range(min(n, 8))]
    head = ";".join(NAMES) + "\n" + ";".join(UNITS) + "\n"
    paths = []
    for i in range(n):
        path = folder / f"run{i:04d}.csv"
        path.write_bytes(f"# run = {i}\n# test = OTT\n{head}".encode() + bodies[i % len(bodies)])
        paths.append(path)
    return paths


def time_read_csv(paths: list[Path]) -> float:
    start = time.perf_counter()
    for path in paths:
        pd.read_csv(path, sep=";", comment="#", skiprows=[3], dtype=np.float64)
    return time.perf_counter() - start


def time_reduce(folder: Path) -> tuple[float, int]:
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reduction = reduce_directory(folder, "example_kgf_csv")
    return time.perf_counter() - start, len(reduction.runs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1000, help="number of records (default 1000)")
    parser.add_argument("--repeat", type=int, default=2, help="passes; the best counts")
    parser.add_argument("--dir", help="folder for the records (default: a temporary one)")
    args = parser.parse_args()
    folder = Path(args.dir) if args.dir else Path(tempfile.mkdtemp(prefix="captive-bench-"))
    folder.mkdir(parents=True, exist_ok=True)
    try:
        paths = write_records(folder, args.n)
        size = sum(p.stat().st_size for p in paths) / 1e6
        time_read_csv(paths)                                        # warm the file cache
        baseline = min(time_read_csv(paths) for _ in range(args.repeat))
        ours = min(time_reduce(folder)[0] for _ in range(args.repeat))
        print(f"{args.n} records, 60 s at 200 Hz, 8 channels + time ({size:.0f} MB)")
        per = 1e3 / args.n
        print(f"pandas.read_csv alone : {baseline:8.2f} s ({per * baseline:.1f} ms a file)")
        print(f"captive reduce        : {ours:8.2f} s ({per * ours:.1f} ms a file)")
        print(f"ratio                 : {ours / baseline:8.2f} (target <= 3)")
    finally:
        if not args.dir:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
