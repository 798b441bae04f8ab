"""Triangle rasterization with flat, Gouraud and Phong shading (Warp kernels).

The pipeline of the source text, sections 2–3, in seven kernels:

1. ``raster_vertices`` — model-view-projection to clip space, snapping to the fixed-point
   screen grid;
2. ``raster_bin_count`` — per triangle: trivial reject, back-face culling, the pixel box
   (a sub-pixel triangle whose box holds one pixel centre is tested against it at once), the
   number of screen tiles it touches; a triangle that crosses the near plane (or the guard
   band) is listed for the host, which clips it in clip space; its pieces come back here;
3. ``raster_project`` — screen positions of the vertices that clipping made;
   ``raster_gouraud`` — for Gouraud, the intensity at the vertices of the triangles that are
   drawn, by the reflection model eq. (1)–(5) (``kernels.shading``) with the vertex normal
   of eq. (6);
4. ``raster_bin_write`` — each drawn triangle into the list of every tile it touches;
5. ``raster_tiles`` — one thread per screen tile walks its triangles: fill rule, z-buffer;
6. ``raster_shade`` — one thread per tile shades each pixel from its visible triangle: flat
   (one colour per face from its face normal), Gouraud (vertex intensities interpolated) or
   Phong (normal interpolated, renormalised, the model evaluated per pixel).

Each pixel belongs to exactly one tile and so to one thread: no two triangles write a pixel at
once, and the image does not depend on the number of threads or tiles.

Interpolation. The text fills a triangle along scanlines: the end values of a scanline are
interpolated along the edges in Y (eq. 9), then along the scanline in X (eq. 7–8). Both steps
are linear in screen space, so the result is the affine function of (X, Y) that takes the
vertex values at the vertices: exactly the screen-space barycentric interpolation
``I = Σ w_i I_i`` with ``w_i`` the edge functions divided by twice the area, which is what is
computed here (a pixel at a vertex gets the vertex value; second differences along a scanline
vanish). With ``persp`` set, the weights are divided by the clip w and renormalised
(perspective-correct interpolation, as tinyrenderer and OpenGL's ``smooth`` do).

Fixed point and fill rule. Vertices are snapped to 1/256 pixel and edge functions are exact
64-bit integers, evaluated at pixel centres (i + 0.5, j + 0.5). A centre exactly on an edge
belongs to the triangle only if the edge is a top or a left edge (Direct3D/OpenGL top-left
rule), so triangles that share an edge leave no gap and draw no pixel twice. Ties in depth go
to the lower triangle index, so the visible triangle is unique.

Screen coordinates: x right, y down, row 0 at the top. A triangle whose edge functions are
positive inside runs clockwise on screen; a triangle that is counter-clockwise in the world
seen from the eye (front-facing) is counter-clockwise on screen and is reordered.
"""

import warp as wp

from kernels.shading import light_falloff, reflection_model

wp.set_module_options({"enable_backward": False})

SUB_BITS = wp.constant(8)                 # fixed point: 1/256 pixel
SUB = wp.constant(256)
SUB_F = wp.constant(256.0)
HALF_SUB = wp.constant(128)
DEPTH_CLEAR = wp.constant(3.0)            # beyond the far plane (NDC z <= 1)
# Items (vertices, triangles) per thread: a CPU thread's start-up, copying the struct
# arguments, costs about as much as a vertex, so each thread takes a run of them.
BLOCK = wp.constant(64)

SHADE_FLAT = wp.constant(0)
SHADE_GOURAUD = wp.constant(1)
SHADE_PHONG = wp.constant(2)

# Outcodes of a clip-space point: the frustum planes it lies outside of.
OUT_LEFT = wp.constant(1)
OUT_RIGHT = wp.constant(2)
OUT_BOTTOM = wp.constant(4)
OUT_TOP = wp.constant(8)
OUT_FAR = wp.constant(16)
OUT_NEAR = wp.constant(32)

# xy of a vertex that the rasterizer cannot project (its triangles go to the host clipper)
NO_XY = wp.constant(1 << 30)


@wp.struct
class Viewport:
    width: int
    height: int
    tile: int                  # tile edge in pixels, 2^tile_shift
    tile_shift: int
    tile_order: wp.array(dtype=wp.int32)   # tiles in launch order (rows interleaved, so that
                                           # contiguous ranges of it balance the work)
    tiles_x: int
    tiles_y: int
    guard_x: float             # guard band, NDC units (|x/w| beyond it needs clipping)
    guard_y: float


