"""``spectral bench rays``: raw closest-hit ray casting on a triangle mesh.

The raw-casting benchmark of BENCHMARKS.md: the 81,920-triangle icosphere
(``trimesh.creation.icosphere(subdivisions=6)``), 1,000,000 random rays whose origins lie on
a radius-3 sphere, aimed at random points in a radius-1.2 ball (about 84 % hit); and as many
coherent rays, a pinhole camera's at distance 3 (one ray per pixel of a square image, the
sphere filling ~60 % of it); and the random rays again, sorted by where they are aimed, so
that the ratio of the two shows what memory and branch misses cost a random ray. Both mesh
structures the tracer has answer them, interleaved run by run: the 4-wide BVH
(:mod:`kernels.wide_bvh`, the renderer's default) and Warp's ``wp.mesh_query_ray``, in one
launch and in one launch per thread over equal shares of the rays. Prints rays per second
beside the peers: with ``--peers``, Embree 4 in the same run (once before ours and once
after) on the same mesh and the same three ray sets, whose hits are checked against ours.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from spectral.bench import record
from spectral.bench.peers import not_available, quoted, run_peer_rows
from spectral.device import default_threads
from spectral.geometry.morton import morton_order


EMBREE_ENV = "~/.venvs/peer-ray"
EMBREE_SCRIPT = Path(__file__).with_name("embree_sets.py")


def _rays(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    o = rng.normal(size=(n, 3))
    o *= 3.0 / np.linalg.norm(o, axis=1, keepdims=True)
    t = rng.normal(size=(n, 3))
    t *= (1.2 * rng.random(n) ** (1 / 3) / np.linalg.norm(t, axis=1))[:, None]
    d = t - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return o.astype(np.float32), d.astype(np.float32)


def _camera_rays(n: int):
    """A pinhole camera's rays at (0, 0, 3) looking at the origin, 45° field, pixel order."""
    side = max(1, int(round(np.sqrt(n))))
    c = (np.arange(side) + 0.5) / side * 2.0 - 1.0
    x, y = np.meshgrid(c * np.tan(np.radians(22.5)), -c * np.tan(np.radians(22.5)))
    d = np.stack([x.ravel(), y.ravel(), -np.ones(side * side)], 1)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = np.tile([0.0, 0.0, 3.0], (side * side, 1))
    return o.astype(np.float32), d.astype(np.float32)


def _sorted_rays(o: np.ndarray, d: np.ndarray):
    """The same rays in Morton order of where they are aimed (3 units along, at the ball
    they aim into): rays that follow each other cross the same nodes, so the tree is warm in
    cache and the branches repeat. Each ray does the same work as in random order; what the
    order saves is what memory and branch misses cost a random ray."""
    order = morton_order(o + 3.0 * d)
    return o[order], d[order]


def _parse(argv):
    p = argparse.ArgumentParser(prog="spectral bench rays", description=__doc__)
    p.add_argument("--rays", type=int, default=1_000_000)
    p.add_argument("--subdivisions", type=int, default=6)
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--peers", action="store_true", help="also run Embree 4 through embreex "
                   f"({EMBREE_ENV}) in this run, on the same rays")
    return p.parse_args(argv)


def _structures(mesh) -> dict:
    """Both mesh structures of the mesh, built once: name → (kernel, handle, what to keep),
    and the 4-wide build's seconds."""
    from spectral.device.meshes import wide_bvh_struct
    from spectral.device.runtime import wp
    from kernels.probes import probe_mesh_rays, probe_wide_closest

    V = np.asarray(mesh.vertices, np.float32)
    F = np.asarray(mesh.faces, np.int32).reshape(-1)
    pts, idx = wp.array(V, dtype=wp.vec3), wp.array(F, dtype=int)
    wm = wp.Mesh(points=pts, indices=idx)
    t0 = time.perf_counter()
    bvh = wide_bvh_struct(V, F, "cpu")
    build = time.perf_counter() - t0
    return {"4-wide BVH": (probe_wide_closest, bvh, None),
            "wp.mesh_query_ray": (probe_mesh_rays, wm.id, (pts, idx, wm))}, build


