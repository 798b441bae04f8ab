"""Scene files: validation errors name the file, the field and the value."""

import copy
import json
import warnings

import pytest

from spectral.scene import builtin as scenes
from spectral.errors import SceneError
from spectral.scene import SceneWarning, json_schema, load_scene, parse_scene

BASE = {
    "camera": {"eye": [0.0, 1.0, 5.0], "look_at": [0.0, 0.0, 0.0]},
    "materials": {"glass": {"kt": 1.0, "ior": "N-BK7"}, "white": {"albedo": 0.8}},
    "lights": [{"type": "point", "position": [1.0, 4.0, 2.0], "intensity": 10.0}],
    "objects": [{"type": "sphere", "center": [0, 1, 0], "radius": 1.0, "material": "glass"},
                {"type": "plane", "material": "white"}],
}


def _with(path, value):
    data = copy.deepcopy(BASE)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


def _error(data) -> str:
    with pytest.raises(SceneError) as exc:
        parse_scene(data, source="test.toml")
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith("test.toml: ")
    return msg


def test_base_scene_is_valid():
    scene = parse_scene(BASE, source="test.toml")
    assert scene.model.objects[0].radius == 1.0


def test_unknown_key_names_field():
    msg = _error(_with(["objects", 0, "radiu"], 2.0))
    assert "objects[0].radiu" in msg and "unknown key" in msg


def test_unknown_top_level_key():
    msg = _error(_with(["lightz"], []))
    assert "lightz" in msg and "unknown key" in msg


def test_wrong_type_names_field_and_value():
    msg = _error(_with(["objects", 0, "radius"], "big"))
    assert "objects[0].radius" in msg and "'big'" in msg


def test_negative_radius():
    msg = _error(_with(["objects", 0, "radius"], -1.0))
    assert "objects[0].radius" in msg and "-1.0" in msg


def test_ior_below_one():
    msg = _error(_with(["materials", "glass", "ior"], 0.8))
    assert "materials.glass.ior" in msg and "below 1" in msg


def test_unknown_glass_name_suggests():
    msg = _error(_with(["materials", "glass", "ior"], "N-BK8"))
    assert "materials.glass.ior" in msg and "N-BK7" in msg


def test_cauchy_b_in_nm_units_is_caught():
    msg = _error(_with(["materials", "glass", "ior"],
                       {"model": "cauchy", "a": 1.5, "b_um2": 4200.0}))
    assert "materials.glass.ior" in msg and "nm" in msg


def test_missing_mesh_file(tmp_path):
    data = _with(["objects", 1], {"type": "mesh", "file": "nope.obj", "material": "white"})
    with pytest.raises(SceneError) as exc:
        parse_scene(data, source="test.toml", base_dir=tmp_path)
    assert "objects[1].file" in str(exc.value) and "nope.obj" in str(exc.value)


def test_wavelength_outside_visible():
    msg = _error(_with(["lights", 0, "spectrum"], {"laser_nm": 1064.0}))
    assert "lights[0].spectrum" in msg and "1064" in msg


def test_unknown_material_reference():
    msg = _error(_with(["objects", 0, "material"], "gold"))
    assert "objects[0].material" in msg and "gold" in msg


def test_unknown_object_type():
    msg = _error(_with(["objects", 0, "type"], "torus"))
    assert "objects[0].type" in msg and "torus" in msg


def test_lens_too_thin_at_its_edge():
    lens = {"type": "lens", "r1": 0.2, "r2": -0.2, "thickness": 0.01, "diameter": 0.3,
            "material": "glass"}
    msg = _error(_with(["objects", 0], lens))
    assert "objects[0]" in msg and "edge thickness" in msg


def test_energy_warning():
    data = _with(["materials", "white"], {"albedo": 0.8, "kr": 0.5})
    with pytest.warns(SceneWarning, match="more light than it receives"):
        parse_scene(data, source="test.toml")


def test_bad_toml_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[camera\neye = 1")
    with pytest.raises(SceneError) as exc:
        load_scene(p)
    assert str(p) in str(exc.value) and "TOML" in str(exc.value)


def test_missing_file():
    with pytest.raises(SceneError) as exc:
        load_scene("/no/such/file.toml")
    assert "/no/such/file.toml" in str(exc.value)


@pytest.mark.parametrize("name", scenes.names())
def test_builtin_scenes_validate(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error", SceneWarning)
        scene = load_scene(name)
    assert scene.model.scene.description
    assert scenes.description(name) == scene.model.scene.description


def test_json_schema_describes_the_format():
    schema = json_schema()
    json.dumps(schema)
    assert "objects" in schema["properties"] and "$defs" in schema
    assert {"Sphere", "Lens", "Prism", "Material"} <= set(schema["$defs"])


def test_overrides_are_validated():
    with pytest.raises(SceneError) as exc:
        load_scene("whitted", {"render": {"spp": 0}})
    assert "render.spp" in str(exc.value)


def test_loaded_scene_pickles():
    import pickle

    scene = load_scene("gem")
    again = pickle.loads(pickle.dumps(scene))
    assert again.model == scene.model and again.base_dir == scene.base_dir
    assert again.camera.eye == scene.camera.eye
