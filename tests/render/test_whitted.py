"""The Whitted tracer against closed forms and physical properties.

Every expected value is computed here, from the formulas of the source text and of optics,
never recorded from the renderer.
"""

import math

import numpy as np
import pytest

from spectral.scene import builtin as scenes
from spectral.physics import elements, optics
from spectral.geometry.camera import camera_frame, primary_ray
from spectral.physics.colour import xyz_to_linear_srgb
from spectral.render import render
from spectral.scene import load_scene


def _shaded_sphere(attenuation="inverse_square", eq5_k=1.0, kr=0.0):
    return {
        "camera": {"type": "perspective", "eye": [0.0, 0.0, 4.0], "look_at": [0, 0, 0],
                   "fov_deg": 40.0},
        "render": {"width": 40, "height": 40, "spp": 256, "filter": "box", "ambient": 0.5,
                   "ambient_spectrum": "E", "attenuation": attenuation, "eq5_k": eq5_k,
                   "max_depth": 0 if kr == 0.0 else 1},
        "materials": {"m": {"colour": 0.5, "ka": 0.2, "kd": 0.6, "ks": 0.2, "p": 12.0,
                            "kr": kr}},
        "lights": [{"type": "point", "position": [2.0, 3.0, 4.0], "intensity": 20.0,
                    "spectrum": "E"}],
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1.0, "material": "m"}],
    }


def _expected_local(data, px, py, sub=16):
    """Eq. (4) / (5) averaged over a sub×sub grid of the pixel; None if a ray misses."""
    scene = load_scene(data)
    r = data["render"]
    frame = camera_frame(scene.model.camera, r["width"], r["height"])
    m = data["materials"]["m"]
    light = np.array(data["lights"][0]["position"])
    I = data["lights"][0]["intensity"]
    for cx, cy in ((0, 0), (1, 0), (0, 1), (1, 1)):  # the whole pixel must be on the sphere
        o, d = primary_ray(frame, px + cx, py + cy)
        if (o @ d) ** 2 - (o @ o - 1.0) < 0:
            return None
    vals = []
    for a in range(sub):
        for b in range(sub):
            o, d = primary_ray(frame, px + (a + 0.5) / sub, py + (b + 0.5) / sub)
            bq = o @ d
            disc = bq * bq - (o @ o - 1.0)
            if disc < 0:
                return None
            t = -bq - math.sqrt(disc)
            p = o + t * d
            n = p / np.linalg.norm(p)
            to = light - p
            dist = np.linalg.norm(to)
            l, v = to / dist, -d
            cos_t = max(n @ l, 0.0)
            rr = 2 * (n @ l) * n - l
            cos_a = max(rr @ v, 0.0) if n @ l > 0 else 0.0
            local = m["kd"] * m["colour"] * cos_t + m["ks"] * cos_a ** m["p"]   # eq. (3)
            if r["attenuation"] == "inverse_square":
                f = 1.0 / dist ** 2
            else:
                f = 1.0 / (t + r["eq5_k"])                                      # eq. (5)
            vals.append(r["ambient"] * m["ka"] * m["colour"] + I * f * local)   # eq. (4)
    return float(np.mean(vals))


@pytest.mark.parametrize("attenuation,kr", [("inverse_square", 0.0), ("eq5", 0.0),
                                            ("eq5", 0.3)])
def test_local_shading_matches_eq4_eq5(attenuation, kr):
    # with a mirror share, every sample pushes a reflected branch (into the black
    # background): eq. (5)'s path length of the next sample's primary hit must start at 0
    data = _shaded_sphere(attenuation, kr=kr)
    res = render(data)
    Y = res.xyz[..., 1]
    checked = 0
    for py in range(8, 33, 4):
        for px in range(8, 33, 4):
            expect = _expected_local(data, px, py)
            if expect is None:
                continue
            assert Y[py, px] == pytest.approx(expect, rel=0.01), (px, py)
            checked += 1
    assert checked >= 20


def _invisible_sphere_scene(depth=16):
    return {
        "camera": {"eye": [0.0, 0.0, 4.0], "look_at": [0, 0, 0], "fov_deg": 36.0},
        "render": {"width": 48, "height": 48, "spp": 16, "max_depth": depth,
                   "min_contribution": 0.0,
                   "background": {"type": "constant", "spectrum": "E", "radiance": 1.0}},
        "materials": {"glass": {"kt": 1.0, "ior": 1.5}},
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1.0,
                     "material": "glass"}],
    }


