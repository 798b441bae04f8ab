"""The path of one ray through the scene, event by event: the kernel of the optics bench.

At every surface the ray meets, the kernel takes the renderer's decision by calling the
renderer's own surface event, :func:`kernels.interface.surface_event` (Snell's law eq. (10),
the exact unpolarised Fresnel reflectance, total internal reflection as a reflection, never a
NaN, the medium stack), after the closest hit from
:func:`~kernels.scene_query.intersect_scene` and the Beer–Lambert absorption along the way.
What it writes instead of radiance is one :class:`PathEvent` per event.

A split at glass (a reflected ray of weight Kr·reflectance + R·Kt and a refracted ray of
weight (1 − R)·Kt) follows one branch, or, in tree mode, both: depth first, with an explicit
fixed-size stack of :class:`PathRay` entries (Warp has no recursion), each event naming the
event that produced its incoming ray. In single-branch mode the k-th split of the path takes
``choices[k]`` when ``k < n_choices`` and ``default_branch`` after that; a total internal
reflection is not a split (there is no choice to make).

One wavelength per ray: the four hero slots all carry λ
(:func:`~kernels.spectra.single_wavelength`), so n(λ) is the same in each and only slot 0 is
read. Frosted glass is traced along its ideal (unfrosted) direction.

Precision: the file is written in the working precision (``float``, ``wp.vec3``); the host
(:mod:`spectral.optics_bench`) builds a float64 twin of it, and of the kernel modules it
imports, by one type substitution of the same source.

References: [SHADING] the lecture on surface shading methods, eq. (10); [Whitted1980]
T. Whitted, "An improved illumination model for shaded display", CACM 23(6), 343-349 (1980),
doi:10.1145/358876.358882.
"""

import warp as wp

from kernels.codes import EVENT_ABSORB, EVENT_ESCAPE, EVENT_REFLECT, EVENT_SPLIT, EVENT_TIR
from kernels.interface import SurfaceEvent, surface_event
from kernels.polarisation import frame_for
from kernels.polarised import BRANCH_FRESNEL, BRANCH_MIRROR, BRANCH_TRANS, stokes_through
from kernels.ray_query import intersect_scene
from kernels.scene_query import absorption4, material_ior4, medium_top
from kernels.spectra import single_wavelength
from kernels.structs import SceneK

PATH_STACK = wp.constant(64)


@wp.struct
class PathEvent:
    kind: int            # EVENT_* of kernels.codes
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
    weight: float        # throughput of the outgoing ray (unpolarised Fresnel), absorption in
    stokes: wp.vec4      # Stokes vector of the outgoing light, followed through every event
    frame: wp.vec3       # its frame: x ⟂ the outgoing direction (kernels.polarisation)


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
    stokes: wp.vec4
    frame: wp.vec3


@wp.func
def path_ray(o: wp.vec3, d: wp.vec3, w: float, media: wp.vec4i, count: int, depth: int,
             parent: int, splits: int, stokes: wp.vec4, frame: wp.vec3) -> PathRay:
    r = PathRay()
    r.stokes = stokes
    r.frame = frame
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
               weight: float, stokes: wp.vec4, frame: wp.vec3) -> PathEvent:
    e = PathEvent()
    e.stokes = stokes
    e.frame = frame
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


@wp.func
def pick_branch(b: int, refl: PathRay, refr: PathRay) -> PathRay:
    """Branch b of a split: EVENT_REFLECT (0) the reflected ray, EVENT_REFRACT (1) the other."""
    if b == EVENT_REFLECT:
        return refl
    return refr


@wp.func
def push_split(events: wp.array2d(dtype=PathEvent), r: int, stack: wp.array(dtype=PathRay),
               n: int, ne: int, cut: int, ray: PathRay, material: int, p: wp.vec3,
               ev: SurfaceEvent, refl: PathRay, refr: PathRay, choice: int, tree: int,
               min_weight: float):
    """Record and follow the chosen branch of a split, or in tree mode every branch above
    ``min_weight``; the reflected one is pushed first, so the refracted one is walked first.
    Returns the stack size, the event count and whether anything was cut."""
    cap = events.shape[1]
    for b in range(2):
        child = pick_branch(b, refl, refr)
        wanted = b == choice
        if tree != 0:
            wanted = child.w > min_weight
        if wanted and (ne >= cap or n >= PATH_STACK):
            cut = 1
        elif wanted:
            child.parent = ne
            events[r, ne] = path_event(b, ray, material, p, child.d, ev.ns, ev.n_i[0],
                                       ev.n_t[0], ev.fresnel[0], child.w, child.stokes,
                                       child.frame)
            ne += 1  # kind b: the branch (EVENT_REFLECT 0, EVENT_REFRACT 1)
            stack[n] = child
            n += 1
    return n, ne, cut


