"""``spectral.render``: render what a scene says, with keyword overrides.

One function for every kind of render: the scene's integrator (:mod:`spectral.integrators`),
on local threads or on Dask, checkpointed, timed or interruptible; all of them are one
:class:`~spectral.render.frame.Frame` (a :class:`~spectral.render.plan.RenderPlan` and its
films) run through the one loop of :mod:`spectral.render.driver`, as every frame of an
animation is.
"""

from __future__ import annotations

import time
from pathlib import Path

from spectral import limits
from spectral.errors import UserError
from spectral.render import frame as F
from spectral.render.driver import StopSignal
from spectral.render.executors import DaskExecutor, ThreadExecutor
from spectral.render.plan import PHOTON_BATCH
from spectral.render.preflight import check_options
from spectral.render.result import RenderResult
from spectral.scene import LoadedScene, load_scene


def make_executor(distributed, client, scheduler, workers, threads):
    """A Dask executor when any of the Dask arguments is given, else a thread pool."""
    if distributed or client is not None or scheduler is not None or workers is not None:
        if threads is not None:
            raise UserError("threads sizes a local render; a distributed one uses workers")
        if workers is not None:
            limits.integer("workers", workers)
        return DaskExecutor(client, scheduler, workers)
    if threads is not None:
        limits.integer("threads", threads)
    return ThreadExecutor(threads)


def close(executor, outcome) -> None:
    """Close the executor; after a second signal, without waiting for the units running
    (their threads end on their own; the command line exits without joining them)."""
    executor.close(wait=outcome is None or not outcome.abandoned)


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
        A name of :data:`spectral.integrators.INTEGRATORS`, where each is declared with its
        tracks and its line of docs: ``"whitted"`` (backward), ``"light"`` (forward),
        ``"both"`` (their sum, each path counted once), ``"path"`` (path tracing),
        ``"path+light"`` (path tracing plus the light tracer's caustics of point, spot and
        beam lights) or ``"sppm"`` (progressive photon mapping, Knaus and Zwicker 2011:
        ``spp`` passes of ``photons`` photons each); default the scene's.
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

    Every argument is checked before any work, with the command line's rules
    (:mod:`spectral.render.preflight`); a size whose films the machine's memory cannot hold
    is refused up front, and so is a Whitted tree deeper than its branch stack holds. Errors are
    :class:`~spectral.errors.ParameterError` (a :class:`~spectral.errors.UserError`)
    naming the parameter.

    Returns
    -------
    RenderResult
        ``interrupted`` and ``signal`` say whether (and how) the render was stopped early.
    """
    loaded = scene if isinstance(scene, LoadedScene) else load_scene(scene, overrides)
    options = F.Options(integrator, spp, photons, size, seed, device, tile, spp_per_pass,
                        photon_batch, checkpoint_every, progress, hook)
    frame = F.prepare(loaded, options)
    check_options(tile, spp_per_pass, photon_batch, time_budget, checkpoint_every)
    if exposure is not None:
        exposure = limits.exposure("exposure", exposure)
    t0 = time.perf_counter()
    executor = make_executor(distributed, client, scheduler, workers, threads)
    outcome = None
    try:
        F.check_on(frame, executor)
        F.start(frame, executor, checkpoint, resume, t0=t0)
        outcome = F.run(frame, executor, stop or StopSignal(), time_budget)
    finally:
        close(executor, outcome)
    res = F.result(frame, outcome, executor)
    if exposure is not None:
        res.exposure_stops = exposure
    return res
