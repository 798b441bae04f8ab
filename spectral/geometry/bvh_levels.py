"""Level-synchronous construction of the 4-wide BVH of :mod:`spectral.geometry.wide_bvh`.

Every node of one level of the tree is split at once, by array operations over all the
triangles of that level, so the count of numpy calls grows with the tree's depth, not with its
nodes (one round of calls per node made a 1.3M-triangle build take 24 s). The tree is the one
the recursive definition gives, node for node:

- a node of at most ``LEAF`` triangles is a leaf;
- a node of more than ``LEAF`` and fewer than ``MEDIAN_BELOW`` is sorted once along its widest
  centroid extent and cut into blocks of four, with a balanced tree over the blocks;
- a larger node is split by binned SAH (Wald 2007: ``BINS`` bins on each axis, a side costing
  its blocks of four, so leaves come out full), estimated on an even subsample of at most about
  ``SAMPLE`` of its triangles and applied to all of them in their order; where every sampled
  centroid coincides (or ``sah`` is off), at the median of its widest centroid extent, at a
  multiple of four.

The binary tree is then collapsed into 4-wide nodes by opening, at each node, the child of
largest surface area until four remain (how Embree's BVH4 is collapsed from a binary tree);
wide nodes are numbered in depth-first order and leaf blocks in the order that walk meets them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LEAF = 4          # triangles per leaf block: the four lanes of a vec4
BINS = 16         # SAH bins per axis
SAMPLE = 4096     # triangles a large node's SAH is estimated on
MEDIAN_BELOW = 24  # nodes with fewer triangles are sorted once and cut into blocks
CHUNK = 1 << 16   # sampled triangles per round of SAH binning


@dataclass
class Binary:
    """A binary tree over ``perm`` (triangle indices): per node its box, its two children
    (−1 for a leaf) and its run ``perm[start:start + count]``."""

    lo: np.ndarray
    hi: np.ndarray
    kids: np.ndarray
    start: np.ndarray
    count: np.ndarray
    perm: np.ndarray

    @property
    def area(self) -> np.ndarray:
        return _area(self.lo, self.hi)


def _area(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Half the surface area of boxes (what SAH compares)."""
    e = np.maximum(hi - lo, 0.0)
    return e[..., 0] * e[..., 1] + e[..., 1] * e[..., 2] + e[..., 2] * e[..., 0]


def _area6(box: np.ndarray) -> np.ndarray:
    """:func:`_area` of boxes stored as rows lo_x, lo_y, lo_z, −hi_x, −hi_y, −hi_z."""
    e = [np.maximum(-box[3 + a] - box[a], 0.0) for a in range(3)]
    return e[0] * e[1] + e[1] * e[2] + e[2] * e[0]


def _bins(c: np.ndarray, c0, ext) -> np.ndarray:
    """The SAH bin of each centroid coordinate."""
    return np.minimum(((c - c0) / ext * BINS).astype(np.int64), BINS - 1)


def _runs(start: np.ndarray, count: np.ndarray):
    """Every run's positions, concatenated; each position's run; each run's offset in them."""
    seg = np.repeat(np.arange(len(count)), count)
    offs = np.cumsum(count) - count
    return np.arange(int(count.sum())) - offs[seg] + start[seg], seg, offs


def _sort_widest(perm, cen, start, count) -> None:
    """Sort each run of ``perm`` (stably) along its widest centroid extent, in place."""
    pos, seg, offs = _runs(start, count)
    c = cen[perm[pos]]
    axis = np.argmax(np.maximum.reduceat(c, offs) - np.minimum.reduceat(c, offs), 1)
    perm[pos] = perm[pos[np.lexsort((c[np.arange(len(c)), axis[seg]], seg))]]


def _median(perm, cen, start, count) -> np.ndarray:
    """Split runs at the median of the widest centroid extent: the left sides' sizes."""
    _sort_widest(perm, cen, start, count)
    return np.minimum(np.maximum(LEAF * np.rint(count / (2 * LEAF)).astype(np.int64), 1),
                      count - 1)


