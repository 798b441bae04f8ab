"""``spectral bench light``: forward light tracing on the prism scenes.

Prints photons per second with 1 and with all threads on ``newton-prism`` (benchmark P1),
and the time to a clean band: the photon count is doubled until the band's relative RMS
error against a converged reference (16× the photons of the last step) falls below
``--clean`` (5 % by default), over the pixels where the reference band is at least 10 % of
its peak. LuxCoreRender takes about 20 s for a clean P1 band on this kind of machine
(BENCHMARKS.md, judged by eye). ``--peers`` measures it in the same run: LuxCore renders its
own P1 scene (:mod:`spectral.bench.lux_p1`, which also reports the scene), ours renders the
same scene rebuilt (:func:`lux_scene`), and both are judged the same way, each against its
own converged image of another seed, net of that reference's noise (:func:`band_error`).
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from spectral.bench import record
from spectral.bench.peers import not_available, peers_dir, quoted, run_peer_rows
from spectral.device import default_threads
from spectral.errors import ParameterError
from spectral.physics.colour import luminance_weights
from spectral.render import render
from spectral.scene import load_scene


LUX_ENV = "~/.venvs/peer-lux"
LUX_SCRIPT = Path(__file__).with_name("lux_p1.py")


REF_SEED = 1000   # the references' seed: their noise independent of the renders they judge


def _render(scene, photons, threads, seed=None):
    t0 = time.perf_counter()
    res = render(scene, integrator="light", photons=photons, threads=threads, seed=seed)
    return time.perf_counter() - t0, res


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="spectral bench light", description=__doc__)
    p.add_argument("--photons", type=int, default=2_000_000)
    p.add_argument("--clean", type=float, default=0.05)
    p.add_argument("--size", default="480x360")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--peers", action="store_true",
                   help=f"also run LuxCoreRender ({LUX_ENV}) on its P1 scene in this run, "
                        "and ours on the same scene, and find both times to a clean band the "
                        "same way (about 2 minutes)")
    p.add_argument("--lux-max", type=float, default=None, metavar="SECONDS",
                   help="LuxCore's longest halt time (its halt times double from 0.078 s up "
                        "to it; its reference renders 4x as long); default 20, 2.5 with --quick")
    p.add_argument("--peers-dir", default=None,
                   help="folder of the peer scripts (default $SPECTRAL_PEERS, or the "
                        "checkout's ../shared/peers): LuxCore's P1 scene is its common.py")
    a = p.parse_args(argv)
    if a.lux_max is None:
        a.lux_max = 2.5 if a.quick else 20.0
    if not a.lux_max > 0.0:
        raise ParameterError("--lux-max", a.lux_max, "a positive number of seconds")
    w, h = (int(v) for v in a.size.split("x"))
    scene = load_scene("newton-prism", {"render": {"width": w, "height": h}})
    n_all = default_threads()
    if a.quick:
        a.photons = 500_000
    print(f"machine: {os.cpu_count()} cores, {n_all} usable; warp CPU kernels; newton-prism "
          f"(P1) at {w}x{h}")
    _render(scene, 10_000, 1)  # compile/load outside the timing
    rates = {}
    for threads in sorted({1, n_all}):
        before = record.load()
        t, res = _render(scene, a.photons, threads)
        record.measured("light", "ours newton-prism (P1)", threads, t, before,
                        photons_per_s=a.photons / t, mrays_per_s=res.rays / t / 1e6)
        rates[threads] = a.photons / t
        print(f"photons  threads={threads}  {a.photons:,} in {t:6.2f} s  "
              f"{a.photons / t / 1e6:5.2f} M photons/s  {res.rays / t / 1e6:5.2f} M rays/s")
    if n_all > 1:
        print(f"scaling {n_all} threads / 1: {rates[n_all] / rates[1]:.2f}x")

    print("clean band on newton-prism (P1):")
    before = record.load()
    steps = [125_000 * 2 ** k for k in range(6 if not a.quick else 4)]
    clean_at = _ours_clean(scene, n_all, steps, 16 if not a.quick else 4, a.clean)
    print(f"time to a clean band (< {100 * a.clean:.0f} % RMS): {_when(clean_at)}")
    _record_clean("ours newton-prism (P1)", n_all, clean_at, before)
    if a.peers:
        _side_by_side(a, n_all)
    else:
        lux = quoted("p1")["LuxCoreRender"]
        print(f"  LuxCoreRender ~{lux:.0f} s on its own P1 scene (quoted from BENCHMARKS.md, "
              "judged by eye; --peers measures it as ours)")
    return 0


def _record_clean(who: str, threads: int, at: tuple[int, float] | None,
                  before: float) -> None:
    """A time to a clean band as a measurement of its own (``--json``); ``first_step`` 1
    when the first step was clean already (the time is then a bound)."""
    if at is not None:
        record.measured("light", f"{who} time to a clean band", threads, at[1], before,
                        first_step=float(at[0] == 0))


def _when(at: tuple[int, float] | None) -> str:
    """A time to a clean band, said as what it is: none, at most (the first step was
    clean already), or the first clean step's time."""
    if at is None:
        return "none within these steps"
    k, t = at
    return f"at most {t:.2f} s (the first step)" if k == 0 else f"{t:.2f} s"


