"""The scene as the kernels see it: plain structs and arrays, filled by spectral.pack.

Direction convention (stated once, here): a ray travels along ``d``; at a hit, ``wo = −d``
points back to where the ray came from, light directions ``l`` point from the surface to the
light. Normals stored in shapes are outward; the integrator orients them to the incident side.
"""

import warp as wp

# Shape kinds
SHAPE_SPHERE = wp.constant(0)
SHAPE_PLANE = wp.constant(1)
SHAPE_BOX = wp.constant(2)
SHAPE_PRISM = wp.constant(3)
SHAPE_LENS = wp.constant(4)

# Light kinds
LIGHT_POINT = wp.constant(0)
LIGHT_SPOT = wp.constant(1)
LIGHT_DIRECTIONAL = wp.constant(2)
LIGHT_RECT = wp.constant(3)
LIGHT_SPHERE = wp.constant(4)
LIGHT_BEAM = wp.constant(5)

# Texture kinds
TEX_NONE = wp.constant(0)
TEX_CHECKER = wp.constant(1)
TEX_IMAGE = wp.constant(2)

# Background kinds
BG_BLACK = wp.constant(0)
BG_CONSTANT = wp.constant(1)
BG_IMAGE = wp.constant(2)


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
    ior_kind: int
    ior_a: wp.vec3
    ior_b: wp.vec3
    fresnel: int
    cond_n: int          # conductor n(λ) and k(λ) rows, −1 = not a conductor
    cond_k: int
    retro: float
    retro_p: float
    frost: float
    tex_kind: int
    tex_scale: float
    tex_a: int
    tex_b: int
    tex_image: int
    tex_su: float
    tex_sv: float


@wp.struct
class ShapeK:
    kind: int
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
    kind: int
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
    shape: int           # beams: 0 round (radius), 1 slit (u = width vector, v = height vector)


@wp.struct
class CameraK:
    kind: int            # 0 perspective, 1 orthographic, 2 thin lens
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
    filter: int          # 0 box, 1 gaussian


@wp.struct
class SceneK:
    shapes: wp.array(dtype=ShapeK)
    n_shapes: int
    materials: wp.array(dtype=MaterialK)
    lights: wp.array(dtype=LightK)
    n_lights: int
    spectra: wp.array2d(dtype=float)
    cmf: wp.array(dtype=wp.vec3)
    cmf_norm: float
    mesh: wp.uint64
    has_mesh: int
    mesh_vn: wp.array(dtype=wp.vec3)
    mesh_uv: wp.array(dtype=wp.vec2)
    mesh_idx: wp.array(dtype=int)
    face_mat: wp.array(dtype=int)
    face_flags: wp.array(dtype=int)   # bit 0 smooth normals, bit 1 closed solid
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
    atten_mode: int
    eq5_k: float
    ambient: float
    ambient_spec: int
    dispersion: int
    bg_kind: int
    bg_spec: int
    bg_scale: float
    bg_image: int
    ray_eps: float
    seed: int
    cam_media: wp.vec4i               # media around the camera, outermost first
    cam_media_count: int
    # Forward tracing: per-light wavelength CDFs (rows of 471 values over 1 nm bins) and the
    # power-weighted CDF for choosing a light.
    light_cdf: wp.array2d(dtype=float)
    light_pick: wp.array(dtype=float)
