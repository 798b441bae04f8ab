"""The path of one ray through the scene, event by event: the kernel of the optics bench.

At every surface the ray meets, the kernel takes the renderer's decisions with the
renderer's own funcs, as :func:`kernels.whitted.trace_whitted` does: the closest hit from
:func:`~kernels.scene_query.intersect_scene`; the normal turned to the incident side
(:func:`~kernels.scene_query.incident_normals`); the media on both sides from the medium
stack (:func:`~kernels.scene_query.media_beyond`: a closed solid pushes its medium on entry
and removes it on exit, an open surface changes no medium); n(λ) from
:func:`~kernels.scene_query.material_ior4`; the refracted direction from
:func:`~kernels.optics.refract_dir`, Snell's law eq. (10) of [SHADING],
``n_i sin α_i = n_t sin α_t``; the exact unpolarised Fresnel reflectance R from
:func:`~kernels.optics.fresnel_dielectric`; total internal reflection (``ok = False``) as a
reflection of weight 1, never a NaN; Beer–Lambert absorption along the way. What it writes
instead of radiance is one :class:`PathEvent` per event.

A split at glass (a reflected and a refracted ray, weights R·Kt and (1 − R)·Kt) follows one
branch, or, in tree mode, both: depth first, with an explicit fixed-size stack of
:class:`PathRay` entries (Warp has no recursion), each event naming the event that produced
its incoming ray. In single-branch mode the k-th split of the path takes ``choices[k]`` when
``k < n_choices`` and ``default_branch`` after that; a total internal reflection is not a
split (there is no choice to make).

One wavelength per ray: the four hero slots all carry λ, so ``material_ior4`` gives n(λ) in
each and only slot 0 is read. Frosted glass is traced along its ideal (unfrosted) direction.

Precision: the file is written in the working precision (``float``, ``wp.vec3``); the host
(:mod:`spectral.bench_optics`) builds a float64 twin of it, and of the kernel modules it
imports, by one type substitution of the same source.

References: [SHADING] the lecture on surface shading methods, eq. (10); [Whitted1980]
T. Whitted, "An improved illumination model for shaded display", CACM 23(6), 343-349 (1980),
doi:10.1145/358876.358882.
"""

import warp as wp

from kernels.optics import fresnel_dielectric, reflect_dir, refract_dir
from kernels.scene_query import (Hit, absorption4, incident_normals, intersect_scene,
                                 material_ior4, media_beyond, medium_top, mirror_reflectance,
                                 offset_point)
from kernels.structs import SceneK

EVENT_REFLECT = wp.constant(0)
EVENT_REFRACT = wp.constant(1)
EVENT_TIR = wp.constant(2)
EVENT_ABSORB = wp.constant(3)
EVENT_ESCAPE = wp.constant(4)

# A split's branches are named by the kinds of their events: 0 reflected, 1 refracted.
BRANCH_REFLECT = wp.constant(0)
BRANCH_REFRACT = wp.constant(1)

PATH_STACK = wp.constant(64)


@wp.struct
class PathEvent:
    kind: int            # EVENT_*
    parent: int          # index of the event that produced the incoming ray, −1 for the first
    depth: int           # surfaces met before this one
    material: int        # material index of the surface, −1 for an escape
    point: wp.vec3       # the hit point (an escape: where the last ray started)
    d_in: wp.vec3        # incoming direction (unit)
    d_out: wp.vec3       # outgoing direction (unit; 0 for an absorption)
    normal: wp.vec3      # surface normal on the incident side, dot(d_in, normal) ≤ 0
    n_i: float           # index on the incident side at λ
    n_t: float           # index on the far side at λ (= n_i for an open surface)
    fresnel: float       # R at the interface (1 under TIR, 0 without a Fresnel split)
    weight: float        # throughput of the outgoing ray, absorption included


@wp.struct
class PathRay:
    o: wp.vec3
    d: wp.vec3
    w: float
    media: wp.vec4i
    count: int           # media on the stack
    depth: int
    parent: int
    splits: int          # glass splits taken so far (indexes the choices)


@wp.func
def path_ray(o: wp.vec3, d: wp.vec3, w: float, media: wp.vec4i, count: int, depth: int,
             parent: int, splits: int) -> PathRay:
    r = PathRay()
    r.o = o
    r.d = d
    r.w = w
    r.media = media
    r.count = count
    r.depth = depth
    r.parent = parent
    r.splits = splits
    return r


@wp.func
def path_event(kind: int, ray: PathRay, material: int, p: wp.vec3, d_out: wp.vec3,
               normal: wp.vec3, n_i: float, n_t: float, fresnel: float,
               weight: float) -> PathEvent:
    e = PathEvent()
    e.kind = kind
    e.parent = ray.parent
    e.depth = ray.depth
    e.material = material
    e.point = p
    e.d_in = ray.d
    e.d_out = d_out
    e.normal = normal
    e.n_i = n_i
    e.n_t = n_t
    e.fresnel = fresnel
    e.weight = weight
    return e


@wp.func
def split_choice(choices: wp.array(dtype=int), n_choices: int, splits: int,
                 default_branch: int) -> int:
    if splits < n_choices:
        return choices[splits]
    return default_branch


@wp.struct
class Scatter:
    kind: int            # EVENT_ABSORB, EVENT_REFLECT (a mirror), EVENT_TIR, or SPLIT
    ns: wp.vec3          # normal on the incident side
    n_i: float
    n_t: float
    fresnel: float
    refl: PathRay        # the reflected ray (mirror, TIR, or a split's reflected branch)
    refr: PathRay        # a split's refracted ray


SPLIT = wp.constant(-1)


