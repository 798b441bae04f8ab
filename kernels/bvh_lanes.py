"""The 4-wide BVH's two hot tests in native code (:mod:`kernels.wide_bvh` calls them): a ray
against a node's four boxes (:func:`node_entry`) and against a leaf block's four triangles
(:func:`leaf_hits`).

On an x86 CPU they are written with clang's vector extensions, one SSE instruction a step;
CUDA and other CPUs run the same tests one lane at a time (``lanes=False`` gives that code on
any device, which the tests compare with the lanes bit for bit). Both are ``wp.func_native``
snippets: plain C++ that Warp inlines into the kernels of either device.
"""

import warp as wp

NODE_ROWS = 6   # vec4f rows per node of a WideBVHK's boxes (kernels.wide_bvh)
BLOCK_ROWS = 9  # and per leaf block of its tris


# The slab test of one ray against a node's four boxes. For the same vec4 arithmetic Warp's
# CPU code takes NaN-aware min and max (compare, ordered compare and blend: three
# instructions each) and builds the masked result lane by lane; in clang's vector extensions
# each step is one SSE instruction, and a whole closest-hit query runs 1.2-1.3x as fast. No
# operand is NaN (|inv| <= 1e20, boxes finite or, in empty slots, lo = +inf and hi = -inf), so
# SSE's min and max give the values Warp's would (a zero's sign aside, and the distances are
# only compared), and the traversal is the same. CUDA and other CPUs take the same test one
# lane at a time through Warp's own min and max.
# The slab arithmetic after the loads, one text for one lane (V = float) and for four (V = f4):
# nx..fz are the near and far planes, vo*/vi* the origin and 1/d.
_SLAB = """
V tn = VMAX(VMAX((nx - vox) * vix, (ny - voy) * viy), VMAX((nz - voz) * viz, zero));
V tf = VMIN(VMIN((fx - vox) * vix, (fy - voy) * viy), VMIN((fz - voz) * viz, t_max)) * widen;
"""
_SLAB_SCALAR = """
const float* b = (const float*)boxes.data + NODE_FLOATS * (long long)node;
const float vox = o[0], voy = o[1], voz = o[2], vix = inv[0], viy = inv[1], viz = inv[2];
const float zero = 0.0f, t_max = tmax, widen = 1.0000004f;
wp::vec_t<4, float> out;
for (int k = 0; k < 4; ++k) {
    float nx = b[4 * flip_x + k], fx = b[4 * (1 - flip_x) + k];
    float ny = b[8 + 4 * flip_y + k], fy = b[8 + 4 * (1 - flip_y) + k];
    float nz = b[16 + 4 * flip_z + k], fz = b[16 + 4 * (1 - flip_z) + k];
""" + _SLAB.replace("V ", "float ").replace("VMIN", "wp::min").replace("VMAX", "wp::max") + """
    out[k] = tn <= tf ? tn : 3.4e38f;
}
return out;
"""
_SLAB_LANES = """
typedef float f4 __attribute__((vector_size(16)));
typedef int i4 __attribute__((vector_size(16)));
const float* b = (const float*)boxes.data + NODE_FLOATS * (long long)node;
f4 nx, fx, ny, fy, nz, fz;
__builtin_memcpy(&nx, b + 4 * flip_x, 16);
__builtin_memcpy(&fx, b + 4 * (1 - flip_x), 16);
__builtin_memcpy(&ny, b + 8 + 4 * flip_y, 16);
__builtin_memcpy(&fy, b + 8 + 4 * (1 - flip_y), 16);
__builtin_memcpy(&nz, b + 16 + 4 * flip_z, 16);
__builtin_memcpy(&fz, b + 16 + 4 * (1 - flip_z), 16);
const f4 vox = {o[0], o[0], o[0], o[0]}, voy = {o[1], o[1], o[1], o[1]};
const f4 voz = {o[2], o[2], o[2], o[2]};
const f4 vix = {inv[0], inv[0], inv[0], inv[0]}, viy = {inv[1], inv[1], inv[1], inv[1]};
const f4 viz = {inv[2], inv[2], inv[2], inv[2]};
const f4 zero = {0.0f, 0.0f, 0.0f, 0.0f}, t_max = {tmax, tmax, tmax, tmax};
const f4 widen = {1.0000004f, 1.0000004f, 1.0000004f, 1.0000004f};
const f4 inf = {3.4e38f, 3.4e38f, 3.4e38f, 3.4e38f};
""" + _SLAB.replace("V ", "f4 ").replace("VMIN", "__builtin_ia32_minps").replace(
    "VMAX", "__builtin_ia32_maxps") + """
i4 in = tn <= tf;
f4 r = (f4)(((i4)tn & in) | ((i4)inf & ~in));
return wp::vec_t<4, float>(r[0], r[1], r[2], r[3]);
"""


