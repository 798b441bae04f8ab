"""Forward (light) tracing: photons from the lights, through specular chains, splatted into
the camera's image where they meet a diffuse surface.

This is the source text's forward tracing, built as light tracing (particle tracing with
next-event estimation towards the camera). A photon carries four wavelengths drawn from the
light's spectrum times the colour-matching functions (a hero and three companions, as on
the camera side); at a dispersive refraction the companions are dropped and the hero keeps
four times its weight. At each surface one event (mirror reflection, Fresnel reflection,
refraction, absorption) is chosen with the probability averaged over the four wavelengths,
and each wavelength's weight is corrected by its own probability over that average, which
keeps every wavelength's estimate unbiased. Russian roulette ends long paths.

Measurement: a photon of spectral power Φ arriving at a surface point x with BRDF f (for the
model of eq. (2), f = Kd·C) adds to the pixel that sees x the radiance estimate
Φ·f·cos θ_x / (r²·a·cos³ θ_c) (pinhole: r the distance to the eye, a the pixel's area on the
image plane at unit distance, θ_c the angle off the optical axis), or Φ·f·cos θ_x / a
(orthographic, a the pixel's area on the image plane): the pixel then holds the same mean
radiance a camera ray would measure. Splats go into the launch's own film with atomic adds;
a CPU launch runs its threads in order, so the result is reproducible.
"""

import warp as wp

from kernels.camera import concentric_disk
from kernels.codes import (BEAM_SLIT, CAMERA_ORTHOGRAPHIC, CAMERA_THIN_LENS, LIGHT_BEAM,
                           LIGHT_DIRECTIONAL, LIGHT_POINT, LIGHT_RECT, LIGHT_SPHERE,
                           GUIDE_CELLS, LIGHT_SPOT, N_HERO, PHOTONS_ALL, PHOTONS_CAUSTIC)
from kernels.interface import (BRANCH_REFLECTED, BRANCH_TRANSMITTED, SurfaceEvent,
                               follow_event, surface_event)
from kernels.polarisation import frame_for
from kernels.polarised import (BRANCH_FRESNEL, BRANCH_MIRROR, BRANCH_TRANS, scale_rows,
                               stokes_through, unpolarised_rows, weights_of)
from kernels.geometry import abs3, gamma
from kernels.sampling import basis_around, cosine_hemisphere, uniform_sphere
from kernels.rng import (PHOTON_BOUNCE, PHOTON_EMIT, PHOTON_LENS_U, PHOTON_LENS_V,
                         WEYL_LAMBDA, lattice1, photon_lambda_rotation, rand01)
from kernels.ray_query import intersect_scene, spawn_point
from kernels.scene_query import absorption4, max4, medium_top, shadow_transmittance, surface_colour
from kernels.shading import phong_lobe, retro_lobe
from kernels.spectra import (LAMBDA_MIN, N_LAMBDA, Wavelengths, carried_unit, cmf_at,
                             companion_u, make_wavelengths, spectrum4)
from kernels.structs import CameraK, LightK, MaterialK, SceneK

wp.set_module_options({"enable_backward": False})  # no gradients of a render

PHOTON_SAMPLE = wp.constant(-1)  # the sample slot of a photon's surface events (kernels.rng)
PHOTONS_PER_THREAD = wp.constant(16)  # consecutive photons one thread of trace_photons follows


@wp.func
def find_bin(cdf: wp.array2d(dtype=float), guide: wp.array2d(dtype=wp.int32), row: int,
             u: float) -> int:
    """The last bin lo ≤ N_LAMBDA − 2 with cdf[lo] ≤ u (0 if none): the bin a binary search
    finds, reached from the guide table's start for u's cell by steps forward."""
    g = wp.min(int(u * float(GUIDE_CELLS)), GUIDE_CELLS - 1)
    lo = int(guide[row, wp.max(g, 0)])
    while lo < N_LAMBDA - 2 and cdf[row, lo + 1] <= u:
        lo += 1
    return lo


