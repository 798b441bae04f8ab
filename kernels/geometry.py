"""Ray–surface intersection, exact and analytic, in each shape's own frame.

Every routine takes a ray (o, d) already in the shape's frame, a range (tmin, tmax), and
returns a :class:`SurfHit`; ``t < 0`` means no hit. A sphere's uv is computed by
:func:`sphere_uv` when the hit is known to be the closest. Normals are the outward geometric
normals, so a ray leaving a solid sees dot(d, n) > 0. Local frames:

- sphere: centred at the origin, radius r;
- plane: y = 0, normal +y; a rectangle |x| ≤ a, |z| ≤ b, or a disk x² + z² ≤ r²;
- box: |x|, |y|, |z| ≤ half extents;
- prism: base on y = 0 (|x| ≤ side/2), apex at (0, H, 0), extruded |z| ≤ L/2;
- lens: axis +z, front vertex at z = −T/2, back vertex at z = +T/2, semi-diameter h; signed
  radii R1, R2 in the optical convention (0 stands for a flat face).
"""

import warp as wp

from kernels.codes import SHAPE_BOX, SHAPE_HALFSPACE, SHAPE_LENS, SHAPE_PLANE, SHAPE_PRISM

MISS = wp.constant(-1.0)


@wp.struct
class SurfHit:
    t: float
    n: wp.vec3
    uv: wp.vec2
    face: int            # which face of the shape (FACE_* below): how to put p back on it


# Faces, per shape: how refine_local puts a hit point back onto the exact surface.
FACE_ANY = wp.constant(0)        # a sphere, a plane
FACE_PRISM_SIDE_L = wp.constant(1)
FACE_PRISM_SIDE_R = wp.constant(2)
FACE_LENS_FRONT = wp.constant(0)
FACE_LENS_BACK = wp.constant(1)
FACE_LENS_EDGE = wp.constant(2)


@wp.func
def no_hit() -> SurfHit:
    h = SurfHit()
    h.t = MISS
    h.n = wp.vec3(0.0, 1.0, 0.0)
    h.uv = wp.vec2(0.0, 0.0)
    h.face = 0
    return h


@wp.func
def make_hit(t: float, n: wp.vec3, uv: wp.vec2, face: int) -> SurfHit:
    h = SurfHit()
    h.t = t
    h.n = n
    h.uv = uv
    h.face = face
    return h


@wp.func
def sphere_roots(o: wp.vec3, d: wp.vec3, c: wp.vec3, r: float):
    """Both roots of |o + t·d − c| = r (d unit); ok False when the ray misses."""
    oc = o - c
    b = wp.dot(oc, d)
    q = wp.dot(oc, oc) - r * r
    # r² − |oc − b·d|² rather than b² − q: for a small sphere seen from afar b² and q are
    # nearly equal, and their float32 difference would snap hits onto rings (Haines et al.,
    # Ray Tracing Gems ch. 7).
    f = oc - b * d
    disc = r * r - wp.dot(f, f)
    if disc < 0.0:
        return False, 0.0, 0.0
    s = wp.sqrt(disc)
    # The product of the roots is q: take the stable one and derive the other.
    t_far = -b + s
    if b > 0.0:
        t_far = -b - s
    t_near = q / t_far if t_far != 0.0 else -b
    return True, wp.min(t_near, t_far), wp.max(t_near, t_far)


@wp.func
def sphere_uv(p: wp.vec3) -> wp.vec2:
    n = wp.normalize(p)
    return wp.vec2(0.5 + wp.atan2(n[2], n[0]) / (2.0 * wp.pi),
                   wp.acos(wp.clamp(n[1], -1.0, 1.0)) / wp.pi)


@wp.func
def hit_sphere(o: wp.vec3, d: wp.vec3, r: float, tmin: float, tmax: float) -> SurfHit:
    ok, t0, t1 = sphere_roots(o, d, wp.vec3(0.0), r)
    if not ok:
        return no_hit()
    t = t0
    if t <= tmin:
        t = t1
    if t <= tmin or t >= tmax:
        return no_hit()
    p = o + t * d
    # uv (two inverse trigonometric calls) is left to the caller, for the closest hit only
    return make_hit(t, p / r, wp.vec2(0.0, 0.0), FACE_ANY)


