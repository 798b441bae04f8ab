"""Path tracing (integrator "path") against closed forms and against Whitted's direct light:
white furnaces, an invisible glass sphere, the expectation of a 1-spp image, and the same
machinery (threads, checkpoints, budgets) as every other camera integrator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spectral.errors import UserError
from spectral.render import render


def _camera(eye, look_at, fov=60.0):
    return {"type": "perspective", "eye": list(eye), "look_at": list(look_at),
            "up": [0.0, 1.0, 0.0], "fov_deg": fov}


def _scene(objects, lights=(), *, size=(16, 16), spp=64, depth=64, camera=None, **render_kw):
    return {"scene": {"name": "path-test"},
            "camera": camera or _camera((0.0, 0.0, 0.0), (0.0, 0.0, -1.0)),
            "render": {"width": size[0], "height": size[1], "spp": spp, "max_depth": depth,
                       "integrator": "path", **render_kw},
            "objects": list(objects), "lights": list(lights)}


def _glowing_box(rho, depth):
    wall = {"albedo": rho, "emission": "E", "emission_radiance": 1.0}
    return _scene([{"type": "box", "size": [2.0, 3.0, 4.0], "center": [0.3, 0.1, 0.0],
                    "material": wall}], depth=depth)


@pytest.mark.parametrize("rho,depth", [(0.5, 64), (0.8, 64), (0.6, 2)])
def test_white_furnace_glowing_box_is_the_geometric_series(rho, depth):
    """A closed box whose walls emit Le and reflect ρ diffusely: every point's radiance is
    Le·(1 + ρ + ρ² + ...), one term per scattering the depth allows (max_depth scatterings,
    then the emission seen after the last: max_depth + 2 terms)."""
    res = render(_glowing_box(rho, depth), threads=2)
    expect = sum(rho ** k for k in range(depth + 2))
    Y = res.xyz[..., 1]
    assert np.isfinite(res.xyz).all()
    assert Y.mean() == pytest.approx(expect, rel=0.01)
    if depth < 3:   # before Russian roulette every path carries exactly the series: what
        assert Y == pytest.approx(expect, rel=5e-3)   # varies is the wavelength sampling


@pytest.mark.parametrize("rho", [0.5, 0.8])
def test_white_furnace_point_light_in_a_sphere(rho):
    """A point light I at the centre of a diffuse sphere of radius R: the direct irradiance
    is E = I/R² everywhere, and the interreflections sum to L = ρ·E / (π·(1 − ρ))."""
    R, intensity = 2.0, 10.0
    data = _scene([{"type": "sphere", "radius": R, "material": {"albedo": rho}}],
                  [{"type": "point", "position": [0.0, 0.0, 0.0], "intensity": intensity}],
                  camera=_camera((0.5, 0.2, 0.0), (0.0, 0.0, -1.0)))
    res = render(data, threads=2)
    expect = rho * intensity / R ** 2 / (math.pi * (1.0 - rho))
    assert res.xyz[..., 1].mean() == pytest.approx(expect, rel=0.01)


def _glass_in_a_furnace(ior, size=(24, 24), spp=64):
    return _scene([{"type": "sphere", "radius": 1.0, "material": {"kt": 1.0, "ior": ior}}],
                  size=size, spp=spp, camera=_camera((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), 30.0),
                  background={"type": "constant", "spectrum": "E", "radiance": 1.0})


def test_glass_sphere_in_a_uniform_environment_is_invisible():
    """Fresnel reflection plus refraction conserve energy: a clear sphere in a uniform
    environment of radiance 1 vanishes (to 0.5% in the mean, 1% in every pixel)."""
    Y = render(_glass_in_a_furnace(1.5), threads=2).xyz[..., 1]
    assert Y.mean() == pytest.approx(1.0, rel=0.005)
    assert np.abs(Y - 1.0).max() < 0.01


def test_dispersive_glass_sphere_is_invisible_on_average():
    """With dispersion the hero wavelength carries the path alone (more colour noise per
    pixel), and the mean stays 1."""
    ior = {"model": "cauchy", "a": 1.5, "b_um2": 0.02}
    xyz = render(_glass_in_a_furnace(ior, spp=128), threads=2).xyz
    assert xyz[..., 1].mean() == pytest.approx(1.0, rel=0.005)
    assert xyz[..., 0].mean() == pytest.approx(1.0, rel=0.01)   # a white environment: X,
    assert xyz[..., 2].mean() == pytest.approx(1.0, rel=0.01)   # Y and Z of E are all 1


def _diffuse_scene(integrator, spp, seed=0):
    """Diffuse only, no interreflection to speak of at depth 0: a coloured floor and a
    white ball under a point, a spot, a directional and an area light."""
    return _scene(
        [{"type": "plane", "normal": [0.0, 1.0, 0.0],
          "material": {"albedo": 0.7, "colour": {"rgb": [0.9, 0.5, 0.2]}}},
         {"type": "sphere", "radius": 0.7, "center": [0.0, 0.7, 0.0],
          "material": {"albedo": 0.5}}],
        [{"type": "point", "position": [2.0, 4.0, 2.0], "intensity": 20.0},
         {"type": "spot", "position": [-2.0, 3.0, 1.0], "direction": [0.5, -1.0, -0.2],
          "intensity": 30.0, "cone_deg": 30.0},
         {"type": "directional", "direction": [-0.3, -1.0, -0.5], "irradiance": 0.5},
         {"type": "area", "corner": [-1.0, 3.0, -1.0], "u": [1.5, 0.0, 0.0],
          "v": [0.0, 0.0, 1.5], "radiance": 3.0}],
        size=(32, 24), spp=spp, depth=0, integrator=integrator, seed=seed,
        camera=_camera((0.0, 1.5, 5.0), (0.0, 0.5, 0.0), 40.0))


def test_one_sample_path_tracing_is_whitted_direct_light_in_expectation():
    """At depth 0 a path is Whitted's direct light: the next-event estimate of each light,
    and for the area light its MIS pair (light sample + BSDF sample that hits it). The mean
    over seeds of 1-spp images equals a converged Whitted image, in the whole and in 8×8
    blocks, to within the seed-to-seed noise."""
    ref = render(_diffuse_scene("whitted", 512), threads=2).xyz
    runs = np.stack([render(_diffuse_scene("path", 1, seed=s), threads=2).xyz
                     for s in range(48)])
    mean = runs.mean(axis=0)
    sem = runs[..., 1].mean(axis=(1, 2)).std(ddof=1) / math.sqrt(len(runs))
    assert abs(mean[..., 1].mean() - ref[..., 1].mean()) < 4 * sem + 1e-3 * ref[..., 1].mean()
    block = lambda x: x.reshape(3, 8, 4, 8, 3).mean(axis=(1, 3))  # noqa: E731
    runs_b = np.stack([block(r) for r in runs])
    sem_b = runs_b.std(axis=0, ddof=1) / math.sqrt(len(runs))
    assert np.all(np.abs(block(mean) - block(ref)) < 5 * sem_b + 2e-3 * block(ref).max())


def test_the_area_light_seen_directly_and_its_glossy_highlight_are_finite():
    """A glossy floor under an area light: MIS between the light sample and the Phong
    lobe's sample never divides by zero; the light seen by the camera is its radiance."""
    data = _diffuse_scene("path", 16)
    data["objects"][0]["material"] = {"albedo": 0.2, "ks": 0.5, "p": 200.0}
    data["camera"] = dict(_camera((-0.25, 2.0, -0.25), (-0.25, 3.0, -0.25), 40.0),
                          up=[0.0, 0.0, -1.0])
    res = render(data, threads=2)
    assert np.isfinite(res.xyz).all()
    assert res.xyz[..., 1].mean() == pytest.approx(3.0, rel=2e-3)   # E: Y = L
    data["camera"] = _camera((0.0, 2.0, 3.0), (0.0, 0.0, 0.0), 40.0)
    assert np.isfinite(render(data, threads=2).xyz).all()


