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

MISS = wp.constant(-1.0)


@wp.struct
class SurfHit:
    t: float
    n: wp.vec3
    uv: wp.vec2


@wp.func
def no_hit() -> SurfHit:
    h = SurfHit()
    h.t = MISS
    h.n = wp.vec3(0.0, 1.0, 0.0)
    h.uv = wp.vec2(0.0, 0.0)
    return h


@wp.func
def make_hit(t: float, n: wp.vec3, uv: wp.vec2) -> SurfHit:
    h = SurfHit()
    h.t = t
    h.n = n
    h.uv = uv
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
    return make_hit(t, p / r, wp.vec2(0.0, 0.0))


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
    return make_hit(t, wp.vec3(0.0, 1.0, 0.0), wp.vec2(p[0], p[2]))


@wp.func
def clip_halfspace(o: wp.vec3, d: wp.vec3, n: wp.vec3, off: float, t_in: float,
                   n_in: wp.vec3, t_out: float, n_out: wp.vec3):
    """Clip the ray's interval against the half-space dot(n, p) ≤ off (n outward)."""
    denom = wp.dot(n, d)
    num = off - wp.dot(n, o)
    if wp.abs(denom) < 1.0e-12:
        if num < 0.0:
            return 1.0, n_in, 0.0, n_out  # parallel and outside: empty interval
        return t_in, n_in, t_out, n_out
    t = num / denom
    if denom < 0.0:
        if t > t_in:
            return t, n, t_out, n_out
    elif t < t_out:
        return t_in, n_in, t, n
    return t_in, n_in, t_out, n_out


@wp.func
def convex_hit(t_in: float, n_in: wp.vec3, t_out: float, n_out: wp.vec3, tmin: float,
               tmax: float, p_uv: wp.vec3) -> SurfHit:
    """The first crossing of a convex solid: entry, or exit when the ray starts inside."""
    if t_in > t_out:
        return no_hit()
    if t_in > tmin and t_in < tmax:
        return make_hit(t_in, n_in, wp.vec2(p_uv[0], p_uv[1]))
    if t_out > tmin and t_out < tmax:
        return make_hit(t_out, n_out, wp.vec2(p_uv[0], p_uv[1]))
    return no_hit()


@wp.func
def hit_box(o: wp.vec3, d: wp.vec3, half: wp.vec3, tmin: float, tmax: float) -> SurfHit:
    t_in = float(-1.0e30)
    t_out = float(1.0e30)
    n_in = wp.vec3(0.0)
    n_out = wp.vec3(0.0)
    for k in range(3):
        e = wp.vec3(0.0)
        e[k] = 1.0
        t_in, n_in, t_out, n_out = clip_halfspace(o, d, e, half[k], t_in, n_in, t_out, n_out)
        t_in, n_in, t_out, n_out = clip_halfspace(o, d, -e, half[k], t_in, n_in, t_out, n_out)
    h = convex_hit(t_in, n_in, t_out, n_out, tmin, tmax, wp.vec3(0.0))
    if h.t > 0.0:
        p = o + h.t * d
        h.uv = wp.vec2(p[0] + p[1], p[2] + p[1])
    return h


@wp.func
def hit_prism(o: wp.vec3, d: wp.vec3, side: float, height: float, length: float,
              tmin: float, tmax: float) -> SurfHit:
    t_in = float(-1.0e30)
    t_out = float(1.0e30)
    n_in = wp.vec3(0.0)
    n_out = wp.vec3(0.0)
    apex = wp.vec3(0.0, height, 0.0)
    nl = wp.normalize(wp.vec3(-height, 0.5 * side, 0.0))
    nr = wp.normalize(wp.vec3(height, 0.5 * side, 0.0))
    t_in, n_in, t_out, n_out = clip_halfspace(o, d, wp.vec3(0.0, -1.0, 0.0), 0.0, t_in, n_in,
                                              t_out, n_out)
    t_in, n_in, t_out, n_out = clip_halfspace(o, d, nl, wp.dot(nl, apex), t_in, n_in, t_out,
                                              n_out)
    t_in, n_in, t_out, n_out = clip_halfspace(o, d, nr, wp.dot(nr, apex), t_in, n_in, t_out,
                                              n_out)
    t_in, n_in, t_out, n_out = clip_halfspace(o, d, wp.vec3(0.0, 0.0, 1.0), 0.5 * length, t_in,
                                              n_in, t_out, n_out)
    t_in, n_in, t_out, n_out = clip_halfspace(o, d, wp.vec3(0.0, 0.0, -1.0), 0.5 * length, t_in,
                                              n_in, t_out, n_out)
    h = convex_hit(t_in, n_in, t_out, n_out, tmin, tmax, wp.vec3(0.0))
    if h.t > 0.0:
        p = o + h.t * d
        h.uv = wp.vec2(p[0], p[1])
    return h


@wp.func
def closer(best: SurfHit, t: float, n: wp.vec3, uv: wp.vec2, tmin: float) -> SurfHit:
    if t > tmin and (best.t < 0.0 or t < best.t):
        return make_hit(t, n, uv)
    return best


@wp.func
def lens_cap(best: SurfHit, o: wp.vec3, d: wp.vec3, zv: float, r: float, sgn: float,
             h: float, tmin: float, tmax: float) -> SurfHit:
    """A lens face with vertex at z = zv, radius r (0: flat), outward normal sign sgn
    (−1 front, +1 back), limited to the semi-diameter h."""
    if r == 0.0:
        if wp.abs(d[2]) > 1.0e-12:
            t = (zv - o[2]) / d[2]
            p = o + t * d
            if t < tmax and p[0] * p[0] + p[1] * p[1] <= h * h:
                return closer(best, t, wp.vec3(0.0, 0.0, sgn), wp.vec2(p[0], p[1]), tmin)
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
            out = closer(out, t, (p - c) * (-sgn / r), wp.vec2(p[0], p[1]), tmin)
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
    best = lens_cap(best, o, d, -0.5 * thick, r1, -1.0, h, tmin, tmax)
    best = lens_cap(best, o, d, 0.5 * thick, r2, 1.0, h, tmin, tmax)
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
                                  wp.vec2(p[2], wp.atan2(p[1], p[0])), tmin)
    if best.t >= tmax:
        return no_hit()
    return best
