"""From an XYZ image to display pixels: gamut mapping, tone mapping, 8-bit sRGB.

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
:func:`gamut_map`, :data:`GAMUT_TOLERANCE`, :data:`GAMUT_METHODS`, :func:`tonemap`,
:data:`TONEMAPS`, :func:`xyz_image_to_linear_srgb`, :func:`xyz_image_to_srgb8`,
:func:`out_of_gamut_fraction`.

References
----------
- IEC 61966-2-1:1999 (sRGB encoding).
- Reinhard, E. et al. (2002). Photographic tone reproduction for digital images. ACM
  Trans. Graph. 21(3), 267–276.
"""

from __future__ import annotations

import numpy as np

from spectral.physics.colour import (apply_exposure, encode_srgb, luminance_weights,
                                     xyz_to_linear_srgb)

# Channels within this distance of [0, 1] are rounding, not out of gamut, for the mask.
GAMUT_TOLERANCE = 1e-6

GAMUT_METHODS = ("desaturate", "clip")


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


__all__ = [
    "GAMUT_TOLERANCE", "GAMUT_METHODS", "gamut_map", "TONEMAPS", "tonemap",
    "xyz_image_to_linear_srgb", "xyz_image_to_srgb8", "out_of_gamut_fraction",
]
