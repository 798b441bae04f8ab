"""The Mitsuba 3 cross-check: the unit conversion (always), and our path tracer against
Mitsuba's path on the cross-check scenes (where Mitsuba's environment exists)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from spectral.bench import crosscheck
from spectral.bench.mitsuba_scene import Unconvertible, to_mitsuba
from spectral.scene import load_scene

HAVE_MITSUBA = (Path(crosscheck.VENV).expanduser() / "bin" / "python").exists()


def test_units_convert_once_as_documented():
    data = crosscheck.scenes()["direct"]
    data["render"].update(width=40, height=30)
    mi = to_mitsuba(load_scene(data), spp=8)
    sensor = mi["sensor"]
    assert (sensor["fov"], sensor["fov_axis"]) == (40.0, "y")        # our fov is vertical
    assert sensor["film"]["rfilter"] == {"type": "box"}
    assert (sensor["film"]["width"], sensor["film"]["height"]) == (40, 30)
    assert mi["integrator"]["max_depth"] == crosscheck.DEPTH + 2
    # albedo is Mitsuba's reflectance (our kd = albedo/π)
    floor = mi["object0"]["bsdf"]["bsdf"]["reflectance"]["value"]
    assert floor == pytest.approx(0.5)
    assert mi["light0"]["intensity"]["value"] == 6.0
    light = mi["light1"]
    assert light["emitter"]["radiance"]["value"] == 8.0
    # the rectangle spans corner + [0, 1]·u + [0, 1]·v and faces along u × v (down)
    m = np.array(light["to_world"])
    assert m[:3, 3] == pytest.approx([0.0, 2.9, 0.0])
    assert m[:3, 2] == pytest.approx([0.0, -1.0, 0.0])
    assert np.linalg.norm(m[:3, 0]) * np.linalg.norm(m[:3, 1]) * 4 == pytest.approx(1.0)


def test_a_grey_srgb_colour_is_its_linear_value():
    data = crosscheck.scenes()["direct"]
    data["objects"][0]["material"] = {"albedo": 1.0, "colour": [0.5, 0.5, 0.5]}
    mi = to_mitsuba(load_scene(data), spp=1)
    value = mi["object0"]["bsdf"]["bsdf"]["reflectance"]["value"]
    assert value == pytest.approx(((0.5 + 0.055) / 1.055) ** 2.4)


@pytest.mark.parametrize("field,change", [
    ("objects[0].material", {"albedo": 0.5, "ks": 0.3}),
    ("objects[0].material.colour", {"albedo": 0.5, "colour": [0.9, 0.2, 0.1]}),
    ("objects[1]", None)])
def test_what_does_not_convert_names_its_field(field, change):
    data = crosscheck.scenes()["direct"]
    if change is None:
        data["objects"][1] = {"type": "prism", "material": {"albedo": 0.5}}
    else:
        data["objects"][0]["material"] = change
    with pytest.raises(Unconvertible, match=field.replace("[", r"\[").replace("]", r"\]")):
        to_mitsuba(load_scene(data), spp=1)


@pytest.mark.skipif(not HAVE_MITSUBA, reason=f"Mitsuba 3 is not installed in {crosscheck.VENV}")
@pytest.mark.parametrize("name", list(crosscheck.scenes()))
def test_path_agrees_with_mitsuba_path(name):
    """Mean Y within 1%, 8×8-block error at the level of the two renderers' noise."""
    r = crosscheck.compare(name, crosscheck.scenes()[name], size=48, spp=96)
    assert r["ratio"] == pytest.approx(1.0, abs=0.01)
    assert r["block_error"] < 2.0 * r["expected"] + 1e-3
    assert math.isfinite(r["noise_ours"]) and r["noise_ours"] > 0


def test_the_benchmark_says_when_mitsuba_is_missing(tmp_path, capsys):
    assert crosscheck.main(["--venv", str(tmp_path / "none")]) == 1
    assert "Mitsuba 3 is not installed" in capsys.readouterr().err


def test_light_tracing_converts_to_ptracer():
    data = crosscheck.scenes()["glass"]
    data["render"]["integrator"] = "light"
    assert to_mitsuba(load_scene(data), spp=1)["integrator"]["type"] == "ptracer"
    data["render"]["integrator"] = "both"
    with pytest.raises(Unconvertible, match="render.integrator"):
        to_mitsuba(load_scene(data), spp=1)


@pytest.mark.skipif(not HAVE_MITSUBA, reason=f"Mitsuba 3 is not installed in {crosscheck.VENV}")
def test_light_tracing_agrees_with_mitsuba_ptracer():
    """The photon-speed benchmark's two images are the same caustic scene."""
    r = crosscheck.photon_speed(400_000, runs=1, size=48)
    assert r["y_ratio"] == pytest.approx(1.0, abs=0.03)
    assert r["ours_photons_per_s"] > 0 and r["mitsuba_paths_per_s"] > 0


def test_a_mesh_converts_with_its_file_transform_and_normals():
    from spectral.bench.trace import mesh_scene

    data = mesh_scene(2)
    data["render"].update(integrator="path", filter="box")
    data["materials"]["floor"].pop("texture")
    data["materials"]["floor"]["colour"] = 0.45
    mi = to_mitsuba(load_scene(data), spp=4)
    shape = mi["object1"]
    assert shape["type"] == "ply" and Path(shape["filename"]).exists()
    assert shape["face_normals"] is False                    # smooth: interpolated normals
    assert np.array(shape["to_world"])[:3, 3] == pytest.approx([-1.1, 1.0, 0.0])
    assert shape["bsdf"]["type"] == "dielectric"
