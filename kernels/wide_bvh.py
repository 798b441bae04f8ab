"""Ray queries on a 4-wide BVH (built on the host by :mod:`spectral.geometry.wide_bvh`).

A node stores its four children's boxes per axis in ``vec4`` rows, so the slab test of one
ray against four boxes is a few vector operations (the near and far planes are picked per
axis by the sign of the direction, which also rejects the empty slots: lo = +inf, hi = −inf);
on an x86 CPU they are written in SSE lanes (:mod:`kernels.bvh_lanes`), elsewhere one lane at
a time.
The nearest entered child is visited next, without a trip through the stack; the others
are pushed without branches (a random ray's outcomes are unpredictable), each with its entry
distance, and a popped node farther than the closest hit so far is skipped. On the CPU the
four children's rows (and a leaf's faces, for the closest hit's record) are prefetched when
their parent is visited. A leaf is one block of four
triangles tested together, in vector lanes, by the watertight test of Woop, Benthin and Wald
(2013). The arrays are float32 whatever the working precision (the float64 twin keeps
``wp.vec4f``), like Warp's own BVH.
"""

import warp as wp

from kernels.bvh_lanes import BLOCK_ROWS, NODE_ROWS, leaf_hits, node_entry

STACK = 64  # entries; a tree of depth d needs 3·d + 4 (MAX_DEPTH, the builder's bound)
MAX_DEPTH = (STACK - 4) // 3

stack_i = wp.types.vector(length=STACK, dtype=wp.int32)
stack_f = wp.types.vector(length=STACK, dtype=wp.float32)


@wp.struct
class WideBVHK:
    boxes: wp.array(dtype=wp.vec4f)    # 6 rows per node: lo_x, hi_x, lo_y, hi_y, lo_z, hi_z
    children: wp.array(dtype=wp.vec4i)  # inner node ≥ 0, leaf block −(b + 1)
    tris: wp.array(dtype=wp.vec4f)     # 9 rows per block: x, y, z of v0, v1, v2
    faces: wp.array(dtype=wp.vec4i)    # the mesh's face per lane, −1 empty


@wp.struct
class WideHit:
    t: wp.float32
    face: wp.int32   # −1: no hit
    u: wp.float32    # barycentric weight of vertex 0 (wp.mesh_query_ray's convention)
    v: wp.float32    # of vertex 1
    normal: wp.vec3f  # normalised (v1 − v0) × (v2 − v0)


# A child's rows are fetched into cache when its parent is visited: the nearest is read next,
# the others when popped, so their misses overlap the parent's work instead of following it
# (random rays through a tree larger than L2 wait on these loads). A leaf's faces are fetched
# too where the hit record will read them (the closest hit, not the shadow rays): read only at
# the end, from an array of their own, they missed the cache on 13 % of a random ray's time.
# A hint only: no result depends on it, and CUDA builds compile it to nothing.
@wp.func_native(f"""
#if !defined(__CUDA_ARCH__)
if (kid >= 0) {{  // an inner node: its box rows and its children
    const char* p = (const char*)(boxes.data + {NODE_ROWS} * (long long)kid);
    __builtin_prefetch(p);
    __builtin_prefetch(p + {16 * NODE_ROWS - 1});
    __builtin_prefetch(children.data + kid);
}} else {{  // a leaf block: its rows of vertices, and its faces if a hit record is made
    const char* p = (const char*)(tris.data + {BLOCK_ROWS} * (long long)(-kid - 1));
    __builtin_prefetch(p);
    __builtin_prefetch(p + {8 * BLOCK_ROWS - 1});
    __builtin_prefetch(p + {16 * BLOCK_ROWS - 1});
    if (with_faces) __builtin_prefetch(faces.data + (-kid - 1));
}}
#endif
""")
def prefetch_child(boxes: wp.array(dtype=wp.vec4f), children: wp.array(dtype=wp.vec4i),
                   tris: wp.array(dtype=wp.vec4f), faces: wp.array(dtype=wp.vec4i), kid: int,
                   with_faces: int):
    ...


