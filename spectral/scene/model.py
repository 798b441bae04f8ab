"""The scene model: camera, lights, objects, materials and render settings.

The model is declared once, as pydantic models, so the same declaration validates TOML files
and Python dicts, names the field in every error, and yields the JSON Schema that
``spectral schema`` prints. Models are frozen: a loaded scene is a value.

Conventions (right-handed, Y up, metres, wavelengths in nm):

- A material holds the coefficients of the Whitted model, eq. (11):
  ``I(λ) = Ka·Ia(λ)·C(λ) + Kd·Id(λ)·C(λ) + Ks·Is(λ) + Kr·Ir(λ) + Kt·It(λ)``, with the local
  terms of eq. (1)–(5). ``kd`` multiplies ``I·cos θ`` as in eq. (2); a physically Lambertian
  surface of albedo ρ has ``kd = ρ/π`` (give ``albedo`` and it is converted).
- Light spectra are shapes normalised to unit luminance (Y = 1, see :mod:`spectral.physics.spectrum`);
  ``intensity`` (W/sr), ``irradiance`` (W/m²), ``radiance`` or ``power`` (W) scales them.
- Signed lens radii follow the optical convention: light travels along the lens axis, a
  radius is positive when its centre of curvature lies downstream of the surface
  (biconvex: R1 > 0, R2 < 0). ``inf`` (TOML's own literal) is a flat face.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import Field, field_validator, model_validator

from spectral.scene.materials import Material, SpectrumSpec
from spectral.scene.types import Direction, Model, NonNegative, Positive, Vec3


# --------------------------------------------------------------------------- transforms

class Transform(Model):
    """Scale (uniform), then rotate about X, Y, Z in that order (degrees), then translate."""

    translate: Vec3 = (0.0, 0.0, 0.0)
    rotate_deg: Vec3 = (0.0, 0.0, 0.0)
    scale: Positive = 1.0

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
    material: str | Material
    transform: Transform = Transform()
    name: str = ""


class Sphere(_Object):
    type: Literal["sphere"]
    center: Vec3 = (0.0, 0.0, 0.0)
    radius: Positive


class Plane(_Object):
    """An infinite plane, or a rectangle (``size``) or a disk (``radius``) in it."""

    type: Literal["plane"]
    point: Vec3 = (0.0, 0.0, 0.0)
    normal: Direction = (0.0, 1.0, 0.0)
    u_axis: Vec3 | None = None
    size: tuple[Positive, Positive] | None = None
    radius: Positive | None = None


    @model_validator(mode="after")
    def _bounded(self) -> "Plane":
        if self.size is not None and self.radius is not None:
            raise ValueError("give size (rectangle) or radius (disk), not both")
        return self


class Box(_Object):
    type: Literal["box"]
    center: Vec3 = (0.0, 0.0, 0.0)
    size: tuple[Positive, Positive, Positive]


class Prism(_Object):
    """A triangular prism: an isosceles triangle (base ``side``, apex angle) extruded along z.

    In its own frame the base lies on y = 0, centred at x = 0, the apex points to +y.
    """

    type: Literal["prism"]
    side: Positive = 1.0
    apex_deg: Annotated[float, Field(gt=0.0, lt=180.0)] = 60.0
    length: Positive = 2.0
    base_center: Vec3 = (0.0, 0.0, 0.0)


class Lens(_Object):
    """A spherical lens: signed radii R1, R2, centre thickness and diameter."""

    type: Literal["lens"]
    r1: float
    r2: float
    thickness: Positive
    diameter: Positive
    center: Vec3 = (0.0, 0.0, 0.0)
    axis: Direction = (0.0, 0.0, 1.0)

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

    type: Literal["halfspace"]
    point: Vec3 = (0.0, 0.0, 0.0)
    normal: Direction = (0.0, 1.0, 0.0)


class MeshObject(_Object):
    type: Literal["mesh"]
    file: str
    smooth: bool = True


SceneObject = Annotated[Union[Sphere, Plane, Box, Prism, Lens, Halfspace, MeshObject],
                        Field(discriminator="type")]


# --------------------------------------------------------------------------- lights

class _Light(Model):
    spectrum: SpectrumSpec = "D65"
    name: str = ""


class PointLight(_Light):
    type: Literal["point"]
    position: Vec3
    intensity: NonNegative = 1.0


class SpotLight(_Light):
    type: Literal["spot"]
    position: Vec3
    direction: Direction
    intensity: NonNegative = 1.0
    cone_deg: Annotated[float, Field(gt=0.0, le=90.0)] = 30.0
    falloff_deg: NonNegative = 5.0



class DirectionalLight(_Light):
    type: Literal["directional"]
    direction: Direction
    irradiance: NonNegative = 1.0



class AreaLight(_Light):
    """A one-sided rectangle (corner + edges u, v; emits along u×v) or a sphere."""

    type: Literal["area"]
    shape: Literal["rect", "sphere"] = "rect"
    corner: Vec3 | None = None
    u: Vec3 | None = None
    v: Vec3 | None = None
    center: Vec3 | None = None
    radius: Positive | None = None
    radiance: NonNegative = 1.0
    samples: Annotated[int, Field(ge=1, le=1024)] = 4

    @model_validator(mode="after")
    def _geom(self) -> "AreaLight":
        if self.shape == "rect" and None in (self.corner, self.u, self.v):
            raise ValueError("a rect area light needs corner, u and v")
        if self.shape == "sphere" and None in (self.center, self.radius):
            raise ValueError("a sphere area light needs center and radius")
        return self


class BeamLight(_Light):
    """Collimated light for forward tracing: a round beam, a slit sheet, or a laser line."""

    type: Literal["beam"]
    origin: Vec3
    direction: Direction
    shape: Literal["round", "slit"] = "round"
    radius: Positive = 0.01
    width: Positive = 0.01
    height: Positive = 0.2
    up: Vec3 = (0.0, 0.0, 1.0)
    power: NonNegative = 1.0



SceneLight = Annotated[Union[PointLight, SpotLight, DirectionalLight, AreaLight, BeamLight],
                       Field(discriminator="type")]


# --------------------------------------------------------------------------- camera

class Camera(Model):
    type: Literal["perspective", "orthographic", "thin_lens"] = "perspective"
    eye: Vec3 = (0.0, 0.0, 5.0)
    look_at: Vec3 = (0.0, 0.0, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    fov_deg: Annotated[float, Field(gt=0.0, lt=180.0)] = 40.0
    height_m: Positive = 2.0
    aperture_radius_m: NonNegative = 0.0
    focus_distance_m: Positive | None = None
    polariser_axis: Direction | None = None

    @model_validator(mode="after")
    def _frame(self) -> "Camera":
        f = np.subtract(self.look_at, self.eye)
        if np.linalg.norm(f) == 0.0:
            raise ValueError("eye and look_at coincide")
        if np.linalg.norm(np.cross(f, self.up)) < 1e-9 * np.linalg.norm(f):
            raise ValueError("up is parallel to the viewing direction")
        return self


# --------------------------------------------------------------------------- render

class Background(Model):
    type: Literal["black", "constant", "image"] = "black"
    spectrum: SpectrumSpec = "E"
    radiance: NonNegative = 1.0
    file: str | None = None

    @model_validator(mode="after")
    def _img(self) -> "Background":
        if self.type == "image" and not self.file:
            raise ValueError("an image background needs file")
        return self


class Render(Model):
    width: Annotated[int, Field(ge=1, le=16384)] = 320
    height: Annotated[int, Field(ge=1, le=16384)] = 240
    spp: Annotated[int, Field(ge=1, le=1 << 20)] = 4
    seed: Annotated[int, Field(ge=0)] = 0
    max_depth: Annotated[int, Field(ge=0, le=64)] = 8
    min_contribution: NonNegative = 1e-4
    exposure_stops: float = 0.0
    tonemap: Literal["none", "reinhard"] = "none"
    integrator: Literal["whitted", "light", "both"] = "whitted"
    filter: Literal["box", "gaussian"] = "gaussian"
    # The restrictions of backward tracing, each one an option that can be lifted.
    fresnel_split: bool = True
    shadows_through_transparent: bool = False
    attenuation: Literal["inverse_square", "eq5", "none"] = "inverse_square"
    eq5_k: NonNegative = 1.0
    ambient: NonNegative = 0.0
    ambient_spectrum: SpectrumSpec = "E"
    dispersion: bool = True
    background: Background = Background()
    photons: Annotated[int, Field(ge=0)] = 0
    polarisation: bool = False


class SceneInfo(Model):
    name: str = ""
    description: str = ""


class Scene(Model):
    scene: SceneInfo = SceneInfo()
    camera: Camera = Camera()
    render: Render = Render()
    materials: dict[str, Material] = {}
    lights: list[SceneLight] = []
    objects: list[SceneObject] = []

    def unknown_material(self) -> tuple[int, str] | None:
        """(object index, name) of the first object naming an undefined material."""
        for i, obj in enumerate(self.objects):
            if isinstance(obj.material, str) and obj.material not in self.materials:
                return i, obj.material
        return None

    def material_of(self, obj) -> Material:
        return self.materials[obj.material] if isinstance(obj.material, str) else obj.material
