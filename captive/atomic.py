"""Atomic file writes: a reader sees the old file or the whole new one, never a part.

The new file gets the mode any ordinary write would give it: ``0o666`` less the process umask
(``0o644`` under the usual umask 022), so colleagues and a web server can read reports. The
temporary is created with that mode by the kernel (``O_CREAT | O_EXCL``), not with
:func:`tempfile.mkstemp`'s private ``0o600``.
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Mapping
from pathlib import Path
from typing import Any

__all__ = ["atomic_write_bytes", "atomic_write_many", "atomic_write_text"]

_FLAGS = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0) \
    | getattr(os, "O_CLOEXEC", 0)


def _create_temporary(where: str, name: str) -> tuple[int, str]:
    """A new, empty temporary file ``.<name>.<random>.tmp`` in ``where``, mode 0o666 & ~umask."""
    for _ in range(100):
        tmp = os.path.join(where, f".{name[:200]}.{secrets.token_hex(6)}.tmp")  # NAME_MAX 255
        try:
            return os.open(tmp, _FLAGS, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"{where}: cannot create a temporary file for {name}")  # pragma: no cover


def _write_all(fd: int, data: bytes) -> None:
    """Write all of ``data`` to the file descriptor (``os.write`` may write a part)."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def atomic_write_bytes(path: str | Path, data: bytes, *, fsync: bool = True,
                       tmp_dir: str | Path | None = None) -> Path:
    """Write ``data`` to a temporary file beside ``path``, then rename it into place.

    A process killed at any point leaves either the old file or the new one at ``path`` (and
    at worst a ``.<name>.*.tmp`` temporary beside it, or in ``tmp_dir``).
    ``fsync`` also flushes the data to disk before the rename, to survive a power cut.
    ``tmp_dir`` (on the same file system) holds the temporary instead of the target's folder, so
    that even a killed writer leaves nothing partial beside the real files.
    The file's mode is ``0o666`` less the process umask, as for any new file.
    """
    return atomic_write_many({path: data}, fsync=fsync, tmp_dir=tmp_dir)[0]


def atomic_write_text(path: str | Path, text: str, encoding: str = "utf-8", *,
                      fsync: bool = True, tmp_dir: str | Path | None = None) -> Path:
    """Text version of :func:`atomic_write_bytes` (newlines written as given).

    Characters the encoding cannot hold (a lone surrogate from a file name that is not valid
    UTF-8) are written as backslash escapes rather than failing the write.
    """
    return atomic_write_bytes(path, text.encode(encoding, errors="backslashreplace"),
                              fsync=fsync, tmp_dir=tmp_dir)


def atomic_write_many(files: Mapping[Any, bytes], *, fsync: bool = False,
                      tmp_dir: str | Path | None = None) -> list[Path]:
    """Write several files atomically, each as :func:`atomic_write_bytes` would, in order.

    Each file is written whole to a temporary and renamed into place (a reader, or a process
    killed at any point, sees the old or the new file, never a part of one); the folders are
    made once for all of them, and with ``fsync`` the data of all are flushed to disk before
    the first rename (one wait for the disk, not one a file).
    """
    paths = [Path(p) for p in files]
    folders = {p.parent for p in paths} | ({Path(tmp_dir)} if tmp_dir is not None else set())
    for folder in folders:
        if not os.path.isdir(folder):            # (one stat for a folder that exists)
            folder.mkdir(parents=True, exist_ok=True)
    where = None if tmp_dir is None else os.fspath(tmp_dir)
    staged: list[tuple[str, Path]] = []
    try:
        for path, data in zip(paths, files.values(), strict=True):
            fd, tmp = _create_temporary(os.path.dirname(path) if where is None else where,
                                        path.name)
            staged.append((tmp, path))
            try:
                _write_all(fd, data)
                if fsync:
                    os.fsync(fd)
            finally:
                os.close(fd)
        for tmp, path in staged:
            os.replace(tmp, path)
    except BaseException:
        for tmp, _ in staged:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
        raise
    return paths
