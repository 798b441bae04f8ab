"""A rectangular area light's irradiance on the floor below it, for any count of shadow
rays, against the integral E = L ∫ cos θ cos θ' / r² dA summed by quadrature."""

import numpy as np
import pytest

from spectral.render import render

L, RHO, H, HALF = 5.0, 0.8, 2.0, 1.0     # radiance, floor albedo, light height, half side
N_PX, VIEW = 32, 3.0                      # an orthographic view of 3 m x 3 m of the floor


def scene(samples: int) -> dict:
    return {
        "scene": {"name": "area-light-irradiance"},
        "camera": {"type": "orthographic", "eye": [0.0, 1.0, 0.0], "look_at": [0.0, 0.0, 0.0],
                   "up": [0.0, 0.0, -1.0], "height_m": VIEW},
        "render": {"width": N_PX, "height": N_PX, "spp": 16, "integrator": "whitted",
                   "filter": "box"},
        "materials": {"floor": {"albedo": RHO}},
        "lights": [{"type": "area", "shape": "rect", "corner": [-HALF, H, -HALF],
                    "u": [2 * HALF, 0.0, 0.0], "v": [0.0, 0.0, 2 * HALF], "radiance": L,
                    "samples": samples}],
        "objects": [{"type": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0],
                     "size": [8.0, 8.0], "material": "floor"}]}


def irradiance(x: np.ndarray, z: np.ndarray, n: int = 400) -> np.ndarray:
    """E at floor points (x, 0, z) under the light: the midpoint rule on n² cells of it."""
    c = (np.arange(n) + 0.5) / n * 2 * HALF - HALF
    lx, lz = np.meshgrid(c, c)
    dx = lx.ravel()[None, :] - x.ravel()[:, None]
    dz = lz.ravel()[None, :] - z.ravel()[:, None]
    r2 = dx ** 2 + dz ** 2 + H ** 2
    g = H * H / r2 ** 2                   # cos θ cos θ' / r², both cosines H / r
    return (L * g.sum(1) * (2 * HALF / n) ** 2).reshape(x.shape)


def test_the_quadrature_matches_the_closed_form_below_the_centre():
    """The reference itself: below the centre of a square of half side a at height h,
    E/L = 4 [a/√(a²+h²) atan(a/√(a²+h²))] (two corner terms of the parallel-rectangle
    form factor, four quadrants)."""
    s = HALF / np.hypot(HALF, H)
    assert irradiance(np.zeros(1), np.zeros(1))[0] == pytest.approx(
        L * 4 * s * np.arctan(s), rel=1e-5)


@pytest.mark.parametrize("samples", [1, 2, 3, 5, 6, 9])
def test_any_shadow_ray_count_sees_the_whole_light(samples):
    """Its strata must tile the whole light: the floor is ρ/π E at every pixel (a count that
    is no square once left a part of the light unsampled, 12 % too dark at 2 rays)."""
    Y = render(scene(samples), threads=1).xyz[..., 1]
    c = ((np.arange(N_PX) + 0.5) / N_PX - 0.5) * VIEW      # pixel centres; E is symmetric
    x, z = np.meshgrid(c, c)
    want = RHO / np.pi * irradiance(x, z)
    assert np.isfinite(Y).all()
    assert Y.mean() == pytest.approx(want.mean(), rel=0.01)
    # and pixel by pixel within the noise of 16 spp x samples rays (stratified: less)
    assert np.sqrt(np.mean((Y - want) ** 2)) < 0.5 / np.sqrt(16 * samples) * want.mean()
