"""The registry of ``spectral`` subcommands: each module of :mod:`spectral.cli` declares its
commands with :func:`command`; :func:`spectral.cli.main` builds the parser from them."""

from __future__ import annotations

import argparse
from typing import Callable

COMMANDS: dict[str, tuple[str, Callable, Callable]] = {}
FLAGS: dict[str, dict[str, str]] = {}


def command(name: str, help: str, add: Callable[[argparse.ArgumentParser], None] | None = None,
            flags: dict[str, str] | None = None):
    """Register ``run(args) -> int`` as subcommand ``name``; ``add`` declares its arguments,
    ``flags`` maps the library parameters it sets to its flags (for error messages)."""

    def deco(run: Callable[[argparse.Namespace], int]):
        COMMANDS[name] = (help, add or (lambda p: None), run)
        FLAGS[name] = flags or {}
        return run

    return deco


class Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (and still exit status 2)."""

    def error(self, message: str):  # noqa: D401
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")
