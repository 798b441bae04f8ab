"""One pass of progressive photon mapping (integrator ``sppm``, kernels.photon_map).

A pass is a unit of work like any other: the camera kernel finds each pixel's visible
point, a hash grid (Warp's) indexes them by position, the photon kernel gathers its photons
at them; the pass's image is the camera's XYZ plus the photons'. Everything a pass uses is
a function of the scene, the seed and the pass index (its wavelengths, its radius), so
passes run in any order on any thread and merge into the same image.
"""

from __future__ import annotations

import math

import numpy as np

from spectral.physics.spectrum import sample_visible_wavelengths

ALPHA = 2.0 / 3.0        # Knaus and Zwicker 2011: the fraction of photons a pass keeps
GOLDEN = 0.6180339887498949
RADIUS_CAP = 4.0         # the grid's cell: at most this many times the median radius


def radius_scale(index: int, alpha: float = ALPHA) -> float:
    """r_i / r_1 of pass ``index`` (0-based): r_i² = r_1²·Π_{k=1}^{i−1} (k + α)/(k + 1)."""
    s = 0.0
    for k in range(1, index + 1):
        s += math.log((k + alpha) / (k + 1))
    return math.exp(0.5 * s)


def pass_wavelengths(seed: int, index: int) -> tuple[np.ndarray, np.ndarray]:
    """The pass's four wavelengths and their densities: a Weyl sequence over the passes
    (evenly spread whatever their number), offset by the seed."""
    u = (0.5 + (seed % 997) / 997.0 + GOLDEN * index) % 1.0
    lam, pdf = sample_visible_wavelengths(np.array([u]))
    return lam[0].astype(np.float32), pdf[0].astype(np.float32)


class PhotonPass:
    """The kernels and the launch buffers (one set per worker thread) of sppm passes."""

    def __init__(self, wp, device: str, width: int, height: int, photons: int,
                 radius_px: float, kernels: tuple):
        """``kernels``: the sppm track's (camera, photons) kernels, as the registry
        (:data:`spectral.integrators.SPPM`) names and the runner has loaded them."""
        from kernels import photon_map   # its VisiblePoint struct and photons per thread

        self.wp, self.device, self.k = wp, device, photon_map
        self.camera_kernel, self.photon_kernel = kernels
        self.width, self.height, self.photons, self.radius_px = (width, height, photons,
                                                                 radius_px)

    def buffers(self):
        wp, dev, n = self.wp, self.device, self.width * self.height
        return {"vps": wp.zeros(n, dtype=self.k.VisiblePoint, device=dev),
                "points": wp.zeros(n, dtype=wp.vec3, device=dev),
                "xyz": wp.zeros(n, dtype=wp.vec3, device=dev),
                "film": wp.zeros(n, dtype=wp.vec3, device=dev),
                "rays": wp.zeros(n, dtype=int, device=dev),
                "photon_rays": wp.zeros(self.photons, dtype=int, device=dev),
                "grid": wp.HashGrid(128, 128, 128, device=dev)}

    def run(self, sc, cam, seed: int, index: int, bufs) -> tuple[np.ndarray, int]:
        """Pass ``index``: its (H, W, 3) XYZ image and the rays it cast."""
        wp, dev, k = self.wp, self.device, self.k
        lam, pdf = pass_wavelengths(seed, index)
        lam, pdf = wp.vec4(*map(float, lam)), wp.vec4(*map(float, pdf))
        radius = self.radius_px * radius_scale(index)
        n = self.width * self.height
        wp.launch(self.camera_kernel, dim=n, device=dev,
                  inputs=[sc, cam, index, lam, pdf, radius, bufs["vps"],
                          bufs["points"], bufs["xyz"], bufs["rays"]])
        r = bufs["vps"].numpy()["radius"]
        r = r[r > 0]
        r_max = float(min(r.max(), RADIUS_CAP * np.median(r))) if r.size else 0.0
        bufs["film"].zero_()
        bufs["photon_rays"].zero_()
        if r_max > 0.0:
            bufs["grid"].build(bufs["points"], r_max)
            first = index * self.photons
            wp.launch(self.photon_kernel, dim=-(-self.photons // k.PHOTONS_PER_THREAD),
                      device=dev,
                      inputs=[sc, first, first + self.photons, self.photons, lam, pdf,
                              bufs["grid"].id, r_max, bufs["vps"], bufs["film"],
                              bufs["photon_rays"]])
        xyz = (bufs["xyz"].numpy() + bufs["film"].numpy()).reshape(self.height, self.width, 3)
        rays = int(bufs["rays"].numpy().sum()) + int(bufs["photon_rays"].numpy().sum())
        return xyz, rays
