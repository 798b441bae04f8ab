"""Unidirectional spectral path tracing (Kajiya 1986) on the one surface event.

Whitted's restrictions 4 and 6 are lifted: a diffuse surface is lit by every other surface,
not only by the lights, and no ambient term stands in for that light. A camera sample
follows one path; at each vertex

1. emission seen along the path is added; an area light's is weighted against the direct
   light estimate of the vertex before (multiple importance sampling, power heuristic;
   Veach and Guibas 1995);
2. the direct light of every light is estimated (next-event estimation: point, spot,
   directional, beam, and one point of each area light) through the smooth BSDF of
   :mod:`kernels.bsdf`;
3. one event continues the path: a smooth lobe, or one of the branches of
   :func:`kernels.interface.surface_event` (mirror, Fresnel reflection, transmission,
   frosted transmission), chosen in proportion to their albedos averaged over the
   wavelengths carried, each wavelength weighted by its own value over that average;
4. after ``RR_START`` bounces, Russian roulette on the throughput.

Depth: the vertex after ``max_depth`` scatterings gets direct light and its successor's
emission, as Whitted's tree gets direct light at its depth limit; so ``max_depth = 0`` is
direct lighting alone, and Mitsuba 3's ``max_depth`` is ours + 2.

Point, spot, directional and beam lights are deltas: only next-event estimation reaches
them, so light they send through glass (a caustic) is left to the light tracer
(integrator ``path+light``). Four wavelengths ride each path (Wilkie et al. 2014); the first
dispersive refraction keeps only the hero.
"""

import warp as wp

from kernels.bsdf import lobe_albedos, mean_carried, sample_smooth, smooth_f, smooth_pdf
from kernels.camera import camera_sample, pixel_rotations, thread_pixels, tile_pixel
from kernels.codes import LIGHT_BEAM, LIGHT_RECT, LIGHT_SPHERE
from kernels.interface import SurfaceEvent, follow_event, surface_event
from kernels.lights import area_light_pdf, beam_irradiance, sample_light_at
from kernels.rng import STREAM_BSDF, STREAM_LIGHT, STREAM_RR, event_rand, light_index
from kernels.ray_query import Hit, intersect_scene, spawn_point
from kernels.scene_query import (absorption4, background, max4, medium_top, shadow_transmittance,
                                 surface_colour)
from kernels.spectra import Wavelengths, carried_unit, radiance_to_xyz, spectrum4
from kernels.structs import CameraK, MaterialK, SceneK

wp.set_module_options({"enable_backward": False})  # no gradients of a render

RR_START = wp.constant(3)     # bounces before Russian roulette may end a path
RR_MIN = wp.constant(0.05)    # the least probability of going on


@wp.func
def power_heuristic(a: float, b: float) -> float:
    """Veach's power heuristic (β = 2): the weight of the strategy of density a."""
    a2 = a * a
    return a2 / (a2 + b * b)


@wp.func
def light_at(sc: SceneK, li: int, p: wp.vec3, eye_dist: float, pixel: int, sample: int,
             branch: int, lam: wp.vec4):
    """One sample of light ``li`` from p: (l, dist, I(λ), pdf) as
    :func:`kernels.lights.sample_light_at`; a beam lights the points inside it."""
    L = sc.lights[li]
    if L.kind == LIGHT_BEAM:
        l, dist, E = beam_irradiance(sc, L, p, lam)
        return l, dist, E, 0.0
    st = wp.vec2(0.5, 0.5)
    if L.kind == LIGHT_RECT or L.kind == LIGHT_SPHERE:
        st = wp.vec2(event_rand(sc.seed, pixel, sample, STREAM_LIGHT, branch,
                                light_index(li, 0, 0)),
                     event_rand(sc.seed, pixel, sample, STREAM_LIGHT, branch,
                                light_index(li, 0, 1)))
    return sample_light_at(sc, L, p, eye_dist, st, 1, lam)


@wp.func
def direct_light(sc: SceneK, m: MaterialK, C: wp.vec4, q: wp.vec3, p_smooth: float,
                 hit: Hit, ng: wp.vec3, ns: wp.vec3, wo: wp.vec3, lam: wp.vec4,
                 eye_dist: float, pixel: int, sample: int, branch: int):
    """Next-event estimate of the light reflected towards wo by the smooth BSDF, per unit
    throughput, and the shadow rays cast. An area light's sample is weighted against the
    BSDF sampling that chooses the smooth lobes with probability ``p_smooth``."""
    out = wp.vec4(0.0)
    rays = int(0)
    origin = spawn_point(hit.p, hit.err, ng)
    for li in range(sc.n_lights):
        l, dist, I, pdf = light_at(sc, li, hit.p, eye_dist, pixel, sample, branch, lam)
        if max4(I) <= 0.0 or wp.dot(l, ng) <= 0.0:
            continue
        f = smooth_f(m, C, ns, l, wo)
        if max4(f) <= 0.0:
            continue
        rays += 1
        T = shadow_transmittance(sc, origin, l, dist * (1.0 - 1.0e-5))
        if T <= 0.0:
            continue
        w = float(1.0)
        if pdf > 0.0:
            w = power_heuristic(pdf, p_smooth * smooth_pdf(m, q, ns, l, wo))
        out += wp.cw_mul(I, f) * (wp.dot(ns, l) * T * w)
    return out, rays


