"""The device side: Warp initialisation (:mod:`spectral.device.runtime`, imported lazily so
``import spectral`` stays cheap) and packing a scene into the kernels' structs
(:mod:`spectral.device.pack`)."""

from __future__ import annotations

import os


def default_threads() -> int:
    """Worker threads by default: one per core this process may run on."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)
