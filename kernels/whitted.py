"""Backward (Whitted 1980) spectral ray tracing, eq. (11):

    I(λ) = Ka·Ia(λ)·C(λ) + Kd·Id(λ)·C(λ) + Ks·Is(λ) + Kr·Ir(λ) + Kt·It(λ)

Warp has no recursion, so the tree of reflected and transmitted rays is walked depth first
with an explicit fixed-size stack of (ray, throughput, depth, media) entries; a branch ends
at the depth limit, below the minimum contribution, or when the stack is full (restriction 7).
At glass the ray splits into a reflected and a refracted branch weighted by the exact Fresnel
reflectance (or by fixed Kr/Kt when the option is off); total internal reflection is the
reflected branch with weight 1, never a NaN.

Each camera sample carries four wavelengths (a hero and three companions). At the first
refraction through a dispersive interface the refracted branch keeps only the hero, its
weight multiplied by 4 (pbrt-v4's TerminateSecondary); reflected branches keep all four.
"""

import warp as wp

from kernels.camera import camera_sample, pixel_rotations, thread_pixels, tile_pixel
from kernels.codes import LIGHT_RECT, LIGHT_SPHERE, N_HERO, WHITTED_STACK
from kernels.interface import SurfaceEvent, surface_event
from kernels.polarisation import frame_for
from kernels.polarised import (BRANCH_TRANS, rows_through, scale_rows, unpolarised_rows,
                               weights_of)
from kernels.lights import light_samples, sample_light
from kernels.rng import STREAM_LIGHT, event_rand, light_index
from kernels.ray_query import Hit, intersect_scene, spawn_point
from kernels.scene_query import (absorption4, background, incident_normals, max4, medium_top,
                                 shadow_transmittance, surface_colour)
from kernels.shading import reflection_model, retro_lobe
from kernels.spectra import (Wavelengths, radiance_to_xyz, spectrum4, terminate_secondary,
                             with_terminated)
from kernels.structs import CameraK, MaterialK, SceneK

# No gradients are taken of a render: skip the adjoint kernels (shorter compiles).
wp.set_module_options({"enable_backward": False})

STACK = wp.constant(WHITTED_STACK)  # depth-first: see kernels.codes.WHITTED_STACK


@wp.func
def local_shading(sc: SceneK, m: MaterialK, p: wp.vec3, err: wp.vec3, ng: wp.vec3, ns: wp.vec3,
                  v: wp.vec3, C: wp.vec4, lam: wp.vec4, eye_dist: float, pixel: int,
                  sample: int, branch: int):
    """Ambient + direct light, eq. (4)/(5) per light with shadow rays; (I(λ), rays cast)."""
    L = wp.vec4(0.0)
    rays = int(0)
    if sc.ambient > 0.0 and m.ka > 0.0:
        L += wp.cw_mul(C, spectrum4(sc.spectra, sc.ambient_spec, lam)) * (sc.ambient * m.ka)
    if m.kd <= 0.0 and m.ks <= 0.0 and m.retro <= 0.0:
        return L, rays
    origin = spawn_point(p, err, ng)
    for li in range(sc.n_lights):
        light = sc.lights[li]
        for k in range(light_samples(light)):
            u1 = float(0.5)
            u2 = float(0.5)
            if light.kind == LIGHT_RECT or light.kind == LIGHT_SPHERE:  # only these sample
                u1 = event_rand(sc.seed, pixel, sample, STREAM_LIGHT, branch,
                                light_index(li, k, 0))
                u2 = event_rand(sc.seed, pixel, sample, STREAM_LIGHT, branch,
                                light_index(li, k, 1))
            l, dist, I = sample_light(sc, light, p, eye_dist, k, u1, u2, lam)
            if max4(I) <= 0.0 or wp.dot(l, ng) <= 0.0:
                continue
            rays += 1
            T = shadow_transmittance(sc, origin, l, dist * (1.0 - 1.0e-5))
            if T <= 0.0:
                continue
            rm = reflection_model(ns, l, v, m.kd, m.ks, m.p)
            spec = rm[1] + retro_lobe(m.retro, l, v, m.retro_p)
            L += wp.cw_mul(I, C * rm[0] + wp.vec4(spec)) * T
    return L, rays


