"""Distributed renders, checkpoints and animations.

The contract under test is exactness: a render on a Dask LocalCluster, a render resumed from
a checkpoint, a render whose worker was killed, and frame 0 of an animation are each compared
with the plain local render of the same scene and seed with ``np.array_equal`` (tolerance
zero: bit for bit), on the float64 XYZ film, the per-pixel sample counts and the ray count.
A checkpoint cut short or corrupted must be refused with one line, never read.

The Dask tests share one LocalCluster of 2 worker processes and are skipped when
``distributed`` is not installed (it is in the ``test`` extra).
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from spectral.checkpoint import read_checkpoint
from spectral.errors import CheckpointError, UserError
from spectral.render_trace import render

SCENE, SIZE, SPP = "whitted", (48, 32), 4


@pytest.fixture(scope="module")
def reference():
    """The local threaded render every other path must reproduce bit for bit."""
    return render(SCENE, size=SIZE, spp=SPP)


def assert_same_image(a, b):
    assert np.array_equal(a.xyz, b.xyz), f"max |diff| = {np.abs(a.xyz - b.xyz).max()}"
    assert np.array_equal(a.samples, b.samples)
    assert a.rays == b.rays


# --------------------------------------------------------------------------- checkpoints

def test_interrupted_then_resumed_equals_uninterrupted(reference, tmp_path):
    ck = tmp_path / "r.ckpt"
    # A time budget that is spent at once stops after the first pass, like a kill would.
    part = render(SCENE, size=SIZE, spp=SPP, checkpoint=ck, time_budget=1e-9)
    assert part.spp == 1
    head = read_checkpoint(ck).header
    from spectral.render_trace import _passes

    # the first pass of 2 tiles is done, of 2 tiles × the schedule's passes
    assert (head["units_done"], head["units"]) == (2, 2 * len(_passes(SPP)))
    done = render(SCENE, size=SIZE, spp=SPP, checkpoint=ck, resume=True)
    assert_same_image(done, reference)
    assert done.extra["resumed"] is True
    # A finished checkpoint resumes to the same image without rendering anything.
    assert_same_image(render(SCENE, size=SIZE, spp=SPP, checkpoint=ck, resume=True), reference)


def test_checkpointed_render_without_interruption_is_the_plain_render(reference, tmp_path):
    res = render(SCENE, size=SIZE, spp=SPP, checkpoint=tmp_path / "c.ckpt",
                 checkpoint_every=0.0)
    assert_same_image(res, reference)


def _checkpoint_bytes(tmp_path) -> bytes:
    ck = tmp_path / "good.ckpt"
    render(SCENE, size=SIZE, spp=SPP, checkpoint=ck, time_budget=1e-9)
    return ck.read_bytes()


def _damaged(blob: bytes) -> dict[str, bytes]:
    flip = lambda b, i: b[:i] + bytes([b[i] ^ 0x40]) + b[i + 1:]  # noqa: E731
    return {"cut-in-prefix": blob[:11], "cut-in-header": blob[:60],
            "cut-in-arrays": blob[:len(blob) // 2], "cut-before-checksum": blob[:-1],
            "empty": b"", "byte-in-header": flip(blob, 40),
            "byte-in-arrays": flip(blob, len(blob) - 100),
            "byte-in-checksum": flip(blob, len(blob) - 1),
            "trailing-bytes": blob + b"\0" * 8, "not-a-checkpoint": b"P" * len(blob)}


def test_cut_short_or_corrupted_checkpoints_are_refused(tmp_path):
    blob = _checkpoint_bytes(tmp_path)
    for name, bad in _damaged(blob).items():
        p = tmp_path / f"{name}.ckpt"
        p.write_bytes(bad)
        with pytest.raises(CheckpointError) as exc:
            read_checkpoint(p)
        msg = str(exc.value)
        assert "\n" not in msg and str(p) in msg, (name, msg)
        expect = {"cut": "cut short", "empty": "cut short", "byte": "corrupted",
                  "trailing": "corrupted", "not": "not a spectral checkpoint"}
        assert expect[name.split("-")[0]] in msg, (name, msg)
        with pytest.raises(CheckpointError):
            render(SCENE, size=SIZE, spp=SPP, checkpoint=p, resume=True)


def test_checkpoint_of_other_settings_is_refused(tmp_path):
    ck = tmp_path / "c.ckpt"
    ck.write_bytes(_checkpoint_bytes(tmp_path))
    with pytest.raises(CheckpointError, match="spp = 4, this render spp = 8"):
        render(SCENE, size=SIZE, spp=8, checkpoint=ck, resume=True)
    with pytest.raises(CheckpointError, match="another scene"):
        render("glass-slab", size=SIZE, spp=SPP, checkpoint=ck, resume=True)
    with pytest.raises(CheckpointError, match="already exists"):  # never overwritten silently
        render(SCENE, size=SIZE, spp=SPP, checkpoint=ck)
    # The exposure only changes the PNG, not the film: a resume may change it.
    brighter = render(SCENE, size=SIZE, spp=SPP, checkpoint=ck, resume=True,
                      overrides={"render": {"exposure_stops": 3.0}})
    assert brighter.exposure_stops == 3.0 and brighter.spp == SPP


def test_cli_refuses_a_damaged_checkpoint_with_one_line(tmp_path, capsys):
    from spectral.cli import main

    blob = _checkpoint_bytes(tmp_path)
    for name in ("cut-in-arrays", "byte-in-arrays"):
        p = tmp_path / f"{name}.ckpt"
        p.write_bytes(_damaged(blob)[name])
        out = tmp_path / f"{name}.png"
        rc = main(["render", SCENE, "--size", "48x32", "--spp", "4", "-o", str(out),
                   "--resume", "--checkpoint", str(p), "--quiet"])
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2
        assert len(err) == 1 and err[0].startswith("spectral render: error: ") and str(p) in err[0]
        assert not out.exists()


def test_killed_client_keeps_its_last_checkpoint(reference, tmp_path):
    """SIGKILL a rendering process; what it left resumes to the uninterrupted image."""
    ck = tmp_path / "k.ckpt"
    script = textwrap.dedent(f"""
        import time
        from spectral import render_trace
        slow = render_trace.TileRenderer.run
        def run(self, *a):  # slow enough to be killed mid-render; results unchanged
            time.sleep(0.15)
            return slow(self, *a)
        render_trace.TileRenderer.run = run
        render_trace.render({SCENE!r}, size={SIZE!r}, spp={SPP}, spp_per_pass=1,
                            checkpoint={str(ck)!r}, checkpoint_every=0.0)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if ck.exists() and read_checkpoint(ck).header["units_done"] >= 2:
                break
            time.sleep(0.02)
        assert proc.poll() is None, "the render finished before it could be killed"
        proc.kill()
    finally:
        proc.wait()
    left = read_checkpoint(ck).header["units_done"]
    assert 2 <= left < 8
    done = render(SCENE, size=SIZE, spp=SPP, spp_per_pass=1, checkpoint=ck, resume=True)
    # the uninterrupted render with the same pass split (each pass sums its samples in
    # float32 inside the kernel, so another split rounds differently)
    assert_same_image(done, render(SCENE, size=SIZE, spp=SPP, spp_per_pass=1))


