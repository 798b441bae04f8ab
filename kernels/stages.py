"""A kernel that stops the Whitted camera kernel after a stage, for ``spectral bench stages``:
the cost of a camera sample before any ray (position, filter, wavelengths, film), and with
its primary ray; the full kernel is kernels.whitted.render_whitted."""

import warp as wp

from kernels.camera import camera_sample, pixel_rotations, thread_pixels, tile_pixel
from kernels.ray_query import intersect_scene
from kernels.spectra import radiance_to_xyz
from kernels.structs import CameraK, SceneK

wp.set_module_options({"enable_backward": False})

STAGE_CAMERA = 0    # camera samples only: each sample's ray and wavelengths, a flat radiance
STAGE_PRIMARY = 1   # and the primary ray's closest hit


@wp.func
def stage_pixel(sc: SceneK, cam: CameraK, px: int, py: int, pixel: int, s0: int, s1: int,
                stage: int):
    """One pixel's XYZ sum of samples [s0, s1), up to ``stage``."""
    rot1, rot2, rotl = pixel_rotations(sc.seed, pixel)
    acc = wp.vec3(0.0)
    for s in range(s0, s1):
        o, d, wl = camera_sample(cam, sc.seed, px, py, pixel, s, rot1, rot2, rotl)
        L = wp.vec4(d[1] * d[1])        # depends on the sample, so nothing is optimised away
        if stage == STAGE_PRIMARY:
            L = wp.vec4(intersect_scene(sc.geo, o, d, 1.0e30).t * 1.0e-3)
        acc += radiance_to_xyz(sc.cmf, wl, L, sc.cmf_norm)
    return acc


@wp.kernel
def render_stage(sc: SceneK, cam: CameraK, x0: int, y0: int, tile_w: int, n_px: int,
                 per_thread: int, s0: int, s1: int, stage: int,
                 out_xyz: wp.array(dtype=wp.vec3), out_rays: wp.array(dtype=int)):
    """The Whitted kernel's samples [s0, s1) of one tile's pixels, up to ``stage``, with the
    full kernel's pixels per thread."""
    t0, t1 = thread_pixels(wp.tid(), per_thread, n_px)
    for tid in range(t0, t1):
        px, py, pixel = tile_pixel(cam, x0, y0, tile_w, tid)
        if pixel >= 0:
            out_xyz[tid] = stage_pixel(sc, cam, px, py, pixel, s0, s1, stage)
            out_rays[tid] = (s1 - s0) * stage
