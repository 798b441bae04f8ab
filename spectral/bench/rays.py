"""``spectral bench rays``: raw closest-hit ray casting on a triangle mesh.

The raw-casting benchmark of BENCHMARKS.md: the 81,920-triangle icosphere
(``trimesh.creation.icosphere(subdivisions=6)``), 1,000,000 random rays whose origins lie on
a radius-3 sphere, aimed at random points in a radius-1.2 ball (about 84 % hit), cast with
``wp.mesh_query_ray`` — the query the tracer's mesh scenes use — in one launch and in one
launch per thread over equal shares of the rays. Prints rays per second beside the peers.
"""

from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from spectral.bench import record
from spectral.bench.peers import quoted, run_peer
from spectral.device import default_threads


def _rays(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    o = rng.normal(size=(n, 3))
    o *= 3.0 / np.linalg.norm(o, axis=1, keepdims=True)
    t = rng.normal(size=(n, 3))
    t *= (1.2 * rng.random(n) ** (1 / 3) / np.linalg.norm(t, axis=1))[:, None]
    d = t - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return o.astype(np.float32), d.astype(np.float32)


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="spectral bench rays", description=__doc__)
    p.add_argument("--rays", type=int, default=1_000_000)
    p.add_argument("--subdivisions", type=int, default=6)
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--peers", action="store_true",
                   help="also run Embree 4 through embreex (~/.venvs/peer-ray) in this run")
    p.add_argument("--peers-dir", default=None, help="folder of the peer scripts (default "
                   "$SPECTRAL_PEERS, or the checkout's ../shared/peers)")
    a = p.parse_args(argv)
    import trimesh

    from spectral.device.runtime import wp
    from kernels.probes import probe_mesh_rays

    mesh = trimesh.creation.icosphere(subdivisions=a.subdivisions, radius=1.0)
    pts = wp.array(np.asarray(mesh.vertices, np.float32), dtype=wp.vec3)
    idx = wp.array(np.asarray(mesh.faces, np.int32).reshape(-1), dtype=int)
    wm = wp.Mesh(points=pts, indices=idx)
    o, d = _rays(a.rays)
    n_all = default_threads()
    parts = np.array_split(np.arange(a.rays), n_all)
    bufs = [(wp.array(o[s], dtype=wp.vec3), wp.array(d[s], dtype=wp.vec3),
             wp.zeros(len(s), dtype=float)) for s in parts]
    whole = (wp.array(o, dtype=wp.vec3), wp.array(d, dtype=wp.vec3),
             wp.zeros(a.rays, dtype=float))

    def launch(b):
        wp.launch(probe_mesh_rays, dim=b[0].shape[0], inputs=[wm.id, b[0], b[1], b[2]])

    launch(whole)  # compile/load outside the timing
    print(f"machine: {os.cpu_count()} cores; {len(mesh.faces):,} triangles, {a.rays:,} rays, "
          f"median of {a.runs}")
    before = record.load()
    t1 = []
    for _ in range(a.runs):
        t = time.perf_counter()
        launch(whole)
        t1.append(time.perf_counter() - t)
    hits = float((whole[2].numpy() > 0).mean())
    tn = []
    with ThreadPoolExecutor(n_all) as pool:
        for _ in range(a.runs):
            t = time.perf_counter()
            list(pool.map(launch, bufs))
            tn.append(time.perf_counter() - t)
    r1, rn = a.rays / np.median(t1) / 1e6, a.rays / np.median(tn) / 1e6
    record.measured("rays", "ours wp.mesh_query_ray, 1 launch", 1, float(np.median(t1)),
                    before, mrays_per_s=r1)
    record.measured("rays", "ours wp.mesh_query_ray", n_all, float(np.median(tn)), before,
                    mrays_per_s=rn)
    print(f"ours, 1 launch:                {r1:5.2f} M rays/s  ({100 * hits:.0f} % hit)")
    print(f"ours, {n_all} threads x 1/{n_all} of the rays: {rn:5.2f} M rays/s  "
          f"(scaling {rn / r1:.2f}x)")
    if a.peers:
        _embree(a, rn)
    _quoted(rn)
    return 0


def _quoted(ours: float) -> None:
    print("peers (BENCHMARKS.md, this kind of machine):")
    for name, v in quoted("rays").items():
        print(f"  {name:38s} {v:5.2f} M rays/s   ours/peer {ours / v:4.2f}")
        record.quoted_figure("rays", name, mrays_per_s=v)


def _embree(a, ours: float) -> None:
    """Embree 4 (embreex) on the same mesh and the same kind of rays, in this run."""
    before = record.load()
    rec = run_peer("bench_rays.py", [str(a.rays), str(a.subdivisions)], "~/.venvs/peer-ray",
                   folder=a.peers_dir)
    if rec is None:
        print("Embree 4 (side by side): not available (python3 -m venv ~/.venvs/peer-ray && "
              "~/.venvs/peer-ray/bin/pip install embreex trimesh warp-lang numpy)")
        return
    for key, threads in (("embreex_1thread", 1), ("embreex_2threads", 2)):
        m = rec[key]
        print(f"Embree 4 (embreex), {threads} thread(s), this run: {m['Mrays_per_s']:5.2f} M "
              f"rays/s   ours/peer {ours / m['Mrays_per_s']:4.2f}")
        record.measured("rays", "Embree 4 (embreex)", threads, m["median_s"], before,
                        mrays_per_s=m["Mrays_per_s"])
