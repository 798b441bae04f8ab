"""CIE XYZ → linear sRGB → display sRGB: the project's colour space conversions.

XYZ is on the scale of :func:`spectral.physics.spectrum.spectrum_to_xyz` (Y = 1 is display
white at exposure 0); :func:`apply_exposure` scales by 2**stops. Gamut and tone mapping of
whole images are in :mod:`spectral.physics.display`.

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

Public objects
--------------
:func:`luminance_weights`, :func:`xyz_to_linear_srgb`, :func:`linear_srgb_to_xyz`,
:func:`encode_srgb`, :func:`decode_srgb`, :func:`apply_exposure`, :func:`srgb_chromaticities`,
:func:`linear_srgb_to_oklab`, :func:`oklab_to_linear_srgb`, :func:`oklab_lms_matrices`.

Oklab
-----
Ottosson's Oklab (2020), with colour-science's matrices, except that the rows of the XYZ →
LMS matrix are scaled so that this module's D65 white (the one that is RGB (1, 1, 1)) has
LMS (1, 1, 1), and the LMS' → Lab rows sum exactly to 1, 0, 0: greys then have a = b = 0
exactly. Both changes are below 2e-4 of an entry.

References
----------
- IEC 61966-2-1:1999 Multimedia systems and equipment – Colour measurement and management –
  Part 2-1: Default RGB colour space – sRGB.
- Moroney, N. et al. (2002). The CIECAM02 color appearance model. IS&T/SID CIC 10
  (CAT02).
- Ottosson, B. (2020). A perceptual color space for image processing (Oklab).
"""

from __future__ import annotations

import functools

import numpy as np

from spectral.physics._quiet import colour as _colour
from spectral.physics.illuminants import named
from spectral.physics.spectrum import spectrum_to_xyz


@functools.lru_cache(maxsize=None)
def _white_xyz(name: str) -> np.ndarray:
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
    >>> from spectral.physics.illuminants import d65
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


def srgb_chromaticities() -> tuple[float, ...]:
    """(xr, yr, xg, yg, xb, yb, xw, yw): the sRGB primaries and this module's D65 white,
    as an OpenEXR ``chromaticities`` attribute wants them."""
    prim = np.asarray(_colour.RGB_COLOURSPACES["sRGB"].primaries, np.float64).reshape(-1)
    white = _colour.XYZ_to_xy(_white_xyz("D65"))
    return tuple(float(v) for v in (*prim, *white))


# Oklab -------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def oklab_lms_matrices() -> tuple[np.ndarray, np.ndarray]:
    """(linear sRGB → LMS, LMS' → Lab): Oklab's two matrices, the first through XYZ with
    its rows scaled so RGB (1, 1, 1) is LMS (1, 1, 1) (see the module docstring)."""
    ok = _colour.models.oklab
    m1 = np.asarray(ok.MATRIX_1_XYZ_TO_LMS, np.float64) @ _rgb_to_xyz_matrix()
    m1 = m1 / m1.sum(axis=1, keepdims=True)
    m2 = np.array(ok.MATRIX_2_LMS_TO_LAB, np.float64)
    # the published rows sum to 1, 0, 0 to 8 digits: make it exact, so greys have a = b = 0
    m2[0] /= m2[0].sum()
    m2[1:] -= m2[1:].sum(axis=1, keepdims=True) / 3
    for m in (m1, m2):
        m.setflags(write=False)
    return m1, m2


def linear_srgb_to_oklab(rgb) -> np.ndarray:
    """Linear sRGB → Oklab (L, a, b), vectorised over (..., 3); unclipped input is fine.

    Examples
    --------
    >>> [round(float(c), 12) + 0.0 for c in linear_srgb_to_oklab([0.5, 0.5, 0.5])]
    [0.793700525984, 0.0, 0.0]
    """
    m1, m2 = oklab_lms_matrices()
    return np.cbrt(np.asarray(rgb, np.float64) @ m1.T) @ m2.T


def oklab_to_linear_srgb(lab) -> np.ndarray:
    """Oklab → linear sRGB, the inverse of :func:`linear_srgb_to_oklab`."""
    m1, m2 = oklab_lms_matrices()
    lms = (np.asarray(lab, np.float64) @ np.linalg.inv(m2).T) ** 3
    return lms @ np.linalg.inv(m1).T


__all__ = [
    "luminance_weights", "xyz_to_linear_srgb", "linear_srgb_to_xyz", "encode_srgb",
    "decode_srgb", "apply_exposure", "srgb_chromaticities", "oklab_lms_matrices",
    "linear_srgb_to_oklab", "oklab_to_linear_srgb",
]
