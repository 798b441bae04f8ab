"""The table of random-number dimensions: every use has its own coordinates.

The event streams pack (stream, branch) and (light, sample, axis) into the two extra hash
inputs of ``kernels.rng.event_rand``; the packing must be one-to-one for at least 256 lights
(each with up to 1024 samples, two axes), depth 64 and every stream, or two uses would get
the same random numbers (the old ``branch·65536 + light·2048 + 2k`` layout collided at 32
lights).
"""

from __future__ import annotations

import numpy as np

from kernels import probes, rng
from spectral.device.runtime import wp

STREAMS = (rng.STREAM_LIGHT, rng.STREAM_LOBE, rng.STREAM_BSDF, rng.STREAM_RR)


def _grid():
    s, b, li, k, a = np.meshgrid(STREAMS, np.arange(65), np.arange(256), [0, 1, 2, 511, 1023],
                                 [0, 1], indexing="ij")
    return [x.ravel().astype(np.int32) for x in (s, b, li, k, a)]


def _launch(cols):
    n = len(cols[0])
    dims, u = wp.zeros(n, dtype=wp.vec2i), wp.zeros(n, dtype=float)
    wp.launch(probes.probe_event_dims, n,
              inputs=[*(wp.array(c, dtype=int) for c in cols), dims, u])
    return dims.numpy(), u.numpy()


def test_event_dims_are_one_to_one_for_256_lights_and_depth_64():
    cols = _grid()
    dims, _ = _launch(cols)
    assert len(np.unique(dims, axis=0)) == len(dims)


def test_the_old_layout_would_have_collided():
    """Not a test of the code: shows that the check above can fail. With the old packing,
    light 32 of branch 1 reads the numbers of light 0 of branch 2."""
    old = lambda branch, light, k: branch * 65536 + light * 2048 + 2 * k  # noqa: E731
    assert old(1, 32, 0) == old(2, 0, 0)


def test_event_numbers_are_uniform():
    _, u = _launch(_grid())
    assert u.min() >= 0.0 and u.max() < 1.0
    counts, _ = np.histogram(u, bins=64, range=(0.0, 1.0))
    expected = len(u) / 64
    chi2 = float(((counts - expected) ** 2 / expected).sum())
    assert chi2 < 120.0   # 63 degrees of freedom: p ≈ 3e-5 of exceeding it by chance
