"""Polarised light: Stokes vectors (I, Q, U, V) and the Mueller matrices of interfaces.

A Stokes vector is given in a frame of the light's direction of travel k: a unit x ⟂ k and
y = k × x; Q > 0 is light polarised along x, U > 0 along (x + y)/√2, V > 0 right-circular.
Mitsuba 3's polarised mode is the reference for the conventions. At an interface the frame
of the incoming and of the outgoing light is the s direction, s = (k_in × n)/|·|
(perpendicular to the plane of incidence), so the Fresnel amplitudes apply to x (s) and y (p)
as they are; the amplitudes are a_s = (cos i − η cos t)/(cos i + η cos t) and
a_p = (η cos i − cos t)/(η cos i + cos t) (complex under total internal reflection and for a
metal), which makes a perfect mirror diag(1, 1, −1, −1): the frame's y turns with k.
"""

import warp as wp


@wp.func
def frame_rotation(x_from: wp.vec3, x_to: wp.vec3, k: wp.vec3) -> wp.mat44:
    """The Mueller matrix that re-expresses a Stokes vector of light travelling along k from
    the frame x_from to the frame x_to (both ⟂ k): a rotation of the frame by θ."""
    c = wp.clamp(wp.dot(x_from, x_to), -1.0, 1.0)
    s = wp.dot(wp.cross(x_from, x_to), k)
    c2 = c * c - s * s
    s2 = 2.0 * s * c
    return wp.mat44(1.0, 0.0, 0.0, 0.0,
                    0.0, c2, s2, 0.0,
                    0.0, -s2, c2, 0.0,
                    0.0, 0.0, 0.0, 1.0)


@wp.func
def frame_for(k: wp.vec3, hint: wp.vec3) -> wp.vec3:
    """A frame x ⟂ k: ``hint`` made perpendicular to k, or any perpendicular if it is parallel."""
    x = hint - wp.dot(hint, k) * k
    if wp.length(x) < 1.0e-6:
        a = wp.vec3(1.0, 0.0, 0.0)
        if wp.abs(k[0]) > 0.9:
            a = wp.vec3(0.0, 1.0, 0.0)
        x = wp.cross(k, a)
    return wp.normalize(x)


@wp.func
def s_direction(k_in: wp.vec3, n: wp.vec3, x_now: wp.vec3) -> wp.vec3:
    """The s direction of an interface for light along k_in; at normal incidence any
    perpendicular does, so the light's own frame is kept."""
    s = wp.cross(k_in, n)
    if wp.length(s) < 1.0e-7:
        return x_now
    return wp.normalize(s)


@wp.func
def cmul(a: wp.vec2, b: wp.vec2) -> wp.vec2:
    return wp.vec2(a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])


@wp.func
def cdiv(a: wp.vec2, b: wp.vec2) -> wp.vec2:
    den = b[0] * b[0] + b[1] * b[1]
    return wp.vec2((a[0] * b[0] + a[1] * b[1]) / den, (a[1] * b[0] - a[0] * b[1]) / den)


@wp.func
def csqrt(z: wp.vec2) -> wp.vec2:
    """Principal square root (Re ≥ 0)."""
    r = wp.sqrt(z[0] * z[0] + z[1] * z[1])
    re = wp.sqrt(wp.max(0.5 * (r + z[0]), 0.0))
    im = wp.sqrt(wp.max(0.5 * (r - z[0]), 0.0))
    if z[1] < 0.0:
        im = -im
    return wp.vec2(re, im)


@wp.func
def amplitudes(cos_i: float, eta: wp.vec2):
    """Reflection amplitudes (a_s, a_p) for a relative index η (complex: n + ik for a metal),
    with cos t = √(1 − sin²i/η²) on the principal branch: complex under TIR."""
    c = wp.vec2(cos_i, 0.0)
    eta2 = cmul(eta, eta)
    sin2 = wp.vec2(1.0 - cos_i * cos_i, 0.0)
    cos_t = csqrt(wp.vec2(1.0, 0.0) - cdiv(sin2, eta2))
    ect = cmul(eta, cos_t)
    a_s = cdiv(c - ect, c + ect)
    ec = cmul(eta, c)
    a_p = cdiv(ec - cos_t, ec + cos_t)
    return a_s, a_p


@wp.func
def mueller_reflection(cos_i: float, eta: wp.vec2) -> wp.mat44:
    """Mueller matrix of reflection in the s/p frames (Born and Wolf §1.5, §14.2;
    Mitsuba 3's specular_reflection): M₀₀ is the unpolarised reflectance (Rs + Rp)/2."""
    a_s, a_p = amplitudes(cos_i, eta)
    rs = a_s[0] * a_s[0] + a_s[1] * a_s[1]
    rp = a_p[0] * a_p[0] + a_p[1] * a_p[1]
    x = cmul(a_s, wp.vec2(a_p[0], -a_p[1]))       # a_s · conj(a_p)
    a = 0.5 * (rs + rp)
    b = 0.5 * (rs - rp)
    return wp.mat44(a, b, 0.0, 0.0,
                    b, a, 0.0, 0.0,
                    0.0, 0.0, x[0], x[1],
                    0.0, 0.0, -x[1], x[0])


@wp.func
def mueller_transmission(cos_i: float, eta: float) -> wp.mat44:
    """Mueller matrix of refraction into a dielectric (no TIR) in the s/p frames: the power
    transmittances Ts = 1 − Rs, Tp = 1 − Rp, so M₀₀ = 1 − R, and √(Ts·Tp) on U and V."""
    a_s, a_p = amplitudes(cos_i, wp.vec2(eta, 0.0))
    ts = 1.0 - a_s[0] * a_s[0]
    tp = 1.0 - a_p[0] * a_p[0]
    a = 0.5 * (ts + tp)
    b = 0.5 * (ts - tp)
    c = wp.sqrt(wp.max(ts * tp, 0.0))
    return wp.mat44(a, b, 0.0, 0.0,
                    b, a, 0.0, 0.0,
                    0.0, 0.0, c, 0.0,
                    0.0, 0.0, 0.0, c)


@wp.func
def mueller_polariser() -> wp.mat44:
    """An ideal linear polariser with its axis along the frame's x: passes (I + Q)/2."""
    return wp.mat44(0.5, 0.5, 0.0, 0.0,
                    0.5, 0.5, 0.0, 0.0,
                    0.0, 0.0, 0.0, 0.0,
                    0.0, 0.0, 0.0, 0.0)


@wp.func
def perfect_mirror() -> wp.mat44:
    """A perfect conductor: a_s = −1, a_p = 1."""
    return wp.mat44(1.0, 0.0, 0.0, 0.0,
                    0.0, 1.0, 0.0, 0.0,
                    0.0, 0.0, -1.0, 0.0,
                    0.0, 0.0, 0.0, -1.0)


@wp.func
def unpolarised() -> wp.vec4:
    return wp.vec4(1.0, 0.0, 0.0, 0.0)
