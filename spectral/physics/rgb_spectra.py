"""RGB upsampling: reflectance and emission spectra from sRGB colours (Mallett–Yuksel 2019).

A scene may give a surface or a light as an sRGB triple; the renderer needs a spectrum. The
reflectance is a mix of three smooth basis spectra weighted by the linear sRGB components, so
it lies in [0, 1] and renders back to the same colour under D65.

Public objects
--------------
:func:`srgb_basis_table` (the (471, 3) basis, for upload to the kernels),
:func:`reflectance_from_srgb`, :func:`light_from_rgb`.

References
----------
- Mallett, I., Yuksel, C. (2019). Spectral Primary Decomposition for Rendering with sRGB
  Reflectance. EGSR 2019. DOI 10.2312/sr.20191216.
"""

from __future__ import annotations

import functools

import numpy as np

from spectral.physics._quiet import colour as _colour
from spectral.physics.colour import decode_srgb, xyz_to_linear_srgb
from spectral.physics.illuminants import d65
from spectral.physics.spectrum import WAVELENGTHS_NM, Spectrum, spectrum_to_xyz

@functools.lru_cache(maxsize=None)
def srgb_basis_table() -> np.ndarray:
    """The sRGB → reflectance basis on the grid, shape (471, 3), columns red, green, blue.

    It is the Mallett–Yuksel (2019) basis shipped by colour-science
    (``colour.recovery.MSDS_BASIS_FUNCTIONS_sRGB_MALLETT2019``, 380–780 nm at 5 nm) with
    three changes, each small, each for a reason:

    1. Interpolated linearly to 1 nm (no Sprague overshoot, so values stay in [0, 1]) and
       extended to 360–830 nm by holding the end values constant; the basis is smooth and
       nearly flat at both ends, and a zero tail would darken every surface's violet/red.
    2. Each row divided by its sum, which is 1 up to the table's rounding (1e-5), so a
       white input gives a reflectance of exactly 1.
    3. Re-balanced by a 3×3 matrix, B' = B·(Aᵀ)⁻¹, where row i of A is the linear sRGB of
       basis column i under D65 as integrated by :func:`spectrum_to_xyz`. The published
       basis was fitted under a 5 nm, 380–780 nm integration; on this grid it is off by up
       to 1.2e-3 in linear sRGB, enough to shift dark encoded colours by ~1e-2. A is within
       1e-3 of the identity and has unit column sums (white maps to white), so B' keeps the
       partition of unity and stays inside [0.004, 0.98]. The round trip
       sRGB → reflectance → sRGB under D65 is then exact to rounding.

    Returns
    -------
    numpy.ndarray
        Read-only float64 array, shape (471, 3), every row summing to 1.
    """
    basis = _colour.recovery.MSDS_BASIS_FUNCTIONS_sRGB_MALLETT2019
    table = np.stack(
        [np.interp(WAVELENGTHS_NM, basis.wavelengths, basis.values[:, i]) for i in range(3)],
        axis=1)  # np.interp holds the end values outside 380-780 nm
    table /= table.sum(axis=1, keepdims=True)
    rendered = xyz_to_linear_srgb(spectrum_to_xyz(table.T * d65().values))  # (3, 3): A
    table = table @ np.linalg.inv(rendered.T)
    table.setflags(write=False)
    return table


def _check_rgb(rgb, what: str) -> np.ndarray:
    a = np.asarray(rgb, dtype=np.float64)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be three finite numbers, got {rgb!r}")
    if np.any(a < 0.0) or np.any(a > 1.0):
        raise ValueError(f"{what} components must lie in [0, 1], got {rgb!r}")
    return a


def reflectance_from_srgb(rgb, *, encoded: bool = True) -> Spectrum:
    """A reflectance spectrum that renders as ``rgb`` under D65 (Mallett–Yuksel 2019).

    The reflectance is the basis of :func:`srgb_basis_table` weighted by the *linear* sRGB
    components (``colour.recovery.RGB_to_sd_Mallett2019`` takes linear RGB too), so it
    lies in [0, 1] for any input in [0, 1]³ and is smooth.

    Parameters
    ----------
    rgb : array_like
        Three components in [0, 1]; display-encoded sRGB (as in a colour picker) unless
        ``encoded=False``.
    encoded : bool
        Whether ``rgb`` is IEC 61966-2-1 encoded (decoded before use) or already linear.

    Examples
    --------
    >>> bool(np.allclose(reflectance_from_srgb([1, 1, 1]).values, 1.0))
    True
    """
    a = _check_rgb(rgb, "sRGB colour")
    linear = decode_srgb(a) if encoded else a
    values = np.clip(srgb_basis_table() @ linear, 0.0, 1.0)  # clip: rounding guard only
    return Spectrum(values, f"reflectance sRGB {tuple(float(c) for c in a)}")


def light_from_rgb(rgb, *, encoded: bool = True) -> Spectrum:
    """An emission spectrum whose colour is ``rgb``: Mallett reflectance × unit-luminance D65.

    White gives exactly the D65 shape with luminance 1; other colours are not renormalised,
    so their luminance is the colour's own (about 0.2126 R + 0.7152 G + 0.0722 B in linear
    terms): a grey of linear 0.5 is half as bright as white.

    Parameters
    ----------
    rgb : array_like
        Three components in [0, 1]; encoded sRGB unless ``encoded=False``.
    encoded : bool

    Examples
    --------
    >>> round(light_from_rgb([1, 1, 1]).luminance(), 9)
    1.0
    """
    a = _check_rgb(rgb, "light colour")
    spec = reflectance_from_srgb(a, encoded=encoded) * d65()
    return Spectrum(spec.values, f"light sRGB {tuple(float(c) for c in a)}")


__all__ = ["srgb_basis_table", "reflectance_from_srgb", "light_from_rgb"]