def _sphere_mask(data, inset=0.0):
    scene = load_scene(data)
    r = data["render"]
    frame = camera_frame(scene.model.camera, r["width"], r["height"])
    mask = np.zeros((r["height"], r["width"]), bool)
    for py in range(r["height"]):
        for px in range(r["width"]):
            o, d = primary_ray(frame, px + 0.5, py + 0.5)
            b = o @ d
            mask[py, px] = b * b - (o @ o - 1.0) > inset
    return mask


def test_clear_glass_sphere_in_white_furnace_is_invisible():
    data = _invisible_sphere_scene()
    Y = render(data).xyz[..., 1]
    inside = _sphere_mask(data, inset=0.05)
    assert inside.sum() > 300
    background = Y[~_sphere_mask(data, inset=-0.3)]
    assert background.mean() == pytest.approx(1.0, abs=0.005)
    assert Y[inside].mean() == pytest.approx(background.mean(), rel=0.005)
    assert np.all(np.abs(Y[inside] / background.mean() - 1.0) < 0.02)


def test_depth_limit_loses_energy_where_expected():
    """At depth 1 only the first reflection and refraction remain: the sphere is darker."""
    data = _invisible_sphere_scene(depth=1)
    Y = render(data).xyz[..., 1]
    inside = _sphere_mask(data, inset=0.05)
    assert Y[inside].mean() < 0.5


def test_glass_slab_lateral_shift():
    n, thick, theta = 1.5, 0.5, math.radians(40.0)
    data = {
        "camera": {"type": "orthographic", "eye": [0.0, 0.0, 5.0], "look_at": [0, 0, 0],
                   "height_m": 0.2},
        "render": {"width": 400, "height": 20, "spp": 4, "filter": "box", "ambient": 1.0,
                   "max_depth": 4},
        "materials": {
            "wall": {"ka": 1.0, "texture": {"type": "checker", "scale_m": 100.0,
                                            "colour_a": 0.9, "colour_b": 0.1}},
            "glass": {"kt": 1.0, "ior": n}},
        "objects": [
            {"type": "plane", "point": [0.0, -50.0, -2.0], "normal": [0, 0, 1],
             "u_axis": [1, 0, 0], "material": "wall"},
            {"type": "box", "center": [0, 0, 0], "size": [6.0, 6.0, thick], "material": "glass",
             "transform": {"rotate_deg": [0.0, math.degrees(theta), 0.0]}}],
    }
    img = render(data).xyz[..., 1]
    row = img[10]
    width_m = 0.2 * 400 / 20
    x = (np.arange(400) + 0.5) / 400 * width_m - width_m / 2
    level = 0.5 * (row.max() + row.min())
    i = int(np.argmax(np.diff(np.sign(row - level)) != 0))
    x_edge = x[i] + (level - row[i]) / (row[i + 1] - row[i]) * (x[i + 1] - x[i])
    expect = elements.slab_lateral_shift(thick, theta, n)
    assert abs(x_edge) == pytest.approx(expect, abs=0.5 * width_m / 400)


def test_total_internal_reflection_is_finite_and_bright():
    """Camera inside a glass block looking up at its top face beyond the critical angle:
    every ray reflects totally, nothing is NaN, and (no absorption) nothing is lost."""
    data = {
        "camera": {"eye": [0.0, 0.0, 0.0], "look_at": [0.0, 1.0, 2.0], "fov_deg": 10.0},
        "render": {"width": 16, "height": 16, "spp": 2, "max_depth": 6, "ambient": 1.0,
                   "min_contribution": 0.0},
        "materials": {"glass": {"kt": 1.0, "ior": 1.5},
                      "floor": {"ka": 1.0, "colour": 0.5}},
        "objects": [
            {"type": "box", "center": [0, 0, 0], "size": [40.0, 2.0, 40.0], "material": "glass"},
            {"type": "plane", "point": [0, -0.999, 0], "normal": [0, 1, 0], "material": "floor"}],
    }
    # incidence on the top face: angle between the view direction and the normal
    d = np.array([0.0, 1.0, 2.0]) / math.sqrt(5.0)
    assert math.degrees(math.acos(d[1])) > math.degrees(optics.critical_angle(1.5, 1.0))
    Y = render(data).xyz[..., 1]
    assert np.all(np.isfinite(Y))
    # TIR sends the view down to the floor (ambient 0.5), not out to the black sky
    assert Y.mean() == pytest.approx(0.5, rel=0.02)