@wp.func
def hit_plane(o: wp.vec3, d: wp.vec3, half_x: float, half_z: float, radius: float,
              tmin: float, tmax: float) -> SurfHit:
    """y = 0; bounded by |x| ≤ half_x, |z| ≤ half_z when half_x > 0, or by a disk radius > 0."""
    if wp.abs(d[1]) < 1.0e-12:
        return no_hit()
    t = -o[1] / d[1]
    if t <= tmin or t >= tmax:
        return no_hit()
    p = o + t * d
    if half_x > 0.0 and (wp.abs(p[0]) > half_x or wp.abs(p[2]) > half_z):
        return no_hit()
    if radius > 0.0 and p[0] * p[0] + p[2] * p[2] > radius * radius:
        return no_hit()
    return make_hit(t, wp.vec3(0.0, 1.0, 0.0), wp.vec2(p[0], p[2]), FACE_ANY)


@wp.struct
class Interval:
    """A ray's interval inside a convex solid, with the faces it enters and leaves by."""

    t_in: float
    n_in: wp.vec3
    f_in: int
    t_out: float
    n_out: wp.vec3
    f_out: int


@wp.func
def whole_line() -> Interval:
    iv = Interval()
    iv.t_in = -1.0e30
    iv.n_in = wp.vec3(0.0)
    iv.f_in = 0
    iv.t_out = 1.0e30
    iv.n_out = wp.vec3(0.0)
    iv.f_out = 0
    return iv


@wp.func
def clip_halfspace(o: wp.vec3, d: wp.vec3, n: wp.vec3, off: float, face: int,
                   iv: Interval) -> Interval:
    """Clip the ray's interval against the half-space dot(n, p) ≤ off (n outward)."""
    out = iv
    denom = wp.dot(n, d)
    num = off - wp.dot(n, o)
    if wp.abs(denom) < 1.0e-12:
        if num < 0.0:  # parallel and outside: empty interval
            out.t_in = 1.0
            out.t_out = 0.0
        return out
    t = num / denom
    if denom < 0.0:
        if t > iv.t_in:
            out.t_in = t
            out.n_in = n
            out.f_in = face
    elif t < iv.t_out:
        out.t_out = t
        out.n_out = n
        out.f_out = face
    return out


@wp.func
def convex_hit(iv: Interval, tmin: float, tmax: float) -> SurfHit:
    """The first crossing of a convex solid: entry, or exit when the ray starts inside."""
    if iv.t_in > iv.t_out:
        return no_hit()
    if iv.t_in > tmin and iv.t_in < tmax:
        return make_hit(iv.t_in, iv.n_in, wp.vec2(0.0, 0.0), iv.f_in)
    if iv.t_out > tmin and iv.t_out < tmax:
        return make_hit(iv.t_out, iv.n_out, wp.vec2(0.0, 0.0), iv.f_out)
    return no_hit()


@wp.func
def hit_box(o: wp.vec3, d: wp.vec3, half: wp.vec3, tmin: float, tmax: float) -> SurfHit:
    """|x|, |y|, |z| ≤ half; face 2k + 0 is x_k = +half_k, 2k + 1 is x_k = −half_k."""
    iv = whole_line()
    for k in range(3):
        e = wp.vec3(0.0)
        e[k] = 1.0
        iv = clip_halfspace(o, d, e, half[k], 2 * k, iv)
        iv = clip_halfspace(o, d, -e, half[k], 2 * k + 1, iv)
    h = convex_hit(iv, tmin, tmax)
    if h.t > 0.0:
        p = o + h.t * d
        h.uv = wp.vec2(p[0] + p[1], p[2] + p[1])
    return h


