"""A 4-wide bounding volume hierarchy for triangle meshes, built on the host.

The tree the kernels of :mod:`kernels.wide_bvh` traverse: each node holds the boxes of up to
four children as structure-of-arrays vectors (the low and high x of the four children in one
``vec4``, and so on), so one ray meets all four boxes in a handful of vector operations; each
leaf is one block of up to four triangles stored the same way (their three vertices, per
axis). It is built as a binary tree by binned surface-area heuristic (Wald 2007: 16 bins on
each axis; a side costs its blocks of four, so leaves come out full; a node of more than
``SAMPLE`` triangles is binned on an even subsample of them), nodes under ``MEDIAN_BELOW``
triangles sorted once and cut into blocks of four, then collapsed into 4-wide nodes by
opening, at each node, the child of largest surface area until four remain (how Embree's
BVH4 is collapsed from a binary tree).

:func:`build` returns plain numpy arrays (:class:`WideArrays`); :func:`cached` keeps one
build per mesh (by the hash of its vertices and faces) for the life of the process, and
large meshes' trees on disk (``$SPECTRAL_CACHE``, default ``~/.cache/spectral``), since the
build runs in numpy: about 1.4 s for 82k triangles, 5 s for 328k, 24 s for 1.3M (Warp's
own C++ builder takes 0.5 s for 1.3M, but its tree traces 1.25-1.44x slower).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

LEAF = 4          # triangles per leaf block: the four lanes of a vec4
BINS = 16         # SAH bins per axis
SAMPLE = 4096     # triangles a large node's SAH is estimated on
MEDIAN_BELOW = 24  # nodes with fewer triangles split at the median (cheap, nearly as good)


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


def _area(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    e = np.maximum(hi - lo, 0.0)
    return e[..., 0] * e[..., 1] + e[..., 1] * e[..., 2] + e[..., 2] * e[..., 0]


def _bins(c: np.ndarray, c0, ext) -> np.ndarray:
    """The SAH bin of each centroid coordinate (per axis where given per axis)."""
    return np.minimum(((c - c0) / ext * BINS).astype(np.int64), BINS - 1)


def _sah_split(cen: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """The best binned-SAH split of a set of triangles: (axis, the bins' origin and extent
    along it, the last bin of the left side), or None when every centroid coincides. The
    three axes are binned together (one scatter for all of them: for the many small nodes
    the calls, not the arithmetic, are the cost)."""
    n = len(cen)
    cmin = cen.min(0)
    ext = cen.max(0) - cmin
    if not np.any(ext > 0):
        return None
    b = _bins(cen, cmin, np.where(ext > 0, ext, 1.0))   # (triangle, axis)
    key = (b + BINS * np.arange(3)).ravel()           # (triangle, axis) → axis·BINS + bin
    count = np.bincount(key, minlength=3 * BINS).reshape(3, BINS)
    # per bin the minimum of lo and of −hi, one column at a time (numpy's ufunc.at is fast
    # on one-dimensional operands only)
    vals = np.repeat(np.concatenate([lo, -hi], 1), 3, axis=0)
    box = np.full((6, 3 * BINS), np.inf)
    for j in range(6):
        np.minimum.at(box[j], key, vals[:, j])
    box = box.T.reshape(3, BINS, 6)
    # sweeps from the left and from the right: the boxes and counts of each prefix
    left = np.minimum.accumulate(box, axis=1)[:, :-1]
    right = np.minimum.accumulate(box[:, ::-1], axis=1)[:, ::-1][:, 1:]
    nl = np.cumsum(count, axis=1)[:, :-1]
    nr = n - nl
    # a side costs its blocks of four, not its triangles (leaves are tested four at once)
    cost = (_area(left[..., :3], -left[..., 3:]) * -(-nl // LEAF)
            + _area(right[..., :3], -right[..., 3:]) * -(-nr // LEAF))
    cost = np.where((nl > 0) & (nr > 0) & (ext > 0)[:, None], cost, np.inf)
    axis, k = np.unravel_index(int(np.argmin(cost)), cost.shape)
    if not np.isfinite(cost[axis, k]):
        return None
    return int(axis), cmin[axis], ext[axis], int(k)


class _Binary:
    """The binary tree: per node its box and either two children or a run of triangles."""

    def __init__(self, lo: np.ndarray, hi: np.ndarray, sah: bool = True):
        self.tlo, self.thi, self.sah = lo, hi, sah
        self.cen = 0.5 * (lo + hi)
        self.lo, self.hi, self.kids, self.leaf = [], [], [], []

    def _slot(self, lo=None, hi=None, leaf=None) -> int:
        self.lo.append(lo)
        self.hi.append(hi)
        self.kids.append(None)
        self.leaf.append(leaf)
        return len(self.lo) - 1

    def small(self, idx: np.ndarray) -> int:
        """A node of fewer than MEDIAN_BELOW triangles: sorted once along its widest
        centroid extent, cut into full blocks of four, a balanced tree over the blocks
        (one sort instead of a partition per level)."""
        c = self.cen[idx]
        idx = idx[np.argsort(c[:, int(np.argmax(c.max(0) - c.min(0)))], kind="stable")]
        chunks = [idx[i:i + LEAF] for i in range(0, len(idx), LEAF)]
        # every chunk's box in one reduction: the last chunk padded with a repeat of its
        # last triangle, which changes no minimum or maximum
        pad = np.concatenate([idx, np.repeat(idx[-1:], -len(idx) % LEAF)]).reshape(-1, LEAF)
        bounds = list(zip(self.tlo[pad].min(1), self.thi[pad].max(1)))

        def tree(a: int, b: int) -> int:
            if b - a == 1:
                return self._slot(*bounds[a], leaf=chunks[a])
            me = self._slot()
            mid = a + (b - a + 1) // 2
            left, right = tree(a, mid), tree(mid, b)
            self.kids[me] = (left, right)
            self.lo[me] = np.minimum(self.lo[left], self.lo[right])
            self.hi[me] = np.maximum(self.hi[left], self.hi[right])
            return me

        return tree(0, len(chunks))

    def node(self, idx: np.ndarray) -> int:
        if LEAF < len(idx) < MEDIAN_BELOW:
            return self.small(idx)
        me = self._slot(self.tlo[idx].min(0), self.thi[idx].max(0))
        if len(idx) <= LEAF:
            self.leaf[me] = idx
            return me
        left = None
        if self.sah and len(idx) >= MEDIAN_BELOW:
            # a large node's split is chosen on an even subsample of its triangles (the
            # cost estimate needs no more) and applied to all of them
            sample = idx[::max(1, len(idx) // SAMPLE)]
            split = _sah_split(self.cen[sample], self.tlo[sample], self.thi[sample])
            if split is not None:
                axis, c0, ext, k = split
                on_left = _bins(self.cen[idx, axis], c0, ext) <= k
                if on_left.any() and not on_left.all():
                    left, right = idx[on_left], idx[~on_left]
        if left is None:  # median along the widest centroid extent
            c = self.cen[idx]
            axis = int(np.argmax(c.max(0) - c.min(0)))
            # at a multiple of four, so that the leaves below come out full
            half = min(max(LEAF * round(len(idx) / (2 * LEAF)), 1), len(idx) - 1)
            part = np.argpartition(c[:, axis], half)
            left, right = idx[part[:half]], idx[part[half:]]
        self.kids[me] = (self.node(left), self.node(right))
        return me


def _empty_box() -> np.ndarray:
    """A node's four child boxes, all empty (lo = +inf, hi = −inf: no ray enters)."""
    box = np.empty((6, 4))
    box[0::2], box[1::2] = np.inf, -np.inf
    return box