@wp.func
def sample_bin(cdf: wp.array2d(dtype=float), guide: wp.array2d(dtype=wp.int32), row: int,
               u: float):
    """λ from a light's CDF over 1 nm bins: (λ, pdf per nm)."""
    lo = find_bin(cdf, guide, row, u)
    c0 = cdf[row, lo]
    width = cdf[row, lo + 1] - c0
    if width <= 0.0:
        return LAMBDA_MIN + float(lo) + 0.5, 0.0
    return LAMBDA_MIN + float(lo) + (u - c0) / width, width


@wp.func
def sample_photon_wavelengths(sc: SceneK, light: int, u: float) -> Wavelengths:
    """Hero + 3 companions at u + i/4 in the light's sampling domain."""
    lam = wp.vec4(0.0)
    pdf = wp.vec4(0.0)
    for i in range(N_HERO):
        l, p = sample_bin(sc.light_cdf, sc.light_guide, light, companion_u(u, i))
        lam[i] = l
        pdf[i] = p
    return make_wavelengths(lam, pdf)


@wp.func
def emit_photon(L: LightK, u1: float, u2: float, u3: float, u4: float, uround: float):
    """Origin, direction and the light's geometric power factor G (Φ(λ) = G·scale·S(λ))
    times any directional weight, for one photon of light L; ``uround`` is the unit roundoff
    of the working precision (an area light's photons leave past their origin's error)."""
    if L.kind == LIGHT_POINT:
        return L.position, uniform_sphere(u1, u2), 4.0 * wp.pi
    if L.kind == LIGHT_SPOT:
        cos_t = 1.0 - u1 * (1.0 - L.cos_outer)
        sin_t = wp.sqrt(wp.max(0.0, 1.0 - cos_t * cos_t))
        phi = 2.0 * wp.pi * u2
        b1, b2 = basis_around(L.direction)
        d = L.direction * cos_t + b1 * (sin_t * wp.cos(phi)) + b2 * (sin_t * wp.sin(phi))
        f = float(1.0)
        if cos_t < L.cos_inner:
            x = (cos_t - L.cos_outer) / wp.max(L.cos_inner - L.cos_outer, 1.0e-9)
            f = x * x * (3.0 - 2.0 * x)
        return L.position, d, 2.0 * wp.pi * (1.0 - L.cos_outer) * f
    if L.kind == LIGHT_RECT:
        nc = wp.cross(L.u, L.v)
        area = wp.length(nc)
        n = nc / area
        o = L.position + u1 * L.u + u2 * L.v
        err = gamma(3.0, uround) * (abs3(L.position) + abs3(u1 * L.u) + abs3(u2 * L.v))
        return spawn_point(o, err, n), cosine_hemisphere(n, u3, u4), wp.pi * area
    if L.kind == LIGHT_SPHERE:
        n = uniform_sphere(u1, u2)
        o = L.position + n * L.radius
        err = gamma(3.0, uround) * (abs3(L.position) + abs3(n * L.radius))
        return spawn_point(o, err, n), cosine_hemisphere(n, u3, u4), \
            wp.pi * 4.0 * wp.pi * L.radius * L.radius
    if L.kind == LIGHT_DIRECTIONAL:   # parallel rays over a disc across the scene's bounds
        b1, b2 = basis_around(L.direction)
        r = L.radius * wp.sqrt(u1)
        phi = 2.0 * wp.pi * u2
        o = L.position - L.direction * (1.001 * L.radius) + b1 * (r * wp.cos(phi)) \
            + b2 * (r * wp.sin(phi))
        return o, L.direction, wp.pi * L.radius * L.radius
    if L.kind == LIGHT_BEAM:
        if L.shape == BEAM_SLIT:
            return L.position + (u1 - 0.5) * L.u + (u2 - 0.5) * L.v, L.direction, 1.0
        b1, b2 = basis_around(L.direction)
        r = L.radius * wp.sqrt(u1)
        phi = 2.0 * wp.pi * u2
        return L.position + b1 * (r * wp.cos(phi)) + b2 * (r * wp.sin(phi)), L.direction, 1.0
    return L.position, L.direction, 0.0


@wp.func
def lens_point(cam: CameraK, lens_u: float, lens_v: float) -> wp.vec3:
    """The point of a thin lens's aperture that (lens_u, lens_v) picks (uniform over the
    disc, as kernels.camera.camera_ray samples it); the eye for any other camera."""
    if cam.kind == CAMERA_THIN_LENS and cam.aperture > 0.0:
        disk = concentric_disk(lens_u, lens_v) * cam.aperture
        return cam.eye + disk[0] * cam.right + disk[1] * cam.up
    return cam.eye


