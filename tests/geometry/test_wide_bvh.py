"""spectral.geometry.wide_bvh: the 4-wide tree holds every triangle once, inside its boxes."""

import numpy as np
import pytest
import trimesh

from spectral.geometry import wide_bvh as W


def _soup(n, seed=0):
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-1, 1, (n, 1, 3))
    V = (centres + 0.05 * rng.normal(size=(n, 3, 3))).reshape(-1, 3)
    return V, np.arange(3 * n).reshape(n, 3)


def _walk(a: W.WideArrays, node: int, depth: int, seen: list, V, F):
    """Every child box contains the triangles below it; returns the subtree's depth."""
    box, kids = a.boxes[6 * node:6 * node + 6], a.children[node]
    deepest = depth
    for j in range(4):
        lo, hi = box[0::2, j], box[1::2, j]
        if np.all(lo == np.inf) and np.all(hi == -np.inf):
            continue  # an empty slot
        if kids[j] < 0:
            b = -kids[j] - 1
            lanes = a.faces[b][a.faces[b] >= 0]
            seen += lanes.tolist()
            pts = V[F[lanes]].reshape(-1, 3)
            stored = a.tris[9 * b:9 * b + 9, :len(lanes)]
            np.testing.assert_array_equal(stored.T.reshape(-1, 3, 3).reshape(-1, 3),
                                          pts.astype(np.float32))
        else:
            sub = []
            deepest = max(deepest, _walk(a, int(kids[j]), depth + 1, sub, V, F))
            seen += sub
            lanes = np.array(sub)
            pts = V[F[lanes]].reshape(-1, 3)
        assert np.all(pts.astype(np.float32) >= lo) and np.all(pts.astype(np.float32) <= hi)
    return deepest


@pytest.mark.parametrize("mesh", ["icosphere", "soup", "coincident", "one", "five"])
def test_every_triangle_once_inside_its_boxes(mesh):
    if mesh == "icosphere":
        tm = trimesh.creation.icosphere(subdivisions=3)
        V, F = np.asarray(tm.vertices), np.asarray(tm.faces)
    elif mesh == "soup":
        V, F = _soup(3000)
    elif mesh == "coincident":  # every centroid the same point: SAH has no split, the median does
        V, F = _soup(200)
        V = V - np.repeat(V.reshape(-1, 3, 3).mean(1), 3, axis=0)
    else:
        V, F = _soup(1 if mesh == "one" else 5)
    a = W.build(V, F)
    seen = []
    depth = _walk(a, 0, 1, seen, V, F)
    assert sorted(seen) == list(range(len(F)))
    assert depth == a.depth or (len(F) <= W.LEAF and depth == 1)
    assert np.all(a.faces[:, :1] >= 0)  # no empty block
    # a balanced-enough tree: within twice the depth of a perfect 4-wide tree of full leaves
    assert a.depth <= 2 * max(1, int(np.ceil(np.log(len(F) / W.LEAF) / np.log(4)))) + 2


def test_sah_tree_is_shallow_and_leaves_are_full_on_a_real_mesh():
    tm = trimesh.creation.icosphere(subdivisions=5)
    a = W.build(tm.vertices, tm.faces)
    assert (a.faces >= 0).mean() > 0.7      # lanes used
    assert a.depth <= 9                      # 20,480 triangles: a perfect tree has depth 7


def test_cache_returns_the_same_build():
    V, F = _soup(50)
    assert W.cached(V, F) is W.cached(V.copy(), F.copy())
    with pytest.raises(ValueError):
        W.build(V, np.zeros((0, 3), int))


def test_a_tree_too_deep_for_the_stack_is_rebuilt_balanced():
    # triangles at geometrically shrinking scales: SAH peels them off one by one (a deep
    # chain); the median rebuild is balanced
    k = np.arange(400)
    s = 0.7 ** k
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    V = (tri[None] * s[:, None, None] + np.c_[s, s, s][:, None, :]).reshape(-1, 3)
    F = np.arange(len(V)).reshape(-1, 3)
    deep = W.build(V, F)
    capped = W.build(V, F, max_depth=6)
    assert deep.depth > 6 >= capped.depth
    seen = []
    _walk(capped, 0, 1, seen, V, F)
    assert sorted(seen) == list(range(len(F)))


def test_large_meshes_are_kept_on_disk_and_a_bad_file_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv(W.CACHE_ENV, str(tmp_path))
    monkeypatch.setattr(W, "DISK_FROM", 10)
    monkeypatch.setattr(W, "_CACHE", {})
    V, F = _soup(200, seed=7)
    first = W.cached(V, F)
    files = list((tmp_path / "bvh").glob("*.npz"))
    assert len(files) == 1 and not list((tmp_path / "bvh").glob(".*tmp"))
    monkeypatch.setattr(W, "_CACHE", {})
    again = W.cached(V, F)                      # from the file
    for name in ("boxes", "children", "tris", "faces"):
        np.testing.assert_array_equal(getattr(again, name), getattr(first, name))
    files[0].write_bytes(b"not a tree")         # an interrupted or foreign file
    monkeypatch.setattr(W, "_CACHE", {})
    np.testing.assert_array_equal(W.cached(V, F).faces, first.faces)


def test_an_unwritable_cache_is_skipped(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv(W.CACHE_ENV, str(blocker))   # a file where the folder should be
    monkeypatch.setattr(W, "DISK_FROM", 10)
    monkeypatch.setattr(W, "_CACHE", {})
    V, F = _soup(50, seed=8)
    assert W.cached(V, F).faces.size > 0
