"""Features the source text asks for beyond the basic model: spectral, angle-dependent
mirrors; soft shadows from extended lights; spot cones; textures and image backgrounds;
retroreflection; frosted refraction; emission; interrupting a render."""

import math
import signal
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from spectral.physics.colour import xyz_to_linear_srgb
from spectral.physics.conductors import conductor_nk
from spectral.physics.optics import fresnel_conductor
from spectral.render import render

ROOT = Path(__file__).resolve().parents[2]


def _mirror_scene(conductor, eye_angle_deg=0.0):
    """An orthographic view of a flat metal mirror reflecting a uniform white sky."""
    a = math.radians(eye_angle_deg)
    return {
        "camera": {"type": "orthographic", "eye": [0.0, 2 * math.cos(a), 2 * math.sin(a)],
                   "look_at": [0, 0, 0], "up": [0.0, 0.0, -1.0] if a == 0 else [0, 1, 0],
                   "height_m": 0.5},
        "render": {"width": 8, "height": 8, "spp": 64, "max_depth": 2,
                   "background": {"type": "constant", "spectrum": "E", "radiance": 1.0}},
        "materials": {"metal": {"kr": 1.0, "conductor": conductor}},
        "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0],
                     "material": "metal"}],
    }


@pytest.mark.parametrize("metal", ["Ag", "Al", "Au", "Cu"])
def test_conductor_mirror_reflects_its_fresnel_reflectance(metal):
    Y = render(_mirror_scene(metal)).xyz[..., 1].mean()
    n, k = conductor_nk(metal)
    R = fresnel_conductor(1.0, n + 1j * k)
    from spectral.physics.spectrum import cmf_table

    ybar = cmf_table()[:, 1]
    expect = float((R * ybar).sum() / ybar.sum())   # Y of R(λ) under a flat spectrum
    assert Y == pytest.approx(expect, rel=0.01)


def test_gold_reflects_red_better_than_blue_and_more_towards_grazing():
    rgb = xyz_to_linear_srgb(render(_mirror_scene("Au")).xyz.mean(axis=(0, 1)))
    assert rgb[0] > 1.3 * rgb[2]
    normal = render(_mirror_scene("Au")).xyz[..., 1].mean()
    grazing = render(_mirror_scene("Au", 80.0)).xyz[..., 1].mean()
    assert grazing > normal


def _shadow_scene(light):
    return {
        "camera": {"type": "orthographic", "eye": [0.0, 5.0, 0.0], "look_at": [0, 0, 0],
                   "up": [0, 0, -1], "height_m": 4.0},
        "render": {"width": 96, "height": 96, "spp": 16, "filter": "box"},
        "materials": {"white": {"albedo": 0.8}, "block": {"albedo": 0.0}},
        "lights": [light],
        "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0],
                     "material": "white"},
                    {"type": "box", "center": [0, 1.0, 0], "size": [1.0, 0.05, 1.0],
                     "material": "block"}],
    }


def _penumbra_width(scene):
    """Pixels along the middle row whose light is partly blocked (5–95 % of unshadowed)."""
    shadowed = render(scene).xyz[..., 1]
    scene = {**scene, "objects": scene["objects"][:1]}
    free = render(scene).xyz[..., 1]
    row = shadowed[48] / free[48]
    return int(np.sum((row > 0.05) & (row < 0.95))), shadowed


def test_area_light_casts_soft_shadows_point_light_hard_ones():
    point = _shadow_scene({"type": "point", "position": [0, 3.0, 0], "intensity": 20.0})
    area = _shadow_scene({"type": "area", "shape": "rect", "corner": [-0.5, 3.0, -0.5],
                          "u": [1.0, 0, 0], "v": [0, 0, 1.0], "radiance": 20.0,
                          "samples": 16})
    # the rect emits along u × v = −y: down onto the block
    wp_, Yp = _penumbra_width(point)
    wa, Ya = _penumbra_width(area)
    assert Yp[48, 48] < 1e-6 and Ya[48, 48] < 1e-6      # umbra under the block
    assert wp_ <= 4                                     # antialiased hard edges
    # penumbra of a 1 m light, occluder 1 m above the floor and 2 m below the light: each
    # shadow edge spreads over 1·1/2 = 0.5 m, 12 pixels
    assert 8 <= wa / 2 <= 16


