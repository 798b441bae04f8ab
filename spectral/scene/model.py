"""The scene model: camera, lights, objects, materials and render settings.

The model is declared once, as pydantic models, so the same declaration validates TOML files
and Python dicts, names the field in every error, and yields the JSON Schema that
``spectral schema`` prints and ``docs/scene-format.md`` tabulates. Every field says its
meaning, unit and range. Models are frozen: a loaded scene is a value.

Conventions (right-handed, Y up, metres, angles in degrees, wavelengths in nm):

- A material holds the coefficients of the Whitted model, eq. (11):
  ``I(λ) = Ka·Ia(λ)·C(λ) + Kd·Id(λ)·C(λ) + Ks·Is(λ) + Kr·Ir(λ) + Kt·It(λ)``, with the local
  terms of eq. (1)–(5). ``kd`` multiplies ``I·cos θ`` as in eq. (2); a physically Lambertian
  surface of albedo ρ has ``kd = ρ/π`` (give ``albedo`` and it is converted).
- Light spectra are shapes normalised to unit luminance (Y = 1, see :mod:`spectral.physics.spectrum`);
  ``intensity`` (W/sr), ``irradiance`` (W/m²), ``radiance`` (W/(m²·sr)) or ``power`` (W)
  scales them (:mod:`spectral.scene.lights`).
- Objects and signed lens radii: :mod:`spectral.scene.objects`.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field, model_validator

from spectral import integrators
from spectral.scene.lights import (AreaLight, BeamLight, DirectionalLight, PointLight,
                                   SceneLight, SpotLight)
from spectral.scene.materials import SPECTRUM_TEXT, Material, SpectrumSpec
from spectral.scene.objects import (Box, Halfspace, Lens, MeshObject, Plane, Prism, SceneObject,
                                    Sphere, Transform)
from spectral.scene.types import Direction, Model, NonNegative, Positive, Vec3, described

__all__ = ["Camera", "Background", "Render", "SceneInfo", "Scene", "Transform", "Sphere",
           "Plane", "Box", "Prism", "Lens", "Halfspace", "MeshObject", "SceneObject",
           "PointLight",
           "SpotLight", "DirectionalLight", "AreaLight", "BeamLight", "SceneLight"]


# --------------------------------------------------------------------------- camera

class Camera(Model):
    """The camera, looking from eye towards look_at."""

    type: Literal["perspective", "orthographic", "thin_lens"] = described(
        "perspective", "A pinhole (perspective), parallel rays (orthographic), or a thin lens "
        "with depth of field.")
    eye: Vec3 = described((0.0, 0.0, 5.0), "The centre of projection.", unit="m")
    look_at: Vec3 = described((0.0, 0.0, 0.0), "A point at the image centre.", unit="m")
    up: Vec3 = described((0.0, 1.0, 0.0), "Which way is up in the image (made perpendicular "
                         "to the view; not along it).")
    fov_deg: Annotated[float, Field(gt=0.0, lt=180.0)] = described(
        40.0, "The vertical field of view (perspective, thin_lens); the horizontal one "
        "follows from width/height.", unit="°")
    height_m: Positive = described(
        2.0, "The height of the view of an orthographic camera.", unit="m")
    aperture_radius_m: NonNegative = described(
        0.0, "A thin lens's aperture radius; 0 is a pinhole.", unit="m")
    focus_distance_m: Positive | None = described(
        None, "A thin lens's distance to the plane in focus, along the view; default "
        "|look_at - eye|.", unit="m")
    polariser_axis: Direction | None = described(
        None, "A linear polariser in front of the camera, its axis along this world "
        "direction (made perpendicular to each ray); it passes (I + Q)/2. With [render] "
        "polarisation = true the camera sees the polarisation of what it looks at; without, "
        "it passes half of everything.")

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
    """What a ray that leaves the scene sees."""

    type: Literal["black", "constant", "image"] = described(
        "black", "Black, a constant spectrum, or an equirectangular image (+y up, the "
        "image's centre looking down -z).")
    spectrum: SpectrumSpec = described(
        "E", "The constant background's spectral shape (unit luminance): " + SPECTRUM_TEXT
        + ".")
    radiance: NonNegative = described(1.0, "Scale of the background radiance (for an "
                                      "image: of its D65-lit colours).", unit="W/(m²·sr)")
    file: str | None = described(None, "The image of an image background, relative to the "
                                 "scene file's folder.")

    @model_validator(mode="after")
    def _img(self) -> "Background":
        if self.type == "image" and not self.file:
            raise ValueError("an image background needs file")
        return self


class Render(Model):
    """Render settings; ``spectral.render`` and the ``spectral render`` flags override the
    size, samples, photons, seed and integrator. The booleans and ``attenuation`` are the
    source text's restrictions of backward tracing, each an option that can be lifted."""

    width: Annotated[int, Field(ge=1, le=16384)] = described(320, "Image width.", unit="px")
    height: Annotated[int, Field(ge=1, le=16384)] = described(240, "Image height.", unit="px")
    spp: Annotated[int, Field(ge=1, le=1 << 20)] = described(
        4, "Camera samples per pixel (supersampling antialiasing, wavelength samples).")
    seed: Annotated[int, Field(ge=0)] = described(
        0, "Random seed: the same seed gives the same image, whatever the threads or tiles.")
    max_depth: Annotated[int, Field(ge=0, le=64)] = described(
        8, "Most surface events along a path (restriction 7: stop at a depth); the point "
        "reached after them still gets its direct light (0: direct light only). Whitted's "
        f"tree is kept on a stack of {integrators.WHITTED.branch_stack} branches and needs "
        "1 + (b − 1)·max_depth of them, b the most branches one event of the scene's "
        "materials pushes (mirror, Fresnel reflection, transmission: 3 for a material with "
        "kr and kt and the Fresnel split, 2 for clear glass): a deeper Whitted render is "
        "refused before it starts.")
    min_contribution: NonNegative = described(
        1e-4, "A branch whose weight falls below this ends (restriction 7: stop at a "
        "contribution threshold).")
    exposure_stops: float | Literal["auto"] = described(
        0.0, "Display exposure: the image is scaled by 2^exposure_stops before encoding; "
        "\"auto\" puts the 99th percentile of the lit pixels' brightest sRGB channel just "
        "below white "
        "(the rasterizer takes auto as 0).", unit="stops")
    tonemap: Literal["none", "reinhard"] = described(
        "none", "Display tone mapping: none, or Reinhard's XYZ·1/(1 + Y).")
    integrator: Literal[integrators.NAMES] = described(
        "whitted", f"How the image is estimated: {integrators.described()}.")
    filter: Literal["box", "gaussian"] = described(
        "gaussian", "Pixel filter: box (uniform over the pixel) or gaussian (σ = 0.5 px, cut "
        "at 1.5 px).")
    fresnel_split: bool = described(
        True, "Split transmission at glass into Fresnel-reflected and refracted branches; "
        "false refracts all of Kt.", eq="(11)")
    shadows_through_transparent: bool = described(
        False, "Shadow rays pass transparent surfaces, attenuated by Kt at each, without "
        "bending (restriction 5); false: any surface casts a full shadow.")
    attenuation: Literal["inverse_square", "eq5", "none"] = described(
        "inverse_square", "How the light I falls off: 1/d² (inverse_square, physical), "
        "eq. (5)'s 1/(R + k) with R the path length from the eye to the point (eq5), or not "
        "at all (none).", eq="(5)")
    eq5_k: NonNegative = described(1.0, "The constant k of eq. (5)'s 1/(R + k).", unit="m",
                                   eq="(5)")
    ambient: NonNegative = described(
        0.0, "Ia of eq. (4): the ambient radiance each surface adds as Ka·Ia·C, a stand-in "
        "for light from other surfaces; 0 is off.", unit="W/(m²·sr)", eq="(4)")
    ambient_spectrum: SpectrumSpec = described(
        "E", "The ambient light's spectral shape (unit luminance): " + SPECTRUM_TEXT + ".",
        eq="(4)")
    dispersion: bool = described(
        True, "Indices of refraction vary with wavelength; false: every wavelength sees n "
        "at the d line (587.56 nm), so white light does not split.", eq="(10)")
    background: Background = described(Background(), "What escaping rays see.")
    photons: Annotated[int, Field(ge=0)] = described(
        0, "Photons traced by light tracing (integrator "
        f"{integrators.either(integrators.having(integrators.PHOTON))}), or per pass of "
        f"photon mapping ({integrators.either(integrators.having(integrators.PASS))}); 0: 8 "
        "per pixel.")
    photon_radius_px: Positive = described(
        2.0, "Photon mapping's gather radius in the first pass, in pixel widths at the "
        "visible point; it shrinks pass by pass (r_i² ∝ i^(α−1), α = 2/3).", unit="px")
    mesh_bvh: Literal["wide", "warp"] = described(
        "wide", "How rays find the triangles of meshes: wide, a 4-wide bounding volume "
        "hierarchy whose nodes test four boxes and whose leaves test four triangles at once "
        "(faster); warp, Warp's binary BVH (wp.mesh_query_ray). Both give the same hits, to "
        "float32 rounding.")
    polarisation: bool = described(
        False, "Follow the polarisation of light: Stokes vectors per wavelength through the "
        "Mueller matrices of every interface (the light tracer), measurement rows back from "
        "the camera (Whitted). False: each interface averages s and p (unpolarised "
        "Fresnel), polarisers pass half.")


class SceneInfo(Model):
    """What the scene is."""

    name: str = described("", "A short name (output files default to it).")
    description: str = described("", "One line about the scene (spectral scenes lists it).")


class Scene(Model):
    """A scene: camera, render settings, named materials, lights and objects."""

    scene: SceneInfo = described(SceneInfo(), "Name and description.")
    camera: Camera = described(Camera(), "The camera.")
    render: Render = described(Render(), "Render settings.")
    materials: dict[str, Material] = described(
        {}, "Named materials ([materials.NAME] tables) that objects refer to by name.")
    lights: list[SceneLight] = described(
        [], "The lights ([[lights]] tables), each with a type: point, spot, directional, "
        "area or beam.")
    objects: list[SceneObject] = described(
        [], "The objects ([[objects]] tables), each with a type: sphere, plane, box, prism, "
        "lens or mesh.")

    def unknown_material(self) -> tuple[int, str] | None:
        """(object index, name) of the first object naming an undefined material."""
        for i, obj in enumerate(self.objects):
            if isinstance(obj.material, str) and obj.material not in self.materials:
                return i, obj.material
        return None

    def material_of(self, obj) -> Material:
        return self.materials[obj.material] if isinstance(obj.material, str) else obj.material
