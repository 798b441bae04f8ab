"""Renders on Dask distributed: work units as tasks, merged exactly, checkpointed.

A render is cut into work units, (tile, pass), as the local renderer cuts it
(:mod:`spectral.render_trace`). Each unit is one Dask task; its result depends only on (scene,
seed, tile, sample range), so it can run on any worker, and again after a worker died. Results
stream back as they finish (``as_completed``), as float32 XYZ sums that came out of the kernel
(widened to float64 on the client, exactly) with their sample counts, and are merged into a
float64 film in a fixed order: per tile, in pass order, holding any unit that arrives early
(:class:`spectral.checkpoint.Progress`). Every pixel therefore sees the same float64 additions
as in the local threaded render, so **the distributed image equals the local image of the same
seed bit for bit** (tested), whatever the number of workers, the arrival order or the tile
size (tiles are bigger here by default, to keep the per-task overhead small).

Workers keep what is expensive: each worker process loads the kernel module once (Warp's disk
cache makes that a load, not a compile) and keeps the packed scene in a small per-process
cache keyed by a hash of the scene, size, samples, seed, tile size and device; later units of
the same render reuse it.

Without a scheduler address a :class:`distributed.LocalCluster` of worker processes (one
thread each: one Warp CPU launch runs on one core) is started on this machine, so the same
command works on a laptop and on a cluster. On a real cluster the workers need this package
installed and the scene's mesh and texture files at the same paths.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import re
import threading
import time
import uuid
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from spectral.errors import UserError
from spectral.scene import LoadedScene, load_scene

TILE_RANGE = (64, 512)  # tile sides the automatic choice stays within (pixels)
_CACHE_SIZE = 2      # packed scenes kept per worker process (the current render and one more)


class ClusterError(UserError):
    """The cluster could not be reached, or it gave up on a work unit."""


def require_distributed():
    """Import :mod:`distributed`, or say in one line how to install it."""
    try:
        import distributed
    except ModuleNotFoundError:
        raise UserError("--distributed needs Dask: pip install 'spectral-tracer[distributed]' "
                        "(or pip install 'dask[distributed]')") from None
    return distributed


# --------------------------------------------------------------------------- the job

@dataclass(frozen=True)
class Job:
    """Everything a worker needs to build a :class:`TileRenderer`; small, sent with each task.

    ``hook`` (optional, picklable) is called on the worker as ``hook(tile, pass_index)``
    before each unit: a place for fault injection in tests, nothing else.
    """

    key: str
    model: object          # the validated spectral.scene.Scene
    source: str
    base_dir: str
    width: int
    height: int
    spp: int
    seed: int
    tile: int
    device: str = "cpu"
    hook: Callable[[int, int], None] | None = None

    @property
    def loaded(self) -> LoadedScene:
        return LoadedScene(self.model, self.source, Path(self.base_dir))


def make_job(loaded: LoadedScene, plan, device: str = "cpu", hook=None) -> Job:
    # The parts, not the LoadedScene: its attribute forwarding recurses when unpickled.
    # The base directory is made absolute so that relative mesh and texture paths resolve
    # the same on a worker whose working directory differs.
    ident = json.dumps([plan.scene_hash, plan.width, plan.height, plan.spp, plan.seed,
                        plan.tile, device])
    key = hashlib.sha256(ident.encode()).hexdigest()
    return Job(key, loaded.model, loaded.source, str(Path(loaded.base_dir).resolve()),
               plan.width, plan.height, plan.spp, plan.seed, plan.tile, device,
               hook)


_cache: OrderedDict = OrderedDict()
_cache_lock = threading.Lock()


def worker_renderer(job: Job):
    """This process's :class:`TileRenderer` for ``job``, built (kernels loaded, scene packed)
    on first use and kept for the units that follow."""
    from spectral.render_trace import TileRenderer

    with _cache_lock:
        entry = _cache.get(job.key)
        if entry is None:
            tr = TileRenderer(job.loaded, size=(job.width, job.height), spp=job.spp,
                              seed=job.seed, device=job.device, tile=job.tile)
            # A worker with several threads may run two passes of one tile at once; the
            # renderer's per-tile device buffers must not be shared by them.
            entry = (tr, [threading.Lock() for _ in tr.tiles])
            _cache[job.key] = entry
            while len(_cache) > _CACHE_SIZE:
                _cache.popitem(last=False)
        else:
            _cache.move_to_end(job.key)
    return entry


def run_unit(job: Job, k: int, p: int, s0: int, s1: int):
    """One work unit on a worker: XYZ sums of samples [s0, s1) over tile k.

    Returns ``(k, p, xyz float32 (th, tw, 3), rays, triangles)``. The kernel writes float32,
    so sending float32 halves the traffic and widens back to the same float64 on the client.
    """
    if job.hook is not None:
        job.hook(k, p)
    tr, locks = worker_renderer(job)
    with locks[k]:
        xyz, rays = tr.run(k, s0, s1)
    return k, p, xyz.astype(np.float32), rays, tr.packed.n_triangles


def warm(job: Job) -> float:
    """Build this worker's renderer for ``job`` (for ``client.run``); seconds it took."""
    t = time.perf_counter()
    worker_renderer(job)
    return time.perf_counter() - t