@wp.struct
class Lighting:
    eye: wp.vec3
    forward: wp.vec3
    ortho: int                 # 1: the view direction is -forward everywhere
    ambient: wp.vec3           # Ia per channel, eq. (4)
    light_pos: wp.array(dtype=wp.vec3)
    light_rgb: wp.array(dtype=wp.vec3)     # I per channel
    n_lights: int
    atten: int                 # kernels.shading ATTEN_*
    atten_k: float             # eq. (5)'s k


@wp.struct
class Materials:
    ka: wp.array(dtype=float)
    kd: wp.array(dtype=float)
    ks: wp.array(dtype=float)
    p: wp.array(dtype=float)


@wp.struct
class MeshArrays:
    pos: wp.array(dtype=wp.vec3)           # world space
    nrm: wp.array(dtype=wp.vec3)           # vertex normals, eq. (6)
    col: wp.array(dtype=wp.vec3)           # surface colour C per vertex (RGB)
    mat: wp.array(dtype=wp.int32)          # material index per vertex
    faces: wp.array(dtype=wp.vec3i)        # raster triangles: the mesh's, then clipped pieces
    face_src: wp.array(dtype=wp.int32)     # piece n_faces + k comes from face face_src[k]
    face_id: wp.array(dtype=wp.int32)      # the caller's number of each face (faces may be
                                           # stored in another order, for memory locality)
    n_faces: int                           # number of the mesh's own faces


@wp.struct
class ScreenVerts:
    xy: wp.array(dtype=wp.vec2i)           # fixed-point pixel coordinates, or NO_XY
    z: wp.array(dtype=float)               # NDC depth
    inv_w: wp.array(dtype=float)           # 1 / clip w, for perspective correction
    i_front: wp.array(dtype=wp.vec3)       # Gouraud: intensity at the vertex, eq. (4)/(5)
    i_back: wp.array(dtype=wp.vec3)        # ... for a face seen from behind (normal negated)
    used: wp.array(dtype=wp.int32)         # = this frame's stamp: a drawn triangle uses it


@wp.struct
class Bins:
    tri: wp.array(dtype=wp.int32)          # compact list of triangles to draw, per chunk
    box: wp.array(dtype=wp.vec4i)          # their pixel boxes
    clip: wp.array(dtype=wp.int32)         # triangles for the host clipper, per chunk
    counts: wp.array2d(dtype=wp.int32)     # [chunk, tile] entries; [chunk, n_tiles] drawn,
                                           # [chunk, n_tiles + 1] to clip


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
def pixel_centre(i: int) -> wp.int64:
    """Fixed-point coordinate of the centre of pixel i: (i + 0.5)·256."""
    return wp.int64(i) * wp.int64(SUB) + wp.int64(HALF_SUB)


@wp.func
def edge_fn(a: wp.vec2i, b: wp.vec2i, px: wp.int64, py: wp.int64) -> wp.int64:
    """Twice the signed area of (a, b, p): positive when p is inside for a clockwise
    (on screen) triangle. Exact in 64 bits for coordinates below 2^28."""
    return (wp.int64(b[0]) - wp.int64(a[0])) * (py - wp.int64(a[1])) - (
        wp.int64(b[1]) - wp.int64(a[1])) * (px - wp.int64(a[0]))


@wp.func
def edge_threshold(a: wp.vec2i, b: wp.vec2i) -> wp.int64:
    """Top-left rule: a centre on edge a→b (E = 0) is inside only for a top edge (horizontal,
    running right) or a left edge (running up the screen); then E >= 0, else E >= 1."""
    dx = b[0] - a[0]
    dy = b[1] - a[1]
    if dy < 0 or (dy == 0 and dx > 0):
        return wp.int64(0)
    return wp.int64(1)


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
def oriented(f: wp.vec3i, xy: wp.array(dtype=wp.vec2i)):
    """The face's corners in the order whose edge functions are positive inside, twice its
    area (> 0, or <= 0 if degenerate), and 1 if it is back-facing (clockwise on screen)."""
    a = xy[f[0]]
    b = xy[f[1]]
    c = xy[f[2]]
    area = edge_fn(a, b, wp.int64(c[0]), wp.int64(c[1]))
    if area < wp.int64(0):      # counter-clockwise on screen: front-facing, swap to clockwise
        return wp.vec3i(f[0], f[2], f[1]), -area, 0
    return f, area, 1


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
def tile_range(box: wp.vec4i, vp: Viewport) -> wp.vec4i:
    """Inclusive range of tiles (tx0, ty0, tx1, ty1) that a pixel box touches."""
    return wp.vec4i(box[0] >> vp.tile_shift, box[1] >> vp.tile_shift, box[2] >> vp.tile_shift,
                    box[3] >> vp.tile_shift)