def test_path_images_do_not_depend_on_threads_or_tiles(same_image):
    data = _diffuse_scene("path", 4)
    data["render"]["max_depth"] = 4
    a = render(data, threads=1)
    same_image(a, render(data, threads=2))
    same_image(a, render(data, threads=2, tile=8))


def test_a_path_render_resumes_to_the_same_image(tmp_path, same_image):
    data = _diffuse_scene("path", 8)
    full = render(data, threads=2)
    ck = tmp_path / "p.ckpt"
    part = render(data, threads=2, checkpoint=ck, time_budget=1e-9)
    assert part.spp == 1
    same_image(render(data, threads=2, checkpoint=ck, resume=True), full)


def test_path_refuses_polarisation_with_one_line():
    data = _diffuse_scene("path", 1)
    data["render"]["polarisation"] = True
    with pytest.raises(UserError, match="render.polarisation"):
        render(data)


def test_beam_lights_a_surface_directly_as_the_light_tracer_finds():
    """A beam lights only what lies inside it: the path tracer's direct estimate of a beam
    on a screen equals light tracing's photons (the spot's power over its pixels)."""
    beam = {"type": "beam", "origin": [0.0, 0.0, 2.0], "direction": [0.0, 0.0, -1.0],
            "radius": 0.3, "power": 2.0}
    screen = {"type": "plane", "normal": [0.0, 0.0, 1.0], "material": {"albedo": 0.8}}
    cam = {"type": "orthographic", "eye": [0.0, 0.0, 1.0], "look_at": [0.0, 0.0, 0.0],
           "up": [0.0, 1.0, 0.0], "height_m": 1.0}
    kw = dict(size=(32, 32), depth=0, camera=cam, filter="box")
    path = render(_scene([screen], [beam], spp=16, **kw), threads=2).xyz[..., 1]
    light = render(_scene([screen], [beam], **kw), integrator="light", photons=400_000,
                   threads=2).xyz[..., 1]
    assert path.sum() == pytest.approx(light.sum(), rel=0.01)
    # inside the disc L = ρ/π · P/(π r²); the disc covers π·0.3² of the 1 m² frame
    inside = 0.8 / math.pi * 2.0 / (math.pi * 0.09)
    assert path[12:20, 12:20].mean() == pytest.approx(inside, rel=2e-3)   # the disc's middle
    assert path.sum() / inside / path.size == pytest.approx(math.pi * 0.09, rel=0.01)


