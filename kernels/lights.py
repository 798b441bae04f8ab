"""Light sampling for direct illumination at a surface point.

Each sample returns the direction towards the light ``l``, the distance to it, and the
light's "I" of eq. (2) at the point as a spectrum over the four wavelengths: what multiplies
Kd·cos θ and Ks·cos^p α. Point and spot lights give I·S(λ)·falloff (radiant intensity;
falloff 1/d² by default, eq. (5)'s 1/(R + k) as an option); a directional light gives its
irradiance; area lights give L/pdf per sample (one sample of N, divided by N), so a surface
with kd = ρ/π has the Lambertian radiance ρ·E/π. A rectangle's points are drawn uniformly
over its area (pdf = d²/(cos θ_l·A) per solid angle); a sphere seen from outside is drawn
uniformly over the cone of directions it fills (pdf = 1/(2π(1 − cos θ_max)), pbrt-v4's
Sphere::Sample), which wastes no sample on its far side and has little variance left. A path
tracer also needs these densities, to weigh light samples against BSDF sampling, and the
irradiance inside a beam (:func:`beam_irradiance`).
"""

import warp as wp

from kernels.codes import (ATTEN_EQ5, BEAM_SLIT, LIGHT_DIRECTIONAL, LIGHT_POINT, LIGHT_RECT,
                           LIGHT_SPHERE, LIGHT_SPOT)
from kernels.sampling import basis_around
from kernels.shading import light_falloff
from kernels.spectra import spectrum4
from kernels.structs import LightK, SceneK


@wp.func
def spot_factor(L: LightK, l: wp.vec3) -> float:
    """Full inside the inner cone, smooth (Hermite) to zero at the outer cone."""
    c = wp.dot(-l, L.direction)
    if c <= L.cos_outer:
        return 0.0
    if c >= L.cos_inner:
        return 1.0
    x = (c - L.cos_outer) / wp.max(L.cos_inner - L.cos_outer, 1.0e-9)
    return x * x * (3.0 - 2.0 * x)


@wp.func
def strata_columns(n: int) -> int:
    """The columns of a grid of exactly n strata: n's largest divisor at most √n (m × m for
    a square n, 1 × n strips for a prime)."""
    m = int(wp.sqrt(float(n)))
    if (m + 1) * (m + 1) <= n:      # √ of a large square rounded down
        m += 1
    while m > 1 and n % m != 0:
        m -= 1
    return wp.max(m, 1)


@wp.func
def stratum(k: int, n: int, u1: float, u2: float) -> wp.vec2:
    """The k-th of n jittered strata of the unit square, a grid of exactly n cells (a grid
    of ceil(√n)² cells would leave some unsampled, and the light's part under them dark)."""
    cols = strata_columns(n)
    rows = n / cols
    return wp.vec2((float(k % cols) + u1) / float(cols), (float(k / cols) + u2) / float(rows))


@wp.func
def sample_light(sc: SceneK, L: LightK, p: wp.vec3, eye_dist: float, k: int, u1: float,
                 u2: float, lam: wp.vec4):
    """Sample k of light L seen from p: (l, dist, I(λ)); I = 0 when nothing arrives."""
    l, dist, I, pdf = sample_light_at(sc, L, p, eye_dist, stratum(k, L.samples, u1, u2),
                                      L.samples, lam)
    return l, dist, I


@wp.func
def sample_light_at(sc: SceneK, L: LightK, p: wp.vec3, eye_dist: float, st: wp.vec2, n: int,
                    lam: wp.vec4):
    """Light L seen from p at the point ``st`` of its unit square, as one of n samples:
    (l, dist, I(λ), pdf); ``pdf`` is the solid-angle density at p with which an area light's
    point was drawn (d²/(cos θ_l·A)), 0 for the delta lights no BSDF sample can reach."""
    S = spectrum4(sc.spectra, L.spectrum, lam) * L.scale
    if L.kind == LIGHT_DIRECTIONAL:
        f = float(1.0)  # no distance to the sun; eq. (5) still divides by R + k
        if sc.atten_mode == ATTEN_EQ5:
            f = light_falloff(sc.atten_mode, 0.0, eye_dist, sc.eq5_k)
        return -L.direction, 1.0e30, S * f, 0.0
    if L.kind == LIGHT_POINT or L.kind == LIGHT_SPOT:
        to = L.position - p
        dist = wp.length(to)
        l = to / wp.max(dist, 1.0e-12)
        f = light_falloff(sc.atten_mode, dist, eye_dist, sc.eq5_k)
        if L.kind == LIGHT_SPOT:
            f = f * spot_factor(L, l)
        return l, dist, S * f, 0.0
    if L.kind == LIGHT_SPHERE and sphere_outside(L, p):
        l, dist, pdf = sphere_cone_sample(L, p, st)
        return l, dist, S * (1.0 / (pdf * float(n))), pdf
    q = wp.vec3(0.0)
    nl = wp.vec3(0.0)
    area = float(0.0)
    if L.kind == LIGHT_RECT:
        q = L.position + st[0] * L.u + st[1] * L.v
        c = wp.cross(L.u, L.v)
        area = wp.length(c)
        nl = c / wp.max(area, 1.0e-20)
    else:
        z = 1.0 - 2.0 * st[0]
        r = wp.sqrt(wp.max(0.0, 1.0 - z * z))
        phi = 2.0 * wp.pi * st[1]
        nl = wp.vec3(r * wp.cos(phi), z, r * wp.sin(phi))
        q = L.position + L.radius * nl
        area = 4.0 * wp.pi * L.radius * L.radius
    to = q - p
    dist = wp.length(to)
    l = to / wp.max(dist, 1.0e-12)
    cos_l = -wp.dot(l, nl)
    if cos_l <= 0.0:
        return l, dist, wp.vec4(0.0), 0.0
    d2 = wp.max(dist * dist, 1.0e-12)
    g = cos_l * area / (d2 * float(n))
    return l, dist, S * g, d2 / (cos_l * area)


