"""``spectral bench raster``: frames and triangles per second of the rasterizer.

The scene of ``shared/peers/raster_scene.py`` (BENCHMARKS.md, "Raster"): 512×512, an
icosphere of radius 1 (``trimesh.creation.icosphere(subdivisions=6)``: 81,920 triangles, and
``=8``: 1,310,720), eye orbiting at (0, 1.9, 4) → origin, vertical FOV 40°, one white point
light at (3, 4, 5), Ka = 0.1, Kd = 0.7, Ks = 0.5, p = 32, colour (0.9, 0.55, 0.25), no
distance term, no culling. Each shading mode with one thread and with all threads, warm (the
kernels' compile and the mesh upload are excluded; the image is in host memory after every
frame). The peer is OpenGL on Mesa llvmpipe (both cores), as measured in BENCHMARKS.md on
this kind of machine; its figures are quoted, not re-measured, so compare ratios loosely.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import resource
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from spectral.bench import record
from spectral.bench.peers import not_available, run_peer_rows
from spectral.geometry import meshes as M
from spectral.output import write_text
from spectral.raster import Rasterizer, RasterLight, RasterMaterial, geometry_from_meshes, raster
from spectral.scene import Camera

# BENCHMARKS.md, "Raster": moderngl on Mesa llvmpipe (LLVM 15, both cores), fps at 512×512
PEER_FPS = {"ico6": {"flat": 62.0, "gouraud": 72.0, "phong": 51.0},
            "ico8": {"flat": 8.1, "gouraud": 9.0, "phong": 8.1}}
MESHES = {"ico6": 6, "ico8": 8}
MODES = ("flat", "gouraud", "phong")
RSS_LIMIT_MIB = 2048


def _rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def machine_parallelism(threads: int) -> float:
    """How much faster ``threads`` threads of plain compute (SHA-256, which releases the GIL)
    run than one: what this machine grants right now, to read the scaling figures against."""
    data = b"\0" * (48 << 20)
    t = time.perf_counter()
    hashlib.sha256(data).digest()
    one = time.perf_counter() - t
    with ThreadPoolExecutor(threads) as pool:
        t = time.perf_counter()
        list(pool.map(lambda _: hashlib.sha256(data).digest(), range(threads)))
        many = time.perf_counter() - t
    return threads * one / many


def _orbit_eye(deg: float) -> tuple[float, float, float]:
    a = np.radians(deg)
    return (4.0 * np.sin(a), 1.9, 4.0 * np.cos(a))


def bench_mesh(name: str, subdivisions: int, threads_list, frames: int, size: int,
               warmup: int = 2) -> list[dict]:
    """Median frame time per (mode, threads) for one icosphere."""
    t0 = time.perf_counter()
    mesh = M.icosphere(subdivisions)
    geom = geometry_from_meshes([(mesh, RasterMaterial(0.1, 0.7, 0.5, 32.0, (0.9, 0.55, 0.25)),
                                  True)])
    load_s = time.perf_counter() - t0
    lights = [RasterLight((3.0, 4.0, 5.0), (1.0, 1.0, 1.0))]
    rows = []
    for threads in threads_list:
        t0 = time.perf_counter()
        r = Rasterizer(geom, threads=threads)
        setup_s = time.perf_counter() - t0
        try:
            for mode in MODES:
                def frame(i):
                    cam = Camera(eye=_orbit_eye(i), look_at=(0, 0, 0), fov_deg=40.0)
                    return r.render(cam, lights, shading=mode, size=(size, size), ambient=1.0,
                                    copy=False)
                for i in range(warmup):
                    frame(i)
                ts = []
                before = record.load()
                for i in range(frames):
                    t = time.perf_counter()
                    res = frame(warmup + i)
                    ts.append(time.perf_counter() - t)
                med = float(np.median(ts))
                record.measured("raster", f"ours {name} {mode}", threads, med, before,
                                fps=1.0 / med, mtris_per_s=mesh.n_faces / med / 1e6)
                rows.append(dict(mesh=name, tris=mesh.n_faces, mode=mode, threads=threads,
                                 median_s=med, min_s=float(min(ts)), fps=1.0 / med,
                                 mtris_s=mesh.n_faces / med / 1e6,
                                 covered=int((res.face_id >= 0).sum()),
                                 load_s=load_s, setup_s=setup_s,
                                 stages_ms={k: round(v * 1e3, 2) for k, v in res.timings.items()
                                            if k in ("vertices", "bin_count", "bin_write",
                                                     "tiles")}))
        finally:
            r.close()
    return rows


def _parse(argv):
    ap = argparse.ArgumentParser(prog="spectral bench raster", description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="fewer frames (5 for 82k triangles, 3 for 1.31M)")
    ap.add_argument("--frames", type=int, default=None, help="timed frames per case")
    ap.add_argument("--threads", type=int, default=None,
                    help="the 'all threads' count (default: one per core)")
    ap.add_argument("--meshes", default="ico6,ico8", help="comma-separated: ico6, ico8")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--rows-json", default=None, metavar="FILE",
                    help="also write the rows (with each stage's milliseconds) to this JSON "
                         "file (--json, after the name as before it, prints the JSON lines)")
    ap.add_argument("--peers", action="store_true", help="also run OpenGL (moderngl on Mesa "
                    "llvmpipe, ~/.venvs/peer-gl) before and after ours, in this run")
    ap.add_argument("--peers-dir", default=None, help="folder of the peer scripts (default "
                    "$SPECTRAL_PEERS, or the checkout's ../shared/peers)")
    a = ap.parse_args(argv)
    a.names = [m.strip() for m in a.meshes.split(",") if m.strip()]
    for n in a.names:
        if n not in MESHES:
            ap.error(f"unknown mesh {n!r} (known: {', '.join(MESHES)})")
    return a


# our meshes by the names of the peer's scene (shared/peers/raster_scene.py)
PEER_MESH = {"ico6": "ico6_82k", "ico8": "ico8_1.3M"}


def run_llvmpipe(a) -> list[dict] | None:
    """The peer's rows (mesh, mode, fps) from one run of its benchmark, or None."""

    before = record.load()
    rows = run_peer_rows("mgl_anchor.py", ["bench", "--frames", str(a.frames or 15)],
                         "~/.venvs/peer-gl", {"ANCHOR_RES": str(a.size)}, a.peers_dir)
    for r in rows or []:
        record.measured("raster", f"OpenGL llvmpipe {r['mesh']} {r['mode']}", None,
                        r["median_s"], before, fps=r["fps"])
    return rows or None


