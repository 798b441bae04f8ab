"""kernels.wide_bvh: closest and any hits on the 4-wide BVH against brute force in float64,
against wp.mesh_query_ray, and watertight where triangles meet."""

import numpy as np
import pytest
import trimesh
import warp as wp

from kernels.probes import probe_leaf_hits, probe_mesh_query, probe_node_entry, probe_wide_rays
from kernels.bvh_lanes import mat34f
from spectral.device.meshes import wide_bvh_struct


def _brute(V, F, o, d):
    """Closest hit of each ray over all triangles, Möller–Trumbore in float64 (inclusive
    edges): (t, face), t = inf on a miss."""
    p0, p1, p2 = (V[F[:, k]][None] for k in range(3))
    e1, e2 = p1 - p0, p2 - p0
    D = d[:, None]
    pv = np.cross(D, e2)
    det = (e1 * pv).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        tv = o[:, None] - p0
        u = (tv * pv).sum(-1) / det
        q = np.cross(tv, e1)
        v = (D * q).sum(-1) / det
        t = (e2 * q).sum(-1) / det
    ok = (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9) & (det != 0)
    t = np.where(ok, t, np.inf)
    return t.min(1), t.argmin(1)


def _run(device, V, F, o, d, tmax=1e6):
    bvh = wide_bvh_struct(V.astype(np.float32), F.astype(np.int32).reshape(-1), device)
    n = len(o)
    out = [wp.zeros(n, dtype=float, device=device), wp.zeros(n, dtype=int, device=device),
           wp.zeros(n, dtype=wp.vec2, device=device), wp.zeros(n, dtype=wp.vec3, device=device),
           wp.zeros(n, dtype=int, device=device)]
    wp.launch(probe_wide_rays, dim=n, device=device,
              inputs=[bvh, wp.array(o.astype(np.float32), dtype=wp.vec3, device=device),
                      wp.array(d.astype(np.float32), dtype=wp.vec3, device=device),
                      float(tmax)] + out)
    return [a.numpy() for a in out]


def _rays(n, seed, radius=3.0):
    rng = np.random.default_rng(seed)
    o = rng.normal(size=(n, 3))
    o *= radius / np.linalg.norm(o, axis=1, keepdims=True)
    d = rng.uniform(-1, 1, (n, 3)) - o
    return o, d / np.linalg.norm(d, axis=1, keepdims=True)


def test_closest_hits_match_brute_force_on_a_triangle_soup(device):
    rng = np.random.default_rng(3)
    n_tri = 600
    V = (rng.uniform(-1, 1, (n_tri, 1, 3)) + 0.15 * rng.normal(size=(n_tri, 3, 3))).reshape(-1, 3)
    F = np.arange(3 * n_tri).reshape(-1, 3)
    o, d = _rays(4000, 4)
    t, face, uv, normal, blocked = _run(device, V, F, o, d)
    t_ref, f_ref = _brute(V, F, o, d)
    hit = np.isfinite(t_ref)
    assert 0.5 < hit.mean() < 1.0
    # the same rays hit (a ray grazing an edge may go either way in float32: a handful)
    assert np.count_nonzero((t > 0) != hit) <= 4
    both = hit & (t > 0)
    np.testing.assert_allclose(t[both], t_ref[both], rtol=2e-5)
    assert np.mean(face[both] == f_ref[both]) > 0.998
    # barycentrics put the hit point on the ray; the normal is the face's
    p = V[F[face[both]]]
    w = np.stack([uv[both, 0], uv[both, 1], 1 - uv[both].sum(1)], 1)
    np.testing.assert_allclose((w[:, :, None] * p).sum(1), o[both] + t[both, None] * d[both],
                               atol=2e-5)
    assert w.min() > -1e-5
    ng = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    np.testing.assert_allclose(normal[both], ng / np.linalg.norm(ng, axis=1, keepdims=True),
                               atol=1e-5)
    np.testing.assert_array_equal(blocked.astype(bool), t > 0)


def test_tmax_and_any_hit(device):
    V, F = (np.asarray(a) for a in (trimesh.creation.icosphere(2).vertices,
                                    trimesh.creation.icosphere(2).faces))
    o, d = _rays(2000, 5)
    t_ref, _ = _brute(V, F, o, d)
    for tmax in (2.5, 3.0, 4.0):
        t, _, _, _, blocked = _run(device, V, F, o, d, tmax)
        clear = np.abs(t_ref - tmax) > 1e-4
        np.testing.assert_array_equal((t > 0)[clear], (t_ref < tmax)[clear])
        np.testing.assert_array_equal(blocked.astype(bool)[clear], (t_ref < tmax)[clear])


