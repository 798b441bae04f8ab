"""The analytic shapes, one entry per scene ``type``: how each is packed for the kernels,
whether it contains a point, its reference point, its bounds and its triangles.

The kernels intersect every shape in its own frame (:mod:`kernels.geometry` says which):
:meth:`ShapeType.pack` gives that frame (centre, rotation, uniform scale) and the shape's
parameters as plain numbers, which :mod:`spectral.device.pack` turns into a ``ShapeK``.
Meshes are not here: they go into one BVH (:mod:`spectral.device.pack`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from kernels import codes as C
from spectral.scene.model import Box, Lens, Plane, Prism, Sphere


@dataclass(frozen=True)
class PackedShape:
    """A shape as the kernels see it (``kernels.structs.ShapeK`` without its material)."""

    kind: int
    center: np.ndarray          # world position of the local origin
    rot: np.ndarray             # local → world rotation, columns the local axes
    scale: float
    a: tuple[float, float, float]
    b: tuple[float, float, float] = (0.0, 0.0, 0.0)
    closed: int = 1             # a solid whose inside is a medium


def rotation_scale(matrix4: np.ndarray) -> tuple[np.ndarray, float]:
    """The rotation and uniform scale of a transform's 3×3 part."""
    m = matrix4[:3, :3]
    s = float(np.cbrt(abs(np.linalg.det(m))))
    return m / s, s


def frame_from_normal(n: np.ndarray, u_hint: np.ndarray | None) -> np.ndarray:
    """Columns (u, n, v) with v = u × n: the local frame of a plane (local y = normal)."""
    n = n / np.linalg.norm(n)
    if u_hint is None:
        axes = np.eye(3)
        u_hint = axes[int(np.argmin(np.abs(axes @ n)))]
    u = np.asarray(u_hint, float) - np.dot(u_hint, n) * n
    if np.linalg.norm(u) < 1e-9:
        raise ValueError("u_axis is parallel to the normal")
    u /= np.linalg.norm(u)
    return np.stack([u, n, np.cross(u, n)], axis=1)


