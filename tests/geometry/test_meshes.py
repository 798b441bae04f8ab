"""spectral.geometry.meshes: loading (and its errors), face and vertex normals (eq. 6), builders."""

import warnings

import numpy as np
import pytest

from spectral.geometry import meshes as M
from spectral.errors import UserError


def _write(path, text):
    path.write_text(text)
    return path


# --------------------------------------------------------------------------- loading

def test_load_obj_keeps_vertices_as_written(tmp_path):
    # two objects sharing positions but not indices: one mesh, vertices not merged or reordered
    p = _write(tmp_path / "two.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\n"
               "vt 0 1\nvt 1 1\no a\nf 1/1 2/2 3/3\no b\nf 2/2 4/4 3/3\n")
    m = M.load_mesh(p)
    assert m.vertices.shape == (4, 3) and m.faces.tolist() == [[0, 1, 2], [1, 3, 2]]
    assert m.faces.dtype == np.int32 and m.vertices.dtype == np.float64
    np.testing.assert_array_equal(m.vertices[3], [1, 1, 0])
    assert m.uvs is not None and m.uvs.shape == (4, 2)


def test_load_ply_vertex_colours_and_stl_merge(tmp_path):
    import trimesh

    tm = trimesh.creation.icosphere(1)
    rgba = np.zeros((len(tm.vertices), 4), np.uint8)
    rgba[:, 0], rgba[:, 3] = 255, 255
    tm.visual.vertex_colors = rgba
    tm.export(tmp_path / "c.ply")
    tm.export(tmp_path / "c.stl")
    m = M.load_mesh(tmp_path / "c.ply")
    assert m.vertex_colors is not None
    np.testing.assert_allclose(m.vertex_colors, np.tile([1.0, 0.0, 0.0], (len(m.vertices), 1)))
    s = M.load_mesh(tmp_path / "c.stl")        # STL has no shared vertices: merged on load
    assert (s.n_vertices, s.n_faces) == (42, 80)
    assert M.load_mesh(tmp_path / "c.stl", merge=False).n_vertices == 240


def test_missing_file_names_the_file():
    with pytest.raises(UserError, match="/no/such/mesh.obj") as e:
        M.load_mesh("/no/such/mesh.obj")
    assert "\n" not in str(e.value)


def test_error_names_source_and_field(tmp_path):
    with pytest.raises(UserError, match=r"scene.toml: objects\[2\].file: mesh file not found"):
        M.load_mesh(tmp_path / "gone.obj", source="scene.toml", field="objects[2].file")


def test_unreadable_file(tmp_path):
    p = _write(tmp_path / "bad.ply", "this is not a ply file\n")
    with pytest.raises(UserError, match="bad.ply: cannot read mesh"):
        M.load_mesh(p)


def test_empty_mesh(tmp_path):
    p = _write(tmp_path / "empty.obj", "# nothing here\n")
    with pytest.raises(UserError, match="empty.obj: mesh is empty"):
        M.load_mesh(p)


