"""The scene model: camera, lights, objects, materials and render settings.

The model is declared once, as pydantic models, so the same declaration validates TOML files
and Python dicts, names the field in every error, and yields the JSON Schema that
``spectral schema`` prints. Models are frozen: a loaded scene is a value.

Conventions (right-handed, Y up, metres, wavelengths in nm):

- A material holds the coefficients of the Whitted model, eq. (11):
  ``I(λ) = Ka·Ia(λ)·C(λ) + Kd·Id(λ)·C(λ) + Ks·Is(λ) + Kr·Ir(λ) + Kt·It(λ)``, with the local
  terms of eq. (1)–(5). ``kd`` multiplies ``I·cos θ`` as in eq. (2); a physically Lambertian
  surface of albedo ρ has ``kd = ρ/π`` (give ``albedo`` and it is converted).
- Light spectra are shapes normalised to unit luminance (Y = 1, see :mod:`spectral.colour`);
  ``intensity`` (W/sr), ``irradiance`` (W/m²), ``radiance`` or ``power`` (W) scales them.
- Signed lens radii follow the optical convention: light travels along the lens axis, a
  radius is positive when its centre of curvature lies downstream of the surface
  (biconvex: R1 > 0, R2 < 0). ``inf`` (TOML's own literal) is a flat face.
"""

from __future__ import annotations

import math
import tomllib
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import (AfterValidator, BaseModel, ConfigDict, Field, ValidationError,
                      field_validator, model_validator)

from spectral.errors import SceneError

Vec3 = tuple[float, float, float]
RGB = tuple[Annotated[float, Field(ge=0.0)], Annotated[float, Field(ge=0.0)],
            Annotated[float, Field(ge=0.0)]]
Positive = Annotated[float, Field(gt=0.0)]
NonNegative = Annotated[float, Field(ge=0.0)]
Unit = Annotated[float, Field(ge=0.0, le=1.0)]

VISIBLE_NM = (380.0, 780.0)


class SceneWarning(UserWarning):
    """A scene that is valid but probably not what the user meant."""


class Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _nonzero(v: Vec3) -> Vec3:
    if math.sqrt(sum(c * c for c in v)) == 0.0:
        raise ValueError("must not be the zero vector")
    return v


Direction = Annotated[Vec3, AfterValidator(_nonzero)]   # a direction or normal: not zero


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

    @field_validator("ior")
    @classmethod
    def _ior(cls, v: Any) -> Any:
        from spectral.dispersion import make_ior

        try:
            model = make_ior(v)
        except (ValueError, KeyError, TypeError) as exc:
            raise ValueError(str(exc).strip("'\"")) from None
        import numpy as np

        n = np.asarray(model.n(np.linspace(VISIBLE_NM[0], VISIBLE_NM[1], 81)))
        if not np.all(np.isfinite(n)) or float(n.min()) < 1.0:
            raise ValueError(f"index of refraction {v!r} falls below 1 in the visible range "
                             f"(min {float(np.nanmin(n)):.4f}); a dielectric needs n >= 1")
        return v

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
        from spectral.dispersion import make_ior

        return make_ior(self.ior)


# --------------------------------------------------------------------------- transforms

class Transform(Model):
    """Scale (uniform), then rotate about X, Y, Z in that order (degrees), then translate."""

    translate: Vec3 = (0.0, 0.0, 0.0)
    rotate_deg: Vec3 = (0.0, 0.0, 0.0)
    scale: Positive = 1.0

    def matrix(self):
        import numpy as np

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


class MeshObject(_Object):
    type: Literal["mesh"]
    file: str
    smooth: bool = True