def test_spot_light_cone():
    spot = _shadow_scene({"type": "spot", "position": [0, 3.0, 0], "direction": [0, -1, 0],
                          "cone_deg": 20.0, "falloff_deg": 2.0, "intensity": 20.0})
    spot["objects"] = spot["objects"][:1]
    Y = render(spot).xyz[..., 1]
    # fully lit inside radius 3·tan 18° = 0.97 m, dark beyond 3·tan 20° = 1.09 m
    px = 4.0 / 96
    r = np.hypot(*np.meshgrid((np.arange(96) + 0.5) * px - 2, (np.arange(96) + 0.5) * px - 2))
    # inside: Lambert, eq. (2), under a point source: (ρ/π)·I·cos θ/d², cos θ = 3/d
    d = np.sqrt(9.0 + r * r)
    expected = 0.8 / math.pi * 20.0 * (3.0 / d) / d ** 2
    # per pixel within the noise of 16 wavelength samples, over the disc to 0.3 %
    np.testing.assert_allclose(Y[r < 0.9], expected[r < 0.9], rtol=0.03)
    assert Y[r < 0.9].mean() == pytest.approx(expected[r < 0.9].mean(), rel=3e-3)
    assert np.all(Y[r > 1.15] == 0.0)


def test_image_texture_and_background(tmp_path):
    img = np.zeros((8, 16, 3), np.uint8)
    img[:, :8] = (255, 0, 0)
    img[:, 8:] = (0, 0, 255)
    iio.imwrite(tmp_path / "tex.png", img)
    data = {
        "camera": {"type": "orthographic", "eye": [0.0, 0.0, 5.0], "look_at": [0, 0, 0],
                   "height_m": 2.0},
        "render": {"width": 32, "height": 16, "spp": 4, "ambient": 1.0,
                   "ambient_spectrum": "D65"},
        "materials": {"tex": {"ka": 1.0, "texture": {"type": "image", "file": "tex.png",
                                                     "scale": [0.25, 0.25]}}},
        "objects": [{"type": "plane", "point": [0.0, 0.0, 0.0], "normal": [0, 0, 1],
                     "u_axis": [1, 0, 0], "size": [4.0, 2.0], "material": "tex"}],
    }
    from spectral.scene import parse_scene

    data["render"]["spp"] = 64
    rgb = xyz_to_linear_srgb(render(parse_scene(data, base_dir=tmp_path)).xyz)
    # texture u = x/4, wrapped: x in (-2, 0) maps to (0.5, 1), the blue half; x > 0 red. The
    # texels become reflectances (Mallett–Yuksel 2019) seen under a unit-luminance D65
    # ambient, eq. (4) with Ka = Ia = 1: the texel's own linear sRGB comes back
    np.testing.assert_allclose(rgb[8, 4], [0.0, 0.0, 1.0], atol=0.03)
    np.testing.assert_allclose(rgb[8, 28], [1.0, 0.0, 0.0], atol=0.03)
    # an equirectangular background seen by rays escaping the scene: the orthographic rays
    # all look along −z, u = 0.5, between texel 7 (red) and texel 8 (blue), which the
    # bilinear lookup blends half and half, at unit radiance under D65
    data["objects"] = []
    data["render"]["background"] = {"type": "image", "file": "tex.png", "radiance": 1.0}
    bg = xyz_to_linear_srgb(render(parse_scene(data, base_dir=tmp_path)).xyz)
    np.testing.assert_allclose(bg.reshape(-1, 3).mean(0), [0.5, 0.0, 0.5], atol=0.01)
    np.testing.assert_allclose(bg, np.broadcast_to([0.5, 0.0, 0.5], bg.shape), atol=0.04)


def test_retroreflection_returns_light_towards_the_source():
    def scene(retro):
        return {
            "camera": {"eye": [0.0, 0.0, 4.0], "look_at": [0, 0, 0], "fov_deg": 20.0},
            "render": {"width": 16, "height": 16, "spp": 4, "filter": "box"},
            "materials": {"m": {"kd": 0.05, "retro": retro, "retro_p": 8.0}},
            "lights": [{"type": "point", "position": [0.0, 0.0, 4.0], "intensity": 10.0}],
            "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
                         "material": "m"}],
        }
    plain = render(scene(0.0)).xyz[..., 1]
    retro = render(scene(0.9)).xyz[..., 1]
    # the light sits at the eye, so the direction back to the light is the view direction
    # everywhere and the lobe is at its peak: Y = I/d²·(Kd·cos θ + retro), against I/d²·Kd·cos θ
    c = (np.arange(16) + 0.5) / 16 * 2 - 1
    x, y = np.meshgrid(c * 4 * math.tan(math.radians(10.0)), -c * 4 * math.tan(math.radians(10.0)))
    cos_t = 4.0 / np.sqrt(16.0 + x * x + y * y)
    np.testing.assert_allclose(retro / plain, 1.0 + 0.9 / (0.05 * cos_t), rtol=2e-3)