@wp.func
def emitted(sc: SceneK, hit: Hit, ng: wp.vec3, front: bool, d: wp.vec3, lam: wp.vec4,
            pdf_prev: float) -> wp.vec4:
    """Radiance emitted towards the path at ``hit``; an area light's weighted against the
    next-event estimate of the vertex before when a smooth lobe (density ``pdf_prev``)
    found it (``pdf_prev = 0``: the camera or a delta branch did, weight 1)."""
    m = sc.materials[hit.material]
    if m.emit < 0 or (hit.light >= 0 and not front):
        return wp.vec4(0.0)
    Le = spectrum4(sc.spectra, m.emit, lam) * m.emit_scale
    if hit.light >= 0 and pdf_prev > 0.0:
        pl = area_light_pdf(sc.lights[hit.light], hit.p - d * hit.t, wp.dot(-d, ng), hit.t)
        Le = Le * power_heuristic(pdf_prev, pl)
    return Le


@wp.func
def delta_share(ev: SurfaceEvent, terminated: int) -> float:
    """The albedo of the event's branches (mirror, Fresnel reflection, transmission)
    averaged over the carried wavelengths; a polariser sheet's transmission alone."""
    if ev.sheet != 0:
        return mean_carried(ev.w_trans, terminated)
    return mean_carried(ev.w_mirror + ev.w_fresnel + ev.w_trans, terminated)


@wp.func
def next_hit(sc: SceneK, o: wp.vec3, d: wp.vec3, media: wp.vec4i, count: int, thr: wp.vec4,
             lam: wp.vec4):
    """The next hit along a path and the throughput after the medium crossed to it (Beer),
    or, for a ray that escapes, the background it sees (none from inside an absorbing
    medium, which never ends)."""
    hit = intersect_scene(sc.geo, o, d, 1.0e30)
    cur = medium_top(media, count)
    if hit.found == 0:
        if cur < 0 or sc.materials[cur].absorb < 0:
            return hit, thr, wp.cw_mul(thr, background(sc, d, lam))
        return hit, thr, wp.vec4(0.0)
    return hit, wp.cw_mul(thr, absorption4(sc, cur, lam, hit.t)), wp.vec4(0.0)


@wp.func
def surface_albedos(sc: SceneK, hit: Hit, ev: SurfaceEvent, wl: Wavelengths):
    """The material at ``hit``, its colour C(λ), the smooth lobes' albedos and their sum,
    and the total with the event's branches: what a path's next event is chosen by."""
    m = sc.materials[hit.material]
    C = surface_colour(sc, m, hit.uv, wl.lam)
    q = lobe_albedos(m, C, wl.terminated)
    q_smooth = q[0] + q[1] + q[2]
    return m, C, q, q_smooth, q_smooth + delta_share(ev, wl.terminated)


@wp.func
def russian_roulette(thr: wp.vec4, terminated: int, u: float) -> float:
    """The factor a surviving path's throughput is divided by, 0 for a path that ends:
    it goes on with probability its throughput (a hero alone carries its companions'
    weight, N_HERO times its own), at least RR_MIN."""
    t = max4(thr)
    if terminated != 0:
        t = t * 0.25
    p = wp.clamp(t, RR_MIN, 1.0)
    if u >= p:
        return 0.0
    return p


