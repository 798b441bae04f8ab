"""The rasterizer's Phong shading and the ray tracer agree on a smooth mesh: the same
reflection model (kernels.shading, eq. (1)–(5)), the same interpolated vertex normals, the
same camera and light, one computed per pixel by scanline, one by tracing rays."""

import numpy as np
import pytest
import trimesh
from scipy import ndimage

from spectral.physics.colour import xyz_to_linear_srgb
from spectral.raster import raster
from spectral.render import render
from spectral.scene import parse_scene


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    d = tmp_path_factory.mktemp("mesh")
    trimesh.creation.icosphere(subdivisions=4, radius=1.0).export(d / "ball.obj")
    data = {
        "camera": {"eye": [0.0, 0.3, 4.0], "look_at": [0, 0, 0], "fov_deg": 34.0},
        "render": {"width": 96, "height": 96, "spp": 256, "filter": "box", "ambient": 0.0,
                   "max_depth": 0},
        "materials": {"m": {"colour": [0.8, 0.7, 0.6], "kd": 0.2, "ks": 0.3, "p": 12.0}},
        "lights": [{"type": "point", "position": [2.0, 3.0, 4.0], "intensity": 25.0,
                    "spectrum": "D65"}],
        "objects": [{"type": "mesh", "file": "ball.obj", "smooth": True, "material": "m"}],
    }
    return parse_scene(data, base_dir=d)


def _psnr(img, ref, mask):
    err = img[mask] - ref[mask]
    return 10 * np.log10(ref[mask].max() ** 2 / np.mean(err ** 2))


def test_phong_raster_matches_the_ray_tracer(scene):
    traced = xyz_to_linear_srgb(render(scene).xyz)
    phong = raster(scene, shading="phong", perspective_correct=True, weighting="angle")
    # compare inside the silhouette, away from its antialiased edge
    inside = ndimage.binary_erosion(phong.face_id >= 0, iterations=2)
    assert inside.sum() > 2000
    assert _psnr(phong.image, traced, inside) >= 40.0
    # Gouraud interpolates intensities, not normals: visibly further from the traced image
    gouraud = raster(scene, shading="gouraud", perspective_correct=True, weighting="angle")
    assert _psnr(gouraud.image, traced, inside) < _psnr(phong.image, traced, inside) - 10.0
