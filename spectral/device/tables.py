"""The tables the kernels read: spectra as rows on the 360–830 nm grid, and the light
sampling tables of forward tracing."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from spectral.device.runtime import wp
from spectral.physics import spectrum as S
from spectral.physics.spectrum import cmf_table
from spectral.scene import AreaLight, BeamLight, DirectionalLight, PointLight, SpotLight


@dataclass
class SpectrumTableBuilder:
    """Collects spectra as rows; identical requests share a row."""

    rows: list[np.ndarray] = field(default_factory=list)
    _keys: dict = field(default_factory=dict)

    def add(self, values: np.ndarray, key=None) -> int:
        if key is not None and key in self._keys:
            return self._keys[key]
        self.rows.append(np.asarray(values, np.float64))
        idx = len(self.rows) - 1
        if key is not None:
            self._keys[key] = idx
        return idx

    def array(self, device) -> wp.array:
        table = np.stack(self.rows) if self.rows else np.zeros((1, S.N_WAVELENGTHS))
        return wp.array(table, dtype=float, device=device)   # float64 in the twin


def light_power(light, sun_area: float = 0.0) -> float:
    """Emitted power (Y-weighted, spectra have unit luminance) a light sends into the scene;
    a directional light's is its irradiance over ``sun_area``, the disc its photons leave
    from (the cross-section of the scene's bounding sphere)."""
    if isinstance(light, PointLight):
        return 4 * math.pi * light.intensity
    if isinstance(light, SpotLight):
        return light.intensity * 2 * math.pi * (1 - math.cos(math.radians(light.cone_deg)))
    if isinstance(light, AreaLight):
        if light.shape == "rect":
            return light.radiance * math.pi * float(np.linalg.norm(np.cross(light.u, light.v)))
        return light.radiance * math.pi * 4 * math.pi * light.radius ** 2
    if isinstance(light, BeamLight):
        return light.power
    if isinstance(light, DirectionalLight):
        return light.irradiance * sun_area
    return 0.0


def photon_power(light, delta_only: bool = False, sun_area: float = 0.0) -> float:
    """The power a light's photons carry: :func:`light_power`, or with ``delta_only`` 0 for
    the area lights (whose light a path tracer beside the photons finds on its own)."""
    if delta_only and isinstance(light, AreaLight):
        return 0.0
    return light_power(light, sun_area)


def light_sampling_tables(rows: list[np.ndarray], lights: list, models: list,
                          delta_only: bool = False, sun_area: float = 0.0):
    """Per-light wavelength CDFs ∝ S(λ)·(x̄ + ȳ + z̄)(λ) over 1 nm bins, and the CDF for
    picking a light in proportion to its photon power (forward tracing)."""
    cmf = cmf_table().sum(axis=1)
    cdfs = np.zeros((max(len(lights), 1), S.N_WAVELENGTHS), np.float64)
    for i, L in enumerate(lights):
        f = rows[L.spectrum] * cmf
        bins = 0.5 * (f[1:] + f[:-1])
        total = bins.sum()
        cdfs[i, 1:] = np.cumsum(bins) / total if total > 0 else np.linspace(0, 1, len(bins))
    power = np.array([photon_power(m, delta_only, sun_area) for m in models] or [0.0])
    pick = np.concatenate([[0.0], np.cumsum(power)])
    pick = pick / pick[-1] if pick[-1] > 0 else pick
    return cdfs, pick


def guide_table(cdfs: np.ndarray, cells: int) -> np.ndarray:
    """Per CDF row and cell g of ``cells`` equal cells of u: the last bin whose CDF value is
    at most g/cells (clamped to the bins), computed on the values as the kernels store them.
    A search for u in cell g starts there and steps forward (kernels.light_trace.find_bin):
    about bins/cells steps on average, where a binary search over 470 bins takes nine
    dependent loads."""
    x = np.arange(cells, dtype=cdfs.dtype) / cells     # exact: cells is a power of two
    last = cdfs.shape[1] - 2
    rows = [np.searchsorted(row, x, side="right") - 1 for row in cdfs]
    return np.clip(np.array(rows), 0, last).astype(np.int32)


def image_tables(images: list[np.ndarray], device: str):
    """Every texture image's texels (linear sRGB) in one array, and (width, height, offset)
    per image."""
    if not images:
        return (wp.zeros(1, dtype=wp.vec3, device=device),
                wp.zeros(1, dtype=wp.vec3i, device=device))
    info = np.zeros((len(images), 3), np.int32)
    off = 0
    for k, img in enumerate(images):
        info[k] = (img.shape[1], img.shape[0], off)
        off += img.shape[0] * img.shape[1]
    texels = np.concatenate([i.reshape(-1, 3) for i in images])
    return (wp.array(texels, dtype=wp.vec3, device=device),
            wp.array(info, dtype=wp.vec3i, device=device))
