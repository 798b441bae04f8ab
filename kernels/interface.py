"""THE surface event: what a surface does to a ray, decided in one place.

Every integrator (Whitted, light tracing, the optics bench's single rays, path tracing)
calls :func:`surface_event` at a hit and follows the branches it returns; no other kernel
decides what a surface does, so the physics checks of ``spectral.trace_path`` test what the
images show. It is pbrt-v4's BSDF-sample step in this renderer's terms (Whitted 1980,
eq. (11): the Kr and Kt terms):

- **mirror** (Kr): reflectance × Kr, times the conductor Fresnel term for a metal;
- **Fresnel reflection** (Kt · R): the exact unpolarised reflectance R per wavelength when the
  scene and the material split at glass, else no reflected share;
- **transmission** (Kt · (1 − R)): Snell's law, eq. (10), into the medium beyond (a closed
  solid pushes its medium on entry and removes it on exit; an open surface changes none);
  a frosted material samples its lobe around the ideal direction. At the first dispersive
  refraction the companion wavelengths end (``terminates``), as pbrt-v4 does.
- **total internal reflection**: never a NaN. With the Fresnel split, R = 1 and the Fresnel
  branch carries the whole Kt share; without it, the transmitted share is turned back along
  the mirror direction into the same medium. The mirror share (Kr) stays as it is.

Weights are the branches' throughputs: the incoming throughput ``thr`` times each factor,
multiplied in one fixed order, so an integrator that passes ``thr = 1`` gets the factors
themselves. An integrator that follows one branch (the light tracer, the path tracer) picks
it with :func:`follow_event`, in proportion to those factors.
"""

import warp as wp

from kernels.codes import EVENT_ABSORB, EVENT_REFLECT, EVENT_SPLIT, EVENT_TIR, N_HERO
from kernels.optics import fresnel4, is_dispersive, reflect_dir, refract_dir
from kernels.rng import STREAM_LOBE, event_rand
from kernels.sampling import power_lobe
from kernels.ray_query import Hit, spawn_point
from kernels.scene_query import (incident_normals, material_ior4, media_beyond, medium_top,
                                 mirror_reflectance4)
from kernels.spectra import Wavelengths, terminate_secondary, with_terminated
from kernels.structs import MaterialK, SceneK


BRANCH_REFLECTED = wp.constant(1)   # what choose_branch picks (0: absorbed)
BRANCH_TRANSMITTED = wp.constant(2)


@wp.struct
class SurfaceEvent:
    kind: int            # EVENT_ABSORB, EVENT_REFLECT (opaque mirror), EVENT_TIR, EVENT_SPLIT
    ng: wp.vec3          # geometric normal, turned to the incident side
    ns: wp.vec3          # shading normal, turned to the incident side
    front: int           # 1 if the ray arrived on the outward side
    cos_i: float         # cosine of incidence against ns
    n_i: wp.vec4         # n(λ) on the incident side
    n_t: wp.vec4         # n(λ) beyond (= n_i for an opaque or open surface)
    fresnel: wp.vec4     # R(λ): 1 under TIR, 0 without a Fresnel split
    r_o: wp.vec3         # reflected branches: origin and direction (same medium)
    r_d: wp.vec3
    w_mirror: wp.vec4    # thr · Kr · reflectance (· conductor Fresnel)
    w_fresnel: wp.vec4   # thr · R · Kt
    t_o: wp.vec3         # transmitted branch: origin, direction, media beyond
    t_d: wp.vec3
    w_trans: wp.vec4     # thr · (1 − R) · Kt, before any termination
    t_media: wp.vec4i
    t_count: int
    terminates: int      # 1: the transmitted branch keeps only the hero (terminate_secondary)
    sheet: int           # 1: a polariser sheet, whose one branch a photon always takes


@wp.func
def frost_lobe(t: wp.vec3, frost: float, u1: float, u2: float) -> wp.vec3:
    """Diffuse (frosted, milky) refraction: a cosine-power lobe around the ideal direction
    t with exponent 2/frost² (frost ≈ the lobe's angular width in radians)."""
    return power_lobe(t, 2.0 / (frost * frost), u1, u2)