@wp.func
def hit_prism(o: wp.vec3, d: wp.vec3, side: float, height: float, length: float,
              tmin: float, tmax: float) -> SurfHit:
    iv = whole_line()
    apex = wp.vec3(0.0, height, 0.0)
    nl = wp.normalize(wp.vec3(-height, 0.5 * side, 0.0))
    nr = wp.normalize(wp.vec3(height, 0.5 * side, 0.0))
    iv = clip_halfspace(o, d, wp.vec3(0.0, -1.0, 0.0), 0.0, FACE_ANY, iv)       # base y = 0
    iv = clip_halfspace(o, d, nl, wp.dot(nl, apex), FACE_PRISM_SIDE_L, iv)
    iv = clip_halfspace(o, d, nr, wp.dot(nr, apex), FACE_PRISM_SIDE_R, iv)
    iv = clip_halfspace(o, d, wp.vec3(0.0, 0.0, 1.0), 0.5 * length, 3, iv)      # z = +L/2
    iv = clip_halfspace(o, d, wp.vec3(0.0, 0.0, -1.0), 0.5 * length, 4, iv)     # z = −L/2
    h = convex_hit(iv, tmin, tmax)
    if h.t > 0.0:
        p = o + h.t * d
        h.uv = wp.vec2(p[0], p[1])
    return h


@wp.func
def closer(best: SurfHit, t: float, n: wp.vec3, uv: wp.vec2, tmin: float,
           face: int) -> SurfHit:
    if t > tmin and (best.t < 0.0 or t < best.t):
        return make_hit(t, n, uv, face)
    return best


@wp.func
def lens_cap(best: SurfHit, o: wp.vec3, d: wp.vec3, zv: float, r: float, sgn: float,
             h: float, tmin: float, tmax: float, face: int) -> SurfHit:
    """A lens face with vertex at z = zv, radius r (0: flat), outward normal sign sgn
    (−1 front, +1 back), limited to the semi-diameter h."""
    if r == 0.0:
        if wp.abs(d[2]) > 1.0e-12:
            t = (zv - o[2]) / d[2]
            p = o + t * d
            if t < tmax and p[0] * p[0] + p[1] * p[1] <= h * h:
                return closer(best, t, wp.vec3(0.0, 0.0, sgn), wp.vec2(p[0], p[1]), tmin,
                              face)
        return best
    c = wp.vec3(0.0, 0.0, zv + r)
    ok, t0, t1 = sphere_roots(o, d, c, wp.abs(r))
    if not ok:
        return best
    out = best
    for k in range(2):
        t = t0
        if k == 1:
            t = t1
        p = o + t * d
        # The cap on the vertex's side of the centre, within the semi-diameter.
        if t < tmax and (p[2] - c[2]) * (-r) > 0.0 and p[0] * p[0] + p[1] * p[1] <= h * h:
            out = closer(out, t, (p - c) * (-sgn / r), wp.vec2(p[0], p[1]), tmin, face)
    return out


@wp.func
def lens_sag(r: float, h: float) -> float:
    if r == 0.0:
        return 0.0
    return wp.sign(r) * (wp.abs(r) - wp.sqrt(wp.max(r * r - h * h, 0.0)))


@wp.func
def hit_lens(o: wp.vec3, d: wp.vec3, r1: float, r2: float, thick: float, h: float,
             tmin: float, tmax: float) -> SurfHit:
    best = no_hit()
    best = lens_cap(best, o, d, -0.5 * thick, r1, -1.0, h, tmin, tmax, FACE_LENS_FRONT)
    best = lens_cap(best, o, d, 0.5 * thick, r2, 1.0, h, tmin, tmax, FACE_LENS_BACK)
    # The cylindrical edge between the two faces' rims.
    a = d[0] * d[0] + d[1] * d[1]
    if a > 1.0e-12:
        b = o[0] * d[0] + o[1] * d[1]
        q = o[0] * o[0] + o[1] * o[1] - h * h
        disc = b * b - a * q
        if disc >= 0.0:
            s = wp.sqrt(disc)
            z_lo = -0.5 * thick + lens_sag(r1, h)
            z_hi = 0.5 * thick + lens_sag(r2, h)
            for k in range(2):
                t = (-b - s) / a
                if k == 1:
                    t = (-b + s) / a
                p = o + t * d
                if t < tmax and p[2] >= z_lo and p[2] <= z_hi:
                    best = closer(best, t, wp.vec3(p[0] / h, p[1] / h, 0.0),
                                  wp.vec2(p[2], wp.atan2(p[1], p[0])), tmin, FACE_LENS_EDGE)
    if best.t >= tmax:
        return no_hit()
    return best


