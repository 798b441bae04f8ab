"""``spectral.render``: render what a scene says, with keyword overrides.

One function for every kind of render: the scene's integrator (Whitted, light tracing, both,
path tracing, or path tracing with light tracing's caustics), on local threads or on Dask, checkpointed, timed or interruptible; all of them build
a :class:`~spectral.render.plan.RenderPlan` and run it through the one loop of
:mod:`spectral.render.driver`.
"""

from __future__ import annotations

import time
from pathlib import Path

from spectral import limits
from spectral.errors import CheckpointError, ParameterError, UserError
from spectral.render.checkpoint import Checkpointer, read_checkpoint, scene_hash
from spectral.render.driver import Bars, Budget, StopSignal, drive
from spectral.render.executors import DaskExecutor, ThreadExecutor, make_job
from spectral.render.film import Progress
from spectral.render.plan import (CAMERA_TRACK, INTEGRATORS, PHOTON_BATCH, PHOTON_MODE, TILE,
                                  auto_tile, default_photons, local_tile, make_plan, passes)
from spectral.render.result import RenderResult
from spectral.scene import LoadedScene, load_scene

MAX_SIDE = 16384
MAX_UNITS = 10_000_000   # units of work a plan may hold (each costs a few hundred bytes)
_positive_int = limits.integer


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
    spp_ = r.spp if spp is None else _positive_int("spp", spp, 1, limits.INT32_LIMIT - 1)
    seed_ = r.seed if seed is None else _positive_int("seed", seed, 0, 2 ** 63)
    if photons is not None:
        photons = _positive_int("photons", photons, 1, limits.INT32_LIMIT - 1)
    photons_ = photons or r.photons or default_photons(width, height)
    if integ in PHOTON_MODE and photons_ >= limits.INT32_LIMIT:
        # the scene's or the default (8 per pixel): the kernels count photons in 32 bits
        raise ParameterError("photons", photons_, f"< 2**31 = {limits.INT32_LIMIT} (the "
                             "default is 8 per pixel: give photons for so large an image)")
    if integ == "sppm" and photons_ * spp_ >= limits.INT32_LIMIT:
        # each pass traces photons [pass·photons, (pass + 1)·photons) of one 32-bit count
        raise ParameterError("photons", photons_, f"< 2**31 / spp = "
                             f"{limits.INT32_LIMIT // spp_} photons per pass at {spp_} passes")
    return {"integrator": integ, "width": width, "height": height, "spp": spp_,
            "photons": photons_, "seed": seed_, "size_given": size is not None}


