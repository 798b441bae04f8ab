"""Checkpoints: an interrupted render resumed equals the uninterrupted one, bit for bit; a
checkpoint cut short or corrupted is refused with one line, never read."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from spectral.errors import CheckpointError
from spectral.render import render
from spectral.render.checkpoint import read_checkpoint
from spectral.render.plan import passes

SCENE, SIZE, SPP = "whitted", (48, 32), 4   # as the reference of conftest.py


def test_interrupted_then_resumed_equals_uninterrupted(reference, tmp_path, same_image):
    ck = tmp_path / "r.ckpt"
    # A time budget that is spent at once stops after the first pass, like a kill would.
    part = render(SCENE, size=SIZE, spp=SPP, checkpoint=ck, time_budget=1e-9)
    assert part.spp == 1
    head = read_checkpoint(ck).header
    # the first pass of 2 tiles is done, of 2 tiles × the schedule's passes
    assert (head["units_done"], head["units"]) == (2, 2 * len(passes(SPP)))
    done = render(SCENE, size=SIZE, spp=SPP, checkpoint=ck, resume=True)
    same_image(done, reference)
    assert done.extra["resumed"] is True
    # A finished checkpoint resumes to the same image without rendering anything.
    same_image(render(SCENE, size=SIZE, spp=SPP, checkpoint=ck, resume=True), reference)


def test_checkpointed_render_without_interruption_is_the_plain_render(reference, tmp_path, same_image):
    res = render(SCENE, size=SIZE, spp=SPP, checkpoint=tmp_path / "c.ckpt",
                 checkpoint_every=0.0)
    same_image(res, reference)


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


def test_killed_client_keeps_its_last_checkpoint(reference, tmp_path, same_image):
    """SIGKILL a rendering process; what it left resumes to the uninterrupted image."""
    ck = tmp_path / "k.ckpt"
    script = textwrap.dedent(f"""
        import time
        from spectral.render import render, units
        slow = units.Runner.run
        def run(self, *a):  # slow enough to be killed mid-render; results unchanged
            time.sleep(0.15)
            return slow(self, *a)
        units.Runner.run = run
        render({SCENE!r}, size={SIZE!r}, spp={SPP}, spp_per_pass=1,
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
    same_image(done, render(SCENE, size=SIZE, spp=SPP, spp_per_pass=1))


def test_units_arriving_out_of_order_are_merged_in_pass_order():
    from spectral.render.film import Progress
    from spectral.render.plan import Unit, make_plan

    plan = make_plan(4, 2, integrator="whitted", spp=3, photons=1, seed=0, tile=2,
                     scene_hash="x", spp_per_pass=1)
    rng = np.random.default_rng(1)
    units = {Unit(0, k, p): rng.normal(size=(2, 2, 3)) * 10.0 ** rng.integers(-8, 8)
             for k in range(len(plan.tracks[0].regions)) for p in range(3)}
    ordered, shuffled = Progress(plan), Progress(plan)
    for u in plan.order():
        ordered.offer(u, units[u], 1)
    arrival = list(units)[::-1]                      # every tile's last pass first
    merged = [shuffled.offer(u, units[u], 1) for u in arrival]
    assert merged[:2] == [0, 0] and sum(merged) == 4 * 2 * 3   # the work: pixels × samples
    assert shuffled.offer(Unit(0, 0, 0), units[Unit(0, 0, 0)], 1) == 0  # run twice: once
    assert np.array_equal(ordered.films[0].sums, shuffled.films[0].sums)
    assert np.array_equal(shuffled.films[0].count, np.full((2, 4), 3))
    assert shuffled.complete and shuffled.films[0].rays == len(units)