@wp.func
def camera_splat(cam: CameraK, p: wp.vec3, lens_u: float, lens_v: float):
    """Pixel index of p and the factor 1/(r²·a·cos³θ_c) (pinhole) or 1/a (orthographic),
    with the unit direction from p to the camera and its length; pixel −1 when p is not seen.

    A thin lens connects p to a point of its aperture drawn uniformly (its density cancels
    the lens area in the camera's importance, pbrt-v4's thin lens We): the pixel is where
    that ray crosses the focus plane, seen from the eye; r and θ_c are measured from the
    lens point."""
    pw = 2.0 * cam.tan_half_fov * cam.aspect / float(cam.width)
    ph = 2.0 * cam.tan_half_fov / float(cam.height)
    o_l = lens_point(cam, lens_u, lens_v)
    rel = p - o_l
    z = wp.dot(rel, cam.forward)
    x = wp.dot(rel, cam.right)
    y = wp.dot(rel, cam.up)
    if z <= 0.0:
        return int(-1), 0.0, wp.vec3(0.0), 0.0
    sx = float(0.0)
    sy = float(0.0)
    factor = float(0.0)
    to_cam = wp.vec3(0.0)
    dist = float(0.0)
    if cam.kind == CAMERA_ORTHOGRAPHIC:
        sx = x / (cam.half_height * cam.aspect)
        sy = y / cam.half_height
        a = (2.0 * cam.half_height * cam.aspect / float(cam.width)) * \
            (2.0 * cam.half_height / float(cam.height))
        factor = 1.0 / a
        to_cam = -cam.forward
        dist = z
    else:
        if cam.kind == CAMERA_THIN_LENS and cam.aperture > 0.0:
            f = o_l + rel * (cam.focus / z) - cam.eye   # on the focus plane, from the eye
            x = wp.dot(f, cam.right)
            y = wp.dot(f, cam.up)
            sx = x / (cam.focus * cam.tan_half_fov * cam.aspect)
            sy = y / (cam.focus * cam.tan_half_fov)
        else:
            sx = x / (z * cam.tan_half_fov * cam.aspect)
            sy = y / (z * cam.tan_half_fov)
        dist = wp.length(rel)
        to_cam = -rel / dist
        cos_c = z / dist
        factor = 1.0 / (dist * dist * pw * ph * cos_c * cos_c * cos_c)
    px = int(wp.floor((sx + 1.0) * 0.5 * float(cam.width)))
    py = int(wp.floor((1.0 - sy) * 0.5 * float(cam.height)))
    if px < 0 or py < 0 or px >= cam.width or py >= cam.height:
        return int(-1), 0.0, to_cam, dist
    return py * cam.width + px, factor, to_cam, dist


@wp.func
def surface_brdf(m: MaterialK, C: wp.vec4, n: wp.vec3, wi: wp.vec3, wo: wp.vec3) -> wp.vec4:
    """The model of eq. (1)–(2) as a BRDF per unit irradiance: Kd·C + (Ks·cos^p α + retro)/cos θ_i
    (eq. (1) has no cos θ_i, eq. (2) has)."""
    cos_i = wp.dot(n, wi)
    if cos_i <= 0.0:
        return wp.vec4(0.0)
    spec = phong_lobe(m.ks, n, wi, wo, m.p) + retro_lobe(m.retro, wi, wo, m.retro_p)
    return C * m.kd + wp.vec4(spec / cos_i)


@wp.func
def splat_xyz(sc: SceneK, lam: wp.vec4, w: wp.vec4) -> wp.vec3:
    xyz = wp.vec3(0.0)
    for i in range(N_HERO):
        if w[i] != 0.0:
            xyz += cmf_at(sc.cmf, lam[i]) * w[i]
    return xyz / (float(N_HERO) * sc.cmf_norm)


