"""Progressive photon mapping (integrator ``sppm``): the paths no other integrator finds.

A point light seen through glass after a diffuse bounce (an S D S path: a prism's spectrum
in a mirror, a lens's focus through a glass block) can be found neither from the eye (no
path from the eye reaches a point) nor from the light (no path from the light reaches a
pinhole). Photon mapping joins the two halves by density estimation: a camera path
through the specular events reaches a *visible point* on a smooth surface, photons from the
lights land near it, and each photon within the gather radius r adds
β·f·Φ / (π r²) to the visible point's pixel (Hachisuka and Jensen 2009).

Each pass is independent of the others (probabilistic progressive photon mapping, Knaus
and Zwicker 2011): pass i gathers with the radius r_i, where r_i² = r_1²·Π_{k<i} (k + α)/(k + 1)
and α = 2/3, so the mean over passes converges while each pass is a plain unit of work (any
order, any thread, bit-identical). All the camera paths and photons of a pass carry the same
four wavelengths (a hero and three companions, drawn per pass), so a photon's flux and a
visible point's throughput are known at the same wavelengths (pbrt-v4 does the same).

What each half counts (every path once): the camera pass adds the emission seen along its
specular chain and, at the visible point, the direct light of every light (next-event
estimation); photons add everything that reached the visible point after at least one
event (light → any events → visible point). Photons leave only from lights: an emissive
material or the background lights diffuse surfaces in ``path``, not here.
"""

import warp as wp

from kernels.bsdf import smooth_f
from kernels.camera import camera_sample, pixel_rotations
from kernels.codes import CAMERA_ORTHOGRAPHIC, N_HERO
from kernels.interface import surface_event
from kernels.light_trace import PHOTONS_PER_THREAD, choose_light, emit_photon
from kernels.path_trace import (direct_light, emitted, next_hit, russian_roulette, scatter,
                                surface_albedos)
from kernels.rng import STREAM_BSDF, STREAM_EMIT, STREAM_RR, event_rand
from kernels.scene_query import max4
from kernels.spectra import (Wavelengths, carried_unit, make_wavelengths, radiance_to_xyz,
                             spectrum4)
from kernels.structs import CameraK, SceneK

wp.set_module_options({"enable_backward": False})  # no gradients of a render

PHOTON_SLOT = wp.constant(-2)   # the sample slot of an sppm photon's events (kernels.rng)
SAME_SURFACE = wp.constant(0.7)  # least cosine between a photon's and a visible point's normal


@wp.struct
class VisiblePoint:
    p: wp.vec3
    ng: wp.vec3          # normals turned towards the camera path
    ns: wp.vec3
    wo: wp.vec3          # back along the camera path
    beta: wp.vec4        # the camera path's throughput at the pass's wavelengths
    colour: wp.vec4      # C(λ) at the point
    material: int
    terminated: int      # 1: the camera path carries the hero alone
    radius: float        # the gather radius; 0: the pixel has no visible point this pass


@wp.func
def footprint(cam: CameraK, dist: float) -> float:
    """The width of one pixel at distance ``dist`` along the camera path."""
    if cam.kind == CAMERA_ORTHOGRAPHIC:
        return 2.0 * cam.half_height / float(cam.height)
    return dist * 2.0 * cam.tan_half_fov / float(cam.height)


