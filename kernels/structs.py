"""The scene as the kernels see it: plain structs and arrays, filled by spectral.pack.

Direction convention (stated once, here): a ray travels along ``d``; at a hit, ``wo = −d``
points back to where the ray came from, light directions ``l`` point from the surface to the
light. Normals stored in shapes are outward; the integrator orients them to the incident side.
The integer fields (kinds, modes) hold the codes of :mod:`kernels.codes`.
"""

import warp as wp

from kernels.wide_bvh import WideBVHK


@wp.struct
class MaterialK:
    ka: float
    kd: float
    ks: float
    p: float
    kr: float
    kt: float
    colour: int          # spectrum row of C(λ), −1 = 1
    reflect: int         # mirror reflectance spectrum row (poor polish), −1 = 1
    absorb: int          # absorption coefficient per metre, −1 = none
    emit: int            # emission spectrum row, −1 = none
    emit_scale: float
    ior_kind: int        # IOR_*
    ior_a: wp.vec3       # constant n; Cauchy A, B, C; Sellmeier B1-3
    ior_b: wp.vec3       # Sellmeier C1-3 (µm²)
    ior_c: wp.vec3       # Sellmeier B4-6
    ior_d: wp.vec3       # Sellmeier C4-6 (µm²)
    fresnel: int
    cond_n: int          # conductor n(λ) and k(λ) rows, −1 = not a conductor
    cond_k: int
    retro: float
    retro_p: float
    frost: float
    tex_kind: int        # TEX_*
    tex_scale: float
    tex_a: int
    tex_b: int
    tex_image: int
    tex_su: float
    tex_sv: float
    polariser: int       # 1: a linear polariser sheet, axis pol_axis (world)
    pol_axis: wp.vec3


@wp.struct
class ShapeK:
    kind: int            # SHAPE_*
    material: int
    closed: int          # 1: a solid whose inside is a medium
    light: int           # index of the light this shape is the surface of, −1 otherwise
    textured: int        # 1 if its material has a texture (then uv is computed)
    center: wp.vec3
    rot: wp.mat33        # local → world rotation (columns are the local axes)
    scale: float
    a: wp.vec3
    b: wp.vec3


@wp.struct
class LightK:
    kind: int            # LIGHT_*
    spectrum: int
    scale: float         # W/sr (point, spot), W/m² (directional), radiance (area), W (beam)
    position: wp.vec3
    direction: wp.vec3
    u: wp.vec3
    v: wp.vec3
    radius: float
    cos_outer: float
    cos_inner: float
    samples: int
    shape: int           # beams: BEAM_ROUND (radius), BEAM_SLIT (u = width, v = height vector)


@wp.struct
class CameraK:
    kind: int            # CAMERA_*
    eye: wp.vec3
    forward: wp.vec3
    right: wp.vec3
    up: wp.vec3
    tan_half_fov: float
    half_height: float
    aspect: float
    aperture: float
    focus: float
    width: int
    height: int
    filter: int          # FILTER_*
    polariser: int       # 1: an ideal linear polariser in front of the lens, axis pol_axis
    pol_axis: wp.vec3


@wp.struct
class MeshK:
    """Every triangle mesh of a scene, merged: its ray structure and per-vertex and per-face
    data."""

    mesh: wp.uint64                    # the wp.Mesh, when bvh_kind is MESH_BVH_WARP
    bvh_kind: int                      # MESH_BVH_*: which structure answers the ray queries
    bvh: WideBVHK                      # the 4-wide BVH of the same triangles
    vn: wp.array(dtype=wp.vec3)
    uv: wp.array(dtype=wp.vec2)
    idx: wp.array(dtype=int)
    pts: wp.array(dtype=wp.vec3)       # the vertices, for hit points from barycentrics
    face_mat: wp.array(dtype=int)
    face_flags: wp.array(dtype=int)    # FACE_SMOOTH | FACE_CLOSED


@wp.struct
class GeometryK:
    """What a ray query reads, apart from the rest of the scene: a function the compiler
    keeps out of line copies its struct arguments at every call, so the closest-hit query
    takes this (about 130 bytes; the mesh's arrays sit behind a one-element array) and not
    the whole scene (over a kilobyte). It is 128 bytes in both precisions (u is held in
    float64): at 124 bytes the copy was made by two overlapping 64-byte moves, and reading
    it back stalled on store forwarding at every call."""

    shapes: wp.array(dtype=ShapeK)
    n_shapes: int
    has_mesh: int
    meshes: wp.array(dtype=MeshK)      # one element (a stand-in when has_mesh is 0)
    unit_roundoff: wp.float64          # u of the working precision: 2^-24, or 2^-53 (exact)


@wp.struct
class SceneK:
    geo: GeometryK
    materials: wp.array(dtype=MaterialK)
    lights: wp.array(dtype=LightK)
    n_lights: int
    spectra: wp.array2d(dtype=float)
    cmf: wp.array(dtype=wp.vec3)
    cmf_norm: float
    tex_rgb: wp.array(dtype=wp.vec3)  # all image texels, linear sRGB
    tex_info: wp.array(dtype=wp.vec3i)  # (width, height, offset) per image
    basis_r: int                       # Mallett–Yuksel 2019 basis rows
    basis_g: int
    basis_b: int
    d65: int
    max_depth: int
    min_contrib: float
    fresnel_split: int
    shadow_transparent: int
    atten_mode: int                    # ATTEN_*
    eq5_k: float
    ambient: float
    ambient_spec: int
    dispersion: int
    bg_kind: int                       # BG_*
    bg_spec: int
    bg_scale: float
    bg_image: int
    seed: int
    polarised: int                     # 1: follow Stokes vectors (light, Whitted)
    cam_media: wp.vec4i               # media around the camera, outermost first
    cam_media_count: int
    # Forward tracing: per-light wavelength CDFs (rows of 471 values over 1 nm bins) and the
    # power-weighted CDF for choosing a light.
    light_cdf: wp.array2d(dtype=float)
    light_guide: wp.array2d(dtype=wp.int32)  # per light and cell of u: where its search starts
    light_pick: wp.array(dtype=float)
