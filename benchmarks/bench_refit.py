"""Benchmark: batch refit throughput, campaigns per second per core (issue 6 target: >= 50).

Makes N synthetic campaigns of 100 reduced runs each (OTT and RAT) in a temporary folder, then
times ``captive.batch.refit`` with JSON and CSV reports, in one process (one core) and, with
``--jobs``, in a process pool.

    python benchmarks/bench_refit.py                 # 1000 campaigns, one core
    python benchmarks/bench_refit.py --jobs 2
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from captive.batch import refit

TOML = """name = "{name}"
[ship]
name = "{name}"
L = 2.5
B = 0.408
[condition]
label = "full"
d_m = 0.171
trim = 0.0
C_B = 0.773
mass = 135.32
x_G = 0.029
[water]
rho = 1000.0
[records]
inertia_corrected = true
"""


def make_archive(root: Path, n: int, runs: int = 100, seed: int = 1) -> None:
    rng = np.random.default_rng(seed)
    n_ott = 30
    beta_ott = np.tile(np.linspace(-20, 20, 15), 2)
    r_rat = np.repeat([0.2, 0.4, 0.6, 0.8, -0.4], 14)[: runs - n_ott]
    beta_rat = np.tile(np.linspace(-12, 12, 14), 5)[: runs - n_ott]
    beta_deg = np.concatenate([beta_ott, beta_rat])
    r = np.concatenate([np.zeros(n_ott), r_rat])
    b = np.radians(beta_deg)
    q = 0.5 * 1000 * 2.5 * 0.171 * 0.3**2
    for i in range(n):
        y = 0.37 * b + 0.1 * r + 0.8 * b * abs(b) + 0.42 * b * abs(r) + 0.03 * r * abs(r)
        nn = 0.13 * b - 0.057 * r - 0.03 * r * abs(r) - 0.1 * b * r**2 - 0.2 * b**2 * r
        table = pd.DataFrame({
            "run": [f"R{j:03d}" for j in range(runs)],
            "test": ["OTT"] * n_ott + ["RAT"] * (runs - n_ott),
            "U": 0.3, "beta_deg": beta_deg, "r_prime": r,
            "X": -0.02 * q + 0.01 * rng.standard_normal(runs),
            "Y": (y + 0.004 * rng.standard_normal(runs)) * q,
            "N": (nn + 0.002 * rng.standard_normal(runs)) * q * 2.5})
        folder = root / f"ship{i:04d}"
        folder.mkdir(parents=True)
        (folder / "campaign.toml").write_text(TOML.format(name=f"ship{i:04d}"))
        table.to_csv(folder / "runs.csv", index=False)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=1000, help="campaigns (default 1000)")
    parser.add_argument("--jobs", type=int, default=1)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root, out = Path(tmp) / "archive", Path(tmp) / "reports"
        make_archive(root, args.n)
        t0 = time.perf_counter()
        summary = refit(root, out, formats=("json", "csv"), jobs=args.jobs, force=True)
        elapsed = time.perf_counter() - t0
        assert summary.n_ok == args.n, (summary.n_ok, summary.failures)
        t1 = time.perf_counter()
        again = refit(root, out, formats=("json", "csv"), jobs=args.jobs)
        skipped = time.perf_counter() - t1
        assert again.n_skipped == args.n
    rate = args.n / elapsed
    print(f"refit {args.n} campaigns x 100 runs, JSON+CSV, jobs={args.jobs} "
          f"(cpus: {os.cpu_count()}): {elapsed:.2f} s, {rate:.0f} campaigns/s, "
          f"{rate / args.jobs:.0f} campaigns/s per core; unchanged re-run {skipped:.2f} s")


if __name__ == "__main__":
    main()
