"""Progressive photon mapping (integrator "sppm"): a closed form, the caustic of the light
tracer, and the caustic seen through glass that no other integrator finds (an S D S path)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage

from spectral.render import render
from spectral.render.photon_pass import radius_scale


def test_radius_shrinks_as_knaus_and_zwicker_prescribe():
    """r_{i+1}² = r_i²·(i + α)/(i + 1) with α = 2/3 (1-based i), so r_i² ~ i^(α−1)."""
    for i in range(1, 50):
        assert radius_scale(i) ** 2 == pytest.approx(radius_scale(i - 1) ** 2
                                                     * (i + 2 / 3) / (i + 1))
    assert radius_scale(999) ** 2 * 1000 ** (1 / 3) == pytest.approx(1.0, rel=0.5)


@pytest.mark.parametrize("rho", [0.5, 0.8])
def test_point_light_in_a_diffuse_sphere(rho):
    """Direct light from next-event estimation, every bounce after from the photons:
    together L = ρ·E/(π·(1 − ρ)) with E = I/R²."""
    R, intensity = 2.0, 10.0
    data = {"scene": {"name": "sppm-furnace"},
            "camera": {"type": "perspective", "eye": [0.5, 0.2, 0.0], "look_at": [0, 0, -1],
                       "up": [0, 1, 0], "fov_deg": 60},
            "render": {"width": 16, "height": 16, "spp": 16, "max_depth": 64,
                       "integrator": "sppm", "photons": 20_000},
            "objects": [{"type": "sphere", "radius": R, "material": {"albedo": rho}}],
            "lights": [{"type": "point", "position": [0, 0, 0], "intensity": intensity}]}
    expect = rho * intensity / R ** 2 / (math.pi * (1 - rho))
    assert render(data, threads=2).xyz[..., 1].mean() == pytest.approx(expect, rel=0.015)


def _ball_scene(integrator, slab):
    """A glass ball focusing a point light on a floor; optionally a glass slab just in front
    of the camera, out of every light path, through which the camera sees it all."""
    objects = [{"type": "plane", "normal": [0, 1, 0], "size": [4, 4],
                "material": {"albedo": 0.8}},
               {"type": "sphere", "center": [0, 1, 0], "radius": 0.5,
                "material": {"kt": 1.0, "ior": 1.5}}]
    if slab:   # perpendicular to the view, 0.3 m from the eye
        objects.append({"type": "box", "size": [0.8, 0.8, 0.05],
                        "material": {"kt": 1.0, "ior": 1.5},
                        "transform": {"rotate_deg": [-33.69, 0, 0],
                                      "translate": [0, 1.835, 2.75]}})
    photons = 100_000 if integrator == "sppm" else 1_000_000
    return {"scene": {"name": "sds"},
            "camera": {"type": "perspective", "eye": [0, 2, 3], "look_at": [0, 0, 0],
                       "up": [0, 1, 0], "fov_deg": 40},
            "render": {"width": 48, "height": 36, "spp": 32, "max_depth": 16,
                       "integrator": integrator, "photons": photons},
            "objects": objects,
            "lights": [{"type": "point", "position": [0, 3, 0], "intensity": 10.0}]}


@pytest.fixture(scope="module")
def ball_images():
    return {(i, s): render(_ball_scene(i, s), threads=2).xyz[..., 1]
            for i in ("path", "path+light", "sppm") for s in (False, True)}


def test_the_caustic_equals_the_light_tracers(ball_images):
    """Seen directly, the focus under the ball holds the same light by density estimation
    as by the light tracer's splats (within 2 pixels of the focus, to 3%)."""
    path, plus, sppm = (ball_images[i, False] for i in ("path", "path+light", "sppm"))
    focus = plus - path > 0.3 * (plus - path).max()
    near = ndimage.binary_dilation(focus, iterations=2)
    assert (sppm - path)[near].sum() == pytest.approx((plus - path)[near].sum(), rel=0.03)


def test_the_caustic_seen_through_glass_needs_photon_mapping(ball_images):
    """Through the slab the focus is an S D S path: path+light loses it entirely; sppm keeps
    it, dimmed by the slab's transmission, which the direct light of the floor measures."""
    path, path_s = ball_images["path", False], ball_images["path", True]
    plus, plus_s = ball_images["path+light", False], ball_images["path+light", True]
    sppm, sppm_s = ball_images["sppm", False], ball_images["sppm", True]
    focus = plus - path > 0.3 * (plus - path).max()
    near = ndimage.binary_dilation(focus, iterations=2)
    lit = (path > 0.3 * path.max()) & ~ndimage.binary_dilation(focus, iterations=6)
    transmission = path_s[lit].sum() / path[lit].sum()
    assert 0.85 < transmission < 0.95                      # two faces of n = 1.5
    assert (plus_s - path_s)[near].sum() < 0.01 * (plus - path)[near].sum()
    assert sppm_s[near].sum() / sppm[near].sum() == pytest.approx(transmission, rel=0.03)
    assert np.isfinite(sppm_s).all() and sppm_s.min() >= 0.0


def test_sppm_images_do_not_depend_on_threads(same_image):
    data = _ball_scene("sppm", False)
    data["render"].update(width=24, height=18, spp=3, photons=20_000)
    same_image(render(data, threads=1), render(data, threads=2))


def test_an_sppm_render_resumes_to_the_same_image(tmp_path, same_image):
    data = _ball_scene("sppm", False)
    data["render"].update(width=24, height=18, spp=4, photons=20_000)
    full = render(data, threads=2)
    ck = tmp_path / "s.ckpt"
    part = render(data, threads=2, checkpoint=ck, time_budget=1e-9)
    assert part.spp < 4
    same_image(render(data, threads=2, checkpoint=ck, resume=True), full)


def test_newtons_spectrum_in_a_mirror():
    """prism-mirror: the spectrum on the screen seen in a mirror (beam → prism → screen →
    mirror → eye). sppm shows it, in order (the long wavelengths deviated least: nearer the
    top of the screen's reflection, as on the screen); path+light cannot."""
    kw = dict(size=(64, 48), spp=8, photons=100_000, threads=2)
    sppm = render("prism-mirror", **kw).xyz
    plus = render("prism-mirror", integrator="path+light", **kw).xyz
    bright = sppm[..., 1] > 0.2 * sppm[..., 1].max()
    assert bright.sum() >= 10
    assert plus[..., 1][bright].sum() < 0.05 * sppm[..., 1][bright].sum()
    rows = np.arange(sppm.shape[0])[:, None] * np.ones(sppm.shape[1])
    centroid = lambda w: (rows * w).sum() / w.sum()  # noqa: E731
    X, Z = sppm[..., 0], sppm[..., 2]
    assert centroid(X * (X > Z)) < centroid(Z * (Z > X)) - 2   # red above blue, in rows
