"""``spectral.render``: render what a scene says, with keyword overrides.

One function for every kind of render: the scene's integrator (Whitted, light tracing or
both), on local threads or on Dask, checkpointed, timed or interruptible; all of them build
a :class:`~spectral.render.plan.RenderPlan` and run it through the one loop of
:mod:`spectral.render.driver`.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

from spectral.errors import CheckpointError, ParameterError, UserError
from spectral.render.checkpoint import Checkpointer, read_checkpoint, scene_hash
from spectral.render.driver import Bars, Budget, StopSignal, drive
from spectral.render.executors import DaskExecutor, ThreadExecutor, make_job
from spectral.render.film import Progress
from spectral.render.plan import (INTEGRATORS, PHOTON_BATCH, TILE, auto_tile,
                                  default_photons, make_plan)
from spectral.render.result import RenderResult
from spectral.scene import LoadedScene, load_scene

MAX_SIDE = 16384


def _positive_int(name: str, value, low: int = 1, high: int | None = None) -> int:
    ok = isinstance(value, int) and not isinstance(value, bool) and value >= low
    if not ok or (high is not None and value > high):
        rng = f"an integer >= {low}" + (f" and <= {high}" if high is not None else "")
        raise ParameterError(name, value, rng)
    return int(value)


def _size(size) -> tuple[int, int]:
    try:
        w, h = size
    except (TypeError, ValueError):
        raise ParameterError("size", size, "a (width, height) pair") from None
    return (_positive_int("size", w, 1, MAX_SIDE), _positive_int("size", h, 1, MAX_SIDE))


def _settings(loaded: LoadedScene, integrator, spp, photons, size, seed) -> dict:
    """The effective settings: the arguments over the scene's ``[render]`` table."""
    r = loaded.model.render
    integ = r.integrator if integrator is None else integrator
    if integ not in INTEGRATORS:
        raise ParameterError("integrator", integ, f"one of {', '.join(INTEGRATORS)}")
    width, height = _size(size) if size is not None else (r.width, r.height)
    spp_ = r.spp if spp is None else _positive_int("spp", spp)
    seed_ = r.seed if seed is None else _positive_int("seed", seed, 0, 2 ** 63)
    if photons is not None:
        photons = _positive_int("photons", photons)
    photons_ = photons or r.photons or default_photons(width, height)
    return {"integrator": integ, "width": width, "height": height, "spp": spp_,
            "photons": photons_, "seed": seed_}


def _for_integrator(loaded: LoadedScene, integrator: str) -> LoadedScene:
    """With ``both`` the photons carry light through glass to diffuse surfaces, so Whitted
    must not also pass it there unrefracted (each path is counted once)."""
    r = loaded.model.render
    if integrator != "both" or not r.shadows_through_transparent:
        return loaded
    model = loaded.model.model_copy(update={"render": r.model_copy(
        update={"shadows_through_transparent": False})})
    return LoadedScene(model, loaded.source, loaded.base_dir)


def _start(checkpoint, resume: bool, make, device: str):
    """(plan, progress, seconds before, resumed) of a fresh or resumed render."""
    if resume and checkpoint is None:
        raise ParameterError("resume", resume, "used with a checkpoint path")
    if checkpoint is not None and resume:
        ck = read_checkpoint(checkpoint)
        plan = make(int(ck.header["tile"]))
        ck.check_plan(plan, device)
        return plan, ck.progress(plan), ck.seconds, True
    if checkpoint is not None and Path(checkpoint).exists():
        raise CheckpointError(f"{checkpoint}: a checkpoint already exists; resume it, or "
                              "remove it to start afresh")
    plan = make(None)
    return plan, Progress(plan), 0.0, False


def _executor(distributed, client, scheduler, workers, threads):
    if distributed or client is not None or scheduler is not None or workers is not None:
        if threads is not None:
            raise UserError("threads sizes a local render; a distributed one uses workers")
        if workers is not None:
            _positive_int("workers", workers)
        return DaskExecutor(client, scheduler, workers)
    if threads is not None:
        _positive_int("threads", threads)
    return ThreadExecutor(threads)


