"""The result of a render: the mean XYZ per pixel, what it took, and how to write it.

:meth:`RenderResult.save` picks the format by the suffix (:mod:`spectral.render.formats`:
``.png``, ``.exr``, ``.npy``) and writes the files of that format all together or not at all
(:func:`spectral.output.atomic_group`). In a notebook a result shows as its image
(``_repr_png_``) and prints as one line.
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spectral.output import (ROW_BAND, OutputError, atomic_group, keep_array, npy_chunks,
                             write_chunks)

CLIP_WARNING = 0.01   # warn when more than this fraction of pixels clips to white
GAMUT = "oklch"       # spectral.physics.display.GAMUT_DEFAULT (colour-science loads lazily)


def _display():
    from spectral.physics import display  # colour-science: loaded when an image is made

    return display


def _formats():
    from spectral.render import formats  # imageio, colour-science: loaded when writing

    return formats


class ClippingWarning(UserWarning):
    """More than :data:`CLIP_WARNING` of the image is brighter than display white."""


@dataclass
class RenderResult:
    """A finished (or stopped) render.

    ``xyz`` is (H, W, 3) CIE XYZ, float64: the mean over each pixel's samples, plus the
    light-traced image where the integrator has one. ``samples`` holds each pixel's camera
    samples (photons for a light-only render). ``interrupted`` is True when a signal or a
    ``stop`` request ended the render early; ``signal`` then names it, and ``abandoned``
    says that a second signal left units running. ``exposure_stops`` is what was asked
    (stops, or ``"auto"``); :attr:`exposure` is the stops applied.
    """

    xyz: np.ndarray
    samples: np.ndarray
    seconds: float
    rays: int
    scene_name: str
    seed: int
    exposure_stops: float | str = 0.0
    interrupted: bool = False
    extra: dict = field(default_factory=dict)
    tonemap: str = "none"
    signal: str | None = None
    abandoned: bool = False
    gamut: str = GAMUT

    @property
    def spp(self) -> int:
        return int(self.samples.min()) if self.samples.size else 0

    @property
    def exposure(self) -> float:
        """The exposure applied to the displayed image, in stops (``"auto"`` resolved by
        :func:`spectral.physics.display.auto_exposure`)."""
        if self.exposure_stops == "auto":
            if getattr(self, "_auto", None) is None:
                self._auto = _display().auto_exposure(self.xyz)
            return self._auto
        return float(self.exposure_stops)

    def _stops(self, exposure_stops) -> float:
        return self.exposure if exposure_stops is None else float(exposure_stops)

    def linear_srgb(self, exposure_stops: float | None = None) -> np.ndarray:
        """Linear sRGB (D65), exposed, with no gamut mapping: (H, W, 3) float32."""
        return _display().xyz_image_to_linear_srgb(self.xyz, exposure_stops=self._stops(
            exposure_stops), gamut=None)

    def srgb8(self, exposure_stops: float | None = None) -> np.ndarray:
        """Display sRGB, converted in bands of rows so a 4K image needs little memory."""
        e, display = self._stops(exposure_stops), _display()
        out = np.empty(self.xyz.shape, np.uint8)
        for r0 in range(0, self.xyz.shape[0], ROW_BAND):
            out[r0:r0 + ROW_BAND] = display.xyz_image_to_srgb8(
                self.xyz[r0:r0 + ROW_BAND], exposure_stops=e, gamut=self.gamut,
                tonemap=self.tonemap)
        return out

    def to_srgb(self, exposure_stops: float | None = None) -> np.ndarray:
        """The displayed image: (H, W, 3) uint8 sRGB, as the PNG holds it."""
        return self.srgb8(exposure_stops)

    def _banded(self, fn) -> float:
        h = len(self.xyz)
        return sum(fn(self.xyz[r0:r0 + ROW_BAND]) * len(self.xyz[r0:r0 + ROW_BAND])
                   for r0 in range(0, h, ROW_BAND)) / max(h, 1)

    def out_of_gamut_fraction(self) -> float:
        """Fraction of pixels outside sRGB before gamut mapping (computed in row bands)."""
        e, display = self.exposure, _display()
        return self._banded(lambda b: display.out_of_gamut_fraction(b, e))

    def clipped_fraction(self) -> float:
        """Fraction of pixels brighter than display white at the exposure and tone map."""
        e, tm, display = self.exposure, self.tonemap, _display()
        return self._banded(lambda b: display.clipped_fraction(b, e, tm))

    def metadata(self) -> dict:
        h, w = self.samples.shape
        return {"scene": self.scene_name, "width": w, "height": h, "spp": self.spp,
                "seed": self.seed, "seconds": round(self.seconds, 4), "rays_traced": self.rays,
                "rays_per_second": round(self.rays / max(self.seconds, 1e-9)),
                "exposure": self.exposure_stops, "exposure_stops": self.exposure,
                "tonemap": self.tonemap, "gamut_mapping": self.gamut,
                "gamut_mapping_detail": _display().GAMUT_DESCRIPTIONS[self.gamut],
                "interrupted": self.interrupted, "signal": self.signal,
                "out_of_gamut_fraction": round(self.out_of_gamut_fraction(), 6),
                "clipped_fraction": round(self.clipped_fraction(), 6),
                "film": "CIE 1931 XYZ, Y = 1 for a unit flat spectrum; sRGB D65-balanced",
                **self.extra}

    def __repr__(self) -> str:
        h, w = self.xyz.shape[:2]
        what = self.extra.get("integrator", "")
        stopped = f", interrupted by {self.signal}" if self.interrupted else ""
        return (f"RenderResult({self.scene_name!r}, {w}x{h}, {self.spp} spp"
                f"{', ' + what if what else ''}, {self.seconds:.2f} s, exposure "
                f"{self.exposure:+.2f}{stopped})")

    def _repr_png_(self) -> bytes:
        """The displayed image as PNG bytes (Jupyter shows a result inline)."""
        return _formats().png_bytes(self.srgb8())

    def save(self, path: str | Path, *, exr_channels: str = "srgb") -> list[Path]:
        """Write the result in the format of ``path``'s suffix, with its JSON sidecar.

        ``X.png`` writes ``X.png`` (display sRGB), ``X.npy`` (linear XYZ, float32) and
        ``X.json``; ``X.exr`` writes an OpenEXR of the linear film (``exr_channels``:
        ``"srgb"`` or ``"xyz"``) and ``X.json``; ``X.npy`` the array and ``X.json``. All the
        files or none (see :func:`spectral.output.atomic_group`); a write that fails
        raises :class:`~spectral.output.OutputError`. Warns
        (:class:`ClippingWarning`) when more than 1 % of the pixels clip to white.
        """
        outs = _formats().output_paths(path)
        meta = self.metadata()
        meta["outputs"] = [p.name for p in outs]
        if outs[0].suffix.lower() == ".exr":
            meta["exr_channels"] = exr_channels
        data = self._encoded(outs, meta, exr_channels)
        with atomic_group(outs) as tmps:
            for tmp, chunks in zip(tmps, data):
                write_chunks(tmp, chunks)
        clipped = meta["clipped_fraction"]
        if clipped > CLIP_WARNING and outs[0].suffix.lower() == ".png":
            warnings.warn(f"{outs[0]}: {100 * clipped:.1f} % of the pixels clip to white at "
                          f"exposure {self.exposure:+.2f} stops (a lower exposure, or 'auto', "
                          "shows them)", ClippingWarning, stacklevel=2)
        return outs

    def _encoded(self, outs: list[Path], meta: dict, exr_channels: str) -> list:
        """Per output, its bytes (or an iterator of chunks), encoded before any file is
        opened, so a failure to encode leaves nothing."""
        data, formats = [], _formats()
        for p in outs:
            suffix = p.suffix.lower()
            if suffix == ".png":
                data.append([formats.png_bytes(self.srgb8())])
            elif suffix == ".exr":
                attrs = {"comments": f"spectral render of {self.scene_name}: linear "
                                     f"{'CIE XYZ' if exr_channels == 'xyz' else 'sRGB (D65)'}"}
                data.append([formats.exr_bytes(self.xyz, exr_channels, attrs)])
            elif suffix == ".npy":
                data.append(npy_chunks(self.xyz))
            else:
                data.append([(json.dumps(_json_safe(meta), indent=2) + "\n").encode()])
        return data

    def rescue(self, error: OutputError, checkpoint: str | Path | None = None) -> OutputError:
        """``error`` with where the samples are now: the render's checkpoint if its last
        write succeeded, else an emergency ``.npy`` of the film in the temporary folder."""
        if checkpoint is not None and self.extra.get("checkpoint_current"):
            where = f"the samples are in the checkpoint {checkpoint} (resume it)"
        else:
            kept = keep_array(self.xyz, self.scene_name)
            where = (f"the samples are kept in {kept} (linear CIE XYZ, float32)" if kept
                     else "the samples could not be kept (the temporary folder failed too)")
        return OutputError(f"{error}; {where}", error.exit_status)


def _json_safe(value):
    """Non-finite floats as null: JSON has no NaN (a strict reader refuses the file)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value
