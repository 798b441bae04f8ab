"""The two mesh structures (render.mesh_bvh) give the same image to float32 rounding."""

import numpy as np
import pytest

import spectral
from spectral.scene import load_scene


@pytest.mark.parametrize("integrator", ["whitted", "light", "path"])
def test_wide_and_warp_bvh_render_the_same_gem(integrator):
    base = load_scene("gem")
    kw = dict(size=(48, 36), spp=2, integrator=integrator, photons=20000, threads=1)
    a, b = (spectral.render(base.replace({"render.mesh_bvh": k}), **kw).xyz
            for k in ("wide", "warp"))
    assert np.all(np.isfinite(a)) and a[..., 1].mean() > 0
    # a hit may differ in its last float32 bits (another order of operations); an image
    # that lost triangles (a traversal bug) differs by whole pixels
    np.testing.assert_allclose(a[..., 1].mean(), b[..., 1].mean(), rtol=2e-3)
    assert np.mean(np.abs(a - b).max(-1) > 1e-3 * a.max()) < 0.01


def test_mesh_bvh_is_validated():
    with pytest.raises(spectral.UserError, match="mesh_bvh"):
        load_scene("gem").replace({"render.mesh_bvh": "octree"})
