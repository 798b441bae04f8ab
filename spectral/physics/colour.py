"""Spectrum → CIE XYZ → linear sRGB → display sRGB: the project's colour pipeline.

Exposure convention
-------------------
For a spectral radiance L(λ) sampled on :data:`spectral.physics.spectrum.WAVELENGTHS_NM`
(360–830 nm, 1 nm)::

    XYZ = Σ L(λᵢ) cmf(λᵢ) Δλ / Σ ȳ(λᵢ) Δλ,      Δλ = 1 nm

with the CIE 1931 2° colour-matching functions from colour-science, which are tabulated on
exactly this grid (no interpolation). So a flat spectrum of value 1 (illuminant E) has
Y = 1, a unit-luminance D65 has Y = 1, and a perfect white reflector under a unit-luminance
light has Y = 1. The sum is colour-science's ``"Integration"`` method with
k = 1 / Σ ȳ Δλ, i.e. values on the [0, 1] scale, not colour's default [0, 100]. Y = 1 is
display white at exposure 0; :func:`apply_exposure` scales by 2**stops.

White balance
-------------
Linear sRGB uses the BT.709 primaries with D65 white, and the default is *no* adaptation:
images are D65-balanced, so D65 light on a white surface is (1, 1, 1) and illuminant E
looks faintly pink. ``white="E"`` (or ``"A"``) first adapts from that illuminant to D65
(von Kries scaling in CAT02 space), making it neutral instead.

The XYZ → RGB matrix is the normalised primary matrix of the sRGB primaries with the white
point of D65 *as integrated on this grid* (xy 0.31273, 0.32902), rather than the rounded
IEC 61966-2-1 matrix (white 0.3127, 0.3290). The two differ by < 4e-4 per entry; this one
maps D65 to exactly (1, 1, 1), so the white furnace and the RGB upsampling round trip are
exact.

Gamut policy
------------
Pure spectral colours lie outside sRGB (negative channels, and channels above 1). The
default, ``gamut_map(..., method="desaturate")``, mixes an out-of-gamut colour toward the
grey of the *same luminance*, (Y, Y, Y), by the least amount that brings every channel into
[0, 1]. Mixing with grey at constant Y keeps Y and the hue (the chromaticity moves along the
line to the white point, so the dominant wavelength is kept); only saturation is given up.
A colour brighter than display white (Y > 1) cannot keep its luminance and becomes white
(1, 1, 1), which is the limit of the same rule as Y → 1, so there is no band at the
switch; a colour with Y ≤ 0 becomes black. ``method="clip"`` clips each channel, which
shifts hue and luminance and bands a rendered spectrum; it is there for comparison.
Both return a mask of the pixels that were out of gamut, for reporting the fraction.

Public objects
--------------
:func:`cmf_table`, :data:`CMF_Y_INTEGRAL`, :func:`spectrum_to_xyz`,
:func:`xyz_to_linear_srgb`, :func:`linear_srgb_to_xyz`, :func:`encode_srgb`,
:func:`decode_srgb`, :func:`apply_exposure`, :func:`gamut_map`,
:func:`xyz_image_to_linear_srgb`, :func:`xyz_image_to_srgb8`, :func:`out_of_gamut_fraction`.

References
----------
- CIE 015:2018 Colorimetry, 4th ed. DOI 10.25039/TR.015.2018.
- IEC 61966-2-1:1999 Multimedia systems and equipment – Colour measurement and management –
  Part 2-1: Default RGB colour space – sRGB.
- Moroney, N. et al. (2002). The CIECAM02 color appearance model. IS&T/SID CIC 10
  (CAT02).
"""

from __future__ import annotations

import functools

import numpy as np

from spectral.physics._quiet import colour as _colour
from spectral.physics.spectrum import N_WAVELENGTHS, STEP_NM, WAVELENGTHS_NM, Spectrum

_CIE_1931 = "CIE 1931 2 Degree Standard Observer"

# Channels within this distance of [0, 1] are rounding, not out of gamut, for the mask.
GAMUT_TOLERANCE = 1e-6

GAMUT_METHODS = ("desaturate", "clip")


def _load_cmfs() -> np.ndarray:
    cmfs = _colour.MSDS_CMFS[_CIE_1931]
    shape = _colour.SpectralShape(WAVELENGTHS_NM[0], WAVELENGTHS_NM[-1], STEP_NM)
    if cmfs.shape != shape:  # colour ships 360-830 nm at 1 nm; align only if that changes
        cmfs = cmfs.copy().align(shape)
    table = np.array(cmfs.values, dtype=np.float64)
    table.setflags(write=False)
    return table


_CMFS = _load_cmfs()