def slab_snippet(lanes: bool = True) -> str:
    """The native code of :func:`node_entry`: SSE lanes on an x86 CPU, one lane at a time on
    CUDA and other CPUs (and everywhere with ``lanes=False``, which the tests compare)."""
    scalar = _SLAB_SCALAR.replace("NODE_FLOATS", str(4 * NODE_ROWS))
    if not lanes:
        return scalar
    lanes_code = _SLAB_LANES.replace("NODE_FLOATS", str(4 * NODE_ROWS))
    return (f"#if !defined(__CUDA_ARCH__) && defined(__SSE__)\n{lanes_code}\n#else\n"
            f"{scalar}\n#endif\n")


@wp.func_native(slab_snippet())
def node_entry(boxes: wp.array(dtype=wp.vec4f), node: int, o: wp.vec3f, inv: wp.vec3f,
               flip_x: int, flip_y: int, flip_z: int, tmax: wp.float32) -> wp.vec4f:
    """The entry distance of each of node's four children along o + t·d, inv = 1/d (+inf
    where the ray misses it or enters past tmax): the near planes picked by the signs of
    the direction (``flip_*``), entry max(near, 0), exit min(far, tmax) widened by 2γ3
    (pbrt-v4's conservative slab test)."""
    ...


# The watertight test of Woop, Benthin and Wald (2013) on a leaf block's four triangles.
# On an x86 CPU in SSE lanes, like the slab test (then 1.16-1.19x a closest-hit query's speed
# on camera rays, 1.0-1.07x on random ones): Warp's code for the same math picks the lanes
# apart for the inside test.
# Each product is its own statement and contraction is off, so no multiply-add is fused and
# the bits are Warp's own (the inside test's min and max see no NaN: vertices are finite).
# Woop's arithmetic after the loads, the same text for one lane (V = float) and for four
# (V = f4), so the two codes cannot drift apart: ax..cz are the vertices less the origin's
# components, sheared below; vs* hold the shear.
_WOOP = """
V m = vsx * az; ax = ax - m; m = vsy * az; ay = ay - m;
m = vsx * bz; bx = bx - m; m = vsy * bz; by = by - m;
m = vsx * cz; cx = cx - m; m = vsy * cz; cy = cy - m;
V p = cx * by, q = cy * bx; V u = p - q;
p = ax * cy; q = ay * cx; V v = p - q;
p = bx * ay; q = by * ax; V w = p - q;
V det = u + v; det = det + w;
V s1 = vsz * az, s2 = vsz * bz, s3 = vsz * cz;
V t1 = u * s1, t2 = v * s2, t3 = w * s3;
V tt = t1 + t2; tt = tt + t3;
V lo = VMIN(VMIN(u, v), w), hi = VMAX(VMAX(u, v), w);
V inv = one / det;
V t = tt * inv;
"""
_LEAF_SCALAR = """
#if defined(__clang__)
#pragma clang fp contract(off)
#endif
const float* b = (const float*)tris.data + BLOCK_FLOATS * (long long)block;
const float vsx = sx, vsy = sy, vsz = sz, one = 1.0f;
for (int k = 0; k < 4; ++k) {
    float ax = b[4 * kx + k] - ox, ay = b[4 * ky + k] - oy, az = b[4 * kz + k] - oz;
    float bx = b[12 + 4 * kx + k] - ox, by = b[12 + 4 * ky + k] - oy;
    float bz = b[12 + 4 * kz + k] - oz;
    float cx = b[24 + 4 * kx + k] - ox, cy = b[24 + 4 * ky + k] - oy;
    float cz = b[24 + 4 * kz + k] - oz;
""" + _WOOP.replace("V ", "float ").replace("VMIN", "wp::min").replace("VMAX", "wp::max") + """
    out.data[0][k] = (lo < 0.0f && hi > 0.0f) ? 3.4e38f : (t > 0.0f ? t : 3.4e38f);
    out.data[1][k] = u * inv;
    out.data[2][k] = v * inv;
}
"""
_LEAF_LANES = """
#pragma clang fp contract(off)
typedef float f4 __attribute__((vector_size(16)));
typedef int i4 __attribute__((vector_size(16)));
const float* b = (const float*)tris.data + BLOCK_FLOATS * (long long)block;
f4 ax, ay, az, bx, by, bz, cx, cy, cz;
__builtin_memcpy(&ax, b + 4 * kx, 16);
__builtin_memcpy(&ay, b + 4 * ky, 16);
__builtin_memcpy(&az, b + 4 * kz, 16);
__builtin_memcpy(&bx, b + 12 + 4 * kx, 16);
__builtin_memcpy(&by, b + 12 + 4 * ky, 16);
__builtin_memcpy(&bz, b + 12 + 4 * kz, 16);
__builtin_memcpy(&cx, b + 24 + 4 * kx, 16);
__builtin_memcpy(&cy, b + 24 + 4 * ky, 16);
__builtin_memcpy(&cz, b + 24 + 4 * kz, 16);
const f4 vox = {ox, ox, ox, ox}, voy = {oy, oy, oy, oy}, voz = {oz, oz, oz, oz};
const f4 vsx = {sx, sx, sx, sx}, vsy = {sy, sy, sy, sy}, vsz = {sz, sz, sz, sz};
const f4 one = {1.0f, 1.0f, 1.0f, 1.0f}, zero = {0.0f, 0.0f, 0.0f, 0.0f};
const f4 inf = {3.4e38f, 3.4e38f, 3.4e38f, 3.4e38f};
ax = ax - vox; ay = ay - voy; az = az - voz;
bx = bx - vox; by = by - voy; bz = bz - voz;
cx = cx - vox; cy = cy - voy; cz = cz - voz;
""" + _WOOP.replace("V ", "f4 ").replace("VMIN", "__builtin_ia32_minps").replace(
    "VMAX", "__builtin_ia32_maxps") + """
i4 keep = (t > zero) & ~((lo < zero) & (hi > zero));
f4 r = (f4)(((i4)t & keep) | ((i4)inf & ~keep));
f4 w0 = u * inv, w1 = v * inv;
for (int k = 0; k < 4; ++k) {
    out.data[0][k] = r[k];
    out.data[1][k] = w0[k];
    out.data[2][k] = w1[k];
}
"""