# --------------------------------------------------------------------------- the cluster

_ADDRESS = re.compile(r"^[a-z][a-z0-9+]*://[^\s/]+:\d+/?$")


def connect(scheduler: str | None = None, workers: int | None = None, *,
            timeout: float = 10.0, device: str | None = "cpu"):
    """A Dask client: to ``scheduler`` (``tcp://HOST:PORT``), or to a new LocalCluster.

    Before a LocalCluster starts, the kernel module is loaded here once for ``device``
    (``None``: skip): its workers share this machine's Warp kernel cache, and on a cold
    cache one compile here beats every worker compiling the same module at once.

    Returns
    -------
    (client, cluster)
        ``cluster`` is the LocalCluster started here (the caller closes it), or ``None``.
    """
    distributed = require_distributed()
    if scheduler is not None:
        if workers is not None:
            raise UserError("--workers sizes a LocalCluster; with --scheduler the cluster "
                            "has its own workers")
        if not _ADDRESS.match(scheduler):
            raise UserError(f"--scheduler {scheduler}: expected an address like "
                            "tcp://HOST:PORT")
        try:
            return distributed.Client(scheduler, timeout=f"{timeout}s"), None
        except (OSError, TimeoutError) as exc:
            raise ClusterError(f"--scheduler {scheduler}: cannot connect "
                               f"({type(exc).__name__}: {exc})") from None
    from spectral.render_trace import _check_device, default_threads

    if device is not None:
        from spectral._warp import wp  # noqa: I001  (quiet initialisation first)
        from kernels.whitted import render_whitted

        _check_device(device)  # the LocalCluster's workers see this machine's devices
        wp.load_module(render_whitted.module, device=device)
    n = workers or default_threads()
    # One thread per worker: a Warp CPU launch uses one core, and processes sidestep the GIL
    # between launches (unpacking, merging) that threads would share.
    cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=logging.ERROR)
    return distributed.Client(cluster), cluster


def _bar(total: int, enabled: bool, name: str):
    from spectral.render_trace import _NoBar

    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc=f"render {name} (dask)", unit="unit", leave=False)


def auto_tile(width: int, height: int, threads: int) -> int:
    """A tile side giving about two tiles per worker thread, 64-512 px, a multiple of 16.

    Each (tile, pass) unit is one task, and Dask spends scheduler and client time on every
    task, on the same cores as the workers on a LocalCluster: on 2 cores, 512x512 at 64 spp
    on 2 workers ran at 0.63-0.69x the local threaded speed in 128 px tiles (288 tasks) and
    at 0.95-0.99x in 256 px tiles (72 tasks). Two tiles per thread still balance the load,
    since units of the next pass start while the last tiles of a pass finish.
    """
    side = math.sqrt(width * height / max(1, 2 * threads))
    side = int(math.ceil(side / 16.0)) * 16
    return max(TILE_RANGE[0], min(TILE_RANGE[1], side))


def _total_threads(client) -> int:
    try:
        return max(1, sum(client.nthreads().values()))
    except Exception:  # noqa: BLE001 - a scheduler that does not answer yet
        return 1


# --------------------------------------------------------------------------- rendering

