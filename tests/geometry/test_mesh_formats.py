"""Every mesh format the README documents loads (OBJ, PLY, STL, GLB/GLTF, OFF), a Latin-1 OBJ
too, and the packages trimesh and imageio need for them are the package's dependencies."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
import trimesh

from spectral.errors import UserError
from spectral.geometry.meshes import load_mesh

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("ext", ["obj", "ply", "stl", "glb", "gltf", "off"])
def test_documented_formats_load(tmp_path, ext):
    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    path = tmp_path / f"box.{ext}"
    box.export(path)
    mesh = load_mesh(path)
    assert mesh.n_faces == 12
    np.testing.assert_allclose(mesh.bounds(), [[-0.5, -1.0, -1.5], [0.5, 1.0, 1.5]])


def test_a_latin1_obj_loads(tmp_path):
    path = tmp_path / "café.obj"
    path.write_bytes("# modèle créé à la main, façade\no pièce\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                     "f 1 2 3\n".encode("latin-1"))
    assert load_mesh(path).n_faces == 1


def test_a_file_that_is_not_a_mesh_is_one_line(tmp_path):
    path = tmp_path / "x.stl"
    path.write_bytes(b"\x00\x01 not a mesh")
    with pytest.raises(UserError) as info:
        load_mesh(path)
    assert "\n" not in str(info.value) and "x.stl" in str(info.value)


def test_the_packages_the_formats_need_are_dependencies():
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    names = {re.split(r"[<>=!~ \[]", d)[0].lower() for d in deps}
    # trimesh decodes a non-UTF-8 text mesh with charset-normalizer and reads textures
    # with Pillow; imageio reads PNG/JPEG textures with Pillow; .exr output uses OpenEXR
    assert {"trimesh", "charset-normalizer", "pillow", "imageio", "openexr"} <= names