def test_agrees_with_warp_mesh_query(device):
    tm = trimesh.creation.icosphere(subdivisions=4)
    V, F = np.asarray(tm.vertices), np.asarray(tm.faces)
    o, d = _rays(20000, 6)
    t, face, _, _, blocked = _run(device, V, F, o, d)
    mesh = wp.Mesh(points=wp.array(V.astype(np.float32), dtype=wp.vec3, device=device),
                   indices=wp.array(F.astype(np.int32).reshape(-1), dtype=int, device=device))
    n = len(o)
    out = [wp.zeros(n, dtype=float, device=device), wp.zeros(n, dtype=int, device=device),
           wp.zeros(n, dtype=int, device=device)]
    wp.launch(probe_mesh_query, dim=n, device=device,
              inputs=[mesh.id, wp.array(o.astype(np.float32), dtype=wp.vec3, device=device),
                      wp.array(d.astype(np.float32), dtype=wp.vec3, device=device), 1e6] + out)
    tw, fw, bw = (a.numpy() for a in out)
    assert np.count_nonzero((t > 0) != (tw > 0)) <= 2
    both = (t > 0) & (tw > 0)
    np.testing.assert_allclose(t[both], tw[both], rtol=1e-5)
    assert np.mean(face == fw) > 0.9995
    np.testing.assert_array_equal(blocked, bw)


def test_watertight_at_vertices_and_edges(device):
    """Rays from inside a closed mesh aimed exactly at its vertices and edge midpoints (where
    two to six triangles meet) all hit: none slips through a crack."""
    tm = trimesh.creation.icosphere(subdivisions=3)
    V, F = np.asarray(tm.vertices), np.asarray(tm.faces)
    targets = np.concatenate([V, V[tm.edges_unique].mean(1)])
    origins = np.zeros_like(targets) + np.array([0.01, -0.02, 0.03])
    d = targets - origins
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t, face, _, _, blocked = _run(device, V, F, origins, d)
    assert np.all(t > 0) and np.all(face >= 0) and np.all(blocked == 1)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_axis_aligned_rays_on_a_box(device, axis):
    """Directions with zero components (infinite reciprocals) and rays along box faces."""
    box = trimesh.creation.box(extents=(2, 2, 2))
    V, F = np.asarray(box.vertices), np.asarray(box.faces)
    g = np.linspace(-1.2, 1.2, 13)
    a, b = np.meshgrid(g, g)
    o = np.zeros((a.size, 3))
    o[:, (axis + 1) % 3], o[:, (axis + 2) % 3] = a.ravel(), b.ravel()
    o[:, axis] = -5.0
    d = np.zeros_like(o)
    d[:, axis] = 1.0
    t, _, _, _, _ = _run(device, V, F, o, d)
    inside = (np.abs(a.ravel()) < 1 - 1e-9) & (np.abs(b.ravel()) < 1 - 1e-9)
    outside = (np.abs(a.ravel()) > 1 + 1e-9) | (np.abs(b.ravel()) > 1 + 1e-9)
    np.testing.assert_allclose(t[inside], 4.0, rtol=1e-6)
    assert np.all(t[outside] < 0)


def _node_rows(lo, hi):
    """Nodes' rows as the builder lays them out: lo_x, hi_x, lo_y, hi_y, lo_z, hi_z, each
    over the four children (lo, hi: (nodes, 4 children, 3))."""
    rows = np.stack([b[..., axis] for axis in range(3) for b in (lo, hi)], axis=1)
    return rows.reshape(-1, 4).astype(np.float32)


