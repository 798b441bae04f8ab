"""Outlines of packed shapes in a plane section, for the ray diagrams.

Every analytic solid the kernels intersect is a level set ``g(q) ≤ 0`` of a function of its
local coordinates q (kernels/geometry.py frames): sphere ``|q| − r``; box and prism the
largest of their face planes; lens the largest of the rim and its two spherical caps. The
shapes are read back from the packed scene (:func:`spectral.device.pack.pack_scene`), i.e. the
very records the kernels read, so a diagram draws what is traced.

Public objects
--------------
:func:`level`, :func:`bound_radius`, :func:`packed_shapes`.
"""

from __future__ import annotations

import math

import numpy as np

from kernels.codes import SHAPE_BOX, SHAPE_HALFSPACE, SHAPE_PRISM, SHAPE_SPHERE

__all__ = ["level", "bound_radius", "packed_shapes"]


def level(kind: int, a: np.ndarray, b: np.ndarray, q: np.ndarray) -> np.ndarray:
    """g(q) ≤ 0 inside, for local coordinates q (..., 3) of the shape (kernels/geometry.py
    frames)."""
    if kind == SHAPE_SPHERE:
        return np.linalg.norm(q, axis=-1) - a[0]
    if kind == SHAPE_HALFSPACE:
        return q[..., 1]
    if kind == SHAPE_BOX:
        return np.max(np.abs(q) - a, axis=-1)
    if kind == SHAPE_PRISM:
        side, height, length = a
        nl = np.array([-height, 0.5 * side, 0.0]) / math.hypot(height, 0.5 * side)
        nr = np.array([height, 0.5 * side, 0.0]) / math.hypot(height, 0.5 * side)
        apex = np.array([0.0, height, 0.0])
        return np.max(np.stack([-q[..., 1], q @ nl - nl @ apex, q @ nr - nr @ apex,
                                np.abs(q[..., 2]) - 0.5 * length]), axis=0)
    r1, r2, thick = a
    h = b[0]
    rho = np.hypot(q[..., 0], q[..., 1])

    def sag(r):
        if r == 0.0:
            return 0.0 * rho
        return np.sign(r) * (abs(r) - np.sqrt(np.maximum(r * r - rho * rho, 0.0)))

    return np.max(np.stack([rho - h, -0.5 * thick + sag(r1) - q[..., 2],
                            q[..., 2] - 0.5 * thick - sag(r2)]), axis=0)


def bound_radius(kind: int, a: np.ndarray, b: np.ndarray) -> float:
    """Radius of a sphere about the shape's centre that holds it, in its local units."""
    if kind == SHAPE_SPHERE:
        return float(a[0])
    if kind == SHAPE_HALFSPACE:
        return math.inf
    if kind == SHAPE_BOX:
        return float(np.linalg.norm(a))
    if kind == SHAPE_PRISM:
        return float(math.sqrt((a[0] / 2) ** 2 + a[1] ** 2 + (a[2] / 2) ** 2))
    return float(math.hypot(b[0], a[2] / 2 + max(abs(a[0]), abs(a[1]))))


def packed_shapes(packed) -> list[dict]:
    """The packed scene's shapes as dicts: kind, material, centre, rotation, scale, the
    shape's parameters a and b, and the light it belongs to (< 0: none)."""
    out = []
    for s in packed.scene.geo.shapes.numpy()[:packed.scene.geo.n_shapes]:
        out.append({"kind": int(s["kind"]), "material": int(s["material"]),
                    "center": np.array(s["center"], float),
                    "rot": np.array(s["rot"], float).reshape(3, 3),
                    "scale": float(s["scale"]), "a": np.array(s["a"], float),
                    "b": np.array(s["b"], float), "light": int(s["light"])})
    return out
