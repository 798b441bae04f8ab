"""Scenes edited from Python (``LoadedScene.replace``) and loaded from every kind of source."""

from __future__ import annotations

import io
import sys

import pytest

from spectral.errors import SceneError
from spectral.scene import load_scene, parse_scene, read_scene_data
from spectral.scene import builtin

SCENE = {
    "camera": {"eye": [0.0, 1.0, 5.0], "look_at": [0.0, 0.0, 0.0]},
    "render": {"spp": 4},
    "materials": {"glass": {"kt": 1.0, "ior": "N-BK7"}, "white": {"albedo": 0.8}},
    "lights": [{"type": "point", "position": [1.0, 4.0, 2.0], "intensity": 10.0}],
    "objects": [{"type": "sphere", "center": [0, 1, 0], "radius": 1.0, "material": "glass"},
                {"type": "plane", "material": "white"}],
}

TOML = """
[camera]
eye = [0.0, 1.0, 5.0]

[[lights]]
type = "point"
position = [1.0, 4.0, 2.0]

[materials.white]
albedo = 0.5

[[objects]]
type = "sphere"
radius = 0.5
material = "white"
"""


def test_replace_sets_dotted_paths_and_list_entries():
    scene = parse_scene(SCENE, source="s.toml")
    new = scene.replace({"materials.glass.ior": 1.6, "render.spp": 64,
                         "objects.0.radius": 0.5, "objects[0].center[1]": 2.0})
    m = new.model
    assert m.materials["glass"].ior == 1.6 and m.render.spp == 64
    assert m.objects[0].radius == 0.5 and m.objects[0].center == (0.0, 2.0, 0.0)
    # everything else is as it was, and the original is unchanged (scenes are values)
    assert m.objects[1] == scene.model.objects[1] and m.lights == scene.model.lights
    assert m.camera == scene.model.camera and m.materials["white"] == scene.model.materials["white"]
    assert scene.model.render.spp == 4 and scene.model.objects[0].radius == 1.0
    assert new.source == scene.source and new.base_dir == scene.base_dir


def test_replace_keywords_merge_tables_and_use_double_underscores():
    scene = parse_scene(SCENE)
    a = scene.replace(render={"spp": 16, "width": 64})
    b = scene.replace(render__spp=16, render__width=64)
    assert a.model == b.model
    assert a.model.render.spp == 16 and a.model.render.width == 64
    assert a.model.render.height == scene.model.render.height  # merged, not replaced


def test_replace_adds_a_material_and_replaces_a_list():
    scene = parse_scene(SCENE)
    new = scene.replace({"materials.red": {"albedo": 0.3, "colour": [0.9, 0.1, 0.1]},
                         "objects.1.material": "red",
                         "lights": [{"type": "directional", "direction": [0, -1, 0]}]})
    assert new.model.material_of(new.model.objects[1]).albedo == 0.3
    assert [l.type for l in new.model.lights] == ["directional"]


@pytest.mark.parametrize("changes, field", [
    ({"objects.0.radius": -1.0}, "objects[0].radius"),
    ({"materials.glass.ior": 0.5}, "materials.glass.ior"),
    ({"render.spq": 3}, "render.spq"),
    ({"lights.0.intensity": float("inf")}, "lights[0].intensity"),
    ({"objects.5.radius": 1.0}, "objects[5]"),
    ({"objects.first.radius": 1.0}, "objects"),
    ({"render.spp.x": 1}, "render.spp"),
])
def test_replace_is_validated_and_errors_name_the_path(changes, field):
    scene = parse_scene(SCENE, source="s.toml")
    with pytest.raises(SceneError) as exc:
        scene.replace(changes)
    assert str(exc.value).startswith(f"s.toml: {field}: "), str(exc.value)


def test_replace_of_a_builtin_keeps_its_files_resolving():
    gem = load_scene("gem")
    small = gem.replace({"render.width": 32, "render.height": 24})
    assert small.resolve(small.model.objects[0].file).is_file()


def test_load_scene_reads_toml_text():
    scene = load_scene(TOML)
    assert scene.source == "<string>" and scene.model.objects[0].radius == 0.5
    assert load_scene("render = {spp = 2}\n" + TOML).model.render.spp == 2
    with pytest.raises(SceneError) as exc:
        load_scene(TOML + "\n[[objects]]\ntype = 'torus'\nmaterial = 'white'\n")
    assert str(exc.value).startswith("<string>: objects[1].type: ")


def test_a_missing_toml_path_is_not_taken_for_text():
    with pytest.raises(SceneError) as exc:
        load_scene("no_such_dir/a=b.toml")
    assert str(exc.value) == "no_such_dir/a=b.toml: no such file"


def test_load_scene_reads_standard_input(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    text = TOML + '\n[[objects]]\ntype = "mesh"\nfile = "tri.obj"\nmaterial = "white"\n'
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(text.encode())))
    scene = load_scene("-")
    assert scene.source == "<stdin>" and scene.base_dir == tmp_path
    assert scene.resolve(scene.model.objects[1].file) == tmp_path / "tri.obj"


def test_standard_input_that_is_not_utf8(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"name = '\xff'\n")))
    with pytest.raises(SceneError) as exc:
        read_scene_data("-")
    assert str(exc.value).startswith("<stdin>: not UTF-8")


def test_every_kind_of_source_gives_the_same_model(tmp_path):
    path = builtin.find("whitted")
    text = path.read_text(encoding="utf-8")
    data = read_scene_data(path)[0]
    models = [load_scene(s).model for s in ("whitted", path, str(path), text, data)]
    assert all(m == models[0] for m in models)
