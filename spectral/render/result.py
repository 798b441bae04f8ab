"""The result of a render: the mean XYZ per pixel, what it took, and how to write it."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spectral.errors import UserError
from spectral.render.output import atomic_group

ROW_BAND = 256   # rows converted at a time when writing images


@dataclass
class RenderResult:
    """A finished (or stopped) render.

    ``xyz`` is (H, W, 3) CIE XYZ, float64: the mean over each pixel's samples, plus the
    light-traced image where the integrator has one. ``samples`` holds each pixel's camera
    samples (photons for a light-only render). ``interrupted`` is True when a signal or a
    ``stop`` request ended the render early; ``signal`` then names it.
    """

    xyz: np.ndarray
    samples: np.ndarray
    seconds: float
    rays: int
    scene_name: str
    seed: int
    exposure_stops: float = 0.0
    interrupted: bool = False
    extra: dict = field(default_factory=dict)
    tonemap: str = "none"
    signal: str | None = None

    @property
    def spp(self) -> int:
        return int(self.samples.min()) if self.samples.size else 0

    def linear_srgb(self, exposure_stops: float | None = None) -> np.ndarray:
        from spectral.physics.display import xyz_image_to_linear_srgb

        e = self.exposure_stops if exposure_stops is None else exposure_stops
        return xyz_image_to_linear_srgb(self.xyz, exposure_stops=e, gamut=None)

    def srgb8(self, exposure_stops: float | None = None) -> np.ndarray:
        """Display sRGB, converted in bands of rows so a 4K image needs little memory."""
        from spectral.physics.display import xyz_image_to_srgb8

        e = self.exposure_stops if exposure_stops is None else exposure_stops
        out = np.empty(self.xyz.shape, np.uint8)
        for r0 in range(0, self.xyz.shape[0], ROW_BAND):
            out[r0:r0 + ROW_BAND] = xyz_image_to_srgb8(self.xyz[r0:r0 + ROW_BAND],
                                                       exposure_stops=e, tonemap=self.tonemap)
        return out

    def out_of_gamut_fraction(self) -> float:
        """Fraction of pixels outside sRGB before gamut mapping (computed in row bands)."""
        from spectral.physics.display import out_of_gamut_fraction

        h = len(self.xyz)
        return sum(out_of_gamut_fraction(self.xyz[r0:r0 + ROW_BAND], self.exposure_stops)
                   * len(self.xyz[r0:r0 + ROW_BAND]) for r0 in range(0, h, ROW_BAND)) / max(h, 1)

    def metadata(self) -> dict:
        h, w = self.samples.shape
        return {"scene": self.scene_name, "width": w, "height": h, "spp": self.spp,
                "seed": self.seed, "seconds": round(self.seconds, 4), "rays_traced": self.rays,
                "rays_per_second": round(self.rays / max(self.seconds, 1e-9)),
                "exposure_stops": self.exposure_stops, "tonemap": self.tonemap,
                "interrupted": self.interrupted, "signal": self.signal,
                "out_of_gamut_fraction": round(self.out_of_gamut_fraction(), 6),
                "film": "CIE 1931 XYZ, Y = 1 for a unit flat spectrum; sRGB D65-balanced",
                **self.extra}

    def save(self, png_path: str | Path) -> list[Path]:
        """Write ``X.png`` (display sRGB), ``X.npy`` (linear XYZ, float32) and ``X.json``,
        all three or none (see :func:`spectral.render.output.atomic_group`)."""
        import imageio.v3 as iio

        png = Path(png_path)
        if png.suffix.lower() != ".png":
            raise UserError(f"output must be a .png path (got {png})")
        outs = [png, png.with_suffix(".npy"), png.with_suffix(".json")]
        with atomic_group(outs) as (t_png, t_npy, t_json):
            iio.imwrite(t_png, self.srgb8(), extension=".png")
            arr = np.lib.format.open_memmap(t_npy, mode="w+", dtype=np.float32,
                                            shape=self.xyz.shape)
            for r0 in range(0, self.xyz.shape[0], ROW_BAND):
                arr[r0:r0 + ROW_BAND] = self.xyz[r0:r0 + ROW_BAND]
            arr.flush()
            del arr
            t_json.write_text(json.dumps(self.metadata(), indent=2))
        return outs
