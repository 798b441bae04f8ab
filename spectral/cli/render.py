"""``spectral render SCENE -o out.png``: render a scene file or a built-in scene."""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from spectral.cli.registry import command
from spectral.errors import UserError
from spectral.render import render
from spectral.render.animation import render_animation
from spectral.scene import load_scene


def parse_size(text: str) -> tuple[int, int]:
    """``WxH`` → (W, H), both positive."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 640x480, got {text!r}") from None
    if w <= 0 or h <= 0 or w > 16384 or h > 16384:
        raise argparse.ArgumentTypeError(f"size must be between 1x1 and 16384x16384, got {text!r}")
    return w, h


def _number(cast, ok, wanted: str):
    """An argparse type: ``cast`` the text, accept it if ``ok``, else say what was wanted."""

    def parse(text: str):
        try:
            v = cast(text)
        except ValueError:
            v = None
        if v is None or not ok(v):
            raise argparse.ArgumentTypeError(f"expected {wanted}, got {text!r}")
        return v

    return parse


positive_int = _number(int, lambda v: v > 0, "a positive integer")
nonneg_int = _number(int, lambda v: v >= 0, "an integer >= 0")
positive_float = _number(float, lambda v: v > 0, "a number > 0")


def _add(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="a TOML scene file or a built-in scene name (spectral scenes)")
    p.add_argument("-o", "--output", default=None,
                   help="output PNG (a .npy of linear XYZ and a .json of metadata are "
                        "written beside it); default results/<scene>.png")
    p.add_argument("--spp", type=positive_int, help="samples per pixel")
    p.add_argument("--size", type=parse_size, help="image size WxH")
    p.add_argument("--seed", type=nonneg_int, help="random seed")
    p.add_argument("--threads", type=positive_int, help="worker threads (default: one per core)")
    p.add_argument("--device", default="cpu", help="Warp device: cpu (default) or cuda:0")
    p.add_argument("--time", type=positive_float, dest="time_budget", metavar="SECONDS",
                   help="stop at this time budget, keeping the samples done so far")
    p.add_argument("--exposure", type=float, default=None, help="exposure in stops")
    p.add_argument("--integrator", choices=["whitted", "light", "both"], default=None,
                   help="backward (whitted), forward (light) or both; default from the scene")
    p.add_argument("--photons", type=positive_int,
                   help="photons for light tracing (integrator light or both)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    g = p.add_argument_group("distributed renders, animations and checkpoints")
    g.add_argument("--distributed", action="store_true",
                   help="run the work units (tiles x passes) as tasks on Dask distributed: "
                        "a LocalCluster of worker processes here, or --scheduler")
    g.add_argument("--scheduler", metavar="tcp://HOST:PORT", default=None,
                   help="address of a running Dask scheduler (implies --distributed)")
    g.add_argument("--workers", type=positive_int, default=None,
                   help="worker processes of the LocalCluster (default: one per core)")
    g.add_argument("--frames", type=positive_int, default=None,
                   help="render an animation of N frames (with --sweep): numbered PNGs "
                        "and a GIF beside the output")
    g.add_argument("--sweep", default=None, metavar="SPEC",
                   help="what changes per frame: camera-orbit:DEG | "
                        "rotate:OBJINDEX:AXIS:DEG | wavelength:START:END[:LIGHT]")
    g.add_argument("--checkpoint", nargs="?", const="", default=None, metavar="PATH",
                   help="write the film to PATH (default: the output with .ckpt) every "
                        "few seconds and when stopped")
    g.add_argument("--resume", action="store_true",
                   help="continue from the checkpoint to the image an uninterrupted render "
                        "gives")


FLAGS = {"spp": "--spp", "size": "--size", "seed": "--seed", "threads": "--threads",
         "device": "--device", "time_budget": "--time", "photons": "--photons",
         "workers": "--workers", "integrator": "--integrator", "scheduler": "--scheduler",
         "resume": "--resume", "frames": "--frames"}


@command("render", "render a scene (Whitted backward tracing; light tracing where the scene "
         "asks for it)", _add, flags=FLAGS)
def _run(args) -> int:
    overrides = {}
    if args.exposure is not None:
        overrides.setdefault("render", {})["exposure_stops"] = args.exposure
    scene = load_scene(args.scene, overrides or None)
    name = scene.model.scene.name or Path(args.scene).stem
    out = Path(args.output) if args.output else Path("results") / f"{name}.png"
    if out.suffix.lower() != ".png":
        raise UserError(f"-o {out}: the output must be a .png file")
    if args.workers and not (args.distributed or args.scheduler):
        raise UserError("--workers sizes the LocalCluster of --distributed")
    report = sys.stderr if args.quiet else sys.stdout
    if args.frames or args.sweep:
        return _animation(args, scene, out, report)
    ckpt = None
    if args.checkpoint is not None or args.resume:
        ckpt = Path(args.checkpoint) if args.checkpoint else out.with_suffix(".ckpt")
    distributed = bool(args.distributed or args.scheduler)
    result = render(scene, integrator=args.integrator, spp=args.spp, photons=args.photons,
                    size=args.size, seed=args.seed, threads=args.threads, device=args.device,
                    time_budget=args.time_budget, progress=not args.quiet, checkpoint=ckpt,
                    resume=args.resume, distributed=distributed, scheduler=args.scheduler,
                    workers=args.workers)
    paths = result.save(out)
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
    """--frames N --sweep SPEC (:mod:`spectral.render.animation`)."""
    if not (args.frames and args.sweep):
        raise UserError("--frames N and --sweep SPEC go together")
    if args.checkpoint is not None or args.resume:
        raise UserError("--checkpoint/--resume apply to a still render, not to --frames")
    if args.time_budget is not None:
        raise UserError("--time applies to a still render, not to --frames")
    def shown(i, path):
        if not args.quiet:
            print(f"frame {i + 1}/{args.frames}: {path}", file=sys.stdout)

    res = render_animation(scene, args.frames, args.sweep, out, spp=args.spp, size=args.size,
                           seed=args.seed, threads=args.threads, device=args.device,
                           progress=False, distributed=bool(args.distributed or args.scheduler),
                           scheduler=args.scheduler, workers=args.workers, on_frame=shown,
                           integrator=args.integrator)
    extra = f", {res.mp4}" if res.mp4 else ""
    print(f"{res.gif}{extra}: {len(res.frames)} frames ({res.frames[0].name} ...), "
          f"{res.seconds:.2f} s, {res.rays:,} rays", file=report)
    if res.interrupted:
        print(f"spectral render: interrupted by {res.signal}: {res.gif} holds the "
              f"{len(res.frames)} frames done", file=sys.stderr)
    return exit_status(res.signal)
