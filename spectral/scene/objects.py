"""The objects of a scene: transforms and the shapes (``[[objects]]`` tables).

Lengths are metres, angles degrees. Every shape is placed by its own parameters, then by
its ``transform``. Signed lens radii follow the optical convention: light travels along
the lens axis, a radius is positive when its centre of curvature lies downstream of the
surface (biconvex: R1 > 0, R2 < 0); ``inf`` (TOML's own literal) is a flat face.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import Field, field_validator, model_validator

from spectral.scene.materials import Material
from spectral.scene.types import Direction, Model, Positive, Vec3, described


# --------------------------------------------------------------------------- transforms

class Transform(Model):
    """Scale (uniform), then rotate about X, Y, Z in that order (degrees), then translate."""

    translate: Vec3 = described((0.0, 0.0, 0.0), "Translation, applied last.", unit="m")
    rotate_deg: Vec3 = described(
        (0.0, 0.0, 0.0), "Right-handed rotations about the world X, Y and Z axes, applied "
        "in that order after the scale.", unit="°")
    scale: Positive = described(1.0, "Uniform scale about the origin, applied first.")

    def matrix(self):
        ax, ay, az = (math.radians(a) for a in self.rotate_deg)
        cx, sx, cy, sy, cz, sz = (math.cos(ax), math.sin(ax), math.cos(ay), math.sin(ay),
                                  math.cos(az), math.sin(az))
        rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        m = np.eye(4)
        m[:3, :3] = rz @ ry @ rx * self.scale
        m[:3, 3] = self.translate
        return m


# --------------------------------------------------------------------------- objects

class _Object(Model):
    material: str | Material = described(
        ..., "The name of a [materials] table, or an inline material table.")
    transform: Transform = described(
        Transform(), "Placement after the shape's own parameters: {translate, rotate_deg, "
        "scale}.")
    name: str = described("", "A label, for messages and animations.")


class Sphere(_Object):
    """A sphere (a closed solid: with kt > 0 its inside is a medium)."""

    type: Literal["sphere"] = described(..., "The shape.")
    center: Vec3 = described((0.0, 0.0, 0.0), "Centre.", unit="m")
    radius: Positive = described(..., "Radius.", unit="m")


class Plane(_Object):
    """An infinite plane, or a rectangle (``size``) or a disk (``radius``) in it; an open
    surface (it changes no medium)."""

    type: Literal["plane"] = described(..., "The shape.")
    point: Vec3 = described((0.0, 0.0, 0.0), "A point of the plane: the centre of a "
                            "rectangle or disk, the origin of (u, v).", unit="m")
    normal: Direction = described((0.0, 1.0, 0.0), "The normal (any length, not zero).")
    u_axis: Vec3 | None = described(
        None, "The direction of the rectangle's first side and of texture u (projected "
        "into the plane; v = u × normal); default the world axis least along the normal.")
    size: tuple[Positive, Positive] | None = described(
        None, "A rectangle: its sides along u and v.", unit="m")
    radius: Positive | None = described(None, "A disk: its radius.", unit="m")

    @model_validator(mode="after")
    def _bounded(self) -> "Plane":
        if self.size is not None and self.radius is not None:
            raise ValueError("give size (rectangle) or radius (disk), not both")
        return self


class Box(_Object):
    """An axis-aligned box in its own frame (turn it with ``transform``)."""

    type: Literal["box"] = described(..., "The shape.")
    center: Vec3 = described((0.0, 0.0, 0.0), "Centre.", unit="m")
    size: tuple[Positive, Positive, Positive] = described(
        ..., "Edge lengths along x, y and z.", unit="m")


class Prism(_Object):
    """A triangular prism: an isosceles triangle (base ``side``, apex angle) extruded along z.

    In its own frame the base lies on y = 0, centred at x = 0, the apex points to +y.
    """

    type: Literal["prism"] = described(..., "The shape.")
    side: Positive = described(1.0, "Length of the triangle's base.", unit="m")
    apex_deg: Annotated[float, Field(gt=0.0, lt=180.0)] = described(
        60.0, "The apex angle, between the two equal faces.", unit="°")
    length: Positive = described(2.0, "Extrusion along z, centred on the base.", unit="m")
    base_center: Vec3 = described((0.0, 0.0, 0.0), "Middle of the base.", unit="m")


class Lens(_Object):
    """A spherical lens: signed radii R1, R2, centre thickness and diameter."""

    type: Literal["lens"] = described(..., "The shape.")
    r1: float = described(
        ..., "Signed radius of the first face (met first by light along axis): positive "
        "when its centre of curvature lies downstream; inf is a flat face.", unit="m",
        allow_inf_nan=True)
    r2: float = described(
        ..., "Signed radius of the second face (biconvex: r2 < 0); inf is a flat face.",
        unit="m", allow_inf_nan=True)
    thickness: Positive = described(..., "Thickness on the axis.", unit="m")
    diameter: Positive = described(..., "Diameter of the rim.", unit="m")
    center: Vec3 = described((0.0, 0.0, 0.0), "Middle of the lens on its axis (the faces' "
                             "vertices at ∓thickness/2).", unit="m")
    axis: Direction = described((0.0, 0.0, 1.0), "The optical axis, the way light travels "
                                "from the first face to the second.")

    @field_validator("r1", "r2")
    @classmethod
    def _r(cls, v: float) -> float:
        if v == 0.0 or math.isnan(v):
            raise ValueError("a radius must be non-zero (use inf for a flat face)")
        return v

    @model_validator(mode="after")
    def _fits(self) -> "Lens":
        h = self.diameter / 2
        for name, r in (("r1", self.r1), ("r2", self.r2)):
            if math.isfinite(r) and abs(r) < h:
                raise ValueError(f"|{name}| = {abs(r)} is smaller than the semi-diameter {h}")
        if self.edge_thickness() <= 0.0:
            raise ValueError(f"edge thickness {self.edge_thickness():.4g} m is not positive: "
                             "thicken the lens or reduce its diameter")
        return self

    def sag(self, r: float) -> float:
        h = self.diameter / 2
        return 0.0 if not math.isfinite(r) else math.copysign(abs(r) - math.sqrt(r * r - h * h), r)

    def edge_thickness(self) -> float:
        return self.thickness - self.sag(self.r1) + self.sag(self.r2)


class Halfspace(_Object):
    """Everything on the side of the plane through ``point`` opposite ``normal``: a solid of
    one flat face, so a single interface between two media (the medium above is the one
    around it)."""

    type: Literal["halfspace"] = described(..., "The shape.")
    point: Vec3 = described((0.0, 0.0, 0.0), "A point of the boundary plane.", unit="m")
    normal: Direction = described((0.0, 1.0, 0.0), "The outward normal: the solid lies on "
                                  "the other side (any length, not zero).")


class MeshObject(_Object):
    """A triangle mesh from a file (any format trimesh reads)."""

    type: Literal["mesh"] = described(..., "The shape.")
    file: str = described(..., "The mesh file, relative to the scene file's folder.")
    smooth: bool = described(True, "Shade with interpolated vertex normals (eq. (6)); "
                             "false: flat faces.", eq="(6)")


SceneObject = Annotated[Union[Sphere, Plane, Box, Prism, Lens, Halfspace, MeshObject],
                        Field(discriminator="type")]
