"""Benchmark: each report format of one campaign against the CSV writer, in the same run.

    python benchmarks/bench_formats.py [--runs 100] [--repeat 50]

Makes the report of one synthetic campaign (``benchmarks/archive.py``; no figure: the HTML is
timed without its force-curve figure) and times ``captive.report.writers.render`` for each
format, best of ``--repeat`` (CPU time), less the time of making the report itself.

Target (issue 17): xlsx and LaTeX within 5x of CSV.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from archive import make_archive  # noqa: E402
from timing import best  # noqa: E402

FORMATS = ("csv", "json", "md", "html", "tex", "xlsx")




def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--repeat", type=int, default=50)
    args = parser.parse_args()
    from captive import analyse, load_campaign
    from captive.report import campaign_report
    from captive.report.writers import render

    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        analysis = analyse(load_campaign(make_archive(Path(tmp), 1, args.runs)[0]))
    base = best(lambda: campaign_report(analysis), args.repeat)
    times = {fmt: best(lambda f=fmt: render(campaign_report(analysis), f), args.repeat) - base
             for fmt in FORMATS}
    print(f"report of a {args.runs}-run campaign, render time less the report's own "
          f"({1e3 * base:.2f} ms), best of {args.repeat}:")
    for fmt, seconds in times.items():
        print(f"  {fmt:<5} {1e3 * seconds:7.2f} ms  {seconds / times['csv']:5.1f}x CSV"
              + ("  (target <= 5x)" if fmt in ("xlsx", "tex") else ""))


if __name__ == "__main__":
    main()
