"""Issue 13 in the scene model: finite numbers, warnings naming the file, field paths that
keep every field's name, and scene files that cannot be read."""

from __future__ import annotations

import copy
import math
import warnings
from pathlib import Path
from typing import Annotated, Literal, Union

import pytest
from pydantic import BaseModel, Field, ValidationError

from spectral.errors import SceneError
from spectral.scene import SceneWarning, load_scene, parse_scene
from spectral.scene.locations import field_path

BASE = {
    "camera": {"eye": [0.0, 1.0, 5.0], "look_at": [0.0, 0.0, 0.0]},
    "materials": {"glass": {"kt": 1.0, "ior": "N-BK7"}, "white": {"albedo": 0.8}},
    "lights": [{"type": "point", "position": [1.0, 4.0, 2.0], "intensity": 10.0}],
    "objects": [{"type": "sphere", "center": [0, 1, 0], "radius": 1.0, "material": "glass"},
                {"type": "plane", "material": "white"}],
}


def _with(path, value, data=None):
    data = copy.deepcopy(BASE if data is None else data)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


def _error(data) -> str:
    with pytest.raises(SceneError) as exc:
        parse_scene(data, source="test.toml")
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("test.toml: ")
    return msg


def _warnings(data, source="test.toml") -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        parse_scene(data, source=source)
    return [str(w.message) for w in caught if issubclass(w.category, SceneWarning)]


# --------------------------------------------------------------------------- finite numbers

@pytest.mark.parametrize("path, field", [
    (["camera", "fov_deg"], "camera.fov_deg"),
    (["camera", "eye", 1], "camera.eye[1]"),
    (["lights", 0, "intensity"], "lights[0].intensity"),
    (["objects", 0, "radius"], "objects[0].radius"),
    (["objects", 0, "center", 2], "objects[0].center[2]"),
    (["materials", "white", "kd"], "materials.white.kd"),
    (["materials", "glass", "ior"], "materials.glass.ior"),
])
@pytest.mark.parametrize("bad", [math.inf, -math.inf, math.nan])
def test_inf_and_nan_are_refused_with_the_field_named(path, field, bad):
    msg = _error(_with(path, bad))
    assert f"test.toml: {field}: " in msg and "finite" in msg


def test_inf_inside_an_ior_model_is_refused():
    msg = _error(_with(["materials", "glass", "ior"],
                       {"model": "cauchy", "a": 1.5, "b_um2": math.inf}))
    assert "materials.glass.ior" in msg and "finite" in msg


def test_a_flat_lens_face_may_be_inf(tmp_path):
    lens = {"type": "lens", "r1": 0.5, "r2": math.inf, "thickness": 0.02,
            "diameter": 0.1, "material": "glass"}
    scene = parse_scene(_with(["objects", 0], lens))
    assert scene.model.objects[0].r2 == math.inf
    # TOML's own literal reads as the same
    p = tmp_path / "plano.toml"
    p.write_text('[materials.g]\nkt = 1.0\nior = 1.5\n[[lights]]\ntype = "point"\n'
                 'position = [0.0, 1.0, 0.0]\n[[objects]]\ntype = "lens"\nr1 = 0.5\n'
                 'r2 = inf\nthickness = 0.02\ndiameter = 0.1\nmaterial = "g"\n')
    assert load_scene(p).model.objects[0].r2 == math.inf
    assert "r1" in _error(_with(["objects", 0], dict(lens, r1=math.nan)))


# --------------------------------------------------------------------------- warnings

def test_the_base_scene_warns_nothing():
    assert _warnings(BASE) == []


def test_an_empty_scene_warns_once_naming_the_file():
    lines = _warnings(_with(["objects"], []))
    assert len(lines) == 1 and lines[0].startswith("test.toml: ") and "no objects" in lines[0]
    assert "\n" not in lines[0]


def test_a_scene_without_light_warns_that_it_renders_black():
    dark = _with(["lights"], [])
    lines = _warnings(dark)
    assert len(lines) == 1 and lines[0].startswith("test.toml: ") and "black" in lines[0]
    # each thing that gives light silences it
    glow = _with(["materials", "white", "emission"], "D65", dark)
    sky = _with(["render"], {"background": {"type": "constant"}}, dark)
    ambient = _with(["render"], {"ambient": 0.1},
                    _with(["materials", "white", "ka"], 0.5, dark))
    for data in (glow, sky, ambient):
        assert _warnings(data) == []
    # an ambient term that no surface reflects (ka = 0 everywhere) does not
    assert len(_warnings(_with(["render"], {"ambient": 0.1}, dark))) == 1


