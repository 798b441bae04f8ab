"""The rasterizer: flat / Gouraud / Phong, fill rule, z-buffer, clipping, determinism, CLI.

Behaviour and physics only: every expectation is computed here independently (numpy
reflection model, ray casting, point-in-polygon tests), never read from recorded images.
"""

import subprocess
import sys

import numpy as np
import pytest

from spectral.geometry import meshes as M
from spectral.geometry.camera import camera_frame, primary_ray, project
from spectral.errors import UserError
from spectral.scene import Camera

MAT = dict(ka=0.1, kd=0.7, ks=0.5, p=8.0, rgb=(0.9, 0.6, 0.3))


@pytest.fixture(scope="module")
def R():
    """The raster package, with the kernels compiled once for the whole file."""
    import spectral.raster as package

    package.raster(M.icosphere(0), size=(8, 8), threads=1)
    return package


def pixel_camera(w: int, h: int) -> Camera:
    """Orthographic camera looking down −z at the rectangle [0, w] × [0, h]: pixel (i, j) (row
    j from the top) has its centre at world (i + 0.5, h − j − 0.5)."""
    return Camera(type="orthographic", eye=(w / 2, h / 2, 100.0), look_at=(w / 2, h / 2, 0.0),
                  up=(0.0, 1.0, 0.0), height_m=float(h))


def draw(R, mesh, *, camera, size, shading="phong", lights=None, threads=1, **kw):
    mat = R.RasterMaterial(**MAT)
    geom = R.geometry_from_meshes([(mesh, mat, True)], kw.pop("weighting", "equal"))
    lights = lights or [R.RasterLight((40.0, 70.0, 90.0), (1.0, 1.0, 1.0))]
    return R.raster(geom, shading=shading, size=size, camera=camera, lights=lights,
                    threads=threads, ambient=1.0, **kw)


def model_numpy(p, n, v, light_pos, light_rgb, ka, kd, ks, p_exp, rgb, ambient=1.0):
    """Eq. (4) in RGB, written plainly: Ia·Ka·C + I·(Kd·C·cos θ + Ks·cos^p α)."""
    l = light_pos - p
    l = l / np.linalg.norm(l, axis=-1, keepdims=True)
    ndl = np.sum(n * l, -1, keepdims=True)
    r = 2 * ndl * n - l
    cos_a = np.clip(np.sum(r * v, -1, keepdims=True), 0.0, 1.0)
    spec = np.where(ndl > 0, cos_a ** p_exp, 0.0)
    c = np.asarray(rgb)
    return ambient * ka * c + np.asarray(light_rgb) * (kd * c * np.maximum(ndl, 0) + ks * spec)


def height_field(n=5, step=16, origin=8, amp=5.0):
    """A (n×n)-vertex bumpy grid with its vertices at pixel centres of pixel_camera."""
    k = np.arange(n)
    gx, gy = np.meshgrid(origin + step * k + 0.5, origin + step * k + 0.5, indexing="xy")
    rng = np.random.default_rng(3)
    gz = amp * rng.standard_normal(gx.shape)
    v = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], 1)
    f = []
    for r in range(n - 1):
        for c in range(n - 1):
            a, b, d, e = r * n + c, r * n + c + 1, (r + 1) * n + c, (r + 1) * n + c + 1
            f += [(a, b, e), (a, e, d)]        # counter-clockwise seen from +z
    return M.MeshData(v, np.array(f, np.int32))


# --------------------------------------------------------------------------- shading modes

def test_flat_one_colour_per_face(R):
    cam = Camera(eye=(0.3, 0.8, 3.0), look_at=(0, 0, 0), fov_deg=45)
    res = draw(R, M.icosphere(2), camera=cam, size=(96, 96), shading="flat")
    ids = res.face_id
    assert len(np.unique(ids[ids >= 0])) > 100
    img = res.image.reshape(-1, 3)
    order = np.argsort(ids.ravel(), kind="stable")
    sid, simg = ids.ravel()[order], img[order]
    starts = np.flatnonzero(np.diff(sid) != 0) + 1
    for chunk_ids, chunk in zip(np.split(sid, starts), np.split(simg, starts)):
        if chunk_ids[0] >= 0:
            assert np.all(chunk == chunk[0]), f"face {chunk_ids[0]} has several colours"


