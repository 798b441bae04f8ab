"""Embree 4 (through embreex) on the ray sets of ``spectral bench rays``: the same mesh and the
same rays as ours, so the rates compare like with like and the hits can be checked against
ours. It runs in Embree's own environment (``~/.venvs/peer-ray``: embreex and numpy) and
imports nothing of this package.

usage: python embree_sets.py IN.npz OUT.npz RUNS THREADS

IN holds the mesh (``V`` float32 (n, 3), ``F`` int32 (m, 3)) and the sets (``o_NAME``,
``d_NAME``, float32 (k, 3)). For each set and thread count (1, and THREADS Python threads
over equal shares of the rays) it prints one JSON line ``{"set", "threads", "median_s",
"runs_s", "mrays_per_s"}`` after a warm-up run; OUT gets each set's ``face_NAME`` (−1: no
hit) and ``t_NAME`` from one thread.
"""

import json
import statistics
import sys
import threading
import time

import numpy as np


def _timed(fn, runs: int) -> list[float]:
    fn()  # warm-up: Embree's lazy set-up, caches
    out = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return out


def _shares(es, o, d, n: int):
    """n shares of the rays at once, one Python thread each (embreex frees the GIL)."""
    cuts = np.linspace(0, len(o), n + 1).astype(int)
    th = [threading.Thread(target=lambda a=a, b=b: es.run(o[a:b], d[a:b], output=1))
          for a, b in zip(cuts[:-1], cuts[1:])]
    for x in th:
        x.start()
    for x in th:
        x.join()


def main(argv: list[str]) -> int:
    from embreex import rtcore_scene as rtcs
    from embreex.mesh_construction import TriangleMesh

    src, dst, runs, n = argv[0], argv[1], int(argv[2]), int(argv[3])
    z = np.load(src)
    es = rtcs.EmbreeScene()
    TriangleMesh(es, np.ascontiguousarray(z["V"][z["F"]], np.float32))
    hits = {}
    for name in sorted(k[2:] for k in z.files if k.startswith("o_")):
        o = np.ascontiguousarray(z[f"o_{name}"], np.float32)
        d = np.ascontiguousarray(z[f"d_{name}"], np.float32)
        for threads, fn in ((1, lambda: es.run(o, d, output=1)),
                            (n, lambda: _shares(es, o, d, n))):
            ts = _timed(fn, runs)
            m = statistics.median(ts)
            print(json.dumps({"set": name, "threads": threads, "median_s": m,
                              "runs_s": ts, "mrays_per_s": len(o) / m / 1e6}), flush=True)
        r = es.run(o, d, output=1)
        hits[f"face_{name}"] = np.asarray(r["primID"], np.int64)
        hits[f"t_{name}"] = np.asarray(r["tfar"], np.float32)
    np.savez(dst, **hits)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