def _caustic_scene(integrator):
    """A glass ball over a diffuse floor under a point light: a caustic under the ball."""
    return _scene(
        [{"type": "plane", "normal": [0.0, 1.0, 0.0], "material": {"albedo": 0.8}},
         {"type": "sphere", "radius": 0.5, "center": [0.0, 1.0, 0.0],
          "material": {"kt": 1.0, "ior": 1.5}}],
        [{"type": "point", "position": [0.0, 3.0, 0.0], "intensity": 10.0}],
        size=(32, 32), spp=16, depth=16, integrator=integrator, photons=600_000,
        camera=_camera((0.0, 3.0, 2.5), (0.0, 0.2, 0.0), 40.0))


def test_path_plus_light_adds_the_caustic_path_alone_cannot_find():
    """Unidirectional path tracing cannot reach a point light through glass: the floor
    under the ball is in shadow. path+light adds the light tracer's L S+ D E paths; with one
    diffuse surface the two count the same paths as Whitted + the light tracer (both)."""
    path = render(_caustic_scene("path"), threads=2).xyz[..., 1]
    plus = render(_caustic_scene("path+light"), threads=2).xyz[..., 1]
    both = render(_caustic_scene("both"), threads=2).xyz[..., 1]
    assert plus.sum() > path.sum() * 1.02
    assert plus.max() > 3 * path.max()           # the focused spot under the ball
    assert plus.mean() == pytest.approx(both.mean(), rel=0.01)