def test_units_arriving_out_of_order_are_merged_in_pass_order():
    from spectral.checkpoint import Progress, plan_render
    from spectral.scene import load_scene

    plan = plan_render(load_scene(SCENE), size=(4, 2), spp=3, tile=2, spp_per_pass=1)
    rng = np.random.default_rng(1)
    units = {(k, p): rng.normal(size=(2, 2, 3)) * 10.0 ** rng.integers(-8, 8)
             for k in range(len(plan.tiles)) for p in range(3)}
    ordered, shuffled = Progress(plan), Progress(plan)
    for (k, p), x in sorted(units.items(), key=lambda u: (u[0][1], u[0][0])):
        ordered.offer(k, p, x, 1)
    arrival = list(units)[::-1]                      # every tile's last pass first
    merged = [shuffled.offer(k, p, units[(k, p)], 1) for k, p in arrival]
    assert merged[:2] == [0, 0] and sum(merged) == len(units)
    assert shuffled.offer(0, 0, units[(0, 0)], 1) == 0  # a unit run twice counts once
    assert np.array_equal(ordered.film.sums, shuffled.film.sums)
    assert np.array_equal(shuffled.film.count, np.full((2, 4), 3))
    assert shuffled.complete and shuffled.film.rays == len(units)


# --------------------------------------------------------------------------- animations

