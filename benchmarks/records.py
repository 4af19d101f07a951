"""Synthetic raw records for the reduction benchmark (not measurements, not the tests' data).

CSV records in the layout of the shipped ``example_kgf_csv`` profile (``;``-separated, comment
header, units row, kgf gauges, zero segments at rest before and after the run) and TDMS records
in that of ``example_labview_balance`` (group ``Measurement``, a balance, waveform timing, zero
files ``<stem>_zero.tdms`` and ``<stem>_post.tdms``): rest, ramp up, steady run, ramp down,
rest, with gauge noise.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

KGF = 9.80665
CSV_NAMES = ["Time", "Vcarr", "Drift", "Rarm", "Fx", "FyF", "FyA", "Rudder", "Prop"]
CSV_UNITS = ["s", "mm/s", "deg", "m", "kgf", "kgf", "kgf", "deg", "rpm"]


def _profile(t: np.ndarray, seconds: float) -> np.ndarray:
    """0 at rest, 1 in the steady part: ramps of 5 s after 5 s and before the last 5 s."""
    up = np.clip((t - 5.0) / 5.0, 0.0, 1.0)
    down = np.clip((seconds - 5.0 - t) / 5.0, 0.0, 1.0)
    return np.minimum(up, down)


def csv_record(path: Path, seconds: float, rate: float, seed: int = 0,
               run: int | None = None) -> int:
    """One CSV record of ``seconds`` at ``rate`` Hz (run id ``run``, default the seed); the
    number of samples."""
    rng = np.random.default_rng(seed)
    n = int(seconds * rate)
    t = np.arange(n) / rate
    frac = _profile(t, seconds)
    speed = 1200.0 * frac + rng.normal(0, 1.0, n) * (frac > 0)
    load = frac**2
    cols = [t, speed, np.full(n, 6.0), np.zeros(n),
            0.2 * load + 0.1 + rng.normal(0, 0.02, n),
            0.8 * load - 0.3 + rng.normal(0, 0.03, n),
            0.3 * load + 0.2 + rng.normal(0, 0.03, n),
            np.zeros(n), 600.0 + rng.normal(0, 2.0, n)]
    head = ";".join(CSV_NAMES) + "\n" + ";".join(CSV_UNITS) + "\n"
    with path.open("w") as fh:
        fh.write(f"# run = {seed if run is None else run}\n# test = OTT\n{head}")
        np.savetxt(fh, np.column_stack(cols), delimiter=";",
                   fmt=["%.4f", "%.2f", "%.2f", "%.1f", "%.5f", "%.5f", "%.5f", "%.2f", "%.1f"])
    return n


def tdms_record(path: Path, seconds: float, rate: float, seed: int = 0) -> int:
    """One TDMS record (and its two zero files) of ``seconds`` at ``rate`` Hz."""
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    rng = np.random.default_rng(seed)
    n = int(seconds * rate)
    t = np.arange(n) / rate
    frac = _profile(t, seconds)
    load = frac**2

    def write(target: Path, samples: int, moving: bool) -> None:
        scale = load[:samples] if moving else np.zeros(samples)
        speed = (1.2 * frac[:samples] if moving else np.zeros(samples)) \
            + rng.normal(0, 0.001, samples)
        channels = {
            "Carriage Speed": (speed, "m/s"),
            "Drift Angle": (np.full(samples, np.radians(6.0)), "rad"),
            "Fx": (-2.0 * scale + 0.5 + rng.normal(0, 0.2, samples), "N"),
            "Fy": (8.0 * scale - 1.0 + rng.normal(0, 0.3, samples), "N"),
            "Mz": (3000.0 * scale + 100.0 + rng.normal(0, 100.0, samples), "N mm"),
            "Prop": (600.0 + rng.normal(0, 2.0, samples), "rpm"),
        }
        objects = [RootObject(properties={}),
                   GroupObject("Measurement", properties={
                       "Run": f"R{seed}", "Test": "OTT", "Arm Radius": 0.0})]
        for name, (values, unit) in channels.items():
            objects.append(ChannelObject("Measurement", name, values, properties={
                "unit_string": unit, "wf_increment": 1.0 / rate, "wf_start_offset": 0.0}))
        with TdmsWriter(target) as writer:
            writer.write_segment(objects)

    write(path, n, True)
    rest = int(3 * rate)
    write(path.with_name(f"{path.stem}_zero{path.suffix}"), rest, False)
    write(path.with_name(f"{path.stem}_post{path.suffix}"), rest, False)
    return n
