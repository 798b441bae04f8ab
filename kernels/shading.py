"""Local reflection model of the source text, shared by the ray tracer and the rasterizer.

Eq. (1) specular (Phong): ``Is = I·Ks·cos^p(α)``, α between the mirror direction of the light
and the direction to the viewer; eq. (2) diffuse (Lambert): ``Id = I·Kd·cos(θ)``; eq. (3) their
sum; eq. (4) plus ambient ``Ia·Ka``; eq. (5) divides the light's part by ``R + k``.

Vectors are unit and point away from the surface: ``n`` the shading normal, ``l`` towards the
light, ``v`` towards the viewer. Colour is applied by the caller (the tracer per wavelength,
the rasterizer per RGB channel): Ka and Kd carry the surface colour, Ks does not.
"""

import warp as wp

from kernels.codes import ATTEN_EQ5, ATTEN_INVERSE_SQUARE


@wp.func
def lambert_cos(n: wp.vec3, l: wp.vec3) -> float:
    """cos θ of eq. (2), clamped at 0 for light behind the surface."""
    return wp.max(wp.dot(n, l), 0.0)


@wp.func
def phong_cos_p(n: wp.vec3, l: wp.vec3, v: wp.vec3, p: float) -> float:
    """cos^p α of eq. (1): α between the light's mirror direction r = 2(n·l)n − l and v."""
    if wp.dot(n, l) <= 0.0:
        return 0.0
    r = 2.0 * wp.dot(n, l) * n - l
    c = wp.clamp(wp.dot(r, v), 0.0, 1.0)
    return wp.pow(c, p)


@wp.func
def retro_cos_p(l: wp.vec3, v: wp.vec3, p: float) -> float:
    """Retroreflection ("anti-specular"): a lobe around the direction back to the light."""
    c = wp.clamp(wp.dot(l, v), 0.0, 1.0)
    return wp.pow(c, p)


@wp.func
def phong_lobe(k: float, n: wp.vec3, l: wp.vec3, v: wp.vec3, p: float) -> float:
    """k·cos^p α: eq. (1)'s specular term with coefficient k; no pow where k = 0 (most
    materials have no Phong lobe, and a pow is a costly call)."""
    if k == 0.0:
        return 0.0
    return k * phong_cos_p(n, l, v, p)


@wp.func
def retro_lobe(k: float, l: wp.vec3, v: wp.vec3, p: float) -> float:
    """k·cos^p of :func:`retro_cos_p`; no pow where k = 0."""
    if k == 0.0:
        return 0.0
    return k * retro_cos_p(l, v, p)


@wp.func
def reflection_model(n: wp.vec3, l: wp.vec3, v: wp.vec3, kd: float, ks: float,
                     p: float) -> wp.vec2:
    """Eq. (3) split in its two parts: (Kd·cos θ, Ks·cos^p α). x takes the surface colour."""
    return wp.vec2(kd * lambert_cos(n, l), phong_lobe(ks, n, l, v, p))


@wp.func
def light_falloff(mode: int, light_dist: float, eye_dist: float, k: float) -> float:
    """Distance attenuation: none, the physical 1/d², or eq. (5)'s 1/(R + k) with R the
    distance from the centre of projection to the point."""
    if mode == ATTEN_INVERSE_SQUARE:
        return 1.0 / wp.max(light_dist * light_dist, 1.0e-12)
    if mode == ATTEN_EQ5:
        return 1.0 / (eye_dist + k)
    return 1.0