def test_sweeps_parse_and_move_the_scene():
    from spectral.animate import parse_sweep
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

    from spectral.animate import render_animation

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


# --------------------------------------------------------------------------- Dask

@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    import cloudpickle

    # The fault-injection hook below is defined here; workers cannot import this module.
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    import logging

    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=logging.CRITICAL)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()
    cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


def test_local_cluster_render_equals_local_render(client, reference):
    from spectral.distributed import render_distributed

    # Small tiles and a small window: units finish out of order and must be held for the
    # ordered merge; the default tile size gives one unit per pass.
    for tile, window in ((16, 4), (128, None)):
        res = render_distributed(SCENE, client=client, size=SIZE, spp=SPP, tile=tile,
                                 window=window)
        assert_same_image(res, reference)
        assert res.extra["workers"] == 2


def test_distributed_interrupt_and_resume(client, reference, tmp_path):
    from spectral.distributed import render_distributed

    ck = tmp_path / "d.ckpt"
    part = render_distributed(SCENE, client=client, size=SIZE, spp=SPP, tile=16,
                              checkpoint=ck, time_budget=1e-9)
    head = read_checkpoint(ck).header
    assert 1 <= head["units_done"] < head["units"]
    assert part.samples.min() < SPP
    done = render_distributed(SCENE, client=client, size=SIZE, spp=SPP, checkpoint=ck,
                              resume=True)
    assert_same_image(done, reference)
    again = render_distributed(SCENE, client=client, size=SIZE, spp=SPP, checkpoint=ck,
                               resume=True)               # finished: nothing left to run
    assert_same_image(again, reference)


def _kill_once(marker: str, tile: int, pass_index: int, k: int, p: int) -> None:
    """On a worker: the first attempt at unit (tile, pass) kills its own worker process."""
    if (k, p) == (tile, pass_index) and not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(1)


def test_killed_worker_does_not_change_the_image(client, reference, tmp_path):
    from spectral.distributed import render_distributed

    marker = tmp_path / "killed"
    pids = set(client.run(os.getpid).values())
    res = render_distributed(SCENE, client=client, size=SIZE, spp=SPP, tile=16,
                             hook=functools.partial(_kill_once, str(marker), 3, 1))
    assert marker.exists(), "the hook did not run"
    client.wait_for_workers(2, timeout=60)
    assert set(client.run(os.getpid).values()) != pids, "no worker process was replaced"
    assert_same_image(res, reference)


def test_distributed_frames_equal_local_frames(client, tmp_path):
    from spectral.animate import render_animation

    kw = dict(size=SIZE, spp=1)
    a = render_animation(SCENE, 3, "wavelength:450:650", tmp_path / "a.png", **kw)
    b = render_animation(SCENE, 3, "wavelength:450:650", tmp_path / "b.png", client=client,
                         **kw)
    for fa, fb in zip(a.frames, b.frames):
        assert np.array_equal(np.load(fa.with_suffix(".npy")), np.load(fb.with_suffix(".npy")))
    assert a.rays == b.rays


def test_cli_distributed_with_checkpoint_equals_local(reference, tmp_path, capsys):
    pytest.importorskip("distributed")
    from spectral.cli import main

    out = tmp_path / "d.png"
    rc = main(["render", SCENE, "--size", "48x32", "--spp", str(SPP), "-o", str(out),
               "--distributed", "--workers", "1", "--checkpoint", "--quiet"])
    assert rc == 0, capsys.readouterr().err
    assert out.with_suffix(".ckpt").exists()
    assert np.array_equal(np.load(out.with_suffix(".npy")), reference.xyz.astype(np.float32))
