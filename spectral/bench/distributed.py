"""``spectral bench distributed``: a Dask LocalCluster against the local threaded renderer.

For a render large enough to amortise start-up (scene S1, ``whitted``, 512×512 at 64 spp by
default) it prints, per cluster size N:

- the start-up cost: starting the LocalCluster of N worker processes and connecting, then the
  first kernel load and scene pack on every worker (from Warp's disk cache, in parallel);
- the render time on the warm cluster, and its speed-up over the local threaded render (one
  thread per core, the same machine, the same image);
- the speed-up counting start-up too (what one cold ``--distributed`` command sees);
- whether the image is bit-identical to the local one (it must be).

On one machine the local renderer already runs one launch per core on threads, so a cluster
of processes on the same cores cannot be much faster; what the figures show is the overhead
of the task engine and its scaling with N. The gain comes from adding machines.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from spectral.device import default_threads
from spectral.errors import UserError
from spectral.limits import parse_size, positive_int
from spectral.render import render
from spectral.render.checkpoint import scene_hash
from spectral.render.executors import (connect, make_job, require_distributed, warm_kernels,
                                       worker_runner)
from spectral.render.plan import auto_tile, default_photons, make_plan
from spectral.scene import load_scene


def _warm(job) -> float:
    """Build this worker's runner for ``job`` (for ``client.run``); seconds it took."""
    t = time.perf_counter()
    worker_runner(job)
    return time.perf_counter() - t


def _machine() -> str:
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return (f"{default_threads()} cores usable ({os.cpu_count()} online), {model}, "
            f"{platform.system()} {platform.release()}, Python {platform.python_version()}")


def _load() -> str:
    # The machine may be shared: the load average says how far to trust the timings.
    try:
        return "load average " + ", ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "load average unknown"


def _versions() -> str:
    import dask
    import distributed
    import warp

    return (f"warp {warp.__version__}, dask {dask.__version__}, "
            f"distributed {distributed.__version__}")


def _parse(argv):
    p = argparse.ArgumentParser(prog="spectral bench distributed",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--scene", default="whitted", help="scene (default whitted, S1)")
    p.add_argument("--size", type=parse_size, default=(512, 512), help="WxH (512x512)")
    p.add_argument("--spp", type=positive_int, default=64, help="samples per pixel (64)")
    p.add_argument("--workers", default=None,
                   help="comma-separated cluster sizes (default: 1 and one per core)")
    p.add_argument("--repeat", type=positive_int, default=2,
                   help="time each render this many times and keep the best (2): the "
                        "machine may be shared")
    p.add_argument("--tile", type=positive_int, default=None,
                   help="tile side for the cluster (default: "
                        "spectral.render.plan.auto_tile, about two tiles per worker)")
    return p.parse_args(argv)


def _cluster_row(loaded, args, n: int, local) -> tuple:
    """Start a LocalCluster of n workers, warm it, time the render on it."""
    w, h = args.size
    tile = args.tile or auto_tile(w, h, n)
    plan = make_plan(w, h, integrator="whitted", spp=args.spp, photons=default_photons(w, h),
                     seed=loaded.model.render.seed, tile=tile, scene_hash=scene_hash(loaded))
    job = make_job(loaded, plan)
    warm_kernels(plan, "cpu")
    t = time.perf_counter()
    client, cluster = connect(workers=n)
    try:
        client.wait_for_workers(n, timeout=120)
        t_start = time.perf_counter() - t
        t = time.perf_counter()
        client.run(_warm, job)          # every worker: load kernels, pack the scene
        t_load = time.perf_counter() - t
        t_render = float("inf")
        for _ in range(args.repeat):
            t = time.perf_counter()
            res = render(loaded, client=client, size=args.size, spp=args.spp, tile=tile,
                         integrator="whitted")
            t_render = min(t_render, time.perf_counter() - t)
    finally:
        client.close()
        cluster.close()
    same = bool(np.array_equal(res.xyz, local.xyz) and res.rays == local.rays)
    return plan, tile, t_start, t_load, t_render, same


def main(argv: list[str] | None = None) -> int:
    require_distributed()
    args = _parse(argv or [])
    cores = default_threads()
    try:
        sizes = ([int(v) for v in args.workers.split(",")] if args.workers
                 else sorted({1, cores}))
    except ValueError:
        raise UserError(f"--workers {args.workers}: expected numbers like 1,2") from None
    loaded = load_scene(args.scene)
    w, h = args.size

    print(f"spectral bench distributed: {args.scene} {w}x{h}, {args.spp} spp")
    print(f"machine: {_machine()}")
    print(f"software: {_versions()}")
    print(f"before: {_load()}")
    render(loaded, size=(16, 16), spp=1, integrator="whitted")  # kernels loaded, as on a worker
    t_local = float("inf")
    for _ in range(args.repeat):
        t = time.perf_counter()
        local = render(loaded, size=args.size, spp=args.spp, integrator="whitted")
        t_local = min(t_local, time.perf_counter() - t)
    print(f"local threaded render ({cores} threads, best of {args.repeat}): {t_local:.2f} s, "
          f"{local.rays / t_local / 1e6:.2f} Mrays/s")
    print()
    head = (f"{'workers':>7}  {'tiles x px':>11}  {'cluster start':>13}  {'kernel load':>11}  "
            f"{'render':>8}  {'speed-up':>8}  {'with start-up':>13}  identical")
    print(head)
    print("-" * len(head))
    for n in sizes:
        plan, tile, t_start, t_load, t_render, same = _cluster_row(loaded, args, n, local)
        cold = t_start + t_load + t_render
        print(f"{n:>7}  {len(plan.tracks[0].regions):>5} x {tile:<3}  {t_start:>11.2f} s  "
              f"{t_load:>9.2f} s  {t_render:>6.2f} s  {t_local / t_render:>7.2f}x  "
              f"{t_local / cold:>12.2f}x  {'yes (bit for bit)' if same else 'NO'}")
    print(f"after: {_load()}")
    print()
    print(f"work units: tiles x {len(plan.tracks[0].steps)} passes, tiles of {args.tile or 'auto'} px "
          "(auto: about two per worker); speed-up = local threaded time / cluster time on "
          f"this machine (best of {args.repeat} each); 'with start-up' adds cluster start "
          "and the first kernel load.")
    return 0