@wp.func
def push_branch(n: int, so: wp.array(dtype=wp.vec3), sd: wp.array(dtype=wp.vec3),
                st: wp.array(dtype=wp.vec4), smed: wp.array(dtype=wp.vec4i),
                sint: wp.array(dtype=wp.vec3i), slen: wp.array(dtype=float), o: wp.vec3,
                d: wp.vec3, w: wp.vec4, media: wp.vec4i, state: wp.vec3i, plen: float,
                min_contrib: float) -> int:
    """Push a branch onto the stack if it still matters and fits; the new stack size."""
    if max4(w) <= min_contrib or n >= STACK:
        return n
    so[n] = o
    sd[n] = d
    st[n] = w
    smed[n] = media
    sint[n] = state
    slen[n] = plen
    return n + 1


@wp.func
def hit_radiance(sc: SceneK, hit: Hit, d: wp.vec3, lam: wp.vec4, plen: float, pixel: int,
                 sample: int, branch: int):
    """The local terms of eq. (11) at a hit, per unit throughput: the emitted spectrum and its
    scale (0 for a surface that does not emit towards the ray), ambient plus the direct
    light of eq. (4)/(5), and the shadow rays cast."""
    m = sc.materials[hit.material]
    ng, ns, front = incident_normals(hit, d)
    Le = wp.vec4(0.0)
    scale = float(0.0)
    if m.emit >= 0 and (hit.light < 0 or front):
        Le = spectrum4(sc.spectra, m.emit, lam)
        scale = m.emit_scale
    C = surface_colour(sc, m, hit.uv, lam)
    Ll, rays = local_shading(sc, m, hit.p, hit.err, ng, ns, -d, C, lam, plen, pixel, sample,
                             branch)
    return Le, scale, Ll, rays


@wp.func
def push_event(n: int, so: wp.array(dtype=wp.vec3), sd: wp.array(dtype=wp.vec3),
               st: wp.array(dtype=wp.vec4), smed: wp.array(dtype=wp.vec4i),
               sint: wp.array(dtype=wp.vec3i), slen: wp.array(dtype=float), ev: SurfaceEvent,
               media: wp.vec4i, state: wp.vec3i, plen: float, min_contrib: float) -> int:
    """Push the event's branches (mirror, Fresnel reflection, transmission, in that order);
    zero weights are never pushed, so an opaque surface adds its mirror at most."""
    n = push_branch(n, so, sd, st, smed, sint, slen, ev.r_o, ev.r_d, ev.w_mirror, media,
                    state, plen, min_contrib)
    n = push_branch(n, so, sd, st, smed, sint, slen, ev.r_o, ev.r_d, ev.w_fresnel, media,
                    state, plen, min_contrib)
    w_t = ev.w_trans
    single_t = state[2]
    if ev.terminates != 0:
        w_t = terminate_secondary(w_t)
        single_t = 1
    return push_branch(n, so, sd, st, smed, sint, slen, ev.t_o, ev.t_d, w_t, ev.t_media,
                       wp.vec3i(state[0], ev.t_count, single_t), plen, min_contrib)


