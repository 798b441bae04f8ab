"""Render a scene by backward (Whitted) tracing, on every core.

The image is cut into tiles; samples are taken in passes; each (tile, pass) is one kernel
launch, run from a thread pool with one worker per core (Warp releases the GIL during a CPU
launch). Each pixel's samples depend only on (seed, pixel, sample index), and each tile's
sums are added to a float64 film in pass order, so the image is bit-identical whatever the
number of threads or the tile size. A per-pixel sample count makes a render stopped early
(time budget, Ctrl-C) an exact average of the samples it finished.
"""

from __future__ import annotations

import json
import os
import time
import threading
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spectral.errors import UserError
from spectral.scene import LoadedScene, load_scene

TILE = 32
ROW_BAND = 256   # rows converted at a time when writing images


@dataclass
class RenderResult:
    """A finished (or stopped) render: the mean XYZ per pixel and what it took."""

    xyz: np.ndarray                 # (H, W, 3) float64, mean over each pixel's samples
    samples: np.ndarray             # (H, W) samples per pixel
    seconds: float
    rays: int
    scene_name: str
    seed: int
    exposure_stops: float = 0.0
    interrupted: bool = False
    extra: dict = field(default_factory=dict)
    tonemap: str = "none"

    @property
    def spp(self) -> int:
        return int(self.samples.min()) if self.samples.size else 0

    def linear_srgb(self, exposure_stops: float | None = None) -> np.ndarray:
        from spectral.colour import xyz_image_to_linear_srgb

        e = self.exposure_stops if exposure_stops is None else exposure_stops
        return xyz_image_to_linear_srgb(self.xyz, exposure_stops=e, gamut=None)

    def srgb8(self, exposure_stops: float | None = None) -> np.ndarray:
        """Display sRGB, converted in bands of rows so a 4K image needs little memory."""
        from spectral.colour import xyz_image_to_srgb8

        e = self.exposure_stops if exposure_stops is None else exposure_stops
        out = np.empty(self.xyz.shape, np.uint8)
        for r0 in range(0, self.xyz.shape[0], ROW_BAND):
            out[r0:r0 + ROW_BAND] = xyz_image_to_srgb8(self.xyz[r0:r0 + ROW_BAND],
                                                       exposure_stops=e, tonemap=self.tonemap)
        return out

    def out_of_gamut_fraction(self) -> float:
        """Fraction of pixels outside sRGB before gamut mapping (computed in row bands)."""
        from spectral.colour import out_of_gamut_fraction

        h = len(self.xyz)
        return sum(out_of_gamut_fraction(self.xyz[r0:r0 + ROW_BAND], self.exposure_stops)
                   * len(self.xyz[r0:r0 + ROW_BAND]) for r0 in range(0, h, ROW_BAND)) / max(h, 1)

    def metadata(self) -> dict:
        h, w = self.samples.shape
        return {"scene": self.scene_name, "width": w, "height": h, "spp": self.spp,
                "seed": self.seed, "seconds": round(self.seconds, 4), "rays_traced": self.rays,
                "rays_per_second": round(self.rays / max(self.seconds, 1e-9)),
                "exposure_stops": self.exposure_stops, "tonemap": self.tonemap,
                "interrupted": self.interrupted,
                "out_of_gamut_fraction": round(self.out_of_gamut_fraction(), 6),
                "film": "CIE 1931 XYZ, Y = 1 for a unit flat spectrum; sRGB D65-balanced",
                **self.extra}

    def save(self, png_path: str | Path) -> list[Path]:
        """Write ``X.png`` (display sRGB), ``X.npy`` (linear XYZ, float32) and ``X.json``,
        each to a temporary name first and then renamed, so nothing half-written remains."""
        import imageio.v3 as iio

        png = Path(png_path)
        if png.suffix.lower() != ".png":
            raise UserError(f"output must be a .png path (got {png})")
        png.parent.mkdir(parents=True, exist_ok=True)
        outs = [png, png.with_suffix(".npy"), png.with_suffix(".json")]
        tmps = [p.with_name(p.name + ".part") for p in outs]
        try:
            iio.imwrite(tmps[0], self.srgb8(), extension=".png")
            arr = np.lib.format.open_memmap(tmps[1], mode="w+", dtype=np.float32,
                                            shape=self.xyz.shape)
            for r0 in range(0, self.xyz.shape[0], ROW_BAND):
                arr[r0:r0 + ROW_BAND] = self.xyz[r0:r0 + ROW_BAND]
            arr.flush()
            del arr
            tmps[2].write_text(json.dumps(self.metadata(), indent=2))
            for t, o in zip(tmps, outs):
                os.replace(t, o)
        finally:
            for t in tmps:
                t.unlink(missing_ok=True)
        return outs