def _collapse(bt: _Binary, V: np.ndarray, F: np.ndarray) -> WideArrays:
    """The 4-wide tree of a binary one: each wide node takes its binary node's children and
    opens the largest inner one until it has four."""
    area = _area(np.array(bt.lo), np.array(bt.hi))
    boxes, children, faces = [], [], []
    depth = 0

    def leaf_block(b: int) -> int:
        idx = bt.leaf[b]
        fc = np.full(LEAF, -1, np.int64)
        fc[:len(idx)] = idx
        faces.append(fc)
        return len(faces) - 1

    def wide(b: int, level: int) -> int:
        nonlocal depth
        depth = max(depth, level)
        me = len(children)
        boxes.append(None)
        children.append(None)
        slots = list(bt.kids[b])
        while len(slots) < 4:
            inner = [s for s in slots if bt.kids[s] is not None]
            if not inner:
                break
            s = max(inner, key=lambda k: area[k])
            slots.remove(s)
            slots += list(bt.kids[s])
        box = _empty_box()
        kid = np.zeros(4, np.int64)
        for j, s in enumerate(slots):
            box[0::2, j], box[1::2, j] = bt.lo[s], bt.hi[s]
            kid[j] = -(leaf_block(s) + 1) if bt.kids[s] is None else wide(s, level + 1)
        boxes[me], children[me] = box, kid
        return me

    if bt.kids[0] is None:  # a mesh of at most four triangles: one node, one leaf
        box = _empty_box()
        box[0::2, 0], box[1::2, 0] = bt.lo[0], bt.hi[0]
        boxes.append(box)
        children.append(np.array([-(leaf_block(0) + 1), 0, 0, 0]))
    else:
        wide(0, 1)
    fc = np.array(faces, np.int64)
    # the blocks' vertices in one gather: (block, vertex, axis, lane); an empty lane's
    # triangle is three points at the origin, which no ray hits
    p = np.where((fc >= 0)[:, :, None, None], V[F[np.maximum(fc, 0)]], 0.0)
    tris = p.transpose(0, 2, 3, 1).reshape(-1, LEAF)
    return WideArrays(boxes=np.concatenate(boxes).astype(np.float32),
                      children=np.array(children, np.int32),
                      tris=tris.astype(np.float32), faces=fc.astype(np.int32), depth=depth)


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
        bt = _Binary(p.min(1), p.max(1), sah)
        bt.node(np.arange(len(F)))
        tree = _collapse(bt, V, F)
        if max_depth is None or tree.depth <= max_depth:
            break
    return tree


_CACHE: dict[str, WideArrays] = {}
CACHE_ENV = "SPECTRAL_CACHE"   # the folder of built trees (default ~/.cache/spectral)
DISK_FROM = 20_000             # meshes with at least this many triangles are kept on disk
SAY_FROM = 200_000             # builds this large say so on a terminal
VERSION = 8                    # of the builder and the arrays' layout: part of the key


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
                  f"{max(1, round(n * 2e-5))} s; once, then kept in {cache_dir()})",
                  file=sys.stderr, flush=True)
        tree = build(v, f, max_depth)
        if disk is not None:
            _store(disk, tree)
    _CACHE[key] = tree
    return tree