def test_nan_coordinates(tmp_path):
    p = _write(tmp_path / "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(UserError, match="nan.obj: 1 vertices have NaN or infinite"):
        M.load_mesh(p)


def test_degenerate_triangles_dropped_with_one_warning(tmp_path):
    p = _write(tmp_path / "deg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\n"
               "f 1 2 3\nf 1 2 4\nf 1 1 3\n")   # second: collinear; third: repeated index
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        m = M.load_mesh(p)
    assert m.n_faces == 1
    msgs = [str(x.message) for x in w if issubclass(x.category, M.MeshWarning)]
    assert len(msgs) == 1 and "dropped 2 degenerate" in msgs[0] and "deg.obj" in msgs[0]


def test_all_degenerate_is_an_error(tmp_path):
    p = _write(tmp_path / "line.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    with pytest.raises(UserError, match="degenerate"):
        M.load_mesh(p)


# --------------------------------------------------------------------------- normals

def test_face_normals_right_hand_rule():
    v = np.array([[0.0, 0, 0], [2, 0, 0], [0, 3, 0]])
    np.testing.assert_allclose(M.face_normals(v, np.array([[0, 1, 2]])), [[0, 0, 1]])
    np.testing.assert_allclose(M.face_normals(v, np.array([[0, 2, 1]])), [[0, 0, -1]])


def test_cube_corner_is_mean_of_its_three_faces():
    """Eq. (6) with equal weights: at a cube's corner the three faces meet; the normal is
    their normalised mean, (±1, ±1, ±1)/√3, whichever way the quads were split."""
    b = M.box((2.0, 2.0, 2.0))
    n = M.vertex_normals(b.vertices, b.faces, "equal")
    np.testing.assert_allclose(n, np.sign(b.vertices) / np.sqrt(3.0), atol=1e-12)
    # independently: average the distinct face normals meeting at each corner
    fn = M.face_normals(b.vertices, b.faces)
    for i in range(len(b.vertices)):
        distinct = np.unique(np.round(fn[np.any(b.faces == i, axis=1)], 9), axis=0)
        assert len(distinct) == 3
        mean = distinct.mean(0)
        np.testing.assert_allclose(n[i], mean / np.linalg.norm(mean), atol=1e-12)


def test_angle_weighting_at_cube_corner_and_area_on_irregular_fan():
    b = M.box()
    n = M.vertex_normals(b.vertices, b.faces, "angle")
    np.testing.assert_allclose(n, np.sign(b.vertices) / np.sqrt(3.0), atol=1e-12)
    # a vertex shared by a big face with normal +z and a small one with normal +x
    v = np.array([[0.0, 0, 0], [10, 0, 0], [0, 10, 0], [0, 0, -1], [0, 1, 0]])
    f = np.array([[0, 1, 2], [0, 3, 4]])
    equal = M.vertex_normals(v, f, "equal")[0]
    area = M.vertex_normals(v, f, "area")[0]
    np.testing.assert_allclose(equal, np.array([1, 0, 1]) / np.sqrt(2), atol=1e-12)
    assert area[2] > 0.99 and area[0] < 0.02          # the big face dominates
    with pytest.raises(UserError, match="weighting"):
        M.vertex_normals(v, f, "median")


def test_smooth_sphere_normals_point_outwards():
    s = M.icosphere(3)
    for w in M.WEIGHTINGS:
        n = M.vertex_normals(s.vertices, s.faces, w)
        np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
        assert np.min(np.einsum("ij,ij->i", n, s.vertices)) > 0.995


# --------------------------------------------------------------------------- builders, transforms

def test_surface_of_revolution_is_closed_and_outward():
    import trimesh

    prof = [(0.0, -1.0), (0.6, -0.8), (0.9, 0.0), (0.6, 0.8), (0.0, 1.0)]
    m = M.surface_of_revolution(prof, 16)
    tm = trimesh.Trimesh(m.vertices, m.faces, process=False)
    assert tm.is_watertight and tm.is_winding_consistent and tm.volume > 0


def test_transform_mesh_moves_and_keeps_orientation():
    b = M.box()
    m = np.eye(4)
    m[:3, 3] = (1.0, 2.0, 3.0)
    t = M.transform_mesh(b, m)
    np.testing.assert_allclose(t.vertices.mean(0), (1.0, 2.0, 3.0))
    mirror = np.diag([-1.0, 1.0, 1.0, 1.0])
    tm = M.transform_mesh(b, mirror)              # a mirror flips the winding back outwards
    fn = M.face_normals(tm.vertices, tm.faces)
    centres = tm.vertices[tm.faces].mean(1)
    assert np.all(np.einsum("ij,ij->i", fn, centres) > 0)


def test_unshare_vertices_gives_face_normals():
    s = M.icosphere(1)
    u = M.unshare_vertices(s)
    n = M.vertex_normals(u.vertices, u.faces)
    np.testing.assert_allclose(n[u.faces[:, 0]], M.face_normals(s.vertices, s.faces), atol=1e-12)


def test_closed_mesh_is_every_edge_shared_by_two_faces():
    import trimesh

    from spectral.device.meshes import closed_mesh

    f = np.asarray(trimesh.creation.icosphere(2).faces)
    assert closed_mesh(f)
    assert not closed_mesh(f[:-1])                                # a hole
    assert closed_mesh(np.concatenate([f, f + f.max() + 1]))      # two closed shells
    assert not closed_mesh(np.concatenate([f, f[:1]]))            # an edge on three faces
    assert not closed_mesh(np.zeros((0, 3), int))
