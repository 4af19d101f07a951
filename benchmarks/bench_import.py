"""Benchmark: the cost of starting captive, against the interpreter's own start in the same run.

    python benchmarks/bench_import.py [--repeat 7]

Times, as fresh processes (best of ``--repeat``, wall clock):

- the floor: ``python -c pass`` (the interpreter starting and stopping);
- ``python -c "import captive"`` (target 0.3 s), with the modules it loads;
- ``python -m captive --help`` (target 0.4 s);
- ``python -c "import captive; captive.fit"`` and the first fit of a campaign, for the record.

and prints ``python -X importtime -c "import captive"``'s slowest imports. ``import captive``
loads only the typed errors; pandas, scipy, statsmodels and matplotlib come when first needed.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
HEAVY = ("pandas", "scipy", "statsmodels", "matplotlib", "numpy")


def run(args: list[str], repeat: int) -> float:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, *args], check=True, env=env, cwd=tempfile.gettempdir(),
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    floor = run(["-c", "pass"], args.repeat)
    imp = run(["-c", "import captive"], args.repeat)
    helps = run(["-m", "captive", "--help"], args.repeat)
    lazy = run(["-c", "import captive; captive.fit"], max(args.repeat // 2, 3))
    loaded = subprocess.run(
        [sys.executable, "-c", "import captive, sys; print(' '.join(m for m in "
         f"{HEAVY!r} if m in sys.modules))"], capture_output=True, text=True, check=True,
        env=env, cwd=tempfile.gettempdir()).stdout.split()
    times = subprocess.run([sys.executable, "-X", "importtime", "-c", "import captive"],
                           capture_output=True, text=True, check=True, env=env,
                           cwd=tempfile.gettempdir()).stderr
    rows = []
    for line in times.splitlines():          # "import time: self [us] | cumulative | name"
        parts = line.removeprefix("import time:").split("|")
        if len(parts) == 3 and parts[0].strip().isdigit():
            rows.append((int(parts[1]), int(parts[0]), parts[2].strip()))
    total = next((c for c, _, n in rows if n == "captive"), 0)
    print(f"python -c pass (floor)          {floor:7.3f} s")
    print(f"import captive                  {imp:7.3f} s  ({imp - floor:+.3f} s over the floor, "
          f"{imp / floor:.2f}x; target <= 0.3 s: {'met' if imp <= 0.3 else 'NOT met'}); "
          f"loads {', '.join(loaded) or 'none'} of {', '.join(HEAVY)}")
    print(f"captive --help                  {helps:7.3f} s  ({helps / floor:.2f}x; "
          f"target <= 0.4 s: {'met' if helps <= 0.4 else 'NOT met'})")
    print(f"import captive; captive.fit     {lazy:7.3f} s  (the fitting modules: pandas, numpy)")
    print(f"-X importtime: import captive takes {total / 1e3:.1f} ms of import; slowest:")
    for cumulative, _self, name in sorted(rows, reverse=True)[:5]:
        print(f"    {cumulative / 1e3:8.1f} ms  {name}")


if __name__ == "__main__":
    main()