@wp.func
def outside_frustum(pos: wp.array(dtype=wp.vec3), f: wp.vec3i, mvp: wp.mat44) -> bool:
    """All three corners outside one frustum plane: the triangle cannot be seen."""
    code = 63
    for k in range(3):
        p = pos[f[k]]
        code = code & outcode(mvp @ wp.vec4(p[0], p[1], p[2], 1.0))
    return code != 0


@wp.func
def pixel_weights(a: wp.vec2i, b: wp.vec2i, c: wp.vec2i, area: wp.int64, x: int,
                  y: int) -> wp.vec3:
    """Screen-space barycentric weights of pixel (x, y)'s centre: eq. (7)–(9) in closed form."""
    px = pixel_centre(x)
    py = pixel_centre(y)
    inv = 1.0 / float(area)
    return wp.vec3(float(edge_fn(b, c, px, py)) * inv, float(edge_fn(c, a, px, py)) * inv,
                   float(edge_fn(a, b, px, py)) * inv)


@wp.func
def perspective_weights(w: wp.vec3, iw0: float, iw1: float, iw2: float) -> wp.vec3:
    """Screen-space weights → perspective-correct ones: w_i/w_clip,i renormalised."""
    q = wp.vec3(w[0] * iw0, w[1] * iw1, w[2] * iw2)
    return q / (q[0] + q[1] + q[2])


@wp.func
def blend3(w: wp.vec3, a: wp.vec3, b: wp.vec3, c: wp.vec3) -> wp.vec3:
    return a * w[0] + b * w[1] + c * w[2]


@wp.func
def view_dir(lit: Lighting, pos: wp.vec3):
    """(v, R): unit vector to the viewer and the distance R to the centre of projection."""
    to_eye = lit.eye - pos
    eye_dist = wp.length(to_eye)
    v = -lit.forward
    if lit.ortho == 0:
        v = to_eye / wp.max(eye_dist, 1.0e-20)
    return v, eye_dist


@wp.func
def light_term(lit: Lighting, i: int, pos: wp.vec3, n: wp.vec3, v: wp.vec3, eye_dist: float,
               colour: wp.vec3, kd: float, ks: float, p: float) -> wp.vec3:
    """Light i's part of eq. (5): I_l·(Kd·C·cos θ + Ks·cos^p α)·falloff."""
    d = lit.light_pos[i] - pos
    dist = wp.length(d)
    l = d / wp.max(dist, 1.0e-20)
    m = reflection_model(n, l, v, 1.0, ks, p)          # (cos θ, Ks·cos^p α), eq. (3)
    g = light_falloff(lit.atten, dist, eye_dist, lit.atten_k)
    return wp.cw_mul(lit.light_rgb[i], colour * (kd * m[0]) + wp.vec3(m[1])) * g


@wp.func
def shade_point(pos: wp.vec3, n: wp.vec3, colour: wp.vec3, ka: float, kd: float, ks: float,
                p: float, lit: Lighting) -> wp.vec3:
    """Eq. (4)/(5) in RGB: Ia·Ka·C + Σ_l I_l·(Kd·C·cos θ + Ks·cos^p α)·falloff.

    Ka and Kd take the surface colour C per channel, Ks does not (highlights have the light's
    colour); the light's I is per channel; falloff is eq. (5)'s 1/(R + k) or none.
    """
    v, eye_dist = view_dir(lit, pos)
    out = wp.cw_mul(lit.ambient, colour) * ka
    for i in range(lit.n_lights):
        out = out + light_term(lit, i, pos, n, v, eye_dist, colour, kd, ks, p)
    return out


