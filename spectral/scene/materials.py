"""Spectra, textures and materials of the scene model (eq. (11)'s coefficients)."""

from __future__ import annotations

import math
import warnings
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import Field, field_validator, model_validator

from spectral.physics.ior_spec import make_ior
from spectral.scene.types import (RGB, VISIBLE_NM, Direction, Model, NonNegative, Positive, SceneWarning,
                                  Unit)


# --------------------------------------------------------------------------- spectra

class SpectrumTable(Model):
    """A spectrum given by one of: a blackbody, a laser line, an RGB colour, a table, a constant."""

    blackbody_K: Positive | None = None
    laser_nm: float | None = None
    fwhm_nm: Positive = 1.0
    rgb: RGB | None = None
    constant: NonNegative | None = None
    wavelengths_nm: list[float] | None = None
    values: list[NonNegative] | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> "SpectrumTable":
        kinds = [k for k in ("blackbody_K", "laser_nm", "rgb", "constant", "wavelengths_nm")
                 if getattr(self, k) is not None]
        if len(kinds) != 1:
            raise ValueError("give exactly one of blackbody_K, laser_nm, rgb, constant, "
                             f"wavelengths_nm (got {kinds or 'none'})")
        if self.laser_nm is not None and not VISIBLE_NM[0] <= self.laser_nm <= VISIBLE_NM[1]:
            raise ValueError(f"laser_nm = {self.laser_nm} is outside the visible range "
                             f"{VISIBLE_NM[0]:.0f}-{VISIBLE_NM[1]:.0f} nm")
        if self.wavelengths_nm is not None:
            if self.values is None or len(self.values) != len(self.wavelengths_nm):
                raise ValueError("wavelengths_nm and values must have the same length")
            if len(self.wavelengths_nm) < 2 or any(
                    b <= a for a, b in zip(self.wavelengths_nm, self.wavelengths_nm[1:])):
                raise ValueError("wavelengths_nm must increase, with at least two entries")
        return self


SPECTRUM_NAMES = ("D65", "A", "E", "white")
SpectrumSpec = Union[Literal["D65", "A", "E", "white"], NonNegative, SpectrumTable]


# --------------------------------------------------------------------------- materials

CauchySpec = dict[str, Any]


class CheckerTexture(Model):
    type: Literal["checker"]
    scale_m: Positive = 1.0
    colour_a: SpectrumSpec | RGB = (0.8, 0.8, 0.8)
    colour_b: SpectrumSpec | RGB = (0.1, 0.1, 0.1)


class ImageTexture(Model):
    type: Literal["image"]
    file: str
    scale: tuple[Positive, Positive] = (1.0, 1.0)


Texture = Annotated[Union[CheckerTexture, ImageTexture], Field(discriminator="type")]


class Material(Model):
    """Coefficients of eq. (11) plus what the text adds: IOR, absorption, emission, texture."""

    colour: RGB | SpectrumSpec = (1.0, 1.0, 1.0)
    ka: Unit = 0.0
    kd: NonNegative = 0.0
    albedo: Unit | None = None
    ks: Unit = 0.0
    p: Annotated[float, Field(ge=1.0, le=10000.0)] = 32.0
    kr: Unit = 0.0
    kt: Unit = 0.0
    ior: float | str | dict[str, Any] = 1.0
    fresnel: bool = True
    reflectance: RGB | SpectrumSpec | None = None
    conductor: Literal["Al", "Ag", "Au", "Cu"] | None = None
    absorption_per_m: RGB | SpectrumSpec | None = None
    emission: SpectrumSpec | None = None
    emission_radiance: NonNegative = 1.0
    retro: Unit = 0.0
    retro_p: Annotated[float, Field(ge=1.0)] = 32.0
    frost: NonNegative = 0.0
    texture: Texture | None = None
    polariser_axis: Direction | None = None

    @field_validator("ior")
    @classmethod
    def _ior(cls, v: Any) -> Any:
        try:
            model = make_ior(v)
        except (ValueError, KeyError, TypeError) as exc:
            raise ValueError(str(exc).strip("'\"")) from None
        n = np.asarray(model.n(np.linspace(VISIBLE_NM[0], VISIBLE_NM[1], 81)))
        if not np.all(np.isfinite(n)) or float(n.min()) < 1.0:
            raise ValueError(f"index of refraction {v!r} falls below 1 in the visible range "
                             f"(min {float(np.nanmin(n)):.4f}); a dielectric needs n >= 1")
        return v

    @model_validator(mode="after")
    def _polariser(self) -> "Material":
        if self.polariser_axis is not None and self.kt <= 0.0:
            raise ValueError("a polariser (polariser_axis) needs kt > 0: its transmittance for "
                             "light polarised along the axis")
        return self

    @model_validator(mode="after")
    def _energy(self) -> "Material":
        kd = self.kd if self.albedo is None else self.albedo / math.pi
        # Ka scales the ambient term, a stand-in for indirect light, not received light.
        total = kd * math.pi + self.ks + self.kr + self.kt + self.retro
        if total > 1.0 + 1e-9:
            warnings.warn(f"kd·π + ks + kr + kt + retro = {total:.3f} > 1: the surface "
                          "reflects more light than it receives", SceneWarning, stacklevel=2)
        return self

    @property
    def kd_effective(self) -> float:
        return self.kd if self.albedo is None else self.albedo / math.pi

    def ior_model(self):
        return make_ior(self.ior)
