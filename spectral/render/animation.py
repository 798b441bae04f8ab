"""Animations: a sweep (:mod:`spectral.render.sweep`) over frames, each frame a render.

Frames are rendered here one after another (each on every core) or as independent tasks on
Dask (each on one worker thread), every one through :func:`spectral.render.render` and so
through the one render loop; they are written as numbered PNGs (with their ``.npy`` and
``.json``), an animated GIF, an MP4 when an imageio video plugin (PyAV) is installed, and a
JSON manifest, each atomically.
"""

from __future__ import annotations

import importlib.util
import json
import time
import uuid
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spectral.errors import UserError
from spectral.output import OutputError, check_destinations, write_bytes, write_text
from spectral.render.api import render
from spectral.render.driver import StopSignal
from spectral.render.executors import connect, require_distributed
from spectral.render.sweep import Sweep, parse_sweep
from spectral.scene import LoadedScene, load_scene


@dataclass
class AnimationResult:
    """What an animation wrote, and its frames' figures."""

    frames: list[Path]
    gif: Path
    mp4: Path | None
    manifest: Path
    values: list[float]
    seconds: float
    rays: int
    frame_meta: list[dict] = field(default_factory=list)
    interrupted: bool = False
    signal: str | None = None


def frame_paths(output: str | Path, n: int) -> list[Path]:
    """``out.png`` → ``out_0000.png``, ``out_0001.png``, …"""
    out = Path(output)
    if out.suffix.lower() != ".png":
        raise UserError(f"output {out}: must be a .png path")
    digits = max(4, len(str(n - 1)))
    return [out.with_name(f"{out.stem}_{i:0{digits}d}.png") for i in range(n)]


def _frame_render(model, source: str, base_dir: str, kw: dict):
    """A Dask task: one whole frame, on one worker thread, through the same render loop."""
    return render(LoadedScene(model, source, Path(base_dir)), threads=1, **kw)


def _local_frames(scenes_: list, kw: dict, threads, progress: bool, stop: StopSignal):
    """(index, result) of each frame, one after another here; stops after an interrupted
    frame (the frames done and that frame's samples are kept)."""
    for i, sc in enumerate(scenes_):
        res = render(sc, threads=threads, progress=progress, stop=stop, **kw)
        yield i, res
        if res.interrupted:
            return


def _dask_frames(scenes_: list, kw: dict, client, scheduler, workers):
    """(index, result) of each frame as its task finishes on Dask."""
    dd = require_distributed()
    own = client is None
    cluster = None
    if own:
        client, cluster = connect(scheduler, workers)
    try:
        tag = uuid.uuid4().hex[:8]
        futs = [client.submit(_frame_render, sc.model, sc.source,
                              str(Path(sc.base_dir).resolve()), kw, pure=False,
                              key=f"spectral-frame-{tag}-{i}") for i, sc in enumerate(scenes_)]
        index = {f.key: i for i, f in enumerate(futs)}
        for f in dd.as_completed(futs):  # frames are written as they arrive
            res = f.result()
            f.release()
            yield index[f.key], res
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()


def render_animation(scene: LoadedScene | str | dict, frames: int, sweep: Sweep | str,
                     output: str | Path, *, spp: int | None = None,
                     size: tuple[int, int] | None = None, seed: int | None = None,
                     threads: int | None = None, device: str = "cpu",
                     progress: bool = False, overrides: dict | None = None,
                     distributed: bool = False, client=None, scheduler: str | None = None,
                     workers: int | None = None, fps: float = 12.0,
                     on_frame=None, integrator: str | None = None,
                     exposure: float | str | None = None) -> AnimationResult:
    """Render ``frames`` frames of ``scene`` with ``sweep`` applied, and write them.

    ``output`` is ``NAME.png``: frames go to ``NAME_0000.png`` … (with ``.npy``/``.json``),
    the animation to ``NAME.gif`` (and ``NAME.mp4`` where PyAV is installed), the frames and
    their values to ``NAME.json``. ``distributed``, ``client``, ``scheduler``, ``workers``
    render the frames as tasks on Dask, else one after another here on ``threads`` threads.
    ``on_frame(index, path)`` is called as each frame is written. SIGINT or SIGTERM stops
    the animation after the frame in progress, which keeps its samples; the GIF then holds
    the frames done. ``exposure`` (stops or ``"auto"``, per frame) is as in
    :func:`~spectral.render.render`. The destinations are checked before any frame is
    rendered (:func:`~spectral.output.check_destinations`).
    """
    sw = parse_sweep(sweep) if isinstance(sweep, str) else sweep
    loaded = scene if isinstance(scene, LoadedScene) else load_scene(scene, overrides)
    values = sw.values(frames)
    scenes_ = [sw.apply(loaded, v) for v in values]  # every frame validated before any work
    paths = frame_paths(output, frames)
    out = Path(output)
    check_destinations([paths[0], paths[0].with_suffix(".npy"), paths[0].with_suffix(".json"),
                        out.with_suffix(".gif"), out.with_suffix(".json")])
    kw = {"spp": spp, "size": size, "seed": seed, "device": device, "integrator": integrator,
          "exposure": exposure}
    t0 = time.perf_counter()
    images: dict[int, np.ndarray] = {}
    meta: dict[int, dict] = {}
    rays = 0
    with StopSignal() as stop:
        runs = (_dask_frames(scenes_, kw, client, scheduler, workers)
                if distributed or client is not None or scheduler is not None
                else _local_frames(scenes_, kw, threads, progress, stop))
        for i, res in runs:
            res.extra.update({"frame": i, "frames": frames, "sweep": sw.text,
                              "value": values[i]})
            try:
                res.save(paths[i])
            except OutputError as exc:   # the frames before are written; keep this one's
                raise res.rescue(exc) from None
            images[i], meta[i] = res.srgb8(), res.metadata()
            rays += res.rays
            if on_frame is not None:
                on_frame(i, paths[i])
    done = sorted(images)
    return _write_animation(Path(output), loaded, sw, [paths[i] for i in done],
                            [values[i] for i in done], [images[i] for i in done],
                            [meta[i] for i in done], fps, time.perf_counter() - t0, rays,
                            stop)


def _write_animation(out: Path, loaded, sw, paths, values, images, meta, fps, seconds,
                     rays, stop) -> AnimationResult:
    import imageio.v3 as iio

    gif = out.with_suffix(".gif")
    # encoded in memory, written by ordinary writes: a full disk is one OutputError
    write_bytes(gif, iio.imwrite("<bytes>", np.stack(images), extension=".gif",
                                 duration=1000.0 / fps, loop=0))
    mp4 = _write_mp4(out.with_suffix(".mp4"), images, fps)
    manifest = out.with_suffix(".json")
    doc = {"scene": loaded.model.scene.name or loaded.source, "sweep": sw.text,
           "frames": [{"png": p.name, "value": v} for p, v in zip(paths, values)],
           "gif": gif.name, "mp4": mp4.name if mp4 else None, "fps": fps,
           "seconds": round(seconds, 4), "rays_traced": rays,
           "interrupted": stop.requested, "signal": stop.signal}
    write_text(manifest, json.dumps(doc, indent=2))
    return AnimationResult(paths, gif, mp4, manifest, values, seconds, rays, meta,
                           stop.requested, stop.signal)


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