@wp.func
def safe_inverse(x: wp.float32) -> wp.float32:
    """1/x with x kept away from zero (a ray along a box face gives 0·large, not 0·inf)."""
    if wp.abs(x) < wp.float32(1.0e-20):
        x = wp.where(x < wp.float32(0.0), wp.float32(-1.0e-20), wp.float32(1.0e-20))
    return wp.float32(1.0) / x


@wp.func
def enter_children(bvh: WideBVHK, node: int, o: wp.vec3f, inv: wp.vec3f, tmax: wp.float32):
    """The entry distance of each of the node's four children (+inf where it is missed)."""
    zero = wp.float32(0.0)
    return node_entry(bvh.boxes, node, o, inv, int(inv[0] < zero), int(inv[1] < zero),
                      int(inv[2] < zero), tmax)


@wp.struct
class WoopRay:
    """A ray sheared so that it runs along +z from the origin (Woop, Benthin and Wald 2013):
    the axes permuted (kz the largest component of d), the origin's components in that
    order and the shear constants."""
    ox: wp.float32  # o[kx], o[ky], o[kz]
    oy: wp.float32
    oz: wp.float32
    kx: int
    ky: int
    kz: int
    sx: wp.float32
    sy: wp.float32
    sz: wp.float32


@wp.func
def woop_ray(o: wp.vec3f, d: wp.vec3f) -> WoopRay:
    r = WoopRay()
    a = wp.vec3f(wp.abs(d[0]), wp.abs(d[1]), wp.abs(d[2]))
    kz = int(0)
    if a[1] > a[0]:
        kz = 1
    if a[2] > a[kz]:
        kz = 2
    kx = (kz + 1) % 3
    ky = (kx + 1) % 3
    if d[kz] < wp.float32(0.0):  # keep the winding, so U, V, W keep their signs
        kx, ky = ky, kx
    r.kx = kx
    r.ky = ky
    r.kz = kz
    r.ox = o[kx]
    r.oy = o[ky]
    r.oz = o[kz]
    r.sx = d[kx] / d[kz]
    r.sy = d[ky] / d[kz]
    r.sz = wp.float32(1.0) / d[kz]
    return r


@wp.func
def leaf_t(bvh: WideBVHK, block: int, r: WoopRay):
    """The watertight ray–triangle test of Woop, Benthin and Wald (2013) on the block's four
    triangles at once. Per lane: the distance t (+inf on a miss, or at t ≤ 0) and the
    barycentric weights of vertices 0 and 1. A shared edge's function is computed from the
    same two sheared vertices in both triangles (exactly negated), so no ray slips between
    them; det = 0 (edge-on, empty lanes) gives inf or NaN, which become +inf, so a lane
    counts where t < t_max alone."""
    m = leaf_hits(bvh.tris, block, r.kx, r.ky, r.kz, r.ox, r.oy, r.oz, r.sx, r.sy, r.sz)
    return m[0], m[1], m[2]


@wp.func
def lane_hit(bvh: WideBVHK, block: int, lane: int, t: wp.float32, w0: wp.float32,
             w1: wp.float32) -> WideHit:
    """The hit record of one lane of a leaf block."""
    r = BLOCK_ROWS * block
    p0 = wp.vec3f(bvh.tris[r][lane], bvh.tris[r + 1][lane], bvh.tris[r + 2][lane])
    p1 = wp.vec3f(bvh.tris[r + 3][lane], bvh.tris[r + 4][lane], bvh.tris[r + 5][lane])
    p2 = wp.vec3f(bvh.tris[r + 6][lane], bvh.tris[r + 7][lane], bvh.tris[r + 8][lane])
    h = WideHit()
    h.t = t
    h.face = bvh.faces[block][lane]
    h.u = w0
    h.v = w1
    h.normal = wp.normalize(wp.cross(p1 - p0, p2 - p0))
    return h


