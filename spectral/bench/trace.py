"""``spectral bench [trace]``: the Whitted tracer on benchmark S1 and on a mesh scene.

Prints seconds, camera samples per second, rays per second (camera + secondary + shadow) and
the cores kept busy (CPU time over wall time) with 1 thread and with all threads, the
scaling, and a comparison with the peers' figures of BENCHMARKS.md. With ``--peers`` it also
runs Mitsuba 3 and LuxCoreRender on S1 through the peer scripts of the peers folder
(:mod:`spectral.bench.peers`) where their virtual environments exist, once before ours and
once after, so the ratios come from one run.
Timings are the median of ``--runs`` warm renders (kernels compiled and loaded before).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from spectral.bench import record
from spectral.bench.peers import not_available, quoted, run_peer
from spectral.device import default_threads
from spectral.render import render
from spectral.scene import load_scene, read_scene_data


def _time_render(scene, runs: int, **kw):
    """Median wall seconds of ``runs`` renders, the last result, and the median of the
    process's CPU seconds over wall seconds (how many cores were busy)."""
    render(scene, **{**kw, "size": (16, 16), "spp": 1})   # compile/load outside the timing
    times, busy, last = [], [], None
    for _ in range(runs):
        t0, c0 = time.perf_counter(), time.process_time()
        last = render(scene, **kw)
        times.append(time.perf_counter() - t0)
        busy.append((time.process_time() - c0) / times[-1])
    return statistics.median(times), last, statistics.median(busy)


def mesh_scene(subdivisions: int = 6) -> dict:
    """A glass icosphere (81,920 triangles at 6 subdivisions, smooth normals) and a mirror
    sphere over the S1 checkerboard, lit by S1's point light."""
    import trimesh

    path = Path(tempfile.gettempdir()) / f"spectral-bench-icosphere{subdivisions}.ply"
    if not path.exists():
        trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0).export(path)
    data, _, _ = read_scene_data("whitted")
    data = json.loads(json.dumps(data))
    data["scene"]["name"] = f"icosphere{subdivisions}"
    data["objects"][1] = {"type": "mesh", "file": str(path), "smooth": True,
                          "material": "glass", "transform": {"translate": [-1.1, 1.0, 0.0]}}
    return data


def _parse(argv: list[str]):
    p = argparse.ArgumentParser(prog="spectral bench trace", description=__doc__)
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--spp", type=int, default=16)
    p.add_argument("--peers", action="store_true",
                   help="also run Mitsuba 3 (~/.venvs/peer-mi) and LuxCoreRender "
                        "(~/.venvs/peer-lux) on S1, before and after ours, in this run")
    p.add_argument("--peers-dir", default=None,
                   help="folder of the peer scripts (default $SPECTRAL_PEERS, or the "
                        "checkout's ../shared/peers)")
    p.add_argument("--quick", action="store_true", help="256x256, 1 run")
    p.add_argument("--memory", action="store_true",
                   help="also render S1 at 3840x2160 in a child process and report its peak RSS")
    a = p.parse_args(argv)
    if a.quick:
        a.size, a.runs = 256, 1
    return a


# The peers run on S1 with --peers: (name, script, arguments, virtual environment)
S1_PEERS = (("Mitsuba 3 llvm_ad_spectral", "mi_s1.py", ["llvm_ad_spectral"], "~/.venvs/peer-mi",
             "mitsuba numpy pillow"),
            ("LuxCoreRender PATHCPU", "lux_s1.py", ["PATHCPU"], "~/.venvs/peer-lux",
             "pyluxcore numpy pillow"))


def run_s1_peers(a) -> dict[str, float | None]:
    """One run of each installed peer on S1: its median seconds (None when not installed)."""
    out = {}
    for name, script, args, venv, _ in S1_PEERS:
        before = record.load()
        rec = run_peer(script, args, venv, {"ANCHOR_RES": str(a.size),
                                            "ANCHOR_SPP": str(a.spp)}, a.peers_dir)
        out[name] = None if rec is None else float(rec["median_s"])
        if rec is not None:
            record.measured("trace", f"{name} S1", rec.get("threads"), rec["median_s"], before,
                            samples_per_s=a.size * a.size * a.spp / rec["median_s"])
    return out


def _peers(a, ours: float, samples: int, runs: list[dict]) -> None:
    print("\nS1 against the peers (BENCHMARKS.md figures, this kind of machine; "
          "ratio > 1: we are faster):")
    for name, sec in quoted("s1").items():
        print(f"  {name:30s} {sec:6.2f} s   ratio {sec / ours * (samples / 4194304):5.2f}"
              "   (quoted)")
        record.quoted_figure("trace", name, seconds=sec, size=512, spp=16)
    if not a.peers:
        return
    print("  in this run, before and after ours (median of their medians):")
    for name, script, _, venv, pkgs in S1_PEERS:
        got = [r[name] for r in runs if r.get(name) is not None]
        if not got:
            print("  " + not_available(name, venv, pkgs, script, a.peers_dir))
            continue
        sec = statistics.median(got)
        print(f"  {name:30s} {sec:6.2f} s   ratio {sec / ours:5.2f}   "
              f"({', '.join(f'{g:.2f}' for g in got)} s)")


def _memory() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "spectral", "render", "whitted", "--size",
                        "3840x2160", "--spp", "2", "-o", str(Path(tmp) / "4k.png"),
                        "--quiet"], check=True, capture_output=True)
        child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f"3840x2160 S1 render (2 spp, written to PNG/NPY/JSON) in a child process: "
          f"{time.perf_counter() - t0:.1f} s, peak RSS {child:.0f} MiB for the whole process "
          f"(target: < 1 GiB beyond the scene)")


def main(argv: list[str]) -> int:
    a = _parse(argv)
    n_all = default_threads()
    size = (a.size, a.size)
    samples = a.size * a.size * a.spp
    print(f"machine: {os.cpu_count()} cores, {n_all} usable; warp CPU kernels; "
          f"{a.size}x{a.size}, {a.spp} spp ({samples:,} camera samples), median of {a.runs}")
    rows, peer_runs = {}, []
    if a.peers:
        peer_runs.append(run_s1_peers(a))
    for label, scene in (("S1 whitted", load_scene("whitted")),
                         ("mesh icosphere6 (81,920 tris)", load_scene(mesh_scene(6)))):
        for threads in sorted({1, n_all}):
            before = record.load()
            t, res, busy = _time_render(scene, a.runs, size=size, spp=a.spp, threads=threads)
            record.measured("trace", f"ours {label}", threads, t, before,
                            samples_per_s=samples / t, mrays_per_s=res.rays / t / 1e6,
                            cores_busy=busy)
            rows[(label, threads)] = t
            print(f"{label:32s} threads={threads}  {t:7.3f} s  "
                  f"{samples / t / 1e6:6.2f} M samples/s  {res.rays / t / 1e6:6.2f} M rays/s  "
                  f"({res.rays / samples:.2f} rays/sample, {busy:.2f} cores busy)")
        if n_all > 1:
            print(f"{'':32s} scaling {n_all} threads / 1: "
                  f"{rows[(label, 1)] / rows[(label, n_all)]:.2f}x (target >= 1.8x)")
    if a.peers:
        peer_runs.append(run_s1_peers(a))
    _peers(a, rows[("S1 whitted", n_all)], samples, peer_runs)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak resident memory: {rss:.0f} MiB")
    if a.memory:
        _memory()
    sys.stdout.flush()
    return 0
