"""Animations: sweeps, frames and the GIF; frame 0 is the still render of the same seed."""

from __future__ import annotations


import numpy as np
import pytest

from spectral.errors import UserError
from spectral.render import render

SCENE, SIZE, SPP = "whitted", (48, 32), 4   # as the reference of conftest.py


def test_sweeps_parse_and_move_the_scene():
    from spectral.render.sweep import parse_sweep
    from spectral.scene import load_scene

    assert parse_sweep("camera-orbit:360").values(4) == [0.0, 90.0, 180.0, 270.0]  # loops
    assert parse_sweep("rotate:0:z:30").values(4) == [0.0, 10.0, 20.0, 30.0]       # both ends
    assert parse_sweep("wavelength:450:650").values(3) == [450.0, 550.0, 650.0]
    for bad in ("orbit:10", "camera-orbit:x", "rotate:0:q:10", "rotate:-1:x:10",
                "wavelength:300:500", "wavelength:450"):
        with pytest.raises(UserError, match="--sweep"):
            parse_sweep(bad)

    whitted = load_scene(SCENE)
    cam = whitted.model.camera
    eye = np.asarray(parse_sweep("camera-orbit:360").apply(whitted, 90.0).model.camera.eye)
    look = np.asarray(cam.look_at)
    assert np.isclose(np.linalg.norm(eye - look), np.linalg.norm(np.subtract(cam.eye, look)))
    assert np.isclose(eye[1], cam.eye[1])                       # orbit about the up axis
    assert parse_sweep("camera-orbit:360").apply(whitted, 0.0) is whitted  # frame 0: exact

    # The prism of prism-view lies along world x (its own z); turning it about its own z
    # keeps that axis and its base centre where they were.
    pv = load_scene("prism-view")
    turned = parse_sweep("rotate:0:z:25").apply(pv, 25.0).model.objects[0]
    m0, m1 = pv.model.objects[0].transform.matrix(), turned.transform.matrix()
    assert np.allclose(m1[:3, :3] @ [0, 0, 1], m0[:3, :3] @ [0, 0, 1])
    assert np.allclose(m1[:3, 3], m0[:3, 3])
    assert not np.allclose(m1[:3, :3], m0[:3, :3])

    lit = parse_sweep("wavelength:450:650").apply(whitted, 520.0).model.lights[0]
    assert lit.spectrum.laser_nm == 520.0


def test_local_animation_writes_frames_and_gif(tmp_path):
    import imageio.v3 as iio

    from spectral.render.animation import render_animation

    res = render_animation(SCENE, 3, "camera-orbit:360", tmp_path / "orbit.png", size=SIZE,
                           spp=1)
    assert [p.name for p in res.frames] == ["orbit_0000.png", "orbit_0001.png",
                                            "orbit_0002.png"]
    assert all(p.exists() and p.with_suffix(".npy").exists() for p in res.frames)
    gif = iio.imread(res.gif)
    assert gif.shape == (3, SIZE[1], SIZE[0], 3)
    still = render(SCENE, size=SIZE, spp=1)
    assert np.array_equal(np.load(res.frames[0].with_suffix(".npy")),
                          still.xyz.astype(np.float32))
    assert not np.array_equal(gif[0], gif[1])


