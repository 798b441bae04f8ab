"""``spectral render SCENE -o out.png``: render a scene file or a built-in scene.

Flags are only parsed here; their values are checked by :func:`spectral.render` (the same
rules and messages as the library, under the flag's name). The outputs are checked before
the render starts, so a bad ``-o`` fails in a second, not after an hour; a write that fails
after the render keeps the samples (the checkpoint, or an emergency ``.npy`` in the
temporary folder) and says where.
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from spectral import integrators
from spectral.cli.registry import command
from spectral.errors import UserError
from spectral.limits import parse_size, positive_int
from spectral.output import (EXR_CHANNELS, FORMATS, OutputError, check_destination,
                             check_destinations, output_paths)
from spectral.render import render
from spectral.render.animation import render_animation
from spectral.render.sweep import SWEEP_HELP
from spectral.scene import load_scene

DEFAULT_FOLDER = Path("out")   # not tracked (.gitignore); results/ holds the gallery's images

EPILOG = """outputs (by the suffix of -o): .png writes X.png (display sRGB), X.npy (linear CIE XYZ)
and X.json; .exr an OpenEXR of the linear film and X.json; .npy the film and X.json.
Default: out/SCENE.png.

exit status:
  0    the render is written
  1    the environment failed while writing (disk full, read-only or unwritable folder):
       nothing half-written is left, and the message says where the samples were kept
  2    bad input: the scene, a flag's value, an output path that cannot be a file
  130  stopped by SIGINT (Ctrl-C), 143 by SIGTERM (timeout, schedulers), after writing the
       samples done so far; a second signal stops waiting for the units running"""


def parse_exposure(text: str) -> float | str:
    """A number of stops or ``auto``; finiteness is :func:`spectral.render`'s to check."""
    if text.strip().lower() == "auto":
        return "auto"
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of stops or auto, got "
                                         f"{text!r}") from None


def _add(p: argparse.ArgumentParser) -> None:
    p.epilog = EPILOG
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.add_argument("scene", help="a TOML scene file or a built-in scene name (spectral scenes)")
    p.add_argument("-o", "--output", default=None,
                   help=f"output file, format by suffix ({', '.join(FORMATS)}); a .png has a "
                        ".npy of linear XYZ and a .json of metadata written beside it; "
                        "default out/<scene>.png")
    p.add_argument("--exr-channels", choices=EXR_CHANNELS, default="srgb",
                   help="what an .exr holds: linear sRGB (R, G, B; default) or CIE XYZ (in "
                        "R, G, B with the XYZ chromaticities, as OpenEXR stores XYZ)")
    p.add_argument("--spp", type=int, help="samples per pixel")
    p.add_argument("--size", type=parse_size, help="image size WxH")
    p.add_argument("--seed", type=int, help="random seed")
    p.add_argument("--threads", type=int, help="worker threads (default: one per core)")
    p.add_argument("--device", default="cpu", help="Warp device: cpu (default) or cuda:0")
    p.add_argument("--time", type=float, dest="time_budget", metavar="SECONDS",
                   help="stop at this time budget, keeping the samples done so far")
    p.add_argument("--exposure", type=parse_exposure, default=None, metavar="STOPS|auto",
                   help="exposure of the PNG in stops, or auto (the 99th percentile of the "
                        "lit pixels' brightest sRGB channel just below white); default the "
                        "scene's")
    p.add_argument("--integrator", choices=integrators.NAMES, default=None,
                   help=f"{integrators.described()}; default from the scene")
    p.add_argument("--photons", type=int,
                   help="photons for light tracing (integrator "
                        f"{integrators.either(integrators.having(integrators.PHOTON))}), or "
                        "per pass of photon mapping, < 2^31")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    g = p.add_argument_group("distributed renders, animations and checkpoints")
    g.add_argument("--distributed", action="store_true",
                   help="run the work units (tiles x passes) as tasks on Dask distributed: "
                        "a LocalCluster of worker processes here, or --scheduler")
    g.add_argument("--scheduler", metavar="tcp://HOST:PORT", default=None,
                   help="address of a running Dask scheduler (implies --distributed)")
    g.add_argument("--workers", type=int, default=None,
                   help="worker processes of the LocalCluster (default: one per core)")
    g.add_argument("--frames", type=positive_int, default=None,
                   help="render an animation of N frames (with --sweep): numbered PNGs "
                        "and a GIF beside the output; --time is for the whole sequence, "
                        "a signal stops it, --checkpoint writes one file a frame")
    g.add_argument("--sweep", default=None, metavar="SPEC",
                   help=f"what changes per frame: {SWEEP_HELP}")
    g.add_argument("--checkpoint", nargs="?", const="", default=None, metavar="PATH",
                   help="write the film to PATH (default: the output with .ckpt) every "
                        "few seconds and when stopped")
    g.add_argument("--resume", action="store_true",
                   help="continue from the checkpoint to the image an uninterrupted render "
                        "gives")