@wp.func
def deposit(sc: SceneK, cam: CameraK, film: wp.array(dtype=wp.vec3), m: MaterialK,
            p: wp.vec3, err: wp.vec3, ng: wp.vec3, ns: wp.vec3, wi: wp.vec3, uv: wp.vec2,
            lam: wp.vec4, w: wp.vec4, lens_u: float, lens_v: float) -> int:
    """Next-event estimate towards the camera (through the lens point of (lens_u, lens_v));
    returns 1 if a shadow ray was cast."""
    pix, factor, to_cam, dist = camera_splat(cam, p, lens_u, lens_v)
    if pix < 0 or wp.dot(to_cam, ng) <= 0.0:
        return 0
    T = shadow_transmittance(sc, spawn_point(p, err, ng), to_cam, dist * (1.0 - 1.0e-5))
    if T <= 0.0:
        return 1
    C = surface_colour(sc, m, uv, lam)
    f = surface_brdf(m, C, ns, wi, to_cam)
    cos_x = wp.max(wp.dot(ns, to_cam), 0.0)
    wp.atomic_add(film, pix, splat_xyz(sc, lam, wp.cw_mul(w, f) * (cos_x * factor * T)))
    return 1


@wp.func
def choose_light(sc: SceneK, u: float):
    """A light index by the power-weighted CDF, and its probability."""
    idx = int(0)
    for i in range(sc.n_lights):
        if u >= sc.light_pick[i]:
            idx = i
    return idx, sc.light_pick[idx + 1] - sc.light_pick[idx]


@wp.func
def photon_stokes(sc: SceneK, ev: SurfaceEvent, material: int, which: int, q: float,
                  d_in: wp.vec3, d_out: wp.vec3, S: wp.mat44, x: wp.vec3, wl: Wavelengths):
    """A polarised photon's Stokes vectors (one row a wavelength) through the branch it took,
    divided by the branch's probability; and their new frame."""
    out = wp.mat44(0.0)
    x_out = x
    for i in range(N_HERO):
        Si = wp.vec4(S[i, 0], S[i, 1], S[i, 2], S[i, 3])
        lam = wl.lam[i]
        if which == BRANCH_REFLECTED:
            Sm, x_out = stokes_through(sc, ev, material, BRANCH_MIRROR, d_in, d_out, Si, x, i,
                                       lam)
            Sf, x_out = stokes_through(sc, ev, material, BRANCH_FRESNEL, d_in, d_out, Si, x, i,
                                       lam)
            Si = Sm + Sf
        else:
            Si, x_out = stokes_through(sc, ev, material, BRANCH_TRANS, d_in, d_out, Si, x, i,
                                       lam)
        Si = Si / q
        if which == BRANCH_TRANSMITTED and ev.terminates != 0:
            Si = Si * float(N_HERO) * float(i == 0)
        for j in range(4):
            out[i, j] = Si[j]
    return out, x_out


@wp.func
def new_photon(sc: SceneK, k: int, n_total: int, mode: int, rot_lambda: wp.uint32):
    """Photon k of n_total, emitted from a light chosen by power: whether there is one, its
    origin, direction, weights and wavelengths, and whether it splats at its first surface.

    The hero wavelengths of the photons k = 0, 1, 2, ... follow the golden ratio's sequence,
    rotated once per render (``rot_lambda``, Cranley–Patterson): each photon's is uniform in
    the light's sampling domain, so any photon count is unbiased, and every prefix of them is
    evenly spread, so a render of any count, or one stopped early, samples the whole
    spectrum (through a dispersive prism only the heroes go on)."""
    li, p_light = choose_light(sc, rand01(sc.seed, k, PHOTON_EMIT, 0))
    L = sc.lights[li]
    o, d, g = emit_photon(L, rand01(sc.seed, k, PHOTON_EMIT, 1),
                          rand01(sc.seed, k, PHOTON_EMIT, 2), rand01(sc.seed, k, PHOTON_EMIT, 3),
                          rand01(sc.seed, k, PHOTON_EMIT, 4), float(sc.geo.unit_roundoff))
    wl = sample_photon_wavelengths(sc, li, lattice1(k, rot_lambda, WEYL_LAMBDA))
    S = spectrum4(sc.spectra, L.spectrum, wl.lam)
    w = wp.vec4(0.0)
    for i in range(N_HERO):
        if wl.pdf[i] > 0.0:
            w[i] = g * L.scale * S[i] / (wl.pdf[i] * p_light * float(n_total))
    # What a camera integrator beside this track does not see directly, photons splat at
    # once: everything (light alone), or a beam, which Whitted does not shade ("both").
    direct = int(mode == PHOTONS_ALL or (mode == PHOTONS_CAUSTIC and L.kind == LIGHT_BEAM))
    return p_light > 0.0, o, d, w, wl, direct