def render(scene, *, integrator: str | None = None, spp: int | None = None,
           photons: int | None = None, size: tuple[int, int] | None = None,
           seed: int | None = None, threads: int | None = None, device: str = "cpu",
           time_budget: float | None = None, progress: bool = False,
           tile: int | None = None, spp_per_pass: int | None = None,
           photon_batch: int = PHOTON_BATCH, checkpoint: str | Path | None = None,
           resume: bool = False, checkpoint_every: float = 5.0, distributed: bool = False,
           client=None, scheduler: str | None = None, workers: int | None = None,
           overrides: dict | None = None, stop: StopSignal | None = None,
           hook=None) -> RenderResult:
    """Render ``scene`` as its ``[render]`` table says, with keyword overrides.

    ``scene`` is a :class:`~spectral.scene.LoadedScene`, a TOML path, a built-in name or a
    dict (``overrides`` merged into it before validation).

    Parameters
    ----------
    integrator
        ``"whitted"`` (backward), ``"light"`` (forward) or ``"both"`` (their sum, each path
        counted once); default the scene's.
    spp, photons, size, seed
        Samples per pixel, photons (light tracing), (width, height), random seed; default
        the scene's. The image depends on these, never on ``threads``, ``tile``, ``device``
        placement or how the units were scheduled.
    threads, device
        Local worker threads (one per core by default) and the Warp device (``"cpu"``,
        ``"cuda:0"``).
    time_budget
        Wall-clock seconds: units predicted to end later are not started (the first step of
        each track always runs); each pixel stays an exact mean of its samples.
    progress
        Progress bars (tqdm, on stderr), counting samples and photons.
    tile, spp_per_pass, photon_batch
        How the work is cut: tile side (32 locally, about two tiles per worker on Dask),
        samples per pass (growing passes by default; part of the image), photons per unit.
    checkpoint, resume, checkpoint_every
        Write the films to ``checkpoint`` every ``checkpoint_every`` seconds and when the
        render ends; ``resume`` continues from it to the image an uninterrupted render gives.
    distributed, client, scheduler, workers
        Run the units as tasks on Dask: ``client``, a ``scheduler`` address, or a
        LocalCluster of ``workers`` processes (``distributed=True`` alone starts one).
    stop, hook
        A :class:`~spectral.render.driver.StopSignal` to stop the render from another thread
        (SIGINT and SIGTERM stop it too); ``hook(unit)`` runs before each unit (tests).

    Returns
    -------
    RenderResult
        ``interrupted`` and ``signal`` say whether (and how) the render was stopped early.
    """
    loaded = scene if isinstance(scene, LoadedScene) else load_scene(scene, overrides)
    s = _settings(loaded, integrator, spp, photons, size, seed)
    loaded = _for_integrator(loaded, s["integrator"])
    _check_options(tile, spp_per_pass, photon_batch, time_budget, checkpoint_every)
    t0 = time.perf_counter()
    executor = _executor(distributed, client, scheduler, workers, threads)
    try:
        plan, prog, before, resumed = _start(checkpoint, resume, _planner(
            loaded, s, tile, spp_per_pass, photon_batch, executor), device)
        ckp = Checkpointer(Path(checkpoint) if checkpoint is not None else None,
                           checkpoint_every, device, loaded.model.scene.name or loaded.source,
                           before, t0, t0)
        outcome = None
        if not prog.complete:
            executor.start(make_job(loaded, plan, device, hook))
            outcome = _drive(plan, prog, executor, ckp, time_budget, progress, stop)
    finally:
        executor.close()
    extra = {"integrator": plan.integrator, "device": device,
             "triangles": outcome.triangles if outcome else 0,
             ("workers" if executor.distributed else "threads"): executor.workers}
    if executor.distributed:
        extra.update(distributed=True, scheduler=executor.scheduler, tile=plan.tile,
                     units=plan.units)
    if checkpoint is not None:
        extra.update(checkpoint=str(checkpoint), resumed=resumed)
    return assemble(loaded, plan, prog, ckp.elapsed(), outcome, extra)


def _check_options(tile, spp_per_pass, photon_batch, time_budget, checkpoint_every) -> None:
    for name, v in (("spp_per_pass", spp_per_pass), ("photon_batch", photon_batch),
                    ("tile", tile)):
        if v is not None:
            _positive_int(name, v)
    if time_budget is not None and not (math.isfinite(time_budget) and time_budget > 0):
        raise ParameterError("time_budget", time_budget, "a number of seconds > 0")
    if not (math.isfinite(checkpoint_every) and checkpoint_every >= 0):
        raise ParameterError("checkpoint_every", checkpoint_every, "a number of seconds >= 0")


def _planner(loaded: LoadedScene, s: dict, tile, spp_per_pass, photon_batch, executor):
    """A function of the tile size (a checkpoint's, or None) that makes the render's plan."""
    default_tile = (auto_tile(s["width"], s["height"], executor.workers)
                    if executor.distributed else TILE)
    digest = scene_hash(loaded)

    def make(saved_tile):
        return make_plan(s["width"], s["height"], integrator=s["integrator"], spp=s["spp"],
                         photons=s["photons"], seed=s["seed"],
                         tile=saved_tile or tile or default_tile, scene_hash=digest,
                         spp_per_pass=spp_per_pass, photon_batch=photon_batch)

    return make


def _drive(plan, prog: Progress, executor, ckp: Checkpointer, time_budget, progress: bool,
           stop: StopSignal | None):
    bars = Bars(plan, prog, progress, ckp.scene_name)
    try:
        with stop or StopSignal() as sig:
            return drive(prog, executor, budget=Budget(time_budget, plan, executor.workers),
                         bars=bars, checkpointer=ckp, stop=sig)
    finally:
        bars.close()


def assemble(loaded: LoadedScene, plan, prog: Progress, seconds: float, outcome,
             extra: dict) -> RenderResult:
    """The result of a plan's films: a camera track's mean plus a photon track's image."""
    xyz = samples = None
    for t, film in zip(plan.tracks, prog.films):
        if t.photons:
            img = film.photon_image(t.total)
            done = int(film.count.max()) if film.count.size else 0
            extra.update(photons=done, photons_per_second=round(done / max(seconds, 1e-9)))
            xyz = img if xyz is None else xyz + img
        else:
            xyz = film.mean(in_place=True)
        if samples is None:
            samples = film.count.copy()
    r = loaded.model.render
    return RenderResult(xyz, samples, seconds, sum(f.rays for f in prog.films),
                        loaded.model.scene.name or loaded.source, plan.seed,
                        r.exposure_stops, bool(outcome and outcome.interrupted), extra,
                        r.tonemap, outcome.signal if outcome else None)