def _sah(perm, cen, tlo, thi, start, count):
    """Each run's best binned-SAH split on its subsample: (axis, the bins' origin and extent
    along it, the left side's last bin, whether a split was found). The bins of every run and
    axis are filled by one scatter per box column and axis (numpy's ufunc.at is fast in 1-D)."""
    k = len(start)
    step = np.maximum(1, count // SAMPLE)
    n = -(-count // step)                      # the length of run[::step]
    pos, seg, offs = _runs(np.zeros(k, np.int64), n)
    tri = perm[start[seg] + step[seg] * pos]
    c = cen[tri]
    cmin = np.minimum.reduceat(c, offs)
    ext = np.maximum.reduceat(c, offs) - cmin
    b = _bins(c, cmin[seg], np.where(ext > 0, ext, 1.0)[seg])
    # (axis, triangle) → its bin among all runs' bins, one row per axis
    key = np.ascontiguousarray((b + BINS * np.arange(3) + 3 * BINS * seg[:, None]).T)
    hist = np.bincount(key.ravel(), minlength=3 * BINS * k).reshape(k, 3, BINS)
    vals = np.ascontiguousarray(np.concatenate([tlo[tri], -thi[tri]], 1).T)
    box = np.full((6, k * 3 * BINS), np.inf)   # per bin the minima of lo and of −hi
    for j in range(6):
        for axis in range(3):
            np.minimum.at(box[j], key[axis], vals[j])
    box = box.reshape(6, k, 3, BINS)
    left = np.minimum.accumulate(box, axis=3)[..., :-1]
    right = np.minimum.accumulate(box[..., ::-1], axis=3)[..., ::-1][..., 1:]
    nl = np.cumsum(hist, axis=2)[..., :-1]
    nr = n[:, None, None] - nl
    cost = _area6(left) * -(-nl // LEAF) + _area6(right) * -(-nr // LEAF)
    cost = np.where((nl > 0) & (nr > 0) & (ext > 0)[:, :, None], cost, np.inf)
    cost = cost.reshape(k, -1)
    best = np.argmin(cost, 1)
    axis, last = best // (BINS - 1), best % (BINS - 1)
    rows = np.arange(k)
    return axis, cmin[rows, axis], ext[rows, axis], last, np.isfinite(cost[rows, best])


def _partition(perm, cen, start, count, axis, c0, ext, last) -> np.ndarray:
    """Stable partition of each run by its split (bin ≤ last to the left), in place where
    both sides are non-empty; the left sides' sizes (0 where a side would be empty)."""
    pos, seg, offs = _runs(start, count)
    tri = perm[pos]
    on_left = _bins(cen[tri, axis[seg]], c0[seg], ext[seg]) <= last[seg]
    nl = np.add.reduceat(on_left.astype(np.int64), offs)
    ok = (nl > 0) & (nl < count)
    rank_l = np.cumsum(on_left) - 1
    rank_r = np.cumsum(~on_left) - 1
    base_l = rank_l[offs] + 1 - on_left[offs]       # lefts before each run
    base_r = rank_r[offs] + 1 - ~on_left[offs]
    dest = np.where(on_left, rank_l - base_l[seg], nl[seg] + rank_r - base_r[seg])
    move = ok[seg]
    perm[start[seg][move] + dest[move]] = tri[move]
    return np.where(ok, nl, 0)


def _split_large(perm, cen, tlo, thi, start, count, sah: bool) -> np.ndarray:
    """Split runs of at least MEDIAN_BELOW triangles in place: the left sides' sizes."""
    cut = np.zeros(len(start), np.int64)
    if sah:
        # in rounds of about CHUNK sampled triangles, so that each round's arrays stay in
        # the cache (one round over a level of 30k nodes touches ~1 GB)
        sampled = np.cumsum(-(-count // np.maximum(1, count // SAMPLE)))
        edges = np.searchsorted(sampled, np.arange(CHUNK, sampled[-1], CHUNK), "right")
        parts = [_sah(perm, cen, tlo, thi, start[a:b], count[a:b])
                 for a, b in zip(np.r_[0, edges], np.r_[edges, len(start)]) if b > a]
        axis, c0, ext, last, ok = (np.concatenate(col) for col in zip(*parts))
        if ok.any():
            cut[ok] = _partition(perm, cen, start[ok], count[ok], axis[ok], c0[ok], ext[ok],
                                 last[ok])
    rest = cut == 0
    if rest.any():
        cut[rest] = _median(perm, cen, start[rest], count[rest])
    return cut


def binary(tlo: np.ndarray, thi: np.ndarray, sah: bool = True) -> Binary:
    """The binary tree of triangles with boxes [tlo, thi], built one level at a time."""
    cen = 0.5 * (tlo + thi)
    perm = np.arange(len(tlo))
    start, count = np.zeros(1, np.int64), np.array([len(tlo)], np.int64)
    sorted_ = np.zeros(1, bool)               # runs already sorted (below MEDIAN_BELOW)
    levels, first = [], 0
    while len(start):
        pos, _, offs = _runs(start, count)
        tri = perm[pos]
        lo, hi = np.minimum.reduceat(tlo[tri], offs), np.maximum.reduceat(thi[tri], offs)
        enter = ~sorted_ & (count > LEAF) & (count < MEDIAN_BELOW)
        if enter.any():
            _sort_widest(perm, cen, start[enter], count[enter])
            sorted_ = sorted_ | enter
        inner = count > LEAF
        cut = np.zeros(len(start), np.int64)
        blocks = sorted_ & inner
        cut[blocks] = LEAF * ((-(-count[blocks] // LEAF) + 1) // 2)
        large = ~sorted_ & inner
        if large.any():
            cut[large] = _split_large(perm, cen, tlo, thi, start[large], count[large], sah)
        k, m = len(start), int(inner.sum())
        kids = np.full((k, 2), -1, np.int64)
        kids[inner] = first + k + np.arange(2 * m).reshape(m, 2)
        levels.append((lo, hi, kids, start, count))
        first += k
        start = np.stack([start[inner], start[inner] + cut[inner]], 1).ravel()
        count = np.stack([cut[inner], count[inner] - cut[inner]], 1).ravel()
        sorted_ = np.repeat(sorted_[inner], 2)
    return Binary(*(np.concatenate(col) for col in zip(*levels)), perm=perm)


def _open(bt: Binary, roots: np.ndarray):
    """Each wide node's children (binary nodes, −1 past the last): its binary node's two,
    then, while fewer than four, the largest inner one replaced by its two (at the end)."""
    slots = np.full((len(roots), 4), -1, np.int64)
    slots[:, :2] = bt.kids[roots]
    n = np.full(len(roots), 2)
    area, col = bt.area, np.arange(4)
    for _ in range(2):
        inner = (slots >= 0) & (bt.kids[np.maximum(slots, 0), 0] >= 0)
        rows = np.nonzero(inner.any(1))[0]
        if not len(rows):
            break
        j = np.argmax(np.where(inner, area[np.maximum(slots, 0)], -np.inf)[rows], 1)
        opened = slots[rows, j]
        shifted = np.take_along_axis(
            slots[rows], np.where(col >= j[:, None], np.minimum(col + 1, 3), col), 1)
        r = np.arange(len(rows))
        shifted[r, n[rows] - 1], shifted[r, n[rows]] = bt.kids[opened, 0], bt.kids[opened, 1]
        slots[rows] = shifted
        n[rows] += 1
    valid = col < n[:, None]
    return slots, valid, valid & (bt.kids[np.maximum(slots, 0), 0] >= 0)


def _exclusive(a: np.ndarray) -> np.ndarray:
    return np.cumsum(a, 1) - a


def collapse(bt: Binary):
    """The 4-wide tree of a binary one whose root is inner: (boxes (nodes, 6, 4) float64,
    children (nodes, 4), faces (blocks, 4), depth). Wide nodes are numbered depth first and
    blocks in the order that walk reaches them, each child after its elder siblings'
    subtrees."""
    levels, roots = [], np.zeros(1, np.int64)
    while len(roots):
        levels.append((roots,) + _open(bt, roots))
        roots = levels[-1][1][levels[-1][3]]      # inner children, row by row
    # bottom up: each wide node's subtree counts of wide nodes and of leaf blocks
    sizes, below = [None] * len(levels), (np.zeros(0, np.int64), np.zeros(0, np.int64))
    for L in range(len(levels) - 1, -1, -1):
        _, _, valid, inner = levels[L]
        nodes, blocks = np.zeros(inner.shape, np.int64), valid.astype(np.int64)
        nodes[inner], blocks[inner] = below
        sizes[L] = (nodes, blocks)
        below = (1 + nodes.sum(1), blocks.sum(1))
    total = int(below[0][0])
    boxes = np.empty((total, 6, 4))
    children = np.zeros((total, 4), np.int64)
    faces = np.full((int(below[1][0]), LEAF), -1, np.int64)
    ids, base = np.zeros(1, np.int64), np.zeros(1, np.int64)
    lane = np.arange(LEAF)
    for (_, slots, valid, inner), (nodes, blocks) in zip(levels, sizes):
        kid_id = ids[:, None] + 1 + _exclusive(nodes)
        block = base[:, None] + _exclusive(blocks)
        s = np.maximum(slots, 0)
        children[ids] = np.where(inner, kid_id, np.where(valid, -(block + 1), 0))
        boxes[ids, 0::2] = np.where(valid[:, None], bt.lo[s].transpose(0, 2, 1), np.inf)
        boxes[ids, 1::2] = np.where(valid[:, None], bt.hi[s].transpose(0, 2, 1), -np.inf)
        leaf = valid & ~inner
        b, t = block[leaf], s[leaf]
        run = bt.start[t][:, None] + np.minimum(lane, bt.count[t][:, None] - 1)
        faces[b] = np.where(lane < bt.count[t][:, None], bt.perm[run], -1)
        ids, base = kid_id[inner], block[inner]
    return boxes, children, faces, len(levels)
