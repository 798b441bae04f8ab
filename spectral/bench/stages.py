"""``spectral bench stages``: where a Whitted camera sample's time goes, on one core.

The Whitted kernel stopped after each stage (kernels.stages): camera samples alone
(position, filter, four wavelengths, film), with their primary rays, and the full kernel
(shadow rays, the branch tree). One launch per pass over the whole image on one thread;
nanoseconds per camera sample, medians of ``--runs``. The launch set-up is measured apart:
the same samples in passes of 1 and of ``--spp`` samples; the difference per pixel and
launch is what each pass costs a pixel before its first sample. It is measured twice: with
a thread a row, as the renderer launches on the CPU, and with a thread a pixel, as on a GPU
(:func:`spectral.device.runtime.pixels_per_thread`).
"""

from __future__ import annotations

import argparse
import statistics
import time

from spectral.bench import record
from spectral.device.pack import pack_scene
from spectral.device.runtime import launch_camera, wp
from spectral.scene import load_scene


def _time(kernel, packed, n: int, spp: int, per_launch: int, runs: int, stage=None,
          per: int | None = None) -> float:
    """Median seconds of rendering spp samples per pixel in launches of per_launch (a stage
    kernel up to ``stage``), ``per`` pixels a thread (by default the renderer's choice)."""
    cam, sc = packed.camera, packed.scene
    w, h = packed.width, packed.height
    out = wp.zeros(n, dtype=wp.vec3, device="cpu")
    rays = wp.zeros(n, dtype=int, device="cpu")
    extra = [] if stage is None else [stage]
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        for s0 in range(0, spp, per_launch):
            launch_camera(kernel, "cpu", sc, cam, (0, 0, w, h), s0, min(spp, s0 + per_launch),
                          out, rays, *extra, per=per)
        wp.synchronize_device("cpu")
        times.append(time.perf_counter() - t0)
    assert h * w == n
    return statistics.median(times)


def _parse(argv):
    p = argparse.ArgumentParser(prog="spectral bench stages", description=__doc__)
    p.add_argument("--scene", default="whitted")
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--spp", type=int, default=16)
    p.add_argument("--runs", type=int, default=3)
    return p.parse_args(argv)


def main(argv: list[str]) -> int:
    from kernels.stages import STAGE_CAMERA, STAGE_PRIMARY, render_stage
    from kernels.whitted import render_whitted

    a = _parse(argv)
    packed = pack_scene(load_scene(a.scene), width=a.size, height=a.size)
    n = a.size * a.size
    kernels = (("camera samples (position, filter, λ, film)", render_stage, STAGE_CAMERA),
               ("+ primary ray (closest hit)", render_stage, STAGE_PRIMARY),
               ("+ shadow rays and the branch tree (full)", render_whitted, None))
    for _, k, stage in kernels:
        _time(k, packed, n, 1, 1, 1, stage)  # compile and load outside the timing
    print(f"{a.scene} {a.size}x{a.size}, {a.spp} spp, one thread, one launch per pass; "
          f"ns per camera sample (median of {a.runs})")
    prev = 0.0
    for label, k, stage in kernels:
        before = record.load()
        sec = _time(k, packed, n, a.spp, a.spp, a.runs, stage)
        ns = sec / (n * a.spp) * 1e9
        record.measured("stages", f"ours {label}", 1, sec, before, ns_per_sample=ns)
        print(f"  {label:45s} {ns:8.1f} ns  (stage {ns - prev:+8.1f} ns)")
        prev = ns
    for label, per in (("a thread a row, as rendered", None), ("a thread a pixel", 1)):
        one = _time(render_whitted, packed, n, a.spp, 1, a.runs, per=per)
        full = _time(render_whitted, packed, n, a.spp, a.spp, a.runs, per=per)
        setup = (one - full) / (n * (a.spp - 1)) * 1e9 if a.spp > 1 else float("nan")
        print(f"  launch set-up per pixel and pass (passes of 1 vs {a.spp}), {label}: "
              f"{setup:.1f} ns")
    return 0