@wp.func
def mirror_direction(d: wp.vec3, ng: wp.vec3, ns: wp.vec3) -> wp.vec3:
    """Reflection about the shading normal, or about ng where that would go below the
    surface (a smooth mesh's interpolated normal can tilt past the ray)."""
    r = reflect_dir(d, ns)
    if wp.dot(r, ng) <= 0.0:
        r = reflect_dir(d, ng)
    return r


@wp.func
def reflected_part(sc: SceneK, hit: Hit, d: wp.vec3, media: wp.vec4i, count: int,
                   wl: Wavelengths, thr: wp.vec4) -> SurfaceEvent:
    """The event as far as an opaque surface goes: normals, indices, the mirror branch."""
    ev = SurfaceEvent()
    m = sc.materials[hit.material]
    ng, ns, front = incident_normals(hit, d)
    cos_i = wp.clamp(wp.dot(-d, ns), 0.0, 1.0)
    n_i = material_ior4(sc, medium_top(media, count), wl.lam)
    ev.ng = ng
    ev.ns = ns
    ev.front = int(front)
    ev.cos_i = cos_i
    ev.n_i = n_i
    ev.n_t = n_i
    ev.fresnel = wp.vec4(0.0)
    ev.r_o = spawn_point(hit.p, hit.err, ng)
    ev.r_d = mirror_direction(d, ng, ns)
    ev.w_mirror = wp.vec4(0.0)
    ev.w_fresnel = wp.vec4(0.0)
    ev.w_trans = wp.vec4(0.0)
    ev.t_o = ev.r_o
    ev.t_d = ev.r_d
    ev.t_media = media
    ev.t_count = count
    ev.terminates = 0
    ev.sheet = 0
    ev.kind = EVENT_ABSORB
    if m.kr > 0.0:
        ev.w_mirror = wp.cw_mul(thr, mirror_reflectance4(sc, m, cos_i, n_i, wl.lam))
        ev.kind = EVENT_REFLECT
    return ev


@wp.func
def frosted(sc: SceneK, m: MaterialK, ev: SurfaceEvent, t_dir: wp.vec3, seed: int, pixel: int,
            sample: int, branch: int) -> wp.vec3:
    """A sample of the frosted lobe around ``t_dir`` (STREAM_LOBE numbers), kept only if it
    leaves on the far side."""
    u1 = event_rand(seed, pixel, sample, STREAM_LOBE, branch, 0)
    u2 = event_rand(seed, pixel, sample, STREAM_LOBE, branch, 1)
    t2 = frost_lobe(t_dir, m.frost, u1, u2)
    if wp.dot(t2, ev.ng) < 0.0:
        return t2
    return t_dir


