"""Animations: a sweep (:mod:`spectral.render.sweep`) over frames, every frame a
:class:`~spectral.render.frame.Frame` run through THE render loop like a still.

The frames run one after another on one executor (local threads, or Dask, where each
frame's units are the tasks), under one :class:`~spectral.render.driver.StopSignal` and one
time budget, so the options mean what they mean for a still: a signal stops the whole
sequence (the units running finish; the frame in progress keeps its samples and says it
was interrupted; no later frame starts, and a frame with no samples is never written);
``time_budget`` is for the whole sequence, each frame getting an equal share of what is
left when it starts (its first pass always runs, so every frame has an image); each frame
checkpoints to its own numbered file and ``resume`` continues every frame from its own.
Frames are written as numbered PNGs (with their ``.npy`` and ``.json``) as they finish,
then an animated GIF, an MP4 when an imageio video plugin (PyAV) is installed, and a JSON
manifest, each atomically.
"""

from __future__ import annotations

import importlib.util
import json
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spectral import limits
from spectral.errors import UserError
from spectral.output import (OutputError, check_destination, check_destinations, write_bytes,
                             write_text)
from spectral.render import frame as F
from spectral.render.api import close, make_executor
from spectral.render.driver import StopSignal
from spectral.render.preflight import check_options
from spectral.render.sweep import Sweep, parse_sweep
from spectral.scene import LoadedScene, load_scene


@dataclass
class AnimationResult:
    """What an animation wrote, and its frames' figures."""

    frames: list[Path]
    gif: Path | None          # None when a signal came before any frame had samples
    mp4: Path | None
    manifest: Path
    values: list[float]
    seconds: float
    rays: int
    frame_meta: list[dict] = field(default_factory=list)
    interrupted: bool = False
    signal: str | None = None
    abandoned: bool = False   # a second signal left units running


def numbered(path: str | Path, n: int) -> list[Path]:
    """``out.png`` → ``out_0000.png``, ``out_0001.png``, … (any suffix)."""
    p = Path(path)
    digits = max(4, len(str(n - 1)))
    return [p.with_name(f"{p.stem}_{i:0{digits}d}{p.suffix}") for i in range(n)]


def frame_paths(output: str | Path, n: int) -> list[Path]:
    """``out.png`` → ``out_0000.png``, ``out_0001.png``, …"""
    out = Path(output)
    if out.suffix.lower() != ".png":
        raise UserError(f"output {out}: must be a .png path")
    return numbered(out, n)


def _share(budget: float | None, t0: float, frames_left: int) -> float | None:
    """A frame's time budget: an equal share of what is left of the sequence's."""
    if budget is None:
        return None
    return (budget - (time.perf_counter() - t0)) / frames_left


def _checkpoints(checkpoint, n: int, resume: bool) -> list:
    """Each frame's checkpoint (``NAME_0000.ckpt``, …), checked before any work: a fresh
    sequence overwrites none; a resumed one needs the first frame's."""
    if checkpoint is None:
        if resume:
            raise UserError("resume needs a checkpoint path")
        return [None] * n
    paths = numbered(checkpoint, n)
    check_destination(paths[0])
    for p in paths:
        F.refuse_existing(p, resume)
    return paths


def _frames(loaded, sw: Sweep, values: list[float], options: F.Options) -> list[F.Frame]:
    """Every frame's scene, checked (settings, integrator, branch stack) before any work."""
    n = len(values)
    name = loaded.model.scene.name or loaded.source
    return [F.prepare(sw.apply(loaded, v), options, f"{name} frame {i + 1}/{n}")
            for i, v in enumerate(values)]


