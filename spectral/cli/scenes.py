"""``spectral scenes``, ``validate`` and ``schema``: the scene format's commands.

``validate`` loads the scene's meshes and images as a render does
(:func:`spectral.device.assets.check_assets`), so it refuses what ``render`` would refuse,
with the same line.
"""

from __future__ import annotations

import json

from spectral.cli.registry import command
from spectral.device.assets import check_assets
from spectral.scene import builtin, json_schema, load_scene, summary


@command("scenes", "list the built-in scenes with a one-line description each")
def _run_scenes(args) -> int:
    names = builtin.names()
    width = max(len(n) for n in names)
    for n in names:
        print(f"{n:<{width}}  {builtin.description(n)}")
    return 0


@command("validate", "load and validate a scene file or built-in scene, print a summary",
         lambda p: p.add_argument("scene", help="a TOML file or a built-in scene name"))
def _run_validate(args) -> int:
    loaded = load_scene(args.scene)
    check_assets(loaded)
    print(summary(loaded))
    return 0


@command("schema", "print the JSON Schema of the scene format",
         lambda p: p.add_argument("--indent", type=int, default=2))
def _run_schema(args) -> int:
    print(json.dumps(json_schema(), indent=args.indent))
    return 0
