"""Benchmark: 1,000 bootstrap resamples of a 100-run campaign, on one core.

    python benchmarks/bench_bootstrap.py [--resamples 1000] [--repeat 5] [--model inoue1981]

Prints the best of ``--repeat`` timings of :func:`captive.bootstrap.bootstrap` (the resampling
and all refits; not the first fit). The target is under 1 s. BLAS threads are pinned to one
before numpy is imported, so the figure is a one-core figure.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
             "NUMEXPR_NUM_THREADS", "VECLIB_MAXIMUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from captive import fit  # noqa: E402
from captive.bootstrap import bootstrap  # noqa: E402
from captive.campaign import Campaign, LoadCondition, Ship  # noqa: E402
from captive.models import get_model  # noqa: E402

TRUTH = {"Yb": 0.40, "Yr": 0.08, "Ybb": 1.10, "Ybr": 0.35, "Yrr": 0.04, "Nb": 0.14,
         "Nr": 0.055, "Nrr": -0.03, "Nrrb": -0.25, "Nbbr": -0.60, "X0": -0.02, "Xvv": -0.04,
         "Xvr": 0.002, "Xrr": -0.003, "Xvvvv": 0.77, "Yv": -0.40, "Yvvv": -1.6, "Yvvr": 0.38,
         "Yvrr": -0.39, "Yrrr": 0.008, "Nv": -0.14, "Nvvv": -0.03, "Nvvr": -0.29,
         "Nvrr": 0.055, "Nrrr": -0.013, "Nbb": 0.05, "Ybbr": -0.4, "Ybrr": 0.6,
         "Nbrr": -0.1}


def campaign_100(model: str, seed: int = 1) -> Campaign:
    """100 runs: 20 OTT (beta -20...20 deg) and 80 RAT (8 r' values x 10 drift angles)."""
    rng = np.random.default_rng(seed)
    ott = [("OTT", b, 0.0) for b in np.linspace(-20, 20, 20)]
    rat = [("RAT", b, r) for r in (-0.8, -0.6, -0.4, -0.2, 0.2, 0.4, 0.6, 0.8)
           for b in np.linspace(-12, 12, 10)]
    test, bdeg, rp = (np.array(c) for c in zip(*(ott + rat), strict=True))
    bdeg, rp = bdeg.astype(float), rp.astype(float)
    form = get_model(model)
    q = 0.5 * 1000.0 * 2.5 * 0.171 * 0.3**2
    data = {}
    for eq in "XYN":
        total = np.zeros(bdeg.size)
        for t in form.equation_terms(eq):
            total += TRUTH.get(t.name, 0.0) * t.column(np.deg2rad(bdeg), rp)
        total += 0.002 * rng.standard_normal(bdeg.size)
        data[eq] = total * q * (2.5 if eq == "N" else 1.0)
    runs = pd.DataFrame({"run": [f"r{i}" for i in range(bdeg.size)], "test": test, "U": 0.3,
                         "beta_deg": bdeg, "r_prime": rp, **data})
    return Campaign.from_runs(runs, ship=Ship("H", 2.5, 0.408),
                              condition=LoadCondition(d_m=0.171, C_B=0.8), rho=1000.0,
                              name="bench-100", inertia_corrected=True)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--resamples", type=int, default=1000)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--model", default="inoue1981")
    p.add_argument("--staged", action="store_true")
    args = p.parse_args(argv)
    campaign = campaign_100(args.model)
    result = fit(campaign, args.model, staged=args.staged)
    times = []
    for i in range(args.repeat):
        t0 = time.perf_counter()
        boot = bootstrap(result, args.resamples, seed=i)
        times.append(time.perf_counter() - t0)
    best = min(times)
    print(f"bootstrap: {args.resamples} resamples of a {campaign.n_runs}-run campaign, model "
          f"{args.model}{' staged' if args.staged else ''}, {result.coefficients.shape[0]} "
          f"coefficients, one BLAS thread: best {best:.4f} s, median "
          f"{float(np.median(times)):.4f} s of {args.repeat} (target < 1 s); "
          f"{boot.n_failed} failed resamples")
    return 0 if best < 1.0 else 1


if __name__ == "__main__":
    sys.exit(main())