def test_gouraud_vertex_pixels_have_vertex_intensity(R):
    w = h = 80
    mesh = height_field()
    light = np.array([60.0, 70.0, 60.0])
    res = draw(R, mesh, camera=pixel_camera(w, h), size=(w, h), shading="gouraud",
               lights=[R.RasterLight(tuple(light))])
    n = M.vertex_normals(mesh.vertices, mesh.faces, "equal")
    expect = model_numpy(mesh.vertices, n, np.array([0.0, 0.0, 1.0]), light, (1, 1, 1),
                         MAT["ka"], MAT["kd"], MAT["ks"], MAT["p"], MAT["rgb"])
    i = np.round(mesh.vertices[:, 0] - 0.5).astype(int)
    j = np.round(h - mesh.vertices[:, 1] - 0.5).astype(int)
    covered = res.face_id[j, i] >= 0
    assert covered.sum() >= 16                      # every interior vertex at least
    np.testing.assert_allclose(res.image[j, i][covered], expect[covered], rtol=2e-6, atol=2e-7)


def test_gouraud_is_linear_along_scanlines(R):
    """Eq. (7)–(8): inside one triangle the intensity is linear in X along a scanline, so its
    second differences vanish (to float precision); across edges it kinks."""
    w = h = 80
    res = draw(R, height_field(), camera=pixel_camera(w, h), size=(w, h), shading="gouraud",
               lights=[R.RasterLight((60.0, 70.0, 60.0))])
    img, ids = res.image.astype(np.float64), res.face_id
    same = (ids[:, :-2] == ids[:, 1:-1]) & (ids[:, 1:-1] == ids[:, 2:]) & (ids[:, 1:-1] >= 0)
    d2 = img[:, :-2] - 2 * img[:, 1:-1] + img[:, 2:]
    assert same.sum() > 2000
    assert np.abs(d2[same]).max() < 1e-5
    kinks = (ids[:, :-2] != ids[:, 2:]) & (ids[:, :-2] >= 0) & (ids[:, 2:] >= 0)
    assert np.abs(d2[kinks]).max() > 1e-3          # the Mach-band kinks at edges exist


def test_phong_normals_are_unit(R):
    cam = Camera(eye=(0.3, 0.8, 3.0), look_at=(0, 0, 0), fov_deg=45)
    for persp in (False, True):
        res = draw(R, M.icosphere(1), camera=cam, size=(64, 64), shading="phong",
                   perspective_correct=persp)
        n = res.normal[res.face_id >= 0]
        assert len(n) > 500
        np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-6)


def _ray_cast(mesh, frame):
    """Closest hit of each pixel's primary ray (numpy Möller–Trumbore, all triangles)."""
    w, h = frame.width, frame.height
    js, is_ = np.mgrid[0:h, 0:w]
    d = np.stack([primary_ray(frame, i + 0.5, j + 0.5)[1]
                  for i, j in zip(is_.ravel(), js.ravel())])
    o = frame.eye
    tri = mesh.vertices[mesh.faces]
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    best = np.full(len(d), np.inf)
    face = np.full(len(d), -1)
    bu, bv = np.zeros(len(d)), np.zeros(len(d))
    for s in range(0, len(d), 256):
        dd = d[s:s + 256, None, :]
        p = np.cross(dd, e2[None])
        det = np.sum(e1[None] * p, -1)
        inv = 1.0 / np.where(np.abs(det) < 1e-14, np.nan, det)
        tv = o - tri[None, :, 0]
        u = np.sum(tv * p, -1) * inv
        q = np.cross(tv, e1[None])
        v = np.sum(dd * q, -1) * inv
        t = np.sum(e2[None] * q, -1) * inv
        ok = (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9)
        t = np.where(ok, t, np.inf)
        k = np.argmin(t, 1)
        rows = np.arange(len(k))
        best[s:s + 256], face[s:s + 256] = t[rows, k], np.where(np.isfinite(t[rows, k]), k, -1)
        bu[s:s + 256], bv[s:s + 256] = u[rows, k], v[rows, k]
    return o + d * best[:, None], face, bu, bv, d


