"""Scene queries shared by every integrator: closest hit, shadow transmittance, surface
colour, indices of refraction of the media on both sides of an interface, the background.
"""

import warp as wp

from kernels.geometry import (MISS, SurfHit, abs3, gamma, hit_box, hit_lens, hit_plane,
                              hit_prism, make_hit, no_hit, refine_local, sphere_roots,
                              sphere_uv)
from kernels.optics import fresnel_conductor, ior_at
from kernels.spectra import spectrum4, spectrum_at
from kernels.codes import (BG_CONSTANT, BG_IMAGE, FACE_CLOSED, FACE_SMOOTH, MAX_MEDIA,
                           MESH_BVH_WIDE,
                           SHAPE_BOX, SHAPE_HALFSPACE, SHAPE_LENS, SHAPE_PLANE, SHAPE_PRISM,
                           SHAPE_SPHERE, TEX_CHECKER, TEX_IMAGE)
from kernels.structs import MaterialK, SceneK, ShapeK
from kernels.mesh_query import mesh_query
from kernels.wide_bvh import wide_any

MAX_SHADOW_CROSSINGS = wp.constant(16)


@wp.struct
class Hit:
    found: int
    t: float
    p: wp.vec3
    ng: wp.vec3          # outward geometric normal
    ns: wp.vec3          # outward shading normal
    uv: wp.vec2
    material: int
    closed: int
    light: int
    err: wp.vec3         # bound on |p − the true hit point| per axis (world units)


@wp.func
def sphere_t(s: ShapeK, o: wp.vec3, d: wp.vec3, tmin: float, tmax: float) -> float:
    """First crossing of a sphere, in world space (a sphere needs no frame)."""
    ok, t0, t1 = sphere_roots(o, d, s.center, s.a[0] * s.scale)
    if not ok:
        return MISS
    t = t0
    if t <= tmin:
        t = t1
    if t <= tmin or t >= tmax:
        return MISS
    return t


@wp.func
def intersect_shape(s: ShapeK, o: wp.vec3, d: wp.vec3, tmin: float, tmax: float) -> SurfHit:
    """Transform the ray into the shape's frame (rotation, uniform scale), intersect, and
    bring t and the normal back to world space."""
    if s.kind == SHAPE_SPHERE:
        t = sphere_t(s, o, d, tmin, tmax)
        if t < 0.0:
            return no_hit()
        return make_hit(t, wp.normalize(o + t * d - s.center), wp.vec2(0.0, 0.0), 0)
    rt = wp.transpose(s.rot)
    inv = 1.0 / s.scale
    ol = rt * (o - s.center) * inv
    dl = rt * d
    lmin = tmin * inv
    lmax = tmax * inv
    h = no_hit()
    if s.kind == SHAPE_PLANE or s.kind == SHAPE_HALFSPACE:
        h = hit_plane(ol, dl, s.a[0], s.a[1], s.a[2], lmin, lmax)
    elif s.kind == SHAPE_BOX:
        h = hit_box(ol, dl, s.a, lmin, lmax)
    elif s.kind == SHAPE_PRISM:
        h = hit_prism(ol, dl, s.a[0], s.a[1], s.a[2], lmin, lmax)
    elif s.kind == SHAPE_LENS:
        h = hit_lens(ol, dl, s.a[0], s.a[1], s.a[2], s.b[0], lmin, lmax)
    if h.t > 0.0:
        h.t = h.t * s.scale
        h.n = wp.normalize(s.rot * h.n)
    return h