@wp.func
def trace_photon_range(sc: SceneK, cam: CameraK, film: wp.array(dtype=wp.vec3), k0: int,
                       k1: int, n_total: int, mode: int) -> int:
    """Follow photons [k0, k1) of n_total, each splatting at every diffuse or glossy surface
    it meets (the first one too where it is ``direct``); the rays cast. The photon loop is
    in here, with the bounces: the compiler keeps this function out of line, so it takes the
    scene struct by value once per batch, not once per photon."""
    rays = int(0)
    rot_lambda = photon_lambda_rotation(sc.seed)
    for k in range(k0, k1):
        ok, o, d, w, wl, direct = new_photon(sc, k, n_total, mode, rot_lambda)
        if not ok:
            continue
        lam = wl.lam
        w_start = max4(w)
        media = wp.vec4i(-1, -1, -1, -1)  # photons start in the vacuum around everything
        mc = int(0)
        S = unpolarised_rows(w)           # polarised mode: the sources emit unpolarised light
        x = frame_for(d, wp.vec3(0.0, 1.0, 0.0))
        for depth in range(sc.max_depth + 1):
            hit = intersect_scene(sc.geo, o, d, 1.0e30)
            rays += 1
            if hit.found == 0 or hit.light >= 0:
                break
            att = absorption4(sc, medium_top(media, mc), lam, hit.t)
            w = wp.cw_mul(w, att)
            if sc.polarised != 0:
                S = scale_rows(S, att)
            m = sc.materials[hit.material]
            # The branch factors of the surface event (thr = 1 on the wavelengths still
            # carried) are the probabilities of its events, one chosen by their mean over λ.
            ev = surface_event(sc, hit, d, media, mc, wl, carried_unit(wl), sc.seed, k,
                               PHOTON_SAMPLE, depth, 1)
            if (m.kd > 0.0 or m.ks > 0.0 or m.retro > 0.0) and (direct != 0 or depth > 0):
                rays += deposit(sc, cam, film, m, hit.p, hit.err, ev.ng, ev.ns, -d, hit.uv, lam,
                                w, rand01(sc.seed, k, PHOTON_BOUNCE + depth, PHOTON_LENS_U),
                                rand01(sc.seed, k, PHOTON_BOUNCE + depth, PHOTON_LENS_V))
            d_in = d
            which, q, o, d, w, media, mc, wl_next = follow_event(
                ev, w, wl, media, mc, rand01(sc.seed, k, PHOTON_BOUNCE + depth, 0))
            if which == 0:
                break  # absorbed, or ended at a diffuse surface (diffuse lit only by lights)
            if sc.polarised != 0:
                S, x = photon_stokes(sc, ev, hit.material, which, q, d_in, d, S, x, wl)
                w = weights_of(S)
            wl = wl_next
            if depth >= 3:
                q_rr = wp.clamp(max4(w) / wp.max(w_start, 1.0e-30), 0.05, 1.0)
                if rand01(sc.seed, k, PHOTON_BOUNCE + depth, 1) >= q_rr:
                    break
                w = w / q_rr
                S = S * (1.0 / q_rr)
    return rays


@wp.kernel
def trace_photons(sc: SceneK, cam: CameraK, first: int, last: int, n_total: int, mode: int,
                  film: wp.array(dtype=wp.vec3), out_rays: wp.array(dtype=int)):
    """Photons [first, last) of n_total, PHOTONS_PER_THREAD consecutive ones per thread (a
    thread's set-up copies the scene struct: once per batch, not per photon; in order, so a
    one-core launch splats them in the same order as one per thread)."""
    tid = wp.tid()
    k0 = first + tid * PHOTONS_PER_THREAD
    out_rays[tid] = trace_photon_range(sc, cam, film, k0, wp.min(k0 + PHOTONS_PER_THREAD, last),
                                       n_total, mode)