def default_threads() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else (os.cpu_count() or 1))


def _tiles(width: int, height: int, tile: int) -> list[tuple[int, int, int, int]]:
    return [(x, y, min(tile, width - x), min(tile, height - y))
            for y in range(0, height, tile) for x in range(0, width, tile)]


def _passes(spp: int) -> list[tuple[int, int]]:
    """Sample ranges of the progressive passes: 1, 4, 16, ... samples done (×4 each pass),
    then passes of at most max(spp/4, 16) samples. The first image comes at once, a time
    budget stops within a quarter of the render, and each pixel is launched only a few
    times (every launch of a pixel costs ~0.3 µs of set-up)."""
    cap = max(-(-spp // 4), 16)
    out, done = [], 0
    while done < spp:
        step = 1 if done == 0 else min(3 * done, cap)
        out.append((done, min(done + step, spp)))
        done = out[-1][1]
    return out


class Film:
    """XYZ sums and sample counts per pixel, merged from tiles in a fixed order."""

    def __init__(self, width: int, height: int):
        self.sums = np.zeros((height, width, 3), np.float64)
        self.count = np.zeros((height, width), np.int32)
        self.rays = 0

    def add(self, tile: tuple[int, int, int, int], xyz_sum: np.ndarray, samples: int,
            rays: int = 0) -> None:
        x, y, tw, th = tile
        self.sums[y:y + th, x:x + tw] += xyz_sum
        self.count[y:y + th, x:x + tw] += samples
        self.rays += rays

    def mean(self, in_place: bool = False) -> np.ndarray:
        """Sums / counts; ``in_place`` reuses the sums' memory (the film is then spent)."""
        out = self.sums if in_place else None
        return np.divide(self.sums, np.maximum(self.count, 1)[..., None], out=out)


class TileRenderer:
    """A scene packed once on one device; renders (tile, sample range) work units.

    A work unit's result depends only on the scene, the seed, the tile and the sample
    range, so units can run in any order, on any thread, process or machine.
    """

    def __init__(self, loaded: LoadedScene, *, size: tuple[int, int] | None = None,
                 spp: int | None = None, seed: int | None = None, device: str = "cpu",
                 tile: int = TILE):
        from spectral._warp import wp  # noqa: I001  (initialise quietly before the kernels)
        from kernels.whitted import render_whitted
        from spectral.pack import pack_scene

        r = loaded.model.render
        self.loaded = loaded
        self.width, self.height = size or (r.width, r.height)
        self.spp = int(spp or r.spp)
        self.seed = int(r.seed if seed is None else seed)
        self.device = device
        _check_device(device)
        self.packed = pack_scene(loaded, device=device, width=self.width, height=self.height,
                                 seed=self.seed)
        self._kernel = render_whitted
        wp.load_module(render_whitted.module, device=device)
        self.tiles = _tiles(self.width, self.height, tile)
        self._tile = tile
        self._local = threading.local()  # one pair of launch buffers per worker thread

    def run(self, k: int, s0: int, s1: int) -> tuple[np.ndarray, int]:
        """XYZ sums (th, tw, 3) over samples [s0, s1) of tile k, and the rays cast."""
        from spectral._warp import wp

        x, y, tw, th = self.tiles[k]
        bufs = getattr(self._local, "bufs", None)
        if bufs is None:
            n = self._tile * self._tile
            bufs = self._local.bufs = (wp.zeros(n, dtype=wp.vec3, device=self.device),
                                       wp.zeros(n, dtype=int, device=self.device))
        xyz_buf, ray_buf = bufs
        n = tw * th
        wp.launch(self._kernel, dim=n, device=self.device,
                  inputs=[self.packed.scene, self.packed.camera, x, y, tw, s0, s1, self.spp,
                          xyz_buf, ray_buf])
        xyz = xyz_buf.numpy()[:n].reshape(th, tw, 3).astype(np.float64)  # a copy: reused
        return xyz, int(ray_buf.numpy()[:n].sum())

    def passes(self, spp_per_pass: int | None = None) -> list[tuple[int, int]]:
        if spp_per_pass is None:
            return _passes(self.spp)
        return [(s, min(s + spp_per_pass, self.spp)) for s in range(0, self.spp, spp_per_pass)]

    def result(self, film: Film, seconds: float, interrupted: bool = False,
               consume: bool = False, **extra) -> "RenderResult":
        """The render's result; ``consume`` turns the film's sums into the mean in place."""
        r = self.loaded.model.render
        return RenderResult(film.mean(in_place=consume), film.count.copy(), seconds, film.rays,
                            self.loaded.model.scene.name or self.loaded.source, self.seed,
                            r.exposure_stops, interrupted,
                            {"device": self.device, "triangles": self.packed.n_triangles,
                             **extra}, r.tonemap)


def render(scene: LoadedScene | str | dict, *, spp: int | None = None,
           size: tuple[int, int] | None = None, seed: int | None = None,
           threads: int | None = None, device: str = "cpu", time_budget: float | None = None,
           progress: bool = False, tile: int = TILE, overrides: dict | None = None,
           spp_per_pass: int | None = None, checkpoint: str | Path | None = None,
           resume: bool = False, checkpoint_every: float = 5.0) -> RenderResult:
    """Render ``scene`` (a :class:`LoadedScene`, a TOML path, a built-in name or a dict).

    Parameters
    ----------
    spp, size, seed
        Override the scene's ``[render]`` settings (size is (width, height)).
    threads
        Worker threads, one per core by default. The image does not depend on it.
    device
        ``"cpu"`` or a CUDA device such as ``"cuda:0"`` (the same kernels).
    time_budget
        Seconds; stop after the pass in which it runs out, keeping the samples done.
    progress
        Show a progress bar over passes (tqdm, on stderr).
    checkpoint
        A file to write the film's sums and sample counts to, atomically, every
        ``checkpoint_every`` seconds and when the render ends or is stopped
        (:mod:`spectral.checkpoint`). An existing file is refused unless ``resume``.
    resume
        Continue from ``checkpoint``: the result is the image an uninterrupted render gives,
        bit for bit (passes in flight when it stopped are redone).
    checkpoint_every
        Seconds between checkpoint writes (0: after every pass).
    """
    if checkpoint is not None or resume:
        from spectral.checkpoint import render_checkpointed

        return render_checkpointed(scene, checkpoint=checkpoint, resume=resume,
                                   checkpoint_every=checkpoint_every, spp=spp, size=size,
                                   seed=seed, threads=threads, device=device,
                                   time_budget=time_budget, progress=progress, tile=tile,
                                   overrides=overrides, spp_per_pass=spp_per_pass)
    loaded = scene if isinstance(scene, LoadedScene) else load_scene(scene, overrides)
    t0 = time.perf_counter()
    tr = TileRenderer(loaded, size=size, spp=spp, seed=seed, device=device, tile=tile)
    film = Film(tr.width, tr.height)
    passes = tr.passes(spp_per_pass)
    n_threads = threads or default_threads()
    interrupted = False
    bar = _progress(len(passes), progress, loaded.model.scene.name or loaded.source)
    pool = ThreadPoolExecutor(max_workers=n_threads)
    per_sample = None  # seconds per sample of the whole image, measured pass by pass
    try:
        for s0, s1 in passes:
            if time_budget is not None and per_sample is not None:
                # Shrink a pass that would overrun the budget to what still fits, then stop.
                left = time_budget - (time.perf_counter() - t0)
                fit = int(left / per_sample)
                if fit < 1:
                    break
                s1 = min(s1, s0 + fit)
            t_pass = time.perf_counter()
            futures = {pool.submit(tr.run, k, s0, s1): k for k in range(len(tr.tiles))}
            # Tiles own disjoint pixels and a pass ends before the next starts, so merging
            # in completion order adds each pixel's samples in pass order: bit-identical.
            for f in as_completed(futures):
                xyz, nr = f.result()
                film.add(tr.tiles[futures[f]], xyz, s1 - s0, nr)
            bar.update(1)
            per_sample = (time.perf_counter() - t_pass) / (s1 - s0)
            if time_budget is not None and time.perf_counter() - t0 >= time_budget:
                break
    except KeyboardInterrupt:
        interrupted = True  # keep the passes already merged; drop the one in flight
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        bar.close()
    return tr.result(film, time.perf_counter() - t0, interrupted, consume=True,
                     threads=n_threads)


def _check_device(device: str) -> None:
    from spectral._warp import wp

    if device == "cpu":
        return
    names = [str(d) for d in wp.get_devices()]
    if device not in names:
        raise UserError(f"--device {device}: not available here (devices: {', '.join(names)})")


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


def _progress(total: int, enabled: bool, name: str):
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc=f"render {name}", unit="pass", leave=False)