def _launchers(structures: dict, o, d, n_all):
    """(structure name → (one launch, per-thread launches, the hit distances))."""
    from spectral.device.runtime import wp

    parts = np.array_split(np.arange(len(o)), n_all)
    out = {}
    for name, (kernel, handle, _) in structures.items():
        bufs = [(wp.array(o[s], dtype=wp.vec3), wp.array(d[s], dtype=wp.vec3),
                 wp.zeros(len(s), dtype=float)) for s in parts]
        whole = (wp.array(o, dtype=wp.vec3), wp.array(d, dtype=wp.vec3),
                 wp.zeros(len(o), dtype=float))

        def launch(b, kernel=kernel, handle=handle):
            wp.launch(kernel, dim=b[0].shape[0], inputs=[handle, b[0], b[1], b[2]])

        launch(whole)  # compile/load outside the timing
        out[name] = (lambda w=whole, f=launch: f(w), bufs, launch, whole[2])
    return out


def _measure(a, label, o, d, structures, n_all):
    """Interleaved runs of both structures on one ray set; their rays per second."""
    runs = _launchers(structures, o, d, n_all)
    times = {(k, n): [] for k in runs for n in (1, n_all)}
    before = record.load()
    with ThreadPoolExecutor(n_all) as pool:
        for _ in range(a.runs):
            for k, (one, bufs, launch, _t) in runs.items():
                t = time.perf_counter()
                one()
                times[(k, 1)].append(time.perf_counter() - t)
                t = time.perf_counter()
                list(pool.map(launch, bufs))
                times[(k, n_all)].append(time.perf_counter() - t)
    hits = {k: v[3].numpy() for k, v in runs.items()}
    agree = float(np.mean((hits["4-wide BVH"] > 0) == (hits["wp.mesh_query_ray"] > 0)))
    rates = {}
    print(f"{label} rays ({100 * float((hits['4-wide BVH'] > 0).mean()):.0f} % hit; the two "
          f"structures agree on {100 * agree:.4f} % of the rays):")
    for (k, n), ts in times.items():
        r = len(o) / float(np.median(ts)) / 1e6
        rates[(k, n)] = r
        record.measured("rays", f"ours {k}, {label} rays", n, float(np.median(ts)), before,
                        mrays_per_s=r)
        print(f"  ours {k:18s} {n} thread{'s' if n > 1 else ' '}  {r:5.2f} M rays/s")
    for n in sorted({1, n_all}):
        w, m = rates[("4-wide BVH", n)], rates[("wp.mesh_query_ray", n)]
        print(f"  4-wide / wp.mesh_query_ray, {n} thread{'s' if n > 1 else ''}: {w / m:4.2f}x")
    return rates, hits["4-wide BVH"]


def main(argv: list[str]) -> int:
    a = _parse(argv)
    import trimesh

    mesh = trimesh.creation.icosphere(subdivisions=a.subdivisions, radius=1.0)
    n_all = default_threads()
    print(f"machine: {os.cpu_count()} cores; {len(mesh.faces):,} triangles, {a.rays:,} rays "
          f"per set, median of {a.runs} interleaved runs")
    structures, build = _structures(mesh)
    print(f"4-wide BVH: {f'built in {build:.2f} s' if build > 0.01 else 'from the cache'}")
    sets = {"random": _rays(a.rays), "camera": _camera_rays(a.rays)}
    sets["sorted"] = _sorted_rays(*sets["random"])
    with tempfile.TemporaryDirectory() as tmp:
        src = _embree_input(Path(tmp), mesh, sets) if a.peers else None
        peer_runs = [run_embree(a, src, sets, n_all)] if a.peers else []
        ours = {k: _measure(a, k, *od, structures, n_all) for k, od in sets.items()}
        if a.peers:
            peer_runs.append(run_embree(a, src, sets, n_all))
            _embree(peer_runs, ours, n_all)
    for n in sorted({1, n_all}):
        r, q = ours["random"][0][("4-wide BVH", n)], ours["sorted"][0][("4-wide BVH", n)]
        print(f"4-wide BVH, {n} thread{'s' if n > 1 else ''}: the random rays sorted by where "
              f"they go run {q / r:4.2f}x as fast (the same work per ray: the rest is what "
              "memory and branch misses cost them)")
    # the quoted peers against our faster structure, at their thread counts, on random rays
    one, many = (_faster(ours["random"][0], n) for n in (1, n_all))
    _quoted(one, many)
    return 0


