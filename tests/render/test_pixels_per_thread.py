"""A camera kernel's thread renders one pixel (a GPU) or a row of pixels (the CPU): the sums
must not depend on how the pixels are grouped, every pixel of the tile inside the image is
written once, and none past the image's edge or the tile's last pixel."""

import numpy as np
import pytest

from spectral.device.pack import pack_scene
from spectral.device.runtime import launch_camera, pixels_per_thread, wp
from spectral.scene import load_scene

SIZE = (20, 14)
SPARE = 50               # buffer entries past the tile's, which no thread may write
TILES = [(12, 8, 13, 9),  # runs 5 columns and 3 rows past the image's edge
         (2, 1, 7, 4)]    # inside it: a thread past the tile's end would find real pixels


def _launch(kernel, packed, tile, per: int) -> tuple[np.ndarray, np.ndarray]:
    _, _, tw, th = tile
    n = tw * th
    out = wp.array(np.full((n + SPARE, 3), -7.0, np.float32), dtype=wp.vec3, device="cpu")
    rays = wp.array(np.full(n + SPARE, -7, np.int32), dtype=int, device="cpu")
    launch_camera(kernel, "cpu", packed.scene, packed.camera, tile, 1, 3, out, rays, per=per)
    xyz, r = out.numpy(), rays.numpy()
    assert np.all(xyz[n:] == -7.0) and np.all(r[n:] == -7)
    return xyz[:n].reshape(th, tw, 3), r[:n].reshape(th, tw)


@pytest.mark.parametrize("tile", TILES)
@pytest.mark.parametrize("integrator", ["whitted", "path"])
def test_grouping_pixels_into_threads_changes_no_sum(integrator, tile):
    if integrator == "path":
        from kernels.path_trace import render_path as kernel
    else:
        from kernels.whitted import render_whitted as kernel
    packed = pack_scene(load_scene("whitted"), width=SIZE[0], height=SIZE[1])
    x0, y0, tw, th = tile
    xyz1, rays1 = _launch(kernel, packed, tile, 1)
    inside = np.zeros((th, tw), bool)
    inside[:SIZE[1] - y0, :SIZE[0] - x0] = True
    assert np.all(rays1[inside] > 0) and np.all(np.isfinite(xyz1[inside]))
    assert np.all(xyz1[~inside] == -7.0) and np.all(rays1[~inside] == -7)   # never written
    assert xyz1[inside].sum() > 0.0
    for per in (2, 5, tw, 40, tw * th + 3):
        xyz, rays = _launch(kernel, packed, tile, per)
        assert np.array_equal(xyz, xyz1) and np.array_equal(rays, rays1), per


def test_cpu_threads_take_a_row_and_gpu_threads_a_pixel():
    assert pixels_per_thread("cpu", 64) == 64
    assert pixels_per_thread("cuda:0", 64) == 1
    assert pixels_per_thread("cpu", 0) == 1
