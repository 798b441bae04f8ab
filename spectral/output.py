"""THE output layer: destinations checked before the work, files written whole or not at all.

Every file the project writes (images, arrays, sidecars, checkpoints, animations, reports,
diagrams) goes through :func:`atomic_write` or :func:`atomic_group`: the data goes to a
temporary file in the destination's own folder, which is renamed over the destination
(``os.replace``, atomic on POSIX and Windows) only once it is complete. A failure or an
interruption removes the temporary file and leaves any earlier file as it was.

A write that fails raises :class:`OutputError`, one line naming the destination and the
reason. Its ``exit_status`` says whose the fault is: 2 when the path cannot name a file (an
existing folder, a file where a folder should be, a name too long, an unknown suffix), 1
when the environment failed (read-only or unwritable folder, disk full, file too large,
I/O error). :func:`check_destination` finds the first kind (and an unwritable folder) before
a long render starts. :func:`keep_array` writes an emergency copy of a film to the system's
temporary folder when the real destination failed.

Data are written with ordinary ``write`` calls (never a memory map, which dies of SIGBUS on
a full disk) so that every fault arrives as an :class:`OSError` with its errno.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import io
import os
import tempfile
from pathlib import Path
from typing import Iterable, Iterator

import numpy as np

from spectral.errors import EXIT_BAD_INPUT, EXIT_ENVIRONMENT, OutputError

# errnos that mean the path itself cannot be a file; every other write fault is the
# environment's (EROFS, EACCES, EPERM, ENOSPC, EDQUOT, EFBIG, EIO, ...)
PATH_ERRNOS = {errno.EISDIR, errno.ENOTDIR, errno.ENAMETOOLONG, errno.EINVAL, errno.ELOOP}
NAME_MAX = 255


def output_error(exc: OSError, path) -> OutputError:
    """``exc`` (raised writing ``path``) as one :class:`OutputError` line."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    status = EXIT_BAD_INPUT if exc.errno in PATH_ERRNOS else EXIT_ENVIRONMENT
    return OutputError(f"cannot write {path}: {reason}", status)


def temporary_name(path: Path) -> Path:
    """The temporary file beside ``path`` (hidden, with this process's id); a long name is
    shortened with a hash so the temporary name fits wherever the final name fits."""
    path = Path(path)
    tail = f".{os.getpid()}.part"
    name = f".{path.name}{tail}"
    if len(name.encode()) > NAME_MAX:
        digest = hashlib.sha256(path.name.encode()).hexdigest()[:12]
        name = f".{path.name[:64]}~{digest}{tail}"
    return path.with_name(name)


def _short(p: Path) -> str:
    """A path for a message: a very long one is cut in the middle, so the line stays one."""
    s = str(p)
    return s if len(s) <= 120 else f"{s[:60]}...{s[-40:]}"


def _existing_ancestor(path: Path) -> Path:
    p = path.parent
    while not p.exists() and p != p.parent:
        if p.is_symlink():          # a dangling link: its target's folder is missing
            break
        p = p.parent
    return p


def check_destination(path, suffixes: Iterable[str] | None = None) -> Path:
    """Refuse, before any work, a destination that cannot be written.

    Checks the suffix (one of ``suffixes``, when given), that the path is not a folder, that
    each part of the name fits the file system, that the nearest existing folder above it
    is a folder and writable (a probe file is created and removed there when the parent
    exists). Raises :class:`OutputError`; returns the path.
    """
    p = Path(path)
    if suffixes is not None:
        known = tuple(suffixes)
        if p.suffix.lower() not in known:
            raise OutputError(f"{p}: unknown output format {p.suffix or '(no suffix)'!r} "
                              f"(known: {', '.join(known)})", EXIT_BAD_INPUT)
    for part in p.parts:
        if len(part.encode()) > NAME_MAX:
            raise OutputError(f"cannot write {_short(p)}: a name in it is longer than "
                              f"{NAME_MAX} bytes", EXIT_BAD_INPUT)
    try:
        if p.is_dir():
            raise OutputError(f"cannot write {p}: it is an existing folder", EXIT_BAD_INPUT)
        base = _existing_ancestor(p)
    except OSError as exc:          # a path too long as a whole, a loop of links
        raise output_error(exc, _short(p)) from None
    if not base.is_dir():
        raise OutputError(f"cannot write {p}: {base} is not a folder", EXIT_BAD_INPUT)
    if base == p.parent:
        _probe(p)
    elif not os.access(base, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write {p}: cannot create folders in {base} "
                          f"({_why_unwritable(base)})")
    return p


def _why_unwritable(folder: Path) -> str:
    try:
        if os.statvfs(folder).f_flag & os.ST_RDONLY:
            return os.strerror(errno.EROFS)
    except OSError:
        pass
    return os.strerror(errno.EACCES)


def _probe(p: Path) -> None:
    """Create and remove the temporary file ``p`` will be written through."""
    tmp = temporary_name(p)
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except FileExistsError:
        return                       # this process is writing it already
    except OSError as exc:
        raise output_error(exc, p) from None
    os.close(fd)
    tmp.unlink(missing_ok=True)


def check_destinations(paths, suffixes: Iterable[str] | None = None) -> list[Path]:
    """:func:`check_destination` of each path (the suffix check on the first only)."""
    paths = [Path(p) for p in paths]
    return [check_destination(p, suffixes if i == 0 else None) for i, p in enumerate(paths)]


