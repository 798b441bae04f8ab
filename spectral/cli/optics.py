"""``spectral trace``, ``spectral diagram`` and ``spectral check``: the optics bench's commands.

No physics here: the commands parse their arguments and call
:func:`spectral.optics_bench.trace.trace_path`, :func:`spectral.optics_bench.diagram.draw_diagram` and
:func:`spectral.optics_bench.check.main`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from spectral import limits
from spectral.cli.registry import command
from spectral.errors import UserError
from spectral.optics_bench.check import FAMILIES
from spectral.optics_bench.check import main as check_main
from spectral.optics_bench.diagram import draw_diagram
from spectral.optics_bench.trace import trace_path
from spectral.output import check_destination

D_LINE_NM = 587.5618
FLAGS = {"origin": "--origin", "direction": "--direction", "wavelength_nm": "--wavelength",
         "max_events": "--max-events", "branch": "--branch", "precision": "--precision"}


def parse_vec3(text: str, name: str) -> tuple[float, float, float]:
    """``"X,Y,Z"`` → three finite floats, checked as :func:`trace_path` checks them (the
    parameter ``name``, shown under its flag)."""
    parts = str(text).split(",")
    try:
        value = tuple(float(c) for c in parts)
    except ValueError:
        value = text
    return limits.vector3(name, value)


def parse_branch(text: str):
    """``refract``, ``reflect``, ``tree``, or a comma list of refract/reflect per split."""
    parts = [p.strip() for p in str(text).split(",") if p.strip()]
    return parts[0] if len(parts) == 1 else parts


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="a TOML file or a built-in scene name")
    p.add_argument("--branch", default="refract",
                   help="at a split at glass: refract (default), reflect, tree, or a list per "
                        "split such as refract,reflect,refract (a rainbow ray)")
    p.add_argument("--precision", choices=("float32", "float64"), default="float32",
                   help="float32: the renderer's arithmetic; float64: the same kernel source "
                        "built in float64")
    p.add_argument("--max-events", type=int, default=32, help="at most this many events a ray")


def _add_trace(p: argparse.ArgumentParser) -> None:
    _common(p)
    p.add_argument("--origin", required=True,
                   help="ray origin X,Y,Z in metres (write --origin=-1,0,0 for a leading minus)")
    p.add_argument("--direction", required=True, help="ray direction X,Y,Z (normalised here)")
    p.add_argument("--wavelength", type=float, default=D_LINE_NM,
                   help=f"vacuum wavelength in nm (default {D_LINE_NM}, the d line)")
    p.add_argument("--json", action="store_true", help="print the events as JSON")


@command("trace", "print the events of one ray (reflect, refract, tir, absorb, escape)",
         _add_trace, flags=FLAGS)
def _run_trace(args) -> int:
    path = trace_path(args.scene, parse_vec3(args.origin, "origin"),
                      parse_vec3(args.direction, "direction"), args.wavelength,
                      max_events=args.max_events, branch=parse_branch(args.branch),
                      precision=args.precision)
    if args.json:
        print(path.to_json())
    else:
        fmt = lambda v: ", ".join(f"{c:.6g}" for c in v)  # noqa: E731
        print(f"{args.scene}: ray from ({fmt(path.origin)}) along ({fmt(path.direction)}), "
              f"{path.wavelength_nm:g} nm, {path.precision}, branch {path.branch}")
        print(path.table())
    return 0


def _add_diagram(p: argparse.ArgumentParser) -> None:
    _common(p)
    p.add_argument("-o", "--output", required=True, help="the PNG to write")
    p.add_argument("--plane", default="xy", choices=("xy", "xz", "yz", "zy"),
                   help="section plane, through the central ray's origin (default xy)")
    p.add_argument("--wavelengths", default="450,550,650",
                   help="wavelengths in nm, one colour each (default 450,550,650)")
    p.add_argument("--fan", default=None,
                   help="KIND,SIZE,COUNT: parallel,0.2,9 (9 parallel rays over 0.2 m) or "
                        "angle,10,9 (9 rays over 10°); default from the scene's beam light or "
                        "camera")
    p.add_argument("--origin", default=None, help="central ray origin X,Y,Z")
    p.add_argument("--direction", default=None, help="central ray direction X,Y,Z")
    p.add_argument("--extent", default=None,
                   help="window UMIN,UMAX,VMIN,VMAX in metres (default: fit the optics and rays)")
    p.add_argument("--title", default=None, help="title (default: the scene's description)")


@command("diagram", "draw a plane section of the optics with rays at several wavelengths "
         "(matplotlib PNG)", _add_diagram, flags=FLAGS)
def _run_diagram(args) -> int:
    check_destination(args.output, (".png",))
    try:
        lams = [float(w) for w in args.wavelengths.split(",") if w.strip()]
    except ValueError:
        raise UserError(f"--wavelengths takes numbers in nm, e.g. 450,550,650; got "
                        f"{args.wavelengths!r}") from None
    out = draw_diagram(args.scene, args.output, plane=args.plane, wavelengths_nm=lams,
                       fan=args.fan,
                       origin=None if args.origin is None else parse_vec3(args.origin,
                                                                          "origin"),
                       direction=None if args.direction is None else parse_vec3(
                           args.direction, "direction"),
                       branch=parse_branch(args.branch), max_events=args.max_events,
                       precision=args.precision, title=args.title,
                       extent=None if args.extent is None else _extent(args.extent))
    print(f"wrote {out}")
    return 0


def _extent(text: str) -> tuple[float, float, float, float]:
    try:
        v = tuple(float(c) for c in text.split(","))
    except ValueError:
        v = ()
    if len(v) != 4 or not (v[0] < v[1] and v[2] < v[3]):
        raise UserError(f"--extent takes UMIN,UMAX,VMIN,VMAX with UMIN < UMAX and VMIN < VMAX, "
                        f"got {text!r}")
    return v  # type: ignore[return-value]


def _add_check(p: argparse.ArgumentParser) -> None:
    p.add_argument("--precision", choices=("float32", "float64", "both"), default="both",
                   help="which arithmetic to check (default both)")
    p.add_argument("--only", default=None,
                   help=f"comma list of families: {', '.join(FAMILIES)} (default all)")
    p.add_argument("-o", "--output", default=str(Path("out") / "physics.md"),
                   help="the Markdown report to write (default out/physics.md; the gallery's "
                        "is results/physics.md); '-' for none")


@command("check", "run the physics checks through trace_path against closed forms; exit 1 if "
         "any fails (or the report cannot be written)", _add_check)
def _run_check(args) -> int:
    fams = None
    if args.only:
        fams = [f.strip() for f in args.only.split(",") if f.strip()]
        bad = [f for f in fams if f not in FAMILIES]
        if bad:
            raise UserError(f"--only: unknown family {bad[0]!r} (known: {', '.join(FAMILIES)})")
    precs = ("float32", "float64") if args.precision == "both" else (args.precision,)
    if args.output != "-":
        check_destination(args.output)
    return check_main(precs, fams, None if args.output == "-" else args.output)
