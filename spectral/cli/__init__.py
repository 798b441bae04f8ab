"""The ``spectral`` command line: a thin layer of argparse over the public API.

Every subcommand registers itself in :data:`COMMANDS` with a function that adds its arguments
and a function that runs it. Whatever goes wrong is one line on stderr, never a traceback,
and the exit status says whose it was (:data:`EXIT_STATUSES`): 2 for the user's input (a
:class:`~spectral.errors.UserError`: scene, flag values, an output path that cannot be a
file), 1 for the environment (a file that could not be written or read: disk full,
read-only or unwritable folder), 130 and 143 for a render stopped by SIGINT or SIGTERM.
"""

from __future__ import annotations

import argparse
import errno
import os
import re
import signal
import sys
import threading
import warnings
from importlib.metadata import PackageNotFoundError, version

from spectral.cli import bench, export, optics, raster, render, scenes  # noqa: F401  (commands)
from spectral.cli.registry import COMMANDS, FLAGS, Parser
from spectral.errors import ParameterError, UserError
from spectral.output import EXIT_BAD_INPUT, EXIT_ENVIRONMENT, PATH_ERRNOS

EXIT_STATUSES = ("exit status: 0 done; 1 the environment failed (a file could not be written "
                 "or read: disk full, read-only or unwritable folder; the message says what "
                 "and where); 2 bad input (a scene, a flag's value, an output path that "
                 "cannot be a file); 130 or 143 stopped by SIGINT or SIGTERM")
_STREAM_ERRNOS = {errno.ENOSPC, errno.EFBIG, errno.EIO, errno.EDQUOT, errno.EROFS,
                  errno.EACCES, errno.EBADF}


class Terminated(Exception):
    """SIGTERM outside a render (a render's own handler keeps its samples)."""


def _terminate(signum, frame):
    raise Terminated()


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
        p = sub.add_parser(name, help=help_, description=help_, epilog=EXIT_STATUSES)
        add(p)      # may replace the epilog with its own (render: the signals)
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
    in_main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGTERM, _terminate) if in_main else None
    try:
        status = _run(args)
    finally:
        if old is not None:
            signal.signal(signal.SIGTERM, old)
    if getattr(args, "abandoned", False):
        # a second signal left kernel launches running: do not wait for their threads
        _flush()
        os._exit(status)
    return status


def _run(args) -> int:
    """Run the command; every failure is one line on stderr and an exit status."""
    cmd = f"spectral {args.command}"
    try:
        status = int(args.func(args) or 0)
        sys.stdout.flush()
        return status
    except ParameterError as exc:
        flag = FLAGS.get(args.command, {}).get(exc.parameter)
        return _say(cmd, exc.as_flag(flag) if flag else exc, EXIT_BAD_INPUT)
    except UserError as exc:
        return _say(cmd, exc, getattr(exc, "exit_status", EXIT_BAD_INPUT))
    except KeyboardInterrupt:
        return _say(cmd, "interrupted by SIGINT", 130, "")
    except Terminated:
        return _say(cmd, "terminated by SIGTERM", 143, "")
    except BrokenPipeError:
        _silence_stdout()
        return 0
    except OSError as exc:
        return _os_error(cmd, exc)


def _os_error(cmd: str, exc: OSError) -> int:
    """An OSError no layer turned into a message: a file, or standard output."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    if exc.filename is None and exc.errno in _STREAM_ERRNOS:
        _silence_stdout()
        return _say(cmd, f"cannot write to standard output: {reason}", EXIT_ENVIRONMENT)
    status = EXIT_BAD_INPUT if exc.errno in PATH_ERRNOS else EXIT_ENVIRONMENT
    where = f"{exc.filename}: " if exc.filename is not None else ""
    return _say(cmd, f"{where}{reason}", status)


def _say(cmd: str, message, status: int, kind: str = "error: ") -> int:
    try:
        print(f"{cmd}: {kind}{message}", file=sys.stderr, flush=True)
    except OSError:
        pass
    return status


def _silence_stdout() -> None:
    """Point standard output at /dev/null, so the interpreter's last flush of what could
    not be written does not fail again (with a traceback) at exit."""
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, sys.stdout.fileno())
        os.close(fd)
    except (OSError, ValueError):
        pass


def _flush() -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
