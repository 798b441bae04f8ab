"""The ``spectral`` command line: a thin layer of argparse over the public API.

Every subcommand registers itself in :data:`COMMANDS` with a function that adds its arguments
and a function that runs it. A user's mistake raises :class:`~spectral.errors.UserError`,
which becomes one line on stderr and exit status 2; no traceback.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import warnings
from typing import Callable

from spectral.errors import UserError

COMMANDS: dict[str, tuple[str, Callable, Callable]] = {}

# Modules that register further subcommands with :func:`command` when imported.
PLUGINS = ("spectral.cli_render", "spectral.cli_raster", "spectral.cli_optics",
           "spectral.cli_bench")


def command(name: str, help: str, add: Callable[[argparse.ArgumentParser], None] | None = None):
    """Register ``run(args) -> int`` as subcommand ``name``; ``add`` declares its arguments."""

    def deco(run: Callable[[argparse.Namespace], int]):
        COMMANDS[name] = (help, add or (lambda p: None), run)
        return run

    return deco


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (and still exit status 2)."""

    def error(self, message: str):  # noqa: D401
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _warning_line(message, category, filename, lineno, file=None, line=None):
    # Warnings about the user's input (scenes, meshes) are one line; library noise
    # (resource and deprecation warnings of dependencies) is not the user's business.
    if issubclass(category, UserWarning):
        print(f"spectral: warning: {message}", file=sys.stderr)


# --------------------------------------------------------------------------- commands

@command("scenes", "list the built-in scenes with a one-line description each")
def _run_scenes(args) -> int:
    import scenes

    names = scenes.names()
    width = max(len(n) for n in names)
    for n in names:
        print(f"{n:<{width}}  {scenes.description(n)}")
    return 0


@command("validate", "load and validate a scene file or built-in scene, print a summary",
         lambda p: p.add_argument("scene", help="a TOML file or a built-in scene name"))
def _run_validate(args) -> int:
    from spectral.scene import load_scene, summary

    print(summary(load_scene(args.scene)))
    return 0


@command("schema", "print the JSON Schema of the scene format",
         lambda p: p.add_argument("--indent", type=int, default=2))
def _run_schema(args) -> int:
    from spectral.scene import json_schema

    print(json.dumps(json_schema(), indent=args.indent))
    return 0


def _load_plugins() -> None:
    # Subcommands defined beside the code they drive register themselves on import.
    import importlib

    for mod in PLUGINS:
        try:
            importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            if exc.name != mod:
                raise


def build_parser() -> argparse.ArgumentParser:
    _load_plugins()
    parser = _Parser(prog="spectral", description="Spectral ray tracer: dispersive glass, "
                     "Whitted and light tracing, flat/Gouraud/Phong raster.")
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, (help_, add, run) in COMMANDS.items():
        p = sub.add_parser(name, help=help_, description=help_)
        add(p)
        p.set_defaults(func=run)
    return parser


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("spectral-tracer")
    except PackageNotFoundError:
        return "unknown (not installed)"


_VECTOR = re.compile(r"^-?[0-9.]+(e-?[0-9]+)?(,-?[0-9.]+(e-?[0-9]+)?)+$")


def _join_negative_vectors(argv: list[str]) -> list[str]:
    """``--origin -1,0,2`` → ``--origin=-1,0,2``: argparse would take ``-1,0,2`` for an
    option, so a comma vector that starts with a minus is joined to the option before it."""
    out: list[str] = []
    for tok in argv:
        if (tok.startswith("-") and _VECTOR.match(tok) and out and out[-1].startswith("--")
                and "=" not in out[-1]):
            out[-1] = f"{out[-1]}={tok}"
        else:
            out.append(tok)
    return out


def main(argv: list[str] | None = None) -> int:
    warnings.showwarning = _warning_line
    parser = build_parser()
    args = parser.parse_args(_join_negative_vectors(sys.argv[1:] if argv is None else argv))
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        print(f"spectral {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"spectral {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