@wp.func
def surface_event(sc: SceneK, hit: Hit, d: wp.vec3, media: wp.vec4i, count: int,
                  wl: Wavelengths, thr: wp.vec4, seed: int, pixel: int, sample: int,
                  branch: int, lobes: int) -> SurfaceEvent:
    """The branches leaving ``hit`` for a ray along ``d`` with throughput ``thr``, inside
    ``media`` (``count`` entries, innermost last), carrying ``wl``.

    ``(seed, pixel, sample, branch)`` are the ray's random-number coordinates (STREAM_LOBE
    of :mod:`kernels.rng`); ``lobes = 0`` follows a frosted lobe's ideal direction instead
    of sampling it (the optics bench).
    """
    ev = reflected_part(sc, hit, d, media, count, wl, thr)
    m = sc.materials[hit.material]
    if m.kt <= 0.0:  # opaque: a mirror reflects, anything else ends the ray here
        return ev
    if m.polariser != 0:  # a thin polariser sheet: Kt/2 of unpolarised light goes straight on
        ev.kind = EVENT_SPLIT
        ev.sheet = 1
        ev.w_trans = thr * (0.5 * m.kt)
        ev.t_o = spawn_point(hit.p, hit.err, -ev.ng)
        ev.t_d = d
        return ev
    n_t, media_t, count_t = media_beyond(sc, hit, ev.front != 0, media, count, wl.lam)
    ev.n_t = n_t
    eta = wp.cw_div(n_t, ev.n_i)
    R = wp.vec4(0.0)
    fres = sc.fresnel_split != 0 and m.fresnel != 0
    if fres:
        R = fresnel4(ev.cos_i, eta)
        ev.w_fresnel = wp.cw_mul(thr, R) * m.kt
    ev.fresnel = R
    if wl.terminated == 0 and is_dispersive(eta) != 0:
        ev.terminates = 1
    ok, t_dir = refract_dir(d, ev.ns, eta[0])
    if not ok:
        ev.kind = EVENT_TIR
        ev.fresnel = wp.vec4(1.0)
        if fres:  # the Fresnel branch carries Kt; nothing is transmitted
            ev.terminates = 0
        else:  # the Kt share turns back: mirror direction, same medium
            ev.w_trans = wp.cw_mul(thr, wp.vec4(1.0) - R) * m.kt
        return ev
    ev.kind = EVENT_SPLIT
    ev.w_trans = wp.cw_mul(thr, wp.vec4(1.0) - R) * m.kt
    ev.t_o = spawn_point(hit.p, hit.err, -ev.ng)
    ev.t_d = t_dir
    ev.t_media = media_t
    ev.t_count = count_t
    if m.frost > 0.0 and lobes != 0:
        ev.t_d = frosted(sc, m, ev, t_dir, seed, pixel, sample, branch)
    return ev


@wp.func
def choose_branch(ev: SurfaceEvent, wl: Wavelengths, u: float):
    """Which of the event's branches a photon takes (BRANCH_REFLECTED: mirror or Fresnel
    reflection, same direction; BRANCH_TRANSMITTED; 0 absorbed), with the probability of its
    factor averaged over the wavelengths carried; and that probability."""
    if ev.sheet != 0:   # one branch: always taken, its factor in the weight (no variance)
        return BRANCH_TRANSMITTED, 1.0
    nw = float(N_HERO)
    if wl.terminated != 0:
        nw = 1.0
    p_mirror = ev.w_mirror
    p_fres = ev.w_fresnel
    p_trans = ev.w_trans
    q_m = (p_mirror[0] + p_mirror[1] + p_mirror[2] + p_mirror[3]) / nw
    q_f = (p_fres[0] + p_fres[1] + p_fres[2] + p_fres[3]) / nw
    q_t = (p_trans[0] + p_trans[1] + p_trans[2] + p_trans[3]) / nw
    if u < q_m + q_f:
        return BRANCH_REFLECTED, q_m + q_f
    if u < q_m + q_f + q_t:
        return BRANCH_TRANSMITTED, q_t
    return 0, 1.0


@wp.func
def follow_event(ev: SurfaceEvent, w: wp.vec4, wl: Wavelengths, media: wp.vec4i, mc: int,
                 u: float):
    """The branch :func:`choose_branch` picks; each wavelength's weight is corrected by its
    own factor over the averaged probability, so every wavelength stays unbiased.
    (which, probability, origin, direction, weight, media, count, wavelengths)."""
    which, q = choose_branch(ev, wl, u)
    if which == BRANCH_REFLECTED:  # mirror or Fresnel reflection: same medium
        return which, q, ev.r_o, ev.r_d, wp.cw_mul(w, ev.w_mirror + ev.w_fresnel) / q, media, \
            mc, wl
    if which == BRANCH_TRANSMITTED:
        wt = wp.cw_mul(w, ev.w_trans) / q
        wl_t = wl
        if ev.terminates != 0:
            wt = terminate_secondary(wt)
            wl_t = with_terminated(wl, 1)
        return which, q, ev.t_o, ev.t_d, wt, ev.t_media, ev.t_count, wl_t
    return which, q, ev.r_o, ev.r_d, w, media, mc, wl
