"""Spectra, textures and materials of the scene model (eq. (11)'s coefficients)."""

from __future__ import annotations

import math
from numbers import Real
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import Field, field_validator, model_validator

from spectral.physics.ior_spec import make_ior
from spectral.scene.types import (RGB, VISIBLE_NM, Direction, Model, NonNegative, Positive,
                                  Unit, described)

# How each spectrum is read depends on its role (spectral.scene.spectra): a light's is a
# shape scaled to unit luminance, a reflectance's is taken as given (a name: peak 1).
SPECTRUM_TEXT = ("a name (\"D65\", \"A\", \"E\", \"white\" = E), a number (a flat "
                 "spectrum), or a table (blackbody_K, laser_nm, rgb, constant, samples)")


# --------------------------------------------------------------------------- spectra

class SpectrumTable(Model):
    """A spectrum given by exactly one of: a blackbody, a laser line, an RGB colour, a
    constant, or samples (``wavelengths_nm`` with ``values``)."""

    blackbody_K: Positive | None = described(
        None, "Planck's blackbody spectrum at this temperature.", unit="K")
    laser_nm: float | None = described(
        None, "A laser line: a Gaussian centred here, within the visible 380-780 nm.",
        unit="nm")
    fwhm_nm: Positive = described(
        1.0, "Full width at half maximum of the laser line.", unit="nm")
    rgb: RGB | None = described(
        None, "A display-encoded sRGB colour, components in [0, 1], made a spectrum by the "
        "Mallett-Yuksel 2019 basis (a light's: that reflectance times D65).")
    constant: NonNegative | None = described(None, "A flat spectrum of this value.")
    wavelengths_nm: list[float] | None = described(
        None, "Sample wavelengths, increasing, at least two; 0 outside them.", unit="nm")
    values: list[NonNegative] | None = described(
        None, "The spectrum at each of wavelengths_nm (linear between them).")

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


# --------------------------------------------------------------------------- textures

class CheckerTexture(Model):
    """A checkerboard in the surface's (u, v) coordinates (a plane's: metres along u_axis
    and v = u_axis × normal from its point); it replaces the material's colour C(λ)."""

    type: Literal["checker"] = described(..., "The texture kind.")
    scale_m: Positive = described(1.0, "Side s of one square, in (u, v) units.", unit="m")
    colour_a: SpectrumSpec | RGB = described(
        (0.8, 0.8, 0.8), "Reflectance of the squares where floor(u/s) + floor(v/s) is even: "
        "an sRGB triple or " + SPECTRUM_TEXT + ".")
    colour_b: SpectrumSpec | RGB = described(
        (0.1, 0.1, 0.1), "Reflectance of the squares where floor(u/s) + floor(v/s) is odd.")


class ImageTexture(Model):
    """An image (PNG, JPEG, ...; display-encoded sRGB) wrapped over the surface's (u, v),
    bilinear, repeating; it replaces the material's colour C(λ)."""

    type: Literal["image"] = described(..., "The texture kind.")
    file: str = described(..., "The image file, relative to the scene file's folder.")
    scale: tuple[Positive, Positive] = described(
        (1.0, 1.0), "Repeats per unit of u and of v (the image spans 1/scale).")


Texture = Annotated[Union[CheckerTexture, ImageTexture], Field(discriminator="type")]


# --------------------------------------------------------------------------- materials

