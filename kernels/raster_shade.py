"""Rasterizer kernels: lighting, visibility and shading of the binned triangles (Warp).

``raster_gouraud`` lights the vertices for Gouraud shading, ``raster_tiles`` z-buffers each
screen tile's list (filled by :mod:`kernels.raster_bin`), and ``raster_shade`` shades each
pixel from its visible triangle.

Interpolation. The text fills a triangle along scanlines: the end values of a scanline are
interpolated along the edges in Y (eq. 9), then along the scanline in X (eq. 7–8). Both steps
are linear in screen space, so the result is the affine function of (X, Y) that takes the
vertex values at the vertices: exactly the screen-space barycentric interpolation
``I = Σ w_i I_i`` with ``w_i`` the edge functions divided by twice the area, which is what is
computed here (a pixel at a vertex gets the vertex value; second differences along a scanline
vanish). With ``persp`` set, the weights are divided by the clip w and renormalised
(perspective-correct interpolation, as tinyrenderer and OpenGL's ``smooth`` do).
"""

import warp as wp

from kernels.codes import SHADE_FLAT, SHADE_GOURAUD
from kernels.raster import (BLOCK, SUB, Bins, Lighting, Materials, MeshArrays, ScreenVerts,
                            Viewport, edge_fn, edge_threshold, oriented, pixel_centre)
from kernels.shading import light_falloff, reflection_model

wp.set_module_options({"enable_backward": False})

DEPTH_CLEAR = wp.constant(3.0)            # beyond the far plane (NDC z <= 1)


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
