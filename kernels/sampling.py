"""Direction sampling shared by the integrators: spheres, cosine hemispheres and
cosine-power lobes, each with the density it draws from (solid angle), so a path tracer can
weigh one strategy against another (Veach 1997, multiple importance sampling)."""

import warp as wp


@wp.func
def uniform_sphere(u1: float, u2: float) -> wp.vec3:
    z = 1.0 - 2.0 * u1
    r = wp.sqrt(wp.max(0.0, 1.0 - z * z))
    phi = 2.0 * wp.pi * u2
    return wp.vec3(r * wp.cos(phi), z, r * wp.sin(phi))


@wp.func
def basis_around(n: wp.vec3):
    """Two unit vectors completing the unit ``n`` to an orthonormal frame."""
    a = wp.vec3(1.0, 0.0, 0.0)
    if wp.abs(n[0]) > 0.9:
        a = wp.vec3(0.0, 1.0, 0.0)
    b1 = wp.normalize(wp.cross(n, a))
    return b1, wp.cross(n, b1)


@wp.func
def cosine_hemisphere(n: wp.vec3, u1: float, u2: float) -> wp.vec3:
    """A direction about ``n`` with density cos θ / π."""
    r = wp.sqrt(u1)
    phi = 2.0 * wp.pi * u2
    b1, b2 = basis_around(n)
    return wp.normalize(b1 * (r * wp.cos(phi)) + b2 * (r * wp.sin(phi))
                        + n * wp.sqrt(wp.max(0.0, 1.0 - u1)))


@wp.func
def cosine_hemisphere_pdf(n: wp.vec3, w: wp.vec3) -> float:
    return wp.max(wp.dot(n, w), 0.0) / wp.pi


@wp.func
def power_lobe(axis: wp.vec3, e: float, u1: float, u2: float) -> wp.vec3:
    """A direction about ``axis`` with density (e + 1)/(2π)·cos^e α (α off the axis): the
    lobe of eq. (1)'s cos^p, and the frosted-glass lobe."""
    cos_t = wp.pow(u1, 1.0 / (e + 1.0))
    sin_t = wp.sqrt(wp.max(0.0, 1.0 - cos_t * cos_t))
    phi = 2.0 * wp.pi * u2
    b1, b2 = basis_around(axis)
    return wp.normalize(axis * cos_t + b1 * (sin_t * wp.cos(phi)) + b2 * (sin_t * wp.sin(phi)))


@wp.func
def power_lobe_pdf(axis: wp.vec3, e: float, w: wp.vec3) -> float:
    c = wp.dot(axis, w)
    if c <= 0.0:
        return 0.0
    return (e + 1.0) / (2.0 * wp.pi) * wp.pow(c, e)
