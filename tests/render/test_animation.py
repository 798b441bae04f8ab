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




# --------------------------------------------------------------------------- one driver

class _StopAt:
    """A hook (it runs before each unit): counts the frames by their first unit and asks
    ``stop`` to stop when frame ``frame`` reaches pass ``step``. The units a worker picks up
    after that wait until the driver has cancelled the rest (``released``), so which units
    run does not depend on the threads' timing."""

    def __init__(self, stop, frame: int, step: int):
        import threading

        self.stop, self.frame, self.step = stop, frame, step
        self.frames_seen = 0
        self.released = threading.Event()

    def __call__(self, u):
        if (u.slot, u.step, u.track) == (0, 0, 0):
            self.frames_seen += 1
        if self.stop.requested:
            assert self.released.wait(60), "the driver never cancelled the units left"
        elif self.frames_seen == self.frame + 1 and u.step == self.step:
            self.stop.request()


@pytest.fixture
def released_on_cancel(monkeypatch):
    """Make each _StopAt hook's ``released`` fire once the driver has cancelled units."""
    from spectral.render.executors import ThreadExecutor

    hooks = []
    cancel = ThreadExecutor.cancel

    def cancelled(futures):
        cancel(futures)
        for h in hooks:
            h.released.set()

    monkeypatch.setattr(ThreadExecutor, "cancel", staticmethod(cancelled))
    return hooks.append


def _meta(path):
    import json

    return json.loads(path.with_suffix(".json").read_text())


def test_a_stop_mid_frame_stops_the_whole_sequence(tmp_path, released_on_cancel):
    import imageio.v3 as iio

    from spectral.render.animation import render_animation
    from spectral.render.driver import StopSignal

    stop = StopSignal()
    hook = _StopAt(stop, frame=1, step=1)      # frame 1's first pass done, then stop
    released_on_cancel(hook)
    res = render_animation(SCENE, 3, "camera-orbit:90", tmp_path / "a.png", size=SIZE,
                           spp=16, threads=1, stop=stop, hook=hook)
    assert res.interrupted and res.signal == "stop"
    assert [p.name for p in res.frames] == ["a_0000.png", "a_0001.png"]
    assert hook.frames_seen == 2 and not (tmp_path / "a_0002.png").exists()
    first, second = _meta(res.frames[0]), _meta(res.frames[1])
    assert first["spp"] == 16 and not first["interrupted"]
    assert 1 <= second["spp"] < 16 and second["interrupted"]        # kept, and marked so
    assert iio.imread(res.gif).shape[0] == 2
    manifest = _meta(res.manifest)
    assert manifest["interrupted"] and [f["interrupted"] for f in manifest["frames"]] == [
        False, True]


def test_a_signal_while_a_frame_is_written_starts_no_empty_frame(tmp_path, monkeypatch):
    """Before: the next frame started with the stop already asked and was written with
    0 samples. Now no frame starts once a signal came, and every frame written has them."""
    import os
    import signal

    import imageio.v3 as iio

    from spectral.render import animation
    from spectral.render.result import RenderResult

    save = RenderResult.save

    def save_and_signal(self, path, **kw):
        os.kill(os.getpid(), signal.SIGINT)    # arrives while the frame is being written
        return save(self, path, **kw)

    monkeypatch.setattr(RenderResult, "save", save_and_signal)
    res = animation.render_animation(SCENE, 3, "camera-orbit:90", tmp_path / "s.png",
                                     size=SIZE, spp=2)
    assert res.interrupted and res.signal == "SIGINT"
    assert [p.name for p in res.frames] == ["s_0000.png"]
    assert _meta(res.frames[0])["spp"] == 2 and not (tmp_path / "s_0001.png").exists()
    assert iio.imread(res.gif).shape[0] == 1


def test_a_time_budget_is_for_the_whole_sequence(tmp_path):
    """A budget spent at once: every frame still gets its first pass (an image), no more."""
    from spectral.render.animation import render_animation

    res = render_animation(SCENE, 3, "camera-orbit:90", tmp_path / "t.png", size=SIZE,
                           spp=SPP, time_budget=1e-9)
    assert len(res.frames) == 3 and not res.interrupted
    assert [_meta(p)["spp"] for p in res.frames] == [1, 1, 1]        # passes: 1, then 4


def test_an_interrupted_sequence_resumes_from_its_checkpoints(tmp_path, released_on_cancel):
    from spectral.errors import CheckpointError
    from spectral.render.animation import render_animation
    from spectral.render.driver import StopSignal

    kw = dict(size=SIZE, spp=16, threads=1)
    whole = render_animation(SCENE, 3, "camera-orbit:90", tmp_path / "w.png", **kw)
    stop = StopSignal()
    hook = _StopAt(stop, frame=1, step=1)
    released_on_cancel(hook)
    ck = tmp_path / "r.ckpt"
    part = render_animation(SCENE, 3, "camera-orbit:90", tmp_path / "r.png", checkpoint=ck,
                            stop=stop, hook=hook, **kw)
    assert len(part.frames) == 2 and part.interrupted
    assert sorted(p.name for p in tmp_path.glob("r_*.ckpt")) == ["r_0000.ckpt", "r_0001.ckpt"]
    with pytest.raises(CheckpointError, match="r_0000.ckpt: a checkpoint already exists"):
        render_animation(SCENE, 3, "camera-orbit:90", tmp_path / "r.png", checkpoint=ck, **kw)
    done = render_animation(SCENE, 3, "camera-orbit:90", tmp_path / "r.png", checkpoint=ck,
                            resume=True, **kw)
    assert len(done.frames) == 3 and not done.interrupted
    for a, b in zip(whole.frames, done.frames):
        assert np.array_equal(np.load(a.with_suffix(".npy")), np.load(b.with_suffix(".npy")))
