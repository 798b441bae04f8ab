"""Where units run: a thread pool here, or the worker processes of a Dask cluster.

Both executors have one interface (``workers``, ``submit(unit)``, ``wait(futures)``,
``cancel(futures)``, ``close()``), so the one driver loop of :mod:`spectral.render.driver`
runs every kind of render. One Warp CPU launch runs on one core and releases the GIL, so a
thread pool of one worker per core keeps every core busy; a Dask worker process keeps the
packed scene of the render it is working on (:func:`worker_runner`) for the units that follow.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import logging
import re
import threading
from collections import OrderedDict
from pathlib import Path

from spectral.device import default_threads
from spectral.errors import UserError
from spectral.render.plan import RenderPlan, Unit
from spectral.render.units import Job, Runner, UnitResult, load_kernels
from spectral.scene import LoadedScene

_CACHE_SIZE = 2      # runners kept per worker process (the current render and one more)
_ADDRESS = re.compile(r"^[a-z][a-z0-9+]*://[^\s/]+:\d+/?$")


class ClusterError(UserError):
    """The cluster could not be reached, or it gave up on a unit."""


def make_job(loaded: LoadedScene, plan: RenderPlan, device: str = "cpu", hook=None) -> Job:
    """The job of a render; the base directory is made absolute so relative mesh and texture
    paths resolve the same on a worker whose working directory differs."""
    ident = json.dumps([plan.scene_hash, plan.width, plan.height, plan.seed, plan.tile,
                        [(t.name, t.steps, t.photon_mode, t.per_step) for t in plan.tracks],
                        device])
    key = hashlib.sha256(ident.encode()).hexdigest()
    return Job(key, loaded.model, loaded.source, str(Path(loaded.base_dir).resolve()), plan,
               device, hook)


class ThreadExecutor:
    """Units on a pool of threads of this process, all sharing one :class:`Runner`."""

    distributed = False

    def __init__(self, threads: int | None = None):
        self.workers = int(threads or default_threads())
        self.window = max(2 * self.workers, 8)
        self.runner = None
        self._pool = None

    def start(self, job: Job) -> None:
        """Pack the scene and load the kernels (here, once for every thread). An animation
        starts each frame's job in turn on the same pool, after the last one's units."""
        self.runner = Runner(job)
        self.job = job
        if self._pool is None:
            self._pool = cf.ThreadPoolExecutor(max_workers=self.workers)

    def _run(self, u: Unit) -> UnitResult:
        if self.job.hook is not None:
            self.job.hook(u)
        return self.runner.run(u)

    def submit(self, u: Unit) -> cf.Future:
        return self._pool.submit(self._run, u)

    @staticmethod
    def wait(futures):
        return cf.wait(futures, return_when=cf.FIRST_COMPLETED)

    @staticmethod
    def result(future) -> UnitResult:
        return future.result()

    @staticmethod
    def cancel(futures) -> None:
        for f in futures:
            f.cancel()

    def close(self, wait: bool = True) -> None:
        """Shut the pool; ``wait=False`` leaves the units still running to end on their own
        (after a second signal)."""
        if self._pool is not None:
            self._pool.shutdown(wait=wait, cancel_futures=True)


_cache: OrderedDict = OrderedDict()
_cache_lock = threading.Lock()


def worker_runner(job: Job) -> Runner:
    """This process's :class:`Runner` for ``job``, built (kernels loaded, scene packed) on
    first use and kept for the units that follow."""
    with _cache_lock:
        runner = _cache.get(job.key)
        if runner is None:
            runner = _cache[job.key] = Runner(job)
            while len(_cache) > _CACHE_SIZE:
                _cache.popitem(last=False)
        else:
            _cache.move_to_end(job.key)
    return runner


def run_unit(job: Job, u: Unit) -> UnitResult:
    """One unit on a Dask worker. The kernels write float32, so sending float32 halves the
    traffic and widens back to the same float64 on the client."""
    if job.hook is not None:
        job.hook(u)
    return worker_runner(job).run(u)


def require_distributed():
    """Import :mod:`distributed`, or say in one line how to install it."""
    try:
        import distributed
    except ModuleNotFoundError:
        raise UserError("distributed renders need Dask: pip install "
                        "'spectral-tracer[distributed]' (or pip install "
                        "'dask[distributed]')") from None
    return distributed


def connect(scheduler: str | None = None, workers: int | None = None, *,
            timeout: float = 10.0):
    """A Dask client: to ``scheduler`` (``tcp://HOST:PORT``), or to a new LocalCluster of
    ``workers`` processes (one per core by default), each with one thread (one Warp CPU
    launch uses one core; processes sidestep the GIL between launches).

    Returns (client, cluster); ``cluster`` is the LocalCluster started here, or ``None``.
    """
    distributed = require_distributed()
    if scheduler is not None:
        if workers is not None:
            raise UserError("workers sizes a LocalCluster; with a scheduler the cluster has "
                            "its own workers")
        if not _ADDRESS.match(scheduler):
            raise UserError(f"scheduler {scheduler}: expected an address like "
                            "tcp://HOST:PORT")
        try:
            return distributed.Client(scheduler, timeout=f"{timeout}s"), None
        except (OSError, TimeoutError) as exc:
            raise ClusterError(f"scheduler {scheduler}: cannot connect "
                               f"({type(exc).__name__}: {exc})") from None
    cluster = distributed.LocalCluster(n_workers=workers or default_threads(),
                                       threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=logging.ERROR)
    return distributed.Client(cluster), cluster


def warm_kernels(plan: RenderPlan, device: str) -> None:
    """Load the plan's kernel modules here once before a LocalCluster starts: its workers
    share this machine's Warp kernel cache, and on a cold cache one compile here beats every
    worker compiling the same module at once. Each track's own kernels, as the registry
    (:mod:`spectral.integrators`) names them, the same list a worker's runner loads."""
    from spectral.device.runtime import check_device

    check_device(device)
    load_kernels(plan, device)


class DaskExecutor:
    """Units as tasks on a Dask cluster: ``client``, or one made from ``scheduler`` (at once)
    or a new LocalCluster of ``workers`` processes (in :meth:`start`, so a render refused
    before it starts starts nothing); whatever was made here is closed by :meth:`close`."""

    distributed = True

    def __init__(self, client=None, scheduler: str | None = None, workers: int | None = None):
        self._dd = require_distributed()
        self._own = client is None
        self._cluster = None
        self._workers = workers
        if client is None and scheduler is not None:
            client, _ = connect(scheduler, workers)
        self.client = client
        self.scheduler = scheduler or ("LocalCluster" if client is None else "client")
        self.workers = self._threads() if client is not None else (workers or default_threads())
        self.window = max(16, 4 * self.workers)
        self.job = None
        self._n = 0

    def _threads(self) -> int:
        try:
            return max(1, sum(self.client.nthreads().values()))
        except Exception:  # noqa: BLE001 - a scheduler that does not answer yet
            return 1

    def start(self, job: Job) -> None:
        """Start the LocalCluster on the first job; later jobs (an animation's frames) run
        on the same cluster."""
        self.job = job
        if self.client is None:
            warm_kernels(job.plan, job.device)
            self.client, self._cluster = connect(None, self._workers)
            self.workers = self._threads()
            self.window = max(16, 4 * self.workers)

    def submit(self, u: Unit):
        self._n += 1
        key = f"spectral-unit-{self.job.key[:10]}-{id(self):x}-{self._n}"
        return self.client.submit(run_unit, self.job, u, pure=False, key=key)

    def wait(self, futures):
        return self._dd.wait(list(futures), return_when="FIRST_COMPLETED")

    def result(self, future) -> UnitResult:
        try:
            res = future.result()
        except self._dd.KilledWorker:
            raise ClusterError("a unit lost its worker too often "
                               "(distributed.scheduler.allowed-failures)") from None
        future.release()
        return res

    def cancel(self, futures) -> None:
        try:
            self.client.cancel(list(futures))
        except Exception:  # noqa: BLE001 - the cluster may already be gone
            pass

    def close(self, wait: bool = True) -> None:
        if self._own and self.client is not None:
            self.client.close()
            if self._cluster is not None:
                self._cluster.close()
