"""Rasterizer kernels: projection, classification and binning of triangles (Warp).

``raster_vertices`` snaps the vertices to the fixed-point screen grid (:mod:`kernels.raster`),
``raster_bin_count`` rejects, culls and counts each triangle's tiles, or lists it for the
host's clipper, ``raster_project`` places the vertices the clipper made, and
``raster_bin_write`` fills the per-tile lists that :mod:`kernels.raster_shade` walks.
"""

import warp as wp

from kernels.codes import NO_XY
from kernels.raster import (BLOCK, HALF_SUB, SUB, SUB_BITS, SUB_F, Bins, MeshArrays,
                            ScreenVerts, Viewport, edge_fn, edge_threshold, pixel_centre,
                            tile_range)

wp.set_module_options({"enable_backward": False})

# Outcodes of a clip-space point: the frustum planes it lies outside of.
OUT_LEFT = wp.constant(1)
OUT_RIGHT = wp.constant(2)
OUT_BOTTOM = wp.constant(4)
OUT_TOP = wp.constant(8)
OUT_FAR = wp.constant(16)
OUT_NEAR = wp.constant(32)


@wp.func
def outcode(c: wp.vec4) -> int:
    """Bits of the six frustum planes that clip-space point c lies outside of."""
    w = c[3]
    code = 0
    if c[0] < -w:
        code = code | OUT_LEFT
    if c[0] > w:
        code = code | OUT_RIGHT
    if c[1] < -w:
        code = code | OUT_BOTTOM
    if c[1] > w:
        code = code | OUT_TOP
    if c[2] > w:
        code = code | OUT_FAR
    if c[2] < -w or w <= 0.0:
        code = code | OUT_NEAR
    return code


@wp.func
def needs_clip(c: wp.vec4, vp: Viewport) -> bool:
    """Behind the near plane, or so far off screen (guard band) that fixed point overflows."""
    w = c[3]
    return c[2] < -w or w <= 0.0 or wp.abs(c[0]) > vp.guard_x * w or wp.abs(c[1]) > vp.guard_y * w


@wp.func
def to_fixed(c: wp.vec4, vp: Viewport) -> wp.vec2i:
    """Clip space → pixel coordinates (x right, y down) in 1/256 pixel, rounded."""
    iw = 1.0 / c[3]
    px = (c[0] * iw * 0.5 + 0.5) * float(vp.width)
    py = (0.5 - c[1] * iw * 0.5) * float(vp.height)
    return wp.vec2i(int(wp.round(px * SUB_F)), int(wp.round(py * SUB_F)))


@wp.func
def covers_pixel(a: wp.vec2i, b: wp.vec2i, c: wp.vec2i, x: int, y: int) -> bool:
    """Whether the centre of pixel (x, y) is inside triangle (a, b, c), clockwise on screen,
    under the top-left rule."""
    px = pixel_centre(x)
    py = pixel_centre(y)
    return (edge_fn(b, c, px, py) >= edge_threshold(b, c) and
            edge_fn(c, a, px, py) >= edge_threshold(c, a) and
            edge_fn(a, b, px, py) >= edge_threshold(a, b))


@wp.func
def pixel_box(a: wp.vec2i, b: wp.vec2i, c: wp.vec2i, vp: Viewport) -> wp.vec4i:
    """Inclusive range of pixels whose centres lie in the triangle's bounding box, clamped to
    the viewport (x0 > x1 or y0 > y1 when empty)."""
    lo_x = wp.min(wp.min(a[0], b[0]), c[0])
    hi_x = wp.max(wp.max(a[0], b[0]), c[0])
    lo_y = wp.min(wp.min(a[1], b[1]), c[1])
    hi_y = wp.max(wp.max(a[1], b[1]), c[1])
    x0 = wp.max((lo_x - HALF_SUB + SUB - 1) >> SUB_BITS, 0)
    x1 = wp.min((hi_x - HALF_SUB) >> SUB_BITS, vp.width - 1)
    y0 = wp.max((lo_y - HALF_SUB + SUB - 1) >> SUB_BITS, 0)
    y1 = wp.min((hi_y - HALF_SUB) >> SUB_BITS, vp.height - 1)
    return wp.vec4i(x0, y0, x1, y1)


@wp.func
def outside_frustum(pos: wp.array(dtype=wp.vec3), f: wp.vec3i, mvp: wp.mat44) -> bool:
    """All three corners outside one frustum plane: the triangle cannot be seen."""
    code = 63
    for k in range(3):
        p = pos[f[k]]
        code = code & outcode(mvp @ wp.vec4(p[0], p[1], p[2], 1.0))
    return code != 0