def test_node_entry_is_the_slab_test_in_both_codes(device):
    """The slab test of one ray against a node's four boxes: the SSE lanes an x86 CPU runs
    and the one-lane code of CUDA and other CPUs give the same bits as the test written
    out in float32 numpy; an entered box holds the ray's point at its entry distance, and a
    box the segment [0, tmax] crosses is never missed."""
    rng = np.random.default_rng(7)
    nodes, n = 64, 4000
    c = rng.uniform(-2, 2, (nodes, 4, 3))
    h = rng.uniform(0.05, 1.0, (nodes, 4, 3))
    lo, hi = c - h, c + h
    lo[:, 3], hi[:, 3] = np.inf, -np.inf                 # an empty slot in every node
    node = rng.integers(0, nodes, n)
    o = rng.uniform(-3, 3, (n, 3)).astype(np.float32)
    o[::7, 1] = lo[node[::7], 0, 1]                      # origins on a box's face
    d = rng.normal(size=(n, 3))
    aim = rng.integers(0, 3, n)                          # half the rays aimed at a child
    d[::2] = (c[node, aim] - o)[::2]
    d[::5, 0] = 0.0                                      # rays parallel to a face
    d[::11, 2] = -0.0
    d = (d / np.linalg.norm(d, axis=1, keepdims=True)).astype(np.float32)
    with np.errstate(divide="ignore"):                   # wide_bvh.safe_inverse
        inv = (np.float32(1) / np.where(np.abs(d) < 1e-20, np.copysign(
            np.float32(1e-20), np.where(d < 0, -1.0, 1.0)), d)).astype(np.float32)
    tmax = rng.choice([np.float32(1e6), np.float32(2.0)], n).astype(np.float32)
    rows = _node_rows(lo, hi)
    args = [wp.array(rows, dtype=wp.vec4f, device=device),
            wp.array(node.astype(np.int32), dtype=int, device=device),
            wp.array(o, dtype=wp.vec3f, device=device), wp.array(inv, dtype=wp.vec3f,
                                                                   device=device),
            wp.array(tmax, dtype=wp.float32, device=device)]
    lanes = wp.zeros(n, dtype=wp.vec4f, device=device)
    one = wp.zeros(n, dtype=wp.vec4f, device=device)
    wp.launch(probe_node_entry, dim=n, inputs=args + [lanes, one], device=device)
    lanes, one = lanes.numpy(), one.numpy()

    # the test written out, in float32
    r = rows.reshape(nodes, 6, 4)[node]                  # (n, 6 rows, 4 children)
    flip = (inv < 0).astype(int)
    ax = np.arange(n)
    near = np.stack([r[ax, 2 * a + flip[:, a]] for a in range(3)], 1)
    far = np.stack([r[ax, 2 * a + 1 - flip[:, a]] for a in range(3)], 1)
    with np.errstate(invalid="ignore"):
        tn_a = (near - o[:, :, None]) * inv[:, :, None]
        tf_a = (far - o[:, :, None]) * inv[:, :, None]
    tn = np.maximum(np.maximum(tn_a[:, 0], tn_a[:, 1]), np.maximum(tn_a[:, 2], np.float32(0)))
    tf = np.minimum(np.minimum(tf_a[:, 0], tf_a[:, 1]),
                    np.minimum(tf_a[:, 2], tmax[:, None])) * np.float32(1.0000004)
    want = np.where(tn <= tf, tn, np.float32(3.4e38)).astype(np.float32)
    # equal values (SSE's min and max may give +0 where Warp's give −0: entry distances are
    # only compared, never used, so the traversal is the same)
    assert np.array_equal(lanes, want) and np.array_equal(one, want)
    assert (lanes[:, 3] == np.float32(3.4e38)).all()     # the empty slot is never entered

    # geometry, in float64: the entry point lies in the box (to float32 rounding) ...
    entered = lanes < 1e38
    assert entered.mean() > 0.05
    k, j = np.nonzero(entered)
    p = o[k].astype(float) + lanes[k, j, None].astype(float) * d[k].astype(float)
    tol = 1e-4 * (1 + np.abs(p))
    box_lo, box_hi = lo[node[k], j], hi[node[k], j]
    assert ((p >= box_lo - tol) & (p <= box_hi + tol)).all()
    # ... and a box the segment passes through well inside is entered
    ts = np.linspace(0.0, 1.0, 257)[None, :, None] * np.minimum(tmax, 12.0)[:, None, None]
    pts = o[:, None, :].astype(float) + ts * d[:, None, :].astype(float)     # (n, 257, 3)
    for j in range(3):
        b_lo, b_hi = lo[node, j][:, None], hi[node, j][:, None]
        inside = ((pts > b_lo + 1e-3) & (pts < b_hi - 1e-3)).all(-1).any(-1)
        assert entered[inside, j].all()


def _woop(o, d):
    """The sheared ray of kernels.wide_bvh.woop_ray in float32: axes (kx, ky, kz), the
    origin's permuted components and the shear (sx, sy, sz)."""
    a = np.abs(d)
    kz = np.where(a[:, 1] > a[:, 0], 1, 0)
    kz = np.where(a[:, 2] > a[np.arange(len(d)), kz], 2, kz)
    kx, ky = (kz + 1) % 3, (kz + 2) % 3
    neg = d[np.arange(len(d)), kz] < 0
    kx, ky = np.where(neg, ky, kx), np.where(neg, kx, ky)
    k = np.stack([kx, ky, kz], 1)
    pick = lambda v: np.take_along_axis(v, k, 1)
    dk = pick(d)
    s = np.stack([dk[:, 0] / dk[:, 2], dk[:, 1] / dk[:, 2], np.float32(1) / dk[:, 2]], 1)
    return k, pick(o), s.astype(np.float32)


