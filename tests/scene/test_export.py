"""``spectral export``: every scene as TOML that loads to the same model and renders the
same image, bit for bit, from standard output, from a file elsewhere, and through a pipe."""

from __future__ import annotations

import os
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import spectral
from spectral.scene import builtin, export_toml, load_scene, parse_scene

ROOT = Path(__file__).resolve().parents[2]
TINY = dict(size=(16, 12), spp=1, photons=2000)


def _resolved(scene) -> dict:
    """The scene's dict with every file named by its absolute path, so scenes written in
    different folders compare by the files they mean (found here, not by the exporter)."""
    data = scene.model.model_dump()
    for obj in data["objects"]:
        if obj.get("file"):
            obj["file"] = os.path.abspath(scene.resolve(obj["file"]))
    for mat in [*data["materials"].values(),
                *(o["material"] for o in data["objects"] if isinstance(o["material"], dict))]:
        if mat.get("texture") and mat["texture"].get("file"):
            mat["texture"]["file"] = os.path.abspath(scene.resolve(mat["texture"]["file"]))
    bg = data["render"]["background"]
    if bg.get("file"):
        bg["file"] = os.path.abspath(scene.resolve(bg["file"]))
    return data


@pytest.mark.parametrize("name", builtin.names())
@pytest.mark.parametrize("full", [False, True])
def test_export_loads_back_to_the_same_model(name, full, tmp_path, monkeypatch):
    scene = load_scene(name)
    again = load_scene(export_toml(scene, full=full))  # paths absolute: any folder works
    assert _resolved(again) == _resolved(scene)
    if _resolved(scene) == scene.model.model_dump():  # names no file: the very same model
        assert again.model == scene.model
    dest = tmp_path / "sub" / f"{name}.toml"
    dest.parent.mkdir()
    dest.write_text(export_toml(scene, dest, full=full), encoding="utf-8")
    monkeypatch.chdir(tmp_path)  # relative paths must resolve against the file, not here
    assert _resolved(load_scene(dest)) == _resolved(scene)


@pytest.mark.parametrize("name", builtin.names())
def test_an_exported_scene_renders_the_same_image_bit_for_bit(name):
    scene = load_scene(name)
    again = load_scene(export_toml(scene))
    a = spectral.render(scene, **TINY).xyz
    b = spectral.render(again, **TINY).xyz
    assert np.array_equal(a, b)
    assert np.isfinite(a).all()


def test_floats_round_trip_exactly():
    third = 1.0 / 3.0
    scene = parse_scene({"camera": {"eye": [third, 0.1 + 0.2, 5e-324],
                                    "look_at": [0.0, 0.0, -1e30]},
                         "lights": [{"type": "point", "position": [0.0, 1.0, 0.0]}],
                         "objects": [{"type": "lens", "r1": 0.5, "r2": float("inf"),
                                      "thickness": 0.02, "diameter": 0.1,
                                      "material": {"kt": 1.0, "ior": 1.5}}]})
    again = load_scene(export_toml(scene))
    assert again.model.camera.eye == (third, 0.1 + 0.2, 5e-324)
    assert again.model.camera.look_at[2] == -1e30 and again.model.objects[0].r2 == float("inf")


def test_the_export_is_commented_and_sets_only_what_the_scene_sets():
    text = export_toml(load_scene("whitted"))
    assert text.startswith("# whitted: exported by `spectral export` from ")
    assert "fresnel_split" not in text  # a default the file does not set
    assert "fresnel_split = true" in export_toml(load_scene("whitted"), full=True)


def _cli(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "spectral", *args], capture_output=True,
                          text=True, env=dict(os.environ, PYTHONPATH=str(ROOT)), **kw)


def test_export_command_writes_a_file_whose_mesh_path_resolves(tmp_path):
    out = tmp_path / "deep" / "gem.toml"
    p = _cli("export", "gem", "-o", str(out), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    scene = load_scene(out)
    mesh = scene.model.objects[0].file
    assert not os.path.isabs(mesh) and scene.resolve(mesh).samefile(
        builtin.folder() / "meshes" / "gem.obj")
    assert _cli("export", "no-such-scene").returncode == 2


def test_export_piped_into_render_gives_the_same_image(tmp_path):
    """``spectral export gem | spectral render - ...`` from a folder where the mesh's own
    relative path means nothing: the film equals an in-process render of the built-in."""
    spectral_cmd = f"{shlex.quote(sys.executable)} -m spectral"
    cmd = (f"{spectral_cmd} export gem | {spectral_cmd} render - --size 16x12 --spp 1 "
           f"--quiet -o out.png")
    p = subprocess.run(cmd, shell=True, cwd=tmp_path, capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert p.returncode == 0, p.stderr
    piped = np.load(tmp_path / "out.npy")
    direct = spectral.render(load_scene("gem"), size=(16, 12), spp=1).xyz
    assert np.array_equal(piped, np.asarray(direct, piped.dtype))