@pytest.mark.parametrize("name", scenes.names())
def test_builtin_scenes_render_finite(name):
    scene = load_scene(name)
    if scene.model.render.integrator != "whitted":
        pytest.skip("forward-traced scene")
    for spp in (1, 3):
        res = render(scene, size=(32, 24), spp=spp)
        assert np.all(np.isfinite(res.xyz)) and np.all(res.xyz >= -1e-6)
        assert res.xyz[..., 1].max() > 0.0


def test_same_seed_same_image_any_threads_and_tiles():
    a = render("whitted", size=(64, 48), spp=3, threads=1)
    b = render("whitted", size=(64, 48), spp=3, threads=2)
    c = render("whitted", size=(64, 48), spp=3, threads=2, tile=16)
    assert np.array_equal(a.xyz, b.xyz)
    assert np.array_equal(a.xyz, c.xyz)
    d = render("whitted", size=(64, 48), spp=3, seed=7)
    assert not np.array_equal(a.xyz, d.xyz)
    # different noise, same picture
    assert np.mean(d.xyz) == pytest.approx(np.mean(a.xyz), rel=0.03)


def test_time_budget_keeps_whole_passes():
    res = render("whitted", size=(32, 32), spp=64, time_budget=1e-9, spp_per_pass=4)
    assert res.spp == 4 and np.all(res.samples == 4)


def _chroma(xyz):
    rgb = np.clip(xyz_to_linear_srgb(xyz), 0, None)
    return rgb.max(axis=-1) - rgb.min(axis=-1), rgb


def test_dispersion_fringes_and_their_absence():
    """Through the prism, red and blue images of an edge are displaced in opposite
    directions; with a non-dispersive glass there is no chroma at all."""
    data = {
        "camera": {"type": "orthographic", "eye": [0.0, 0.0, 5.0], "look_at": [0, 0, 0],
                   "height_m": 0.3},
        "render": {"width": 30, "height": 240, "spp": 128, "ambient": 1.0, "max_depth": 6,
                   "ambient_spectrum": "D65"},
        "materials": {
            "wall": {"ka": 1.0, "texture": {"type": "checker", "scale_m": 100.0,
                                            "colour_a": 0.9, "colour_b": 0.0}},
            "flint": {"kt": 1.0, "ior": "N-SF11"}},
        "objects": [
            # wall behind, edge between its cells at y = 0 after the prism's deviation
            {"type": "plane", "point": [-50.0, -0.4, -3.0], "normal": [0, 0, 1],
             "u_axis": [0, 1, 0], "material": "wall"},
            # a thin 10° prism, apex up, extruded along x
            {"type": "prism", "side": 0.6, "apex_deg": 10.0, "length": 4.0,
             "transform": {"rotate_deg": [0.0, 90.0, 0.0], "translate": [0.0, -1.0, 0.0]},
             "material": "flint"}],
    }
    # The edge is horizontal: average each row, which leaves the fringes and divides the
    # colour noise of wavelength sampling by √30.
    on = render(data).xyz.mean(axis=1)
    data["materials"]["flint"]["ior"] = 1.78
    off = render(data).xyz.mean(axis=1)
    chroma_off, _ = _chroma(off)
    chroma_on, col = _chroma(on)
    assert chroma_off.max() < 0.01
    assert chroma_on.max() > 0.1
    # per channel, where does the profile cross half its level?

    def crossing(c):
        lvl = 0.5 * (c.max() + c.min())
        s = np.sign(c - lvl)
        idx = np.nonzero(np.diff(s))[0]
        i = idx[np.argmax(np.abs(np.diff(c))[idx])]
        return i + (lvl - c[i]) / (c[i + 1] - c[i])

    yr, yg, yb = crossing(col[:, 0]), crossing(col[:, 1]), crossing(col[:, 2])
    assert (yr - yg) * (yb - yg) < 0, (yr, yg, yb)
    assert abs(yr - yb) > 0.5