@wp.func
def push_polarised(n: int, so: wp.array(dtype=wp.vec3), sd: wp.array(dtype=wp.vec3),
                   st: wp.array(dtype=wp.vec4), smed: wp.array(dtype=wp.vec4i),
                   sint: wp.array(dtype=wp.vec3i), slen: wp.array(dtype=float),
                   srow: wp.array(dtype=wp.mat44), sx: wp.array(dtype=wp.vec3),
                   sc: SceneK, ev: SurfaceEvent, material: int, d: wp.vec3, row: wp.mat44,
                   x: wp.vec3, wl: Wavelengths, media: wp.vec4i, state: wp.vec3i,
                   plen: float) -> int:
    """Polarised: each branch's measurement rows (one per wavelength) through its Mueller
    matrix; a branch's throughput for unpolarised light is its rows' first column."""
    for b in range(3):
        o = ev.r_o
        dn = ev.r_d
        med = media
        st_b = state
        if b == BRANCH_TRANS:
            o = ev.t_o
            dn = ev.t_d
            med = ev.t_media
            st_b = wp.vec3i(state[0], ev.t_count, state[2])
        rows, xb = rows_through(sc, ev, material, b, d, dn, row, x, wl)
        if b == BRANCH_TRANS and ev.terminates != 0:
            rows = wp.diag(wp.vec4(float(N_HERO), 0.0, 0.0, 0.0)) * rows
            st_b = wp.vec3i(st_b[0], st_b[1], 1)
        m = push_branch(n, so, sd, st, smed, sint, slen, o, dn, weights_of(rows), med, st_b,
                        plen, sc.min_contrib)
        if m > n:
            srow[n] = rows
            sx[n] = xb
        n = m
    return n


@wp.func
def camera_rows(cam: CameraK, d: wp.vec3):
    """What the camera measures of the light arriving along −d, one row per wavelength, in
    the returned frame: its intensity, or through a linear polariser (I + Q)/2 along the
    polariser's axis."""
    if cam.polariser != 0:
        r = wp.vec4(0.5, 0.5, 0.0, 0.0)
        return wp.matrix_from_rows(r, r, r, r), frame_for(-d, cam.pol_axis)
    return unpolarised_rows(wp.vec4(1.0)), frame_for(-d, cam.up)


@wp.func
def start_tree(so: wp.array(dtype=wp.vec3), sd: wp.array(dtype=wp.vec3),
               st: wp.array(dtype=wp.vec4), smed: wp.array(dtype=wp.vec4i),
               sint: wp.array(dtype=wp.vec3i), slen: wp.array(dtype=float),
               srow: wp.array(dtype=wp.mat44), sx: wp.array(dtype=wp.vec3), o: wp.vec3,
               d: wp.vec3, cam_row: wp.mat44, cam_x: wp.vec3, cam_media: wp.vec4i,
               cam_media_count: int) -> int:
    """The branch stack of a camera ray: its root alone (path length 0 from the eye)."""
    so[0] = o
    sd[0] = d
    st[0] = weights_of(cam_row)
    smed[0] = cam_media
    sint[0] = wp.vec3i(0, cam_media_count, 0)
    slen[0] = 0.0
    srow[0] = cam_row
    sx[0] = cam_x
    return 1


