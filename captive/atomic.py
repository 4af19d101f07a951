"""Atomic file writes: a reader sees the old file or the whole new one, never a part."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write_bytes", "atomic_write_text"]


def atomic_write_bytes(path: str | Path, data: bytes, *, fsync: bool = True,
                       tmp_dir: str | Path | None = None) -> Path:
    """Write ``data`` to a temporary file beside ``path``, then rename it into place.

    A process killed at any point leaves either the old file or the new one at ``path`` (and
    at worst a ``.<name>.*.tmp`` temporary beside it, or in ``tmp_dir``).
    ``fsync`` also flushes the data to disk before the rename, to survive a power cut.
    ``tmp_dir`` (on the same file system) holds the temporary instead of the target's folder, so
    that even a killed writer leaves nothing partial beside the real files.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    where = path.parent if tmp_dir is None else Path(tmp_dir)
    where.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=where)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            if fsync:
                fh.flush()
                os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def atomic_write_text(path: str | Path, text: str, encoding: str = "utf-8", *,
                      fsync: bool = True, tmp_dir: str | Path | None = None) -> Path:
    """Text version of :func:`atomic_write_bytes` (newlines written as given)."""
    return atomic_write_bytes(path, text.encode(encoding), fsync=fsync, tmp_dir=tmp_dir)

