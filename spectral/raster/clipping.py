"""Clipping of triangles in clip space (Sutherland–Hodgman, numpy) for the rasterizer.

The kernels (:mod:`kernels.raster_bin`) draw triangles whose corners all have a fixed-point
screen position; the few that cross the near plane, or reach so far off screen (beyond the
guard band) that fixed point would overflow, come here. They are cut against those planes in
clip space, where positions, normals and colours are linear, and fanned back into triangles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kernels.codes import NO_XY

ATTRIBUTES = ("pos", "nrm", "col")      # vertex attributes carried through the clipping


def _plane_dist(c: np.ndarray, plane) -> np.ndarray:
    # written out (not a matmul) so the same point always gives the same bits
    return c[..., 0] * plane[0] + c[..., 1] * plane[1] + c[..., 2] * plane[2] + c[..., 3] * plane[3]


def _lex_greater(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros(a.shape[:-1], bool)
    decided = np.zeros_like(out)
    for k in range(a.shape[-1]):
        gt, lt = a[..., k] > b[..., k], a[..., k] < b[..., k]
        out |= ~decided & gt
        decided |= gt | lt
    return out


def clip_polygons(verts: np.ndarray, orig: np.ndarray, planes) -> tuple:
    """Sutherland–Hodgman clipping of triangles in clip space against planes p·c >= 0.

    Parameters
    ----------
    verts : (K, 3, D) — clip coordinates in ``[..., :4]``, attributes after them (clipped
        linearly, as clip space is linear in the attributes).
    orig : (K, 3) int — the mesh vertex each corner is; kept for corners that survive, −1 for
        vertices the clipping makes.
    planes : sequence of 4-vectors.

    Returns
    -------
    (P, O, n): (K, 3 + len(planes), D) polygon vertices, their origins, and vertex counts.
    An edge is cut with its end points in a fixed (lexicographic) order, so two triangles that
    share the edge make bit-identical new vertices: no crack along a clipped edge.
    """
    k, _, d = verts.shape
    maxv = 3 + len(planes)
    P = np.zeros((k, maxv, d))
    P[:, :3] = verts
    O = np.full((k, maxv), -1, np.int64)
    O[:, :3] = orig
    n = np.full(k, 3)
    slots = np.arange(maxv)[None, :]
    rows = np.arange(k)[:, None]
    for plane in planes:
        valid = slots < n[:, None]
        nxt = np.where(slots + 1 < n[:, None], slots + 1, 0)
        Pn = P[rows, nxt]
        dist, dist_n = _plane_dist(P, plane), _plane_dist(Pn, plane)
        inside, inside_n = dist >= 0, dist_n >= 0
        keep = valid & inside
        cut = valid & (inside != inside_n)
        swap = _lex_greater(P[..., :4], Pn[..., :4])[..., None]
        A, B = np.where(swap, Pn, P), np.where(swap, P, Pn)
        dA, dB = _plane_dist(A, plane), _plane_dist(B, plane)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(cut, dA / (dA - dB), 0.0)[..., None]
        X = A + t * (B - A)
        cnt = keep.astype(np.int64) + cut
        at = np.cumsum(cnt, 1) - cnt
        Q = np.zeros_like(P)
        QO = np.full_like(O, -1)
        r, s = np.nonzero(keep)
        Q[r, at[r, s]] = P[r, s]
        QO[r, at[r, s]] = O[r, s]
        r, s = np.nonzero(cut)
        Q[r, at[r, s] + keep[r, s]] = X[r, s]
        P, O, n = Q, QO, cnt.sum(1)
    return P, O, n


@dataclass
class ClipPieces:
    """The triangles that clipping made and the vertices it added (new vertex k is number
    ``first + k`` of the rasterizer's vertex arrays)."""

    faces: np.ndarray           # (T, 3) int32: kept mesh vertices or new ones
    source: np.ndarray          # (T,) int32: the triangle each piece comes from
    clip: np.ndarray            # (K, 4) float64: clip coordinates of the new vertices
    attributes: dict            # name in ATTRIBUTES → (K, 3) float64, interpolated
    material: np.ndarray        # (K,) int32: the material of each new vertex's triangle


def clip_triangles(verts: dict, faces: np.ndarray, ids: np.ndarray, mvp: np.ndarray,
                   guard: tuple[float, float], first: int) -> ClipPieces:
    """Clip triangles ``faces`` (numbered ``ids``) against the near plane and the guard band
    (``guard``: its half-widths in NDC, |x/w| and |y/w|, doubled) and fan the polygons back
    into triangles.

    ``verts`` are the rasterizer's vertex arrays (``pos``, ``nrm``, ``col``, ``mat`` and the
    kernels' fixed-point ``xy``). A corner that survives unclipped keeps its vertex if the
    kernels could project it; otherwise it is remade, with the new vertices, from ``first`` on.
    """
    pos = verts["pos"][faces].astype(np.float64)
    # written out, not a matmul (whose blocking may round rows differently): a vertex
    # shared by two clipped triangles must get the same clip coordinates in both
    clip = np.stack([pos[..., 0] * m[0] + pos[..., 1] * m[1] + pos[..., 2] * m[2] + m[3]
                     for m in mvp], -1)
    data = np.concatenate([clip] + [verts[n][faces].astype(np.float64) for n in ATTRIBUTES], -1)
    gx, gy = 0.5 * guard[0], 0.5 * guard[1]
    planes = [(0, 0, 1, 1), (1, 0, 0, gx), (-1, 0, 0, gx), (0, 1, 0, gy), (0, -1, 0, gy)]
    P, O, n = clip_polygons(data, faces, planes)
    live = np.arange(P.shape[1])[None, :] < n[:, None]
    # a corner kept as it is must have a screen position; else it is remade from P
    kept_ok = np.zeros_like(live)
    kept_ok[O >= 0] = verts["xy"][O[O >= 0], 0] != NO_XY
    new = live & ~kept_ok
    n_new = int(new.sum())
    vid = np.where(new, 0, O)
    vid[new] = first + np.arange(n_new)
    tris, src = [], []
    for i in range(1, P.shape[1] - 1):
        sel = n > i + 1
        tris.append(np.stack([vid[sel, 0], vid[sel, i], vid[sel, i + 1]], 1))
        src.append(ids[sel])
    rows = P[new]
    attributes = {name: rows[:, 4 + 3 * k:7 + 3 * k] for k, name in enumerate(ATTRIBUTES)}
    material = np.broadcast_to(verts["mat"][faces[:, 0]][:, None], O.shape)[new]
    return ClipPieces(np.concatenate(tris).astype(np.int32), np.concatenate(src).astype(np.int32),
                      rows[:, :4], attributes, material)