class Material(Model):
    """The coefficients of Whitted's model, eq. (11),
    I(λ) = Ka·Ia·C + Kd·Id·C + Ks·Is + Kr·Ir + Kt·It, with the local terms of eq. (1)-(5),
    plus what the text adds: an index of refraction, absorption, emission, retroreflection,
    frosted refraction and textures."""

    colour: RGB | SpectrumSpec = described(
        (1.0, 1.0, 1.0), "C(λ) of eq. (11): the reflectance that colours the ambient and "
        "diffuse terms; a display-encoded sRGB triple in [0, 1] (Mallett-Yuksel 2019) or "
        + SPECTRUM_TEXT + ".", eq="(11)")
    ka: Unit = described(0.0, "Ka: the ambient coefficient, multiplying Ia·C.", eq="(4)")
    kd: NonNegative = described(
        0.0, "Kd: the diffuse coefficient, multiplying I·cos θ as in eq. (2); a Lambertian "
        "surface of albedo ρ has kd = ρ/π (or give albedo).", unit="1/sr", eq="(2)")
    albedo: Unit | None = described(
        None, "The Lambertian albedo ρ (fraction of the light received that is scattered "
        "diffusely); when given it sets kd = ρ/π and kd is ignored.", eq="(2)")
    ks: Unit = described(
        0.0, "Ks: the Phong specular coefficient, the same at every wavelength (highlights "
        "take the light's colour).", eq="(1)")
    p: Annotated[float, Field(ge=1.0, le=10000.0)] = described(
        32.0, "The Phong exponent p of cos^p α: larger is a smaller, sharper highlight "
        "(the text: 1-200).", eq="(1)")
    kr: Unit = described(0.0, "Kr: the mirror reflection coefficient (Ir traced along the "
                         "mirror direction).", eq="(11)")
    kt: Unit = described(0.0, "Kt: the transmission coefficient (It refracted by Snell's "
                         "law); kt > 0 makes a closed solid a medium.", eq="(10), (11)")
    ior: float | str | dict[str, Any] = described(
        1.0, "Index of refraction n(λ) inside: a number; a catalogue name (\"N-BK7\", "
        "\"N-SF11\", \"F2\", \"fused silica\", \"water\", \"diamond\", \"light crown\", "
        "\"heavy crown\", \"glass\"); or a model, {model = \"cauchy\", a, b_um2[, c_um4]} "
        "(n = a + b/λ² + c/λ⁴, λ in µm), {model = \"sellmeier\", b = [...], c_um2 = [...]}, "
        "{model = \"abbe\", nd, vd} or {model = \"constant\", n}. At least 1 over "
        "380-780 nm.", eq="(10)")
    fresnel: bool = described(
        True, "Split Kt at this surface into a reflected share R(λ) (the exact unpolarised "
        "Fresnel reflectance) and a transmitted 1 - R; false transmits all of Kt.")
    reflectance: RGB | SpectrumSpec | None = described(
        None, "The mirror's reflectance spectrum multiplying Kr (default 1 at every "
        "wavelength); an sRGB triple or " + SPECTRUM_TEXT + ".", eq="(11)")
    conductor: Literal["Al", "Ag", "Au", "Cu"] | None = described(
        None, "A metal whose tabulated complex index n + ik gives the Fresnel reflectance "
        "multiplying Kr (per wavelength and angle).")
    absorption_per_m: RGB | SpectrumSpec | None = described(
        None, "Beer-Lambert absorption coefficient σ(λ) inside the medium: light through a "
        "length d keeps exp(-σ·d). An RGB triple is three linear basis weights.",
        unit="1/m")
    emission: SpectrumSpec | None = described(
        None, "The shape of the radiance the surface emits (unit luminance), seen by "
        "camera, mirror and refracted rays (red-hot glass); it lights no other surface.")
    emission_radiance: NonNegative = described(
        1.0, "Scale of the emitted radiance (the luminance of emission).", unit="W/(m²·sr)")
    retro: Unit = described(
        0.0, "Retroreflection (\"anti-specular\") coefficient: a lobe cos^retro_p of the "
        "angle between the viewer and the direction back to the light, times I like Ks.")
    retro_p: Annotated[float, Field(ge=1.0)] = described(
        32.0, "Exponent of the retroreflection lobe (larger is narrower).")
    frost: NonNegative = described(
        0.0, "Diffuse (frosted, milky) refraction: the angular width of a cosine-power lobe "
        "around the refracted direction, exponent 2/frost²; 0 is clear glass.", unit="rad")
    texture: Texture | None = described(
        None, "A texture replacing colour: {type = \"checker\", ...} or "
        "{type = \"image\", file, ...}.")
    polariser_axis: Direction | None = described(
        None, "Makes the surface a linear polariser sheet (thin, unrefracting): light "
        "polarised along this world direction passes with Kt, light across it is stopped; "
        "unpolarised light keeps Kt/2. Followed with [render] polarisation = true.")

    @field_validator("ior")
    @classmethod
    def _ior(cls, v: Any) -> Any:
        if not all(math.isfinite(x) for x in _numbers(v)):
            raise ValueError("every number of an index of refraction must be finite")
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

    def energy_total(self) -> float:
        """kd·π + ks + kr + kt + retro: above 1 the surface sends out more than it gets
        (Ka scales the ambient stand-in for indirect light, not received light)."""
        return self.kd_effective * math.pi + self.ks + self.kr + self.kt + self.retro

    @property
    def kd_effective(self) -> float:
        return self.kd if self.albedo is None else self.albedo / math.pi

    def ior_model(self):
        return make_ior(self.ior)


def _numbers(v: Any):
    """Every real number in an IOR spec (a number, a dict of numbers and lists)."""
    if isinstance(v, bool):
        return
    if isinstance(v, Real):
        yield float(v)
    elif isinstance(v, dict):
        for x in v.values():
            yield from _numbers(x)
    elif isinstance(v, (list, tuple)):
        for x in v:
            yield from _numbers(x)
