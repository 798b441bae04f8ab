"""Primary rays: pinhole, orthographic and thin-lens cameras, and the pixel filter.

Pixel (i, j) covers [i, i+1] × [j, j+1] with j = 0 the top row; image position (px, py) maps to
screen coordinates sx = 2px/W − 1, sy = 1 − 2py/H (the twin of spectral.camera.primary_ray).
The reconstruction filter is importance-sampled (each sample keeps weight 1 and lands in its
own pixel): a box, or a Gaussian (σ = 0.5 px, truncated at 1.5 px) by the inverse of its
radial CDF.
"""

import warp as wp

from kernels.codes import CAMERA_ORTHOGRAPHIC, CAMERA_THIN_LENS, FILTER_BOX
from kernels.structs import CameraK

GAUSS_SIGMA = wp.constant(0.5)
GAUSS_RADIUS = wp.constant(1.5)


@wp.func
def filter_offset(kind: int, u1: float, u2: float) -> wp.vec2:
    """Offset from the pixel centre for a filter sample (box: uniform over the pixel)."""
    if kind == FILTER_BOX:
        return wp.vec2(u1 - 0.5, u2 - 0.5)
    f_r = 1.0 - wp.exp(-GAUSS_RADIUS * GAUSS_RADIUS / (2.0 * GAUSS_SIGMA * GAUSS_SIGMA))
    r = GAUSS_SIGMA * wp.sqrt(-2.0 * wp.log(1.0 - u1 * f_r))
    phi = 2.0 * wp.pi * u2
    return wp.vec2(r * wp.cos(phi), r * wp.sin(phi))


@wp.func
def concentric_disk(u1: float, u2: float) -> wp.vec2:
    """Shirley–Chiu concentric map of the unit square onto the unit disk."""
    a = 2.0 * u1 - 1.0
    b = 2.0 * u2 - 1.0
    if a == 0.0 and b == 0.0:
        return wp.vec2(0.0, 0.0)
    if wp.abs(a) > wp.abs(b):
        t = (wp.pi / 4.0) * (b / a)
        return wp.vec2(a * wp.cos(t), a * wp.sin(t))
    t = (wp.pi / 2.0) - (wp.pi / 4.0) * (a / b)
    return wp.vec2(b * wp.cos(t), b * wp.sin(t))


@wp.func
def camera_ray(cam: CameraK, px: float, py: float, lens_u: float, lens_v: float):
    """(origin, unit direction) of the ray through image position (px, py)."""
    sx = 2.0 * px / float(cam.width) - 1.0
    sy = 1.0 - 2.0 * py / float(cam.height)
    if cam.kind == CAMERA_ORTHOGRAPHIC:
        o = cam.eye + (sx * cam.half_height * cam.aspect) * cam.right \
            + (sy * cam.half_height) * cam.up
        return o, cam.forward
    d = wp.normalize(cam.forward + (sx * cam.tan_half_fov * cam.aspect) * cam.right
                     + (sy * cam.tan_half_fov) * cam.up)
    if cam.kind == CAMERA_THIN_LENS and cam.aperture > 0.0:
        # Thin lens: every ray through the lens meets the pinhole ray on the focus plane.
        focus_pt = cam.eye + d * (cam.focus / wp.dot(d, cam.forward))
        disk = concentric_disk(lens_u, lens_v) * cam.aperture
        o = cam.eye + disk[0] * cam.right + disk[1] * cam.up
        return o, wp.normalize(focus_pt - o)
    return cam.eye, d