def band_error(img: np.ndarray, ref: np.ndarray, band: np.ndarray, ratio: float) -> float:
    """Relative RMS error of ``img`` over the band pixels against a reference made of
    1/``ratio`` times its samples with another seed, less the reference's own noise: with
    independent noise of variance ∝ 1/samples, the measured square is e² (1 + ratio)."""
    d = img[band] - ref[band]
    err = float(np.sqrt(np.mean(d ** 2)) / np.sqrt(np.mean(ref[band] ** 2)))
    return err / float(np.sqrt(1.0 + ratio))


def _band(ref_y: np.ndarray) -> np.ndarray:
    return ref_y > 0.1 * ref_y.max()


def _ours_clean(scene, n_all: int, steps: list[int], ref_factor: int,
                clean: float) -> tuple[int, float] | None:
    """Our time to a clean band, with the step it came at: the photon counts of ``steps``,
    each against a reference of ``ref_factor`` times the last; None if none is clean."""
    _, ref = _render(scene, steps[-1] * ref_factor, n_all, seed=REF_SEED)
    n_ref = ref.extra["photons"]
    band = _band(ref.xyz[..., 1])
    print(f"  ours: relative RMS error over {band.sum():,} band pixels against a reference of "
          f"{n_ref:,} photons (less the reference's own noise)")
    clean_at = None
    for k, n in enumerate(steps):
        t, res = _render(scene, n, n_all)
        err = band_error(res.xyz, ref.xyz, band, n / n_ref)
        print(f"  {n:>12,} photons  {t:6.2f} s  error {100 * err:5.2f} %")
        if err < clean and clean_at is None:
            clean_at = (k, t)
    return clean_at


def lux_scene(rec: dict, photons: int) -> dict:
    """LuxCore's P1 (the record lux_p1.py prints) as a scene of ours: the same camera, film,
    prism (from its bounds: apex up, along z), glass and screen, and a round beam for its
    laser (white: the flat spectrum E).
    LuxCore's field of view spans the image's wider side, ours its height (checked: the
    band's centroid then falls on the same pixel in both)."""
    a_, b_ = rec["cauchy"]
    w, h = rec["width"], rec["height"]
    (x0, y0, z0), (x1, y1, z1) = rec["prism_bounds"]
    prism = {"type": "prism", "side": x1 - x0, "length": z1 - z0,
             "apex_deg": math.degrees(2.0 * math.atan(0.5 * (x1 - x0) / (y1 - y0))),
             "base_center": [(x0 + x1) / 2, y0, (z0 + z1) / 2], "material": "glass"}
    fov = math.degrees(2.0 * math.atan(math.tan(math.radians(rec["fov_deg"]) / 2.0)
                                       * h / max(w, h)))
    ys = [p[1] for p in rec["screen"]]
    zs = [p[2] for p in rec["screen"]]
    return {
        "scene": {"name": "luxcore-p1"},
        "camera": {"type": "perspective", "eye": rec["eye"], "look_at": rec["look_at"],
                   "fov_deg": fov},
        "render": {"width": rec["width"], "height": rec["height"], "integrator": "light",
                   "photons": photons, "max_depth": 12},
        "materials": {"screen": {"albedo": rec["screen_kd"]},
                      "glass": {"kt": 1.0, "ior": {"model": "cauchy", "a": a_, "b_um2": b_}}},
        "lights": [{"type": "beam", "shape": "round", "origin": rec["laser_origin"],
                    "direction": rec["laser_direction"], "radius": rec["laser_radius"],
                    "power": 1.0, "spectrum": "E"}],
        "objects": [prism,
                    {"type": "plane", "point": [rec["screen"][0][0], (min(ys) + max(ys)) / 2,
                                                (min(zs) + max(zs)) / 2],
                     "normal": [-1.0, 0.0, 0.0], "u_axis": [0.0, 1.0, 0.0],
                     "size": [max(ys) - min(ys), max(zs) - min(zs)], "material": "screen"}]}


def _luxcore(a, tmp: str) -> tuple[dict, list[dict], list[np.ndarray]] | None:
    """Run LuxCore: its scene record, its films' rows and the films (the first the
    reference); None when it cannot run (a line says why)."""
    halts = [0.078125 * 2 ** k for k in range(12) if 0.078125 * 2 ** k <= a.lux_max]
    halts = halts or [a.lux_max]
    folder = peers_dir(a.peers_dir)
    before = record.load()
    rows = None if folder is None else run_peer_rows(
        LUX_SCRIPT, [str(folder), tmp, *(str(h) for h in [4 * halts[-1], *halts])], LUX_ENV)
    if not rows or "scene" not in rows[0] or len(rows) != len(halts) + 2:
        why = "common.py" if folder is None else LUX_SCRIPT
        print("  " + not_available("LuxCoreRender P1", LUX_ENV, "pyluxcore numpy", why,
                                   a.peers_dir))
        return None
    for r in rows[2:]:
        record.measured("light", "LuxCoreRender P1", 2, r["seconds"], before,
                        samples_per_s=r["samples"] / r["seconds"])
    return rows[0]["scene"], rows[1:], [np.load(r["film"]) for r in rows[1:]]


def _side_by_side(a, n_all: int) -> None:
    """LuxCore's P1 rendered by LuxCore and by us, in this run, each against its own
    converged image; the two times to a clean band and their ratio."""
    before = record.load()
    with tempfile.TemporaryDirectory() as tmp:
        got = _luxcore(a, tmp)
    if got is None:
        return
    rec, rows, films = got
    print(f"\nLuxCore's P1 (the peers folder's scene: a laser of {rec['laser_radius']} m "
          f"radius, {rec['width']}x{rec['height']}), both renderers in this run:")
    ref, n_ref = films[0], rows[0]["samples"]
    band = _band(ref @ luminance_weights().astype(np.float32))          # Y of linear sRGB
    print(f"  LuxCoreRender BIDIRCPU: relative RMS error over {band.sum():,} band pixels "
          f"against its own {rows[0]['seconds']:.0f} s film (less its own noise)")
    lux_at = None
    for k, (r, film) in enumerate(zip(rows[1:], films[1:])):
        err = band_error(film, ref, band, r["samples"] / n_ref)
        print(f"  halt {r['halt_s']:8.4f} s  {r['seconds']:6.2f} s  "
              f"{r['samples']:13,.0f} samples  error {100 * err:5.2f} %")
        if err < a.clean and lux_at is None:
            lux_at = (k, r["seconds"])
    steps = [31_250 * 2 ** k for k in range(8 if not a.quick else 5)]
    ours_at = _ours_clean(lux_scene(rec, steps[0]), n_all, steps, 16 if not a.quick else 4,
                          a.clean)
    _record_clean("ours on LuxCore's P1", n_all, ours_at, before)
    _record_clean("LuxCoreRender P1", 2, lux_at, before)
    print(f"time to a clean band on LuxCore's P1: ours {_when(ours_at)}, "
          f"LuxCoreRender {_when(lux_at)}{_ratio(ours_at, lux_at)}")


def _ratio(ours, lux) -> str:
    """How much sooner ours is clean; a bound where a first step was clean already."""
    if ours is None or lux is None or (ours[0] == 0 and lux[0] == 0):
        return ""
    bound = "at least " if ours[0] == 0 else "at most " if lux[0] == 0 else ""
    return f": ours {bound}{lux[1] / ours[1]:.1f}x as fast"
