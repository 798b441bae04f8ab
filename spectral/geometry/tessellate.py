"""Scene shapes as triangles, for the rasterizer (numpy, no Warp).

The ray tracer intersects spheres, boxes and planes exactly; a rasterizer can only draw
triangles, so :func:`tessellate` turns those shapes into a :class:`MeshData` in world space.
Prisms and lenses are left out: their flat-and-curved faces are for the tracer's optics, and
the rasterizer skips them with a warning.
"""

from __future__ import annotations

import numpy as np

from spectral.geometry.meshes import MeshData, box, icosphere, transform_mesh
from spectral.scene import Box, Plane, Sphere

SPHERE_SUBDIVISIONS = 4          # 5,120 triangles: a smooth silhouette at a few hundred pixels
DISK_SIDES = 64
INFINITE_PLANE_M = 1e3           # an unbounded plane is drawn as a square this wide


def tessellate(obj) -> MeshData | None:
    """The scene shape ``obj`` as world-space triangles (its ``transform`` applied), or None
    for a shape the rasterizer cannot draw (prisms, lenses; a mesh object is loaded from its
    file instead)."""
    if isinstance(obj, Sphere):
        mesh = transform_mesh(icosphere(SPHERE_SUBDIVISIONS, obj.radius), _translate(obj.center))
    elif isinstance(obj, Box):
        mesh = transform_mesh(box(obj.size), _translate(obj.center))
    elif isinstance(obj, Plane):
        mesh = plane_mesh(obj)
    else:
        return None
    return transform_mesh(mesh, obj.transform.matrix())


def plane_mesh(obj) -> MeshData:
    """A scene plane as triangles (before its transform): a disk of 64 sides, a rectangle, or
    for an infinite plane a square of 1 km; the faces' normal is the plane's."""
    n = np.asarray(obj.normal, float)
    n /= np.linalg.norm(n)
    u = np.asarray(obj.u_axis, float) if obj.u_axis is not None else np.cross(
        n, [0, 0, 1] if abs(n[1]) > 0.9 else [0, 1, 0])
    u = u - n * (u @ n)
    u /= np.linalg.norm(u)
    w = np.cross(n, u)
    p0 = np.asarray(obj.point, float)
    if obj.radius is not None:
        k = DISK_SIDES
        a = 2 * np.pi * np.arange(k) / k
        rim = p0 + obj.radius * (np.cos(a)[:, None] * u + np.sin(a)[:, None] * w)
        v = np.vstack([p0, rim])
        f = np.stack([np.zeros(k, int), 1 + np.arange(k), 1 + (np.arange(k) + 1) % k], 1)
        return MeshData(v, f.astype(np.int32), name="disk")
    su, sw = obj.size if obj.size is not None else (INFINITE_PLANE_M, INFINITE_PLANE_M)
    # counter-clockwise in (u, w), and u × w = n: the faces' normal is the plane's
    c = [p0 + su / 2 * du * u + sw / 2 * dw * w for du, dw in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    return MeshData(np.asarray(c), np.array([[0, 1, 2], [0, 2, 3]], np.int32), name="plane")


def _translate(t) -> np.ndarray:
    """The 4×4 matrix of a translation by ``t``."""
    m = np.eye(4)
    m[:3, 3] = t
    return m
