"""A rendered raster frame and its writing as an sRGB PNG.

Images are linear RGB floats; :func:`to_srgb8` clamps to [0, 1] and sRGB-encodes for display,
and :func:`save_png` writes through the project's one atomic writer
(:func:`spectral.output.atomic_write`), so no half-written PNG is ever left behind.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path

import imageio.v3 as iio
import numpy as np

from spectral.output import write_bytes


@dataclass
class RasterResult:
    """A rendered frame.

    ``image`` is (H, W, 3) linear RGB. The buffers are per sample, at ``ssaa`` times the
    resolution (the same as the image when ``ssaa == 1``): ``intensity`` the shaded linear RGB
    before the box filter, ``ndc_z`` the z-buffer (NDC depth, 3 on the background), ``depth``
    the distance along the camera's axis (inf on the background), ``face_id`` the visible face
    of the mesh (−1 on the background), ``normal``
    the shading normal (Phong: interpolated and renormalised; flat: the face normal; Gouraud:
    the interpolated vertex normal, renormalised), all turned towards the viewer.
    """

    image: np.ndarray
    intensity: np.ndarray
    ndc_z: np.ndarray
    face_id: np.ndarray
    normal: np.ndarray
    shading: str
    ssaa: int
    near: float
    far: float
    orthographic: bool
    timings: dict = field(default_factory=dict)

    @functools.cached_property
    def depth(self) -> np.ndarray:
        """Distance along the camera's axis (inf on the background), from the z-buffer."""
        z = self.ndc_z.astype(np.float64)
        n, f = self.near, self.far
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.orthographic:
                d = (z * (f - n) + (f + n)) / 2
            else:
                d = 2 * f * n / ((f + n) - z * (f - n))
        return np.where(self.face_id >= 0, d, np.inf)

    def luminance(self) -> np.ndarray:
        """Rec. 709 / sRGB luminance of the linear image, (H, W)."""
        return self.image @ np.array([0.2126, 0.7152, 0.0722], np.float32)

    def save_png(self, path) -> Path:
        """Write the image as an sRGB PNG (see :func:`save_png`)."""
        return save_png(self.image, path)


def to_srgb8(image: np.ndarray) -> np.ndarray:
    """Linear RGB → 8-bit display sRGB (clamped to [0, 1], IEC 61966-2-1 encoded)."""
    lin = np.clip(np.nan_to_num(np.asarray(image, np.float64)), 0.0, 1.0)
    enc = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * np.power(lin, 1 / 2.4) - 0.055)
    return np.round(enc * 255.0).astype(np.uint8)


def save_png(image: np.ndarray, path) -> Path:
    """Write a linear RGB image as an sRGB PNG, atomically (temp file beside it, then rename).

    The PNG is encoded in memory and written with ordinary writes, so a full disk is one
    :class:`~spectral.output.OutputError` (imageio writing to a file itself reports
    the failure again, with a traceback, when it is collected)."""
    data = iio.imwrite("<bytes>", to_srgb8(image), extension=".png")
    return write_bytes(path, data)
