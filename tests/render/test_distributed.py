"""Renders on a Dask LocalCluster, with checkpoints and a killed worker, equal the local
render of the same scene and seed bit for bit (``np.array_equal`` on the float64 XYZ film,
the per-pixel sample counts and the ray count). Skipped when ``distributed`` is missing (it
is in the ``test`` extra). The tests share one LocalCluster of 2 worker processes."""

from __future__ import annotations

import functools
import os
import sys

import numpy as np
import pytest

from spectral.render import render
from spectral.render.checkpoint import read_checkpoint

SCENE, SIZE, SPP = "whitted", (48, 32), 4   # as the reference of conftest.py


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


def test_local_cluster_render_equals_local_render(client, reference, same_image):
    # Small tiles: units finish out of order and must be held for the ordered merge; the
    # default tile size gives one unit per pass.
    for tile in (16, None):
        res = render(SCENE, client=client, size=SIZE, spp=SPP, tile=tile)
        same_image(res, reference)
        assert res.extra["workers"] == 2


def test_distributed_interrupt_and_resume(client, reference, tmp_path, same_image):
    ck = tmp_path / "d.ckpt"
    part = render(SCENE, client=client, size=SIZE, spp=SPP, tile=16,
                              checkpoint=ck, time_budget=1e-9)
    head = read_checkpoint(ck).header
    assert 1 <= head["units_done"] < head["units"]
    assert part.samples.min() < SPP
    done = render(SCENE, client=client, size=SIZE, spp=SPP, checkpoint=ck,
                              resume=True)
    same_image(done, reference)
    again = render(SCENE, client=client, size=SIZE, spp=SPP, checkpoint=ck,
                               resume=True)               # finished: nothing left to run
    same_image(again, reference)


def _kill_once(marker: str, tile: int, pass_index: int, u) -> None:
    """On a worker: the first attempt at unit (tile, pass) kills its own worker process."""
    if (u.slot, u.step) == (tile, pass_index) and not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(1)


def test_killed_worker_does_not_change_the_image(client, reference, tmp_path, same_image):
    marker = tmp_path / "killed"
    pids = set(client.run(os.getpid).values())
    res = render(SCENE, client=client, size=SIZE, spp=SPP, tile=16,
                             hook=functools.partial(_kill_once, str(marker), 3, 1))
    assert marker.exists(), "the hook did not run"
    client.wait_for_workers(2, timeout=60)
    assert set(client.run(os.getpid).values()) != pids, "no worker process was replaced"
    same_image(res, reference)


def test_distributed_frames_equal_local_frames(client, tmp_path):
    from spectral.render.animation import render_animation

    kw = dict(size=SIZE, spp=1)
    a = render_animation(SCENE, 3, "wavelength:450:650", tmp_path / "a.png", **kw)
    b = render_animation(SCENE, 3, "wavelength:450:650", tmp_path / "b.png", client=client,
                         **kw)
    for fa, fb in zip(a.frames, b.frames):
        assert np.array_equal(np.load(fa.with_suffix(".npy")), np.load(fb.with_suffix(".npy")))
    assert a.rays == b.rays
    # each frame's units were the tasks, under the one driver
    assert all(m["distributed"] and m["workers"] == 2 for m in b.frame_meta)


def test_a_stop_after_the_first_frame_starts_no_other_frame_on_dask(client, tmp_path):
    """Before: every frame was one task, submitted at once, so a Ctrl-C after frame 0 let
    the others render at full quality. Now no unit of a later frame is ever submitted."""
    from spectral.render.animation import render_animation
    from spectral.render.driver import StopSignal

    stop = StopSignal()
    res = render_animation(SCENE, 3, "camera-orbit:90", tmp_path / "d.png", client=client,
                           size=SIZE, spp=1, stop=stop,
                           on_frame=lambda i, path: stop.request("SIGINT"))
    assert res.interrupted and res.signal == "SIGINT"
    assert [p.name for p in res.frames] == ["d_0000.png"]
    assert not (tmp_path / "d_0001.png").exists() and not (tmp_path / "d_0002.png").exists()


def test_cli_distributed_with_checkpoint_equals_local(reference, tmp_path, capsys):
    pytest.importorskip("distributed")
    from spectral.cli import main

    out = tmp_path / "d.png"
    rc = main(["render", SCENE, "--size", "48x32", "--spp", str(SPP), "-o", str(out),
               "--distributed", "--workers", "1", "--checkpoint", "--quiet"])
    assert rc == 0, capsys.readouterr().err
    assert out.with_suffix(".ckpt").exists()
    assert np.array_equal(np.load(out.with_suffix(".npy")), reference.xyz.astype(np.float32))