SceneObject = Annotated[Union[Sphere, Plane, Box, Prism, Lens, MeshObject],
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

    @model_validator(mode="after")
    def _frame(self) -> "Camera":
        import numpy as np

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
    wavelengths: Annotated[int, Field(ge=1, le=8)] = 4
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


# --------------------------------------------------------------------------- loading

@dataclass(frozen=True)
class LoadedScene:
    """A validated scene plus where it came from (relative paths resolve against ``base_dir``)."""

    model: Scene
    source: str
    base_dir: Path

    def resolve(self, file: str) -> Path:
        p = Path(file).expanduser()
        return p if p.is_absolute() else self.base_dir / p

    def __getattr__(self, item):
        # Forward scene fields (camera, render, ...) to the model; never the dataclass's own
        # fields or dunders, which an unpickler looks up before they exist.
        if item.startswith("__") or item in ("model", "source", "base_dir"):
            raise AttributeError(item)
        return getattr(self.model, item)


def _loc_to_str(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in _TAGS or part.startswith(("function-", "literal[", "float", "str",
                                                "constrained-", "bool", "json-or-python",
                                                "dict[", "tuple[", "list[", "int",
                                                "SpectrumTable", "lax-or-strict")):
            continue
        else:
            out += ("." if out else "") + part
    return out


_TAGS = {"sphere", "plane", "box", "prism", "lens", "mesh", "point", "spot", "directional",
         "area", "beam", "checker", "image"}


def _message(err: dict) -> str:
    kind, msg = err["type"], err["msg"]
    value = err.get("input")
    if kind == "extra_forbidden":
        return f"unknown key (value {value!r})"
    if kind == "missing":
        return "missing required field"
    if kind == "union_tag_invalid":
        ctx = err.get("ctx", {})
        return f"unknown type {ctx.get('tag')!r} (expected one of {ctx.get('expected_tags')})"
    msg = msg.removeprefix("Value error, ")
    shown = repr(value) if not isinstance(value, dict) else "{...}"
    return f"{msg} (got {shown})"


def _is_type_mismatch(err: dict) -> bool:
    t = err["type"]
    return t.endswith(("_type", "_parsing")) or t in ("literal_error", "is_instance_of")


def _pick(errors: list[dict]) -> dict:
    # A union reports one error per alternative. The useful one is the alternative whose
    # type matched the input but whose value did not; then the most specific (deepest).
    return max(errors, key=lambda e: (not _is_type_mismatch(e), len(e["loc"])))


def parse_scene(data: dict, source: str = "<dict>", base_dir: Path | None = None,
                check_files: bool = True) -> LoadedScene:
    """Validate a scene dict (the TOML's shape) into a :class:`LoadedScene`.

    Raises
    ------
    SceneError
        One line: ``source: field.path: what is wrong (got value)``.
    """
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    try:
        model = Scene.model_validate(data)
    except ValidationError as exc:
        errs = exc.errors()
        first = errs[0]
        same = [e for e in errs if e["loc"][:2] == first["loc"][:2]]
        e = _pick(same)
        field = _loc_to_str(e["loc"])
        if e["type"] == "union_tag_invalid":
            field += "." + str(e.get("ctx", {}).get("discriminator", "type")).strip("'")
        raise SceneError(_message(e), source=source, field=field) from None
    bad = model.unknown_material()
    if bad is not None:
        known = ", ".join(sorted(model.materials)) or "none defined"
        raise SceneError(f"unknown material {bad[1]!r} (known: {known})", source=source,
                         field=f"objects[{bad[0]}].material")
    loaded = LoadedScene(model, source, base)
    if check_files:
        _check_files(loaded)
    return loaded


def _check_files(scene: LoadedScene) -> None:
    def need(path: str, field: str) -> None:
        p = scene.resolve(path)
        if not p.is_file():
            raise SceneError(f"file not found: {p}", source=scene.source, field=field)

    for i, obj in enumerate(scene.model.objects):
        if isinstance(obj, MeshObject):
            need(obj.file, f"objects[{i}].file")
    for name, mat in scene.model.materials.items():
        if isinstance(mat.texture, ImageTexture):
            need(mat.texture.file, f"materials.{name}.texture.file")
    bg = scene.model.render.background
    if bg.type == "image" and bg.file:
        need(bg.file, "render.background.file")


def load_scene(source: str | Path | dict, overrides: dict | None = None) -> LoadedScene:
    """Load a scene from a TOML path, a built-in scene name, or a dict.

    ``overrides`` is merged into the top-level tables (e.g. ``{"render": {"spp": 64}}``)
    before validation, so the result is validated as a whole.
    """
    if isinstance(source, dict):
        data, name, base = source, "<dict>", Path.cwd()
    else:
        data, name, base = read_scene_data(source)
    if overrides:
        data = _merge(data, overrides)
    return parse_scene(data, name, base)


def read_scene_data(source: str | Path) -> tuple[dict, str, Path]:
    """Read the raw dict of a TOML file or a built-in scene (by name)."""
    import scenes

    text = str(source)
    path = Path(text).expanduser()
    if path.suffix.lower() != ".toml" and not path.exists():
        found = scenes.find(text)
        if found is None:
            raise SceneError(f"no such file or built-in scene (built-ins: "
                             f"{', '.join(scenes.names())})", source=text)
        if callable(found):
            return found(), text, Path(scenes.__file__).parent
        path = found
    if not path.is_file():
        raise SceneError("no such file", source=str(path))
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"not valid TOML: {exc}", source=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"cannot read: {exc}", source=str(path)) from None
    return data, str(path), path.parent


def _merge(base: dict, extra: dict) -> dict:
    out = dict(base)
    for k, v in extra.items():
        out[k] = _merge(out.get(k, {}), v) if isinstance(v, dict) and isinstance(
            out.get(k), dict) else v
    return out


def json_schema() -> dict:
    """The JSON Schema of the scene format (what ``spectral schema`` prints)."""
    schema = Scene.model_json_schema()
    schema["title"] = "spectral scene"
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    return schema


def summary(scene: LoadedScene) -> str:
    """A short human summary of a validated scene."""
    m = scene.model
    cam = m.camera
    r = m.render
    lines = [f"scene    {m.scene.name or scene.source}"
             + (f" - {m.scene.description}" if m.scene.description else ""),
             f"camera   {cam.type} eye={cam.eye} look_at={cam.look_at} fov={cam.fov_deg}°",
             f"render   {r.width}x{r.height} spp={r.spp} depth={r.max_depth} "
             f"integrator={r.integrator}",
             f"lights   {len(m.lights)}: " + ", ".join(l.type for l in m.lights),
             f"objects  {len(m.objects)}: " + ", ".join(
                 o.type + (f"({o.material})" if isinstance(o.material, str) else "")
                 for o in m.objects),
             f"materials {len(m.materials)}: " + ", ".join(sorted(m.materials))]
    return "\n".join(lines)