def _peer_fps(runs: list[list[dict]] | None, mesh: str, mode: str, size: int) -> tuple:
    """The peer's fps for one case: the median of this run's peer runs, or the quoted one."""
    if runs:
        fps = [r["fps"] for rows in runs for r in rows
               if r["mesh"] == PEER_MESH.get(mesh) and r["mode"] == mode]
        if fps:
            return float(np.median(fps)), "run"
    return (PEER_FPS[mesh][mode] if size == 512 else float("nan")), "quoted"


def _print_table(rows: list[dict], size: int, peer_runs=None) -> None:
    """One line per case, with the peer's fps (run beside ours, or quoted at 512×512) and
    our ratio to it."""
    hdr = (f"{'mesh':<6} {'triangles':>10} {'mode':<8} {'thr':>3} {'ms':>8} {'fps':>7} "
           f"{'Mtri/s':>7} {'llvmpipe fps':>12} {'':6} {'ratio':>6}")
    print()
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        peer, how = _peer_fps(peer_runs, r["mesh"], r["mode"], size)
        ratio = r["fps"] / peer
        print(f"{r['mesh']:<6} {r['tris']:>10,} {r['mode']:<8} {r['threads']:>3} "
              f"{r['median_s'] * 1e3:>8.2f} {r['fps']:>7.1f} {r['mtris_s']:>7.1f} "
              f"{peer:>12.1f} {how:6} {ratio:>6.2f}")
        r["peer_fps"], r["peer"], r["ratio"] = peer, how, ratio


def _print_scaling(rows: list[dict], names, all_threads: int) -> None:
    """All threads against one, per mesh and mode."""
    print()
    for name in names:
        for mode in MODES:
            one = [r for r in rows if (r["mesh"], r["mode"], r["threads"]) == (name, mode, 1)]
            many = [r for r in rows if (r["mesh"], r["mode"], r["threads"]) ==
                    (name, mode, all_threads)]
            if one and many:
                print(f"scaling {name} {mode:<8}: {all_threads} threads "
                      f"{one[0]['median_s'] / many[0]['median_s']:.2f}x one thread")


def main(argv: list[str] | None = None) -> int:
    a = _parse(argv)
    all_threads = a.threads or os.cpu_count() or 1
    threads_list = sorted({1, all_threads})
    print(f"raster benchmark: {a.size}x{a.size}, threads {threads_list}, "
          f"{os.cpu_count()} CPU cores; warm, median of "
          f"{a.frames or ('5/3' if a.quick else '15/7')} frames")
    if all_threads > 1:
        print(f"machine check: {all_threads} threads of plain compute ran "
              f"{machine_parallelism(all_threads):.2f}x one thread (a shared, busy machine "
              "gives less than the core count)")
    rows, peer_runs = [], []
    if a.peers:
        peer_runs.append(run_llvmpipe(a))
    t0 = time.perf_counter()
    raster(M.icosphere(1), size=(16, 16), threads=1)
    print(f"compile/load of the kernels: {time.perf_counter() - t0:.1f} s (not counted)")
    for name in a.names:
        frames = a.frames or ((5 if MESHES[name] < 8 else 3) if a.quick
                              else (15 if MESHES[name] < 8 else 7))
        rows += bench_mesh(name, MESHES[name], threads_list, frames, a.size)
        print(f"  {name}: loaded ({rows[-1]['tris']:,} triangles, mesh + normals "
              f"{rows[-1]['load_s']:.2f} s), peak RSS so far {_rss_mib():.0f} MiB")
    if a.peers:
        peer_runs.append(run_llvmpipe(a))
        peer_runs = [r for r in peer_runs if r]
        if not peer_runs:
            print(not_available("OpenGL llvmpipe", "~/.venvs/peer-gl",
                                "moderngl trimesh imageio numpy scipy", "mgl_anchor.py",
                                a.peers_dir))
    _print_table(rows, a.size, peer_runs)
    if len(threads_list) > 1:
        _print_scaling(rows, a.names, all_threads)
    if all_threads > 1:
        print(f"machine check after: {machine_parallelism(all_threads):.2f}x")
    peak = _rss_mib()
    print()
    print(f"peak RSS {peak:.0f} MiB (limit for the 1.31M mesh: {RSS_LIMIT_MIB} MiB) - "
          f"{'ok' if peak <= RSS_LIMIT_MIB else 'OVER'}")
    print("peer: OpenGL (moderngl) on Mesa llvmpipe, both cores: run = the median of its runs "
          "before and after ours (--peers), quoted = BENCHMARKS.md; ratio = our fps / peer fps")
    if a.rows_json:
        write_text(a.rows_json, json.dumps(dict(rows=rows, peak_rss_mib=peak,
                                           cpu_count=os.cpu_count()), indent=1))
    return 0
