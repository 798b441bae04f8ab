"""From an XYZ image to display pixels: exposure, gamut mapping, tone mapping, 8-bit sRGB.

Gamut policy
------------
Pure spectral colours lie outside sRGB (negative channels, and channels above 1). The
default, ``gamut_map(..., method="oklch")``, reduces the colour's chroma at constant
*perceptual* hue (Oklab's hue angle h) and constant luminance (CIE Y) by the least amount
that brings every channel into [0, 1]: a 450 nm or 650 nm laser keeps the hue it is seen
with and its brightness, and gives up only saturation. (Mixing toward the grey of the same
luminance, ``method="desaturate"``, keeps Y and the dominant wavelength but shifts the
perceived hue by up to 11° in Oklab, 18° in CIELAB, at 450 and 650 nm.) A colour brighter
than display white (Y > 1) cannot keep its luminance and becomes white (1, 1, 1), the limit
of the same rule as Y → 1, so there is no band at the switch; a colour with Y ≤ 0 becomes
black. ``method="clip"`` clips each channel, which shifts hue and luminance and bands a
rendered spectrum; it is there for comparison. All return a mask of the pixels that were
out of gamut, for reporting the fraction.

Exposure
--------
A number of stops scales the film by 2**stops. :func:`auto_exposure` picks the stops that put
the 99th percentile of the lit pixels' brightest linear sRGB channel at :data:`AUTO_KEY`
(just below display white): for grey that is the luminance, for a saturated spectral colour
more, since green or blue reach the display's edge at a lower luminance than white does, so
a spectrum keeps its colours instead of paling towards white; :func:`clipped_fraction` is
the fraction of pixels brighter than display white after exposure and tone mapping.

Public objects
--------------
:func:`gamut_map`, :data:`GAMUT_TOLERANCE`, :data:`GAMUT_METHODS`, :data:`GAMUT_DEFAULT`,
:func:`tonemap`, :data:`TONEMAPS`, :func:`xyz_image_to_linear_srgb`,
:func:`xyz_image_to_srgb8`, :func:`out_of_gamut_fraction`, :func:`auto_exposure`,
:func:`clipped_fraction`.

References
----------
- IEC 61966-2-1:1999 (sRGB encoding).
- Ottosson, B. (2020). A perceptual color space for image processing (Oklab, OkLCh).
- Reinhard, E. et al. (2002). Photographic tone reproduction for digital images. ACM
  Trans. Graph. 21(3), 267–276.
"""

from __future__ import annotations

import numpy as np

from spectral.physics.colour import (apply_exposure, encode_srgb, luminance_weights,
                                     oklab_lms_matrices, xyz_to_linear_srgb)

# Channels within this distance of [0, 1] are rounding, not out of gamut, for the mask.
GAMUT_TOLERANCE = 1e-6

GAMUT_METHODS = ("oklch", "desaturate", "clip")
GAMUT_DEFAULT = "oklch"
#: What the JSON sidecar says of each method.
GAMUT_DESCRIPTIONS = {
    "oklch": "OkLCh chroma reduced at constant Oklab hue and CIE Y; Y > 1 white",
    "desaturate": "mixed toward the grey of the same CIE Y; Y > 1 white",
    "clip": "each channel clipped to [0, 1]",
}
_BISECTIONS = 24     # halvings of the chroma scale: 6e-8 of it, far below an 8-bit step