def frame_from_axis(axis: np.ndarray) -> np.ndarray:
    """A rotation whose third column (local z) is ``axis``."""
    z = axis / np.linalg.norm(axis)
    helper = np.array([0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def _to_world(obj, p) -> np.ndarray:
    m4 = obj.transform.matrix()
    return m4[:3, :3] @ np.asarray(p, float) + m4[:3, 3]


def _local(obj, point) -> tuple[np.ndarray, float]:
    """``point`` in the object's untransformed coordinates, and the transform's scale."""
    m4 = obj.transform.matrix()
    rot, scale = rotation_scale(m4)
    return rot.T @ (np.asarray(point, float) - m4[:3, 3]) / scale, scale


def _corners_bounds(obj, corners) -> tuple[np.ndarray, np.ndarray]:
    w = np.array([_to_world(obj, c) for c in corners])
    return w.min(0), w.max(0)


class ShapeType:
    """What the renderer needs to know of one kind of shape."""

    def pack(self, obj) -> PackedShape:
        raise NotImplementedError

    def contains(self, obj, point) -> float | None:
        """The solid's volume if it contains ``point`` (a camera inside glass), else None."""
        return None

    def pivot(self, obj) -> np.ndarray:
        """The reference point animations turn the object about (in its own coordinates)."""
        return np.zeros(3)

    def bounds(self, obj) -> tuple[np.ndarray, np.ndarray] | None:
        """World-space axis-aligned bounds; None for an unbounded shape."""
        return None


class _Sphere(ShapeType):
    def pack(self, obj: Sphere) -> PackedShape:
        rot, scale = rotation_scale(obj.transform.matrix())
        return PackedShape(C.SHAPE_SPHERE, _to_world(obj, obj.center), rot, scale,
                           (obj.radius, 0.0, 0.0))

    def contains(self, obj: Sphere, point) -> float | None:
        q, scale = _local(obj, point)
        inside = np.linalg.norm(q - np.asarray(obj.center, float)) < obj.radius
        return 4 / 3 * math.pi * (obj.radius * scale) ** 3 if inside else None

    def pivot(self, obj: Sphere) -> np.ndarray:
        return np.asarray(obj.center, float)

    def bounds(self, obj: Sphere):
        r = obj.radius * rotation_scale(obj.transform.matrix())[1]
        c = _to_world(obj, obj.center)
        return c - r, c + r


class _Plane(ShapeType):
    def pack(self, obj: Plane) -> PackedShape:
        rot, scale = rotation_scale(obj.transform.matrix())
        u = None if obj.u_axis is None else rot @ np.asarray(obj.u_axis, float)
        frame = frame_from_normal(rot @ np.asarray(obj.normal, float), u)
        hx, hz = (0.0, 0.0) if obj.size is None else (obj.size[0] / 2 * scale,
                                                      obj.size[1] / 2 * scale)
        return PackedShape(C.SHAPE_PLANE, _to_world(obj, obj.point), frame, 1.0,
                           (hx, hz, 0.0 if obj.radius is None else obj.radius * scale),
                           closed=0)

    def pivot(self, obj: Plane) -> np.ndarray:
        return np.asarray(obj.point, float)

    def bounds(self, obj: Plane):
        if obj.size is None and obj.radius is None:
            return None
        p = self.pack(obj)
        hx, hz = (p.a[0], p.a[1]) if obj.size is not None else (p.a[2], p.a[2])
        u, v = p.rot[:, 0], p.rot[:, 2]
        c = np.array([p.center + su * hx * u + sv * hz * v for su in (-1, 1) for sv in (-1, 1)])
        return c.min(0), c.max(0)


class _Box(ShapeType):
    def pack(self, obj: Box) -> PackedShape:
        rot, scale = rotation_scale(obj.transform.matrix())
        return PackedShape(C.SHAPE_BOX, _to_world(obj, obj.center), rot, scale,
                           tuple(float(v) for v in np.asarray(obj.size) / 2))

    def contains(self, obj: Box, point) -> float | None:
        q, scale = _local(obj, point)
        inside = np.all(np.abs(q - np.asarray(obj.center, float)) < np.asarray(obj.size) / 2)
        return float(np.prod(obj.size)) * scale ** 3 if inside else None

    def pivot(self, obj: Box) -> np.ndarray:
        return np.asarray(obj.center, float)

    def bounds(self, obj: Box):
        h = np.asarray(obj.size) / 2
        c = np.asarray(obj.center, float)
        return _corners_bounds(obj, [c + h * np.array([x, y, z]) for x in (-1, 1)
                                     for y in (-1, 1) for z in (-1, 1)])


class _Prism(ShapeType):
    @staticmethod
    def height(obj: Prism) -> float:
        return obj.side / 2 / math.tan(math.radians(obj.apex_deg) / 2)

    def pack(self, obj: Prism) -> PackedShape:
        rot, scale = rotation_scale(obj.transform.matrix())
        return PackedShape(C.SHAPE_PRISM, _to_world(obj, obj.base_center), rot, scale,
                           (obj.side, self.height(obj), obj.length))

    def contains(self, obj: Prism, point) -> float | None:
        q, scale = _local(obj, point)
        q = q - np.asarray(obj.base_center, float)
        h = self.height(obj)
        half_w = obj.side / 2 * (1 - q[1] / h)
        inside = 0 < q[1] < h and abs(q[0]) < half_w and abs(q[2]) < obj.length / 2
        return obj.side * h / 2 * obj.length * scale ** 3 if inside else None

    def pivot(self, obj: Prism) -> np.ndarray:
        return np.asarray(obj.base_center, float)

    def bounds(self, obj: Prism):
        b, h, hl = np.asarray(obj.base_center, float), self.height(obj), obj.length / 2
        tri = [(-obj.side / 2, 0.0), (obj.side / 2, 0.0), (0.0, h)]
        return _corners_bounds(obj, [b + np.array([x, y, z]) for x, y in tri for z in (-hl, hl)])


class _Lens(ShapeType):
    def pack(self, obj: Lens) -> PackedShape:
        rot, scale = rotation_scale(obj.transform.matrix())
        r1 = obj.r1 if math.isfinite(obj.r1) else 0.0   # 0: a flat face in the kernel
        r2 = obj.r2 if math.isfinite(obj.r2) else 0.0
        return PackedShape(C.SHAPE_LENS, _to_world(obj, obj.center),
                           rot @ frame_from_axis(np.asarray(obj.axis, float)), scale,
                           (r1, r2, obj.thickness), (obj.diameter / 2, 0.0, 0.0))

    def contains(self, obj: Lens, point) -> float | None:
        m4 = obj.transform.matrix()
        rot, scale = rotation_scale(m4)
        c = _to_world(obj, obj.center)
        axis = rot @ np.asarray(obj.axis, float)
        axis /= np.linalg.norm(axis)
        z = float((np.asarray(point, float) - c) @ axis) / scale
        r = float(np.linalg.norm((np.asarray(point, float) - c) / scale - z * axis))
        h = obj.diameter / 2

        def face(radius, zv):
            if not math.isfinite(radius):
                return zv
            return zv + math.copysign(abs(radius) - math.sqrt(max(radius ** 2 - r ** 2, 0)),
                                      radius)

        inside = r < h and face(obj.r1, -obj.thickness / 2) < z < face(obj.r2,
                                                                      obj.thickness / 2)
        return math.pi * h * h * obj.thickness * scale ** 3 if inside else None

    def pivot(self, obj: Lens) -> np.ndarray:
        return np.asarray(obj.center, float)

    def bounds(self, obj: Lens):
        p = self.pack(obj)
        h = obj.diameter / 2 * p.scale
        half = (obj.thickness / 2 + max(abs(obj.sag(obj.r1)), abs(obj.sag(obj.r2)))) * p.scale
        x, y, z = p.rot[:, 0], p.rot[:, 1], p.rot[:, 2]
        c = np.array([p.center + sx * h * x + sy * h * y + sz * half * z
                      for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return c.min(0), c.max(0)


class _Halfspace(ShapeType):
    """The side of a plane opposite its normal: a solid, so one flat interface between two
    media (the optics bench's single refraction)."""

    def pack(self, obj) -> PackedShape:
        rot, _ = rotation_scale(obj.transform.matrix())
        frame = frame_from_normal(rot @ np.asarray(obj.normal, float), None)
        return PackedShape(C.SHAPE_HALFSPACE, _to_world(obj, obj.point), frame, 1.0,
                           (0.0, 0.0, 0.0))

    def contains(self, obj, point) -> float | None:
        p = self.pack(obj)
        inside = float((np.asarray(point, float) - p.center) @ p.rot[:, 1]) < 0.0
        return math.inf if inside else None

    def pivot(self, obj) -> np.ndarray:
        return np.asarray(obj.point, float)


SHAPES: dict[str, ShapeType] = {"sphere": _Sphere(), "plane": _Plane(), "box": _Box(),
                                "prism": _Prism(), "lens": _Lens(), "halfspace": _Halfspace()}


def shape_type(obj) -> ShapeType | None:
    """The entry of an object's ``type``; None for a mesh."""
    return SHAPES.get(obj.type)


def pivot(obj) -> np.ndarray:
    """An object's reference point (a mesh's is its own origin)."""
    st = shape_type(obj)
    return st.pivot(obj) if st is not None else np.zeros(3)
