"""Speed of the manoeuvring simulation and of its Monte-Carlo, against floors measured in the
same run.

Targets (captive issues 14 and 17, and the ensemble's brief):

* one 35-degree turning circle of 1,000 s at model scale in under 0.2 s on one core;
* the Monte-Carlo of 1,000 turning circles in under 60 s on 2 cores, and well under it on one
  (the samples integrated together, :mod:`captive.manoeuvre.ensemble`);
* the report's IMO Monte-Carlo (:data:`captive.manoeuvre.report.REPORT_SAMPLES` = 100 samples of
  the sample campaign KVLCC2-L7-self-propelled, at full scale) within about 5 times one nominal
  :func:`captive.manoeuvre.imo.imo_figures` call.

Two floors, each measured here: an interpreted time-stepping loop (1,000 s of a plain RK4 loop of
a linear 3-state system in Python floats, stepping 0.1 s: 10,000 steps), and one nominal
``imo_figures`` call (two turning circles and two zig-zags of the nominal ship, one at a time),
which the IMO Monte-Carlo is measured against. Each time is the least of a few repeats; the
ratios are what to compare between machines.

Run: ``PYTHONPATH=. python benchmarks/bench_simulate.py [--samples 1000] [--jobs 2]
[--per-sample]`` (``--per-sample`` also times the Monte-Carlo sample by sample, as before the
ensemble).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from functools import partial
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from timing import best  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SAMPLE = REPO / "sample_runs" / "KVLCC2-L7-self-propelled"


def floor() -> float:
    start = time.perf_counter()
    y = [1.0, 0.0, 0.0]
    dt = 0.1

    def f(y: list[float]) -> list[float]:
        return [-0.01 * y[0] + 0.1 * y[1], -0.2 * y[1] + 0.05 * y[2], -0.1 * y[2] - 0.01 * y[0]]

    for _ in range(10_000):
        k1 = f(y)
        k2 = f([a + dt / 2 * b for a, b in zip(y, k1, strict=True)])
        k3 = f([a + dt / 2 * b for a, b in zip(y, k2, strict=True)])
        k4 = f([a + dt * b for a, b in zip(y, k3, strict=True)])
        y = [a + dt / 6 * (b + 2 * c + 2 * d + e)
             for a, b, c, d, e in zip(y, k1, k2, k3, k4, strict=True)]
    return time.perf_counter() - start


def advance(ship):                        # module level: picklable for the process pool
    from captive.manoeuvre import turning

    return {"advance_L": turning(ship, 35.0, duration=1000.0).metrics["advance_L"]}


def advances(ships, progress=None):
    from captive.manoeuvre.ensemble import turning_ensemble

    return [r if isinstance(r, Exception) else {"advance_L": r.metrics["advance_L"]}
            for r in turning_ensemble(ships, 35.0, duration=1000.0, progress=progress)]




def _met(ok: bool) -> str:
    return "met" if ok else "NOT met"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--samples", type=int, default=1000)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--per-sample", action="store_true",
                        help="also time the Monte-Carlos sample by sample")
    args = parser.parse_args()
    from captive.manoeuvre import kvlcc2_l7, turning
    from captive.manoeuvre.imo import evaluate_imo, imo_figures
    from captive.manoeuvre.montecarlo import EnsembleFunction, monte_carlo
    from captive.manoeuvre.report import REPORT_SAMPLES

    ship = kvlcc2_l7()
    base = min(floor() for _ in range(3))
    turning(ship, 35.0, duration=1000.0)                      # warm-up
    one = best(lambda: turning(ship, 35.0, duration=1000.0), 5, warm=False)
    print(f"floor (10,000 RK4 steps of a 3-state linear system): {base:.4f} s")
    print(f"one 35 deg turning circle, 1,000 s at model scale: {one:.4f} s "
          f"({one / base:.2f} x floor; target < 0.2 s: {_met(one < 0.2)})")

    uncertain = dataclasses.replace(ship, uncertainty={"hull.Nr": 0.003, "hull.Yv": 0.01,
                                                       "rudder.f_alpha": 0.1})
    together = EnsembleFunction(advance, advances)
    for jobs in (1, args.jobs):
        t0 = time.perf_counter()
        mc = monte_carlo(uncertain, together, args.samples, jobs=jobs, progress=False)
        total = time.perf_counter() - t0
        s = mc.summary.loc["advance_L"]
        print(f"Monte-Carlo of {args.samples} turning circles, ensemble, {jobs} process(es): "
              f"{total:.2f} s ({total / base:.1f} x floor, {total / one:.1f} x one turning "
              f"circle; target < 60 s: {_met(total < 60)}); advance {s['nominal']:.3f} L, "
              f"95 % [{s['ci_low']:.3f}, {s['ci_high']:.3f}]")
    if args.per_sample:
        t0 = time.perf_counter()
        monte_carlo(uncertain, advance, args.samples, jobs=args.jobs, progress=False)
        total = time.perf_counter() - t0
        print(f"Monte-Carlo of {args.samples} turning circles, sample by sample, {args.jobs} "
              f"processes: {total:.2f} s ({total / base:.1f} x floor)")

    if not SAMPLE.is_dir():
        print(f"{SAMPLE} absent: the report's IMO Monte-Carlo not timed")
        return
    from captive.campaign import load_campaign
    from captive.manoeuvre.build import ship_from_campaign

    campaign_ship = ship_from_campaign(load_campaign(SAMPLE))
    imo_figures(campaign_ship)                                # warm-up
    nominal = best(lambda: imo_figures(campaign_ship), 5, warm=False)
    run = partial(evaluate_imo, campaign_ship, n_samples=REPORT_SAMPLES, jobs=1,
                  progress=False, seed=0)
    report = best(run, 3, warm=False)
    print(f"floor: one nominal imo_figures call (2 turning circles, 2 zig-zags): {nominal:.4f} s")
    print(f"the report's IMO Monte-Carlo ({REPORT_SAMPLES} samples, nominal included, one "
          f"core): {report:.3f} s ({report / nominal:.1f} x the floor; target about 5 x: "
          f"{_met(report / nominal <= 5.5)})")
    if args.per_sample:
        slow = best(partial(run, vectorise=False), 1, warm=False)
        print(f"the same, sample by sample: {slow:.3f} s ({slow / nominal:.1f} x the floor)")


if __name__ == "__main__":
    main()