@wp.func
def shade_sides(pos: wp.vec3, n: wp.vec3, colour: wp.vec3, ka: float, kd: float, ks: float,
                p: float, lit: Lighting):
    """shade_point for normal n and for −n (a face seen from behind), sharing the view."""
    v, eye_dist = view_dir(lit, pos)
    front = wp.cw_mul(lit.ambient, colour) * ka
    back = front
    for i in range(lit.n_lights):
        front = front + light_term(lit, i, pos, n, v, eye_dist, colour, kd, ks, p)
        back = back + light_term(lit, i, pos, -n, v, eye_dist, colour, kd, ks, p)
    return front, back


@wp.func
def shade_material(mats: Materials, m: int, lit: Lighting, pos: wp.vec3, n: wp.vec3,
                   colour: wp.vec3) -> wp.vec3:
    """shade_point with the coefficients of material m."""
    return shade_point(pos, n, colour, mats.ka[m], mats.kd[m], mats.ks[m], mats.p[m], lit)


@wp.func
def source_face(mesh: MeshArrays, t: int) -> int:
    """The mesh face a raster triangle draws (itself, or the face a clipped piece came from)."""
    if t >= mesh.n_faces:
        return mesh.face_src[t - mesh.n_faces]
    return t


@wp.func
def tile_rect(tile: int, vp: Viewport) -> wp.vec4i:
    """Pixels (x0, y0, x1, y1), inclusive, of screen tile ``tile`` (row-major)."""
    x0 = (tile % vp.tiles_x) * vp.tile
    y0 = (tile // vp.tiles_x) * vp.tile
    return wp.vec4i(x0, y0, wp.min(x0 + vp.tile, vp.width) - 1,
                    wp.min(y0 + vp.tile, vp.height) - 1)


@wp.func
def shade_pixel(mesh: MeshArrays, mats: Materials, lit: Lighting, sv: ScreenVerts, mode: int,
                persp: int, t: int, x: int, y: int):
    """Colour, shading normal and face of pixel (x, y), where triangle t is visible."""
    g, area, back = oriented(mesh.faces[t], sv.xy)
    w = pixel_weights(sv.xy[g[0]], sv.xy[g[1]], sv.xy[g[2]], area, x, y)
    if persp == 1:
        w = perspective_weights(w, sv.inv_w[g[0]], sv.inv_w[g[1]], sv.inv_w[g[2]])
    src = source_face(mesh, t)
    sign = 1.0 - 2.0 * float(back)          # two-sided: a face seen from behind turns round
    n = wp.normalize(blend3(w, mesh.nrm[g[0]], mesh.nrm[g[1]], mesh.nrm[g[2]])) * sign
    f = mesh.faces[src]
    if mode == SHADE_FLAT:                  # the face's normal, at its centroid
        a = mesh.pos[f[0]]
        b = mesh.pos[f[1]]
        c = mesh.pos[f[2]]
        n = wp.normalize(wp.cross(b - a, c - a)) * sign
        col = (mesh.col[f[0]] + mesh.col[f[1]] + mesh.col[f[2]]) / 3.0
        return shade_material(mats, mesh.mat[f[0]], lit, (a + b + c) / 3.0, n, col), n, src
    if mode == SHADE_GOURAUD:               # eq. (7)–(9): the vertices' intensities blended
        if back == 1:
            return blend3(w, sv.i_back[g[0]], sv.i_back[g[1]], sv.i_back[g[2]]), n, src
        return blend3(w, sv.i_front[g[0]], sv.i_front[g[1]], sv.i_front[g[2]]), n, src
    pos = blend3(w, mesh.pos[g[0]], mesh.pos[g[1]], mesh.pos[g[2]])
    col = blend3(w, mesh.col[g[0]], mesh.col[g[1]], mesh.col[g[2]])
    return shade_material(mats, mesh.mat[f[0]], lit, pos, n, col), n, src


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
def raster_gouraud(mesh: MeshArrays, mats: Materials, lit: Lighting, first: int, count: int,
                   stamp: int, sides: int, sv: ScreenVerts):
    """Gouraud's first step: the intensity at each vertex of block tid by eq. (1)–(5) with its
    vertex normal (sides = 2: also with the normal negated, for faces seen from behind).
    Only vertices of triangles that are drawn this frame are lit."""
    start = first + wp.tid() * BLOCK
    for i in range(start, wp.min(start + BLOCK, first + count)):
        if sv.used[i] != stamp:
            continue
        m = mesh.mat[i]
        if sides == 1:
            sv.i_front[i] = shade_material(mats, m, lit, mesh.pos[i], mesh.nrm[i], mesh.col[i])
        else:
            fr, bk = shade_sides(mesh.pos[i], mesh.nrm[i], mesh.col[i], mats.ka[m], mats.kd[m],
                                 mats.ks[m], mats.p[m], lit)
            sv.i_front[i] = fr
            sv.i_back[i] = bk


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


@wp.kernel
def raster_tiles(mesh: MeshArrays, sv: ScreenVerts, vp: Viewport, first: int, bins: Bins,
                 tile_start: wp.array(dtype=wp.int32), lists: wp.array(dtype=wp.int32),
                 zbuf: wp.array2d(dtype=float), tri_id: wp.array2d(dtype=wp.int32)):
    """Tile tile_order[first + tid]: z-buffer its triangles (nearest wins, ties to the lower
    index). The tile's pixels are written by this thread only."""
    tile = vp.tile_order[first + wp.tid()]
    r = tile_rect(tile, vp)
    x0 = r[0]
    y0 = r[1]
    x1 = r[2]
    y1 = r[3]
    for y in range(y0, y1 + 1):
        for x in range(x0, x1 + 1):
            zbuf[y, x] = DEPTH_CLEAR
            tri_id[y, x] = -1
    for k in range(tile_start[tile], tile_start[tile + 1]):
        e = lists[k]
        t = bins.tri[e]
        box = bins.box[e]
        g, area, back = oriented(mesh.faces[t], sv.xy)
        a = sv.xy[g[0]]
        b = sv.xy[g[1]]
        c = sv.xy[g[2]]
        bx0 = wp.max(box[0], x0)
        by0 = wp.max(box[1], y0)
        px = pixel_centre(bx0)
        py = pixel_centre(by0)
        e0 = edge_fn(b, c, px, py)      # weight of a, times twice the area
        e1 = edge_fn(c, a, px, py)
        e2 = edge_fn(a, b, px, py)
        t0 = edge_threshold(b, c)
        t1 = edge_threshold(c, a)
        t2 = edge_threshold(a, b)
        inv = 1.0 / float(area)
        za = sv.z[g[0]] * inv
        zb = sv.z[g[1]] * inv
        zc = sv.z[g[2]] * inv
        for y in range(by0, wp.min(box[3], y1) + 1):
            f0 = e0
            f1 = e1
            f2 = e2
            for x in range(bx0, wp.min(box[2], x1) + 1):
                if f0 >= t0 and f1 >= t1 and f2 >= t2:
                    z = float(f0) * za + float(f1) * zb + float(f2) * zc
                    zo = zbuf[y, x]
                    if z >= -1.0 and z <= 1.0 and (z < zo or (z == zo and t < tri_id[y, x])):
                        zbuf[y, x] = z
                        tri_id[y, x] = t
                f0 -= wp.int64(c[1] - b[1]) * wp.int64(SUB)
                f1 -= wp.int64(a[1] - c[1]) * wp.int64(SUB)
                f2 -= wp.int64(b[1] - a[1]) * wp.int64(SUB)
            e0 += wp.int64(c[0] - b[0]) * wp.int64(SUB)
            e1 += wp.int64(a[0] - c[0]) * wp.int64(SUB)
            e2 += wp.int64(b[0] - a[0]) * wp.int64(SUB)


@wp.kernel
def raster_shade(mesh: MeshArrays, mats: Materials, lit: Lighting, sv: ScreenVerts,
                 vp: Viewport, first: int, mode: int, persp: int, background: wp.vec3,
                 tri_id: wp.array2d(dtype=wp.int32), rgb: wp.array2d(dtype=wp.vec3),
                 normal: wp.array2d(dtype=wp.vec3), face: wp.array2d(dtype=wp.int32)):
    """Tile tile_order[first + tid]: shade each pixel from its visible triangle (flat,
    Gouraud or Phong)."""
    r = tile_rect(vp.tile_order[first + wp.tid()], vp)
    for y in range(r[1], r[3] + 1):
        for x in range(r[0], r[2] + 1):
            t = tri_id[y, x]
            if t < 0:
                rgb[y, x] = background
                normal[y, x] = wp.vec3(0.0)
                face[y, x] = -1
            else:
                c, n, src = shade_pixel(mesh, mats, lit, sv, mode, persp, t, x, y)
                rgb[y, x] = c
                normal[y, x] = n
                face[y, x] = mesh.face_id[src]