def _quoted(one: float, many: float) -> None:
    """The quoted peers beside our rate at their thread count (one thread or all)."""
    print("peers (BENCHMARKS.md, this kind of machine; quoted, not run):")
    for name, v in quoted("rays").items():
        ours = one if ("1 thread" in name or "1 launch" in name) else many
        print(f"  {name:38s} {v:5.2f} M rays/s   ours/peer {ours / v:4.2f}")
        record.quoted_figure("rays", name, mrays_per_s=v)


def _faster(rates: dict, threads: int) -> float:
    """Our faster mesh structure's rate at a thread count (M rays/s)."""
    return max(rates[(k, threads)] for k in ("4-wide BVH", "wp.mesh_query_ray"))


def _embree_input(folder: Path, mesh, sets: dict) -> Path:
    """The file Embree's script reads: our mesh and our ray sets (written once per bench)."""
    src = folder / "sets.npz"
    np.savez(src, V=np.asarray(mesh.vertices, np.float32), F=np.asarray(mesh.faces, np.int32),
             **{f"{p}_{k}": v for k, od in sets.items() for p, v in zip("od", od)})
    return src


def run_embree(a, src: Path, sets: dict, n_all: int) -> dict | None:
    """One run of Embree 4 (embreex, in its own environment) on our mesh and our ray sets
    (``src``, :func:`_embree_input`): {(set, threads): M rays/s} and its hits
    {set: (face, t)}; None where its environment is missing or the run gave no figures."""
    before = record.load()
    dst = src.with_name("hits.npz")
    dst.unlink(missing_ok=True)
    rows = run_peer_rows(EMBREE_SCRIPT, [str(src), str(dst), str(a.runs), str(n_all)],
                         EMBREE_ENV)
    if not rows or not dst.exists():
        return None
    with np.load(dst) as z:
        hits = {k: (z[f"face_{k}"], z[f"t_{k}"]) for k in sets}
    rates = {}
    for r in rows:
        rates[(r["set"], r["threads"])] = r["mrays_per_s"]
        record.measured("rays", f"Embree 4 (embreex), {r['set']} rays", r["threads"],
                        r["median_s"], before, mrays_per_s=r["mrays_per_s"])
    return {"rates": rates, "hits": hits}


def _embree(runs: list, ours: dict, n_all: int) -> None:
    """Embree's rates from its runs before and after ours (their median) beside our faster
    structure's, per ray set and thread count, and how far its hits agree with ours."""
    runs = [r for r in runs if r]
    if not runs:
        print(not_available("Embree 4", EMBREE_ENV, "embreex numpy", EMBREE_SCRIPT))
        return
    for label, (rates, t_ours) in ours.items():
        face, t_emb = runs[-1]["hits"][label]
        hit_o, hit_e = t_ours > 0, face >= 0
        both = hit_o & hit_e
        dt = float(np.max(np.abs(t_ours[both] - t_emb[both]) / t_emb[both], initial=0.0))
        same = int(np.sum(hit_o == hit_e))
        print(f"Embree 4 (embreex), {label} rays: hit or miss as ours on {same:,} of "
              f"{len(face):,} rays ({100 * same / len(face):.4f} %); distances within "
              f"{dt:.1e} (relative) where both hit")
        for n in sorted({1, n_all}):
            got = [r["rates"][(label, n)] for r in runs]
            rate = float(np.median(got))
            mine = _faster(rates, n)
            print(f"  {n} thread{'s' if n > 1 else ' '}, this run: {rate:5.2f} M rays/s "
                  f"({', '.join(f'{g:.2f}' for g in got)}: before and after ours)   "
                  f"ours/peer {mine / rate:4.2f}")
