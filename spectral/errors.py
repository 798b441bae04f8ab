"""User-facing errors.

A :class:`UserError` is a mistake in the user's input (a scene file, a command-line value, a
mesh). The CLI prints its message as one line on stderr and exits with status 2; it never
shows a traceback for one.
"""

from __future__ import annotations


class UserError(Exception):
    """A user's mistake: one line naming the file, the field and the value."""

    def __init__(self, message: str, *, source: str | None = None, field: str | None = None):
        self.source = source
        self.field = field
        parts = [p for p in (source, field) if p]
        prefix = ": ".join(parts)
        super().__init__(f"{prefix}: {message}" if prefix else message)


class SceneError(UserError):
    """An invalid scene description."""


class CheckpointError(UserError):
    """A checkpoint that cannot be trusted (cut short, corrupted, from another scene)."""


class ParameterError(UserError):
    """A library call's argument out of its range: names the parameter, what it must be and
    the value given. The CLI shows it under the name of the flag that set the parameter."""

    def __init__(self, parameter: str, value, expected: str):
        self.parameter = parameter
        self.value = value
        self.expected = expected
        super().__init__(f"{parameter} must be {expected} (got {value!r})")

    def as_flag(self, flag: str) -> "ParameterError":
        """The same error, naming the command-line flag ``flag`` instead."""
        err = ParameterError(flag, self.value, self.expected)
        return err


EXIT_BAD_INPUT, EXIT_ENVIRONMENT = 2, 1   # the CLI's exit statuses for the two kinds


class OutputError(UserError):
    """A destination that could not be written: one line naming it and the reason.

    ``exit_status`` is 2 for a path that cannot name a file, 1 for an environment fault
    (a full disk, a read-only folder: see :mod:`spectral.output`).
    """

    def __init__(self, message: str, exit_status: int = EXIT_ENVIRONMENT):
        super().__init__(message)
        self.exit_status = exit_status
