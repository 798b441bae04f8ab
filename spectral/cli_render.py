"""``spectral render SCENE -o out.png``: render a scene file or a built-in scene."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from spectral.cli import command
from spectral.errors import UserError


def parse_size(text: str) -> tuple[int, int]:
    """``WxH`` → (W, H), both positive."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 640x480, got {text!r}") from None
    if w <= 0 or h <= 0 or w > 16384 or h > 16384:
        raise argparse.ArgumentTypeError(f"size must be between 1x1 and 16384x16384, got {text!r}")
    return w, h


def positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if v <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return v


def nonneg_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}")
    return v


def positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}") from None
    if not v > 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return v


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
    p.add_argument("--quiet", action="store_true", help="no progress bar")


@command("render", "render a scene (Whitted backward tracing; light tracing where the scene "
         "asks for it)", _add)
def _run(args) -> int:
    from spectral.scene import load_scene

    overrides = {}
    if args.integrator:
        overrides.setdefault("render", {})["integrator"] = args.integrator
    if args.exposure is not None:
        overrides.setdefault("render", {})["exposure_stops"] = args.exposure
    scene = load_scene(args.scene, overrides or None)
    name = scene.model.scene.name or Path(args.scene).stem
    out = Path(args.output) if args.output else Path("results") / f"{name}.png"
    if out.suffix.lower() != ".png":
        raise UserError(f"-o {out}: the output must be a .png file")
    render = _integrator(scene.model.render.integrator)
    result = render(scene, spp=args.spp, size=args.size, seed=args.seed, threads=args.threads,
                    device=args.device, time_budget=args.time_budget, progress=not args.quiet)
    paths = result.save(out)
    m = result.metadata()
    state = " (interrupted: image of the samples done so far)" if result.interrupted else ""
    print(f"{paths[0]}: {m['width']}x{m['height']}, {m['spp']} spp, {m['seconds']:.2f} s, "
          f"{m['rays_traced']:,} rays{state}", file=sys.stderr if args.quiet else sys.stdout)
    return 0


def _integrator(name: str):
    if name == "whitted":
        from spectral.render_trace import render

        return render
    from spectral.render_light import render_combined

    return lambda scene, **kw: render_combined(scene, integrator=name, **kw)
