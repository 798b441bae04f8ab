"""Argument checks shared by the library's entry points (``render``, ``raster``,
``trace_path``): one rule and one message per kind of value, raised as
:class:`~spectral.errors.ParameterError` naming the parameter, which the command line shows
under its flag. Sizes are also checked against what the machine can hold, before anything
is allocated. The argparse types of the flags that the command line and the benchmarks
share (:func:`parse_size`, :func:`positive_int`) are here too, below both.
"""

from __future__ import annotations

import argparse
import math
import os
from numbers import Integral, Real

from spectral.errors import ParameterError, UserError

INT32_LIMIT = 2 ** 31   # kernels index photons, samples and pixels with 32-bit ints
AUTO = "auto"


def integer(name: str, value, low: int = 1, high: int | None = None) -> int:
    """``value`` as an int in [low, high], or a ParameterError naming ``name``."""
    ok = isinstance(value, Integral) and not isinstance(value, bool) and value >= low
    if not ok or (high is not None and value > high):
        rng = f"an integer >= {low}" + (f" and <= {high}" if high is not None else "")
        raise ParameterError(name, value, rng)
    return int(value)


def number(name: str, value, *, low: float | None = None, low_open: bool = False,
           high: float | None = None, what: str = "a number") -> float:
    """``value`` as a finite float within the bounds, or a ParameterError."""
    ok = isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value)
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value <= high
    if not ok:
        bounds = []
        if low is not None:
            bounds.append(f"{'>' if low_open else '>='} {low:g}")
        if high is not None:
            bounds.append(f"<= {high:g}")
        raise ParameterError(name, value, f"{what}" + (f" {' and '.join(bounds)}"
                                                       if bounds else " (finite)"))
    return float(value)


def exposure(name: str, value) -> float | str:
    """Exposure in stops, a finite number, or ``"auto"``."""
    if isinstance(value, str) and value.strip().lower() == AUTO:
        return AUTO
    ok = isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value)
    if not ok:
        raise ParameterError(name, value, 'a finite number of stops or "auto"')
    return float(value)


def vector3(name: str, value) -> tuple[float, float, float]:
    """Three finite numbers (x, y, z)."""
    try:
        v = tuple(float(c) for c in value)
    except (TypeError, ValueError):
        v = ()
    if len(v) != 3 or not all(math.isfinite(c) for c in v):
        raise ParameterError(name, value, "three finite numbers x, y, z")
    return v  # type: ignore[return-value]


def machine_memory() -> int | None:
    """Bytes of physical memory, or None where the system does not say."""
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def gib(n: float) -> str:
    return f"{n / 2 ** 30:.1f} GiB"


class MemoryLimitError(ParameterError):
    """A request the machine's memory cannot hold: names the parameter, the memory it
    would need and what the machine has."""

    def __init__(self, parameter: str, value, need: int, have: int, what: str):
        self.need, self.have, self.what = need, have, what
        self.parameter, self.value = parameter, value
        self.expected = f"within memory ({gib(have)})"
        UserError.__init__(self, f"{parameter} {_shown(value)}: {what} needs {gib(need)} of "
                                 f"memory; this machine has {gib(have)}")

    def as_flag(self, flag: str) -> "MemoryLimitError":
        return MemoryLimitError(flag, self.value, self.need, self.have, self.what)


def _shown(value) -> str:
    if isinstance(value, tuple) and len(value) == 2:
        return f"{value[0]}x{value[1]}"
    return repr(value)


def check_memory(need: int, parameter: str, value, what: str) -> None:
    """Refuse (:class:`MemoryLimitError`) when ``need`` bytes exceed the machine's memory."""
    have = machine_memory()
    if have is not None and need > have:
        raise MemoryLimitError(parameter, value, int(need), have, what)


def parse_size(text: str) -> tuple[int, int]:
    """An argparse type: ``WxH`` → (W, H); the range is :func:`spectral.render`'s to check."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 640x480, got {text!r}") from None
    return w, h


def positive_int(text: str) -> int:
    """An argparse type: a positive integer, else what was wanted."""
    try:
        v = int(text)
    except ValueError:
        v = 0
    if v <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return v