def test_frosted_glass_blurs_what_is_behind_it():
    def scene(frost):
        return {
            "camera": {"type": "orthographic", "eye": [0.0, 0.0, 5.0], "look_at": [0, 0, 0],
                       "height_m": 1.0},
            "render": {"width": 64, "height": 8, "spp": 64, "ambient": 1.0, "max_depth": 4},
            "materials": {
                "wall": {"ka": 1.0, "texture": {"type": "checker", "scale_m": 100.0,
                                                "colour_a": 0.9, "colour_b": 0.0}},
                "glass": {"kt": 1.0, "ior": 1.5, "frost": frost}},
            "objects": [
                {"type": "plane", "point": [0.0, -50.0, -1.0], "normal": [0, 0, 1],
                 "u_axis": [1, 0, 0], "material": "wall"},
                {"type": "box", "center": [0, 0, 0], "size": [4, 4, 0.2], "material": "glass"}],
        }

    def edge_width(Y):
        row = Y[4] / Y[4].max()
        return int(np.sum((row > 0.1) & (row < 0.9)))

    clear = render(scene(0.0)).xyz[..., 1]
    frosted = render(scene(0.3)).xyz[..., 1]
    assert edge_width(frosted) > edge_width(clear) + 3


def test_emission_adds_its_spectrum():
    data = {
        "camera": {"type": "orthographic", "eye": [0.0, 0.0, 5.0], "look_at": [0, 0, 0],
                   "height_m": 0.5},
        "render": {"width": 8, "height": 8, "spp": 64},
        "materials": {"hot": {"emission": {"laser_nm": 610.0, "fwhm_nm": 10.0},
                              "emission_radiance": 0.3}},
        "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
                     "material": "hot"}],
    }
    xyz = render(data).xyz
    assert xyz[..., 1].mean() == pytest.approx(0.3, rel=0.01)   # unit-luminance shape × 0.3
    x, y = xyz[..., 0].sum() / xyz.sum(), xyz[..., 1].sum() / xyz.sum()
    assert x > 0.6 and y < 0.4                                  # a red-orange chromaticity


def _render_until_progress(tmp_path, sig: int, integrator: str = "whitted"):
    """Start a long CLI render, wait until its progress bar shows samples merged, send
    ``sig``; returns (exit status, stderr, metadata)."""
    import json
    import re
    import threading

    out = tmp_path / "w.png"
    scene = "whitted" if integrator == "whitted" else "newton-prism"
    proc = subprocess.Popen([sys.executable, "-m", "spectral", "render", scene, "--size",
                             "64x48", "--spp", "200000", "--photons", "500000000",
                             "--integrator", integrator, "-o", str(out)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    err: list[str] = []
    started = threading.Event()
    bar = re.compile(r"\|\s*([0-9.]+)([kMG]?)/")

    def read():
        for chunk in iter(lambda: proc.stderr.read(64), ""):
            err.append(chunk)
            if any(float(n) > 0 for n, _ in bar.findall("".join(err)[-400:])):
                started.set()
        started.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    assert started.wait(120), "no progress within 120 s"
    assert proc.poll() is None, "the render finished before it could be interrupted"
    proc.send_signal(sig)
    proc.wait(timeout=120)
    reader.join(10)
    meta = json.loads(out.with_suffix(".json").read_text()) if out.exists() else None
    return proc.returncode, "".join(err), meta


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_stops_the_render_and_keeps_the_samples_done(tmp_path, sig, status):
    rc, err, meta = _render_until_progress(tmp_path, sig)
    assert rc == status, err
    assert meta is not None and meta["interrupted"] and 0 < meta["spp"] < 200000
    assert meta["signal"] == signal.Signals(sig).name
    assert "interrupted" in err and "Traceback" not in err


def test_one_ctrl_c_stops_both_halves_of_both(tmp_path):
    rc, err, meta = _render_until_progress(tmp_path, signal.SIGINT, "both")
    assert rc == 130, err
    assert meta["interrupted"] and 0 < meta["photons"] < 500_000_000
