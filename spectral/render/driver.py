"""THE render loop: every kind of render (Whitted, light, both; threads or Dask; checkpointed,
timed, animated) runs its units through :func:`drive`, so the options mean the same
everywhere:

- **time budget**: a unit is started only if it is predicted to end within the budget (from
  the measured seconds per sample or photon of its track), so the render stops within one
  unit's share of the budget; the first step of every track always runs, so there is an
  image;
- **interruption**: SIGINT (Ctrl-C) or SIGTERM once stops the whole render, every track of
  it; the units running finish and are merged, the rest are dropped, and the result says
  which signal ended it. A second SIGINT or SIGTERM stops waiting for the units running:
  the loop returns at once with what was merged (``Outcome.abandoned``);
- **progress**: one bar per track, counting samples or photons, so its ETA is in the work
  that remains;
- **checkpoints**: the state is written every few seconds and when the loop ends.
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time
from dataclasses import dataclass

from spectral.render.film import Progress
from spectral.render.plan import RenderPlan, Unit


class Abandon(Exception):
    """Raised in the main thread by a second signal while the loop waits for units."""


class StopSignal:
    """A request to stop a render: set by SIGINT/SIGTERM (while installed as a context
    manager) or by :meth:`request` from code (an animation's caller, a test). A second
    signal (or :meth:`abandon`) asks the loop to stop waiting for the units running."""

    NAMES = {signal.SIGINT: "SIGINT", signal.SIGTERM: "SIGTERM"}

    def __init__(self):
        self.signal: str | None = None
        self._event = threading.Event()
        self.abandoned = False
        self._waiting = False
        self._old: dict = {}
        self._depth = 0

    @property
    def requested(self) -> bool:
        return self._event.is_set()

    def request(self, name: str = "stop") -> None:
        if not self._event.is_set():
            self.signal = name
            self._event.set()

    def abandon(self) -> None:
        """Stop waiting for the units running (a second signal does this)."""
        self.abandoned = True
        self._event.set()

    def _handler(self, signum, frame) -> None:
        if not self.requested:
            self.request(self.NAMES.get(signum, str(signum)))
            return
        self.abandon()
        if self._waiting:   # only a wait is interrupted, never a merge or a write
            raise Abandon()

    @contextlib.contextmanager
    def waiting(self):
        """The block is a wait for units, which a second signal may interrupt."""
        self._waiting = True
        try:
            if self.abandoned:
                raise Abandon()
            yield
        finally:
            self._waiting = False

    def __enter__(self) -> "StopSignal":
        """Catch SIGINT and SIGTERM while the block runs (re-entrant: an animation's signal
        spans its frames' renders)."""
        self._depth += 1
        if self._depth == 1 and threading.current_thread() is threading.main_thread():
            for s in self.NAMES:
                self._old[s] = signal.signal(s, self._handler)
        return self

    def __exit__(self, *exc) -> None:
        self._depth -= 1
        if self._depth == 0:
            for s, h in self._old.items():
                signal.signal(s, h)
            self._old.clear()


class Budget:
    """A wall-clock budget: predicts when a unit would end from the seconds per unit of work
    its track has measured, and admits it only if that is within the budget."""

    def __init__(self, seconds: float | None, plan: RenderPlan, workers: int):
        self.seconds = seconds
        self.plan = plan
        self.workers = max(1, workers)
        self.t0 = time.perf_counter()
        self._spent = [0.0] * len(plan.tracks)   # worker-seconds measured per track
        self._work = [0] * len(plan.tracks)
        self.exhausted = False

    def record(self, u: Unit, seconds: float) -> None:
        self._spent[u.track] += seconds
        self._work[u.track] += self.plan.tracks[u.track].work(u.slot, u.step)

    def estimate(self, u: Unit) -> float | None:
        if not self._work[u.track]:
            return None
        return self._spent[u.track] / self._work[u.track] * self.plan.tracks[u.track].work(
            u.slot, u.step)

    def admits(self, u: Unit, queued: list[Unit]) -> bool:
        """Whether unit ``u``, started behind the ``queued`` units, would end in time."""
        if self.seconds is None or u.step == 0:
            return True   # the first step of every track always runs: there is an image
        if self.exhausted:
            return False
        est = self.estimate(u)
        if est is None:
            return False  # no measurement yet: wait for one of the first step's units
        ahead = sum(self.estimate(q) or est for q in queued) / self.workers
        if time.perf_counter() - self.t0 + ahead + est > self.seconds:
            self.exhausted = True
        return not self.exhausted


class Bars:
    """One tqdm bar per track (samples or photons), or nothing when progress is off."""

    def __init__(self, plan: RenderPlan, progress: Progress, enabled: bool, name: str):
        self._bars = []
        if not enabled:
            return
        from tqdm import tqdm

        for i, t in enumerate(plan.tracks):
            label = name if t.name == plan.integrator else f"{name} ({t.name})"
            bar = tqdm(total=t.total_work, desc=f"render {label}", unit=t.what[:-1],
                       unit_scale=True, leave=False, smoothing=0.1)
            bar.update(progress.work_done(i))
            self._bars.append(bar)

    def update(self, track: int, work: int) -> None:
        if self._bars and work:
            self._bars[track].update(work)

    def close(self) -> None:
        for b in self._bars:
            b.close()


@dataclass
class Outcome:
    interrupted: bool
    signal: str | None
    triangles: int = 0
    abandoned: bool = False    # units were still running when the loop returned


def drive(progress: Progress, executor, *, budget: Budget | None = None,
          bars: Bars | None = None, checkpointer=None, stop: StopSignal | None = None) -> Outcome:
    """Run the units ``progress`` still lacks on ``executor``, merging as they finish."""
    pending = progress.remaining()
    live: dict = {}
    triangles = 0
    stop = stop or StopSignal()
    try:
        while pending or live:
            if not stop.requested:
                while pending and len(live) < executor.window:
                    if budget is not None and not budget.admits(pending[0], list(live.values())):
                        break
                    u = pending.pop(0)
                    live[executor.submit(u)] = u
            if not live or stop.abandoned:
                break
            with stop.waiting():
                done, _ = executor.wait(list(live))
            for f in sorted(done, key=lambda f: _order(live[f])):
                if f.cancelled():
                    del live[f]
                    continue
                res = executor.result(f)
                del live[f]
                triangles = res.triangles
                if budget is not None:
                    budget.record(res.unit, res.seconds)
                work = progress.offer(res.unit, res.values, res.rays)
                if bars is not None:
                    bars.update(res.unit.track, work)
            if checkpointer is not None:
                checkpointer.maybe(progress)
            if stop.requested and live:
                executor.cancel(list(live))
                pending = []
    except (KeyboardInterrupt, Abandon) as exc:
        stop.request("SIGINT")
        if isinstance(exc, Abandon):
            stop.abandon()
        executor.cancel(list(live))
    if checkpointer is not None:
        checkpointer.maybe(progress, force=True)
    running = bool(live) and any(not f.done() for f in live)
    return Outcome(stop.requested, stop.signal, triangles, stop.abandoned and running)


def _order(u: Unit) -> tuple[int, int, int]:
    return (u.step, u.slot, u.track)
