"""``spectral bench light``: forward light tracing on the prism scenes.

Prints photons per second with 1 and with all threads on ``newton-prism`` (benchmark P1),
and the time to a clean band: the photon count is doubled until the band's relative RMS
error against a converged reference (16× the photons of the last step) falls below
``--clean`` (5 % by default), over the pixels where the reference band is at least 10 % of
its peak. LuxCoreRender takes about 20 s for a clean P1 band on this kind of machine
(BENCHMARKS.md).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from spectral.bench import record
from spectral.bench.peers import quoted
from spectral.device import default_threads
from spectral.render import render
from spectral.scene import load_scene


def _render(scene, photons, threads):
    t0 = time.perf_counter()
    res = render(scene, integrator="light", photons=photons, threads=threads)
    return time.perf_counter() - t0, res


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="spectral bench light", description=__doc__)
    p.add_argument("--photons", type=int, default=2_000_000)
    p.add_argument("--clean", type=float, default=0.05)
    p.add_argument("--size", default="480x360")
    p.add_argument("--quick", action="store_true")
    a = p.parse_args(argv)
    w, h = (int(v) for v in a.size.split("x"))
    scene = load_scene("newton-prism", {"render": {"width": w, "height": h}})
    n_all = default_threads()
    if a.quick:
        a.photons = 500_000
    print(f"machine: {os.cpu_count()} cores, {n_all} usable; warp CPU kernels; newton-prism "
          f"(P1) at {w}x{h}")
    _render(scene, 10_000, 1)  # compile/load outside the timing
    rates = {}
    for threads in sorted({1, n_all}):
        before = record.load()
        t, res = _render(scene, a.photons, threads)
        record.measured("light", "ours newton-prism (P1)", threads, t, before,
                        photons_per_s=a.photons / t, mrays_per_s=res.rays / t / 1e6)
        rates[threads] = a.photons / t
        print(f"photons  threads={threads}  {a.photons:,} in {t:6.2f} s  "
              f"{a.photons / t / 1e6:5.2f} M photons/s  {res.rays / t / 1e6:5.2f} M rays/s")
    if n_all > 1:
        print(f"scaling {n_all} threads / 1: {rates[n_all] / rates[1]:.2f}x")

    steps = [125_000 * 2 ** k for k in range(6 if not a.quick else 4)]
    _, ref = _render(scene, steps[-1] * 16 if not a.quick else steps[-1] * 4, n_all)
    Y = ref.xyz[..., 1]
    band = Y > 0.1 * Y.max()
    print(f"clean band: relative RMS error over {band.sum():,} band pixels against a "
          f"reference of {ref.extra['photons']:,} photons")
    clean_at = None
    for n in steps:
        t, res = _render(scene, n, n_all)
        err = float(np.sqrt(np.mean((res.xyz[band] - ref.xyz[band]) ** 2))
                    / np.sqrt(np.mean(ref.xyz[band] ** 2)))
        print(f"  {n:>10,} photons  {t:6.2f} s  error {100 * err:5.2f} %")
        if err < a.clean and clean_at is None:
            clean_at = t
    if clean_at is None:
        print(f"no clean band (< {100 * a.clean:.0f} %) within {steps[-1]:,} photons")
    else:
        lux = quoted("p1")["LuxCoreRender"]
        print(f"time to a clean band (< {100 * a.clean:.0f} % RMS): {clean_at:.2f} s; "
              f"LuxCoreRender ~{lux:.0f} s on this kind of machine: "
              f"{lux / clean_at:.1f}x faster")
    return 0
