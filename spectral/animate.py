"""Animations: one parameter of a scene swept over frames, each frame an independent render.

A sweep is written ``KIND:ARGS`` (the ``--sweep`` option of ``spectral render``):

``camera-orbit:DEG``
    The eye orbits the look-at point about the camera's up axis, DEG degrees in all.
``rotate:OBJINDEX:AXIS:DEG``
    Object number OBJINDEX (0-based, in file order) turns DEG degrees in all about an axis
    through its own reference point (a sphere's, box's or lens's ``center``, a prism's
    ``base_center``, a plane's ``point``, a mesh's origin), placed by its transform. AXIS is
    ``x``, ``y`` or ``z`` for the object's own axes (a prism's ``z`` is its length: the
    classic turning prism), or ``world-x``, ``world-y``, ``world-z``.
``wavelength:START:END[:LIGHT]``
    Every light (or light number LIGHT) becomes a laser line swept from START to END nm,
    keeping its line width if it already was one (1 nm otherwise).

Frame ``i`` of ``n`` takes the value at ``t = i / (n - 1)``, so the first and last frames hit
both ends, except for angular sweeps of whole turns, where ``t = i / n`` so that a looping
GIF does not show the same view twice. Frame 0 is the scene itself (no rounding through a
transform), so it is the still render of the same seed. Every frame uses the same seed: for
a static view the noise stays still instead of crawling.

Frames are rendered locally one after another (each on every core), or as independent tasks
on Dask distributed (each on one worker), and written as numbered PNGs (with their ``.npy``
and ``.json``), an animated GIF, an MP4 when an imageio video plugin (PyAV) is installed,
and a JSON manifest.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import time
import uuid
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spectral.errors import UserError
from spectral.scene import (Box, Lens, LoadedScene, Plane, Prism, Sphere, load_scene,
                            parse_scene)

VISIBLE = (380.0, 780.0)
SWEEP_HELP = ("camera-orbit:DEG | rotate:OBJINDEX:AXIS:DEG (AXIS x|y|z or world-x|y|z) | "
              "wavelength:START:END[:LIGHT]")


@dataclass(frozen=True)
class Sweep:
    """A parsed ``--sweep``: what changes per frame, and over which range."""

    kind: str                     # "camera-orbit", "rotate" or "wavelength"
    start: float
    end: float
    index: int | None = None      # the object (rotate) or the light (wavelength)
    axis: str = ""                # rotate: x, y, z, world-x, world-y, world-z
    text: str = ""

    def values(self, n: int) -> list[float]:
        """The swept value of each of ``n`` frames."""
        if n < 1:
            raise UserError(f"--frames must be >= 1 (got {n})")
        span = self.end - self.start
        whole_turn = self.kind != "wavelength" and span != 0 and math.isclose(
            abs(span) % 360.0, 0.0, abs_tol=1e-9)
        den = n if whole_turn else max(n - 1, 1)
        return [self.start + span * i / den for i in range(n)]

    def apply(self, loaded: LoadedScene, value: float) -> LoadedScene:
        """``loaded`` with the swept parameter set to ``value`` (validated again)."""
        if self.kind != "wavelength" and value == 0.0:
            return loaded
        data = loaded.model.model_dump()
        if self.kind == "camera-orbit":
            cam = data["camera"]
            axis = np.asarray(cam["up"], float)
            look = np.asarray(cam["look_at"], float)
            eye = look + _rotation(axis, value) @ (np.asarray(cam["eye"], float) - look)
            cam["eye"] = tuple(float(v) for v in eye)
        elif self.kind == "rotate":
            objs = loaded.model.objects
            if not 0 <= self.index < len(objs):
                raise UserError(f"--sweep {self.text}: object index {self.index} is out of "
                                f"range (the scene has {len(objs)} objects)")
            tr = _rotated_transform(objs[self.index], self.axis, value)
            data["objects"][self.index]["transform"] = tr
        else:
            lights = data["lights"]
            if not lights:
                raise UserError(f"--sweep {self.text}: the scene has no lights")
            picked = range(len(lights)) if self.index is None else [self.index]
            if self.index is not None and not 0 <= self.index < len(lights):
                raise UserError(f"--sweep {self.text}: light index {self.index} is out of "
                                f"range (the scene has {len(lights)} lights)")
            for j in picked:
                old = lights[j].get("spectrum")
                fwhm = (old.get("fwhm_nm", 1.0) if isinstance(old, dict)
                        and old.get("laser_nm") is not None else 1.0)
                lights[j]["spectrum"] = {"laser_nm": float(value), "fwhm_nm": fwhm}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the scene's own warnings were shown once
            return parse_scene(data, loaded.source, loaded.base_dir, check_files=False)


def parse_sweep(text: str) -> Sweep:
    """Parse ``--sweep`` text (see the module docstring); :class:`UserError` if malformed."""
    parts = text.strip().split(":")
    kind = parts[0].lower()

    def num(s: str, what: str) -> float:
        try:
            v = float(s)
        except ValueError:
            raise UserError(f"--sweep {text}: {what} must be a number (got {s!r})") from None
        if not math.isfinite(v):
            raise UserError(f"--sweep {text}: {what} must be finite (got {s!r})")
        return v

    def idx(s: str, what: str) -> int:
        try:
            v = int(s)
        except ValueError:
            raise UserError(f"--sweep {text}: {what} must be an integer >= 0 (got {s!r})") \
                from None
        if v < 0:
            raise UserError(f"--sweep {text}: {what} must be an integer >= 0 (got {s!r})")
        return v

    if kind == "camera-orbit" and len(parts) == 2:
        return Sweep("camera-orbit", 0.0, num(parts[1], "DEG"), text=text)
    if kind == "rotate" and len(parts) == 4:
        axis = parts[2].lower()
        if axis not in ("x", "y", "z", "world-x", "world-y", "world-z"):
            raise UserError(f"--sweep {text}: AXIS must be x, y, z, world-x, world-y or "
                            f"world-z (got {parts[2]!r})")
        return Sweep("rotate", 0.0, num(parts[3], "DEG"), idx(parts[1], "OBJINDEX"), axis,
                     text=text)
    if kind == "wavelength" and len(parts) in (3, 4):
        a, b = num(parts[1], "START"), num(parts[2], "END")
        for v, what in ((a, "START"), (b, "END")):
            if not VISIBLE[0] <= v <= VISIBLE[1]:
                raise UserError(f"--sweep {text}: {what} = {v:g} nm is outside the visible "
                                f"range {VISIBLE[0]:.0f}-{VISIBLE[1]:.0f} nm")
        light = idx(parts[3], "LIGHT") if len(parts) == 4 else None
        return Sweep("wavelength", a, b, light, text=text)
    raise UserError(f"--sweep {text}: expected {SWEEP_HELP}")


# --------------------------------------------------------------------------- rotations

def _rotation(axis, deg: float) -> np.ndarray:
    """Rotation matrix of ``deg`` degrees about ``axis`` (right-handed, Rodrigues)."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    t = math.radians(deg)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(t) * k + (1 - math.cos(t)) * (k @ k)


