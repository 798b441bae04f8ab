"""A light's wavelength bin, found from the guide table, is the bin a binary search finds."""

import numpy as np
import pytest

from kernels import codes as C
from kernels.probes import probe_find_bin
from spectral.device.runtime import wp
from spectral.device.tables import guide_table

N = 471  # 1 nm samples, 360-830 nm (kernels.spectra.N_LAMBDA)


def binary_search(cdf: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The search the kernels made before the guide table, vectorised over u."""
    lo, hi = np.zeros(len(u), int), np.full(len(u), N - 1)
    for _ in range(10):
        open_ = hi - lo > 1
        mid = (lo + hi) // 2
        right = open_ & (cdf[mid] <= u)
        lo = np.where(right, mid, lo)
        hi = np.where(open_ & ~right, mid, hi)
    return lo


def cdf_of(weights: np.ndarray) -> np.ndarray:
    c = np.concatenate([[0.0], np.cumsum(weights)])
    return (c / c[-1]).astype(np.float32)


rng = np.random.default_rng(7)
SPECTRA = {
    "flat": np.ones(N - 1),
    "random": rng.random(N - 1),
    "one line": np.where(np.arange(N - 1) == 229, 1.0, 0.0),           # a laser
    "two lines and dark gaps": np.where(np.isin(np.arange(N - 1), [40, 41, 400]), 1.0, 1e-9),
    "dark ends": np.where((np.arange(N - 1) > 150) & (np.arange(N - 1) < 180), 1.0, 0.0),
    "steep": np.exp(np.linspace(0, 30, N - 1)),                          # most mass at 830 nm
}


@pytest.mark.parametrize("name", list(SPECTRA))
def test_guide_table_finds_the_binary_searchs_bin(name):
    cdf = cdf_of(SPECTRA[name])
    cdfs = np.stack([cdf_of(np.ones(N - 1)), cdf])       # the tested CDF in row 1
    guide = guide_table(cdfs, C.GUIDE_CELLS)
    cells = np.arange(C.GUIDE_CELLS, dtype=np.float32) / C.GUIDE_CELLS
    edges = np.concatenate([cells, np.nextafter(cells, np.float32(0)), cdf,
                            np.nextafter(cdf, np.float32(0)), np.nextafter(cdf, np.float32(2)),
                            [0.0, np.nextafter(np.float32(1), np.float32(0))]])
    u = np.concatenate([rng.random(20000), edges]).astype(np.float32)
    u = u[(u >= 0) & (u < 1)]
    lo = wp.zeros(len(u), dtype=int)
    wp.launch(probe_find_bin, dim=len(u), inputs=[wp.array(cdfs, dtype=float),
              wp.array(guide, dtype=wp.int32), 1, wp.array(u, dtype=float), lo])
    np.testing.assert_array_equal(lo.numpy(), binary_search(cdf, u))


def test_the_guide_is_where_each_cells_bin_is():
    cdf = cdf_of(SPECTRA["random"])[None]
    g = guide_table(cdf, 8)[0]
    x = np.arange(8) / 8
    assert np.all(cdf[0, g] <= x) and np.all((cdf[0, g + 1] > x) | (g == N - 2))
    assert g.dtype == np.int32 and g.shape == (8,)