def _check_size(s: dict, tile, spp_per_pass, photon_batch, executor, source: str) -> None:
    """Refuse, before allocating, a plan of absurdly many units or films the machine cannot
    hold: per track 32 bytes a pixel (float64 XYZ sums, int64 counts), the result's 32, and
    for a photon track a float32 film per worker buffer and per unit in flight."""
    w, h = s["width"], s["height"]
    whitted, light = s["integrator"] in CAMERA_TRACK, s["integrator"] in PHOTON_MODE
    side = tile or TILE     # the smallest default tile: an upper bound on the units
    units = s["spp"] if s["integrator"] == "sppm" else 0
    if whitted:
        steps = -(-s["spp"] // spp_per_pass) if spp_per_pass else len(passes(s["spp"]))
        units += -(-w // side) * -(-h // side) * steps
    if light:
        batches = -(-s["photons"] // photon_batch)
        units += batches
        if batches > MAX_UNITS:
            raise ParameterError("photon_batch", photon_batch, f">= {s['photons'] // MAX_UNITS + 1}"
                                 f" for {s['photons']} photons (at most {MAX_UNITS:,} batches)")
    if units > MAX_UNITS:
        raise ParameterError("spp_per_pass", spp_per_pass, f"larger: {units:,} units of work "
                             f"(at most {MAX_UNITS:,})")
    tracks = int(whitted) + int(light) + int(s["integrator"] == "sppm")
    photon_films = (executor.workers + executor.window) * 12 if light else 0
    if s["integrator"] == "sppm":   # visible points and films, per worker and unit in flight
        photon_films = (executor.workers + executor.window) * 160
    need = w * h * (32 * tracks + 32 + photon_films) + units * 320
    what = f"a {w}x{h} render ({s['integrator']})"
    try:
        limits.check_memory(need, "size", (w, h), what)
    except limits.MemoryLimitError as exc:
        if s["size_given"]:
            raise
        raise UserError(str(exc).replace("size ", "", 1), source=source,
                        field="render.width/height") from None


def _for_integrator(loaded: LoadedScene, integrator: str) -> LoadedScene:
    """With ``both`` the photons carry light through glass to diffuse surfaces, so Whitted
    must not also pass it there unrefracted (each path is counted once); a path tracer
    refracts that light itself. Path tracing follows unpolarised light only."""
    r = loaded.model.render
    if (CAMERA_TRACK.get(integrator) == "path" or integrator == "sppm") and r.polarisation:
        raise UserError(f"integrator {integrator} traces unpolarised light: set "
                        "render.polarisation = false, or use whitted, light or both",
                        source=loaded.source, field="render.polarisation")
    if integrator in ("whitted", "light") or not r.shadows_through_transparent:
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
           hook=None, exposure: float | str | None = None) -> RenderResult:
    """Render ``scene`` as its ``[render]`` table says, with keyword overrides.

    ``scene`` is a :class:`~spectral.scene.LoadedScene`, a TOML path, a built-in name or a
    dict (``overrides`` merged into it before validation).

    Parameters
    ----------
    integrator
        ``"whitted"`` (backward), ``"light"`` (forward), ``"both"`` (their sum, each path
        counted once), ``"path"`` (path tracing: light bounces between diffuse surfaces and
        through glass) or ``"path+light"`` (path tracing plus the light tracer's caustics of
        point, spot and beam lights, each path counted once) or ``"sppm"`` (progressive photon
        mapping, Knaus and Zwicker 2011: also the caustics seen in mirrors and through
        glass; ``spp`` passes of ``photons`` photons each); default the scene's.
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
        (SIGINT and SIGTERM stop it too; a second signal stops waiting for the units
        running); ``hook(unit)`` runs before each unit (tests).
    exposure
        Stops of exposure for the displayed image (PNG), or ``"auto"``
        (:func:`spectral.physics.display.auto_exposure`); default the scene's. The film and
        the linear outputs do not depend on it.

    Every argument is checked before any work, with the command line's rules; a size whose
    films the machine's memory cannot hold is refused up front. Errors are
    :class:`~spectral.errors.ParameterError` (a :class:`~spectral.errors.UserError`)
    naming the parameter.

    Returns
    -------
    RenderResult
        ``interrupted`` and ``signal`` say whether (and how) the render was stopped early.
    """
    loaded = scene if isinstance(scene, LoadedScene) else load_scene(scene, overrides)
    s = _settings(loaded, integrator, spp, photons, size, seed)
    loaded = _for_integrator(loaded, s["integrator"])
    _check_options(tile, spp_per_pass, photon_batch, time_budget, checkpoint_every)
    if exposure is not None:
        exposure = limits.exposure("exposure", exposure)
    t0 = time.perf_counter()
    executor = _executor(distributed, client, scheduler, workers, threads)
    outcome = None
    try:
        _check_size(s, tile, spp_per_pass, photon_batch, executor, loaded.source)
        plan, prog, before, resumed = _start(checkpoint, resume, _planner(
            loaded, s, tile, spp_per_pass, photon_batch, executor), device)
        ckp = Checkpointer(Path(checkpoint) if checkpoint is not None else None,
                           checkpoint_every, device, loaded.model.scene.name or loaded.source,
                           before, t0, t0)
        if not prog.complete:
            executor.start(make_job(loaded, plan, device, hook))
            outcome = _drive(plan, prog, executor, ckp, time_budget, progress, stop)
    finally:
        _close(executor, outcome)
    extra = {"integrator": plan.integrator, "device": device,
             "triangles": outcome.triangles if outcome else 0,
             ("workers" if executor.distributed else "threads"): executor.workers}
    if executor.distributed:
        extra.update(distributed=True, scheduler=executor.scheduler, tile=plan.tile,
                     units=plan.units)
    if checkpoint is not None:
        extra.update(checkpoint=str(checkpoint), resumed=resumed,
                     checkpoint_current=ckp.current)
    res = assemble(loaded, plan, prog, ckp.elapsed(), outcome, extra)
    if exposure is not None:
        res.exposure_stops = exposure
    return res


def _close(executor, outcome) -> None:
    """Close the executor; after a second signal, without waiting for the units running
    (their threads end on their own; the command line exits without joining them)."""
    executor.close(wait=outcome is None or not outcome.abandoned)


def _check_options(tile, spp_per_pass, photon_batch, time_budget, checkpoint_every) -> None:
    for name, v in (("spp_per_pass", spp_per_pass), ("photon_batch", photon_batch),
                    ("tile", tile)):
        if v is not None:
            _positive_int(name, v)
    if time_budget is not None:
        limits.number("time_budget", time_budget, low=0, low_open=True,
                      what="a number of seconds")
    limits.number("checkpoint_every", checkpoint_every, low=0, what="a number of seconds")


def _planner(loaded: LoadedScene, s: dict, tile, spp_per_pass, photon_batch, executor):
    """A function of the tile size (a checkpoint's, or None) that makes the render's plan."""
    default_tile = (auto_tile if executor.distributed else local_tile)(
        s["width"], s["height"], executor.workers)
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
                        r.tonemap, outcome.signal if outcome else None,
                        abandoned=bool(outcome and outcome.abandoned))