def euler_xyz_deg(r: np.ndarray) -> tuple[float, float, float]:
    """Angles (degrees) about X, Y, Z with ``r = Rz @ Ry @ Rx``: the order of
    :class:`spectral.scene.Transform`."""
    sy = -float(np.clip(r[2, 0], -1.0, 1.0))
    b = math.asin(sy)
    if abs(math.cos(b)) > 1e-9:
        a = math.atan2(r[2, 1], r[2, 2])
        c = math.atan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: only a ± c is defined; put it all in a
        a, c = math.atan2(-r[1, 2], r[1, 1]), 0.0
    return tuple(math.degrees(v) for v in (a, b, c))


def _pivot(obj) -> np.ndarray:
    if isinstance(obj, (Sphere, Box, Lens)):
        return np.asarray(obj.center, float)
    if isinstance(obj, Prism):
        return np.asarray(obj.base_center, float)
    if isinstance(obj, Plane):
        return np.asarray(obj.point, float)
    return np.zeros(3)  # a mesh: its own origin


def _rotated_transform(obj, axis: str, deg: float) -> dict:
    """The transform of ``obj`` turned ``deg`` about ``axis`` through its reference point."""
    m = obj.transform.matrix()
    s = obj.transform.scale
    r = m[:3, :3] / s
    t = m[:3, 3]
    e = np.eye(3)["xyz".index(axis[-1])]
    world_axis = e if axis.startswith("world-") else r @ e
    ra = _rotation(world_axis, deg)
    pw = m[:3, :3] @ _pivot(obj) + t          # where the pivot is in the world
    # x' = pw + Ra (M x - pw) = (Ra R s) x + (pw + Ra (t - pw))
    new_t = pw + ra @ (t - pw)
    return {"translate": tuple(float(v) for v in new_t),
            "rotate_deg": euler_xyz_deg(ra @ r), "scale": s}


# --------------------------------------------------------------------------- rendering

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


def frame_paths(output: str | Path, n: int) -> list[Path]:
    """``out.png`` → ``out_0000.png``, ``out_0001.png``, …"""
    out = Path(output)
    if out.suffix.lower() != ".png":
        raise UserError(f"-o {out}: the output must be a .png path")
    digits = max(4, len(str(n - 1)))
    return [out.with_name(f"{out.stem}_{i:0{digits}d}.png") for i in range(n)]


def _frame_render(model, source: str, base_dir: str, value: float, kw: dict):
    """A Dask task: one whole frame, on one worker thread (the plain local renderer)."""
    from spectral.render_trace import render

    res = render(LoadedScene(model, source, Path(base_dir)), threads=1, **kw)
    return value, res


