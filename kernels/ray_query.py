"""Ray queries on the scene's geometry: the closest hit (analytic shapes and the merged
triangle mesh) and any hit, each hit point refined onto its surface with a bound on its
floating-point error, and the ray origin that leaves a surface past that bound.
"""

import warp as wp

from kernels.geometry import (MISS, SurfHit, abs3, gamma, hit_box, hit_lens, hit_plane,
                              hit_prism, make_hit, no_hit, refine_local, sphere_roots,
                              sphere_uv)
from kernels.codes import (FACE_CLOSED, FACE_SMOOTH, MESH_BVH_WIDE, SHAPE_BOX,
                           SHAPE_HALFSPACE, SHAPE_LENS, SHAPE_PLANE, SHAPE_PRISM, SHAPE_SPHERE)
from kernels.structs import GeometryK, ShapeK
from kernels.mesh_query import mesh_query
from kernels.wide_bvh import wide_any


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
def mesh_hit(geo: GeometryK, o: wp.vec3, d: wp.vec3, tmax: float, best: Hit) -> Hit:
    # The BVH is float32 whatever the working precision (a float64 build of these funcs,
    # spectral.bench_optics): query it in float32 explicitly and convert the answer back.
    m = geo.meshes[0]
    q = mesh_query(m, wp.vec3f(o), wp.vec3f(d), wp.float32(tmax))
    t = float(q.t)
    if q.face < 0 or t <= 0.0:
        return best
    h = best
    f = q.face
    i0 = m.idx[3 * f]
    i1 = m.idx[3 * f + 1]
    i2 = m.idx[3 * f + 2]
    u = float(q.u)
    v = float(q.v)
    w = 1.0 - u - v
    h.found = 1
    h.t = t
    p0 = m.pts[i0]
    p1 = m.pts[i1]
    p2 = m.pts[i2]
    # the point from the barycentrics, and its error (pbrt-v4 §6.8.6: γ7 of the terms)
    h.p = u * p0 + v * p1 + w * p2
    h.err = gamma(7.0, float(geo.unit_roundoff)) * (abs3(u * p0) + abs3(v * p1) + abs3(w * p2))
    h.ng = wp.normalize(wp.vec3(q.normal))
    h.ns = h.ng
    if (m.face_flags[f] & FACE_SMOOTH) != 0:
        ns = u * m.vn[i0] + v * m.vn[i1] + w * m.vn[i2]
        if wp.length(ns) > 0.0:
            h.ns = wp.normalize(ns)
    h.uv = u * m.uv[i0] + v * m.uv[i1] + w * m.uv[i2]
    h.material = m.face_mat[f]
    h.closed = int((m.face_flags[f] & FACE_CLOSED) != 0)
    h.light = -1
    return h


@wp.func
def nearest_shape(shapes: wp.array(dtype=ShapeK), n_shapes: int, o: wp.vec3, d: wp.vec3,
                  tmax: float):
    """(t, index) of the nearest analytic shape on o + t·d, 0 < t < tmax; (tmax, −1) if
    none. Distance only: the normal and uv are computed for the closest by
    :func:`shape_hit`."""
    best_t = tmax
    best_i = int(-1)
    for i in range(n_shapes):
        t = shape_t(shapes[i], o, d, 0.0, best_t)
        if t > 0.0 and t < best_t:
            best_t = t
            best_i = i
    return best_t, best_i


@wp.func
def shape_hit(s: ShapeK, o: wp.vec3, d: wp.vec3, t: float, unit_roundoff: float) -> Hit:
    """The full hit record on shape ``s``, known to be the closest, at the distance ``t``
    that :func:`nearest_shape` found. A sphere's point and normal need only t (its roots are
    not solved again); the other shapes are intersected again for their face and uv."""
    h = make_hit(t, wp.vec3(0.0), wp.vec2(0.0, 0.0), 0)
    if s.kind != SHAPE_SPHERE:
        h = intersect_shape(s, o, d, 0.0, 1.0e30)
    p, n, err = refined_point(s, o, d, h, unit_roundoff)
    best = Hit()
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
def intersect_scene(geo: GeometryK, o: wp.vec3, d: wp.vec3, tmax: float) -> Hit:
    """The closest hit along o + t·d, 0 < t < tmax (callers pass ``sc.geo``: see
    :class:`kernels.structs.GeometryK`). Shapes are tested for distance only; the normal
    and uv are computed once, for the closest."""
    t, i = nearest_shape(geo.shapes, geo.n_shapes, o, d, tmax)
    none = Hit()
    none.found = 0
    none.t = t
    # each answer is returned where it is made: a Hit reassigned inside an `if` is copied
    # whole at the join, just after its fields were stored, which stalls store forwarding
    if geo.has_mesh != 0:
        hm = mesh_hit(geo, o, d, t, none)
        if hm.found != 0:
            return hm
    if i >= 0:
        return shape_hit(geo.shapes[i], o, d, t, float(geo.unit_roundoff))
    return none


@wp.func
def occluded(geo: GeometryK, o: wp.vec3, d: wp.vec3, tmax: float) -> bool:
    """Any hit on o → o + tmax·d, stopping at the first (shadow rays through opaque
    occluders); the surfaces of lights do not occlude."""
    for i in range(geo.n_shapes):
        s = geo.shapes[i]
        if s.light < 0 and shape_t(s, o, d, 0.0, tmax) > 0.0:
            return True
    if geo.has_mesh != 0:
        m = geo.meshes[0]
        if m.bvh_kind == MESH_BVH_WIDE:
            return wide_any(m.bvh, wp.vec3f(o), wp.vec3f(d), wp.float32(tmax))
        return wp.mesh_query_ray_anyhit(m.mesh, wp.vec3f(o), wp.vec3f(d), wp.float32(tmax))
    return False