#: ∫ȳ dλ on the grid, in nm (Σ ȳ(λᵢ)·Δλ ≈ 106.857 nm).
CMF_Y_INTEGRAL = float(_CMFS[:, 1].sum() * STEP_NM)


def cmf_table() -> np.ndarray:
    """CIE 1931 2° colour-matching functions on the grid.

    Returns
    -------
    numpy.ndarray
        float64, shape (471, 3), columns x̄, ȳ, z̄ at :data:`WAVELENGTHS_NM` (a copy, for
        uploading to the kernels).

    Examples
    --------
    >>> t = cmf_table()
    >>> t.shape, round(float(t[WAVELENGTHS_NM == 555.0, 1][0]), 4)
    ((471, 3), 1.0)
    """
    return _CMFS.copy()


def spectrum_to_xyz(spectrum_or_values) -> np.ndarray:
    """CIE XYZ of a spectral radiance under the module's normalisation.

    XYZ = Σ L(λᵢ) cmf(λᵢ) / Σ ȳ(λᵢ) over the 1 nm grid.

    Parameters
    ----------
    spectrum_or_values : Spectrum or array_like
        A :class:`~spectral.physics.spectrum.Spectrum`, or values of shape (..., 471).

    Returns
    -------
    numpy.ndarray
        Shape (..., 3).

    Examples
    --------
    >>> [round(float(v), 4) for v in spectrum_to_xyz(np.ones(471))]
    [1.0001, 1.0, 1.0003]
    """
    if isinstance(spectrum_or_values, Spectrum):
        values = spectrum_or_values.values
    else:
        values = np.asarray(spectrum_or_values, dtype=np.float64)
    if values.shape[-1:] != (N_WAVELENGTHS,):
        raise ValueError(f"spectral values must have a last axis of {N_WAVELENGTHS}, "
                         f"got shape {values.shape}")
    return values @ _CMFS * (STEP_NM / CMF_Y_INTEGRAL)


# XYZ <-> linear sRGB -----------------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def _white_xyz(name: str) -> np.ndarray:
    from spectral.physics.spectrum import named

    return spectrum_to_xyz(named(name))


@functools.lru_cache(maxsize=None)
def _rgb_to_xyz_matrix() -> np.ndarray:
    primaries = _colour.RGB_COLOURSPACES["sRGB"].primaries
    m = _colour.models.normalised_primary_matrix(primaries, _colour.XYZ_to_xy(_white_xyz("D65")))
    m = np.array(m, dtype=np.float64)
    m.setflags(write=False)
    return m


@functools.lru_cache(maxsize=None)
def _xyz_to_rgb_matrix(white: str) -> np.ndarray:
    m = np.linalg.inv(_rgb_to_xyz_matrix())
    key = _white_key(white)
    if key != "d65":
        cat = _colour.adaptation.matrix_chromatic_adaptation_VonKries(
            _white_xyz(key), _white_xyz("d65"), transform="CAT02")
        m = m @ cat
    m.setflags(write=False)
    return m


def _white_key(white: str) -> str:
    key = str(white).strip().lower()
    if key not in ("d65", "a", "e", "white"):
        raise ValueError(f"unknown white {white!r}; expected 'D65' (no adaptation), 'E' or 'A'")
    return "e" if key == "white" else key


def luminance_weights() -> np.ndarray:
    """Y of linear sRGB: the weights (≈ 0.2126, 0.7152, 0.0722), summing to exactly 1."""
    return _rgb_to_xyz_matrix()[1].copy()


def xyz_to_linear_srgb(xyz, white: str = "D65") -> np.ndarray:
    """CIE XYZ → linear sRGB (BT.709 primaries, D65 white), vectorised over (..., 3).

    Parameters
    ----------
    xyz : array_like
        Shape (..., 3), on the module's [0, 1] scale (Y = 1 is display white).
    white : {"D65", "E", "A"}
        The scene illuminant to render as neutral. ``"D65"`` (default) applies no
        adaptation: the image is D65-balanced. ``"E"``/``"A"`` adapt from that illuminant to
        D65 by von Kries scaling in CAT02 space first.

    Returns
    -------
    numpy.ndarray
        Shape (..., 3), float64, unclipped (may be negative or above 1).

    Examples
    --------
    >>> from spectral.physics.spectrum import d65
    >>> [round(float(c), 9) for c in xyz_to_linear_srgb(d65().to_xyz())]
    [1.0, 1.0, 1.0]
    """
    return np.asarray(xyz, dtype=np.float64) @ _xyz_to_rgb_matrix(white).T