def gamut_map(linear_rgb, method: str = GAMUT_DEFAULT) -> tuple[np.ndarray, np.ndarray]:
    """Bring linear sRGB into [0, 1]³ by the project's gamut policy.

    ``"oklch"`` (default): in Oklab, the colour's (a, b) and the cube roots of its LMS are
    scaled toward grey by t ∈ [0, 1] (Oklab hue h = atan2(b, a) unchanged), with lightness
    chosen at each t so that Y stays the colour's luminance; t is the largest value whose
    colour is in [0, 1]³, found by bisection. Y ≥ 1 gives white and Y ≤ 0 black.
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
    method : {"oklch", "desaturate", "clip"}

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
    if method not in GAMUT_METHODS:
        raise ValueError(f"unknown gamut method {method!r}; expected one of {GAMUT_METHODS}")
    y = (rgb @ luminance_weights())[..., None]
    outside = np.any((rgb < 0.0) | (rgb > 1.0), axis=-1, keepdims=True)
    if method == "oklch":
        mapped = rgb.copy()
        pick = outside[..., 0] & (y[..., 0] > 0.0) & (y[..., 0] < 1.0)
        mapped[pick] = _constant_hue(rgb[pick], y[pick])
    else:
        mapped = _desaturate(rgb, y)
    # Where luminance itself is out of range no colour of it is in gamut: black or white.
    mapped = np.where(outside & (y <= 0.0), 0.0, mapped)
    mapped = np.where(outside & (y >= 1.0), 1.0, mapped)
    return np.clip(mapped, 0.0, 1.0), out_of_gamut  # clip: rounding guard only


def _constant_hue(rgb: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Out-of-gamut colours (n, 3) of luminance 0 < y < 1 at the largest in-gamut OkLCh
    chroma of their Oklab hue and luminance.

    With LMS' = cbrt(LMS) = L·(1 + t·q) (q the colour's chromatic direction over its
    lightness, t = 1 the colour, t = 0 grey), LMS = L³·c(t) with c = (1 + t·q)³, and keeping
    Y fixes L³ = Y / (w·c(t)), w the luminance of unit LMS: so rgb(t) = Y·A⁻¹c(t) / (w·c(t))
    needs no root finding, and t is bisected on whether rgb(t) is in gamut.
    """
    m1, m2 = oklab_lms_matrices()
    to_rgb = np.linalg.inv(m1)
    w = luminance_weights() @ to_rgb
    lp = np.cbrt(rgb @ m1.T)
    lightness = (lp @ m2[0])[:, None]          # Oklab L; LMS' = L·(1, 1, 1) + a·u + b·v
    q = lp / np.where(lightness > 0, lightness, 1.0) - 1.0

    def colour_at(t):
        c = (1.0 + t * q) ** 3
        den = c @ w
        with np.errstate(divide="ignore", invalid="ignore"):
            out = y * (c @ to_rgb.T) / den[..., None]
        ok = (den > 0)[..., None] & (out >= 0.0) & (out <= 1.0)
        return out, ok.all(axis=-1)

    lo, hi = np.zeros((len(rgb), 1)), np.ones((len(rgb), 1))
    for _ in range(_BISECTIONS):
        mid = (lo + hi) / 2
        _, ok = colour_at(mid)
        lo = np.where(ok[:, None], mid, lo)
        hi = np.where(ok[:, None], hi, mid)
    out, _ = colour_at(lo)
    return np.where(lightness > 0, out, y)     # no lightness, no hue: the grey of Y


