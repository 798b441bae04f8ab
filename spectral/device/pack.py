"""Pack a validated scene into the structs and arrays the Warp kernels read.

Every host → device conversion happens here, once per render: spectra become rows of one
table on the 360–830 nm grid (:mod:`spectral.device.tables`), materials, shapes
(:mod:`spectral.geometry.shapes`) and lights become arrays of structs, meshes merge into one
triangle set with its BVHs (:mod:`spectral.device.meshes`). The scene is data, never kernel
source, so a new scene does not recompile anything.

This module, ``tables`` and ``meshes`` are also built in float64 by the optics bench (one
type substitution of their source, :mod:`spectral.optics_bench.float64`): Warp values are
made only through ``wp.vec3``/``wp.mat33``/``dtype=float`` spellings that it rewrites.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from kernels import codes as C
from kernels import structs as K
from spectral.device.assets import read_image
from spectral.device.meshes import pack_meshes
from spectral.device.runtime import wp
from spectral.device.tables import (SpectrumTableBuilder, guide_table, image_tables,
                                    light_sampling_tables, photon_power)
from spectral.errors import SceneError
from spectral.geometry.camera import camera_frame
from spectral.geometry.shapes import frame_from_normal, shape_type
from spectral.physics import illuminants as IL
from spectral.physics import rgb_spectra as RGB
from spectral.physics.conductors import conductor_nk
from spectral.physics.dispersion import FRAUNHOFER_NM
from spectral.physics.spectrum import CMF_Y_INTEGRAL, cmf_table
from spectral.scene import (AreaLight, BeamLight, DirectionalLight, ImageTexture, LoadedScene,
                            Material, PointLight, SpotLight)
from spectral.scene.spectra import resolve_spectrum, spectrum_key


@dataclass
class PackedScene:
    """Everything a launch needs, plus host-side facts for metadata and tests."""

    scene: wp.types.struct
    camera: wp.types.struct
    width: int
    height: int
    device: str
    keep: list = field(default_factory=list)  # owners of device memory (mesh, arrays)
    n_triangles: int = 0
    spectra: SpectrumTableBuilder | None = None
    emitted_power: float = 0.0        # Y-weighted power the photons carry (forward tracing)
    object_materials: dict = field(default_factory=dict)  # object index → material index


def _mat33(m: np.ndarray) -> wp.mat33:
    return wp.mat33(*[float(v) for v in np.asarray(m, float).reshape(-1)])


def _vec3(v) -> wp.vec3:
    return wp.vec3(*[float(c) for c in v])


class _Packer:
    def __init__(self, loaded: LoadedScene, device: str):
        self.loaded = loaded
        self.model = loaded.model
        self.device = device
        self.spectra = SpectrumTableBuilder()
        self.materials: list = []
        self.mat_index: dict[str, int] = {}
        self.object_materials: dict[int, int] = {}
        self.images: list[np.ndarray] = []

    # -- spectra and textures
    def spectrum_row(self, spec, role: str) -> int:
        return self.spectra.add(resolve_spectrum(spec, role).values, spectrum_key(spec, role))

    def image(self, path_str: str, field_name: str) -> int:
        self.images.append(read_image(self.loaded, path_str, field_name))
        return len(self.images) - 1

    # -- materials
    def _texture(self, m, tex, name: str) -> None:
        m.tex_kind, m.tex_scale, m.tex_a, m.tex_b, m.tex_image = C.TEX_NONE, 1.0, -1, -1, 0
        m.tex_su = m.tex_sv = 1.0
        if tex is not None and tex.type == "checker":
            m.tex_kind, m.tex_scale = C.TEX_CHECKER, tex.scale_m
            m.tex_a = self.spectrum_row(tex.colour_a, "reflectance")
            m.tex_b = self.spectrum_row(tex.colour_b, "reflectance")
        elif isinstance(tex, ImageTexture):
            m.tex_kind = C.TEX_IMAGE
            m.tex_image = self.image(tex.file, f"materials.{name}.texture.file")
            m.tex_su, m.tex_sv = tex.scale

    def material(self, mat: Material, name: str) -> int:
        m = K.MaterialK()
        m.ka, m.kd, m.ks, m.p = mat.ka, mat.kd_effective, mat.ks, mat.p
        m.kr, m.kt = mat.kr, mat.kt
        m.colour = self.spectrum_row(mat.colour, "reflectance")
        m.reflect = -1 if mat.reflectance is None else self.spectrum_row(mat.reflectance,
                                                                         "reflectance")
        m.absorb = -1 if mat.absorption_per_m is None else self.spectrum_row(
            mat.absorption_per_m, "coefficient")
        m.emit = -1 if mat.emission is None else self.spectrum_row(mat.emission, "light")
        m.emit_scale = mat.emission_radiance
        model = mat.ior_model()
        params = model.params() if model.is_dispersive else (
            float(C.IOR_CONSTANT), float(model.n(FRAUNHOFER_NM["d"]))) + (0.0,) * 11
        m.ior_kind = int(params[0])       # (code, B1..B6, C1..C6) for a Sellmeier glass
        m.ior_a, m.ior_c = _vec3(params[1:4]), _vec3(params[4:7])
        m.ior_b, m.ior_d = _vec3(params[7:10]), _vec3(params[10:13])
        m.fresnel = int(mat.fresnel)
        m.cond_n = m.cond_k = -1
        if mat.conductor is not None:
            n, k = conductor_nk(mat.conductor)
            m.cond_n = self.spectra.add(n, ("cond_n", mat.conductor))
            m.cond_k = self.spectra.add(k, ("cond_k", mat.conductor))
        m.retro, m.retro_p, m.frost = mat.retro, mat.retro_p, mat.frost
        m.polariser, m.pol_axis = 0, wp.vec3(0.0)
        if mat.polariser_axis is not None:
            axis = np.asarray(mat.polariser_axis, float)
            m.polariser, m.pol_axis = 1, _vec3(axis / np.linalg.norm(axis))
        self._texture(m, mat.texture, name)
        self.materials.append(m)
        return len(self.materials) - 1

    def material_of(self, obj, i: int) -> int:
        if i not in self.object_materials:
            if isinstance(obj.material, str):
                if obj.material not in self.mat_index:
                    self.mat_index[obj.material] = self.material(
                        self.model.materials[obj.material], obj.material)
                self.object_materials[i] = self.mat_index[obj.material]
            else:
                self.object_materials[i] = self.material(obj.material, f"objects[{i}].material")
        return self.object_materials[i]

    # -- shapes
    def shape(self, obj, i: int) -> K.ShapeK | None:
        st = shape_type(obj)
        if st is None:
            return None  # a mesh: packed into the BVH
        s = K.ShapeK()
        s.material = self.material_of(obj, i)
        s.light = -1
        s.textured = int(self.model.material_of(obj).texture is not None)
        try:
            p = st.pack(obj)
        except ValueError as exc:
            raise SceneError(str(exc), source=self.loaded.source,
                             field=f"objects[{i}].u_axis") from None
        s.kind, s.closed, s.scale = p.kind, p.closed, p.scale
        s.center, s.rot = _vec3(p.center), _mat33(p.rot)
        s.a, s.b = _vec3(p.a), _vec3(p.b)
        return s

    def light_shape(self, light: AreaLight, index: int) -> K.ShapeK:
        s = K.ShapeK()
        s.material = self.material(Material(emission=light.spectrum,
                                            emission_radiance=light.radiance),
                                   light.name or "area light")
        s.light, s.scale, s.b, s.textured, s.closed = index, 1.0, wp.vec3(0.0), 0, 0
        if light.shape == "rect":
            u, v = np.asarray(light.u, float), np.asarray(light.v, float)
            s.kind = C.SHAPE_PLANE
            s.center = _vec3(np.asarray(light.corner, float) + (u + v) / 2)
            s.rot = _mat33(frame_from_normal(np.cross(u, v), u))
            s.a = wp.vec3(np.linalg.norm(u) / 2, np.linalg.norm(v) / 2, 0.0)
        else:
            s.kind = C.SHAPE_SPHERE
            s.center, s.rot = _vec3(light.center), _mat33(np.eye(3))
            s.a = wp.vec3(light.radius, 0.0, 0.0)
        return s

    # -- lights
    def light(self, light, index: int) -> K.LightK:
        L = K.LightK()
        L.spectrum = self.spectrum_row(light.spectrum, "light")
        L.position = L.direction = L.u = L.v = wp.vec3(0.0)
        L.radius, L.cos_outer, L.cos_inner, L.samples = 0.0, -1.0, -1.0, 1
        L.shape = C.BEAM_ROUND
        if isinstance(light, PointLight):
            L.kind, L.scale, L.position = C.LIGHT_POINT, light.intensity, _vec3(light.position)
        elif isinstance(light, SpotLight):
            L.kind, L.scale, L.position = C.LIGHT_SPOT, light.intensity, _vec3(light.position)
            d = np.asarray(light.direction, float)
            L.direction = _vec3(d / np.linalg.norm(d))
            L.cos_outer = math.cos(math.radians(light.cone_deg))
            L.cos_inner = math.cos(math.radians(max(light.cone_deg - light.falloff_deg, 0.0)))
        elif isinstance(light, DirectionalLight):
            d = np.asarray(light.direction, float)
            L.kind, L.scale, L.direction = (C.LIGHT_DIRECTIONAL, light.irradiance,
                                            _vec3(d / np.linalg.norm(d)))
        elif isinstance(light, AreaLight):
            L.scale, L.samples = light.radiance, light.samples
            if light.shape == "rect":
                L.kind, L.position = C.LIGHT_RECT, _vec3(light.corner)
                L.u, L.v = _vec3(light.u), _vec3(light.v)
            else:
                L.kind, L.position, L.radius = C.LIGHT_SPHERE, _vec3(light.center), light.radius
        elif isinstance(light, BeamLight):
            self._beam(L, light, index)
        return L

    def _beam(self, L, light: BeamLight, index: int) -> None:
        d = np.asarray(light.direction, float)
        L.kind, L.scale, L.position = C.LIGHT_BEAM, light.power, _vec3(light.origin)
        d = d / np.linalg.norm(d)
        L.direction, L.radius = _vec3(d), light.radius
        if light.shape == "slit":
            right = np.cross(d, np.asarray(light.up, float))
            if np.linalg.norm(right) < 1e-9:
                raise SceneError("up is parallel to the beam direction",
                                 source=self.loaded.source, field=f"lights[{index}].up")
            right /= np.linalg.norm(right)
            L.shape = C.BEAM_SLIT
            L.u = _vec3(right * light.width)
            L.v = _vec3(np.cross(right, d) * light.height)


def bounding_sphere(model, mesh_points=None) -> tuple[np.ndarray, float]:
    """Centre and radius of a sphere around every bounded object (analytic shapes, meshes,
    area lights); radius 0 when nothing is bounded (infinite planes alone)."""
    boxes = [b for o in model.objects if (st := shape_type(o)) is not None
             and (b := st.bounds(o)) is not None]
    if mesh_points is not None and len(mesh_points):
        boxes.append((mesh_points.min(0), mesh_points.max(0)))
    for light in model.lights:
        if isinstance(light, AreaLight) and light.shape == "rect":
            q = np.asarray(light.corner, float)
            c = np.array([q, q + light.u, q + light.v, q + np.add(light.u, light.v)])
            boxes.append((c.min(0), c.max(0)))
        elif isinstance(light, AreaLight):
            boxes.append((np.subtract(light.center, light.radius),
                          np.add(light.center, light.radius)))
    if not boxes:
        return np.zeros(3), 0.0
    lo = np.min([b[0] for b in boxes], axis=0)
    hi = np.max([b[1] for b in boxes], axis=0)
    return (lo + hi) / 2, float(np.linalg.norm(hi - lo) / 2)


def media_around(model, object_materials: dict[int, int], point) -> tuple[wp.vec4i, int]:
    """The media a point sits in, outermost (largest) first: the transparent solids that
    contain it (a camera inside glass or water, a ray starting in a drop)."""
    found = []
    for i, obj in enumerate(model.objects):
        st = shape_type(obj)
        vol = None if st is None else st.contains(obj, point)
        if vol is not None and model.material_of(obj).kt > 0.0 and i in object_materials:
            found.append((-vol, i, object_materials[i]))
    mats = [m for _, _, m in sorted(found)][:C.MAX_MEDIA]
    return wp.vec4i(*(mats + [-1] * (C.MAX_MEDIA - len(mats)))), len(mats)


def _tables(pk: _Packer, sc, r) -> None:
    """The Mallett–Yuksel basis and D65 (RGB images), ambient and background."""
    basis = RGB.srgb_basis_table()
    sc.basis_r, sc.basis_g, sc.basis_b = (pk.spectra.add(basis[:, c], ("basis", c))
                                          for c in range(3))
    sc.d65 = pk.spectra.add(IL.d65().values, ("light", "D65"))
    sc.ambient, sc.ambient_spec = r.ambient, pk.spectrum_row(r.ambient_spectrum, "light")
    bg = r.background
    sc.bg_kind, sc.bg_spec, sc.bg_scale, sc.bg_image = C.BG_BLACK, -1, bg.radiance, 0
    if bg.type == "constant":
        sc.bg_kind, sc.bg_spec = C.BG_CONSTANT, pk.spectrum_row(bg.spectrum, "light")
    elif bg.type == "image":
        sc.bg_kind, sc.bg_image = C.BG_IMAGE, pk.image(bg.file, "render.background.file")


def unit_roundoff() -> float:
    """u of the kernels' working precision (2⁻²⁴; 2⁻⁵³ in the optics bench's float64 twin,
    whose ``wp.vec3`` is ``wp.vec3d``): the scale of every hit point's error bound."""
    return float(np.finfo(wp.dtype_to_numpy(wp.vec3._wp_scalar_type_)).eps) / 2.0


