"""Import and initialise Warp once, quietly.

Warp prints a greeting and, on machines without a GPU, a native warning that no CUDA driver
was found; neither means anything to a user of a CPU render, so both are kept off the
terminal (an initialisation that fails still raises). Every host module that launches
kernels imports warp through here.
"""

from __future__ import annotations

import os
import sys

import warp as wp

from spectral.errors import ParameterError

wp.config.log_level = wp.LOG_WARNING  # no greeting, no "module loaded" lines


def _init_quietly() -> None:
    if getattr(wp, "_spectral_ready", False):
        return
    sys.stderr.flush()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        wp.init()
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)
    wp._spectral_ready = True


_init_quietly()

__all__ = ["wp", "check_device"]


def check_device(device: str) -> None:
    """Refuse (one line) a Warp device this machine does not have."""
    if device == "cpu":
        return
    names = [str(d) for d in wp.get_devices()]
    if device not in names:
        raise ParameterError("device", device, f"one of this machine's devices "
                             f"({', '.join(names)})")
