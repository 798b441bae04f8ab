"""One image's render, from its checked settings to its result: what a still is, and what
each frame of an animation is.

:func:`prepare` checks a scene against the options (:mod:`spectral.render.preflight`)
without touching an executor; :func:`start` plans it on one (its tile size, its checkpoint
to resume or to refuse); :func:`run` drives its units on that executor through THE loop
(:func:`spectral.render.driver.drive`) under a :class:`~spectral.render.driver.StopSignal`
and a time budget that the caller may share across frames; :func:`result` assembles the
films. A still is these four steps once; an animation runs them per frame on one executor
under one signal and one budget (:mod:`spectral.render.animation`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from spectral.errors import CheckpointError, ParameterError
from spectral.render.checkpoint import Checkpointer, read_checkpoint, scene_hash
from spectral.render.driver import Bars, Budget, Outcome, StopSignal, drive
from spectral.render.executors import make_job
from spectral.render.film import Progress
from spectral.render.plan import PHOTON_BATCH, RenderPlan, auto_tile, local_tile, make_plan
from spectral.render.preflight import (check_branch_stack, check_size, for_integrator,
                                       settings)
from spectral.render.result import RenderResult
from spectral.scene import LoadedScene


@dataclass(frozen=True)
class Options:
    """What a render was asked for, beyond its scene (None: the scene's)."""

    integrator: str | None = None
    spp: int | None = None
    photons: int | None = None
    size: tuple[int, int] | None = None
    seed: int | None = None
    device: str = "cpu"
    tile: int | None = None
    spp_per_pass: int | None = None
    photon_batch: int = PHOTON_BATCH
    checkpoint_every: float = 5.0
    progress: bool = False
    hook: object = None


@dataclass
class Frame:
    """A checked render of one scene; after :func:`start`, its plan and its films."""

    loaded: LoadedScene
    settings: dict
    options: Options
    label: str = ""                   # how progress bars name it
    plan: RenderPlan | None = None
    progress: Progress | None = None
    checkpointer: Checkpointer | None = None
    resumed: bool = False
    t0: float = 0.0                   # when its clock started (:func:`start`)

    @property
    def started(self) -> bool:
        """Whether any of its work has been merged (this run's or a checkpoint's)."""
        return self.progress is not None and self.progress.units_done > 0


def prepare(loaded: LoadedScene, options: Options, label: str = "") -> Frame:
    """Check ``loaded`` against ``options``: settings, integrator, branch stack."""
    s = settings(loaded, options.integrator, options.spp, options.photons, options.size,
                 options.seed)
    loaded = for_integrator(loaded, s["integrator"])
    check_branch_stack(loaded, s["integrator"])
    return Frame(loaded, s, options, label or loaded.model.scene.name or loaded.source)


def check_on(frame: Frame, executor) -> None:
    """The checks that need the executor: units and memory for its workers."""
    o = frame.options
    check_size(frame.settings, o.tile, o.spp_per_pass, o.photon_batch, executor,
               frame.loaded.source)


def start(frame: Frame, executor, checkpoint=None, resume: bool = False,
          missing_ok: bool = False, t0: float | None = None) -> Frame:
    """Plan ``frame`` for ``executor``: fresh, or resumed from ``checkpoint`` (an existing
    one is refused unless ``resume``; with ``missing_ok`` a missing one starts afresh). Its
    seconds count from ``t0`` (default now)."""
    s, o = frame.settings, frame.options
    frame.t0 = time.perf_counter() if t0 is None else t0
    default_tile = (auto_tile if executor.distributed else local_tile)(
        s["width"], s["height"], executor.workers)
    digest = scene_hash(frame.loaded)

    def make(saved_tile):
        return make_plan(s["width"], s["height"], integrator=s["integrator"], spp=s["spp"],
                         photons=s["photons"], seed=s["seed"],
                         tile=saved_tile or o.tile or default_tile, scene_hash=digest,
                         spp_per_pass=o.spp_per_pass, photon_batch=o.photon_batch)

    if resume and checkpoint is None:
        raise ParameterError("resume", resume, "used with a checkpoint path")
    before = 0.0
    if checkpoint is not None and resume and (Path(checkpoint).exists() or not missing_ok):
        ck = read_checkpoint(checkpoint)
        frame.plan = make(int(ck.header["tile"]))
        ck.check_plan(frame.plan, o.device)
        frame.progress, before, frame.resumed = ck.progress(frame.plan), ck.seconds, True
    else:
        refuse_existing(checkpoint, resume)
        frame.plan = make(None)
        frame.progress = Progress(frame.plan)
    frame.checkpointer = Checkpointer(Path(checkpoint) if checkpoint is not None else None,
                                      o.checkpoint_every, o.device,
                                      frame.loaded.model.scene.name or frame.loaded.source,
                                      before, frame.t0, frame.t0)
    return frame


def refuse_existing(checkpoint, resume: bool) -> None:
    """A fresh render must not overwrite another render's checkpoint."""
    if checkpoint is not None and not resume and Path(checkpoint).exists():
        raise CheckpointError(f"{checkpoint}: a checkpoint already exists; resume it, or "
                              "remove it to start afresh")


def run(frame: Frame, executor, stop: StopSignal, time_budget: float | None = None
        ) -> Outcome | None:
    """Drive the units ``frame`` still lacks on ``executor``; None when none are left."""
    if frame.progress.complete:
        return None
    executor.start(make_job(frame.loaded, frame.plan, frame.options.device,
                            frame.options.hook))
    bars = Bars(frame.plan, frame.progress, frame.options.progress, frame.label)
    try:
        with stop:
            return drive(frame.progress, executor, bars=bars, stop=stop,
                         budget=Budget(time_budget, frame.plan, executor.workers),
                         checkpointer=frame.checkpointer)
    finally:
        bars.close()


def result(frame: Frame, outcome: Outcome | None, executor) -> RenderResult:
    """The frame's result, with what ran it in its metadata."""
    plan, o = frame.plan, frame.options
    extra = {"integrator": plan.integrator, "device": o.device,
             "triangles": outcome.triangles if outcome else 0,
             ("workers" if executor.distributed else "threads"): executor.workers}
    if executor.distributed:
        extra.update(distributed=True, scheduler=executor.scheduler, tile=plan.tile,
                     units=plan.units)
    ckp = frame.checkpointer
    if ckp.path is not None:
        extra.update(checkpoint=str(ckp.path), resumed=frame.resumed,
                     checkpoint_current=ckp.current)
    return assemble(frame.loaded, plan, frame.progress, ckp.elapsed(), outcome, extra)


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