def test_the_energy_warning_names_the_material_and_the_file():
    data = _with(["materials", "white"], {"albedo": 0.8, "kr": 0.5})
    lines = _warnings(data, source="room.toml")
    assert len(lines) == 1
    # 0.8 (albedo = kd·π) + 0.5 (kr), computed here, not read from the message's code
    assert lines[0].startswith("room.toml: materials.white: ") and "1.300 > 1" in lines[0]
    inline = _with(["objects", 1, "material"], {"kd": 0.3, "ks": 0.2})
    lines = _warnings(inline)
    assert any(l.startswith("test.toml: objects[1].material: ") for l in lines)


def test_warnings_reach_the_cli_as_one_line(tmp_path, capsys):
    from spectral.cli import main

    p = tmp_path / "empty.toml"
    p.write_text('[[lights]]\ntype = "point"\nposition = [0.0, 1.0, 0.0]\n')
    assert main(["validate", str(p)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"spectral: warning: {p}: the scene has no objects"]


# --------------------------------------------------------------------------- field paths

@pytest.mark.parametrize("path, value, field", [
    (["lights", 0, "intensity"], -1.0, "lights[0].intensity"),
    (["lights", 0, "position"], [0, "x", 0], "lights[0].position[1]"),
    (["render"], {"integrator": "bdpt"}, "render.integrator"),
    (["objects", 1, "point"], [0, "a", 0], "objects[1].point[1]"),
    (["objects", 1, "normal"], [0, 0, 0], "objects[1].normal"),
    (["materials", "white", "colour"], [0, -1, 0], "materials.white.colour[1]"),
    (["materials", "white", "texture"], {"type": "checker", "colour_b": "pink"},
     "materials.white.texture.colour_b"),
    (["lights", 0, "spectrum"], {"laser_nm": 2000.0}, "lights[0].spectrum"),
    (["objects", 0, "material"], {"kd": -1.0}, "objects[0].material.kd"),
])
def test_errors_name_the_whole_field_path(path, value, field):
    msg = _error(_with(path, value))
    assert msg.startswith(f"test.toml: {field}: "), msg


class _Inner(BaseModel):
    strength: float = 1.0
    integer_count: int = 0


class _Tagged(BaseModel):
    type: Literal["tagged"]
    floatiness: float = 0.0
    point: tuple[float, float] = (0.0, 0.0)


class _Other(BaseModel):
    type: Literal["other"]
    bool_flag: bool = False


Thing = Annotated[Union[_Tagged, _Other], Field(discriminator="type")]


class _Root(BaseModel):
    intensity: float = 1.0
    strings: list[str] = []
    inner: _Inner | float = 1.0
    things: list[Thing] = []


@pytest.mark.parametrize("data, expected", [
    ({"intensity": "x"}, "intensity"),
    ({"strings": ["a", 3]}, "strings[1]"),
    ({"inner": {"strength": "x"}}, "inner.strength"),
    ({"inner": {"integer_count": "x"}}, "inner.integer_count"),
    ({"things": [{"type": "tagged", "floatiness": "x"}]}, "things[0].floatiness"),
    ({"things": [{"type": "tagged", "point": [0, "x"]}]}, "things[0].point[1]"),
    ({"things": [{"type": "other", "bool_flag": "maybe"}]}, "things[0].bool_flag"),
])
def test_field_names_that_look_like_pydantic_tags_are_kept(data, expected):
    """Fields named like pydantic's union tags (int..., float..., str..., bool..., a
    discriminator value) survive; the tags themselves do not."""
    with pytest.raises(ValidationError) as exc:
        _Root.model_validate(data)
    paths = {field_path(e["loc"], _Root) for e in exc.value.errors()}
    assert expected in paths, paths


# --------------------------------------------------------------------------- unreadable files

def test_a_folder_given_as_a_scene_is_one_line(tmp_path):
    folder = tmp_path / "scenes.toml"
    folder.mkdir()
    for source in (folder, str(folder), str(tmp_path)):
        with pytest.raises(SceneError) as exc:
            load_scene(source)
        assert str(exc.value).startswith(str(source)) and "folder" in str(exc.value)
        assert "\n" not in str(exc.value)


def test_an_unreadable_file_is_one_line(tmp_path, monkeypatch):
    p = tmp_path / "locked.toml"
    p.write_text("[camera]\n")

    def denied(self):
        raise PermissionError(13, "Permission denied", str(self))

    # chmod does not stop root, who runs the tests here: refuse the read itself
    monkeypatch.setattr(Path, "read_bytes", denied)
    with pytest.raises(SceneError) as exc:
        load_scene(p)
    assert str(exc.value) == f"{p}: cannot read: Permission denied"


def test_a_file_that_is_not_utf8_is_one_line(tmp_path):
    p = tmp_path / "latin1.toml"
    p.write_bytes('[scene]\nname = "café"\n'.encode("latin-1"))
    with pytest.raises(SceneError) as exc:
        load_scene(p)
    msg = str(exc.value)
    assert msg.startswith(f"{p}: not UTF-8") and "0xe9" in msg and "\n" not in msg