@pytest.mark.parametrize("eq5", [False, True])
def test_phong_matches_numpy_reference(R, eq5):
    """Phong raster vs. a numpy ray cast of the same mesh, same lights, interpolated vertex
    normals and eq. (4) per pixel (eq. (5) with its 1/(R + k), R from the eye, and two
    coloured lights in the second case): PSNR >= 40 dB."""
    mesh = M.icosphere(3)
    size = 96
    cam = Camera(eye=(0.4, 0.9, 3.2), look_at=(0, 0, 0), fov_deg=40)
    lights = [(np.array([2.5, 3.0, 4.0]), np.array([1.0, 1.0, 1.0]))]
    if eq5:
        lights = [(np.array([2.5, 3.0, 4.0]), np.array([3.0, 2.2, 1.5])),
                  (np.array([-3.0, 0.5, 2.0]), np.array([0.4, 0.9, 2.5]))]
    res = draw(R, mesh, camera=cam, size=(size, size), shading="phong",
               perspective_correct=True, distance_term=eq5, atten_k=0.5,
               lights=[R.RasterLight(tuple(p), tuple(c)) for p, c in lights])
    frame = camera_frame(cam, size, size)
    hit, face, u, v, d = _ray_cast(mesh, frame)
    vn = M.vertex_normals(mesh.vertices, mesh.faces, "equal")
    ok = face >= 0
    f = mesh.faces[face[ok]]
    n = (1 - u[ok] - v[ok])[:, None] * vn[f[:, 0]] + u[ok, None] * vn[f[:, 1]] \
        + v[ok, None] * vn[f[:, 2]]
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    ref = np.zeros((size * size, 3))
    falloff = 1.0 / (np.linalg.norm(hit[ok] - frame.eye, axis=1, keepdims=True) + 0.5) \
        if eq5 else 1.0
    ambient = MAT["ka"] * np.asarray(MAT["rgb"])
    ref[ok] = ambient + sum((model_numpy(hit[ok], n, -d[ok], p, c, MAT["ka"], MAT["kd"],
                                         MAT["ks"], MAT["p"], MAT["rgb"]) - ambient) * falloff
                            for p, c in lights)
    ref = np.clip(ref.reshape(size, size, 3), 0, 1)
    img = np.clip(res.image, 0, 1)
    mse = np.mean((img - ref) ** 2)
    psnr = 10 * np.log10(1.0 / mse)
    assert ok.sum() > 2000
    assert psnr >= 40.0, f"PSNR {psnr:.1f} dB"
    print(f"Phong raster vs numpy ray cast: PSNR {psnr:.1f} dB")


# --------------------------------------------------------------------------- rasterizer

@pytest.mark.parametrize("near", [None, 2.3])
def test_closed_mesh_has_no_cracks(R, near):
    """No background inside the silhouette; with the near plane cutting the sphere open, the
    inside shows through the hole, still without a crack between the clipped pieces."""
    mesh = M.icosphere(3)
    cam = Camera(eye=(0.7, 0.5, 2.6), look_at=(0, 0, 0), fov_deg=50)
    size = 128
    res = draw(R, mesh, camera=cam, size=(size, size), shading="flat", near=near, far=10.0)
    assert (res.timings["clipped_pieces"] > 0) == (near is not None)
    frame = camera_frame(cam, size, size)
    p2 = project(frame, mesh.vertices)[mesh.faces]          # (F, 3, 2) pixel coordinates
    js, is_ = np.mgrid[0:size, 0:size]
    c = np.stack([is_.ravel() + 0.5, js.ravel() + 0.5], 1)
    inside = np.zeros(len(c), bool)
    for a, b, cc in zip(p2[:, 0], p2[:, 1], p2[:, 2]):
        lo, hi = np.minimum(np.minimum(a, b), cc), np.maximum(np.maximum(a, b), cc)
        sel = np.all((c >= lo) & (c <= hi), 1)
        if not sel.any():
            continue
        q = c[sel]
        e = [(y1 - y0) * (q[:, 0] - x0) - (x1 - x0) * (q[:, 1] - y0)
             for (x0, y0), (x1, y1) in ((a, b), (b, cc), (cc, a))]
        e = np.stack(e, 1)
        inside[np.flatnonzero(sel)] |= np.all(e >= 0, 1) | np.all(e <= 0, 1)
    ref = inside.reshape(size, size)
    interior = ref.copy()
    for axis in (0, 1):
        for s in (1, -1):
            interior &= np.roll(ref, s, axis)
    covered = res.face_id >= 0
    assert interior.sum() > 3000
    assert not np.any(interior & ~covered), "background pixels inside the silhouette"
    grown = ref.copy()
    for axis in (0, 1):
        for s in (1, -1):
            grown |= np.roll(ref, s, axis)
    assert not np.any(covered & ~grown)


