"""The formats a render is written in, chosen by the output's suffix.

========  =======================================================  ======================
suffix    what                                                     files written
========  =======================================================  ======================
``.png``  display sRGB, 8 bit (exposed, tone- and gamut-mapped)    X.png, X.npy, X.json
``.exr``  OpenEXR, linear float32, colour space in the header      X.exr, X.json
``.npy``  linear CIE XYZ, float32, (H, W, 3)                       X.npy, X.json
========  =======================================================  ======================

The JSON sidecar holds the render's metadata (scene, size, spp, seed, seconds, exposure,
tone map, gamut mapping, ...). Linear outputs hold the film as it is: no exposure, no tone
or gamut mapping. An EXR holds either linear sRGB (channels R, G, B, sRGB primaries and this
project's D65 white in ``chromaticities``; negative values kept) or CIE XYZ, stored as
OpenEXR says XYZ is stored: X, Y, Z in channels R, G, B with the ``chromaticities`` of the
XYZ primaries (1, 0), (0, 1), (0, 0) and white (1/3, 1/3).

Every file is encoded here to bytes and written by :mod:`spectral.output` with
ordinary writes, so a full disk is an error with its errno, never a half-written file (the
OpenEXR library does not report a failed write of its own).
"""

from __future__ import annotations

import io

import imageio.v3 as iio
import numpy as np

from spectral.errors import UserError
from spectral.physics.colour import srgb_chromaticities, xyz_to_linear_srgb
from spectral.output import EXR_CHANNELS, FORMATS, output_paths  # noqa: F401

XYZ_CHROMATICITIES = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0 / 3.0, 1.0 / 3.0)


def png_bytes(srgb8: np.ndarray) -> bytes:
    """An 8-bit RGB image as PNG bytes."""
    return iio.imwrite("<bytes>", np.ascontiguousarray(srgb8, np.uint8), extension=".png")


def exr_bytes(xyz: np.ndarray, channels: str = "srgb", attributes: dict | None = None) -> bytes:
    """The film ``xyz`` (H, W, 3) as an OpenEXR file (ZIP, float32), in memory.

    ``channels``: ``"srgb"`` for linear sRGB in R, G, B, ``"xyz"`` for CIE XYZ stored as
    OpenEXR's convention has it (see the module docstring). ``attributes`` are added to the
    header (strings and numbers).
    """
    if channels not in EXR_CHANNELS:
        raise UserError(f"EXR channels must be one of {', '.join(EXR_CHANNELS)} "
                        f"(got {channels!r})")
    try:
        import OpenEXR  # a compiled extension: a missing one is one line, not an ImportError
    except ImportError:
        raise UserError("writing .exr needs the OpenEXR package: pip install OpenEXR") from None
    xyz = np.asarray(xyz, np.float64)
    data = xyz_to_linear_srgb(xyz) if channels == "srgb" else xyz
    chroma = srgb_chromaticities() if channels == "srgb" else XYZ_CHROMATICITIES
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage,
              "chromaticities": tuple(float(c) for c in chroma), **(attributes or {})}
    planes = {name: np.ascontiguousarray(data[..., k], np.float32)
              for k, name in enumerate("RGB")}
    buf = io.BytesIO()
    with OpenEXR.File(header, planes) as f:
        f.write(buf)
    return buf.getvalue()


def read_exr(path) -> tuple[np.ndarray, dict]:
    """(H, W, 3) float32 R, G, B and the header of an EXR this module wrote (for tests and
    notebooks)."""
    import OpenEXR

    with OpenEXR.File(str(path), separate_channels=True) as f:
        ch = f.channels()
        img = np.stack([ch[c].pixels for c in "RGB"], axis=-1)
        return img, dict(f.header())
