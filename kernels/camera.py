"""Primary rays: pinhole, orthographic and thin-lens cameras, and the pixel filter.

Pixel (i, j) covers [i, i+1] × [j, j+1] with j = 0 the top row; image position (px, py) maps to
screen coordinates sx = 2px/W − 1, sy = 1 − 2py/H (the twin of spectral.camera.primary_ray).
The reconstruction filter is importance-sampled (each sample keeps weight 1 and lands in its
own pixel): a box, or a Gaussian (σ = 0.5 px, truncated at 1.5 px) by the inverse of its
radial CDF.
"""

import warp as wp

from kernels.codes import CAMERA_ORTHOGRAPHIC, CAMERA_THIN_LENS, FILTER_BOX
from kernels.rng import (CAMERA_LENS_U, CAMERA_LENS_V, PIXEL_ROT_LAMBDA, PIXEL_ROT_X,
                         PIXEL_ROT_Y, PIXEL_SLOT, R2_A1, R2_A2, WEYL_LAMBDA, hash4, lattice1,
                         rand01)
from kernels.spectra import sample_visible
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


@wp.func
def camera_sample(cam: CameraK, seed: int, px: int, py: int, pixel: int, s: int,
                  rot_x: wp.uint32, rot_y: wp.uint32, rot_lambda: wp.uint32):
    """Camera sample ``s`` of pixel (px, py): (origin, direction, wavelengths).

    Positions follow the R2 sequence rotated by (rot_x, rot_y), hero wavelengths a third
    additive recurrence (the golden ratio's, rotated by ``rot_lambda``): together a 3-D
    Kronecker sequence, so every prefix of a pixel's samples is evenly spread in position
    and wavelength jointly. A render stopped early (``--time``, a signal) has the noise of
    one planned for the samples it has; ``spp`` does not enter. Every camera integrator
    draws its rays here.
    """
    off = filter_offset(cam.filter, lattice1(s, rot_x, R2_A1), lattice1(s, rot_y, R2_A2))
    wl = sample_visible(lattice1(s, rot_lambda, WEYL_LAMBDA))
    lens_u = float(0.5)
    lens_v = float(0.5)
    if cam.kind == CAMERA_THIN_LENS:
        lens_u = rand01(seed, pixel, s, CAMERA_LENS_U)
        lens_v = rand01(seed, pixel, s, CAMERA_LENS_V)
    o, d = camera_ray(cam, float(px) + 0.5 + off[0], float(py) + 0.5 + off[1], lens_u, lens_v)
    return o, d, wl


@wp.func
def pixel_rotations(seed: int, pixel: int):
    """The pixel's constants of :func:`camera_sample`: lattice rotations x, y and the
    wavelength order."""
    return (hash4(seed, pixel, PIXEL_SLOT, PIXEL_ROT_X), hash4(seed, pixel, PIXEL_SLOT,
                                                               PIXEL_ROT_Y),
            hash4(seed, pixel, PIXEL_SLOT, PIXEL_ROT_LAMBDA))


@wp.func
def tile_pixel(cam: CameraK, x0: int, y0: int, tile_w: int, tid: int):
    """Thread ``tid``'s pixel in the tile at (x0, y0) of width tile_w: (px, py, index);
    index −1 past the image's edge."""
    px = x0 + tid % tile_w
    py = y0 + tid / tile_w
    if px >= cam.width or py >= cam.height:
        return px, py, -1
    return px, py, py * cam.width + px


@wp.func
def thread_pixels(tid: int, per_thread: int, n_px: int):
    """The range [t0, t1) of a tile's n_px pixels that thread ``tid`` renders."""
    t0 = tid * per_thread
    return t0, wp.min(t0 + per_thread, n_px)