def _fan():
    """Triangles around a centre at a pixel centre; some edges run through pixel centres
    (horizontal, vertical, diagonal), others do not."""
    centre = (32.5, 32.5)
    ring = [(8.5, 32.5), (12.3, 10.7), (32.5, 6.5), (56.5, 8.5), (57.2, 33.9), (56.5, 56.5),
            (32.5, 58.5), (9.8, 55.1)]
    v = np.array([(*centre, 0.0)] + [(x, y, 0.0) for x, y in ring])
    k = len(ring)
    f = np.array([(0, 1 + (i + 1) % k, 1 + i) for i in range(k)], np.int32)
    f = f[:, [0, 2, 1]]                               # counter-clockwise seen from +z
    return M.MeshData(v, f)


def test_shared_edges_no_gap_no_double_draw(R):
    w = h = 64
    fan = _fan()
    cam = pixel_camera(w, h)
    full = draw(R, fan, camera=cam, size=(w, h), shading="flat")
    masks = []
    for i in range(fan.n_faces):
        one = M.MeshData(fan.vertices, fan.faces[i:i + 1])
        masks.append(draw(R, one, camera=cam, size=(w, h), shading="flat").face_id >= 0)
    masks = np.array(masks)
    assert masks.sum(0).max() == 1, "a pixel drawn by two triangles sharing an edge"
    union = masks.any(0)
    assert masks.sum() == union.sum() == (full.face_id >= 0).sum()
    for i, m in enumerate(masks):
        assert np.all(full.face_id[m] == i)
    # no gap: centres exactly on the shared horizontal, vertical and diagonal edges are drawn
    # (pixel (i, j) has its centre at (i + 0.5, 63.5 − j))
    assert union[31, 9:32].all() and union[32:57, 32].all() and union[31, 32]
    assert all(union[63 - k, k] for k in range(33, 56))


def test_intersecting_triangles_nearer_wins_each_side(R):
    w = h = 64
    v = np.array([[8.3, 8.1, 0.0], [56.2, 8.4, 0.0], [32.1, 56.3, 0.0],
                  [8.7, 12.2, 0.5 * (8.7 - 32.0)], [55.9, 12.5, 0.5 * (55.9 - 32.0)],
                  [31.9, 52.8, 0.5 * (31.9 - 32.0)]])
    mesh = M.MeshData(v, np.array([[0, 1, 2], [3, 4, 5]], np.int32))
    res = draw(R, mesh, camera=pixel_camera(w, h), size=(w, h), shading="flat")
    both = []
    for i in range(2):
        one = M.MeshData(v, mesh.faces[i:i + 1])
        both.append(draw(R, one, camera=pixel_camera(w, h), size=(w, h)).face_id >= 0)
    overlap = both[0] & both[1]
    x = np.arange(w)[None, :] + 0.5 + np.zeros((h, 1))
    left, right = overlap & (x < 31.0), overlap & (x > 33.0)
    assert left.sum() > 100 and right.sum() > 100
    assert np.all(res.face_id[left] == 0)              # the flat triangle is nearer there
    assert np.all(res.face_id[right] == 1)             # the tilted one rises above it
    d = res.depth
    assert np.all(np.isfinite(d[res.face_id >= 0])) and np.all(np.isinf(d[res.face_id < 0]))


def _clip_near(poly, near):
    """Sutherland–Hodgman in view space against depth >= near (camera looks down −z)."""
    out = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        da, db = -a[2] - near, -b[2] - near
        if da >= 0:
            out.append(a)
        if (da >= 0) != (db >= 0):
            out.append(a + (b - a) * da / (da - db))
    return np.array(out)