@wp.func
def refined_point(s: ShapeK, o: wp.vec3, d: wp.vec3, h: SurfHit, u: float):
    """The hit point of ``h`` on shape ``s`` put back onto its surface, the outward normal
    there, and the bound on the point's error (pbrt-v4's error bounds, §6.8): in the shape's
    own frame a few roundings of the local coordinates, plus the transform to the world."""
    if s.kind == SHAPE_SPHERE:
        r = s.a[0] * s.scale
        q = o + h.t * d - s.center
        q = q * (r / wp.length(q))
        return s.center + q, q / r, gamma(6.0, u) * abs3(q) + gamma(1.0, u) * abs3(s.center)
    inv = 1.0 / s.scale
    ol = wp.transpose(s.rot) * (o - s.center) * inv
    dl = wp.transpose(s.rot) * d
    pl, nl, mag = refine_local(s.kind, h.face, s.a, s.b, ol + (h.t * inv) * dl)
    pw = s.rot * (pl * s.scale)
    # local error, carried through the rotation (|R|·e ≤ ‖e‖₁ per axis), plus the rounding
    # of the rotation and of adding the centre
    e = (gamma(6.0, u) * (mag[0] + mag[1] + mag[2]) + gamma(3.0, u) * (
        wp.abs(pl[0]) + wp.abs(pl[1]) + wp.abs(pl[2]))) * s.scale
    err = wp.vec3(e) + gamma(1.0, u) * (abs3(s.center) + abs3(pw))
    return s.center + pw, wp.normalize(s.rot * nl), err


@wp.func
def spawn_point(p: wp.vec3, err: wp.vec3, n: wp.vec3) -> wp.vec3:
    """A ray origin off the surface on the side ``n`` points to: moved along n past the hit
    point's error bound (twice the bound's projection on n, which also covers the rounding
    of the addition; pbrt-v4's OffsetRayOrigin without the ulp nudges Warp cannot make)."""
    dist = wp.max(wp.dot(abs3(n), err), 1.0e-30)
    return p + n * (2.0 * dist)


@wp.func
def shape_t(s: ShapeK, o: wp.vec3, d: wp.vec3, tmin: float, tmax: float) -> float:
    """Only the distance to the first crossing (MISS if none): the cheap test of the loop."""
    if s.kind == SHAPE_SPHERE:
        return sphere_t(s, o, d, tmin, tmax)
    return intersect_shape(s, o, d, tmin, tmax).t


@wp.func
def mesh_hit(sc: SceneK, o: wp.vec3, d: wp.vec3, tmax: float, best: Hit) -> Hit:
    # The BVH is float32 whatever the working precision (a float64 build of these funcs,
    # spectral.bench_optics): query it in float32 explicitly and convert the answer back.
    q = mesh_query(sc, wp.vec3f(o), wp.vec3f(d), wp.float32(tmax))
    t = float(q.t)
    if q.face < 0 or t <= 0.0:
        return best
    h = best
    f = q.face
    i0 = sc.mesh_idx[3 * f]
    i1 = sc.mesh_idx[3 * f + 1]
    i2 = sc.mesh_idx[3 * f + 2]
    u = float(q.u)
    v = float(q.v)
    w = 1.0 - u - v
    h.found = 1
    h.t = t
    p0 = sc.mesh_pts[i0]
    p1 = sc.mesh_pts[i1]
    p2 = sc.mesh_pts[i2]
    # the point from the barycentrics, and its error (pbrt-v4 §6.8.6: γ7 of the terms)
    h.p = u * p0 + v * p1 + w * p2
    h.err = gamma(7.0, sc.unit_roundoff) * (abs3(u * p0) + abs3(v * p1) + abs3(w * p2))
    h.ng = wp.normalize(wp.vec3(q.normal))
    h.ns = h.ng
    if (sc.face_flags[f] & FACE_SMOOTH) != 0:
        ns = u * sc.mesh_vn[i0] + v * sc.mesh_vn[i1] + w * sc.mesh_vn[i2]
        if wp.length(ns) > 0.0:
            h.ns = wp.normalize(ns)
    h.uv = u * sc.mesh_uv[i0] + v * sc.mesh_uv[i1] + w * sc.mesh_uv[i2]
    h.material = sc.face_mat[f]
    h.closed = int((sc.face_flags[f] & FACE_CLOSED) != 0)
    h.light = -1
    return h


