"""``spectral bench mitsuba``: path tracing cross-checked with Mitsuba 3's ``path``, and timed.

Three non-dispersive scenes (direct light on a floor and a ball, interreflection in a closed
grey box, a glass ball over a floor), each rendered by our ``path`` and by Mitsuba 3
(``llvm_ad_spectral``, XYZ film, box filter, max_depth 16 = our 14) with two seeds each, in
the same run. Printed per scene: the mean-Y ratio, the 8×8-block error between the two
renderers, and next to it the block error the seed-to-seed noise of each renderer alone
predicts; they agree when the ratio is within 1% and the block error within twice what
the noise predicts. ``--speed`` times both at 16 spp, physically based (``path``), medians
of ``--runs`` (Mitsuba's timed before ours and again after, the median of the two): on S1
(the Whitted scene) and on the mesh scene of ``spectral bench trace`` (S1 with its glass
sphere an 81,920-triangle icosphere, the same PLY file for both renderers), and light
tracing against ``ptracer``. Mitsuba runs in its own virtual environment
(``--venv``, default ``~/.venvs/peer-mi``); the scenes are converted by
:mod:`spectral.bench.mitsuba_scene`.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from spectral.bench import record
from spectral.bench.mitsuba_scene import to_mitsuba
from spectral.render import render
from spectral.scene import load_scene, read_scene_data

VENV = "~/.venvs/peer-mi"
RUNNER = Path(__file__).with_name("mi_path.py")
DEPTH = 14          # Mitsuba's max_depth 16
BLOCK = 8


def _rect(point, normal, size, albedo, u_axis=None):
    obj = {"type": "plane", "point": point, "normal": normal, "size": size,
           "material": {"albedo": albedo}}
    if u_axis is not None:
        obj["u_axis"] = u_axis
    return obj


def _base(name, objects, lights, eye, look_at, fov=40.0, **render_kw):
    return {"scene": {"name": name},
            "camera": {"type": "perspective", "eye": eye, "look_at": look_at,
                       "up": [0.0, 1.0, 0.0], "fov_deg": fov},
            "render": {"integrator": "path", "filter": "box", "max_depth": DEPTH, **render_kw},
            "objects": objects, "lights": lights}


def scenes() -> dict[str, dict]:
    """The cross-check scenes, flat spectra only (both renderers read them the same)."""
    area = {"type": "area", "corner": [-0.5, 2.9, -0.5], "u": [1.0, 0.0, 0.0],
            "v": [0.0, 0.0, 1.0], "radiance": 8.0, "spectrum": "E"}
    direct = _base("xc-direct",
                   [_rect([0, 0, 0], [0, 1, 0], [8, 8], 0.5),
                    {"type": "sphere", "center": [0.6, 0.5, 0.0], "radius": 0.5,
                     "material": {"albedo": 0.8}}],
                   [{"type": "point", "position": [-1.5, 3.0, 1.5], "intensity": 6.0,
                     "spectrum": "E"}, area],
                   [0.0, 1.6, 4.5], [0.0, 0.4, 0.0])
    walls = [_rect([0, 0, 0], [0, 1, 0], [3, 3], 0.7), _rect([0, 3, 0], [0, -1, 0], [3, 3], 0.7),
             _rect([0, 1.5, -1.5], [0, 0, 1], [3, 3], 0.7),
             _rect([-1.5, 1.5, 0], [1, 0, 0], [3, 3], 0.4),
             _rect([1.5, 1.5, 0], [-1, 0, 0], [3, 3], 0.4),
             _rect([0, 1.5, 1.5], [0, 0, -1], [3, 3], 0.7)]
    box = _base("xc-box", walls + [{"type": "box", "center": [0.5, 0.5, -0.3],
                                    "size": [0.8, 1.0, 0.8], "material": {"albedo": 0.6}}],
                [area], [0.0, 1.5, 1.45], [0.0, 1.2, -1.5], fov=70.0)
    glass = _base("xc-glass",
                  [_rect([0, 0, 0], [0, 1, 0], [8, 8], 0.6),
                   {"type": "sphere", "center": [0.0, 0.8, 0.0], "radius": 0.6,
                    "material": {"kt": 1.0, "ior": 1.5}}],
                  [dict(area, corner=[-0.5, 3.0, -0.5], radiance=10.0)],
                  [0.0, 1.8, 4.0], [0.0, 0.5, 0.0])
    return {"direct": direct, "box": box, "glass": glass}


def block_means(xyz: np.ndarray, k: int = BLOCK) -> np.ndarray:
    h, w = xyz.shape[0] // k * k, xyz.shape[1] // k * k
    y = xyz[:h, :w, 1]
    return y.reshape(h // k, k, w // k, k).mean(axis=(1, 3))


def block_error(a: np.ndarray, b: np.ndarray) -> float:
    """RMS difference of the 8×8-block means of Y, over the mean Y of b."""
    ba, bb = block_means(a), block_means(b)
    return float(np.sqrt(np.mean((ba - bb) ** 2)) / max(bb.mean(), 1e-30))


def run_mitsuba(data: dict, spp: int, seeds, runs: int = 0, venv: str = VENV,
                variant: str = "llvm_ad_spectral"):
    """Mitsuba's XYZ images of ``data`` (one per seed) and the seconds of ``runs`` timed
    renders; None when its environment is missing."""
    py = Path(venv).expanduser() / "bin" / "python"
    if not py.exists():
        return None
    with tempfile.TemporaryDirectory() as tmp:
        job = Path(tmp) / "job.json"
        job.write_text(json.dumps({"scene": to_mitsuba(load_scene(data), spp), "spp": spp,
                                   "seeds": list(seeds), "runs": runs, "out": tmp,
                                   "variant": variant}))
        out = subprocess.run([str(py), str(RUNNER), str(job)], capture_output=True,
                             text=True, timeout=1200)
        lines = [ln for ln in out.stdout.splitlines() if ln.startswith("{")]
        if out.returncode != 0 or not lines:
            raise RuntimeError(f"Mitsuba failed: {out.stderr.strip().splitlines()[-1:]}")
        rec = json.loads(lines[-1])
        return [np.load(f) for f in rec["files"]], rec["seconds"], rec["version"]


def compare(name: str, data: dict, size: int, spp: int, venv: str = VENV) -> dict | None:
    """Ours and Mitsuba on one scene, two seeds each: the figures of one row."""
    data = json.loads(json.dumps(data))
    data["render"].update(width=size, height=size, spp=spp)
    mi = run_mitsuba(data, spp, (0, 1), venv=venv)
    if mi is None:
        return None
    m0, m1 = mi[0]
    o0, o1 = (render(data, seed=s, threads=None).xyz for s in (0, 1))
    noise_o, noise_m = block_error(o0, o1), block_error(m0, m1)
    ours_y = (o0[..., 1].mean() + o1[..., 1].mean()) / 2
    mi_y = (m0[..., 1].mean() + m1[..., 1].mean()) / 2
    return {"scene": name, "ours_Y": ours_y, "mitsuba_Y": mi_y, "ratio": ours_y / mi_y,
            "block_error": block_error((o0 + o1) / 2, (m0 + m1) / 2),
            # each average of two seeds has half the variance of one image
            "expected": math.sqrt((noise_o ** 2 + noise_m ** 2) / 4),
            "noise_ours": noise_o, "noise_mitsuba": noise_m, "mitsuba": mi[2]}


def _median_render(data: dict, runs: int, **warm_up) -> tuple[float, object]:
    """Median seconds of ``runs`` renders of ``data`` (kernels compiled and loaded first by
    a small render with ``warm_up``), and the last result."""
    render(data, **warm_up)
    return record.median_seconds(lambda: render(data), runs)


def _around_mitsuba(data: dict, spp: int, runs: int, venv: str, ours):
    """Mitsuba timed before and after ``ours()``, so a change in the machine's load shows on
    both sides: (Mitsuba's first result or None, ours, the load before ours, the medians of
    Mitsuba's two runs or None)."""
    first = run_mitsuba(data, spp, (0,), runs=runs, venv=venv)
    before = record.load()
    mine = ours()
    if not first or not first[1]:
        return first, mine, before, None
    after = run_mitsuba(data, spp, (0,), runs=runs, venv=venv)
    return first, mine, before, [statistics.median(first[1]), statistics.median(after[1])]


def speed(spp: int, runs: int, venv: str = VENV, mesh: bool = False) -> dict | None:
    """S1 at 512×512, ``path`` physically based (with ``mesh``: the bench's mesh scene, its
    glass sphere an 81,920-triangle icosphere): our median seconds and Mitsuba's (the median
    of its runs before and after ours)."""
    from spectral.bench.trace import mesh_scene

    data = mesh_scene(6) if mesh else json.loads(json.dumps(read_scene_data("whitted")[0]))
    label = "mesh scene" if mesh else "S1"
    data["render"].update(integrator="path", filter="box", spp=spp)
    data["materials"]["floor"].pop("texture")           # flat spectra convert; albedo 1·C
    data["materials"]["floor"]["colour"] = 0.45
    mi, (ours, res), before, mi_s = _around_mitsuba(
        data, spp, runs, venv, lambda: _median_render(data, runs, size=(16, 16), spp=1))
    samples = 512 * 512 * spp
    record.measured("mitsuba", f"ours {label} path", None, ours, before,
                    samples_per_s=samples / ours, mrays_per_s=res.rays / ours / 1e6)
    if mi_s:
        record.measured("mitsuba", f"Mitsuba 3 llvm_ad_spectral {label} path", None,
                        statistics.median(mi_s), before,
                        samples_per_s=samples / statistics.median(mi_s))
    return {"ours_s": ours, "rays_per_s": res.rays / ours, "label": label,
            "mitsuba_s": statistics.median(mi_s) if mi_s else None, "mitsuba_runs": mi_s,
            "mitsuba": mi[2] if mi else None,
            "y_ratio": float(res.xyz[..., 1].mean() / mi[0][0][..., 1].mean()) if mi else None}


def photon_speed(photons: int, runs: int, venv: str = VENV, size: int = 128) -> dict:
    """Light tracing on a caustic both renderers express (a glass ball over a floor under a
    point light): our photons per second and Mitsuba ``ptracer``'s light paths per second
    (its spp × pixels paths; the median of its runs before and after ours), medians of
    ``runs``, and the two images' mean-Y ratio."""
    data = json.loads(json.dumps(scenes()["glass"]))
    data["lights"] = [{"type": "point", "position": [0.0, 3.0, 0.0], "intensity": 10.0,
                       "spectrum": "E"}]
    data["render"].update(integrator="light", width=size, height=size, photons=photons)
    spp = max(1, photons // (size * size))
    mi, (ours, res), before, mi_s = _around_mitsuba(
        data, spp, runs, venv, lambda: _median_render(data, runs, photons=10_000))
    out = {"ours_photons_per_s": photons / ours, "ours_s": ours}
    record.measured("mitsuba", "ours light tracing, glass-ball caustic", None, ours, before,
                    photons_per_s=photons / ours)
    if mi_s:
        out.update(mitsuba_paths_per_s=spp * size * size / statistics.median(mi_s),
                   mitsuba_s=statistics.median(mi_s), mitsuba_runs=mi_s,
                   y_ratio=float(res.xyz[..., 1].mean() / mi[0][0][..., 1].mean()))
        record.measured("mitsuba", "Mitsuba 3 ptracer, glass-ball caustic", None,
                        out["mitsuba_s"], before, paths_per_s=out["mitsuba_paths_per_s"])
    return out


def _before_after(runs: list[float]) -> str:
    return f"its runs before and after ours: {runs[0]:.2f} s, {runs[1]:.2f} s"


def _parse(argv):
    p = argparse.ArgumentParser(prog="spectral bench mitsuba", description=__doc__)
    p.add_argument("--size", type=int, default=96)
    p.add_argument("--spp", type=int, default=512)
    p.add_argument("--scenes", nargs="*", default=list(scenes()))
    p.add_argument("--speed", action="store_true", help="also time S1 against Mitsuba, and "
                   "light tracing against its ptracer")
    p.add_argument("--photons", type=int, default=4_000_000,
                   help="photons of the light-tracing timing (--speed)")
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--venv", default=VENV, help=f"Mitsuba's virtual environment ({VENV})")
    return p.parse_args(argv)


def main(argv: list[str]) -> int:
    a = _parse(argv)
    if not (Path(a.venv).expanduser() / "bin" / "python").exists():
        print(f"Mitsuba 3 is not installed in {a.venv} (see shared/peers/README.md): "
              "nothing to compare", file=sys.stderr)
        return 1
    print(f"path vs Mitsuba 3 path (llvm_ad_spectral), {a.size}x{a.size}, {a.spp} spp, "
          f"2 seeds each, max_depth 16 (ours {DEPTH}), box filter, XYZ")
    print(f"{'scene':8} {'ours Y':>9} {'Mitsuba Y':>10} {'ratio':>7} {'block err':>10} "
          f"{'noise predicts':>15} {'ours seeds':>11} {'Mitsuba seeds':>14}")
    ok = True
    for name in a.scenes:
        r = compare(name, scenes()[name], a.size, a.spp, a.venv)
        # 2x: the seed-to-seed estimate of a caustic's heavy-tailed noise is itself noisy
        ok &= abs(r["ratio"] - 1) < 0.01 and r["block_error"] < 2.0 * r["expected"] + 1e-3
        print(f"{name:8} {r['ours_Y']:9.5f} {r['mitsuba_Y']:10.5f} {r['ratio']:7.4f} "
              f"{r['block_error']:10.4f} {r['expected']:15.4f} {r['noise_ours']:11.4f} "
              f"{r['noise_mitsuba']:14.4f}")
    if a.speed:
        print()
        for mesh in (False, True):
            s = speed(16, a.runs, a.venv, mesh)
            mi = s["mitsuba_s"]
            print(f"{s['label']} 512x512 16 spp, path (physically based): ours "
                  f"{s['ours_s']:.2f} s ({s['rays_per_s'] / 1e6:.2f} M rays/s), Mitsuba 3 "
                  f"{mi:.2f} s ({_before_after(s['mitsuba_runs'])}): ours/Mitsuba = "
                  f"{s['ours_s'] / mi:.2f}x the time (images' mean Y ratio {s['y_ratio']:.4f})")
        p = photon_speed(a.photons, a.runs, a.venv)
        print(f"light tracing, glass ball caustic, {a.photons:,} photons: ours "
              f"{p['ours_photons_per_s'] / 1e6:.2f} M photons/s, Mitsuba 3 ptracer "
              f"{p['mitsuba_paths_per_s'] / 1e6:.2f} M paths/s "
              f"({_before_after(p['mitsuba_runs'])}): ours = "
              f"{p['ours_photons_per_s'] / p['mitsuba_paths_per_s']:.2f}x its rate "
              f"(images' mean Y ratio {p['y_ratio']:.4f})")
    print("agreement:", "yes" if ok else "NO")
    return 0 if ok else 1
