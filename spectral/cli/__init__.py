"""The ``spectral`` command line: a thin layer of argparse over the public API.

Every subcommand registers itself in :data:`COMMANDS` with a function that adds its arguments
and a function that runs it. A user's mistake raises :class:`~spectral.errors.UserError`,
which becomes one line on stderr and exit status 2; no traceback.
"""

from __future__ import annotations

import argparse
import re
from importlib.metadata import PackageNotFoundError, version
import sys
import warnings

from spectral.cli import bench, export, optics, raster, render, scenes  # noqa: F401  (commands)
from spectral.cli.registry import COMMANDS, FLAGS, Parser
from spectral.errors import ParameterError, UserError


def _warning_line(message, category, filename, lineno, file=None, line=None):
    # Warnings about the user's input (scenes, meshes) are one line; library noise
    # (resource and deprecation warnings of dependencies) is not the user's business.
    if issubclass(category, UserWarning):
        print(f"spectral: warning: {message}", file=sys.stderr)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="spectral", description="Spectral ray tracer: dispersive glass, "
                     "Whitted and light tracing, flat/Gouraud/Phong raster.")
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for name, (help_, add, run) in COMMANDS.items():
        p = sub.add_parser(name, help=help_, description=help_)
        add(p)
        p.set_defaults(func=run)
    return parser


def _version() -> str:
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
    except ParameterError as exc:
        flag = FLAGS.get(args.command, {}).get(exc.parameter)
        shown = exc.as_flag(flag) if flag else exc
        print(f"spectral {args.command}: error: {shown}", file=sys.stderr)
        return 2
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
