"""A 4-wide bounding volume hierarchy for triangle meshes, built on the host.

The tree the kernels of :mod:`kernels.wide_bvh` traverse: each node holds the boxes of up to
four children as structure-of-arrays vectors (the low and high x of the four children in one
``vec4``, and so on), so one ray meets all four boxes in a handful of vector operations; each
leaf is one block of up to four triangles stored the same way (their three vertices, per
axis). It is built by :mod:`spectral.geometry.bvh_levels`: a binary tree by binned SAH,
one level at a time, collapsed into 4-wide nodes.

:func:`build` returns plain numpy arrays (:class:`WideArrays`); :func:`cached` keeps one
build per mesh (by the hash of its vertices and faces) for the life of the process, and
large meshes' trees on disk (``$SPECTRAL_CACHE``, default ``~/.cache/spectral``), since the
build runs in numpy: about 0.6 s for 82k triangles, 2 s for 328k, 10 s for 1.3M on one core
of the benchmark machine (Warp's own C++ builder takes 0.6-0.8 s for 1.3M, but its tree
traces 1.25-1.44x slower).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from spectral.geometry import bvh_levels as levels
from spectral.geometry.bvh_levels import LEAF


@dataclass(frozen=True)
class WideArrays:
    """The flat arrays of a 4-wide BVH (see the module docstring).

    ``boxes`` (6·nodes, 4): per node the rows lo_x, hi_x, lo_y, hi_y, lo_z, hi_z of its four
    children (an empty slot has lo = +inf, hi = −inf, which no ray enters); ``children``
    (nodes, 4): an inner child's node index (≥ 0) or −(block + 1) for a leaf block;
    ``tris`` (9·blocks, 4): per block the x, y, z of vertex 0, then of 1, then of 2;
    ``faces`` (blocks, 4): the mesh's face index per lane, −1 for an empty lane (a triangle
    of three equal points, which no ray hits)."""

    boxes: np.ndarray
    children: np.ndarray
    tris: np.ndarray
    faces: np.ndarray
    depth: int

    @property
    def n_nodes(self) -> int:
        return len(self.children)


def _one_leaf(bt: levels.Binary):
    """A mesh of at most four triangles: one node whose first slot is one leaf block."""
    boxes = np.empty((1, 6, 4))
    boxes[:, 0::2], boxes[:, 1::2] = np.inf, -np.inf
    boxes[0, 0::2, 0], boxes[0, 1::2, 0] = bt.lo[0], bt.hi[0]
    faces = np.full((1, LEAF), -1, np.int64)
    faces[0, :len(bt.perm)] = bt.perm
    return boxes, np.array([[-1, 0, 0, 0]]), faces, 0


def _arrays(bt: levels.Binary, V: np.ndarray, F: np.ndarray) -> WideArrays:
    boxes, children, fc, depth = levels.collapse(bt) if bt.kids[0, 0] >= 0 else _one_leaf(bt)
    # the blocks' vertices in one gather: (block, vertex, axis, lane); an empty lane's
    # triangle is three points at the origin, which no ray hits
    p = np.where((fc >= 0)[:, :, None, None], V[F[np.maximum(fc, 0)]], 0.0)
    tris = p.transpose(0, 2, 3, 1).reshape(-1, LEAF)
    return WideArrays(boxes=boxes.reshape(-1, 4).astype(np.float32),
                      children=children.astype(np.int32), tris=tris.astype(np.float32),
                      faces=fc.astype(np.int32), depth=depth)


def build(vertices: np.ndarray, faces: np.ndarray, max_depth: int | None = None) -> WideArrays:
    """The 4-wide BVH of a triangle mesh (vertices (n, 3), faces (m, 3) indices). A tree
    deeper than ``max_depth`` (the traversal's stack bound) is built again by median splits
    alone, which keeps it balanced: ⌈log₄(m/4)⌉ + 1 levels."""
    V = np.asarray(vertices, np.float64)
    F = np.asarray(faces, np.int64).reshape(-1, 3)
    if not len(F):
        raise ValueError("a BVH needs at least one triangle")
    p = V[F]
    for sah in (True, False):
        tree = _arrays(levels.binary(p.min(1), p.max(1), sah), V, F)
        if max_depth is None or tree.depth <= max_depth:
            break
    return tree


_CACHE: dict[str, WideArrays] = {}
CACHE_ENV = "SPECTRAL_CACHE"   # the folder of built trees (default ~/.cache/spectral)
DISK_FROM = 20_000             # meshes with at least this many triangles are kept on disk
SAY_FROM = 200_000             # builds this large say so on a terminal
VERSION = 9                    # of the builder and the arrays' layout: part of the key


def cache_dir() -> Path:
    return Path(os.environ.get(CACHE_ENV) or Path.home() / ".cache" / "spectral") / "bvh"


def _load(path: Path) -> WideArrays | None:
    try:
        with np.load(path) as z:
            return WideArrays(boxes=z["boxes"], children=z["children"], tris=z["tris"],
                              faces=z["faces"], depth=int(z["depth"]))
    except (OSError, KeyError, ValueError):
        return None  # absent, unreadable or from an interrupted write: build again


def _store(path: Path, a: WideArrays) -> None:
    """Write atomically (a temporary file renamed); a cache that cannot be written is
    skipped, never an error of the render."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(tmp, "wb") as fh:
            np.savez(fh, boxes=a.boxes, children=a.children, tris=a.tris, faces=a.faces,
                     depth=a.depth)
        os.replace(tmp, path)
    except OSError:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)


def cached(vertices: np.ndarray, faces: np.ndarray, max_depth: int | None = None) -> WideArrays:
    """:func:`build`, once per mesh (vertices and faces hashed): kept for the life of the
    process, and on disk under :func:`cache_dir` for meshes of ``DISK_FROM`` triangles or
    more, whose builds take seconds."""
    v = np.ascontiguousarray(vertices, np.float32)
    f = np.ascontiguousarray(faces, np.int32)
    key = hashlib.sha1(v.tobytes() + b"|" + f.tobytes()).hexdigest() + f"-d{max_depth}-v{VERSION}"
    if key in _CACHE:
        return _CACHE[key]
    n = len(f.reshape(-1, 3))
    disk = cache_dir() / f"{key}.npz" if n >= DISK_FROM else None
    tree = _load(disk) if disk is not None else None
    if tree is None:
        if n >= SAY_FROM and sys.stderr.isatty():  # a pause of seconds deserves a word
            print(f"spectral: building the 4-wide BVH of {n:,} triangles (about "
                  f"{max(1, round(n * 8e-6))} s; once, then kept in {cache_dir()})",
                  file=sys.stderr, flush=True)
        tree = build(v, f, max_depth)
        if disk is not None:
            _store(disk, tree)
    _CACHE[key] = tree
    return tree