def linear_srgb_to_xyz(rgb) -> np.ndarray:
    """Linear sRGB → CIE XYZ (no adaptation; the inverse of the ``white="D65"`` case).

    Examples
    --------
    >>> [round(float(c), 4) for c in linear_srgb_to_xyz([1.0, 1.0, 1.0])]
    [0.9505, 1.0, 1.0888]
    """
    return np.asarray(rgb, dtype=np.float64) @ _rgb_to_xyz_matrix().T


# Transfer function -------------------------------------------------------------------------


def encode_srgb(linear) -> np.ndarray:
    """IEC 61966-2-1 encoding: 12.92·x for x ≤ 0.0031308, else 1.055·x^(1/2.4) − 0.055.

    Negative values are encoded as −encode(−x), so the curve is odd and invertible for
    unclipped linear data.

    Examples
    --------
    >>> round(float(encode_srgb(0.5)), 6)
    0.735357
    """
    x = np.asarray(linear, dtype=np.float64)
    a = np.abs(x)
    y = np.where(a <= 0.0031308, 12.92 * a, 1.055 * np.power(a, 1.0 / 2.4) - 0.055)
    return np.copysign(y, x)


def decode_srgb(encoded) -> np.ndarray:
    """Inverse of :func:`encode_srgb`: V/12.92 for V ≤ 0.04045, else ((V + 0.055)/1.055)^2.4.

    Examples
    --------
    >>> round(float(decode_srgb(0.735357)), 6)
    0.5
    """
    v = np.asarray(encoded, dtype=np.float64)
    a = np.abs(v)
    y = np.where(a <= 0.04045, a / 12.92, np.power((a + 0.055) / 1.055, 2.4))
    return np.copysign(y, v)


def apply_exposure(xyz, stops: float = 0.0) -> np.ndarray:
    """Scale by 2**stops (+1 stop doubles the image's brightness)."""
    return np.asarray(xyz, dtype=np.float64) * (2.0 ** float(stops))


# Gamut mapping -----------------------------------------------------------------------------


def gamut_map(linear_rgb, method: str = "desaturate") -> tuple[np.ndarray, np.ndarray]:
    """Bring linear sRGB into [0, 1]³ by the project's gamut policy.

    ``"desaturate"``: rgb' = (1 − s)·rgb + s·(Y, Y, Y) with Y the colour's luminance and
    s ∈ [0, 1] the least value that puts every channel in [0, 1]: per channel
    s ≥ c/(c − Y) for c < 0 and s ≥ (c − 1)/(c − Y) for c > 1. This keeps Y and the hue
    (and the dominant wavelength) exactly whenever 0 < Y < 1; Y ≥ 1 gives white and Y ≤ 0
    black (see the module docstring). In-gamut colours are returned unchanged.
    ``"clip"``: per-channel clip to [0, 1].

    Parameters
    ----------
    linear_rgb : array_like
        Shape (..., 3).
    method : {"desaturate", "clip"}

    Returns
    -------
    rgb : numpy.ndarray
        Shape (..., 3), float64, every value in [0, 1].
    out_of_gamut : numpy.ndarray
        Shape (...,), bool: some channel was below 0 or above 1 by more than
        :data:`GAMUT_TOLERANCE`.

    Examples
    --------
    >>> rgb, oog = gamut_map([[-0.1, 0.5, 0.2]])
    >>> bool(oog[0]), bool(np.all(rgb >= 0))
    (True, True)
    """
    rgb = np.asarray(linear_rgb, dtype=np.float64)
    if rgb.shape[-1:] != (3,):
        raise ValueError(f"linear_rgb must have a last axis of 3, got shape {rgb.shape}")
    out_of_gamut = np.any((rgb < -GAMUT_TOLERANCE) | (rgb > 1.0 + GAMUT_TOLERANCE), axis=-1)
    if method == "clip":
        return np.clip(rgb, 0.0, 1.0), out_of_gamut
    if method != "desaturate":
        raise ValueError(f"unknown gamut method {method!r}; expected one of {GAMUT_METHODS}")

    y = (rgb @ luminance_weights())[..., None]
    # The ratios are only used where their condition holds; elsewhere they may be 0/0.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        s_low = np.where(rgb < 0.0, rgb / (rgb - y), 0.0)
        s_high = np.where(rgb > 1.0, (rgb - 1.0) / (rgb - y), 0.0)
    s = np.max(np.maximum(s_low, s_high), axis=-1, keepdims=True)
    mapped = (1.0 - s) * rgb + s * y
    outside = np.any((rgb < 0.0) | (rgb > 1.0), axis=-1, keepdims=True)
    # Where luminance itself is out of range no mix reaches the gamut: black or white.
    mapped = np.where(outside & (y <= 0.0), 0.0, mapped)
    mapped = np.where(outside & (y >= 1.0), 1.0, mapped)
    return np.clip(mapped, 0.0, 1.0), out_of_gamut  # clip: rounding guard only