@wp.func
def trace_whitted(sc: SceneK, cam: CameraK, so: wp.array(dtype=wp.vec3),
                  sd: wp.array(dtype=wp.vec3), st: wp.array(dtype=wp.vec4),
                  smed: wp.array(dtype=wp.vec4i), sint: wp.array(dtype=wp.vec3i),
                  slen: wp.array(dtype=float), srow: wp.array(dtype=wp.mat44),
                  sx: wp.array(dtype=wp.vec3), px: int, py: int, pixel: int, s0: int,
                  s1: int):
    """XYZ sum of the pixel's camera samples [s0, s1) (each traced at four wavelengths), and
    the number of rays cast.

    The branch stack (origin, direction, throughput, media, (depth, media count, hero only),
    path length from the eye for eq. (5); polarised: the measurement rows and their frame)
    is a set of local arrays that :func:`whitted_pixels` allocates once for all its pixels:
    zeroing them for every sample would cost more than the rays, and for every pixel about
    300 ns a pass (``spectral bench stages``). The sample loop is in here, not in the
    kernel, so that this function, which the compiler keeps out of line, takes the scene
    struct by value once per pixel and pass rather than once per sample. What a surface does is
    :func:`kernels.interface.surface_event`; this loop adds the local terms of eq. (11) and
    pushes the branches it returns (mirror, Fresnel reflection, transmission).
    """
    rot1, rot2, rotl = pixel_rotations(sc.seed, pixel)
    acc = wp.vec3(0.0)
    rays = int(0)
    for sample in range(s0, s1):
        o0, d0, wl = camera_sample(cam, sc.seed, px, py, pixel, sample, rot1, rot2, rotl)
        cam_row, cam_x = camera_rows(cam, d0)
        lam = wl.lam
        n = start_tree(so, sd, st, smed, sint, slen, srow, sx, o0, d0, cam_row, cam_x,
                       sc.cam_media, sc.cam_media_count)
        L = wp.vec4(0.0)
        branch = int(0)
        while n > 0:
            n -= 1
            d = sd[n]
            thr = st[n]
            media = smed[n]
            state = sint[n]
            branch += 1
            hit = intersect_scene(sc.geo, so[n], d, 1.0e30)
            rays += 1
            cur = medium_top(media, state[1])
            if hit.found == 0:
                if cur < 0 or sc.materials[cur].absorb < 0:
                    L += wp.cw_mul(thr, background(sc, d, lam))
                continue
            att = absorption4(sc, cur, lam, hit.t)
            thr = wp.cw_mul(thr, att)
            plen = slen[n] + hit.t
            Le, scale, Ll, lr = hit_radiance(sc, hit, d, lam, plen, pixel, sample, branch)
            L += wp.cw_mul(thr, Le) * scale
            L += wp.cw_mul(thr, Ll)
            rays += lr
            if state[0] >= sc.max_depth:
                continue
            ev = surface_event(sc, hit, d, media, state[1], with_terminated(wl, state[2]), thr,
                               sc.seed, pixel, sample, branch, 1)
            nxt = wp.vec3i(state[0] + 1, state[1], state[2])
            if sc.polarised != 0:
                n = push_polarised(n, so, sd, st, smed, sint, slen, srow, sx, sc, ev,
                                   hit.material, d, scale_rows(srow[n], att), sx[n], wl, media,
                                   nxt, plen)
            else:
                n = push_event(n, so, sd, st, smed, sint, slen, ev, media, nxt, plen,
                               sc.min_contrib)
        acc += radiance_to_xyz(sc.cmf, wl, L, sc.cmf_norm)
    return acc, rays


@wp.func
def whitted_pixels(sc: SceneK, cam: CameraK, x0: int, y0: int, tile_w: int, t0: int, t1: int,
                   s0: int, s1: int, out_xyz: wp.array(dtype=wp.vec3),
                   out_rays: wp.array(dtype=int)):
    """Pixels [t0, t1) of a tile: XYZ sums of samples [s0, s1) and rays cast. The branch
    stack is allocated here, once for the pixels."""
    so = wp.zeros(shape=STACK, dtype=wp.vec3)
    sd = wp.zeros(shape=STACK, dtype=wp.vec3)
    st = wp.zeros(shape=STACK, dtype=wp.vec4)
    smed = wp.zeros(shape=STACK, dtype=wp.vec4i)
    sint = wp.zeros(shape=STACK, dtype=wp.vec3i)
    slen = wp.zeros(shape=STACK, dtype=float)
    srow = wp.zeros(shape=STACK, dtype=wp.mat44)
    sx = wp.zeros(shape=STACK, dtype=wp.vec3)
    for tid in range(t0, t1):
        px, py, pixel = tile_pixel(cam, x0, y0, tile_w, tid)
        if pixel >= 0:
            acc, rays = trace_whitted(sc, cam, so, sd, st, smed, sint, slen, srow, sx, px, py,
                                      pixel, s0, s1)
            out_xyz[tid] = acc
            out_rays[tid] = rays


@wp.kernel
def render_whitted(sc: SceneK, cam: CameraK, x0: int, y0: int, tile_w: int, n_px: int,
                   per_thread: int, s0: int, s1: int, out_xyz: wp.array(dtype=wp.vec3),
                   out_rays: wp.array(dtype=int)):
    """XYZ sums over samples [s0, s1) of the n_px pixels of one tile, per_thread pixels a
    thread, each sample from :func:`kernels.camera.camera_sample`."""
    t0, t1 = thread_pixels(wp.tid(), per_thread, n_px)
    whitted_pixels(sc, cam, x0, y0, tile_w, t0, t1, s0, s1, out_xyz, out_rays)
