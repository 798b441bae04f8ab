"""Kernels that stop the Whitted camera kernel after a stage, for ``spectral bench stages``:
the cost of a camera sample before any ray (position, filter, wavelengths, film), and with
its primary ray; the full kernel is kernels.whitted.render_whitted. Same signature as it."""

import warp as wp

from kernels.camera import camera_sample, pixel_rotations, tile_pixel
from kernels.scene_query import intersect_scene
from kernels.spectra import radiance_to_xyz
from kernels.structs import CameraK, SceneK

wp.set_module_options({"enable_backward": False})


@wp.kernel
def stage_camera(sc: SceneK, cam: CameraK, x0: int, y0: int, tile_w: int, s0: int, s1: int,
                 out_xyz: wp.array(dtype=wp.vec3), out_rays: wp.array(dtype=int)):
    """Camera samples only: each sample's ray and wavelengths, a flat radiance to XYZ."""
    tid = wp.tid()
    px, py, pixel = tile_pixel(cam, x0, y0, tile_w, tid)
    if pixel < 0:
        return
    rot1, rot2, rotl = pixel_rotations(sc.seed, pixel)
    acc = wp.vec3(0.0)
    for s in range(s0, s1):
        o, d, wl = camera_sample(cam, sc.seed, px, py, pixel, s, rot1, rot2, rotl)
        acc += radiance_to_xyz(sc.cmf, wl, wp.vec4(d[1] * d[1]), sc.cmf_norm)
    out_xyz[tid] = acc
    out_rays[tid] = 0


@wp.kernel
def stage_primary(sc: SceneK, cam: CameraK, x0: int, y0: int, tile_w: int, s0: int, s1: int,
                  out_xyz: wp.array(dtype=wp.vec3), out_rays: wp.array(dtype=int)):
    """Camera samples and their primary rays' closest hits."""
    tid = wp.tid()
    px, py, pixel = tile_pixel(cam, x0, y0, tile_w, tid)
    if pixel < 0:
        return
    rot1, rot2, rotl = pixel_rotations(sc.seed, pixel)
    acc = wp.vec3(0.0)
    for s in range(s0, s1):
        o, d, wl = camera_sample(cam, sc.seed, px, py, pixel, s, rot1, rot2, rotl)
        hit = intersect_scene(sc, o, d, 1.0e30)
        acc += radiance_to_xyz(sc.cmf, wl, wp.vec4(hit.t * 1.0e-3), sc.cmf_norm)
    out_xyz[tid] = acc
    out_rays[tid] = s1 - s0