def test_triangle_crossing_near_plane(R):
    size, near = 96, 0.5
    cam = Camera(eye=(0, 0, 0), look_at=(0, 0, -1), up=(0, 1, 0), fov_deg=60)
    tri = np.array([[-2.0, -1.0, -4.0], [2.0, -1.2, -4.5], [0.3, 1.5, 2.0]])   # C behind
    mesh = M.MeshData(tri, np.array([[0, 1, 2]], np.int32))
    res = draw(R, mesh, camera=cam, size=(size, size), shading="phong", near=near, far=50.0)
    assert np.all(np.isfinite(res.image)) and res.timings["clipped_pieces"] >= 1
    frame = camera_frame(cam, size, size)
    poly = project(frame, _clip_near(tri, near))            # convex, in pixels
    js, is_ = np.mgrid[0:size, 0:size]
    c = np.stack([is_.ravel() + 0.5, js.ravel() + 0.5], 1)
    e = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        t = b - a
        e.append((t[0] * (c[:, 1] - a[1]) - t[1] * (c[:, 0] - a[0])) / np.linalg.norm(t))
    e = np.stack(e, 1)
    inside = np.all(e > 0, 1) | np.all(e < 0, 1)
    clear = np.min(np.abs(e), 1) > 0.02                      # away from the edges
    covered = (res.face_id >= 0).ravel()
    assert inside.sum() > 1000
    assert np.array_equal(covered[clear], inside[clear])
    # the depth is the plane's, pixel by pixel
    n = np.cross(tri[1] - tri[0], tri[2] - tri[0])
    dirs = np.stack([primary_ray(frame, *p)[1] for p in c[covered]])
    t = (tri[0] @ n) / (dirs @ n)
    depth = t * (dirs @ frame.forward)
    np.testing.assert_allclose(res.depth.ravel()[covered], depth, rtol=2e-3)


def test_camera_inside_closed_box_sees_walls_everywhere(R):
    box = M.box((6.0, 6.0, 6.0))
    cam = Camera(eye=(0.5, 0.2, 0.3), look_at=(2.0, 0.0, -1.0), fov_deg=90)
    res = draw(R, box, camera=cam, size=(64, 48), shading="flat", near=0.05, far=20.0)
    assert np.all(res.face_id >= 0), "a hole where clipped walls should be"
    assert res.timings["clipped_pieces"] > 0
    assert np.all(np.isfinite(res.image))


def test_backface_culling_and_two_sided_shading(R):
    cam = Camera(eye=(0.3, 0.8, 3.0), look_at=(0, 0, 0), fov_deg=45)
    sphere = M.icosphere(2)
    a = draw(R, sphere, camera=cam, size=(64, 64), shading="phong")
    b = draw(R, sphere, camera=cam, size=(64, 64), shading="phong", cull_backfaces=True)
    np.testing.assert_array_equal(a.image, b.image)       # a closed mesh hides its back
    # a single triangle seen from behind: drawn (lit from its turned-round normal) or culled
    w = h = 32
    tri = M.MeshData(np.array([[4.5, 4.5, 0], [4.5, 28.5, 0], [28.5, 4.5, 0]]),
                     np.array([[0, 1, 2]], np.int32))       # clockwise seen from +z
    seen = draw(R, tri, camera=pixel_camera(w, h), size=(w, h), shading="flat")
    culled = draw(R, tri, camera=pixel_camera(w, h), size=(w, h), cull_backfaces=True)
    assert (seen.face_id >= 0).sum() > 200 and (culled.face_id >= 0).sum() == 0
    assert np.allclose(seen.normal[seen.face_id >= 0], [0.0, 0.0, 1.0], atol=1e-6)


def test_deterministic_across_threads(R):
    cam = Camera(eye=(0.4, 0.7, 2.2), look_at=(0, 0, 0), fov_deg=60)
    mesh = M.icosphere(3)
    for shading in ("flat", "gouraud", "phong"):
        one = draw(R, mesh, camera=cam, size=(96, 80), shading=shading, threads=1, near=1.6)
        two = draw(R, mesh, camera=cam, size=(96, 80), shading=shading, threads=2, near=1.6)
        assert one.timings["clipped_pieces"] > 0
        assert np.array_equal(one.image, two.image)
        assert np.array_equal(one.face_id, two.face_id)
        assert np.array_equal(one.ndc_z, two.ndc_z)


def test_ssaa_and_perspective_correct(R):
    cam = Camera(eye=(0.3, 0.8, 3.0), look_at=(0, 0, 0), fov_deg=45)
    one = draw(R, M.icosphere(2), camera=cam, size=(40, 30), shading="gouraud")
    aa = draw(R, M.icosphere(2), camera=cam, size=(40, 30), shading="gouraud", ssaa=3)
    assert aa.image.shape == (30, 40, 3) and aa.intensity.shape == (90, 120, 3)
    np.testing.assert_allclose(aa.image, aa.intensity.reshape(30, 3, 40, 3, 3).mean((1, 3)),
                               rtol=1e-6)
    edge = (one.face_id >= 0) != np.roll(one.face_id >= 0, 1, 1)
    frac = aa.image[..., 1][edge]
    assert np.any((frac > 0.02) & (frac < one.image[..., 1].max() * 0.9))   # soft edges
    pc = draw(R, M.icosphere(2), camera=cam, size=(40, 30), shading="gouraud",
              perspective_correct=True)
    assert np.array_equal(pc.face_id, one.face_id)
    assert 0 < np.abs(pc.image - one.image).max() < 0.05