@wp.func
def push_single(events: wp.array2d(dtype=PathEvent), r: int, stack: wp.array(dtype=PathRay),
                n: int, ne: int, cut: int, ray: PathRay, material: int, p: wp.vec3,
                ev: SurfaceEvent, refl: PathRay, w: float, S: wp.vec4):
    """Record an absorption, a mirror reflection or a TIR (no choice to make) and follow its
    one outgoing ray; (stack size, event count, cut)."""
    out = refl
    d_out = out.d
    out.w = out.w + ev.w_trans[0]  # TIR without a Fresnel split turns Kt back
    if ev.kind == EVENT_ABSORB:
        d_out = wp.vec3(0.0)
        out.w = w
        out.stokes = S
    events[r, ne] = path_event(ev.kind, ray, material, p, d_out, ev.ns, ev.n_i[0], ev.n_t[0],
                               ev.fresnel[0], out.w, out.stokes, out.frame)
    ne += 1
    if ev.kind != EVENT_ABSORB:
        if n < PATH_STACK:
            stack[n] = out
            n += 1
        else:
            cut = 1
    return n, ne, cut


@wp.func
def reflected_stokes(sc: SceneK, ev: SurfaceEvent, material: int, ray: PathRay, S: wp.vec4,
                     lam: float):
    """The Stokes vector of the light leaving along the mirror direction: the mirror and
    Fresnel branches (and, under TIR without a Fresnel split, the turned-back Kt share),
    all in the same s frame; and that frame."""
    S_m, x = stokes_through(sc, ev, material, BRANCH_MIRROR, ray.d, ev.r_d, S, ray.frame, 0,
                            lam)
    S_f, x = stokes_through(sc, ev, material, BRANCH_FRESNEL, ray.d, ev.r_d, S, ray.frame, 0,
                            lam)
    out = S_m + S_f
    if ev.kind == EVENT_TIR:
        S_t, x = stokes_through(sc, ev, material, BRANCH_TRANS, ray.d, ev.r_d, S, ray.frame,
                                0, lam)
        out = out + S_t
    return out, x


@wp.kernel
def trace_path_events(sc: SceneK, origins: wp.array(dtype=wp.vec3),
                      dirs: wp.array(dtype=wp.vec3), lam_nm: wp.array(dtype=float),
                      media0: wp.array(dtype=wp.vec4i), count0: wp.array(dtype=int),
                      stokes0: wp.array(dtype=wp.vec4), frame0: wp.array(dtype=wp.vec3),
                      choices: wp.array(dtype=int), n_choices: int, default_branch: int,
                      tree: int, min_weight: float, events: wp.array2d(dtype=PathEvent),
                      counts: wp.array(dtype=int), truncated: wp.array(dtype=int)):
    """The events of ray ``r`` (a thread a ray), at most ``events.shape[1]`` of them; the
    light starts with Stokes vector ``stokes0[r]`` in frame ``frame0[r]``."""
    r = wp.tid()
    cap = events.shape[1]
    wl = single_wavelength(lam_nm[r])
    lam = wl.lam
    d0 = wp.normalize(dirs[r])
    stack = wp.zeros(shape=PATH_STACK, dtype=PathRay)
    stack[0] = path_ray(origins[r], d0, 1.0, media0[r], count0[r], 0, -1, 0, stokes0[r],
                        frame_for(d0, frame0[r]))
    n = int(1)
    ne = int(0)
    cut = int(0)
    while n > 0 and ne < cap:
        n -= 1
        ray = stack[n]
        hit = intersect_scene(sc.geo, ray.o, ray.d, 1.0e30)
        if hit.found == 0:
            n_i = material_ior4(sc, medium_top(ray.media, ray.count), lam)[0]
            events[r, ne] = path_event(EVENT_ESCAPE, ray, -1, ray.o, ray.d, wp.vec3(0.0),
                                       n_i, n_i, 0.0, ray.w, ray.stokes, ray.frame)
            ne += 1
            continue
        att = absorption4(sc, medium_top(ray.media, ray.count), lam, hit.t)[0]
        w = ray.w * att
        S = ray.stokes * att
        ev = surface_event(sc, hit, ray.d, ray.media, ray.count, wl, wp.vec4(w), 0, r, 0,
                           ray.depth, 0)
        S_r, x_r = reflected_stokes(sc, ev, hit.material, ray, S, lam[0])
        refl = path_ray(ev.r_o, ev.r_d, ev.w_mirror[0] + ev.w_fresnel[0], ray.media, ray.count,
                        ray.depth + 1, ne, ray.splits, S_r, x_r)
        if ev.kind != EVENT_SPLIT:  # absorb, mirror or TIR: one outgoing ray at most
            n, ne, cut = push_single(events, r, stack, n, ne, cut, ray, hit.material, hit.p,
                                     ev, refl, w, S)
            continue
        refl.splits = ray.splits + 1
        S_t, x_t = stokes_through(sc, ev, hit.material, BRANCH_TRANS, ray.d, ev.t_d, S,
                                  ray.frame, 0, lam[0])
        refr = path_ray(ev.t_o, ev.t_d, ev.w_trans[0], ev.t_media, ev.t_count, ray.depth + 1,
                        ne, ray.splits + 1, S_t, x_t)
        choice = split_choice(choices, n_choices, ray.splits, default_branch)
        n, ne, cut = push_split(events, r, stack, n, ne, cut, ray, hit.material, hit.p, ev,
                                refl, refr, choice, tree, min_weight)
    counts[r] = ne
    truncated[r] = int(n > 0 or cut != 0)