@wp.func
def closer_in_leaf(bvh: WideBVHK, block: int, ray: WoopRay, t_best: wp.float32, best_block: int,
                   best_lane: int, best_w0: wp.float32, best_w1: wp.float32):
    """The closest hit so far, updated by the leaf block's four triangles: its t, block, lane
    and barycentric weights (returned at once when no lane is closer, else updated lane by
    lane without branches, as the pushes)."""
    t, w0, w1 = leaf_t(bvh, block, ray)
    if not (wp.min(wp.min(t[0], t[1]), wp.min(t[2], t[3])) < t_best):  # none closer
        return t_best, best_block, best_lane, best_w0, best_w1
    for k in range(4):
        closer = t[k] < t_best
        t_best = wp.where(closer, t[k], t_best)
        best_block = wp.where(closer, block, best_block)
        best_lane = wp.where(closer, k, best_lane)
        best_w0 = wp.where(closer, w0[k], best_w0)
        best_w1 = wp.where(closer, w1[k], best_w1)
    return t_best, best_block, best_lane, best_w0, best_w1


@wp.func
def nearest_lane(tn: wp.vec4f):
    """The lane of the smallest entry distance (the first of equals) and that distance."""
    near = int(0)
    tnear = tn[0]
    for k in range(1, 4):
        closer = tn[k] < tnear
        near = wp.where(closer, k, near)
        tnear = wp.where(closer, tn[k], tnear)
    return near, tnear


@wp.func
def wide_closest(bvh: WideBVHK, o: wp.vec3f, d: wp.vec3f, tmax: wp.float32) -> WideHit:
    """The closest triangle hit at 0 < t < tmax (face −1 if none)."""
    inv = wp.vec3f(safe_inverse(d[0]), safe_inverse(d[1]), safe_inverse(d[2]))
    inf = wp.float32(3.4e38)
    t_best = tmax
    best_block = int(-1)
    best_lane = int(0)
    best_w0 = wp.float32(0.0)
    best_w1 = wp.float32(0.0)
    ray = woop_ray(o, d)
    si = stack_i()
    sf = stack_f()
    sp = int(0)
    node = int(0)  # the root; it is never pushed, so 0 also means "nothing popped"
    while True:
        if node < 0:
            t_best, best_block, best_lane, best_w0, best_w1 = closer_in_leaf(
                bvh, -node - 1, ray, t_best, best_block, best_lane, best_w0, best_w1)
        else:
            tn = enter_children(bvh, node, o, inv, t_best)
            kids = bvh.children[node]
            # the nearest entered child (the first of equals) is visited next without the
            # stack; the other entered children are pushed in lane order, without branches
            # (the lanes' outcomes are unpredictable for incoherent rays): every lane is
            # written and the stack grows over the ones that count
            near, tnear = nearest_lane(tn)
            if tnear < inf:
                for k in range(4):
                    prefetch_child(bvh.boxes, bvh.children, bvh.tris, bvh.faces, kids[k], 1)
                for k in range(4):
                    si[sp] = kids[k]
                    sf[sp] = tn[k]
                    sp += int(tn[k] < inf and k != near)
                if not (tnear > t_best):
                    node = kids[near]
                    continue
        # pop the next node that is not beyond the closest hit
        node = int(0)
        while sp > 0:
            sp -= 1
            if not (sf[sp] > t_best):
                node = si[sp]
                break
        if node == 0:
            break
    if best_block >= 0:
        return lane_hit(bvh, best_block, best_lane, t_best, best_w0, best_w1)
    h = WideHit()
    h.face = -1
    h.t = t_best
    return h


@wp.func
def wide_any(bvh: WideBVHK, o: wp.vec3f, d: wp.vec3f, tmax: wp.float32) -> bool:
    """Whether any triangle is hit at 0 < t < tmax (shadow rays: stops at the first)."""
    inv = wp.vec3f(safe_inverse(d[0]), safe_inverse(d[1]), safe_inverse(d[2]))
    ray = woop_ray(o, d)
    inf = wp.float32(3.4e38)
    si = stack_i()
    si[0] = 0
    sp = int(1)
    while sp > 0:
        sp -= 1
        node = si[sp]
        if node < 0:
            t, w0, w1 = leaf_t(bvh, -node - 1, ray)
            for k in range(4):
                if t[k] < tmax:
                    return True
            continue
        tn = enter_children(bvh, node, o, inv, tmax)
        kids = bvh.children[node]
        for k in range(4):
            prefetch_child(bvh.boxes, bvh.children, bvh.tris, bvh.faces, kids[k], 0)
        for k in range(4):
            if tn[k] < inf:
                si[sp] = kids[k]
                sp += 1
    return False
