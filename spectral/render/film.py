"""The film: per track, float64 sums and counts per pixel, merged from units in a fixed order.

A pixel's value is a float64 sum of per-unit kernel results (float32, widened exactly),
added slot by slot in step order whatever order the units finished in
(:class:`Progress` holds a unit that arrives early). The state at any moment is therefore
exactly "slot k of track t has merged its first ``steps[t][k]`` steps": that is what a
checkpoint stores, and continuing the remaining steps in order reproduces the same sums.
"""

from __future__ import annotations

import contextlib
import signal
import threading

import numpy as np

from spectral.render.plan import RenderPlan, Unit


class TrackFilm:
    """Sums of one track's estimates and, per pixel, the samples (or photons) they hold."""

    def __init__(self, width: int, height: int):
        self.sums = np.zeros((height, width, 3), np.float64)
        self.count = np.zeros((height, width), np.int64)
        self.rays = 0

    def add(self, region: tuple[int, int, int, int], values: np.ndarray, n: int,
            rays: int = 0) -> None:
        x, y, w, h = region
        self.sums[y:y + h, x:x + w] += np.asarray(values, np.float64)
        self.count[y:y + h, x:x + w] += n
        self.rays += int(rays)

    def mean(self, in_place: bool = False) -> np.ndarray:
        """Sums / counts: a camera track's mean radiance (in place spends the film)."""
        out = self.sums if in_place else None
        return np.divide(self.sums, np.maximum(self.count, 1)[..., None], out=out)

    def photon_image(self, photons: int) -> np.ndarray:
        """A photon track's image: each photon carries 1/photons of the light's power, so a
        track stopped after ``done`` photons is scaled by photons/done."""
        done = int(self.count.max()) if self.count.size else 0
        if 0 < done < photons:
            return self.sums * (photons / done)
        return self.sums.copy()


class Progress:
    """The films of a plan's tracks and, per slot, how many steps it has merged.

    Units may finish in any order (threads, worker processes, a rerun after a worker died);
    :meth:`offer` holds one that arrives before its slot's earlier steps, so every pixel
    sees the same float64 additions in the same order as any other run of the plan.
    """

    def __init__(self, plan: RenderPlan, films: list[TrackFilm] | None = None,
                 steps: list[np.ndarray] | None = None):
        self.plan = plan
        self.films = films or [TrackFilm(plan.width, plan.height) for _ in plan.tracks]
        self.steps = ([np.zeros(len(t.regions), np.int64) for t in plan.tracks]
                      if steps is None else [np.asarray(s, np.int64).copy() for s in steps])
        self._held: dict[Unit, tuple[np.ndarray, int]] = {}

    @property
    def complete(self) -> bool:
        return all(bool(np.all(s >= len(t.steps))) for s, t in zip(self.steps, self.plan.tracks))

    @property
    def units_done(self) -> int:
        return int(sum(s.sum() for s in self.steps))

    def work_done(self, track: int) -> int:
        t = self.plan.tracks[track]
        return sum(t.work(k, p) for k, n in enumerate(self.steps[track]) for p in range(n))

    def merged(self, u: Unit) -> bool:
        return u.step < self.steps[u.track][u.slot]

    def remaining(self) -> list[Unit]:
        """The units not merged yet, in the plan's order."""
        return [u for u in self.plan.order() if not self.merged(u)]

    def offer(self, u: Unit, values: np.ndarray, rays: int) -> int:
        """Merge unit ``u`` now if its slot is ready for it, else hold it.

        Returns the work (samples or photons) merged by this call, held successors included.
        A duplicate of a unit already merged (a task Dask ran twice) is ignored.
        """
        if self.merged(u) or u in self._held:
            return 0
        self._held[u] = (values, rays)
        track = self.plan.tracks[u.track]
        work = 0
        while (nxt := Unit(u.track, u.slot, int(self.steps[u.track][u.slot]))) in self._held:
            vals, r = self._held.pop(nxt)
            a, b = track.steps[nxt.step]
            with deferred_signals():  # the film and the step count change together
                self.films[u.track].add(track.regions[u.slot], vals, b - a, r)
                self.steps[u.track][u.slot] = nxt.step + 1
            work += track.work(nxt.slot, nxt.step)
        return work


@contextlib.contextmanager
def deferred_signals():
    """Hold SIGINT and SIGTERM until the block ends, so a merge is never left half-done.

    Only the main thread receives signals in Python, so elsewhere this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got: list[int] = []
    old = {s: signal.signal(s, lambda n, f: got.append(n)) for s in (signal.SIGINT,
                                                                    signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        for s in got:
            if callable(old[s]):
                old[s](s, None)
            elif old[s] == signal.SIG_DFL:
                signal.raise_signal(s)
