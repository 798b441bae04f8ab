"""``spectral raster MESH_OR_SCENE``: flat, Gouraud or Phong shading of a mesh or a scene.

A thin layer over :func:`spectral.raster.raster`: the values are checked there; the output
is checked before the work and written to a temporary file and renamed, so a failed run
leaves nothing half-written.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from spectral.cli.registry import command
from spectral.output import check_destination
from spectral.raster import raster, save_png
from spectral.raster.setup import check_threads


def _size(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(\d+)\s*(?:[xX]\s*(\d+))?\s*", text)
    if not m:
        raise argparse.ArgumentTypeError(f"expected WxH or N, got {text!r}")
    w = int(m.group(1))
    h = int(m.group(2)) if m.group(2) else w
    return w, h


def _add(p: argparse.ArgumentParser) -> None:
    p.add_argument("source", metavar="MESH_OR_SCENE",
                   help="a mesh file (OBJ, PLY, STL, GLB/GLTF, OFF), a scene TOML file or a "
                        "built-in scene name")
    p.add_argument("--shading", choices=("flat", "gouraud", "phong"), default="phong",
                   help="flat: one colour per face; gouraud: intensities at the vertices, "
                        "interpolated (eq. 7-9); phong: normals interpolated (default)")
    p.add_argument("--size", type=_size, default=None, metavar="WxH",
                   help="image size (default 512x512 for a mesh, the scene's for a scene)")
    p.add_argument("-o", "--output", default=str(Path("out") / "raster.png"),
                   help="PNG file (default out/raster.png)")
    p.add_argument("--perspective-correct", action="store_true",
                   help="interpolate with perspective correction instead of in screen space")
    p.add_argument("--cull", action="store_true", help="cull back faces")
    p.add_argument("--ssaa", type=int, default=1, metavar="K",
                   help="supersampling: K x K samples per pixel (default 1)")
    p.add_argument("--threads", type=int, default=None, metavar="N",
                   help="worker threads (default: one per core)")
    p.add_argument("--weighting", choices=("equal", "area", "angle"), default="equal",
                   help="vertex normal weighting of eq. (6) (default equal)")
    p.add_argument("--distance-term", action="store_true",
                   help="divide the lights' part by R + k, eq. (5)")


FLAGS = {"size": "--size", "ssaa": "--ssaa", "threads": "--threads", "shading": "--shading",
         "weighting": "--weighting"}


@command("raster", "rasterize a mesh or scene with flat, Gouraud or Phong shading", _add,
         flags=FLAGS)
def _run(args) -> int:
    check_destination(args.output, (".png",))
    check_threads(args.threads)   # raster() takes any value (its Rasterizer clamps to 1)
    res = raster(args.source, shading=args.shading, size=args.size,
                 perspective_correct=args.perspective_correct, cull_backfaces=args.cull,
                 ssaa=args.ssaa, threads=args.threads, weighting=args.weighting,
                 distance_term=True if args.distance_term else None)
    out = save_png(res.image, args.output)
    h, w = res.image.shape[:2]
    print(f"wrote {out} ({w}x{h}, {args.shading}, {res.timings['total'] * 1e3:.1f} ms)")
    return 0
