"""Running units: a scene packed once on one device, and one kernel launch per unit.

:class:`Runner` is what a thread pool (or a Dask worker process) keeps for a render: the
packed scene and, per track, the kernel and the launch buffers of each worker thread. Its
:meth:`Runner.run` turns a :class:`~spectral.render.plan.Unit` into float32 sums (a tile's
XYZ sums for a camera track, a whole film for a photon batch) and the rays cast.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from kernels.codes import PHOTONS_DELTA_CAUSTIC
from spectral.errors import UserError
from spectral.integrators import PASS
from spectral.render.plan import RenderPlan, Unit
from spectral.scene import LoadedScene


@dataclass(frozen=True)
class Job:
    """Everything a worker needs to build a :class:`Runner`: small, sent with each task.

    ``hook`` (optional, picklable) is called where the unit runs, as ``hook(unit)``, before
    each unit: a place for fault injection in tests, nothing else. It is not part of
    ``key``: a worker's cached runner serves jobs that differ only in their hook.
    """

    key: str               # identifies the render (plan and device); workers cache by it
    model: object          # the validated spectral.scene.Scene
    source: str
    base_dir: str
    plan: RenderPlan
    device: str = "cpu"
    hook: Callable[[Unit], None] | None = None

    @property
    def loaded(self) -> LoadedScene:
        return LoadedScene(self.model, self.source, Path(self.base_dir))


@dataclass(frozen=True)
class UnitResult:
    unit: Unit
    values: np.ndarray     # float32: (h, w, 3) of the unit's region
    rays: int
    seconds: float         # time the launch took on its worker
    triangles: int


def load_kernels(plan: RenderPlan, device: str) -> list[tuple]:
    """Each track's kernels, as the registry (:mod:`spectral.integrators`) names them, with
    their modules loaded on ``device`` (compiled here on a cold cache)."""
    from spectral.device.runtime import wp

    out = []
    for t in plan.tracks:
        out.append(t.kind.load())
        for kernel in out[-1]:
            wp.load_module(kernel.module, device=device)
    return out


class Runner:
    """The packed scene and kernels of one render on one device."""

    def __init__(self, job: Job):
        from spectral.device.runtime import check_device, launch_camera, wp  # noqa: I001
        from spectral.device.pack import pack_scene

        self.job = job
        plan = job.plan
        check_device(job.device)
        photon = next((t for t in plan.tracks if t.photons), None)
        delta = photon is not None and photon.photon_mode == PHOTONS_DELTA_CAUSTIC
        self.packed = pack_scene(job.loaded, device=job.device, width=plan.width,
                                 height=plan.height, seed=plan.seed, delta_photons=delta)
        if photon is not None and self.packed.emitted_power <= 0.0:
            what = ("a point, spot, directional or beam light (the path tracer finds the "
                    "area lights' light itself)" if delta else
                    "a light that emits photons (point, spot, area or beam; a directional "
                    "light only where the scene has bounded objects)")
            raise UserError(f"light tracing needs {what}", source=job.loaded.source,
                            field="lights")
        passes = [i for i, t in enumerate(plan.tracks) if t.kind.cut == PASS]
        if passes and self.packed.emitted_power <= 0.0:
            raise UserError("photon mapping needs a light that emits photons (point, "
                            "spot, area, beam, or directional with bounded objects)",
                            source=job.loaded.source, field="lights")
        self._kernels = load_kernels(plan, job.device)
        self._sppm = None     # the photon-mapping track's launcher (one such track at most)
        if passes:
            from spectral.render.photon_pass import PhotonPass
            i = passes[0]
            self._sppm = PhotonPass(wp, job.device, plan.width, plan.height,
                                    plan.tracks[i].per_step,
                                    job.loaded.model.render.photon_radius_px, self._kernels[i])
        self._local = threading.local()  # launch buffers, one set per worker thread
        self._wp = wp
        self._launch_camera = launch_camera

    def _buffers(self, track: int) -> tuple:
        wp, dev, plan = self._wp, self.job.device, self.job.plan
        bufs = getattr(self._local, "bufs", None)
        if bufs is None:
            bufs = self._local.bufs = {}
        if track not in bufs:
            t = plan.tracks[track]
            if t.kind.cut == PASS:
                bufs[track] = self._sppm.buffers()
            elif t.photons:
                from kernels.light_trace import PHOTONS_PER_THREAD
                n = -(-max(b - a for a, b in t.steps) // PHOTONS_PER_THREAD)   # threads
                bufs[track] = (wp.zeros(plan.width * plan.height, dtype=wp.vec3, device=dev),
                               wp.zeros(n, dtype=int, device=dev))
            else:
                n = max(w * h for _, _, w, h in t.regions)
                bufs[track] = (wp.zeros(n, dtype=wp.vec3, device=dev),
                               wp.zeros(n, dtype=int, device=dev))
        return bufs[track]

    def run(self, u: Unit) -> UnitResult:
        """Launch unit ``u``; its float32 sums (a copy) and the rays it cast."""
        wp, plan, dev = self._wp, self.job.plan, self.job.device
        t = plan.tracks[u.track]
        sc, cam = self.packed.scene, self.packed.camera
        bufs = self._buffers(u.track)
        a, b = t.steps[u.step]
        t0 = time.perf_counter()
        if t.kind.cut == PASS:
            values, rays = self._sppm.run(sc, cam, plan.seed, u.step, bufs)
        elif t.photons:
            out, rays_buf = bufs
            out.zero_()
            rays_buf.zero_()
            from kernels.light_trace import PHOTONS_PER_THREAD
            threads = -(-(b - a) // PHOTONS_PER_THREAD)
            wp.launch(self._kernels[u.track][0], dim=threads, device=dev,
                      inputs=[sc, cam, a, b, t.total, t.photon_mode, out, rays_buf])
            values = out.numpy().reshape(plan.height, plan.width, 3).copy()
            rays = int(rays_buf.numpy()[:threads].sum())
        else:
            out, rays_buf = bufs
            x, y, w, h = t.regions[u.slot]
            self._launch_camera(self._kernels[u.track][0], dev, sc, cam, (x, y, w, h), a, b,
                                out, rays_buf)
            values = out.numpy()[:w * h].reshape(h, w, 3).copy()
            rays = int(rays_buf.numpy()[:w * h].sum())
        return UnitResult(u, values, rays, time.perf_counter() - t0, self.packed.n_triangles)