def test_leaf_hits_is_woops_test_in_both_codes(device):
    """The watertight test of a ray against a leaf block's four triangles: the SSE lanes of
    an x86 CPU and the one-lane code of CUDA and other CPUs give the bits of the test written
    out in float32 numpy (t, and the barycentric weights of the lanes hit), empty lanes are
    never hit, and a hit's barycentric point is the ray's point at t."""
    rng = np.random.default_rng(11)
    blocks, n = 48, 3000
    tri = rng.uniform(-1, 1, (blocks, 4, 3, 3)).astype(np.float32)   # block, lane, vertex, xyz
    tri[::5, 3] = 0.0                                                  # empty lanes
    tris = tri.transpose(0, 2, 3, 1).reshape(-1, 4)                    # the builder's rows
    block = rng.integers(0, blocks, n)
    o = rng.uniform(-2, 2, (n, 3)).astype(np.float32)
    target = tri[block, rng.integers(0, 4, n)].mean(1) + rng.normal(0, 0.3, (n, 3))
    d = (target - o) / np.linalg.norm(target - o, axis=1, keepdims=True)
    d = d.astype(np.float32)
    k, ok, s = _woop(o, d)
    args = [wp.array(tris, dtype=wp.vec4f, device=device),
            wp.array(block.astype(np.int32), dtype=int, device=device),
            wp.array(k.astype(np.int32), dtype=wp.vec3i, device=device),
            wp.array(ok, dtype=wp.vec3f, device=device), wp.array(s, dtype=wp.vec3f,
                                                                   device=device)]
    lanes = wp.zeros(n, dtype=mat34f, device=device)
    one = wp.zeros(n, dtype=mat34f, device=device)
    wp.launch(probe_leaf_hits, dim=n, inputs=args + [lanes, one], device=device)
    lanes, one = lanes.numpy(), one.numpy()

    # the test written out in float32, one operation at a time as the kernels do it
    v = tri[block]                                                     # (n, lane, vertex, xyz)
    pick = lambda axis: np.take_along_axis(v, k[:, None, None, axis:axis + 1], 3)[..., 0]
    a = [pick(j) - ok[:, None, None, j] for j in range(3)]             # x, y, z: (n, lane, vertex)
    for j in range(2):
        a[j] = a[j] - s[:, None, None, j] * a[2]
    (ax, bx, cx), (ay, by, cy), (az, bz, cz) = (np.moveaxis(x, 2, 0) for x in a)
    u, vv, w = cx * by - cy * bx, ax * cy - ay * cx, bx * ay - by * ax
    det = (u + vv) + w
    sz = s[:, 2:3]
    tt = (u * (sz * az) + vv * (sz * bz)) + w * (sz * cz)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.float32(1) / det
        t = tt * inv
    lo, hi = np.minimum(np.minimum(u, vv), w), np.maximum(np.maximum(u, vv), w)
    with np.errstate(invalid="ignore"):
        t = np.where((lo < 0) & (hi > 0), np.float32(3.4e38), np.where(t > 0, t, 3.4e38))
    t = t.astype(np.float32)
    hit = t < 1e38
    assert 0.1 < hit.mean() < 0.8 and not hit[block % 5 == 0, 3].any()
    for got in (lanes, one):
        assert np.array_equal(got[:, 0].view(np.uint32), t.view(np.uint32))
        for row, want in ((1, u * inv), (2, vv * inv)):
            assert np.array_equal(got[:, row][hit].view(np.uint32),
                                  want.astype(np.float32)[hit].view(np.uint32))
    # a hit's barycentric point is the ray's point at t (float64, to float32 rounding)
    w0, w1 = lanes[:, 1].astype(float), lanes[:, 2].astype(float)
    q = (w0[..., None] * v[:, :, 0] + w1[..., None] * v[:, :, 1]
         + (1 - w0 - w1)[..., None] * v[:, :, 2])
    ray = o[:, None].astype(float) + lanes[:, 0, :, None].astype(float) * d[:, None]
    assert np.abs(q - ray)[hit].max() < 1e-4
