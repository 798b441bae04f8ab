"""``spectral export NAME [-o FILE]``: a scene as TOML that renders the same image."""

from __future__ import annotations

import sys
from pathlib import Path

from spectral.cli.registry import command
from spectral.output import write_text
from spectral.scene import export_toml, load_scene


def _add(p) -> None:
    p.add_argument("scene", help="a built-in scene name, a TOML file, or - (standard input)")
    p.add_argument("-o", "--output", default=None, metavar="FILE",
                   help="write the TOML here (file paths in it relative to its folder); "
                        "default: standard output (file paths absolute)")
    p.add_argument("--full", action="store_true",
                   help="write every field, defaults included, not only those the scene sets")


@command("export", "print a scene (built-in or file) as TOML that renders the same image, "
         "bit for bit", _add)
def _run(args) -> int:
    scene = load_scene(args.scene)
    if args.output is None:
        sys.stdout.write(export_toml(scene, full=args.full))
        return 0
    out = Path(args.output)
    write_text(out, export_toml(scene, out, full=args.full))
    print(f"{out}: {scene.model.scene.name or scene.source} as TOML")
    return 0
