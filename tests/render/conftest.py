"""What the render tests share: the scene they reproduce and the exactness they demand."""

from __future__ import annotations

import numpy as np
import pytest

from spectral.render import render

SCENE, SIZE, SPP = "whitted", (48, 32), 4


@pytest.fixture(scope="session")
def reference():
    """The local threaded render every other path must reproduce bit for bit."""
    return render(SCENE, size=SIZE, spp=SPP)


def assert_same_image(a, b):
    """Tolerance zero: the float64 film, the per-pixel sample counts and the ray count."""
    assert np.array_equal(a.xyz, b.xyz), f"max |diff| = {np.abs(a.xyz - b.xyz).max()}"
    assert np.array_equal(a.samples, b.samples)
    assert a.rays == b.rays


@pytest.fixture
def same_image():
    return assert_same_image
