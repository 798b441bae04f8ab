"""Writing files so that nothing half-written is ever left behind.

Every file the project writes (images, arrays, sidecars, checkpoints, animations, reports,
diagrams) goes through :func:`atomic_write` or :func:`atomic_group`: the data goes to a
temporary file in the destination's own folder, which is renamed over the destination
(``os.replace``, atomic on POSIX and Windows) only once it is complete. A failure or an
interruption removes the temporary file and leaves any earlier file as it was.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Iterator


def temporary_name(path: Path) -> Path:
    """The temporary file beside ``path`` (hidden, with this process's id)."""
    return path.with_name(f".{path.name}.{os.getpid()}.part")


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_group(paths, *, fsync: bool = False) -> Iterator[list[Path]]:
    """Temporary paths for ``paths``, all renamed into place together when the block ends
    without an error, all removed when it does not.

    ``fsync`` flushes each file to disk before the renames (checkpoints, whose loss would
    cost a render).
    """
    finals = [Path(p) for p in paths]
    for p in finals:
        p.parent.mkdir(parents=True, exist_ok=True)
    tmps = [temporary_name(p) for p in finals]
    try:
        yield tmps
        for t in tmps:
            if fsync:
                _fsync(t)
        for t, p in zip(tmps, finals):
            os.replace(t, p)
    finally:
        for t in tmps:
            t.unlink(missing_ok=True)


@contextlib.contextmanager
def atomic_write(path, *, fsync: bool = False) -> Iterator[Path]:
    """A temporary path for ``path``, renamed into place when the block ends without an
    error (see :func:`atomic_group`)."""
    with atomic_group([path], fsync=fsync) as (tmp,):
        yield tmp


def write_text(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_write(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_bytes(path, data: bytes, *, fsync: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically."""
    with atomic_write(path, fsync=fsync) as tmp:
        tmp.write_bytes(data)
    return Path(path)
