"""captive.atomic: whole files renamed into place, written in full, flushed before any rename."""

from __future__ import annotations

import os

from captive import atomic
from captive.atomic import atomic_write_bytes, atomic_write_many


def test_a_write_that_the_kernel_takes_in_parts_is_written_whole(tmp_path, monkeypatch):
    real = os.write
    monkeypatch.setattr(atomic.os, "write", lambda fd, data: real(fd, bytes(data[:7])))
    data = bytes(range(256)) * 5
    path = atomic_write_bytes(tmp_path / "sub" / "a.bin", data, fsync=False)
    assert path.read_bytes() == data
    assert os.listdir(tmp_path / "sub") == ["a.bin"]


def test_fsync_flushes_every_file_before_the_first_rename(tmp_path, monkeypatch):
    events = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(atomic.os, "fsync", lambda fd: (events.append("fsync"), real_fsync(fd)))
    monkeypatch.setattr(atomic.os, "replace",
                        lambda a, b: (events.append("rename"), real_replace(a, b)))
    paths = atomic_write_many({tmp_path / "a": b"1", tmp_path / "b": b"22",
                               tmp_path / "c": b""}, fsync=True, tmp_dir=tmp_path / "tmp")
    assert events == ["fsync"] * 3 + ["rename"] * 3
    assert [p.read_bytes() for p in paths] == [b"1", b"22", b""]
    assert os.listdir(tmp_path / "tmp") == []
