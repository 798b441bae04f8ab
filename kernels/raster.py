"""Triangle rasterization with flat, Gouraud and Phong shading: what the kernels share.

The pipeline of the source text, sections 2–3, in seven kernels over two modules, launched
in this order by :class:`spectral.raster.rasterizer.Rasterizer`:

- :mod:`kernels.raster_bin`, projection and binning:

  - ``raster_vertices`` — model-view-projection to clip space, snapping to the fixed-point
    screen grid;
  - ``raster_bin_count`` — per triangle: trivial reject, back-face culling, the pixel box
    (a sub-pixel triangle whose box holds one pixel centre is tested against it at once), the
    number of screen tiles it touches; a triangle that crosses the near plane (or the guard
    band) is listed for the host, which clips it in clip space; its pieces come back here;
  - ``raster_project`` — screen positions of the vertices that clipping made;

- :mod:`kernels.raster_shade`: ``raster_gouraud`` — for Gouraud, the intensity at the vertices
  of the triangles that are drawn, by the reflection model eq. (1)–(5) (``kernels.shading``)
  with the vertex normal of eq. (6);
- :mod:`kernels.raster_bin`: ``raster_bin_write`` — each drawn triangle into the list of every
  tile it touches;
- :mod:`kernels.raster_shade`, visibility and shading:

  - ``raster_tiles`` — one thread per screen tile walks its triangles: fill rule, z-buffer;
  - ``raster_shade`` — one thread per tile shades each pixel from its visible triangle: flat
    (one colour per face from its face normal), Gouraud (vertex intensities interpolated) or
    Phong (normal interpolated, renormalised, the model evaluated per pixel).

This module holds the structs the host fills, the fixed-point constants and the edge functions
both stages evaluate, so that binning and drawing agree bit for bit on which pixels a triangle
covers.

Each pixel belongs to exactly one tile and so to one thread: no two triangles write a pixel at
once, and the image does not depend on the number of threads or tiles.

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

wp.set_module_options({"enable_backward": False})

SUB_BITS = wp.constant(8)                 # fixed point: 1/256 pixel
SUB = wp.constant(256)
SUB_F = wp.constant(256.0)
HALF_SUB = wp.constant(128)
# Items (vertices, triangles) per thread: a CPU thread's start-up, copying the struct
# arguments, costs about as much as a vertex, so each thread takes a run of them.
BLOCK = wp.constant(64)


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
    atten: int                 # kernels.codes ATTEN_* (kernels.shading.light_falloff)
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
    xy: wp.array(dtype=wp.vec2i)           # fixed-point pixel coordinates, or codes.NO_XY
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
def tile_range(box: wp.vec4i, vp: Viewport) -> wp.vec4i:
    """Inclusive range of tiles (tx0, ty0, tx1, ty1) that a pixel box touches."""
    return wp.vec4i(box[0] >> vp.tile_shift, box[1] >> vp.tile_shift, box[2] >> vp.tile_shift,
                    box[3] >> vp.tile_shift)
