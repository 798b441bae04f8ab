"""The smooth part of a surface as a physically based BSDF, for path tracing.

Whitted's local model (eqs. (1)-(3)) is read as a reflectance distribution that conserves
energy, so light may bounce from surface to surface (lifting restrictions 4 and 6):

    f(ωi, ωo) = Kd·C(λ) + Ks·(p + 2)/(2π)·cos^p α + Kretro·(q + 2)/(2π)·cos^q β

- Lambert (eq. (2)): Kd·C is the BRDF itself (a surface of albedo ρ has Kd = ρ/π), so the
  direct light a path tracer computes is exactly Whitted's Kd·Id·C;
- Phong (eq. (1)) becomes the normalised modified Phong lobe (Lafortune and Willems 1994):
  α between ωi and the mirror direction of ωo, Ks the lobe's albedo at normal incidence.
  Eq. (1)'s Is = I·Ks·cos^p α has no cos θ and no normalisation, so the highlight of a
  path-traced image is (p + 2)/(2π)·cos θ times Whitted's: the physically based one;
- the retroreflective lobe is the same lobe about ωo (β between ωi and ωo).

Kd·π + Ks + Kretro + Kr + Kt ≤ 1 conserves energy (the scene model warns otherwise). Each
lobe is sampled by its own density (cosine hemisphere, cosine-power lobe), chosen in
proportion to its albedo averaged over the wavelengths carried.
"""

import warp as wp

from kernels.codes import N_HERO
from kernels.sampling import cosine_hemisphere, power_lobe, power_lobe_pdf
from kernels.shading import phong_lobe, retro_cos_p
from kernels.structs import MaterialK


@wp.func
def mean_carried(v: wp.vec4, terminated: int) -> float:
    """The mean of v over the wavelengths a path still carries (the hero alone once the
    companions are terminated)."""
    if terminated != 0:
        return v[0]
    return (v[0] + v[1] + v[2] + v[3]) / float(N_HERO)


@wp.func
def lobe_albedos(m: MaterialK, C: wp.vec4, terminated: int) -> wp.vec3:
    """(diffuse, Phong, retro) albedos, averaged over the carried wavelengths: the weights
    lobes are chosen by."""
    return wp.vec3(wp.pi * m.kd * mean_carried(C, terminated), m.ks, m.retro)


@wp.func
def mirror_of(n: wp.vec3, w: wp.vec3) -> wp.vec3:
    return 2.0 * wp.dot(n, w) * n - w


@wp.func
def smooth_f(m: MaterialK, C: wp.vec4, ns: wp.vec3, wi: wp.vec3, wo: wp.vec3) -> wp.vec4:
    """f(ωi, ωo) per wavelength (1/sr); 0 unless both directions are above the surface."""
    if wp.dot(ns, wi) <= 0.0 or wp.dot(ns, wo) <= 0.0:
        return wp.vec4(0.0)
    spec = phong_lobe(m.ks * (m.p + 2.0) / (2.0 * wp.pi), ns, wi, wo, m.p)
    if m.retro > 0.0:
        spec += m.retro * (m.retro_p + 2.0) / (2.0 * wp.pi) * retro_cos_p(wi, wo, m.retro_p)
    return C * m.kd + wp.vec4(spec)


@wp.func
def smooth_pdf(m: MaterialK, q: wp.vec3, ns: wp.vec3, wi: wp.vec3, wo: wp.vec3) -> float:
    """The solid-angle density with which :func:`sample_smooth` draws ωi."""
    total = q[0] + q[1] + q[2]
    if total <= 0.0 or wp.dot(ns, wi) <= 0.0:
        return 0.0
    pdf = q[0] * wp.dot(ns, wi) / wp.pi
    if q[1] > 0.0:
        pdf += q[1] * power_lobe_pdf(mirror_of(ns, wo), m.p, wi)
    if q[2] > 0.0:
        pdf += q[2] * power_lobe_pdf(wo, m.retro_p, wi)
    return pdf / total


@wp.func
def sample_smooth(m: MaterialK, q: wp.vec3, ns: wp.vec3, wo: wp.vec3, u0: float, u1: float,
                  u2: float) -> wp.vec3:
    """ωi from one lobe, the lobe chosen by ``u0`` in proportion to the albedos ``q``."""
    x = u0 * (q[0] + q[1] + q[2])
    if x < q[0]:
        return cosine_hemisphere(ns, u1, u2)
    if x < q[0] + q[1]:
        return power_lobe(mirror_of(ns, wo), m.p, u1, u2)
    return power_lobe(wo, m.retro_p, u1, u2)
