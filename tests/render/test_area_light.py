"""Area lights' irradiance on the floor below them: a rectangle's, for any count of shadow
rays, against the integral E = L ∫ cos θ cos θ' / r² dA summed by quadrature; a sphere's
against the closed form E = π L (r/d)² cos θ (the sphere wholly above the horizon), with
the noise of sampling the cone it fills, for the Whitted and the path tracer."""

import numpy as np
import pytest

from spectral.render import render

L, RHO, H, HALF = 5.0, 0.8, 2.0, 1.0     # radiance, floor albedo, light height, half side
N_PX, VIEW = 32, 3.0                      # an orthographic view of 3 m x 3 m of the floor


def scene(samples: int, light: dict | None = None, integrator: str = "whitted") -> dict:
    light = light or {"type": "area", "shape": "rect", "corner": [-HALF, H, -HALF],
                      "u": [2 * HALF, 0.0, 0.0], "v": [0.0, 0.0, 2 * HALF]}
    return {
        "scene": {"name": "area-light-irradiance"},
        "camera": {"type": "orthographic", "eye": [0.0, 1.0, 0.0], "look_at": [0.0, 0.0, 0.0],
                   "up": [0.0, 0.0, -1.0], "height_m": VIEW},
        "render": {"width": N_PX, "height": N_PX, "spp": 16, "integrator": integrator,
                   "filter": "box"},
        "materials": {"floor": {"albedo": RHO}},
        "lights": [{**light, "radiance": L, "samples": samples}],
        "objects": [{"type": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0],
                     "size": [8.0, 8.0], "material": "floor"}]}


def floor_points():
    """The floor points at the pixel centres (up to a flip, which E does not see)."""
    c = ((np.arange(N_PX) + 0.5) / N_PX - 0.5) * VIEW
    return np.meshgrid(c, c)


def irradiance(x: np.ndarray, z: np.ndarray, n: int = 400) -> np.ndarray:
    """E at floor points (x, 0, z) under the light: the midpoint rule on n² cells of it."""
    c = (np.arange(n) + 0.5) / n * 2 * HALF - HALF
    lx, lz = (a.ravel() for a in np.meshgrid(c, c))
    out = np.empty(x.size)
    for i, (px, pz) in enumerate(zip(x.ravel(), z.ravel())):
        r2 = (lx - px) ** 2 + (lz - pz) ** 2 + H ** 2
        out[i] = np.sum(H * H / r2 ** 2)  # cos θ cos θ' / r², both cosines H / r
    return (L * out * (2 * HALF / n) ** 2).reshape(x.shape)


def test_the_quadrature_matches_the_closed_form_below_the_centre():
    """The reference itself: below the centre of a square of half side a at height h,
    E/L = 4 [a/√(a²+h²) atan(a/√(a²+h²))] (two corner terms of the parallel-rectangle
    form factor, four quadrants)."""
    s = HALF / np.hypot(HALF, H)
    assert irradiance(np.zeros(1), np.zeros(1))[0] == pytest.approx(
        L * 4 * s * np.arctan(s), rel=1e-5)


@pytest.fixture(scope="module")
def rect_floor() -> np.ndarray:
    """ρ/π E at the pixels' floor points under the rectangle."""
    return RHO / np.pi * irradiance(*floor_points())


@pytest.mark.parametrize("samples", [1, 2, 3, 5, 6, 9])
def test_any_shadow_ray_count_sees_the_whole_light(samples, rect_floor):
    """Its strata must tile the whole light: the floor is ρ/π E at every pixel (a count that
    is no square once left a part of the light unsampled, 12 % too dark at 2 rays)."""
    Y = render(scene(samples), threads=1).xyz[..., 1]
    want = rect_floor
    assert np.isfinite(Y).all()
    assert Y.mean() == pytest.approx(want.mean(), rel=0.01)
    # and pixel by pixel within the noise of 16 spp x samples rays (stratified: less)
    assert np.sqrt(np.mean((Y - want) ** 2)) < 0.5 / np.sqrt(16 * samples) * want.mean()


@pytest.mark.parametrize("integrator,samples", [("whitted", 1), ("whitted", 3), ("path", 1)])
def test_a_sphere_light_is_sampled_over_the_cone_it_fills(integrator, samples):
    """E = π L r² cos θ / d² at every pixel: the mean to 1 %, and each pixel within the
    noise of sampling the cone (uniform over the sphere's area, half the samples fell on
    its far side and a pixel's noise was 45 % at 16 spp)."""
    r = 0.5
    light = {"type": "area", "shape": "sphere", "center": [0.0, H, 0.0], "radius": r}
    Y = render(scene(samples, light, integrator), threads=1).xyz[..., 1]
    x, z = floor_points()
    d2 = x ** 2 + z ** 2 + H ** 2
    want = RHO / np.pi * (np.pi * L * r * r * H / d2 ** 1.5)
    assert np.isfinite(Y).all()
    assert Y.mean() == pytest.approx(want.mean(), rel=0.01)
    assert np.sqrt(np.mean((Y - want) ** 2)) < 0.04 / np.sqrt(samples) * want.mean()