def test_scene_with_mesh_material_and_coloured_light(R, tmp_path):
    from spectral.scene import load_scene

    import trimesh

    trimesh.creation.icosphere(2).export(tmp_path / "ball.obj")
    scene = load_scene({
        "camera": {"eye": [0, 0.5, 4], "look_at": [0, 0, 0], "fov_deg": 40},
        "render": {"width": 48, "height": 40, "attenuation": "none"},
        "materials": {"paint": {"colour": [1.0, 1.0, 1.0], "kd": 0.2, "ks": 0.2, "p": 20}},
        "lights": [{"type": "point", "position": [3, 4, 5],
                    "spectrum": {"rgb": [1.0, 0.0, 0.0]}, "intensity": 1.0}],
        "objects": [{"type": "mesh", "file": str(tmp_path / "ball.obj"), "material": "paint"}],
    })
    res = R.raster(scene, shading="phong", threads=1)
    assert res.image.shape == (40, 48, 3)
    lit = res.image[res.face_id >= 0]
    assert lit[:, 0].max() > 0.5 and lit[:, 1].max() < 0.35 * lit[:, 0].max()


def test_vertex_colours_are_the_surface_colour(R):
    """Ka and Kd take the per-vertex colour C: a red-and-green mesh lit white (Ks = 0)
    renders with no blue, red where the vertices are red, green where they are green."""
    import spectral

    w = h = 48
    v = np.array([[4.5, 4.5, 0.0], [43.5, 4.5, 0.0], [43.5, 43.5, 0.0], [4.5, 43.5, 0.0]])
    cols = np.array([[1.0, 0, 0], [1.0, 0, 0], [0, 1.0, 0], [0, 1.0, 0]])
    mesh = M.MeshData(v, np.array([[0, 1, 2], [0, 2, 3]], np.int32), vertex_colors=cols)
    res = spectral.raster(mesh, shading="gouraud", size=(w, h), camera=pixel_camera(w, h),
                          lights=[R.RasterLight((24.0, 24.0, 200.0))], threads=1,
                          material=R.RasterMaterial(ka=0.1, kd=0.8, ks=0.0))
    img = res.image
    assert np.all(img[..., 2] == 0.0)
    bottom, top = img[42, 24], img[5, 24]                 # rows near y = 5 and y = 43
    assert bottom[0] > 0.5 and bottom[1] < 0.1 and top[1] > 0.5 and top[0] < 0.1


def test_errors_are_user_errors(R, tmp_path):
    with pytest.raises(UserError, match="/no/such.obj"):
        R.raster("/no/such.obj")
    with pytest.raises(UserError, match="shading"):
        R.raster(M.icosphere(0), shading="toon")
    with pytest.raises(UserError, match="ssaa"):
        R.raster(M.icosphere(0), ssaa=0)


# --------------------------------------------------------------------------- CLI

def test_cli_missing_mesh_exits_2_with_one_line(tmp_path):
    out = tmp_path / "x.png"
    p = subprocess.run([sys.executable, "-m", "spectral", "raster", "/no/such.obj", "-o",
                        str(out)], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "/no/such.obj" in lines[0], p.stderr
    assert not out.exists()


def test_cli_writes_png(R, tmp_path, capsys):
    import imageio.v3 as iio

    from spectral.cli import main

    src = tmp_path / "tet.obj"
    src.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
    out = tmp_path / "tet.png"
    rc = main(["raster", str(src), "--shading", "gouraud", "--size", "40x30", "-o", str(out),
               "--ssaa", "2", "--threads", "2", "--weighting", "angle"])
    assert rc == 0 and out.exists()
    img = iio.imread(out)
    assert img.shape == (30, 40, 3) and img.max() > 100
    bad = tmp_path / "adir"
    bad.mkdir()
    assert main(["raster", str(src), "--size", "8", "-o", str(bad)]) == 2
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []
