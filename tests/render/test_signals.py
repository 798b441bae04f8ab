"""Signals in the one render loop: the first stops the render after the units running, a
second stops waiting for them at once; from the command line the statuses are 130 and 143."""

from __future__ import annotations

import concurrent.futures as cf
import os
import signal
import threading
import time

import pytest

from spectral.render.driver import StopSignal, drive
from spectral.render.film import Progress
from spectral.render.plan import make_plan


class StuckExecutor:
    """Units that start and never finish: the loop can only return by giving up on them."""

    distributed = False
    workers = 2
    window = 4

    def __init__(self):
        self.cancelled = 0

    def submit(self, unit):
        f = cf.Future()
        f.set_running_or_notify_cancel()     # running: cancel() cannot stop it
        return f

    @staticmethod
    def wait(futures):
        return cf.wait(futures, return_when=cf.FIRST_COMPLETED)

    @staticmethod
    def result(future):
        return future.result()

    def cancel(self, futures):
        self.cancelled += sum(1 for f in futures if not f.cancel())


def _signals_at(*times_and_signals):
    def send():
        t0 = time.perf_counter()
        for t, sig in times_and_signals:
            time.sleep(max(0.0, t - (time.perf_counter() - t0)))
            os.kill(os.getpid(), sig)

    th = threading.Thread(target=send, daemon=True)
    th.start()
    return th


@pytest.mark.parametrize("first, second", [(signal.SIGINT, signal.SIGINT),
                                           (signal.SIGTERM, signal.SIGTERM),
                                           (signal.SIGTERM, signal.SIGINT)])
def test_a_second_signal_stops_waiting_for_the_units_running(first, second):
    plan = make_plan(64, 64, integrator="whitted", spp=4, photons=1, seed=0, tile=16,
                     scene_hash="x")
    ex = StuckExecutor()
    th = _signals_at((0.3, first), (0.9, second))
    t0 = time.perf_counter()
    with StopSignal() as stop:
        outcome = drive(Progress(plan), ex, stop=stop)
    took = time.perf_counter() - t0
    th.join(5)
    assert 0.8 < took < 5.0          # the first signal alone did not end the wait
    assert outcome.interrupted and outcome.abandoned
    assert outcome.signal == signal.Signals(first).name
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler   # restored


def test_one_signal_lets_the_units_running_finish():
    plan = make_plan(32, 32, integrator="whitted", spp=2, photons=1, seed=0, tile=16,
                     scene_hash="x")

    class Finishing(StuckExecutor):
        def __init__(self):
            super().__init__()
            self.live = []

        def submit(self, unit):
            f = super().submit(unit)
            self.live.append((f, unit))
            return f

    ex = Finishing()

    def finish_later():
        time.sleep(0.6)
        for f, _ in ex.live:
            f.set_exception(RuntimeError("unit done"))   # the loop must wait for these

    _signals_at((0.2, signal.SIGINT))
    threading.Thread(target=finish_later, daemon=True).start()
    with StopSignal() as stop, pytest.raises(RuntimeError, match="unit done"):
        drive(Progress(plan), ex, stop=stop)
    assert stop.requested and not stop.abandoned


def test_a_second_sigterm_ends_the_command_at_once_with_the_samples_written(tmp_path):
    """From the command line: long units in flight, SIGTERM (the render waits for them),
    SIGTERM again (it stops waiting): exit 143 within seconds, the merged samples written."""
    import json
    import re
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    out = tmp_path / "w.png"
    proc = subprocess.Popen([sys.executable, "-m", "spectral", "render", "whitted", "--size",
                             "64x48", "--spp", "2000000", "--threads", "2", "-o", str(out)],
                            cwd=root, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    scale = {"": 1, "k": 1e3, "M": 1e6, "G": 1e9}
    bar = re.compile(r"\|\s*([0-9.]+)([kMG]?)/")
    err: list[str] = []
    ready = threading.Event()

    def read():
        for chunk in iter(lambda: proc.stderr.read(64), ""):
            err.append(chunk)
            done = [float(n) * scale[s] for n, s in bar.findall("".join(err)[-400:])]
            if done and max(done) >= 12e6:   # passes to 4096 spp merged: units of 12288 next
                ready.set()
        ready.set()

    threading.Thread(target=read, daemon=True).start()
    assert ready.wait(240), "no progress"
    proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=1.0)
        pytest.skip("the units in flight finished within a second: nothing to abandon")
    except subprocess.TimeoutExpired:
        pass
    t0 = time.perf_counter()
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    assert time.perf_counter() - t0 < 5.0
    assert proc.returncode == 143, "".join(err)
    meta = json.loads(out.with_suffix(".json").read_text())
    assert meta["interrupted"] and meta["signal"] == "SIGTERM" and meta["spp"] >= 4096
    assert "Traceback" not in "".join(err)