@wp.kernel
def raster_vertices(mesh: MeshArrays, vp: Viewport, mvp: wp.mat44, first: int, count: int,
                    sv: ScreenVerts):
    """Fixed-point screen position, NDC depth and 1/w of the vertices of block tid of
    [first, first + count) (NO_XY for one behind the near plane or beyond the guard band)."""
    start = first + wp.tid() * BLOCK
    for i in range(start, wp.min(start + BLOCK, first + count)):
        p = mesh.pos[i]
        c = mvp @ wp.vec4(p[0], p[1], p[2], 1.0)
        if needs_clip(c, vp):
            sv.xy[i] = wp.vec2i(NO_XY, NO_XY)
        else:
            sv.xy[i] = to_fixed(c, vp)
            sv.z[i] = c[2] / c[3]
            sv.inv_w[i] = 1.0 / c[3]


@wp.kernel
def raster_project(vp: Viewport, first: int, clip: wp.array(dtype=wp.vec4), sv: ScreenVerts):
    """Screen position of vertex first + tid made by clipping, from its clip coordinates."""
    c = clip[wp.tid()]
    i = first + wp.tid()
    sv.xy[i] = to_fixed(c, vp)
    sv.z[i] = c[2] / c[3]
    sv.inv_w[i] = 1.0 / c[3]


@wp.kernel
def raster_bin_count(mesh: MeshArrays, sv: ScreenVerts, vp: Viewport, mvp: wp.mat44,
                     first: int, count: int, chunk: int, cull: int, pieces: int, stamp: int,
                     bins: Bins):
    """Each triangle of block tid of [first, first + count): reject it, list it for the host
    clipper, or list it for drawing, stamp its vertices as used, and count the tiles its pixel
    box touches (row ``chunk`` of the counts; the chunk's lists start at ``first``)."""
    n_tiles = vp.tiles_x * vp.tiles_y
    start = first + wp.tid() * BLOCK
    for t in range(start, wp.min(start + BLOCK, first + count)):
        f = mesh.faces[t]
        a = sv.xy[f[0]]
        b = sv.xy[f[1]]
        c = sv.xy[f[2]]
        if a[0] == NO_XY or b[0] == NO_XY or c[0] == NO_XY:
            if pieces == 0 and not outside_frustum(mesh.pos, f, mvp):
                bins.clip[first + wp.atomic_add(bins.counts, chunk, n_tiles + 1, 1)] = t
            continue
        box = pixel_box(a, b, c, vp)
        if box[0] > box[2] or box[1] > box[3]:          # no pixel centre in its box
            continue
        area = edge_fn(a, b, wp.int64(c[0]), wp.int64(c[1]))
        if area == wp.int64(0) or (cull == 1 and area > wp.int64(0)):   # > 0: back-facing
            continue
        if box[0] == box[2] and box[1] == box[3]:       # one candidate pixel: test it now
            if area < wp.int64(0):
                if not covers_pixel(a, c, b, box[0], box[1]):
                    continue
            elif not covers_pixel(a, b, c, box[0], box[1]):
                continue
        k = first + wp.atomic_add(bins.counts, chunk, n_tiles, 1)
        bins.tri[k] = t
        bins.box[k] = box
        sv.used[f[0]] = stamp       # the same value from any thread: order does not matter
        sv.used[f[1]] = stamp
        sv.used[f[2]] = stamp
        r = tile_range(box, vp)
        for ty in range(r[1], r[3] + 1):
            for tx in range(r[0], r[2] + 1):
                wp.atomic_add(bins.counts, chunk, ty * vp.tiles_x + tx, 1)


@wp.kernel
def raster_bin_write(bins: Bins, vp: Viewport, first: int, count: int, chunk: int,
                     cursor: wp.array2d(dtype=wp.int32), lists: wp.array(dtype=wp.int32)):
    """Append each draw-list entry of block tid of [first, first + count) to the list of every
    tile its box touches."""
    start = first + wp.tid() * BLOCK
    for e in range(start, wp.min(start + BLOCK, first + count)):
        r = tile_range(bins.box[e], vp)
        for ty in range(r[1], r[3] + 1):
            for tx in range(r[0], r[2] + 1):
                lists[wp.atomic_add(cursor, chunk, ty * vp.tiles_x + tx, 1)] = e
