"""spectral.geometry.bvh_levels: the level-synchronous build makes, node for node, the tree of
the recursive definition in its module docstring, written here one node at a time with the
SAH's candidate planes tried one by one."""

import numpy as np
import pytest
import trimesh

from spectral.geometry import wide_bvh as W
from spectral.geometry.bvh_levels import BINS, LEAF, MEDIAN_BELOW, SAMPLE


def _area(lo, hi):
    e = np.maximum(hi - lo, 0.0)
    return e[0] * e[1] + e[1] * e[2] + e[2] * e[0]


def _sah(cen, tlo, thi):
    """(axis, origin, extent, last bin) of the cheapest plane, or None: every axis and plane
    in turn, the first of equal costs kept."""
    cmin, ext = cen.min(0), cen.max(0) - cen.min(0)
    best, arg = np.inf, None
    for axis in range(3):
        if ext[axis] <= 0:
            continue
        b = np.minimum(((cen[:, axis] - cmin[axis]) / ext[axis] * BINS).astype(int), BINS - 1)
        for k in range(BINS - 1):
            left = b <= k
            nl = int(left.sum())
            if 0 < nl < len(cen):
                cost = (_area(tlo[left].min(0), thi[left].max(0)) * -(-nl // LEAF)
                        + _area(tlo[~left].min(0), thi[~left].max(0))
                        * -(-(len(cen) - nl) // LEAF))
                if cost < best:
                    best, arg = cost, (axis, cmin[axis], ext[axis], k)
    return arg


def _reference(V, F, sah=True):
    """The binary tree, then its 4-wide collapse, recursively (preorder numbering)."""
    p = V[F]
    tlo, thi = p.min(1), p.max(1)
    cen = 0.5 * (tlo + thi)
    nodes = []                                   # [lo, hi, kids, triangles]

    def add(idx):
        nodes.append([tlo[idx].min(0), thi[idx].max(0), None, idx])
        return len(nodes) - 1

    def widest_sorted(idx):
        c = cen[idx]
        return idx[np.argsort(c[:, np.argmax(c.max(0) - c.min(0))], kind="stable")]

    def blocks(idx):                             # a sorted run cut into blocks of four
        me = add(idx)
        if len(idx) > LEAF:
            cut = LEAF * ((-(-len(idx) // LEAF) + 1) // 2)
            nodes[me][2] = (blocks(idx[:cut]), blocks(idx[cut:]))
        return me

    def node(idx):
        n = len(idx)
        if LEAF < n < MEDIAN_BELOW:
            return blocks(widest_sorted(idx))
        me = add(idx)
        if n <= LEAF:
            return me
        split = None
        if sah:
            sample = idx[::max(1, n // SAMPLE)]
            split = _sah(cen[sample], tlo[sample], thi[sample])
        if split is not None:
            axis, c0, ext, k = split
            left = np.minimum(((cen[idx, axis] - c0) / ext * BINS).astype(int), BINS - 1) <= k
            parts = (idx[left], idx[~left]) if 0 < left.sum() < n else None
        if split is None or parts is None:
            s = widest_sorted(idx)
            half = min(max(LEAF * round(n / (2 * LEAF)), 1), n - 1)
            parts = (s[:half], s[half:])
        nodes[me][2] = (node(parts[0]), node(parts[1]))
        return me

    node(np.arange(len(F)))
    boxes, children, faces = [], [], []

    def wide(b, level):
        me = len(children)
        boxes.append(np.tile([[np.inf], [-np.inf]], (3, 4)))
        children.append([0, 0, 0, 0])
        slots = list(nodes[b][2])
        while len(slots) < 4 and any(nodes[s][2] for s in slots):
            s = max((s for s in slots if nodes[s][2]), key=lambda s: _area(*nodes[s][:2]))
            slots.remove(s)
            slots += nodes[s][2]
        depth = level
        for j, s in enumerate(slots):
            boxes[me][0::2, j], boxes[me][1::2, j] = nodes[s][0], nodes[s][1]
            if nodes[s][2] is None:
                faces.append(list(nodes[s][3]) + [-1] * (LEAF - len(nodes[s][3])))
                children[me][j] = -len(faces)
            else:
                children[me][j] = len(children)
                depth = max(depth, wide(s, level + 1))
        return depth

    depth = wide(0, 1)
    return np.concatenate(boxes).astype(np.float32), np.array(children), np.array(faces), depth


def _soup(n, seed=0, spread=0.05):
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-1, 1, (n, 1, 3))
    return (centres + spread * rng.normal(size=(n, 3, 3))).reshape(-1, 3), np.arange(3 * n).reshape(n, 3)


def _mesh(name):
    if name == "icosphere":
        tm = trimesh.creation.icosphere(subdivisions=3)
        return np.asarray(tm.vertices), np.asarray(tm.faces)
    if name == "gem":
        from importlib.resources import files
        tm = trimesh.load(str(files("scenes") / "meshes" / "gem.obj"), force="mesh")
        return np.asarray(tm.vertices), np.asarray(tm.faces)
    if name == "coincident":  # every centroid the same point: the median splits
        V, F = _soup(300, 3)
        return V - np.repeat(V.reshape(-1, 3, 3).mean(1), 3, axis=0), F
    if name == "sampled":     # a root above 2·SAMPLE: its SAH runs on a subsample
        return _soup(2 * SAMPLE + 777, 4, spread=0.02)
    n = {"five": 5, "under": MEDIAN_BELOW - 1, "at": MEDIAN_BELOW, "over": MEDIAN_BELOW + 1,
         "soup": 2000}[name]
    return _soup(n, n)


@pytest.mark.parametrize("name", ["icosphere", "gem", "coincident", "sampled", "five", "under",
                                  "at", "over", "soup"])
@pytest.mark.parametrize("sah", [True, False])
def test_levels_make_the_recursive_tree(name, sah):
    V, F = _mesh(name)
    boxes, children, faces, depth = _reference(V, F, sah)
    p = V[F]  # sah=False is the depth cap's rebuild: every split at the median
    a = W._arrays(W.levels.binary(p.min(1), p.max(1), sah), V, F)
    np.testing.assert_array_equal(a.faces, faces)
    np.testing.assert_array_equal(a.children, children)
    np.testing.assert_array_equal(a.boxes, boxes)
    assert a.depth == depth