@wp.func
def abs3(v: wp.vec3) -> wp.vec3:
    return wp.vec3(wp.abs(v[0]), wp.abs(v[1]), wp.abs(v[2]))


@wp.func
def gamma(n: float, u: float) -> float:
    """γ_n = n·u/(1 − n·u): the bound on the relative error of n roundings (Higham; pbrt-v4
    §6.8), u the unit roundoff of the working precision."""
    return n * u / (1.0 - n * u)


@wp.func
def prism_face_normal(face: int, side: float, height: float) -> wp.vec3:
    if face == FACE_PRISM_SIDE_L:
        return wp.normalize(wp.vec3(-height, 0.5 * side, 0.0))
    if face == FACE_PRISM_SIDE_R:
        return wp.normalize(wp.vec3(height, 0.5 * side, 0.0))
    if face == 3:
        return wp.vec3(0.0, 0.0, 1.0)
    if face == 4:
        return wp.vec3(0.0, 0.0, -1.0)
    return wp.vec3(0.0, -1.0, 0.0)


@wp.func
def onto_cap(p: wp.vec3, zv: float, r: float, sgn: float):
    """A lens face (vertex z = zv, radius r, 0 flat; outward sign sgn): p onto it, the
    normal, and the magnitudes its error scales with (a cap's centre can be far away)."""
    if r == 0.0:
        q = wp.vec3(p[0], p[1], zv)
        return q, wp.vec3(0.0, 0.0, sgn), abs3(q)
    c = wp.vec3(0.0, 0.0, zv + r)
    q = p - c
    q = q * (wp.abs(r) / wp.length(q))
    return c + q, q * (-sgn / r), abs3(c) + abs3(q)


@wp.func
def refine_local(kind: int, face: int, a: wp.vec3, b: wp.vec3, p: wp.vec3):
    """A hit point in the shape's frame put back exactly onto the face it lies on, the
    outward normal there, and the magnitudes (per axis) whose few roundings bound the
    point's error: |p|, or for a spherical cap |centre| + |p − centre|. The bound does not
    depend on how far the ray came from: what makes spawned rays' offsets scale-free."""
    if kind == SHAPE_PLANE or kind == SHAPE_HALFSPACE:
        q = wp.vec3(p[0], 0.0, p[2])
        return q, wp.vec3(0.0, 1.0, 0.0), abs3(q)
    if kind == SHAPE_BOX:
        k = face / 2
        sgn = 1.0 - 2.0 * float(face % 2)
        q = wp.vec3(p)
        q[k] = sgn * a[k]
        n = wp.vec3(0.0)
        n[k] = sgn
        return q, n, abs3(q)
    if kind == SHAPE_PRISM:
        n = prism_face_normal(face, a[0], a[1])
        q = wp.vec3(p[0], 0.0, p[2])
        if face == FACE_PRISM_SIDE_L or face == FACE_PRISM_SIDE_R:
            q = p - (wp.dot(n, p) - n[1] * a[1]) * n   # the apex (0, H, 0) is on the face
        elif face == 3 or face == 4:
            q = wp.vec3(p[0], p[1], n[2] * 0.5 * a[2])
        return q, n, abs3(q) + wp.vec3(0.0, a[1], 0.0)
    if kind == SHAPE_LENS:
        if face == FACE_LENS_FRONT:
            return onto_cap(p, -0.5 * a[2], a[0], -1.0)
        if face == FACE_LENS_BACK:
            return onto_cap(p, 0.5 * a[2], a[1], 1.0)
        rho = wp.sqrt(p[0] * p[0] + p[1] * p[1])
        s = b[0] / rho
        q = wp.vec3(p[0] * s, p[1] * s, p[2])
        return q, wp.vec3(p[0] / rho, p[1] / rho, 0.0), abs3(q)
    return p, wp.vec3(0.0, 1.0, 0.0), abs3(p)