def render_animation(scene: LoadedScene | str | dict, frames: int, sweep: Sweep | str,
                     output: str | Path, *, spp: int | None = None,
                     photons: int | None = None, size: tuple[int, int] | None = None,
                     seed: int | None = None, threads: int | None = None, device: str = "cpu",
                     progress: bool = False, overrides: dict | None = None,
                     distributed: bool = False, client=None, scheduler: str | None = None,
                     workers: int | None = None, fps: float = 12.0,
                     on_frame=None, integrator: str | None = None,
                     exposure: float | str | None = None, time_budget: float | None = None,
                     checkpoint: str | Path | None = None, resume: bool = False,
                     checkpoint_every: float = 5.0, stop: StopSignal | None = None,
                     hook=None) -> AnimationResult:
    """Render ``frames`` frames of ``scene`` with ``sweep`` applied, and write them.

    ``output`` is ``NAME.png``: frames go to ``NAME_0000.png`` … (with ``.npy``/``.json``),
    the animation to ``NAME.gif`` (and ``NAME.mp4`` where PyAV is installed), the frames and
    their values to ``NAME.json``. ``distributed``, ``client``, ``scheduler``, ``workers``
    run the frames' units as tasks on Dask, else on ``threads`` threads here.
    ``on_frame(index, path)`` is called as each frame is written. ``time_budget``,
    ``stop``, ``hook`` and SIGINT/SIGTERM mean what they mean for
    :func:`~spectral.render.render`, for the whole sequence (see the module's docstring);
    ``checkpoint`` is the name the frames' checkpoints are numbered from
    (``NAME_0000.ckpt``, …). ``exposure`` (stops or ``"auto"``, per frame) is as in
    :func:`~spectral.render.render`. Every frame and every destination is checked before any
    frame is rendered (:func:`~spectral.output.check_destinations`).
    """
    sw = parse_sweep(sweep) if isinstance(sweep, str) else sweep
    loaded = scene if isinstance(scene, LoadedScene) else load_scene(scene, overrides)
    values = sw.values(frames)
    options = F.Options(integrator, spp, photons, size, seed, device,
                        checkpoint_every=checkpoint_every, progress=progress, hook=hook)
    seq = _frames(loaded, sw, values, options)
    check_options(None, None, options.photon_batch, time_budget, checkpoint_every)
    if exposure is not None:
        exposure = limits.exposure("exposure", exposure)
    paths = frame_paths(output, frames)
    out = Path(output)
    check_destinations([paths[0], paths[0].with_suffix(".npy"), paths[0].with_suffix(".json"),
                        out.with_suffix(".gif"), out.with_suffix(".json")])
    ckpts = _checkpoints(checkpoint, frames, resume)
    t0 = time.perf_counter()
    executor = make_executor(distributed, client, scheduler, workers, threads)
    done: list[tuple[int, dict, np.ndarray]] = []     # (index, metadata, sRGB) per frame
    rays, outcome, sig = 0, None, stop or StopSignal()
    try:
        for f in seq:
            F.check_on(f, executor)
        with sig:
            for i, f in enumerate(seq):
                if sig.requested:
                    break          # a signal (even one during a write) starts no frame
                F.start(f, executor, ckpts[i], resume, missing_ok=i > 0)
                outcome = F.run(f, executor, sig, _share(time_budget, t0, frames - i))
                if not f.started:
                    break          # stopped before any of its samples: nothing to write
                res = _save(f, outcome, executor, paths[i], exposure,
                            {"frame": i, "frames": frames, "sweep": sw.text,
                             "value": values[i]})
                done.append((i, res.metadata(), res.srgb8()))
                rays += res.rays
                if on_frame is not None:
                    on_frame(i, paths[i])
    finally:
        close(executor, outcome)
    return _write_animation(out, loaded, sw, [paths[i] for i, _, _ in done],
                            [values[i] for i, _, _ in done], [im for _, _, im in done],
                            [m for _, m, _ in done], fps, time.perf_counter() - t0, rays, sig,
                            bool(outcome and outcome.abandoned))


def _save(f: F.Frame, outcome, executor, path: Path, exposure, extra: dict):
    """Write a frame's result (its files all or none); a write that fails keeps its film."""
    res = F.result(f, outcome, executor)
    if exposure is not None:
        res.exposure_stops = exposure
    res.extra.update(extra)
    try:
        res.save(path)
    except OutputError as exc:   # the frames before are written; keep this one's
        raise res.rescue(exc, f.checkpointer.path) from None
    return res


def _write_animation(out: Path, loaded, sw, paths, values, images, meta, fps, seconds,
                     rays, stop, abandoned: bool) -> AnimationResult:
    import imageio.v3 as iio

    gif = mp4 = None
    if images:
        gif = out.with_suffix(".gif")
        # encoded in memory, written by ordinary writes: a full disk is one OutputError
        write_bytes(gif, iio.imwrite("<bytes>", np.stack(images), extension=".gif",
                                     duration=1000.0 / fps, loop=0))
        mp4 = _write_mp4(out.with_suffix(".mp4"), images, fps)
    manifest = out.with_suffix(".json")
    doc = {"scene": loaded.model.scene.name or loaded.source, "sweep": sw.text,
           "frames": [{"png": p.name, "value": v, "spp": m["spp"],
                       "interrupted": m["interrupted"]} for p, v, m in zip(paths, values, meta)],
           "gif": gif.name if gif else None, "mp4": mp4.name if mp4 else None, "fps": fps,
           "seconds": round(seconds, 4), "rays_traced": rays,
           "interrupted": stop.requested, "signal": stop.signal}
    write_text(manifest, json.dumps(doc, indent=2))
    return AnimationResult(paths, gif, mp4, manifest, values, seconds, rays, meta,
                           stop.requested, stop.signal, abandoned)


def _write_mp4(path: Path, images: list[np.ndarray], fps: float) -> Path | None:
    """An H.264 MP4 through imageio's PyAV plugin, if PyAV is installed; else ``None``."""
    if importlib.util.find_spec("av") is None:
        return None
    import imageio.v3 as iio

    h, w = images[0].shape[:2]
    # yuv420p needs even sides: pad by one edge pixel rather than drop the video.
    frames = [np.pad(im, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge") for im in images]
    try:
        data = iio.imwrite("<bytes>", np.stack(frames), plugin="pyav", extension=".mp4",
                           codec="libx264", fps=fps)
    except Exception as exc:  # noqa: BLE001 - a codec missing from this PyAV build
        warnings.warn(f"{path}: no MP4 written ({type(exc).__name__}: {exc})", stacklevel=2)
        return None
    write_bytes(path, data)
    return path