@wp.func
def sphere_outside(L: LightK, p: wp.vec3) -> bool:
    """Whether p is clear of the sphere light (then its cone is sampled)."""
    oc = L.position - p
    return wp.dot(oc, oc) > L.radius * L.radius * 1.0001


@wp.func
def sphere_cone(L: LightK, p: wp.vec3):
    """The cone a sphere light fills seen from p outside it: (axis, distance to the centre,
    cos θ_max, 1 − cos θ_max); 1 − cos θ_max as sin²/(1 + cos), which keeps its digits for
    a small or far sphere."""
    oc = L.position - p
    dc = wp.length(oc)
    sin2 = wp.min(L.radius * L.radius / (dc * dc), 1.0)
    cos_max = wp.sqrt(1.0 - sin2)
    return oc / dc, dc, cos_max, sin2 / (1.0 + cos_max)


@wp.func
def sphere_cone_sample(L: LightK, p: wp.vec3, st: wp.vec2):
    """A direction uniform in the cone of sphere light L seen from p: (l, distance to the
    sphere along it, solid-angle pdf)."""
    w, dc, cos_max, one_minus = sphere_cone(L, p)
    one_minus_t = st[0] * one_minus                  # 1 − cos θ, uniform over the cone
    cos_t = 1.0 - one_minus_t
    sin2_t = one_minus_t * (2.0 - one_minus_t)
    sin_t = wp.sqrt(wp.max(sin2_t, 0.0))
    phi = 2.0 * wp.pi * st[1]
    b1, b2 = basis_around(w)
    l = wp.normalize(w * cos_t + b1 * (sin_t * wp.cos(phi)) + b2 * (sin_t * wp.sin(phi)))
    # the nearer crossing of the sphere along l
    dist = dc * cos_t - wp.sqrt(wp.max(L.radius * L.radius - dc * dc * sin2_t, 0.0))
    return l, dist, 1.0 / (2.0 * wp.pi * one_minus)


@wp.func
def area_light_pdf(L: LightK, p: wp.vec3, cos_l: float, dist: float) -> float:
    """The solid-angle density :func:`sample_light_at` draws a direction towards area light
    L with, seen from p at distance ``dist`` and cosine ``cos_l`` on the light: a sphere's
    cone density from outside it, else d²/(cos θ_l·A)."""
    if L.kind == LIGHT_SPHERE and sphere_outside(L, p):
        w, dc, cos_max, one_minus = sphere_cone(L, p)
        return 1.0 / (2.0 * wp.pi * one_minus)
    area = float(0.0)
    if L.kind == LIGHT_RECT:
        area = wp.length(wp.cross(L.u, L.v))
    elif L.kind == LIGHT_SPHERE:
        area = 4.0 * wp.pi * L.radius * L.radius
    if cos_l <= 0.0 or area <= 0.0:
        return 0.0
    return dist * dist / (cos_l * area)


@wp.func
def beam_irradiance(sc: SceneK, L: LightK, p: wp.vec3, lam: wp.vec4):
    """A beam seen from p: (l = −direction, distance back to the beam's start, E⊥(λ)), the
    irradiance across the beam (power over its cross-section) where p lies inside it."""
    rel = p - L.position
    along = wp.dot(rel, L.direction)
    perp = rel - along * L.direction
    inside = along > 0.0
    area = float(0.0)
    if L.shape == BEAM_SLIT:
        wu = wp.length(L.u)
        wv = wp.length(L.v)
        area = wu * wv
        if wp.abs(wp.dot(perp, L.u)) > 0.5 * wu * wu or wp.abs(wp.dot(perp, L.v)) > 0.5 * wv * wv:
            inside = False
    else:
        area = wp.pi * L.radius * L.radius
        if wp.length(perp) > L.radius:
            inside = False
    if not inside or area <= 0.0:
        return -L.direction, 0.0, wp.vec4(0.0)
    return -L.direction, along, spectrum4(sc.spectra, L.spectrum, lam) * (L.scale / area)


@wp.func
def light_samples(L: LightK) -> int:
    if L.kind == LIGHT_RECT or L.kind == LIGHT_SPHERE:
        return L.samples
    if L.kind == LIGHT_DIRECTIONAL or L.kind == LIGHT_POINT or L.kind == LIGHT_SPOT:
        return 1
    return 0  # beams light nothing directly: forward tracing carries them