FLAGS = {"spp": "--spp", "size": "--size", "seed": "--seed", "threads": "--threads",
         "device": "--device", "time_budget": "--time", "photons": "--photons",
         "workers": "--workers", "integrator": "--integrator", "scheduler": "--scheduler",
         "resume": "--resume", "frames": "--frames", "exposure": "--exposure",
         "spp_per_pass": "--spp-per-pass", "photon_batch": "--photon-batch"}


def _outputs(args, scene) -> tuple[Path, Path | None]:
    """The output (default out/SCENE.png) and checkpoint paths, checked before any work."""
    name = scene.model.scene.name or ("stdin" if args.scene == "-" else Path(args.scene).stem)
    out = Path(args.output) if args.output else DEFAULT_FOLDER / f"{name}.png"
    if args.frames or args.sweep:
        return out, None
    check_destinations(output_paths(out))
    ckpt = None
    if args.checkpoint is not None or args.resume:
        ckpt = Path(args.checkpoint) if args.checkpoint else out.with_suffix(".ckpt")
        check_destination(ckpt)
    return out, ckpt


@command("render", "render a scene with its integrator or the one --integrator names ("
         f"{', '.join(integrators.NAMES)})", _add, flags=FLAGS)
def _run(args) -> int:
    scene = load_scene(args.scene)
    if args.workers and not (args.distributed or args.scheduler):
        raise UserError("--workers sizes the LocalCluster of --distributed")
    out, ckpt = _outputs(args, scene)
    report = sys.stderr if args.quiet else sys.stdout
    if args.frames or args.sweep:
        return _animation(args, scene, out, report)
    distributed = bool(args.distributed or args.scheduler)
    result = render(scene, integrator=args.integrator, spp=args.spp, photons=args.photons,
                    size=args.size, seed=args.seed, threads=args.threads, device=args.device,
                    time_budget=args.time_budget, progress=not args.quiet, checkpoint=ckpt,
                    resume=args.resume, distributed=distributed, scheduler=args.scheduler,
                    workers=args.workers, exposure=args.exposure)
    args.abandoned = result.abandoned
    try:
        paths = result.save(out, exr_channels=args.exr_channels)
    except OutputError as exc:
        raise result.rescue(exc, ckpt) from None
    m = result.metadata()
    how = f", distributed over {m['workers']} workers" if distributed else ""
    kept = f", checkpoint {ckpt}" if ckpt else ""
    print(f"{paths[0]}: {m['width']}x{m['height']}, {m['spp']} spp, {m['seconds']:.2f} s, "
          f"{m['rays_traced']:,} rays{how}{kept}", file=report)
    if result.interrupted:
        print(f"spectral render: interrupted by {result.signal}: {paths[0]} holds the samples "
              "done so far", file=sys.stderr)
    return exit_status(result.signal)


def exit_status(signal_name: str | None) -> int:
    """0, or 128 + the signal's number for a render a signal stopped (130, 143)."""
    if signal_name in ("SIGINT", "SIGTERM"):
        return 128 + int(getattr(signal, signal_name))
    return 0


def _animation(args, scene, out: Path, report) -> int:
    """--frames N --sweep SPEC (:mod:`spectral.render.animation`): every option means what
    it means for a still, for the whole sequence; checkpoints are one per frame."""
    if not (args.frames and args.sweep):
        raise UserError("--frames N and --sweep SPEC go together")
    ckpt = None
    if args.checkpoint is not None or args.resume:
        ckpt = Path(args.checkpoint) if args.checkpoint else out.with_suffix(".ckpt")

    def shown(i, path):
        if not args.quiet:
            print(f"frame {i + 1}/{args.frames}: {path}", file=sys.stdout)

    res = render_animation(scene, args.frames, args.sweep, out, spp=args.spp,
                           photons=args.photons, size=args.size, seed=args.seed,
                           threads=args.threads, device=args.device, progress=not args.quiet,
                           distributed=bool(args.distributed or args.scheduler),
                           scheduler=args.scheduler, workers=args.workers, on_frame=shown,
                           integrator=args.integrator, exposure=args.exposure,
                           time_budget=args.time_budget, checkpoint=ckpt, resume=args.resume)
    args.abandoned = res.abandoned
    if res.gif is None:
        print(f"spectral render: interrupted by {res.signal} before any frame had samples: "
              "nothing written", file=sys.stderr)
        return exit_status(res.signal)
    extra = f", {res.mp4}" if res.mp4 else ""
    print(f"{res.gif}{extra}: {len(res.frames)} frames ({res.frames[0].name} ...), "
          f"{res.seconds:.2f} s, {res.rays:,} rays", file=report)
    if res.interrupted:
        print(f"spectral render: interrupted by {res.signal}: {res.gif} holds the "
              f"{len(res.frames)} frames done", file=sys.stderr)
    return exit_status(res.signal)
