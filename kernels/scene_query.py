"""Scene queries shared by every integrator: shadow transmittance, surface colour,
indices of refraction of the media on both sides of an interface, the background (the ray
queries themselves are in :mod:`kernels.ray_query`).
"""

import warp as wp

from kernels.optics import fresnel_conductor, ior_at
from kernels.spectra import spectrum4, spectrum_at
from kernels.codes import BG_CONSTANT, BG_IMAGE, MAX_MEDIA, TEX_CHECKER, TEX_IMAGE
from kernels.ray_query import Hit, intersect_scene, occluded, spawn_point
from kernels.structs import MaterialK, SceneK

MAX_SHADOW_CROSSINGS = wp.constant(16)


@wp.func
def shadow_transmittance(sc: SceneK, o: wp.vec3, d: wp.vec3, dist: float) -> float:
    """1 if nothing blocks o → o + dist·d; with the option lifted, transparent surfaces pass
    light attenuated by Kt each (unrefracted, restriction 5 of the text)."""
    if sc.shadow_transparent == 0:
        if occluded(sc.geo, o, d, dist):
            return 0.0
        return 1.0
    T = float(1.0)
    start = o
    remaining = dist
    # a while loop: Warp unrolls a range() of constant length up to 16, which put 16 copies
    # of the closest-hit query (and their locals, zeroed on entry) in every shading call
    crossings = int(0)
    while crossings < MAX_SHADOW_CROSSINGS:
        crossings += 1
        h = intersect_scene(sc.geo, start, d, remaining)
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