def _settings(sc, r, seed) -> None:
    sc.max_depth, sc.min_contrib = r.max_depth, r.min_contribution
    sc.fresnel_split = int(r.fresnel_split)
    sc.shadow_transparent = int(r.shadows_through_transparent)
    sc.atten_mode = C.ATTENUATIONS[r.attenuation]
    sc.eq5_k, sc.dispersion = r.eq5_k, int(r.dispersion)
    sc.seed = int(r.seed if seed is None else seed) & 0x7FFFFFFF
    sc.polarised = int(r.polarisation)


def pack_scene(loaded: LoadedScene, *, device: str = "cpu", width: int | None = None,
               height: int | None = None, seed: int | None = None,
               delta_photons: bool = False) -> PackedScene:
    """Build the kernels' view of ``loaded`` on ``device``; with ``delta_photons`` photons
    leave from the delta lights alone (integrator ``path+light``)."""
    model, r = loaded.model, loaded.model.render
    width, height = width or r.width, height or r.height
    pk, sc, keep = _Packer(loaded, device), K.SceneK(), []
    shapes = [s for i, o in enumerate(model.objects) if (s := pk.shape(o, i)) is not None]
    lights = []
    for li, light in enumerate(model.lights):
        lights.append(pk.light(light, li))
        if isinstance(light, AreaLight):
            shapes.append(pk.light_shape(light, li))
    geo = K.GeometryK()
    n_tri, vertices = pack_meshes(pk, geo, device, keep)
    centre, radius = bounding_sphere(model, vertices)
    for L in lights:
        if L.kind == C.LIGHT_DIRECTIONAL:   # the sun's photons leave from a disc this wide
            L.position, L.radius = _vec3(centre), radius
    sun_area = math.pi * radius ** 2
    frame = camera_frame(model.camera, width, height)
    sc.cam_media, sc.cam_media_count = media_around(model, pk.object_materials, frame.eye)
    _tables(pk, sc, r)
    cdfs, pick = light_sampling_tables(pk.spectra.rows, lights, list(model.lights),
                                       delta_photons, sun_area)
    sc.light_cdf = wp.array(cdfs, dtype=float, device=device)   # float64 in the twin
    sc.light_guide = wp.array(guide_table(sc.light_cdf.numpy(), C.GUIDE_CELLS),
                              dtype=wp.int32, device=device)
    sc.light_pick = wp.array(pick, dtype=float, device=device)
    geo.shapes = wp.array(shapes or [K.ShapeK()], dtype=K.ShapeK, device=device)
    geo.n_shapes = len(shapes)
    geo.unit_roundoff = unit_roundoff()
    sc.geo = geo
    sc.materials = wp.array(pk.materials or [K.MaterialK()], dtype=K.MaterialK, device=device)
    sc.lights = wp.array(lights or [K.LightK()], dtype=K.LightK, device=device)
    sc.n_lights = len(lights)
    sc.spectra = pk.spectra.array(device)
    sc.cmf = wp.array(cmf_table(), dtype=wp.vec3, device=device)
    sc.cmf_norm = float(CMF_Y_INTEGRAL)  # ∫ȳ dλ: a flat unit spectrum has Y = 1
    sc.tex_rgb, sc.tex_info = image_tables(pk.images, device)
    _settings(sc, r, seed)
    power = float(sum(photon_power(m, delta_photons, sun_area) for m in model.lights))
    return PackedScene(sc, camera_struct(frame, r.filter, model.camera.polariser_axis), width,
                       height, device, keep, n_tri,
                       pk.spectra, power, dict(pk.object_materials))


def camera_struct(frame, filter_name: str = "gaussian", polariser_axis=None) -> K.CameraK:
    c = K.CameraK()
    c.kind = frame.kind
    c.eye, c.forward, c.right, c.up = (_vec3(frame.eye), _vec3(frame.forward),
                                      _vec3(frame.right), _vec3(frame.up))
    c.tan_half_fov, c.half_height, c.aspect = frame.tan_half_fov, frame.half_height_m, frame.aspect
    c.aperture, c.focus = frame.aperture_radius_m, frame.focus_distance_m
    c.width, c.height = frame.width, frame.height
    c.filter = C.FILTERS[filter_name]
    c.polariser, c.pol_axis = 0, wp.vec3(0.0)
    if polariser_axis is not None:
        axis = np.asarray(polariser_axis, float)
        c.polariser, c.pol_axis = 1, _vec3(axis / np.linalg.norm(axis))
    return c