@wp.func
def scatter(sc: SceneK, ev: SurfaceEvent, m: MaterialK, C: wp.vec4, q: wp.vec3,
            p_smooth: float, q_total: float, hit: Hit, d: wp.vec3, thr: wp.vec4,
            wl: Wavelengths, media: wp.vec4i, count: int, pixel: int, sample: int,
            branch: int):
    """One event continues the path: a smooth lobe with probability ``p_smooth``, else a
    branch of the surface event, each with probability its albedo over ``q_total``.
    (alive, origin, direction, throughput, media, count, wavelengths, the density of a
    smooth sample for MIS or 0 after a delta branch)."""
    u = event_rand(sc.seed, pixel, sample, STREAM_BSDF, branch, 0)
    if u < p_smooth:
        wo = -d
        wi = sample_smooth(m, q, ev.ns, wo, u / p_smooth,
                           event_rand(sc.seed, pixel, sample, STREAM_BSDF, branch, 1),
                           event_rand(sc.seed, pixel, sample, STREAM_BSDF, branch, 2))
        pdf = p_smooth * smooth_pdf(m, q, ev.ns, wi, wo)
        if wp.dot(wi, ev.ng) <= 0.0 or pdf <= 0.0:
            return 0, hit.p, d, thr, media, count, wl, 0.0
        thr_s = wp.cw_mul(thr, smooth_f(m, C, ev.ns, wi, wo)) * (wp.dot(ev.ns, wi) / pdf)
        return 1, spawn_point(hit.p, hit.err, ev.ng), wi, thr_s, media, count, wl, pdf
    # branch i with probability q_i / q_total: follow_event divides by q_i, so the
    # throughput it is given carries q_total (a sheet's q is 1: its one branch is q_delta)
    q_delta = q_total * (1.0 - p_smooth)
    scale = q_total
    if ev.sheet != 0:
        scale = scale / q_delta
    ud = (u - p_smooth) / (1.0 - p_smooth) * q_delta
    which, qb, o, dn, thr_d, media_d, count_d, wl_d = follow_event(ev, thr * scale, wl,
                                                                   media, count, ud)
    return int(which != 0), o, dn, thr_d, media_d, count_d, wl_d, 0.0


@wp.func
def trace_camera_paths(sc: SceneK, cam: CameraK, px: int, py: int, pixel: int, s0: int,
                       s1: int):
    """XYZ sum of the pixel's camera samples [s0, s1) (one path each, at four wavelengths),
    and the rays cast. The sample loop is in here, not in the kernel, so that this function,
    which the compiler keeps out of line, takes the scene struct by value once per pixel
    and pass rather than once per sample."""
    rot1, rot2, rotl = pixel_rotations(sc.seed, pixel)
    acc = wp.vec3(0.0)
    rays = int(0)
    for sample in range(s0, s1):
        o, d, wl0 = camera_sample(cam, sc.seed, px, py, pixel, sample, rot1, rot2, rotl)
        wl = wl0                    # the path's own: dispersion may drop the companions
        thr = wp.vec4(1.0)
        media = sc.cam_media
        count = sc.cam_media_count
        L = wp.vec4(0.0)
        pdf_prev = float(0.0)
        plen = float(0.0)
        for bounce in range(sc.max_depth + 2):
            hit, thr, seen = next_hit(sc, o, d, media, count, thr, wl.lam)
            rays += 1
            if hit.found == 0:
                L += seen
                break
            plen += hit.t
            branch = bounce + 1
            ev = surface_event(sc, hit, d, media, count, wl, carried_unit(wl), sc.seed, pixel,
                               sample, branch, 1)
            L += wp.cw_mul(thr, emitted(sc, hit, ev.ng, ev.front != 0, d, wl.lam, pdf_prev))
            if bounce > sc.max_depth:
                break
            m, C, q, q_smooth, q_total = surface_albedos(sc, hit, ev, wl)
            if q_total <= 0.0:
                break
            p_smooth = q_smooth / q_total
            if q_smooth > 0.0:
                Ld, r = direct_light(sc, m, C, q, p_smooth, hit, ev.ng, ev.ns, -d, wl.lam,
                                     plen, pixel, sample, branch)
                L += wp.cw_mul(thr, Ld)
                rays += r
            alive, o, d, thr, media, count, wl, pdf_prev = scatter(
                sc, ev, m, C, q, p_smooth, q_total, hit, d, thr, wl, media, count, pixel,
                sample, branch)
            if alive == 0:
                break
            if bounce >= RR_START:
                p_rr = russian_roulette(
                    thr, wl.terminated, event_rand(sc.seed, pixel, sample, STREAM_RR, branch, 0))
                if p_rr <= 0.0:
                    break
                thr = thr / p_rr
        acc += radiance_to_xyz(sc.cmf, wl0, L, sc.cmf_norm)
    return acc, rays


@wp.kernel
def render_path(sc: SceneK, cam: CameraK, x0: int, y0: int, tile_w: int, n_px: int,
                per_thread: int, s0: int, s1: int, out_xyz: wp.array(dtype=wp.vec3),
                out_rays: wp.array(dtype=int)):
    """XYZ sums over samples [s0, s1) of the n_px pixels of one tile, per_thread pixels a
    thread, the camera samples of the Whitted kernel (:func:`kernels.camera.camera_sample`)."""
    t0, t1 = thread_pixels(wp.tid(), per_thread, n_px)
    for tid in range(t0, t1):
        px, py, pixel = tile_pixel(cam, x0, y0, tile_w, tid)
        if pixel >= 0:
            acc, rays = trace_camera_paths(sc, cam, px, py, pixel, s0, s1)
            out_xyz[tid] = acc
            out_rays[tid] = rays
