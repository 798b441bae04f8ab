"""``spectral bench build``: how long the ray structures of a triangle mesh take to build.

Icospheres of radius 1 (``trimesh.creation.icosphere``) at each ``--subdivisions``
(5: 20,480 triangles … 8: 1,310,720): the 4-wide BVH the renderer traces
(:mod:`spectral.geometry.bvh_levels`, numpy on one core, built afresh: the on-disk cache is
not read) beside Warp's ``wp.Mesh`` (its C++ builder), medians of ``--runs``, with the
4-wide tree's nodes and depth.
"""

from __future__ import annotations

import argparse

import numpy as np

from spectral.bench import record


def _parse(argv):
    p = argparse.ArgumentParser(prog="spectral bench build", description=__doc__)
    p.add_argument("--subdivisions", type=int, nargs="+", default=[5, 6, 7])
    p.add_argument("--runs", type=int, default=3)
    return p.parse_args(argv)


def main(argv: list[str]) -> int:
    import trimesh

    from spectral.device.runtime import wp
    from spectral.geometry import wide_bvh

    a = _parse(argv)
    print(f"{'triangles':>10} {'4-wide BVH':>11} {'nodes':>8} {'depth':>6} {'wp.Mesh':>9} "
          f"{'ours/Warp':>10}")
    for sub in a.subdivisions:
        mesh = trimesh.creation.icosphere(subdivisions=sub)
        V, F = np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.int32)
        before = record.load()
        ours, tree = record.median_seconds(lambda: wide_bvh.build(V, F), a.runs)
        record.measured("build", f"ours 4-wide BVH, {len(F)} triangles", 1, ours, before,
                        mtris_per_s=len(F) / ours / 1e6)
        pts = wp.array(V, dtype=wp.vec3, device="cpu")
        idx = wp.array(F.ravel(), dtype=int, device="cpu")
        before = record.load()
        warp_s, _ = record.median_seconds(lambda: wp.Mesh(points=pts, indices=idx), a.runs)
        record.measured("build", f"wp.Mesh, {len(F)} triangles", None, warp_s, before,
                        mtris_per_s=len(F) / warp_s / 1e6)
        print(f"{len(F):>10,} {ours:>9.3f} s {tree.n_nodes:>8,} {tree.depth:>6} "
              f"{warp_s:>7.3f} s {ours / warp_s:>9.1f}x")
    return 0
