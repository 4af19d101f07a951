"""Units that towing tanks write, and their factors to SI.

Each canonical channel has a kind of quantity (force, moment, angle, ...); a unit is accepted for
a channel only when it measures that kind. Spellings are normalised first, so ``"N*mm"``,
``"N.mm"``, ``"Nmm"`` and ``"N mm"`` are the same unit.
"""

from __future__ import annotations

import math
import re

__all__ = ["UNITS", "KIND_SI", "normalise_unit", "si_factor", "unit_kind"]

G0 = 9.80665            # standard gravity, for kgf [m/s^2]

# normalised spelling -> (kind, factor to the SI unit of that kind)
UNITS: dict[str, tuple[str, float]] = {
    # force [N]
    "N": ("force", 1.0), "kN": ("force", 1e3), "mN": ("force", 1e-3),
    "kgf": ("force", G0), "gf": ("force", G0 * 1e-3), "g": ("force", G0 * 1e-3),
    "lbf": ("force", 4.4482216152605),
    # moment [N m]
    "N m": ("moment", 1.0), "kN m": ("moment", 1e3), "N cm": ("moment", 1e-2),
    "N mm": ("moment", 1e-3), "kgf m": ("moment", G0), "kgf cm": ("moment", G0 * 1e-2),
    "kgf mm": ("moment", G0 * 1e-3), "gf cm": ("moment", G0 * 1e-5),
    # angle [rad]
    "rad": ("angle", 1.0), "deg": ("angle", math.pi / 180.0),
    # angular rate [rad/s]
    "rad/s": ("angular_rate", 1.0), "deg/s": ("angular_rate", math.pi / 180.0),
    # length [m]
    "m": ("length", 1.0), "cm": ("length", 1e-2), "mm": ("length", 1e-3),
    # speed [m/s]
    "m/s": ("speed", 1.0), "cm/s": ("speed", 1e-2), "mm/s": ("speed", 1e-3),
    "kn": ("speed", 1852.0 / 3600.0), "km/h": ("speed", 1.0 / 3.6),
    # time [s]
    "s": ("time", 1.0), "ms": ("time", 1e-3),
    # rotation rate of a propeller [1/s = rev/s]
    "1/s": ("rate", 1.0), "rpm": ("rate", 1.0 / 60.0),
    # electrical, before calibration (a scale factor must make a physical unit of them)
    "V": ("voltage", 1.0), "mV": ("voltage", 1e-3),
}

KIND_SI = {"force": "N", "moment": "N m", "angle": "rad", "angular_rate": "rad/s",
           "length": "m", "speed": "m/s", "time": "s", "rate": "1/s", "voltage": "V"}

_ALIASES = {
    "newton": "N", "kgf": "kgf", "kp": "kgf", "kg": "kgf", "grf": "gf", "gram": "g",
    "nm": "N m", "knm": "kN m", "ncm": "N cm", "nmm": "N mm", "kgfm": "kgf m", "kgm": "kgf m",
    "kgfcm": "kgf cm", "kgcm": "kgf cm", "kgfmm": "kgf mm", "gfcm": "gf cm",
    "degree": "deg", "degrees": "deg", "°": "deg", "radian": "rad", "radians": "rad",
    "deg/sec": "deg/s", "°/s": "deg/s", "rad/sec": "rad/s",
    "mps": "m/s", "m/sec": "m/s", "knot": "kn", "knots": "kn", "kt": "kn", "kts": "kn",
    "sec": "s", "second": "s", "seconds": "s", "msec": "ms",
    "rps": "1/s", "hz": "1/s", "rev/s": "1/s", "s^-1": "1/s", "1/min": "rpm", "rev/min": "rpm",
}
_LOWER = {k.lower(): k for k in UNITS}
_SEPARATORS = re.compile(r"\s*[*·.]\s*|\s+")


def normalise_unit(text: str) -> str | None:
    """The canonical spelling of a unit, or None if it is not known.

    Brackets are dropped (``"[kgf]"``, ``"(N mm)"``); products may be written with a space,
    ``*``, ``.``, ``·`` or nothing (``"Nmm"``); case matters only where it must (``"mN"`` is a
    millinewton, ``"Nm"`` a newton metre).
    """
    s = str(text).strip().strip("[]()").strip()
    if not s:
        return None
    if s in UNITS:
        return s
    spaced = _SEPARATORS.sub(" ", s)
    if spaced in UNITS:
        return spaced
    low = spaced.lower()
    if low in _ALIASES:
        return _ALIASES[low]
    squeezed = low.replace(" ", "")
    if squeezed in _ALIASES:
        return _ALIASES[squeezed]
    if low in _LOWER and low not in ("mn",):
        return _LOWER[low]
    return None


def unit_kind(unit: str) -> str:
    """The kind of quantity of a (normalised) unit."""
    return UNITS[unit][0]


def si_factor(unit: str) -> float:
    """Factor that takes a value in ``unit`` (normalised) to the SI unit of its kind."""
    return UNITS[unit][1]
