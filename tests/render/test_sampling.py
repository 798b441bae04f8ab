"""The camera's sample sequence is progressive: every prefix of a pixel's samples is evenly
spread in position and wavelength, so a render stopped early is as good as one planned for
the samples it has (a 3-D Kronecker sequence per pixel, kernels.rng)."""

from __future__ import annotations

import numpy as np
import pytest

from spectral.render import StopSignal, render
from spectral.render.executors import make_job
from spectral.render.plan import Unit, make_plan
from spectral.render.units import Runner
from spectral.scene import load_scene

SIZE = (48, 32)


def _first_samples(loaded, n: int, planned: int) -> np.ndarray:
    """The mean of the first n camera samples of a render planned for ``planned``."""
    plan = make_plan(*SIZE, integrator="whitted", spp=planned, photons=1, seed=0,
                     tile=max(SIZE), scene_hash="prefix", spp_per_pass=n)
    return Runner(make_job(loaded, plan)).run(Unit(0, 0, 0)).values.astype(float) / n


@pytest.mark.parametrize("n", [1, 7, 16])
def test_a_prefix_is_the_render_planned_for_it(n):
    loaded = load_scene("prism-view")
    assert _first_samples(loaded, n, 4096) == pytest.approx(_first_samples(loaded, n, n),
                                                           rel=1e-5, abs=1e-7)


def _rmse(img, ref):
    return float(np.sqrt(np.mean((img[..., 1] - ref[..., 1]) ** 2)) / ref[..., 1].mean())


def test_a_stopped_render_has_the_error_of_a_planned_one():
    """Stopped after its first pass, a 4096-spp render of the prism fringes (P2) is within
    10% of the error of a render planned for the samples it has."""
    ref = render("prism-view", size=SIZE, spp=1024, threads=2).xyz
    stop = StopSignal()

    def hook(unit):
        if unit.step >= 1:
            stop.request()

    early = render("prism-view", size=SIZE, spp=4096, threads=1, tile=max(SIZE),
                   spp_per_pass=16, stop=stop, hook=hook)
    assert early.interrupted and 16 <= early.spp < 4096
    planned = render("prism-view", size=SIZE, spp=early.spp, threads=1, tile=max(SIZE),
                     spp_per_pass=16)
    assert _rmse(early.xyz, ref) <= 1.1 * _rmse(planned.xyz, ref)
    # and the sequence converges faster than independent random samples (1/√n)
    e4 = _rmse(render("prism-view", size=SIZE, spp=4, threads=2).xyz, ref)
    e64 = _rmse(render("prism-view", size=SIZE, spp=64, threads=2).xyz, ref)
    assert e64 < 0.25 * e4