mat34f = wp.types.matrix(shape=(3, 4), dtype=wp.float32)


def leaf_snippet(lanes: bool = True) -> str:
    """The native code of :func:`leaf_hits`: SSE lanes on an x86 CPU, one lane at a time
    elsewhere (and everywhere with ``lanes=False``, which the tests compare)."""
    scalar = _LEAF_SCALAR.replace("BLOCK_FLOATS", str(4 * BLOCK_ROWS))
    head = "wp::mat_t<3, 4, float> out;\n{\n"
    tail = "}\nreturn out;\n"
    if not lanes:
        return head + scalar + tail
    lanes_code = _LEAF_LANES.replace("BLOCK_FLOATS", str(4 * BLOCK_ROWS))
    return (head + "#if !defined(__CUDA_ARCH__) && defined(__SSE__)\n" + lanes_code
            + "#else\n" + scalar + "#endif\n" + tail)


@wp.func_native(leaf_snippet())
def leaf_hits(tris: wp.array(dtype=wp.vec4f), block: int, kx: int, ky: int, kz: int,
              ox: wp.float32, oy: wp.float32, oz: wp.float32, sx: wp.float32,
              sy: wp.float32, sz: wp.float32) -> mat34f:
    """Rows t, w0, w1 over the block's four triangles for the sheared ray (kx, ky, kz: the
    permuted axes; o: the origin's permuted components; s: the shear): t = +inf where a
    lane is missed (the edge functions of mixed signs, or t ≤ 0 or NaN)."""
    ...
