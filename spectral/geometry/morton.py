"""Morton (Z-order) codes of 3-D points, 10 bits an axis: an order that keeps points near in
space near in the order (the rasterizer's face order, the ray benchmark's sorted rays)."""

from __future__ import annotations

import numpy as np


def _spread_bits(x: np.ndarray) -> np.ndarray:
    """The low 10 bits of x, two zero bits after each: one axis of a 3-D Morton code."""
    x = x.astype(np.uint64) & np.uint64(0x3FF)
    for shift, mask in ((16, 0x030000FF), (8, 0x0300F00F), (4, 0x030C30C3), (2, 0x09249249)):
        x = (x | (x << np.uint64(shift))) & np.uint64(mask)
    return x


def morton_codes(q: np.ndarray) -> np.ndarray:
    """Morton codes of integer cells q (n, 3) in [0, 1024): x in the lowest bit."""
    return _spread_bits(q[:, 0]) | (_spread_bits(q[:, 1]) << np.uint64(1)) | (
        _spread_bits(q[:, 2]) << np.uint64(2))


def morton_order(points: np.ndarray) -> np.ndarray:
    """The stable order of points (n, 3) by the Morton codes of their cells in a 1024³ grid
    over their bounds."""
    lo, hi = points.min(0), points.max(0)
    q = ((points - lo) / np.maximum(hi - lo, 1e-30) * 1023.0).astype(np.int64)
    return np.argsort(morton_codes(q), kind="stable")