def render_distributed(scene: LoadedScene | str | dict, *, client=None,
                       scheduler: str | None = None, workers: int | None = None,
                       spp: int | None = None, size: tuple[int, int] | None = None,
                       seed: int | None = None, device: str = "cpu", tile: int | None = None,
                       spp_per_pass: int | None = None, time_budget: float | None = None,
                       progress: bool = False, overrides: dict | None = None,
                       checkpoint: str | Path | None = None, resume: bool = False,
                       checkpoint_every: float = 5.0, window: int | None = None,
                       hook: Callable[[int, int], None] | None = None):
    """Render ``scene`` with its work units as tasks on Dask distributed.

    Parameters
    ----------
    scene
        A :class:`LoadedScene`, a TOML path, a built-in name or a dict.
    client
        An existing :class:`distributed.Client`; otherwise one is made from ``scheduler``
        (``tcp://HOST:PORT``) or, without it, a LocalCluster of ``workers`` processes
        (one per core by default) is started and closed again.
    spp, size, seed, device, spp_per_pass
        As for :func:`spectral.render_trace.render`; ``device`` is what each worker renders
        on (``"cuda:0"`` for a worker with a GPU).
    tile
        Tile side in pixels; by default about two tiles per worker thread
        (:func:`auto_tile`). The image does not depend on it.
    time_budget
        Seconds; stop once it runs out, keeping every unit merged so far (tiles may then
        differ by a pass; each pixel stays an exact mean of its samples).
    checkpoint, resume, checkpoint_every
        As for :func:`spectral.render_trace.render`. A checkpoint of a local render can be
        resumed here and the other way round: both write the same format.
    window
        Units in flight at once (default four per worker thread, at least 16): enough to
        keep workers busy, few enough that early arrivals held for the ordered merge stay
        small and that a lost worker takes few units with it.
    hook
        Called on the worker before each unit (tests use it to kill a worker).

    Returns
    -------
    RenderResult
        Bit-identical to the local ``render`` of the same scene and seed.
    """
    from spectral.checkpoint import Checkpointer, open_or_start, plan_render
    from spectral.render_trace import default_threads

    distributed = require_distributed()
    loaded = scene if isinstance(scene, LoadedScene) else load_scene(scene, overrides)
    t0 = time.perf_counter()
    r = loaded.model.render
    width, height = size or (r.width, r.height)
    own = client is None
    cluster = None
    if own and scheduler is not None:
        client, cluster = connect(scheduler, workers, device=device)
    # Threads of the cluster to be: a LocalCluster's is known before it starts, so that a
    # refused checkpoint starts nothing.
    n_threads = (_total_threads(client) if client is not None
                 else workers or default_threads())
    try:
        plan, prog, before, resumed = open_or_start(
            checkpoint, resume,
            lambda t: plan_render(loaded, size=size, spp=spp, seed=seed,
                                  tile=t or tile or auto_tile(width, height, n_threads),
                                  spp_per_pass=spp_per_pass), device)
        if prog.complete:  # a finished checkpoint: nothing to run, no cluster to start
            if own and client is not None:
                client.close()
            return film_result(loaded, prog.film, before, plan.seed, False,
                               {"device": device, "distributed": True, "tile": plan.tile,
                                "units": plan.units, "checkpoint": str(checkpoint),
                                "resumed": resumed})
        if client is None:
            client, cluster = connect(None, workers, device=device)
    except BaseException:
        if own and client is not None:
            client.close()
        raise
    name = loaded.model.scene.name or loaded.source
    ckp = Checkpointer(Path(checkpoint) if checkpoint is not None else None,
                       checkpoint_every, device, name, before, t0, t0)
    job = make_job(loaded, plan, device, hook)
    nonce = uuid.uuid4().hex[:8]
    n_threads = _total_threads(client)
    in_flight = window or max(16, 4 * n_threads)
    todo = iter(prog.remaining())
    live: dict = {}
    triangles = 0
    interrupted = False
    bar = _bar(plan.units, progress, name)
    bar.update(prog.units_done)
    ac = distributed.as_completed()

    def top_up():
        while len(live) < in_flight:
            u = next(todo, None)
            if u is None:
                return
            p, k = u
            s0, s1 = plan.passes[p]
            f = client.submit(run_unit, job, k, p, s0, s1, pure=False,
                              key=f"spectral-unit-{job.key[:10]}-{nonce}-p{p}-t{k}")
            live[f.key] = (f, k, p)
            ac.add(f)

    try:
        top_up()
        for fut in ac:
            try:
                k, p, xyz, rays, triangles = fut.result()
            except distributed.KilledWorker:
                _, k, p = live[fut.key]
                kept = f"; they are kept in {checkpoint}" if checkpoint else ""
                raise ClusterError(f"work unit (tile {k}, pass {p}) lost its worker too often "
                                   "(distributed.scheduler.allowed-failures); "
                                   f"{prog.units_done} of {plan.units} units were merged"
                                   f"{kept}") from None
            live.pop(fut.key, None)
            fut.release()
            bar.update(prog.offer(k, p, xyz, rays))
            ckp.maybe(prog)
            if time_budget is not None and time.perf_counter() - t0 >= time_budget:
                break
            top_up()
    except KeyboardInterrupt:
        interrupted = True  # keep what is merged; the units in flight are dropped
    finally:
        bar.close()
        if live:
            try:
                client.cancel([f for f, _, _ in live.values()])
            except Exception:  # noqa: BLE001 - the cluster may already be gone
                pass
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
    ckp.maybe(prog, force=True)
    seconds = ckp.elapsed()
    extra = {"device": device, "triangles": triangles, "distributed": True,
             "workers": n_threads,
             "scheduler": scheduler or ("LocalCluster" if own else "client"),
             "tile": plan.tile, "units": plan.units,
             "checkpoint": str(checkpoint) if checkpoint else None, "resumed": resumed}
    return film_result(loaded, prog.film, seconds, plan.seed, interrupted, extra)


def film_result(loaded: LoadedScene, film, seconds: float, seed: int, interrupted: bool,
                extra: dict):
    """A :class:`RenderResult` of a film merged here (no local :class:`TileRenderer`),
    carrying the scene's display settings as ``TileRenderer.result`` does."""
    from dataclasses import fields

    from spectral.render_trace import RenderResult

    r = loaded.model.render
    # Display settings are the RenderResult fields that the [render] table also has
    # (exposure_stops; tonemap where this build has it).
    shown = {f.name: getattr(r, f.name) for f in fields(RenderResult)
             if f.name in type(r).model_fields and f.name not in ("seed",)}
    return RenderResult(film.mean(), film.count.copy(), seconds, film.rays,
                        loaded.model.scene.name or loaded.source, seed,
                        interrupted=interrupted, extra=extra, **shown)
