"""Benchmark: reducing raw records against reading them (pandas.read_csv, npTDMS), same run.

    python benchmarks/bench_reduce.py                      # short CSV, long CSV and TDMS
    python benchmarks/bench_reduce.py --short 1000 --long 0
    python benchmarks/bench_reduce.py --short 0 --long 2 --memory

Records from ``benchmarks/records.py``, each read through a shipped example profile:

- short: ``--short`` CSV records of 60 s at 200 Hz, 8 channels (``example_kgf_csv``);
- long: ``--long`` records of one hour at 1 kHz (3.6 million samples), as CSV
  (``example_kgf_csv``) and as TDMS with zero files (``example_labview_balance``, whose 4 Hz
  zero-phase low-pass filters every channel).

For each set, on a warm file cache and after a warm-up pass (imports), best of ``--repeat``:
the floor (``pandas.read_csv`` parsing every CSV file to floats; ``nptdms.TdmsFile.read`` of
every TDMS file, zero files included) and ``captive.reduce.reduce_directory`` doing everything
(reading, tare, units, filter, window, gauges, statistics with effective sample sizes, flags),
and their ratio. ``--memory`` also reduces one long record of each kind in a fresh process and
prints its peak memory above the process's own after the imports, against the record's own
arrays (time and channels as float64) and against the floor's peak.

Targets (issue 17): within 2x of read_csv and 3x of the npTDMS read, short and long records;
peak memory within 2x of the records' arrays.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).parent))
from records import csv_record, tdms_record  # noqa: E402
from timing import best  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def read_csv_all(folder: Path) -> None:
    for path in sorted(folder.glob("*.csv")):
        pd.read_csv(path, sep=";", comment="#", skiprows=[3], dtype=np.float64)


def read_tdms_all(folder: Path) -> None:
    from nptdms import TdmsFile

    for path in sorted(folder.glob("*.tdms")):
        TdmsFile.read(path)


def reduce_all(folder: Path, profile: str) -> None:
    from captive.reduce import reduce_directory

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reduction = reduce_directory(folder, profile, length=2.5)
    assert not reduction.skipped, reduction.skipped




def compare(label: str, folder: Path, profile: str, floor, floor_name: str,
            repeat: int) -> None:
    size = sum(p.stat().st_size for p in folder.iterdir()) / 1e6
    base = best(lambda: floor(folder), repeat)
    ours = best(lambda: reduce_all(folder, profile), repeat)
    n = len([p for p in folder.iterdir() if "_zero" not in p.name and "_post" not in p.name])
    print(f"{label:<38} {n:>4} records {size:>7.0f} MB: {floor_name} {base:7.2f} s, reduce "
          f"{ours:7.2f} s, ratio {ours / base:5.2f}")


_MEMORY = """
import sys, warnings
import numpy, pandas, scipy.signal, scipy.fft, nptdms
import captive.reduce, captive.io
def status(key):      # (VmHWM: this process image's peak; ru_maxrss keeps the parent's)
    for line in open('/proc/self/status'):
        if line.startswith(key):
            return int(line.split()[1]) * 1024
base = status('VmRSS')
warnings.simplefilter('ignore')
folder, profile, what = sys.argv[1:4]
if what == 'reduce':
    captive.reduce.reduce_directory(folder, profile, length=2.5)
elif what == 'csv':
    import glob
    for p in sorted(glob.glob(folder + '/*.csv')):
        pandas.read_csv(p, sep=';', comment='#', skiprows=[3], dtype=numpy.float64)
else:
    import glob
    for p in sorted(glob.glob(folder + '/*.tdms')):
        nptdms.TdmsFile.read(p)
print(base, status('VmHWM'))
"""


def memory(label: str, folder: Path, profile: str, floor: str, samples: int,
           channels: int) -> None:
    env = {**os.environ, "PYTHONPATH": str(REPO)}

    def peak(what: str) -> float:
        out = subprocess.run([sys.executable, "-c", _MEMORY, str(folder), profile, what],
                             capture_output=True, text=True, check=True, env=env,
                             cwd=tempfile.gettempdir()).stdout.split()
        return float(out[1]) - float(out[0])

    arrays = samples * (channels + 1) * 8
    ours, base = peak("reduce"), peak(floor)
    print(f"memory, {label}: record arrays {arrays / 1e6:.0f} MB; reduce peak "
          f"{ours / 1e6:.0f} MB ({ours / arrays:.2f}x the arrays, target <= 2); {floor} peak "
          f"{base / 1e6:.0f} MB ({ours / base:.2f}x)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--short", type=int, default=300, help="short CSV records (60 s, "
                        "200 Hz); 0: none")
    parser.add_argument("--long", type=int, default=2, help="one-hour 1 kHz records of each "
                        "kind; 0: none")
    parser.add_argument("--repeat", type=int, default=2, help="passes; the best counts")
    parser.add_argument("--memory", action="store_true", help="peak memory of one long "
                        "record of each kind (fresh processes)")
    parser.add_argument("--dir", help="folder for the records (default: a temporary one)")
    args = parser.parse_args()
    root = Path(args.dir) if args.dir else Path(tempfile.mkdtemp(prefix="captive-bench-"))
    try:
        print(f"raw reduction against reading the same files (cpus: {os.cpu_count()}, load "
              f"{os.getloadavg()[0]:.2f}); best of {args.repeat} after a warm-up pass")
        if args.short:
            folder = root / "short"
            folder.mkdir(parents=True, exist_ok=True)
            for i in range(args.short):
                csv_record(folder / f"run{i:04d}.csv", 60.0, 200.0, seed=i % 8, run=i)
            compare("CSV, 60 s at 200 Hz, 8 channels", folder, "example_kgf_csv",
                    read_csv_all, "read_csv", args.repeat)
        if args.long:
            csv_dir, tdms_dir = root / "long_csv", root / "long_tdms"
            csv_dir.mkdir(parents=True, exist_ok=True)
            tdms_dir.mkdir(parents=True, exist_ok=True)
            for i in range(args.long):
                n = csv_record(csv_dir / f"run{i}.csv", 3600.0, 1000.0, seed=i)
                tdms_record(tdms_dir / f"run{i}.tdms", 3600.0, 1000.0, seed=i)
            compare("CSV, one hour at 1 kHz, 8 channels", csv_dir, "example_kgf_csv",
                    read_csv_all, "read_csv", args.repeat)
            compare("TDMS, one hour at 1 kHz, 6 channels", tdms_dir, "example_labview_balance",
                    read_tdms_all, "npTDMS read", args.repeat)
            if args.memory:
                for folder in (csv_dir, tdms_dir):
                    for extra in sorted(folder.iterdir())[1 if folder is csv_dir else 3:]:
                        extra.unlink()                        # one record (and its zeros)
                memory("CSV, one hour at 1 kHz", csv_dir, "example_kgf_csv", "csv", n, 8)
                memory("TDMS, one hour at 1 kHz", tdms_dir, "example_labview_balance", "tdms",
                       n, 6)
    finally:
        if not args.dir:
            shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
