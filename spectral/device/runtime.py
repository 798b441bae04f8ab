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

# The C++ compiler's flags for the CPU kernels (Warp's cpu_compiler_flags), for benchmarks
# and tuning: unset keeps Warp's default. The flags are part of Warp's cache key, so each
# setting compiles its own kernels once. ``spectral bench flags`` measures the choices.
FLAGS_ENV = "SPECTRAL_CPU_FLAGS"
if FLAGS_ENV in os.environ:
    wp.config.cpu_compiler_flags = os.environ[FLAGS_ENV]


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

__all__ = ["wp", "check_device", "launch_camera", "pixels_per_thread"]


def check_device(device: str) -> None:
    """Refuse (one line) a Warp device this machine does not have."""
    if device == "cpu":
        return
    names = [str(d) for d in wp.get_devices()]
    if device not in names:
        raise ParameterError("device", device, f"one of this machine's devices "
                             f"({', '.join(names)})")


def pixels_per_thread(device: str, row: int) -> int:
    """Pixels each thread of a camera kernel renders, in a tile of rows of ``row`` pixels.

    A CPU launch runs its threads one after another on one core, so a thread's set-up
    (its branch stack zeroed, the scene struct copied in) is paid per thread: a thread a
    row pays it once per row (S1 Whitted 9-12 % faster than a thread a pixel). A GPU wants
    a thread a pixel, for parallelism. The pixels and their sums are the same either way.
    """
    return 1 if device.startswith("cuda") else max(int(row), 1)


def launch_camera(kernel, device: str, scene, camera, tile: tuple[int, int, int, int], s0: int,
                  s1: int, out, rays, *extra, per: int | None = None) -> None:
    """Launch a camera kernel (kernels.whitted.render_whitted, kernels.path_trace.render_path,
    kernels.stages.render_stage) over samples [s0, s1) of the tile (x, y, w, h): its sums
    into ``out`` and ``rays``, one entry a pixel of the tile. ``extra`` are the kernel's own
    arguments after s1; ``per`` pixels a thread, by default :func:`pixels_per_thread`'s."""
    x, y, w, h = tile
    per = pixels_per_thread(device, w) if per is None else per
    wp.launch(kernel, dim=-(-w * h // per), device=device,
              inputs=[scene, camera, x, y, w, w * h, per, s0, s1, *extra, out, rays])
