"""Optics at an interface, the Warp twins of :mod:`spectral.optics` and
:mod:`spectral.dispersion`.

Conventions: ``d`` is the incident direction (towards the surface), ``n`` the unit normal on
the incident side (dot(d, n) ≤ 0), ``eta = n_t / n_i``. Refraction reports total internal
reflection as ``ok = False`` instead of producing a NaN (pbrt-v4's Refract).
"""

import warp as wp

from kernels.codes import IOR_CAUCHY, IOR_CONSTANT


@wp.func
def reflect_dir(d: wp.vec3, n: wp.vec3) -> wp.vec3:
    """Mirror direction r = d − 2(d·n)n."""
    return d - 2.0 * wp.dot(d, n) * n


@wp.func
def refract_dir(d: wp.vec3, n: wp.vec3, eta: float):
    """Vector form of Snell's law, eq. (10): n_i sin α_i = n_t sin α_t.

    Returns (ok, t); ok is False at total internal reflection, t then is the mirror direction.
    """
    cos_i = wp.clamp(-wp.dot(d, n), 0.0, 1.0)
    inv = 1.0 / eta
    sin2_t = inv * inv * (1.0 - cos_i * cos_i)
    if sin2_t >= 1.0:
        return False, reflect_dir(d, n)
    cos_t = wp.sqrt(1.0 - sin2_t)
    t = inv * d + (inv * cos_i - cos_t) * n
    return True, wp.normalize(t)


@wp.func
def fresnel_dielectric(cos_i: float, eta: float) -> float:
    """Unpolarized Fresnel reflectance (mean of s and p), exact; 1 under TIR."""
    c = wp.clamp(cos_i, 0.0, 1.0)
    sin2_t = (1.0 - c * c) / (eta * eta)
    if sin2_t >= 1.0:
        return 1.0
    cos_t = wp.sqrt(1.0 - sin2_t)
    rs = (c - eta * cos_t) / (c + eta * cos_t)
    rp = (eta * c - cos_t) / (eta * c + cos_t)
    return 0.5 * (rs * rs + rp * rp)


@wp.func
def fresnel_conductor(cos_i: float, eta: float, k: float) -> float:
    """Unpolarized Fresnel reflectance of a conductor of complex index eta + ik (relative)."""
    c = wp.clamp(cos_i, 0.0, 1.0)
    c2 = c * c
    s2 = 1.0 - c2
    t0 = eta * eta - k * k - s2
    a2b2 = wp.sqrt(wp.max(t0 * t0 + 4.0 * eta * eta * k * k, 0.0))
    a = wp.sqrt(wp.max(0.5 * (a2b2 + t0), 0.0))
    rs = (a2b2 + c2 - 2.0 * a * c) / wp.max(a2b2 + c2 + 2.0 * a * c, 1.0e-12)
    t1 = c2 * a2b2 + s2 * s2
    t2 = 2.0 * a * c * s2
    rp = rs * (t1 - t2) / wp.max(t1 + t2, 1.0e-12)
    return 0.5 * (rs + rp)


@wp.func
def ior_at(kind: int, a: wp.vec3, b: wp.vec3, c: wp.vec3, e: wp.vec3, lam_nm: float) -> float:
    """n(λ): constant (a.x), Cauchy A + B/λ² + C/λ⁴ (a = A, B µm², C µm⁴) or Sellmeier
    n² = 1 + Σ B_i λ²/(λ² − C_i) with up to six terms (a, c = B1-3, B4-6; b, e = C1-3,
    C4-6 in µm²; a null term has B = 0 and adds exactly nothing); λ in µm inside."""
    if kind == IOR_CONSTANT:
        return a[0]
    l = lam_nm * 1.0e-3
    l2 = l * l
    if kind == IOR_CAUCHY:
        return a[0] + a[1] / l2 + a[2] / (l2 * l2)
    n2 = 1.0 + a[0] * l2 / (l2 - b[0]) + a[1] * l2 / (l2 - b[1]) + a[2] * l2 / (l2 - b[2])
    if c[0] != 0.0 or c[1] != 0.0 or c[2] != 0.0:
        n2 = n2 + c[0] * l2 / (l2 - e[0]) + c[1] * l2 / (l2 - e[1]) + c[2] * l2 / (l2 - e[2])
    return wp.sqrt(wp.max(n2, 1.0))


@wp.func
def fresnel4(cos_i: float, eta: wp.vec4) -> wp.vec4:
    """Fresnel reflectance at the four wavelengths of a sample."""
    return wp.vec4(fresnel_dielectric(cos_i, eta[0]), fresnel_dielectric(cos_i, eta[1]),
                   fresnel_dielectric(cos_i, eta[2]), fresnel_dielectric(cos_i, eta[3]))


@wp.func
def is_dispersive(eta: wp.vec4) -> int:
    """1 if the interface bends the four wavelengths differently."""
    if eta[1] != eta[0] or eta[2] != eta[0] or eta[3] != eta[0]:
        return 1
    return 0
