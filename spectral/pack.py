"""Pack a validated scene into the structs and arrays the Warp kernels read.

Every host → device conversion happens here, once per render: spectra become rows of one
table on the 360–830 nm grid, materials and shapes become arrays of structs, meshes merge
into one ``wp.Mesh`` (one BVH) with a material per face. The scene is data, never kernel
source, so a new scene does not recompile anything.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from spectral._warp import wp

from kernels import codes as C
from kernels import structs as K
from spectral import spectrum as S
from spectral.camera import camera_frame
from spectral.colour import CMF_Y_INTEGRAL, cmf_table, decode_srgb
from spectral.conductors import conductor_nk
from spectral.dispersion import FRAUNHOFER_NM
from spectral.errors import SceneError
from spectral.scene import (AreaLight, BeamLight, Box, DirectionalLight, ImageTexture,
                            LoadedScene, Lens, Material, MeshObject, Plane, PointLight, Prism,
                            Sphere, SpectrumTable, SpotLight)



@dataclass
class SpectrumTableBuilder:
    """Collects spectra as rows; identical requests share a row."""

    rows: list[np.ndarray] = field(default_factory=list)
    _keys: dict = field(default_factory=dict)

    def add(self, values: np.ndarray, key=None) -> int:
        if key is not None and key in self._keys:
            return self._keys[key]
        self.rows.append(np.asarray(values, np.float64))
        idx = len(self.rows) - 1
        if key is not None:
            self._keys[key] = idx
        return idx

    def array(self, device) -> wp.array:
        table = np.stack(self.rows) if self.rows else np.zeros((1, S.N_WAVELENGTHS))
        return wp.array(table.astype(np.float32), dtype=float, device=device)


def resolve_spectrum(spec, role: str) -> S.Spectrum:
    """A scene's spectrum spec as a :class:`Spectrum`.

    ``role`` is ``"light"`` (shape normalised to unit luminance; RGB via D65),
    ``"reflectance"`` (values as given; RGB by Mallett–Yuksel 2019) or ``"coefficient"``
    (absorption per metre; RGB taken as the per-channel coefficients in the same basis).
    """
    if isinstance(spec, str):
        s = S.named(spec)
        return s if role == "light" else s * (1.0 / s.max())
    if isinstance(spec, (int, float)):
        s = S.constant(float(spec))
        return s.scaled_to_luminance(1.0) if role == "light" else s
    if isinstance(spec, tuple):  # an RGB triple
        rgb = np.asarray(spec, float)
        if role == "light":
            return S.light_from_rgb(np.clip(rgb, 0, 1)).scaled_to_luminance(1.0)
        if role == "coefficient":
            return S.Spectrum(S.srgb_basis_table() @ rgb)
        return S.reflectance_from_srgb(np.clip(rgb, 0, 1))
    assert isinstance(spec, SpectrumTable)
    if spec.blackbody_K is not None:
        s = S.blackbody(spec.blackbody_K)
    elif spec.laser_nm is not None:
        s = S.laser(spec.laser_nm, spec.fwhm_nm)
    elif spec.rgb is not None:
        return resolve_spectrum(tuple(spec.rgb), role)
    elif spec.constant is not None:
        s = S.constant(spec.constant)
    else:
        s = S.from_samples(spec.wavelengths_nm, spec.values)
    if role == "light":
        return s.scaled_to_luminance(1.0)
    return s


def _key(spec, role):
    return (role, spec if not isinstance(spec, SpectrumTable) else spec.model_dump_json())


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
    emitted_power: float = 0.0        # Y-weighted power of all lights, for forward tracing


def _rotation(matrix4: np.ndarray) -> tuple[np.ndarray, float]:
    m = matrix4[:3, :3]
    s = float(np.cbrt(abs(np.linalg.det(m))))
    return m / s, s


def _frame_from_normal(n: np.ndarray, u_hint: np.ndarray | None) -> np.ndarray:
    """Columns (u, n, v) with v = u × n: the local frame of a plane (local y = normal)."""
    n = n / np.linalg.norm(n)
    if u_hint is None:
        axes = np.eye(3)
        u_hint = axes[int(np.argmin(np.abs(axes @ n)))]
    u = np.asarray(u_hint, float) - np.dot(u_hint, n) * n
    if np.linalg.norm(u) < 1e-9:
        raise ValueError("u_axis is parallel to the normal")
    u /= np.linalg.norm(u)
    return np.stack([u, n, np.cross(u, n)], axis=1)


def _frame_from_axis(axis: np.ndarray) -> np.ndarray:
    """A rotation whose third column (local z) is ``axis``."""
    z = axis / np.linalg.norm(axis)
    helper = np.array([0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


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
        self.images: list[np.ndarray] = []

    # -- spectra and textures
    def spectrum_row(self, spec, role: str) -> int:
        return self.spectra.add(resolve_spectrum(spec, role).values, _key(spec, role))

    def image(self, path_str: str, field_name: str) -> int:
        import imageio.v3 as iio

        path = self.loaded.resolve(path_str)
        try:
            img = np.asarray(iio.imread(path), dtype=np.float64)
        except Exception as exc:  # imageio raises many types for unreadable files
            raise SceneError(f"cannot read image {path}: {exc}", source=self.loaded.source,
                             field=field_name) from None
        if img.ndim == 2:
            img = np.repeat(img[..., None], 3, axis=2)
        img = img[..., :3] / (255.0 if img.max() > 1.0 else 1.0)
        self.images.append(decode_srgb(np.clip(img, 0, 1)))
        return len(self.images) - 1

    # -- materials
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
        params = model.params() if model.is_dispersive else (0.0, float(model.n(
            FRAUNHOFER_NM["d"])), 0, 0, 0, 0, 0)
        m.ior_kind = int(params[0])
        m.ior_a = _vec3(params[1:4])
        m.ior_b = _vec3(params[4:7])
        m.fresnel = int(mat.fresnel)
        m.cond_n = m.cond_k = -1
        if mat.conductor is not None:
            n, k = conductor_nk(mat.conductor)
            m.cond_n = self.spectra.add(n, ("cond_n", mat.conductor))
            m.cond_k = self.spectra.add(k, ("cond_k", mat.conductor))
        m.retro, m.retro_p, m.frost = mat.retro, mat.retro_p, mat.frost
        m.tex_kind, m.tex_scale, m.tex_a, m.tex_b, m.tex_image = C.TEX_NONE, 1.0, -1, -1, 0
        m.tex_su = m.tex_sv = 1.0
        tex = mat.texture
        if tex is not None and tex.type == "checker":
            m.tex_kind, m.tex_scale = C.TEX_CHECKER, tex.scale_m
            m.tex_a = self.spectrum_row(tex.colour_a, "reflectance")
            m.tex_b = self.spectrum_row(tex.colour_b, "reflectance")
        elif isinstance(tex, ImageTexture):
            m.tex_kind = C.TEX_IMAGE
            m.tex_image = self.image(tex.file, f"materials.{name}.texture.file")
            m.tex_su, m.tex_sv = tex.scale
        self.materials.append(m)
        return len(self.materials) - 1

    def material_of(self, obj, i: int) -> int:
        if isinstance(obj.material, str):
            if obj.material not in self.mat_index:
                self.mat_index[obj.material] = self.material(
                    self.model.materials[obj.material], obj.material)
            return self.mat_index[obj.material]
        return self.material(obj.material, f"objects[{i}].material")

    def model_material(self, obj) -> Material:
        return self.model.materials[obj.material] if isinstance(obj.material, str) \
            else obj.material

    def emitter_material(self, light) -> int:
        m = Material(emission=light.spectrum, emission_radiance=light.radiance)
        return self.material(m, light.name or "area light")

    # -- shapes
    def shape(self, obj, i: int) -> K.ShapeK | None:
        s = K.ShapeK()
        s.material = self.material_of(obj, i)
        s.closed, s.light = 1, -1
        s.textured = int(self.model_material(obj).texture is not None)
        s.a = s.b = wp.vec3(0.0)
        m4 = obj.transform.matrix()
        rot, scale = _rotation(m4)

        def xf(p):
            return m4[:3, :3] @ np.asarray(p, float) + m4[:3, 3]

        s.rot, s.scale = _mat33(rot), scale
        if isinstance(obj, Sphere):
            s.kind, s.center = C.SHAPE_SPHERE, _vec3(xf(obj.center))
            s.a = wp.vec3(obj.radius, 0.0, 0.0)
        elif isinstance(obj, Plane):
            s.kind, s.closed, s.scale = C.SHAPE_PLANE, 0, 1.0
            s.center = _vec3(xf(obj.point))
            u = None if obj.u_axis is None else rot @ np.asarray(obj.u_axis, float)
            try:
                frame = _frame_from_normal(rot @ np.asarray(obj.normal, float), u)
            except ValueError as exc:
                raise SceneError(str(exc), source=self.loaded.source,
                                 field=f"objects[{i}].u_axis") from None
            s.rot = _mat33(frame)
            hx, hz = (0.0, 0.0) if obj.size is None else (obj.size[0] / 2 * scale,
                                                          obj.size[1] / 2 * scale)
            s.a = wp.vec3(hx, hz, 0.0 if obj.radius is None else obj.radius * scale)
        elif isinstance(obj, Box):
            s.kind, s.center = C.SHAPE_BOX, _vec3(xf(obj.center))
            s.a = _vec3(np.asarray(obj.size) / 2)
        elif isinstance(obj, Prism):
            s.kind, s.center = C.SHAPE_PRISM, _vec3(xf(obj.base_center))
            height = obj.side / 2 / math.tan(math.radians(obj.apex_deg) / 2)
            s.a = wp.vec3(obj.side, height, obj.length)
        elif isinstance(obj, Lens):
            s.kind, s.center = C.SHAPE_LENS, _vec3(xf(obj.center))
            s.rot = _mat33(rot @ _frame_from_axis(np.asarray(obj.axis, float)))
            r1 = obj.r1 if math.isfinite(obj.r1) else 0.0
            r2 = obj.r2 if math.isfinite(obj.r2) else 0.0
            s.a = wp.vec3(r1, r2, obj.thickness)
            s.b = wp.vec3(obj.diameter / 2, 0.0, 0.0)
        else:
            return None
        return s

    def light_shape(self, light: AreaLight, index: int) -> K.ShapeK:
        s = K.ShapeK()
        s.material = self.emitter_material(light)
        s.light, s.scale, s.b, s.textured = index, 1.0, wp.vec3(0.0), 0
        if light.shape == "rect":
            u, v = np.asarray(light.u, float), np.asarray(light.v, float)
            n = np.cross(u, v)
            s.kind, s.closed = C.SHAPE_PLANE, 0
            s.center = _vec3(np.asarray(light.corner, float) + (u + v) / 2)
            s.rot = _mat33(_frame_from_normal(n, u))
            s.a = wp.vec3(np.linalg.norm(u) / 2, np.linalg.norm(v) / 2, 0.0)
        else:
            s.kind, s.closed = C.SHAPE_SPHERE, 0
            s.center, s.rot = _vec3(light.center), _mat33(np.eye(3))
            s.a = wp.vec3(light.radius, 0.0, 0.0)
        return s

    # -- lights
    def light(self, light, index: int) -> K.LightK:
        L = K.LightK()
        L.spectrum = self.spectrum_row(light.spectrum, "light")
        L.position = L.direction = L.u = L.v = wp.vec3(0.0)
        L.radius, L.cos_outer, L.cos_inner, L.samples, L.shape = 0.0, -1.0, -1.0, 1, C.BEAM_ROUND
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
        return L


def _inside(obj, point: np.ndarray) -> float | None:
    """The volume of solid ``obj`` if it contains ``point``, else None (analytic solids)."""
    m4 = obj.transform.matrix()
    rot, scale = _rotation(m4)
    q = rot.T @ (np.asarray(point, float) - m4[:3, 3]) / scale
    if isinstance(obj, Sphere):
        c = rot.T @ (m4[:3, :3] @ np.asarray(obj.center, float)) / scale
        inside = np.linalg.norm(q - c) < obj.radius
        return 4 / 3 * math.pi * (obj.radius * scale) ** 3 if inside else None
    if isinstance(obj, Box):
        c = rot.T @ (m4[:3, :3] @ np.asarray(obj.center, float)) / scale
        inside = np.all(np.abs(q - c) < np.asarray(obj.size) / 2)
        return float(np.prod(obj.size)) * scale ** 3 if inside else None
    if isinstance(obj, Prism):
        q = q - rot.T @ (m4[:3, :3] @ np.asarray(obj.base_center, float)) / scale
        h = obj.side / 2 / math.tan(math.radians(obj.apex_deg) / 2)
        half_w = obj.side / 2 * (1 - q[1] / h)
        inside = 0 < q[1] < h and abs(q[0]) < half_w and abs(q[2]) < obj.length / 2
        return obj.side * h / 2 * obj.length * scale ** 3 if inside else None
    if isinstance(obj, Lens):
        c = m4[:3, :3] @ np.asarray(obj.center, float) + m4[:3, 3]
        axis = rot @ np.asarray(obj.axis, float)
        axis /= np.linalg.norm(axis)
        z = float((np.asarray(point, float) - c) @ axis) / scale
        r = float(np.linalg.norm((np.asarray(point, float) - c) / scale - z * axis))
        h = obj.diameter / 2

        def face(radius, zv):
            if not math.isfinite(radius):
                return zv
            return zv + math.copysign(abs(radius) - math.sqrt(max(radius ** 2 - r ** 2, 0)),
                                      radius)

        inside = r < h and face(obj.r1, -obj.thickness / 2) < z < face(obj.r2, obj.thickness / 2)
        return math.pi * h * h * obj.thickness * scale ** 3 if inside else None
    return None


def camera_media(pk: "_Packer", eye: np.ndarray) -> tuple[wp.vec4i, int]:
    """The media the camera sits in, outermost first (for a camera inside glass or water)."""
    found = []
    for i, obj in enumerate(pk.model.objects):
        vol = _inside(obj, eye)
        if vol is not None and pk.model_material(obj).kt > 0.0:
            found.append((-vol, i, pk.material_of(obj, i)))
    mats = [m for _, _, m in sorted(found)][:4]
    return wp.vec4i(*(mats + [-1] * (4 - len(mats)))), len(mats)


def light_power(light) -> float:
    """Emitted power (Y-weighted, spectra have unit luminance) a light sends into the scene;
    0 for a directional light, which forward tracing does not emit from."""
    if isinstance(light, PointLight):
        return 4 * math.pi * light.intensity
    if isinstance(light, SpotLight):
        return light.intensity * 2 * math.pi * (1 - math.cos(math.radians(light.cone_deg)))
    if isinstance(light, AreaLight):
        if light.shape == "rect":
            return light.radiance * math.pi * float(np.linalg.norm(np.cross(light.u, light.v)))
        return light.radiance * math.pi * 4 * math.pi * light.radius ** 2
    if isinstance(light, BeamLight):
        return light.power
    return 0.0


def light_sampling_tables(rows: list[np.ndarray], lights: list, models: list):
    """Per-light wavelength CDFs ∝ S(λ)·(x̄ + ȳ + z̄)(λ) over 1 nm bins, and the CDF for
    picking a light in proportion to its power (forward tracing)."""
    cmf = cmf_table().sum(axis=1)
    cdfs = np.zeros((max(len(lights), 1), S.N_WAVELENGTHS), np.float64)
    for i, L in enumerate(lights):
        f = rows[L.spectrum] * cmf
        bins = 0.5 * (f[1:] + f[:-1])
        total = bins.sum()
        cdfs[i, 1:] = np.cumsum(bins) / total if total > 0 else np.linspace(0, 1, len(bins))
    power = np.array([light_power(m) for m in models] or [0.0])
    pick = np.concatenate([[0.0], np.cumsum(power)])
    pick = pick / pick[-1] if pick[-1] > 0 else pick
    return cdfs, pick


def _dummy(dtype, device, n=1):
    return wp.zeros(n, dtype=dtype, device=device)


def _closed_mesh(faces: np.ndarray) -> bool:
    """Watertight: every edge is shared by exactly two faces."""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    return bool(len(counts)) and bool(np.all(counts == 2))


def _pack_meshes(pk: _Packer, sc, device: str, keep: list) -> int:
    from spectral.meshes import load_mesh, vertex_normals

    verts, faces, normals, uvs, fmat, fflags = [], [], [], [], [], []
    base = 0
    for i, obj in enumerate(pk.model.objects):
        if not isinstance(obj, MeshObject):
            continue
        mesh = load_mesh(pk.loaded.resolve(obj.file), source=pk.loaded.source,
                         field=f"objects[{i}].file")
        m4 = obj.transform.matrix()
        v = mesh.vertices @ m4[:3, :3].T + m4[:3, 3]
        f = mesh.faces.astype(np.int64)
        verts.append(v)
        faces.append(f + base)
        normals.append(vertex_normals(v, f, weighting="angle"))
        uvs.append(mesh.uvs if mesh.uvs is not None else np.zeros((len(v), 2)))
        mat = pk.material_of(obj, i)
        fmat.append(np.full(len(f), mat))
        fflags.append(np.full(len(f), C.FACE_SMOOTH * int(obj.smooth)
                             | C.FACE_CLOSED * int(_closed_mesh(f))))
        base += len(v)
    if not verts:
        sc.has_mesh, sc.mesh = 0, wp.uint64(0)
        sc.mesh_vn, sc.mesh_uv = _dummy(wp.vec3, device), _dummy(wp.vec2, device)
        sc.mesh_idx, sc.face_mat, sc.face_flags = (_dummy(int, device), _dummy(int, device),
                                                   _dummy(int, device))
        return 0
    V = np.concatenate(verts).astype(np.float32)
    F = np.concatenate(faces).astype(np.int32).reshape(-1)
    points = wp.array(V, dtype=wp.vec3, device=device)
    idx = wp.array(F, dtype=int, device=device)
    mesh = wp.Mesh(points=points, indices=idx)
    keep += [points, idx, mesh]
    sc.has_mesh, sc.mesh = 1, mesh.id
    sc.mesh_vn = wp.array(np.concatenate(normals).astype(np.float32), dtype=wp.vec3,
                          device=device)
    sc.mesh_uv = wp.array(np.concatenate(uvs).astype(np.float32), dtype=wp.vec2, device=device)
    sc.mesh_idx = idx
    sc.face_mat = wp.array(np.concatenate(fmat).astype(np.int32), dtype=int, device=device)
    sc.face_flags = wp.array(np.concatenate(fflags).astype(np.int32), dtype=int, device=device)
    return len(F) // 3


def pack_scene(loaded: LoadedScene, *, device: str = "cpu", width: int | None = None,
               height: int | None = None, seed: int | None = None) -> PackedScene:
    """Build the kernels' view of ``loaded`` on ``device``."""
    model = loaded.model
    r = model.render
    width, height = width or r.width, height or r.height
    pk = _Packer(loaded, device)
    sc = K.SceneK()
    keep: list = []

    shapes = [s for i, o in enumerate(model.objects) if (s := pk.shape(o, i)) is not None]
    lights = []
    for li, light in enumerate(model.lights):
        lights.append(pk.light(light, li))
        if isinstance(light, AreaLight):
            shapes.append(pk.light_shape(light, li))
    n_tri = _pack_meshes(pk, sc, device, keep)
    frame = camera_frame(model.camera, width, height)
    sc.cam_media, sc.cam_media_count = camera_media(pk, frame.eye)

    # Tables the kernels always need: the Mallett–Yuksel basis and D65 (RGB images).
    basis = S.srgb_basis_table()
    sc.basis_r, sc.basis_g, sc.basis_b = (pk.spectra.add(basis[:, c], ("basis", c))
                                          for c in range(3))
    sc.d65 = pk.spectra.add(S.d65().values, ("light", "D65"))
    sc.ambient, sc.ambient_spec = r.ambient, pk.spectrum_row(r.ambient_spectrum, "light")
    bg = r.background
    sc.bg_kind, sc.bg_spec, sc.bg_scale, sc.bg_image = C.BG_BLACK, -1, bg.radiance, 0
    if bg.type == "constant":
        sc.bg_kind, sc.bg_spec = C.BG_CONSTANT, pk.spectrum_row(bg.spectrum, "light")
    elif bg.type == "image":
        sc.bg_kind, sc.bg_image = C.BG_IMAGE, pk.image(bg.file, "render.background.file")

    cdfs, pick = light_sampling_tables(pk.spectra.rows, lights, list(model.lights))
    sc.light_cdf = wp.array(cdfs.astype(np.float32), dtype=float, device=device)
    sc.light_pick = wp.array(pick.astype(np.float32), dtype=float, device=device)
    sc.shapes = wp.array(shapes or [K.ShapeK()], dtype=K.ShapeK, device=device)
    sc.n_shapes = len(shapes)
    sc.materials = wp.array(pk.materials or [K.MaterialK()], dtype=K.MaterialK, device=device)
    sc.lights = wp.array(lights or [K.LightK()], dtype=K.LightK, device=device)
    sc.n_lights = len(lights)
    sc.spectra = pk.spectra.array(device)
    sc.cmf = wp.array(cmf_table().astype(np.float32), dtype=wp.vec3, device=device)
    sc.cmf_norm = float(CMF_Y_INTEGRAL)  # ∫ȳ dλ: a flat unit spectrum has Y = 1
    if pk.images:
        info = np.zeros((len(pk.images), 3), np.int32)
        off = 0
        for k, img in enumerate(pk.images):
            info[k] = (img.shape[1], img.shape[0], off)
            off += img.shape[0] * img.shape[1]
        sc.tex_rgb = wp.array(np.concatenate([i.reshape(-1, 3) for i in pk.images])
                              .astype(np.float32), dtype=wp.vec3, device=device)
        sc.tex_info = wp.array(info, dtype=wp.vec3i, device=device)
    else:
        sc.tex_rgb, sc.tex_info = _dummy(wp.vec3, device), _dummy(wp.vec3i, device)
    sc.max_depth, sc.min_contrib = r.max_depth, r.min_contribution
    sc.fresnel_split, sc.shadow_transparent = int(r.fresnel_split), int(
        r.shadows_through_transparent)
    sc.atten_mode = C.ATTENUATIONS[r.attenuation]
    sc.eq5_k, sc.dispersion = r.eq5_k, int(r.dispersion)
    sc.ray_eps = 1.0e-5
    sc.seed = int(r.seed if seed is None else seed) & 0x7FFFFFFF

    cam = camera_struct(frame, r.filter)
    power = float(sum(light_power(m) for m in model.lights))
    return PackedScene(sc, cam, width, height, device, keep, n_tri, pk.spectra, power)


def camera_struct(frame, filter_name: str = "gaussian") -> K.CameraK:
    c = K.CameraK()
    c.kind = frame.kind
    c.eye, c.forward, c.right, c.up = (_vec3(frame.eye), _vec3(frame.forward),
                                      _vec3(frame.right), _vec3(frame.up))
    c.tan_half_fov, c.half_height, c.aspect = frame.tan_half_fov, frame.half_height_m, frame.aspect
    c.aperture, c.focus = frame.aperture_radius_m, frame.focus_distance_m
    c.width, c.height = frame.width, frame.height
    c.filter = C.FILTERS[filter_name]
    return c