def _desaturate(rgb: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The least mix toward (Y, Y, Y) that brings every channel into [0, 1]."""
    # The ratios are only used where their condition holds; elsewhere they may be 0/0.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        s_low = np.where(rgb < 0.0, rgb / (rgb - y), 0.0)
        s_high = np.where(rgb > 1.0, (rgb - 1.0) / (rgb - y), 0.0)
    s = np.max(np.maximum(s_low, s_high), axis=-1, keepdims=True)
    return (1.0 - s) * rgb + s * y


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
    if not np.isfinite(exposure_stops):
        raise ValueError(f"exposure_stops must be a finite number, got {exposure_stops!r}")
    return xyz_to_linear_srgb(tonemap(apply_exposure(xyz, exposure_stops), tonemap_method),
                              white=white)


def xyz_image_to_linear_srgb(xyz_image, exposure_stops: float = 0.0,
                             gamut: str | None = GAMUT_DEFAULT, white: str = "D65") -> np.ndarray:
    """XYZ image → exposed, white-balanced, gamut-mapped linear sRGB.

    Parameters
    ----------
    xyz_image : array_like
        Shape (H, W, 3) (any (..., 3) works), the film's XYZ on the module's scale.
    exposure_stops : float
    gamut : {"oklch", "desaturate", "clip"} or None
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


def xyz_image_to_srgb8(xyz_image, exposure_stops: float = 0.0,
                       gamut: str | None = GAMUT_DEFAULT, white: str = "D65",
                       tonemap: str = "none") -> np.ndarray:
    """XYZ image → 8-bit display sRGB (IEC 61966-2-1 encoded), shape (H, W, 3) uint8.

    Same parameters as :func:`xyz_image_to_linear_srgb`; with ``gamut=None`` the channels
    are clipped when quantised.

    Examples
    --------
    >>> from spectral.physics.illuminants import d65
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
    >>> from spectral.physics.illuminants import d65, laser
    >>> img = np.stack([d65().to_xyz(), laser(520.0).to_xyz() * 0.2])[None]
    >>> out_of_gamut_fraction(img)
    0.5
    """
    rgb = _image_linear(xyz_image, exposure_stops, white)
    _, mask = gamut_map(rgb, "clip")
    return float(mask.mean()) if mask.size else 0.0


# Exposure ----------------------------------------------------------------------------------

AUTO_PERCENTILE = 99.0   # of the lit pixels' brightest linear sRGB channel ...
AUTO_KEY = 0.9           # ... put just below display white
AUTO_DECIMALS = 2        # stops are rounded to 1/100, so the JSON's value redoes the PNG


def auto_exposure(xyz_image) -> float:
    """Stops that put the 99th percentile of the lit pixels' brightest linear sRGB channel
    (D65) at :data:`AUTO_KEY`.

    "Lit" is Y > 0: a forward-traced spectrum on a dark screen is exposed for the light, not
    for the black around it. An image with no light gets 0 stops. For grey pixels the
    channel is the luminance Y.

    Examples
    --------
    >>> grey = np.array([0.95047, 1.0, 1.08883])          # D65 white: R = G = B = Y
    >>> img = np.linspace(0.0, 4.0, 100).reshape(10, 10, 1) * grey
    >>> auto_exposure(img)
    -2.14
    """
    xyz = np.asarray(xyz_image, np.float64)
    y = xyz[..., 1]
    lit = np.isfinite(y) & (y > 0.0)
    if not lit.any():
        return 0.0
    brightest = xyz_to_linear_srgb(xyz[lit]).max(axis=-1)
    key = float(np.percentile(brightest, AUTO_PERCENTILE))
    if not key > 0.0:
        return 0.0
    return round(float(np.log2(AUTO_KEY / key)), AUTO_DECIMALS) + 0.0


def clipped_fraction(xyz_image, exposure_stops: float = 0.0, tonemap_method: str = "none",
                     tolerance: float = 1e-3) -> float:
    """Fraction of pixels brighter than display white (exposed, tone-mapped Y > 1), which
    the gamut mapping can only show as white.

    Examples
    --------
    >>> img = np.zeros((1, 4, 3)); img[0, :, 1] = [0.5, 0.9, 1.5, 3.0]
    >>> clipped_fraction(img), clipped_fraction(img, -1.0), clipped_fraction(img, 0, "reinhard")
    (0.5, 0.25, 0.0)
    """
    xyz = np.asarray(xyz_image, np.float64)
    if xyz.size == 0:
        return 0.0
    y = tonemap(apply_exposure(xyz, exposure_stops), tonemap_method)[..., 1]
    return float(np.mean(y > 1.0 + tolerance))


__all__ = [
    "GAMUT_TOLERANCE", "GAMUT_METHODS", "GAMUT_DEFAULT", "GAMUT_DESCRIPTIONS", "gamut_map",
    "TONEMAPS", "tonemap", "xyz_image_to_linear_srgb", "xyz_image_to_srgb8",
    "out_of_gamut_fraction", "AUTO_PERCENTILE", "AUTO_KEY", "auto_exposure",
    "clipped_fraction",
]