@wp.func
def intersect_scene(sc: SceneK, o: wp.vec3, d: wp.vec3, tmax: float) -> Hit:
    """The closest hit along o + t·d, 0 < t < tmax. Shapes are tested for distance only;
    the normal and uv are computed once, for the closest."""
    best = Hit()
    best.found = 0
    best.t = tmax
    best_i = int(-1)
    for i in range(sc.n_shapes):
        t = shape_t(sc.shapes[i], o, d, 0.0, best.t)
        if t > 0.0 and t < best.t:
            best.t = t
            best_i = i
    if sc.has_mesh != 0:
        best = mesh_hit(sc, o, d, best.t, best)
    if best.found == 0 and best_i >= 0:
        s = sc.shapes[best_i]
        h = intersect_shape(s, o, d, 0.0, 1.0e30)
        p, n, err = refined_point(s, o, d, h, sc.unit_roundoff)
        best.found = 1
        best.t = h.t
        best.p = p
        best.err = err
        best.ng = n
        best.ns = n
        best.uv = h.uv
        if s.kind == SHAPE_SPHERE and s.textured != 0:
            best.uv = sphere_uv(wp.transpose(s.rot) * (o + h.t * d - s.center))
        best.material = s.material
        best.closed = s.closed
        best.light = s.light
    return best


@wp.func
def occluded(sc: SceneK, o: wp.vec3, d: wp.vec3, tmax: float) -> bool:
    """Any hit on o → o + tmax·d, stopping at the first (shadow rays through opaque
    occluders); the surfaces of lights do not occlude."""
    for i in range(sc.n_shapes):
        s = sc.shapes[i]
        if s.light < 0 and shape_t(s, o, d, 0.0, tmax) > 0.0:
            return True
    if sc.has_mesh != 0:
        if sc.mesh_bvh == MESH_BVH_WIDE:
            return wide_any(sc.bvh, wp.vec3f(o), wp.vec3f(d), wp.float32(tmax))
        return wp.mesh_query_ray_anyhit(sc.mesh, wp.vec3f(o), wp.vec3f(d), wp.float32(tmax))
    return False


@wp.func
def shadow_transmittance(sc: SceneK, o: wp.vec3, d: wp.vec3, dist: float) -> float:
    """1 if nothing blocks o → o + dist·d; with the option lifted, transparent surfaces pass
    light attenuated by Kt each (unrefracted, restriction 5 of the text)."""
    if sc.shadow_transparent == 0:
        if occluded(sc, o, d, dist):
            return 0.0
        return 1.0
    T = float(1.0)
    start = o
    remaining = dist
    for k in range(MAX_SHADOW_CROSSINGS):
        h = intersect_scene(sc, start, d, remaining)
        if h.found == 0:
            return T
        if h.light >= 0:
            return T  # the light's own surface is not an occluder
        m = sc.materials[h.material]
        if sc.shadow_transparent == 0 or m.kt <= 0.0:
            return 0.0
        T = T * m.kt
        side = h.ng  # continue on the far side of the surface
        if wp.dot(d, h.ng) < 0.0:
            side = -h.ng
        start = spawn_point(h.p, h.err, side)
        remaining = remaining - h.t
        if T < sc.min_contrib:
            return 0.0
    return 0.0


@wp.func
def image_rgb(sc: SceneK, img: int, u: float, v: float) -> wp.vec3:
    """Bilinear lookup, wrapping, v = 0 at the top row."""
    info = sc.tex_info[img]
    w = info[0]
    hgt = info[1]
    x = (u - wp.floor(u)) * float(w) - 0.5
    y = (v - wp.floor(v)) * float(hgt) - 0.5
    x0 = int(wp.floor(x))
    y0 = int(wp.floor(y))
    fx = x - float(x0)
    fy = y - float(y0)
    xa = (x0 % w + w) % w
    xb = (xa + 1) % w
    ya = (y0 % hgt + hgt) % hgt
    yb = (ya + 1) % hgt
    c00 = sc.tex_rgb[info[2] + ya * w + xa]
    c10 = sc.tex_rgb[info[2] + ya * w + xb]
    c01 = sc.tex_rgb[info[2] + yb * w + xa]
    c11 = sc.tex_rgb[info[2] + yb * w + xb]
    return (c00 * (1.0 - fx) + c10 * fx) * (1.0 - fy) + (c01 * (1.0 - fx) + c11 * fx) * fy