@wp.func
def camera_path(sc: SceneK, cam: CameraK, o0: wp.vec3, d0: wp.vec3, wl0: Wavelengths,
                pixel: int, sample: int, radius_px: float):
    """Follow a camera ray through the specular events to its visible point: (radiance
    seen along the way and the point's direct light, the rays cast, the visible point)."""
    o = o0
    d = d0
    wl = wl0
    thr = wp.vec4(1.0)
    media = sc.cam_media
    count = sc.cam_media_count
    L = wp.vec4(0.0)
    rays = int(0)
    plen = float(0.0)
    vp = VisiblePoint()
    vp.radius = 0.0
    vp.p = o0
    for bounce in range(sc.max_depth + 1):
        hit, thr, seen = next_hit(sc, o, d, media, count, thr, wl.lam)
        rays += 1
        if hit.found == 0:
            L += seen
            break
        plen += hit.t
        branch = bounce + 1
        ev = surface_event(sc, hit, d, media, count, wl, carried_unit(wl), sc.seed, pixel,
                           sample, branch, 1)
        L += wp.cw_mul(thr, emitted(sc, hit, ev.ng, ev.front != 0, d, wl.lam, 0.0))
        m, C, q, q_smooth, q_total = surface_albedos(sc, hit, ev, wl)
        if q_total <= 0.0:
            break
        p_smooth = q_smooth / q_total
        if event_rand(sc.seed, pixel, sample, STREAM_BSDF, branch, 0) < p_smooth:
            beta = thr / p_smooth        # the smooth part, chosen with probability p_smooth
            Ld, r = direct_light(sc, m, C, q, 0.0, hit, ev.ng, ev.ns, -d, wl.lam, plen,
                                 pixel, sample, branch)
            L += wp.cw_mul(beta, Ld)
            rays += r
            vp.p = hit.p
            vp.ng = ev.ng
            vp.ns = ev.ns
            vp.wo = -d
            vp.beta = beta
            vp.colour = C
            vp.material = hit.material
            vp.terminated = wl.terminated
            vp.radius = radius_px * footprint(cam, plen)
            break
        # the same number picks a delta branch inside scatter (it is >= p_smooth there)
        alive, o, d, thr, media, count, wl, _pdf = scatter(
            sc, ev, m, C, q, p_smooth, q_total, hit, d, thr, wl, media, count, pixel,
            sample, branch)
        if alive == 0:
            break
    return L, rays, vp


@wp.kernel
def sppm_camera(sc: SceneK, cam: CameraK, sample: int, lam: wp.vec4, pdf: wp.vec4,
                radius_px: float, vps: wp.array(dtype=VisiblePoint),
                points: wp.array(dtype=wp.vec3), out_xyz: wp.array(dtype=wp.vec3),
                out_rays: wp.array(dtype=int)):
    """Pass ``sample`` for every pixel (a thread a pixel): the XYZ of what the camera path
    finds itself, and its visible point."""
    pixel = wp.tid()
    px = pixel % cam.width
    py = pixel / cam.width
    rot1, rot2, rotl = pixel_rotations(sc.seed, pixel)
    o, d, wl_own = camera_sample(cam, sc.seed, px, py, pixel, sample, rot1, rot2, rotl)
    wl = make_wavelengths(lam, pdf)      # the pass's wavelengths, shared with its photons
    L, rays, vp = camera_path(sc, cam, o, d, wl, pixel, sample, radius_px)
    vps[pixel] = vp
    points[pixel] = vp.p
    out_xyz[pixel] = radiance_to_xyz(sc.cmf, wl, L, sc.cmf_norm)
    out_rays[pixel] = rays


@wp.func
def gather(sc: SceneK, vps: wp.array(dtype=VisiblePoint), grid: wp.uint64, r_max: float,
           p: wp.vec3, ng: wp.vec3, d: wp.vec3, w: wp.vec4, wl: Wavelengths,
           film: wp.array(dtype=wp.vec3)):
    """A photon of flux ``w`` arriving along ``d`` at p: β·f·Φ/(π r²) to the pixel of every
    visible point on the same surface within its radius."""
    query = wp.hash_grid_query(grid, p, r_max)
    j = int(0)
    while wp.hash_grid_query_next(query, j):
        vp = vps[j]
        r = wp.min(vp.radius, r_max)
        to = vp.p - p
        if r <= 0.0 or wp.dot(to, to) > r * r or wp.dot(vp.ng, ng) < SAME_SURFACE:
            continue
        f = smooth_f(sc.materials[vp.material], vp.colour, vp.ns, -d, vp.wo)
        c = wp.cw_mul(vp.beta, wp.cw_mul(f, w)) / (wp.pi * r * r)
        if vp.terminated != 0 and wl.terminated != 0:
            c = c / float(N_HERO)       # each side carries the hero's N_HERO-fold weight
        wp.atomic_add(film, j, radiance_to_xyz(sc.cmf, wl, c, sc.cmf_norm))