# Images ------------------------------------------------------------------------------------


TONEMAPS = ("none", "reinhard")


def tonemap(xyz, method: str = "none") -> np.ndarray:
    """Compress a high dynamic range at constant chromaticity.

    ``"reinhard"`` scales each pixel's XYZ by 1/(1 + Y) (Reinhard et al. 2002, on luminance
    only), so Y' = Y/(1 + Y) < 1 and x, y are kept: a caustic's bright core keeps its hue
    instead of clipping to white. ``"none"`` returns the input.
    """
    xyz = np.asarray(xyz, dtype=np.float64)
    if method == "none":
        return xyz
    if method != "reinhard":
        raise ValueError(f"tonemap must be one of {TONEMAPS}, got {method!r}")
    y = np.maximum(xyz[..., 1:2], 0.0)
    return xyz / (1.0 + y)


def _image_linear(xyz_image, exposure_stops: float, white: str,
                  tonemap_method: str = "none") -> np.ndarray:
    xyz = np.asarray(xyz_image, dtype=np.float64)
    if xyz.shape[-1:] != (3,):
        raise ValueError(f"XYZ image must have a last axis of 3, got shape {xyz.shape}")
    if not np.all(np.isfinite(xyz)):
        bad = int(np.count_nonzero(~np.isfinite(xyz).all(axis=-1)))
        raise ValueError(f"XYZ image has {bad} pixel(s) with NaN or infinite values")
    return xyz_to_linear_srgb(tonemap(apply_exposure(xyz, exposure_stops), tonemap_method),
                              white=white)


def xyz_image_to_linear_srgb(xyz_image, exposure_stops: float = 0.0,
                             gamut: str | None = "desaturate", white: str = "D65") -> np.ndarray:
    """XYZ image → exposed, white-balanced, gamut-mapped linear sRGB.

    Parameters
    ----------
    xyz_image : array_like
        Shape (H, W, 3) (any (..., 3) works), the film's XYZ on the module's scale.
    exposure_stops : float
    gamut : {"desaturate", "clip"} or None
        Passed to :func:`gamut_map`; None keeps the unmapped values (for a linear
        archive of the raw image).
    white : {"D65", "E", "A"}
        See :func:`xyz_to_linear_srgb`.

    Returns
    -------
    numpy.ndarray
        float32, same shape.

    Raises
    ------
    ValueError
        On NaN or infinite pixels: they mean a bug upstream and are not hidden.
    """
    rgb = _image_linear(xyz_image, exposure_stops, white)
    if gamut is not None:
        rgb, _ = gamut_map(rgb, gamut)
    return rgb.astype(np.float32)


def xyz_image_to_srgb8(xyz_image, exposure_stops: float = 0.0, gamut: str | None = "desaturate",
                       white: str = "D65", tonemap: str = "none") -> np.ndarray:
    """XYZ image → 8-bit display sRGB (IEC 61966-2-1 encoded), shape (H, W, 3) uint8.

    Same parameters as :func:`xyz_image_to_linear_srgb`; with ``gamut=None`` the channels
    are clipped when quantised.

    Examples
    --------
    >>> from spectral.physics.spectrum import d65
    >>> xyz_image_to_srgb8(d65().to_xyz()[None, None, :]).tolist()
    [[[255, 255, 255]]]
    """
    rgb = _image_linear(xyz_image, exposure_stops, white, tonemap)
    if gamut is not None:
        rgb, _ = gamut_map(rgb, gamut)
    encoded = encode_srgb(np.clip(rgb, 0.0, 1.0))
    return np.rint(encoded * 255.0).astype(np.uint8)


def out_of_gamut_fraction(xyz_image, exposure_stops: float = 0.0, white: str = "D65") -> float:
    """Fraction of pixels whose linear sRGB (after exposure and white) leaves [0, 1]³.

    Examples
    --------
    >>> from spectral.physics.spectrum import d65, laser
    >>> img = np.stack([d65().to_xyz(), laser(520.0).to_xyz() * 0.2])[None]
    >>> out_of_gamut_fraction(img)
    0.5
    """
    rgb = _image_linear(xyz_image, exposure_stops, white)
    _, mask = gamut_map(rgb, "clip")
    return float(mask.mean()) if mask.size else 0.0


__all__ = [
    "CMF_Y_INTEGRAL", "GAMUT_TOLERANCE", "GAMUT_METHODS", "cmf_table", "spectrum_to_xyz",
    "luminance_weights", "xyz_to_linear_srgb", "linear_srgb_to_xyz", "encode_srgb",
    "decode_srgb", "apply_exposure", "gamut_map", "xyz_image_to_linear_srgb",
    "xyz_image_to_srgb8", "out_of_gamut_fraction",
]
