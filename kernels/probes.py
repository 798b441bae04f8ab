"""One tiny kernel per physics @wp.func, so tests can compare each with its numpy twin."""

import warp as wp

from kernels.bsdf import lobe_albedos, sample_smooth, smooth_f, smooth_pdf
from kernels.geometry import hit_lens, hit_prism, hit_sphere, no_hit
from kernels.interface import SurfaceEvent, follow_event, surface_event
from kernels.light_trace import find_bin
from kernels.optics import fresnel_conductor, fresnel_dielectric, ior_at, refract_dir
from kernels.rng import event_dims, event_rand, light_index
from kernels.ray_query import intersect_scene
from kernels.shading import reflection_model
from kernels.spectra import make_wavelengths, sample_visible
from kernels.structs import MaterialK, SceneK
from kernels.bvh_lanes import leaf_hits, leaf_snippet, mat34f, node_entry, slab_snippet
from kernels.wide_bvh import WideBVHK, wide_any, wide_closest


@wp.kernel
def probe_refract(d: wp.array(dtype=wp.vec3), n: wp.array(dtype=wp.vec3),
                  eta: wp.array(dtype=float), ok: wp.array(dtype=int),
                  t: wp.array(dtype=wp.vec3)):
    i = wp.tid()
    good, ti = refract_dir(d[i], n[i], eta[i])
    ok[i] = int(good)
    t[i] = ti


@wp.kernel
def probe_fresnel(cos_i: wp.array(dtype=float), eta: wp.array(dtype=float),
                  k: wp.array(dtype=float), r_dielectric: wp.array(dtype=float),
                  r_conductor: wp.array(dtype=float)):
    i = wp.tid()
    r_dielectric[i] = fresnel_dielectric(cos_i[i], eta[i])
    r_conductor[i] = fresnel_conductor(cos_i[i], eta[i], k[i])


@wp.kernel
def probe_ior(kind: int, a: wp.vec3, b: wp.vec3, c: wp.vec3, e: wp.vec3,
              lam: wp.array(dtype=float), n: wp.array(dtype=float)):
    i = wp.tid()
    n[i] = ior_at(kind, a, b, c, e, lam[i])


@wp.kernel
def probe_wavelengths(u: wp.array(dtype=float), lam: wp.array(dtype=wp.vec4),
                      pdf: wp.array(dtype=wp.vec4)):
    i = wp.tid()
    wl = sample_visible(u[i])
    lam[i] = wl.lam
    pdf[i] = wl.pdf


@wp.kernel
def probe_reflection_model(n: wp.array(dtype=wp.vec3), l: wp.array(dtype=wp.vec3),
                           v: wp.array(dtype=wp.vec3), kd: float, ks: float, p: float,
                           out: wp.array(dtype=wp.vec2)):
    i = wp.tid()
    out[i] = reflection_model(n[i], l[i], v[i], kd, ks, p)


@wp.kernel
def probe_hits(kind: int, params: wp.vec3, extra: float, o: wp.array(dtype=wp.vec3),
               d: wp.array(dtype=wp.vec3), t: wp.array(dtype=float),
               normal: wp.array(dtype=wp.vec3)):
    """kind 0 sphere (params.x = r), 1 prism (side, height, length), 2 lens (R1, R2, T; extra
    = semi-diameter)."""
    i = wp.tid()
    tmax = float(1.0e30)
    h = no_hit()
    if kind == 0:
        h = hit_sphere(o[i], d[i], params[0], 0.0, tmax)
    elif kind == 1:
        h = hit_prism(o[i], d[i], params[0], params[1], params[2], 0.0, tmax)
    else:
        h = hit_lens(o[i], d[i], params[0], params[1], params[2], extra, 0.0, tmax)
    t[i] = h.t
    normal[i] = h.n


@wp.kernel
def probe_mesh_rays(mesh: wp.uint64, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3),
                    t: wp.array(dtype=float)):
    """Closest hit of each ray on a wp.Mesh (t = −1 on a miss): raw ray casting."""
    i = wp.tid()
    q = wp.mesh_query_ray(mesh, o[i], d[i], 1.0e6)
    t[i] = -1.0
    if q.result:
        t[i] = q.t


