"""Forward (light) tracing, alone or added to the backward (Whitted) image.

Photons are traced in batches; each batch is one kernel launch into its own film, run from a
thread pool, and the batch films are added to a float64 image in batch order, so the result
depends only on the seed and the photon count, never on the number of threads.

Counting every path once: the Whitted pass counts eye → specular* → diffuse → light (the
shadow ray) and eye → specular* → emitter; light tracing with ``integrator="both"`` splats
only photons that met at least one surface before the diffuse one (light → specular+ →
diffuse → eye). The two sets are disjoint, so their images add. With ``integrator="light"``
light tracing also counts the direct light (light → diffuse → eye).
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from spectral.errors import UserError
from spectral.render_trace import (RenderResult, _check_device, _progress, default_threads,
                                   render)
from spectral.scene import LoadedScene, load_scene

BATCH = 1 << 16


def default_photons(width: int, height: int) -> int:
    """Photons per frame when the scene does not say: 8 per pixel."""
    return 8 * width * height


def render_light(loaded: LoadedScene, *, photons: int | None = None,
                 size: tuple[int, int] | None = None, seed: int | None = None,
                 threads: int | None = None, device: str = "cpu", mode: str = "light",
                 time_budget: float | None = None, progress: bool = False,
                 batch: int = BATCH) -> RenderResult:
    """Light-traced image of ``loaded``: mean radiance per pixel as XYZ.

    ``mode="light"`` counts every light → ... → diffuse → eye path; ``mode="caustics"``
    only those with at least one event before the diffuse surface (to add to Whitted).
    """
    from spectral._warp import wp  # noqa: I001  (initialise quietly before the kernels)
    from kernels.codes import PHOTONS_ALL, PHOTONS_CAUSTIC
    from kernels.light_trace import trace_photons
    from spectral.pack import pack_scene

    r = loaded.model.render
    width, height = size or (r.width, r.height)
    n_photons = int(photons or r.photons or default_photons(width, height))
    seed = int(r.seed if seed is None else seed)
    _check_device(device)
    t0 = time.perf_counter()
    packed = pack_scene(loaded, device=device, width=width, height=height, seed=seed)
    if packed.emitted_power <= 0.0:
        raise UserError("light tracing needs a light that emits photons (point, spot, area or "
                        "beam; a directional light does not)", source=loaded.source,
                        field="lights")
    wp.load_module(trace_photons.module, device=device)
    mode_code = PHOTONS_ALL if mode == "light" else PHOTONS_CAUSTIC
    n_threads = threads or default_threads()
    batches = [(s, min(s + batch, n_photons)) for s in range(0, n_photons, batch)]
    pool_bufs = [(wp.zeros(width * height, dtype=wp.vec3, device=device),
                  wp.zeros(batch, dtype=int, device=device)) for _ in range(n_threads)]
    free = list(range(n_threads))
    import threading

    lock = threading.Lock()

    def run(first: int, last: int):
        with lock:
            slot = free.pop()
        film, rays = pool_bufs[slot]
        film.zero_()
        rays.zero_()
        wp.launch(trace_photons, dim=last - first, device=device,
                  inputs=[packed.scene, packed.camera, first, n_photons, mode_code, film, rays])
        out = film.numpy().astype(np.float64).reshape(height, width, 3)
        n_rays = int(rays.numpy()[:last - first].sum())
        with lock:
            free.append(slot)
        return out, n_rays

    image = np.zeros((height, width, 3), np.float64)
    total_rays = 0
    done = 0
    interrupted = False
    bar = _progress(len(batches), progress, (loaded.model.scene.name or loaded.source)
                    + " (photons)")
    pool = ThreadPoolExecutor(max_workers=n_threads)
    try:
        step = n_threads * 2
        for i in range(0, len(batches), step):
            group = batches[i:i + step]
            results = [f.result() for f in [pool.submit(run, a, b) for a, b in group]]
            for (a, b), (img, nr) in zip(group, results):  # batch order: reproducible sums
                image += img
                total_rays += nr
                done += b - a
            bar.update(len(group))
            if time_budget is not None and time.perf_counter() - t0 >= time_budget:
                break
    except KeyboardInterrupt:
        interrupted = True
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        bar.close()
    if 0 < done < n_photons:
        image *= n_photons / done  # each photon carries 1/n_total of the power
    seconds = time.perf_counter() - t0
    counts = np.full((height, width), done, np.int64)
    return RenderResult(image, counts, seconds, total_rays,
                        loaded.model.scene.name or loaded.source, seed, r.exposure_stops,
                        interrupted, {"integrator": "light", "photons": done, "device": device,
                                      "threads": n_threads,
                                      "photons_per_second": round(done / max(seconds, 1e-9))},
                        r.tonemap)


def render_combined(scene: LoadedScene | str | dict, *, integrator: str = "both",
                    spp: int | None = None, photons: int | None = None,
                    size: tuple[int, int] | None = None, seed: int | None = None,
                    threads: int | None = None, device: str = "cpu",
                    time_budget: float | None = None, progress: bool = False,
                    overrides: dict | None = None) -> RenderResult:
    """Render with ``integrator`` "whitted", "light" or "both" (their sum, each path once)."""
    loaded = scene if isinstance(scene, LoadedScene) else load_scene(scene, overrides)
    if integrator == "whitted":
        return render(loaded, spp=spp, size=size, seed=seed, threads=threads, device=device,
                      time_budget=time_budget, progress=progress)
    half = None if time_budget is None else time_budget / 2
    if integrator == "light":
        return render_light(loaded, photons=photons, size=size, seed=seed, threads=threads,
                            device=device, time_budget=time_budget, progress=progress)
    # Whitted must not also pass light through glass to diffuse surfaces unrefracted: the
    # photons carry those paths now.
    if loaded.model.render.shadows_through_transparent:
        loaded = _with(loaded, shadows_through_transparent=False)
    back = render(loaded, spp=spp, size=size, seed=seed, threads=threads, device=device,
                  time_budget=half, progress=progress)
    fwd = render_light(loaded, photons=photons, size=size, seed=seed, threads=threads,
                       device=device, mode="caustics", time_budget=half, progress=progress)
    back.xyz = back.xyz + fwd.xyz
    back.seconds += fwd.seconds
    back.rays += fwd.rays
    back.interrupted = back.interrupted or fwd.interrupted
    back.extra.update(integrator="both", photons=fwd.extra["photons"])
    return back


def _with(loaded: LoadedScene, **render_fields) -> LoadedScene:
    model = loaded.model
    new = model.model_copy(update={"render": model.render.model_copy(update=render_fields)})
    return LoadedScene(new, loaded.source, loaded.base_dir)