@wp.func
def sppm_emit(sc: SceneK, k: int, n_total: int, lam: wp.vec4):
    """Photon k of the pass's n_total from a light chosen by power: whether there is one,
    its origin, direction and weights."""
    li, p_light = choose_light(sc, event_rand(sc.seed, k, PHOTON_SLOT, STREAM_EMIT, 0, 0))
    L = sc.lights[li]
    o, d, g = emit_photon(L, event_rand(sc.seed, k, PHOTON_SLOT, STREAM_EMIT, 0, 1),
                          event_rand(sc.seed, k, PHOTON_SLOT, STREAM_EMIT, 0, 2),
                          event_rand(sc.seed, k, PHOTON_SLOT, STREAM_EMIT, 0, 3),
                          event_rand(sc.seed, k, PHOTON_SLOT, STREAM_EMIT, 0, 4),
                          float(sc.geo.unit_roundoff))
    w = spectrum4(sc.spectra, L.spectrum, lam) * (g * L.scale / (p_light * float(n_total)))
    return p_light > 0.0, o, d, w


@wp.func
def sppm_photon_range(sc: SceneK, k0: int, k1: int, n_total: int, lam: wp.vec4, pdf: wp.vec4,
                      grid: wp.uint64, r_max: float, vps: wp.array(dtype=VisiblePoint),
                      film: wp.array(dtype=wp.vec3)) -> int:
    """Photons [k0, k1) of the pass's n_total, each through every event (smooth lobes too),
    gathered at the visible points after its first event; the rays cast. The photon loop is
    in here (as :func:`kernels.light_trace.trace_photon_range`): the scene struct is copied
    once per batch."""
    rays = int(0)
    for k in range(k0, k1):
        ok, o, d, w = sppm_emit(sc, k, n_total, lam)
        if not ok:
            continue
        wl = make_wavelengths(lam, pdf)
        w_start = max4(w)
        media = wp.vec4i(-1, -1, -1, -1)
        count = int(0)
        for depth in range(sc.max_depth + 1):
            hit, w, _escaped = next_hit(sc, o, d, media, count, w, wl.lam)
            rays += 1
            if hit.found == 0 or hit.light >= 0:
                break
            branch = depth + 1
            ev = surface_event(sc, hit, d, media, count, wl, carried_unit(wl), sc.seed, k,
                               PHOTON_SLOT, branch, 1)
            m, C, q, q_smooth, q_total = surface_albedos(sc, hit, ev, wl)
            if q_smooth > 0.0 and depth > 0:
                gather(sc, vps, grid, r_max, hit.p, ev.ng, d, w, wl, film)
            if q_total <= 0.0:
                break
            alive, o, d, w, media, count, wl, _pdf = scatter(
                sc, ev, m, C, q, q_smooth / q_total, q_total, hit, d, w, wl, media, count, k,
                PHOTON_SLOT, branch)
            if alive == 0:
                break
            if depth >= 3:
                p_rr = russian_roulette(w / wp.max(w_start, 1.0e-30), wl.terminated,
                                        event_rand(sc.seed, k, PHOTON_SLOT, STREAM_RR, branch, 0))
                if p_rr <= 0.0:
                    break
                w = w / p_rr
    return rays


@wp.kernel
def sppm_photons(sc: SceneK, first: int, last: int, n_total: int, lam: wp.vec4, pdf: wp.vec4,
                 grid: wp.uint64, r_max: float, vps: wp.array(dtype=VisiblePoint),
                 film: wp.array(dtype=wp.vec3), out_rays: wp.array(dtype=int)):
    """Photons [first, last) of the pass, PHOTONS_PER_THREAD consecutive ones per thread (as
    :func:`kernels.light_trace.trace_photons`: the thread's set-up copies the scene struct
    once per batch)."""
    tid = wp.tid()
    k0 = first + tid * PHOTONS_PER_THREAD
    out_rays[tid] = sppm_photon_range(sc, k0, wp.min(k0 + PHOTONS_PER_THREAD, last), n_total,
                                      lam, pdf, grid, r_max, vps, film)