@wp.func
def scatter(sc: SceneK, hit: Hit, ray: PathRay, lam: wp.vec4, event: int) -> Scatter:
    """What the renderer does at this hit (kernels.whitted.trace_whitted): the outgoing rays
    with their weights and media, for the event numbered ``event``."""
    out = Scatter()
    m = sc.materials[hit.material]
    cur = medium_top(ray.media, ray.count)
    w = ray.w * absorption4(sc, cur, lam, hit.t)[0]
    ng, ns, front = incident_normals(hit, ray.d)
    cos_i = wp.clamp(-wp.dot(ray.d, ns), 0.0, 1.0)
    r_dir = reflect_dir(ray.d, ns)
    if wp.dot(r_dir, ng) <= 0.0:
        r_dir = reflect_dir(ray.d, ng)
    out.ns = ns
    out.n_i = material_ior4(sc, cur, lam)[0]
    out.n_t = out.n_i
    out.fresnel = 0.0
    w_mirror = float(0.0)
    if m.kr > 0.0:
        w_mirror = mirror_reflectance(sc, m, cos_i, out.n_i, lam[0])
    out.refl = path_ray(offset_point(hit.p, ng, sc.ray_eps), r_dir, w * w_mirror, ray.media,
                        ray.count, ray.depth + 1, event, ray.splits)
    out.refr = out.refl
    if m.kt <= 0.0:  # opaque: a mirror reflects, anything else ends the path
        out.kind = EVENT_ABSORB
        out.refl.w = w
        if m.kr > 0.0:
            out.kind = EVENT_REFLECT
            out.refl.w = w * w_mirror
        return out
    n_t, media_t, count_t = media_beyond(sc, hit, front, ray.media, ray.count, lam)
    out.n_t = n_t[0]
    eta = out.n_t / out.n_i
    if sc.fresnel_split != 0 and m.fresnel != 0:
        out.fresnel = fresnel_dielectric(cos_i, eta)
    ok, t_dir = refract_dir(ray.d, ns, eta)
    if not ok:  # TIR: the reflected ray carries the whole weight (Kt, as the renderer)
        out.kind = EVENT_TIR
        out.fresnel = 1.0
        out.refl.w = w * m.kt
        return out
    out.kind = SPLIT
    out.refl.w = w * (out.fresnel * m.kt + w_mirror)
    out.refl.splits = ray.splits + 1
    out.refr = path_ray(offset_point(hit.p, -ng, sc.ray_eps), t_dir,
                        w * (1.0 - out.fresnel) * m.kt, media_t, count_t, ray.depth + 1, event,
                        ray.splits + 1)
    return out


@wp.func
def pick_branch(b: int, s: Scatter) -> PathRay:
    """Branch b of a split: 0 the reflected ray (EVENT_REFLECT), 1 the refracted one."""
    if b == 0:
        return s.refl
    return s.refr


@wp.kernel
def trace_path_events(sc: SceneK, origins: wp.array(dtype=wp.vec3),
                      dirs: wp.array(dtype=wp.vec3), lam_nm: wp.array(dtype=float),
                      media0: wp.array(dtype=wp.vec4i), count0: wp.array(dtype=int),
                      choices: wp.array(dtype=int), n_choices: int, default_branch: int,
                      tree: int, min_weight: float, events: wp.array2d(dtype=PathEvent),
                      counts: wp.array(dtype=int), truncated: wp.array(dtype=int)):
    """The events of ray ``r`` (a thread a ray), at most ``events.shape[1]`` of them."""
    r = wp.tid()
    cap = events.shape[1]
    lam = wp.vec4(lam_nm[r])
    stack = wp.zeros(shape=PATH_STACK, dtype=PathRay)
    stack[0] = path_ray(origins[r], wp.normalize(dirs[r]), 1.0, media0[r], count0[r], 0, -1, 0)
    n = int(1)
    ne = int(0)
    cut = int(0)
    while n > 0 and ne < cap:
        n -= 1
        ray = stack[n]
        hit = intersect_scene(sc, ray.o, ray.d, 1.0e30)
        if hit.found == 0:
            n_i = material_ior4(sc, medium_top(ray.media, ray.count), lam)[0]
            events[r, ne] = path_event(EVENT_ESCAPE, ray, -1, ray.o, ray.d, wp.vec3(0.0), n_i,
                                       n_i, 0.0, ray.w)
            ne += 1
            continue
        s = scatter(sc, hit, ray, lam, ne)
        if s.kind != SPLIT:  # absorb, mirror or TIR: one outgoing ray at most
            d_out = s.refl.d
            if s.kind == EVENT_ABSORB:
                d_out = wp.vec3(0.0)
            events[r, ne] = path_event(s.kind, ray, hit.material, hit.p, d_out, s.ns, s.n_i,
                                       s.n_t, s.fresnel, s.refl.w)
            ne += 1
            if s.kind != EVENT_ABSORB and n < PATH_STACK:
                stack[n] = s.refl
                n += 1
            elif s.kind != EVENT_ABSORB:
                cut = 1
            continue
        choice = split_choice(choices, n_choices, ray.splits, default_branch)
        # Tree mode pushes the reflected branch first, so the refracted one is walked first.
        for b in range(2):
            child = pick_branch(b, s)
            wanted = b == choice
            if tree != 0:
                wanted = child.w > min_weight
            if wanted and (ne >= cap or n >= PATH_STACK):
                cut = 1
            elif wanted:
                child.parent = ne
                events[r, ne] = path_event(b, ray, hit.material, hit.p, child.d, s.ns, s.n_i,
                                           s.n_t, s.fresnel, child.w)  # kind b: the branch
                ne += 1
                stack[n] = child
                n += 1
    counts[r] = ne
    truncated[r] = int(n > 0 or cut != 0)
