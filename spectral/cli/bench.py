"""``spectral bench [NAME]``: benchmarks that print their figures and a comparison.

Each benchmark lives in ``spectral.bench_<name>`` and exposes ``main(argv) -> int``; it prints
its own table, including the peers' figures it compares against (BENCHMARKS.md).
"""

from __future__ import annotations

import argparse
import importlib

from spectral.cli.registry import command
from spectral.errors import UserError

BENCHMARKS = {
    "trace": ("spectral.bench.trace", "Whitted tracer on scene S1 and a mesh scene"),
    "raster": ("spectral.bench.raster", "flat/Gouraud/Phong raster fps on icospheres"),
    "light": ("spectral.bench.light", "forward light tracing on the prism scenes"),
    "rays": ("spectral.bench.rays", "raw closest-hit ray casting on an 82k-triangle mesh"),
    "distributed": ("spectral.bench.distributed", "Dask LocalCluster speed-up"),
    "mitsuba": ("spectral.bench.crosscheck", "path tracing against Mitsuba 3 path, and timed"),
    "stages": ("spectral.bench.stages", "where a Whitted camera sample's time goes"),
    "flags": ("spectral.bench.flags", "the CPU compiler's flags for the kernels, on S1"),
    "build": ("spectral.bench.build", "building a mesh's ray structures (4-wide BVH, wp.Mesh)"),
}


def _add(p: argparse.ArgumentParser) -> None:
    names = ", ".join(f"{k} ({v[1]})" for k, v in BENCHMARKS.items())
    p.add_argument("name", nargs="?", default="trace", help=f"which benchmark: {names}")
    p.add_argument("--json", action="store_true",
                   help="one JSON object per measurement on stdout (bench, who, threads, "
                        "seconds, rate, load average before and after); the table on stderr")
    p.add_argument("rest", nargs=argparse.REMAINDER, help="options of that benchmark")


@command("bench", "run a benchmark and print its figures beside the peers'", _add)
def _run(args) -> int:
    if args.name not in BENCHMARKS:
        raise UserError(f"unknown benchmark {args.name!r} (known: {', '.join(BENCHMARKS)})")
    try:
        mod = importlib.import_module(BENCHMARKS[args.name][0])
    except ModuleNotFoundError as exc:
        if exc.name == BENCHMARKS[args.name][0]:
            raise UserError(f"benchmark {args.name!r} is not available in this build") from None
        raise
    from spectral.bench.record import json_mode

    rest = [r for r in args.rest if r != "--json"]   # NAME --json works as --json NAME
    with json_mode(args.json or len(rest) < len(args.rest)):
        return int(mod.main(rest) or 0)
