"""One record per measurement, for ``spectral bench NAME --json``.

Each benchmark reports what it measured through :func:`measured` (or :func:`quoted_figure`
for a peer's figure taken from BENCHMARKS.md instead of run): with ``--json`` every record
is one JSON object on standard output (``bench``, ``who``, ``threads``, ``seconds``, a rate
with its unit, e.g. ``mrays_per_s``, and the 1-minute load average before and after), and
the human-readable table goes to standard error; without it records are not printed.
"""

from __future__ import annotations

import json
import os
import statistics
import sys
import time
from contextlib import contextmanager

_sink = None          # the stream JSON records go to, while --json is on


def load() -> float:
    """The 1-minute load average (what else the machine was doing)."""
    try:
        return round(os.getloadavg()[0], 2)
    except OSError:
        return float("nan")


def emit(record: dict) -> None:
    if _sink is not None:
        _sink.write(json.dumps(record) + "\n")
        _sink.flush()


@contextmanager
def measurement(bench: str, who: str, threads: int | None):
    """Yield the record of one measurement; fill in seconds and rates inside, and it is
    emitted with the load average before and after."""
    rec = {"bench": bench, "who": who, "threads": threads, "load_before": load()}
    yield rec
    rec["load_after"] = load()
    emit(rec)


def median_seconds(fn, runs: int):
    """Median wall seconds of ``runs`` calls of ``fn``, and the last call's result."""
    times, out = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def measured(bench: str, who: str, threads: int | None, seconds: float, load_before: float,
             **rates) -> None:
    """Emit a measurement taken already (``load_before`` read before it started)."""
    emit({"bench": bench, "who": who, "threads": threads, "seconds": round(seconds, 6),
          **{k: round(v, 6) for k, v in rates.items()}, "load_before": load_before,
          "load_after": load()})


def quoted_figure(bench: str, who: str, source: str = "BENCHMARKS.md", **figures) -> None:
    """A peer's figure quoted, not run here."""
    emit({"bench": bench, "who": who, "quoted": True, "source": source, **figures})


@contextmanager
def json_mode(enabled: bool):
    """With ``enabled``, records go to standard output and every print to standard error."""
    global _sink
    if not enabled:
        yield
        return
    out = sys.stdout
    _sink, sys.stdout = out, sys.stderr
    try:
        yield
    finally:
        _sink, sys.stdout = None, out