@wp.kernel
def probe_wide_closest(bvh: WideBVHK, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3),
                       t: wp.array(dtype=float)):
    """Closest hit of each ray on a 4-wide BVH (t = −1 on a miss): raw ray casting."""
    i = wp.tid()
    h = wide_closest(bvh, o[i], d[i], 1.0e6)
    t[i] = wp.where(h.face >= 0, h.t, -1.0)


@wp.kernel
def probe_wide_rays(bvh: WideBVHK, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3),
                    tmax: float, t: wp.array(dtype=float), face: wp.array(dtype=int),
                    uv: wp.array(dtype=wp.vec2), normal: wp.array(dtype=wp.vec3),
                    blocked: wp.array(dtype=int)):
    """Closest hit (t = −1 on a miss; face, barycentrics of vertices 0 and 1, normal) and
    any hit of each ray on a 4-wide BVH."""
    i = wp.tid()
    h = wide_closest(bvh, o[i], d[i], tmax)
    face[i] = h.face
    t[i] = wp.where(h.face >= 0, h.t, -1.0)
    uv[i] = wp.vec2(h.u, h.v)
    normal[i] = h.normal
    blocked[i] = int(wide_any(bvh, o[i], d[i], tmax))


@wp.kernel
def probe_mesh_query(mesh: wp.uint64, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3),
                     tmax: float, t: wp.array(dtype=float), face: wp.array(dtype=int),
                     blocked: wp.array(dtype=int)):
    """wp.mesh_query_ray and its any-hit twin, for the same comparison."""
    i = wp.tid()
    q = wp.mesh_query_ray(mesh, o[i], d[i], tmax)
    face[i] = wp.where(q.result, q.face, -1)
    t[i] = wp.where(q.result, q.t, -1.0)
    blocked[i] = int(wp.mesh_query_ray_anyhit(mesh, o[i], d[i], tmax))


@wp.kernel
def probe_surface_event(sc: SceneK, o: wp.array(dtype=wp.vec3), d: wp.array(dtype=wp.vec3),
                        lam: wp.array(dtype=wp.vec4), media: wp.array(dtype=wp.vec4i),
                        count: wp.array(dtype=int), lobes: int,
                        out: wp.array(dtype=SurfaceEvent), found: wp.array(dtype=int)):
    """The surface event at the first hit of each ray (unit throughput, nothing terminated)."""
    i = wp.tid()
    hit = intersect_scene(sc.geo, o[i], d[i], 1.0e30)
    found[i] = hit.found
    if hit.found != 0:
        wl = make_wavelengths(lam[i], wp.vec4(1.0))
        out[i] = surface_event(sc, hit, d[i], media[i], count[i], wl, wp.vec4(1.0), sc.seed, i,
                               0, 1, lobes)


@wp.kernel
def probe_follow_event(ev: wp.array(dtype=SurfaceEvent), lam: wp.vec4, u: wp.array(dtype=float),
                       alive: wp.array(dtype=int), w_out: wp.array(dtype=wp.vec4),
                       d_out: wp.array(dtype=wp.vec3), count_out: wp.array(dtype=int)):
    """The light tracer's choice among the event's branches for each u (unit weight)."""
    j = wp.tid()
    wl = make_wavelengths(lam, wp.vec4(1.0))
    which, q, o, dd, w, media, mc, wl2 = follow_event(ev[0], wp.vec4(1.0), wl,
                                                      wp.vec4i(-1, -1, -1, -1), 0, u[j])
    alive[j] = int(which != 0)
    w_out[j] = w
    d_out[j] = dd
    count_out[j] = mc


@wp.kernel
def probe_event_dims(stream: wp.array(dtype=int), branch: wp.array(dtype=int),
                     light: wp.array(dtype=int), k: wp.array(dtype=int),
                     axis: wp.array(dtype=int), dims: wp.array(dtype=wp.vec2i),
                     u: wp.array(dtype=float)):
    """The hash inputs of an event-stream number (light samples use light_index), and the
    number itself for pixel 0, sample 0, seed 0."""
    i = wp.tid()
    index = light_index(light[i], k[i], axis[i])
    dims[i] = event_dims(stream[i], branch[i], index)
    u[i] = event_rand(0, 0, 0, stream[i], branch[i], index)


