"""An independent generator of raw towing-tank records, for the reduction tests.

It writes what a tank would write, from known steady forces: the model at rest (zero readings),
a linear acceleration ramp, a steady part, a stopping ramp, at rest again. Gauges read the force
scaled by (u / U)^2 while the carriage moves, plus a zero offset that may drift linearly from the
pre-run to the post-run value, plus AR(1) noise. Values are written in the tank's units (kgf,
mm/s, deg, N mm). Nothing here uses captive.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

KGF = 9.80665               # N per kgf


@dataclass
class Truth:
    """What a record was made from. Forces in N and N m about midship, readings on the model."""

    U: float = 1.2                  # steady speed at the pivot [m/s]
    beta_deg: float = 8.0           # drift angle set at the pivot [deg]
    X: float = -3.0                 # [N]
    Y: float = 12.0                 # [N]
    N: float = 4.0                  # [N m]
    radius: float = 0.0             # arm radius to the pivot [m]; 0: OTT
    x_fore: float = 0.8             # sway gauge positions [m], forward positive
    x_aft: float = -0.8
    fs: float = 200.0               # [Hz]
    t_rest: float = 4.0             # at rest before and after [s]
    t_acc: float = 4.0              # acceleration ramp [s]
    t_steady: float = 30.0          # [s]
    t_stop: float = 3.0             # [s]
    noise: float = 0.3              # innovation standard deviation of the gauge noise [N]
    phi: float = 0.8                # AR(1) coefficient of the noise
    speed_noise: float = 0.002      # [m/s]
    zero: dict[str, float] = field(default_factory=lambda: {"Fx": 0.15, "FyF": -0.4,
                                                             "FyA": 0.25})   # [kgf]
    zero_drift: dict[str, float] = field(default_factory=dict)              # post - pre [kgf]
    seed: int = 1

    @property
    def steady_noise_sd(self) -> float:
        """Stationary standard deviation of the AR(1) noise of one gauge. [N]"""
        return self.noise / np.sqrt(1 - self.phi**2)


def ar1(rng: np.random.Generator, n: int, sd: float, phi: float) -> np.ndarray:
    e = rng.normal(0.0, sd, n)
    out = np.empty(n)
    out[0] = e[0] / np.sqrt(1 - phi**2)
    for i in range(1, n):
        out[i] = phi * out[i - 1] + e[i]
    return out


def time_series(t: Truth) -> dict[str, np.ndarray]:
    """Channels in the tank's units: Time [s], Vcarr [mm/s], Drift [deg], Rarm [m], Fx, FyF, FyA
    [kgf] (Fx positive aft, as the example profile says)."""
    rng = np.random.default_rng(t.seed)
    total = 2 * t.t_rest + t.t_acc + t.t_steady + t.t_stop
    n = int(round(total * t.fs))
    time = np.arange(n) / t.fs
    a0, a1 = t.t_rest, t.t_rest + t.t_acc
    s1 = a1 + t.t_steady
    s2 = s1 + t.t_stop
    frac = np.clip((time - a0) / t.t_acc, 0, 1) * (time < s1) + \
        np.clip((s2 - time) / t.t_stop, 0, 1) * (time >= s1)
    speed = t.U * frac + rng.normal(0, t.speed_noise, n) * (frac > 0)
    load = frac**2
    y_fore = (t.N - t.Y * t.x_aft) / (t.x_fore - t.x_aft)
    y_aft = t.Y - y_fore
    ramp = time / time[-1]
    out = {"Time": time, "Vcarr": speed * 1e3, "Drift": np.full(n, t.beta_deg),
           "Rarm": np.full(n, t.radius)}
    for name, force in (("Fx", -t.X), ("FyF", y_fore), ("FyA", y_aft)):
        zero = t.zero.get(name, 0.0) + t.zero_drift.get(name, 0.0) * ramp
        out[name] = force * load / KGF + zero + ar1(rng, n, t.noise, t.phi) / KGF
    return out


def steady_interval(t: Truth) -> tuple[float, float]:
    """[start, end] of the steady part. [s]"""
    start = t.t_rest + t.t_acc
    return start, start + t.t_steady


def write_csv(path: Path, t: Truth, run: str = "101", test: str = "OTT",
              series: dict[str, np.ndarray] | None = None) -> Path:
    """Write a record in the layout of the ``example_kgf_csv`` profile."""
    s = series if series is not None else time_series(t)
    names = ["Time", "Vcarr", "Drift", "Rarm", "Fx", "FyF", "FyA"]
    units = ["s", "mm/s", "deg", "m", "kgf", "kgf", "kgf"]
    lines = [f"# run = {run}", f"# test = {test}", "# written by tests/io/_rawgen.py",
             ";".join(names), ";".join(units)]
    block = np.column_stack([s[k] for k in names])
    lines += [";".join(f"{v:.6f}" for v in row) for row in block]
    path.write_text("\n".join(lines) + "\n")
    return path