@wp.func
def rgb_spectrum(sc: SceneK, rgb: wp.vec3, lam: wp.vec4) -> wp.vec4:
    """Linear sRGB → reflectance by the Mallett–Yuksel 2019 basis (linear in rgb)."""
    return rgb[0] * spectrum4(sc.spectra, sc.basis_r, lam) \
        + rgb[1] * spectrum4(sc.spectra, sc.basis_g, lam) \
        + rgb[2] * spectrum4(sc.spectra, sc.basis_b, lam)


@wp.func
def surface_colour(sc: SceneK, m: MaterialK, uv: wp.vec2, lam: wp.vec4) -> wp.vec4:
    """C(λ) of eq. (11): the material colour, or its texture at uv."""
    if m.tex_kind == TEX_CHECKER:
        cu = int(wp.floor(uv[0] / m.tex_scale))
        cv = int(wp.floor(uv[1] / m.tex_scale))
        if ((cu + cv) % 2 + 2) % 2 == 0:
            return spectrum4(sc.spectra, m.tex_a, lam)
        return spectrum4(sc.spectra, m.tex_b, lam)
    if m.tex_kind == TEX_IMAGE:
        rgb = image_rgb(sc, m.tex_image, uv[0] * m.tex_su, uv[1] * m.tex_sv)
        return rgb_spectrum(sc, rgb, lam)
    return spectrum4(sc.spectra, m.colour, lam)


@wp.func
def material_ior4(sc: SceneK, mat: int, lam: wp.vec4) -> wp.vec4:
    """n(λ) of a medium; −1 is the vacuum around everything. Without dispersion every
    wavelength sees n at the d line (587.56 nm)."""
    if mat < 0:
        return wp.vec4(1.0)
    m = sc.materials[mat]
    if sc.dispersion == 0:
        return wp.vec4(ior_at(m.ior_kind, m.ior_a, m.ior_b, m.ior_c, m.ior_d, 587.5618))
    return wp.vec4(ior_at(m.ior_kind, m.ior_a, m.ior_b, m.ior_c, m.ior_d, lam[0]),
                   ior_at(m.ior_kind, m.ior_a, m.ior_b, m.ior_c, m.ior_d, lam[1]),
                   ior_at(m.ior_kind, m.ior_a, m.ior_b, m.ior_c, m.ior_d, lam[2]),
                   ior_at(m.ior_kind, m.ior_a, m.ior_b, m.ior_c, m.ior_d, lam[3]))


@wp.func
def medium_top(media: wp.vec4i, count: int) -> int:
    if count <= 0:
        return -1
    return media[count - 1]


@wp.func
def medium_push(media: wp.vec4i, count: int, mat: int):
    out = media
    if count < MAX_MEDIA:
        out[count] = mat
        return out, count + 1
    return out, count


@wp.func
def medium_remove(media: wp.vec4i, count: int, mat: int):
    """Remove the innermost entry of ``mat`` (leaving a solid); unchanged if absent."""
    out = media
    for j in range(MAX_MEDIA):
        i = count - 1 - j
        if i >= 0 and out[i] == mat:
            for k in range(MAX_MEDIA - 1):
                if k >= i and k + 1 < count:
                    out[k] = out[k + 1]
            return out, count - 1
    return out, count


