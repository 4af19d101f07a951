"""The benchmarks' one timer: the best of repeated wall-clock times (the machine is shared)."""

from __future__ import annotations

import time
from collections.abc import Callable


def best(f: Callable[[], object], repeat: int, *, warm: bool = True) -> float:
    """The shortest of ``repeat`` timings of ``f()`` [s], after one untimed call when ``warm``
    (imports, file cache)."""
    if warm:
        f()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)