def _writing(finals: list[Path], tmps: list[Path]) -> Path:
    """The destination whose temporary file was written last (the one a fault hit)."""
    existing = [f for f, t in zip(finals, tmps) if t.exists()]
    return existing[-1] if existing else finals[0]


def _make_parents(finals: list[Path]) -> list[Path]:
    """Create the destinations' folders; the ones made here, deepest first."""
    made: list[Path] = []
    for p in finals:
        missing = []
        q = p.parent
        while not q.exists() and q != q.parent:
            missing.append(q)
            q = q.parent
        try:
            p.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            _remove_dirs(made)
            raise output_error(exc, p) from None
        made = missing + made
    return made


def _remove_dirs(dirs: list[Path]) -> None:
    for d in dirs:
        try:
            d.rmdir()
        except OSError:
            pass


@contextlib.contextmanager
def atomic_group(paths, *, fsync: bool = False) -> Iterator[list[Path]]:
    """Temporary paths for ``paths``, all renamed into place together when the block ends
    without an error, all removed when it does not.

    An :class:`OSError` in the block or in the renames becomes an :class:`OutputError`
    naming the destination. ``fsync`` flushes each file to disk before the renames
    (checkpoints, whose loss would cost a render).
    """
    finals = [Path(p) for p in paths]
    made = _make_parents(finals)
    tmps = [temporary_name(p) for p in finals]
    done = False
    try:
        try:
            yield tmps
            for t in tmps:
                if fsync:
                    _fsync(t)
        except OSError as exc:
            raise output_error(exc, _writing(finals, tmps)) from None
        for p in finals:   # the one rename that can fail in a folder we wrote in: all or none
            if p.is_dir():
                raise OutputError(f"cannot write {p}: it is an existing folder",
                                  EXIT_BAD_INPUT)
        for t, p in zip(tmps, finals):
            try:
                os.replace(t, p)
            except OSError as exc:
                raise output_error(exc, p) from None
        done = True
    finally:
        for t in tmps:
            t.unlink(missing_ok=True)
        if not done:
            _remove_dirs(made)   # a failed write leaves no empty folders either


@contextlib.contextmanager
def atomic_write(path, *, fsync: bool = False) -> Iterator[Path]:
    """A temporary path for ``path``, renamed into place when the block ends without an
    error (see :func:`atomic_group`)."""
    with atomic_group([path], fsync=fsync) as (tmp,):
        yield tmp


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_chunks(path, chunks: Iterable[bytes]) -> None:
    """Write ``chunks`` to ``path`` (a temporary file of a group) with ordinary writes."""
    with open(path, "wb") as f:
        for c in chunks:
            f.write(c)


def write_text(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return write_bytes(path, text.encode("utf-8"))


def write_bytes(path, data: bytes, *, fsync: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically."""
    with atomic_write(path, fsync=fsync) as tmp:
        write_chunks(tmp, [data])
    return Path(path)


# Formats (encoded by spectral.render.formats) ----------------------------------------------

FORMATS = {".png": "PNG, display sRGB 8 bit (with .npy and .json beside it)",
           ".exr": "OpenEXR, linear float32 (with .json beside it)",
           ".npy": "NPY, linear CIE XYZ float32 (with .json beside it)"}
EXR_CHANNELS = ("srgb", "xyz")


def output_paths(path) -> list[Path]:
    """The files a render's output ``path`` stands for: the main file first, then the
    ``.npy`` (beside a PNG) and the ``.json`` sidecar. An unknown suffix is refused."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in FORMATS:
        raise OutputError(f"{p}: unknown output format {p.suffix or '(no suffix)'!r} "
                          f"(known: {', '.join(FORMATS)})", EXIT_BAD_INPUT)
    extra = [p.with_suffix(".npy")] if suffix == ".png" else []
    return [p, *extra, p.with_suffix(".json")]


# Arrays ------------------------------------------------------------------------------------

ROW_BAND = 256   # rows converted and written at a time


def npy_chunks(array: np.ndarray, dtype=np.float32) -> Iterator[bytes]:
    """An ``.npy`` file (format 1.0) of ``array`` as ``dtype``, in bands of rows, so a 4K
    film is never copied whole."""
    dt = np.dtype(dtype).newbyteorder("<")
    header = {"descr": np.lib.format.dtype_to_descr(dt), "fortran_order": False,
              "shape": tuple(array.shape)}
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, header)
    yield buf.getvalue()
    for r0 in range(0, array.shape[0] if array.ndim else 1, ROW_BAND):
        yield np.ascontiguousarray(array[r0:r0 + ROW_BAND] if array.ndim else array,
                                   dt).tobytes()


def keep_array(array: np.ndarray, stem: str) -> Path | None:
    """An emergency ``.npy`` copy of ``array`` in the system's temporary folder (where
    ``TMPDIR`` points), for samples whose real destination could not be written; ``None``
    when that fails too."""
    safe = "".join(c if c.isalnum() or c in "-_" else "-" for c in stem)[:64] or "film"
    try:
        fd, name = tempfile.mkstemp(prefix=f"spectral-{safe}-", suffix=".npy")
    except OSError:
        return None
    path = Path(name)
    try:
        with os.fdopen(fd, "wb") as f:
            for c in npy_chunks(array):
                f.write(c)
    except OSError:
        path.unlink(missing_ok=True)
        return None
    return path