@wp.func
def incident_normals(hit: Hit, d: wp.vec3):
    """(ng, ns, front): geometric and shading normals turned to the incident side, as the
    renderer turns them; a shading normal facing away from the ray falls back to ng."""
    front = wp.dot(d, hit.ng) < 0.0
    ng = hit.ng
    ns = hit.ns
    if not front:
        ng = -ng
        ns = -ns
    if wp.dot(ns, d) >= 0.0:
        ns = ng
    return ng, ns, front


@wp.func
def media_beyond(sc: SceneK, hit: Hit, front: bool, media: wp.vec4i, count: int,
                 lam: wp.vec4):
    """(n_t(λ), media, count) past the surface: entering a closed solid pushes its medium,
    leaving it removes it; an open surface changes nothing (the media block of
    kernels.whitted.trace_whitted, as one func)."""
    if hit.closed == 0:
        return material_ior4(sc, medium_top(media, count), lam), media, count
    if front:
        m2, c2 = medium_push(media, count, hit.material)
        return material_ior4(sc, hit.material, lam), m2, c2
    m3, c3 = medium_remove(media, count, hit.material)
    return material_ior4(sc, medium_top(m3, c3), lam), m3, c3


@wp.func
def absorption4(sc: SceneK, mat: int, lam: wp.vec4, dist: float) -> wp.vec4:
    """Beer–Lambert transmittance exp(−σ(λ)·d) through a medium."""
    if mat < 0:
        return wp.vec4(1.0)
    m = sc.materials[mat]
    if m.absorb < 0:
        return wp.vec4(1.0)
    s = spectrum4(sc.spectra, m.absorb, lam)
    return wp.vec4(wp.exp(-s[0] * dist), wp.exp(-s[1] * dist), wp.exp(-s[2] * dist),
                   wp.exp(-s[3] * dist))


@wp.func
def max4(v: wp.vec4) -> float:
    return wp.max(wp.max(v[0], v[1]), wp.max(v[2], v[3]))


@wp.func
def mirror_reflectance(sc: SceneK, m: MaterialK, cos_i: float, n_out: float,
                       lam: float) -> float:
    """Kr times the mirror's reflectance at λ (a poor polish reflects red better than blue),
    times the conductor Fresnel term when the material has tabulated n, k."""
    w = m.kr * spectrum_at(sc.spectra, m.reflect, lam)
    if m.cond_n >= 0:
        n = spectrum_at(sc.spectra, m.cond_n, lam)
        k = spectrum_at(sc.spectra, m.cond_k, lam)
        w = w * fresnel_conductor(cos_i, n / n_out, k / n_out)
    return w


@wp.func
def mirror_reflectance4(sc: SceneK, m: MaterialK, cos_i: float, n_out: wp.vec4,
                        lam: wp.vec4) -> wp.vec4:
    return wp.vec4(mirror_reflectance(sc, m, cos_i, n_out[0], lam[0]),
                   mirror_reflectance(sc, m, cos_i, n_out[1], lam[1]),
                   mirror_reflectance(sc, m, cos_i, n_out[2], lam[2]),
                   mirror_reflectance(sc, m, cos_i, n_out[3], lam[3]))


@wp.func
def background(sc: SceneK, d: wp.vec3, lam: wp.vec4) -> wp.vec4:
    """What a ray escaping the scene sees: black, a constant spectrum, or an
    equirectangular image (+y up, u = 0.5 looking down −z)."""
    if sc.bg_kind == BG_CONSTANT:
        return spectrum4(sc.spectra, sc.bg_spec, lam) * sc.bg_scale
    if sc.bg_kind == BG_IMAGE:
        u = 0.5 + wp.atan2(d[0], -d[2]) / (2.0 * wp.pi)
        v = wp.acos(wp.clamp(d[1], -1.0, 1.0)) / wp.pi
        rgb = image_rgb(sc, sc.bg_image, u, v)
        return wp.cw_mul(rgb_spectrum(sc, rgb, lam), spectrum4(sc.spectra, sc.d65, lam)) \
            * sc.bg_scale
    return wp.vec4(0.0)