def render_animation(scene: LoadedScene | str | dict, frames: int, sweep: Sweep | str,
                     output: str | Path, *, spp: int | None = None,
                     size: tuple[int, int] | None = None, seed: int | None = None,
                     threads: int | None = None, device: str = "cpu",
                     progress: bool = False, overrides: dict | None = None,
                     distributed: bool = False, client=None, scheduler: str | None = None,
                     workers: int | None = None, fps: float = 12.0,
                     on_frame=None) -> AnimationResult:
    """Render ``frames`` frames of ``scene`` with ``sweep`` applied, and write them.

    Parameters
    ----------
    frames
        Number of frames (>= 1).
    sweep
        A :class:`Sweep` or its text, e.g. ``"camera-orbit:360"``.
    output
        ``NAME.png``: frames go to ``NAME_0000.png`` … (with ``.npy``/``.json``), the
        animation to ``NAME.gif`` (and ``NAME.mp4`` where PyAV is installed), the list of
        frames and values to ``NAME.json``.
    distributed, client, scheduler, workers
        Render the frames as independent tasks on Dask (``client``, or a scheduler address,
        or a LocalCluster of ``workers`` processes); otherwise one after another here, each
        frame on ``threads`` threads.
    fps
        Frame rate of the GIF / MP4.
    on_frame
        Called as ``on_frame(index, path)`` when a frame is written (progress reporting).
    """
    import imageio.v3 as iio

    sw = parse_sweep(sweep) if isinstance(sweep, str) else sweep
    loaded = scene if isinstance(scene, LoadedScene) else load_scene(scene, overrides)
    values = sw.values(frames)
    scenes_ = [sw.apply(loaded, v) for v in values]  # every frame validated before any work
    paths = frame_paths(output, frames)
    out = Path(output)
    kw = {"spp": spp, "size": size, "seed": seed, "device": device}
    t0 = time.perf_counter()
    images: list[np.ndarray | None] = [None] * frames
    meta: list[dict | None] = [None] * frames
    rays = 0

    def keep(i: int, res) -> None:
        nonlocal rays
        res.extra.update({"frame": i, "frames": frames, "sweep": sw.text,
                          "value": values[i]})
        res.save(paths[i])
        images[i] = res.srgb8()
        meta[i] = res.metadata()
        rays += res.rays
        if on_frame is not None:
            on_frame(i, paths[i])

    if distributed or client is not None or scheduler is not None:
        from spectral.distributed import connect, require_distributed

        dd = require_distributed()
        own = client is None
        cluster = None
        if own:
            client, cluster = connect(scheduler, workers, device=device)
        try:
            futs = [client.submit(_frame_render, sc.model, sc.source,
                                  str(Path(sc.base_dir).resolve()), values[i], kw,
                                  pure=False, key=f"spectral-frame-{uuid.uuid4().hex[:8]}-{i}")
                    for i, sc in enumerate(scenes_)]
            index = {f.key: i for i, f in enumerate(futs)}
            for f in dd.as_completed(futs):  # frames are written as they arrive
                _, res = f.result()
                keep(index[f.key], res)
                f.release()
        finally:
            if own:
                client.close()
                if cluster is not None:
                    cluster.close()
    else:
        from spectral.render_trace import render

        for i, sc in enumerate(scenes_):
            keep(i, render(sc, threads=threads, progress=progress, **kw))

    gif = out.with_suffix(".gif")
    _atomic(gif, lambda tmp: iio.imwrite(tmp, np.stack(images), extension=".gif",
                                         duration=1000.0 / fps, loop=0))
    mp4 = _write_mp4(out.with_suffix(".mp4"), images, fps)
    seconds = time.perf_counter() - t0
    manifest = out.with_suffix(".json")
    doc = {"scene": loaded.model.scene.name or loaded.source, "sweep": sw.text,
           "frames": [{"png": p.name, "value": v} for p, v in zip(paths, values)],
           "gif": gif.name, "mp4": mp4.name if mp4 else None, "fps": fps,
           "seconds": round(seconds, 4), "rays_traced": rays}
    _atomic(manifest, lambda tmp: Path(tmp).write_text(json.dumps(doc, indent=2)))
    return AnimationResult(paths, gif, mp4, manifest, values, seconds, rays, meta)


def _atomic(path: Path, write) -> None:
    tmp = path.with_name(path.name + ".part")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _write_mp4(path: Path, images: list[np.ndarray], fps: float) -> Path | None:
    """An H.264 MP4 through imageio's PyAV plugin, if PyAV is installed; else ``None``."""
    if importlib.util.find_spec("av") is None:
        return None
    import imageio.v3 as iio

    h, w = images[0].shape[:2]
    # yuv420p needs even sides: pad by one edge pixel rather than drop the video.
    frames = [np.pad(im, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge") for im in images]
    try:
        _atomic(path, lambda tmp: iio.imwrite(tmp, np.stack(frames), plugin="pyav",
                                              extension=".mp4", codec="libx264", fps=fps))
    except Exception as exc:  # noqa: BLE001 - a codec missing from this PyAV build
        warnings.warn(f"{path}: no MP4 written ({type(exc).__name__}: {exc})", stacklevel=2)
        return None
    return path