@wp.kernel
def probe_smooth(m: MaterialK, C: wp.vec4, ns: wp.vec3, wo: wp.vec3,
                 u: wp.array(dtype=wp.vec3), wi_in: wp.array(dtype=wp.vec3),
                 wi: wp.array(dtype=wp.vec3), weight: wp.array(dtype=wp.vec4),
                 f_in: wp.array(dtype=wp.vec4), pdf_in: wp.array(dtype=float)):
    """The smooth BSDF: a sample from u (its direction and f·cos/pdf), and f and the pdf
    at the given directions wi_in."""
    i = wp.tid()
    q = lobe_albedos(m, C, 0)
    w = sample_smooth(m, q, ns, wo, u[i][0], u[i][1], u[i][2])
    wi[i] = w
    pdf = smooth_pdf(m, q, ns, w, wo)
    if pdf > 0.0:
        weight[i] = smooth_f(m, C, ns, w, wo) * (wp.max(wp.dot(ns, w), 0.0) / pdf)
    f_in[i] = smooth_f(m, C, ns, wi_in[i], wo)
    pdf_in[i] = smooth_pdf(m, q, ns, wi_in[i], wo)


@wp.kernel
def probe_find_bin(cdf: wp.array2d(dtype=float), guide: wp.array2d(dtype=wp.int32), row: int,
                   u: wp.array(dtype=float), lo: wp.array(dtype=int)):
    i = wp.tid()
    lo[i] = find_bin(cdf, guide, row, u[i])


@wp.func_native(slab_snippet(lanes=False))
def node_entry_one_lane(boxes: wp.array(dtype=wp.vec4f), node: int, o: wp.vec3f,
                        inv: wp.vec3f, flip_x: int, flip_y: int, flip_z: int,
                        tmax: wp.float32) -> wp.vec4f:
    """:func:`kernels.bvh_lanes.node_entry`'s one-lane-at-a-time code (CUDA's and other
    CPUs'), on any device, so the two can be compared here."""
    ...


@wp.kernel
def probe_node_entry(boxes: wp.array(dtype=wp.vec4f), node: wp.array(dtype=int),
                     o: wp.array(dtype=wp.vec3f), inv: wp.array(dtype=wp.vec3f),
                     tmax: wp.array(dtype=wp.float32), lanes: wp.array(dtype=wp.vec4f),
                     one_lane: wp.array(dtype=wp.vec4f)):
    """The entry distances of a node's four children for each ray, by the device's own
    code of node_entry (SSE lanes on an x86 CPU) and by the one-lane code."""
    i = wp.tid()
    v = inv[i]
    z = wp.float32(0.0)
    fx = int(v[0] < z)
    fy = int(v[1] < z)
    fz = int(v[2] < z)
    lanes[i] = node_entry(boxes, node[i], o[i], v, fx, fy, fz, tmax[i])
    one_lane[i] = node_entry_one_lane(boxes, node[i], o[i], v, fx, fy, fz, tmax[i])


@wp.func_native(leaf_snippet(lanes=False))
def leaf_hits_one_lane(tris: wp.array(dtype=wp.vec4f), block: int, kx: int, ky: int, kz: int,
                       ox: wp.float32, oy: wp.float32, oz: wp.float32, sx: wp.float32,
                       sy: wp.float32, sz: wp.float32) -> mat34f:
    """:func:`kernels.bvh_lanes.leaf_hits`' one-lane-at-a-time code, on any device."""
    ...


@wp.kernel
def probe_leaf_hits(tris: wp.array(dtype=wp.vec4f), block: wp.array(dtype=int),
                    k: wp.array(dtype=wp.vec3i), o: wp.array(dtype=wp.vec3f),
                    s: wp.array(dtype=wp.vec3f), lanes: wp.array(dtype=mat34f),
                    one_lane: wp.array(dtype=mat34f)):
    """A leaf block's four triangles against each sheared ray (its permuted axes k, origin
    components o and shear s), by the device's own code of leaf_hits and by the one-lane
    code."""
    i = wp.tid()
    a = k[i]
    p = o[i]
    q = s[i]
    lanes[i] = leaf_hits(tris, block[i], a[0], a[1], a[2], p[0], p[1], p[2], q[0], q[1], q[2])
    one_lane[i] = leaf_hits_one_lane(tris, block[i], a[0], a[1], a[2], p[0], p[1], p[2], q[0],
                                     q[1], q[2])
