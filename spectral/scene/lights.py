"""The lights of a scene (``[[lights]]`` tables): point, spot, directional, area, beam.

A light's ``spectrum`` is a shape normalised to unit luminance (Y = 1); the light's own
quantity scales it: a point or spot light's ``intensity`` in W/sr, a directional light's
``irradiance`` in W/m², an area light's ``radiance`` in W/(m²·sr), a beam's ``power`` in W.
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import Field, model_validator

from spectral.scene.materials import SPECTRUM_TEXT, SpectrumSpec
from spectral.scene.types import Direction, Model, NonNegative, Positive, Vec3, described


class _Light(Model):
    spectrum: SpectrumSpec = described(
        "D65", "The light's spectral shape, scaled to unit luminance: " + SPECTRUM_TEXT
        + " (a colour: {rgb = [r, g, b]}).")
    name: str = described("", "A label, for messages and wavelength sweeps.")


class PointLight(_Light):
    """A point light: the source text's light for backward tracing (restriction 1)."""

    type: Literal["point"] = described(..., "The light.")
    position: Vec3 = described(..., "Position.", unit="m")
    intensity: NonNegative = described(
        1.0, "Radiant intensity I of eq. (2): a surface at distance d receives I·cos θ/d² "
        "(or eq. (5)'s I·cos θ/(R + k), see render.attenuation).", unit="W/sr", eq="(2), (5)")


class SpotLight(_Light):
    """A cone of light: full inside cone_deg - falloff_deg, a smooth (Hermite) edge to zero at
    cone_deg."""

    type: Literal["spot"] = described(..., "The light.")
    position: Vec3 = described(..., "Position (the cone's apex).", unit="m")
    direction: Direction = described(..., "The cone's axis, the way the light shines.")
    intensity: NonNegative = described(1.0, "Radiant intensity on the axis, as a point "
                                       "light's.", unit="W/sr", eq="(2), (5)")
    cone_deg: Annotated[float, Field(gt=0.0, le=90.0)] = described(
        30.0, "Half-angle of the cone, from the axis to where the light ends.", unit="°")
    falloff_deg: NonNegative = described(
        5.0, "Width of the smooth edge inside cone_deg.", unit="°")


class DirectionalLight(_Light):
    """Uniform light from one direction, like the sun: no position, no distance falloff.
    Its photons (light tracing) leave a disc across the sphere around the scene's bounded
    objects, so an infinite plane is lit by photons only within it."""

    type: Literal["directional"] = described(..., "The light.")
    direction: Direction = described(..., "The way the light travels (from the light "
                                     "into the scene).")
    irradiance: NonNegative = described(
        1.0, "Irradiance on a surface facing the light.", unit="W/m²", eq="(2)")


class AreaLight(_Light):
    """A one-sided rectangle (corner + edges u, v; emits along u×v) or a sphere."""

    type: Literal["area"] = described(..., "The light.")
    shape: Literal["rect", "sphere"] = described("rect", "A rectangle or a sphere.")
    corner: Vec3 | None = described(None, "A rectangle's corner.", unit="m")
    u: Vec3 | None = described(None, "A rectangle's first edge, from corner.", unit="m")
    v: Vec3 | None = described(None, "A rectangle's second edge; it emits on the side of "
                               "u × v.", unit="m")
    center: Vec3 | None = described(None, "A sphere's centre.", unit="m")
    radius: Positive | None = described(None, "A sphere's radius.", unit="m")
    radiance: NonNegative = described(
        1.0, "Radiance L leaving the surface, the same in every direction.",
        unit="W/(m²·sr)")
    samples: Annotated[int, Field(ge=1, le=1024)] = described(
        4, "Shadow rays per shaded point, stratified: over a rectangle's area, or over the "
        "cone of directions a sphere fills seen from the point.")

    @model_validator(mode="after")
    def _geom(self) -> "AreaLight":
        if self.shape == "rect" and None in (self.corner, self.u, self.v):
            raise ValueError("a rect area light needs corner, u and v")
        if self.shape == "sphere" and None in (self.center, self.radius):
            raise ValueError("a sphere area light needs center and radius")
        return self


class BeamLight(_Light):
    """Collimated light: a round beam, a slit sheet, or a laser line. Light tracing carries
    it (integrator "light", "both", "path+light"), and path tracing lights the surfaces
    inside it directly; Whitted shading does not see it."""

    type: Literal["beam"] = described(..., "The light.")
    origin: Vec3 = described(..., "Centre of the beam where it starts.", unit="m")
    direction: Direction = described(..., "The way the beam travels.")
    shape: Literal["round", "slit"] = described(
        "round", "A round beam (a disk of radius) or a slit (a width × height rectangle).")
    radius: Positive = described(0.01, "A round beam's radius.", unit="m")
    width: Positive = described(0.01, "A slit's width, along direction × up.", unit="m")
    height: Positive = described(0.2, "A slit's height, across the width (along up, made "
                                 "perpendicular to the beam).", unit="m")
    up: Vec3 = described((0.0, 0.0, 1.0), "Orients a slit: its height runs along up.")
    power: NonNegative = described(
        1.0, "Total power, spread evenly over the cross-section.", unit="W")


SceneLight = Annotated[Union[PointLight, SpotLight, DirectionalLight, AreaLight, BeamLight],
                       Field(discriminator="type")]
