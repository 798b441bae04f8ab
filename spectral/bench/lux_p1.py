"""LuxCoreRender on benchmark P1 for ``spectral bench light --peers``: the film after each of
a list of halt times, so the benchmark can find LuxCore's time to a clean band the way it
finds ours. It runs in LuxCore's own environment (``~/.venvs/peer-lux``: pyluxcore and
numpy) and imports nothing of this package; the scene is the peers folder's P1 (its
``common.py``: the prism, the beam, the glass), as ``lux_prism.py P1`` renders it:
bidirectional, a laser beam (LuxCore has no slit light), 512 × 384, both cores.

usage: python lux_p1.py PEERS_DIR OUT_DIR SECONDS [SECONDS ...]

It first prints the scene as one JSON line ``{"scene": {...}}`` (camera, laser, glass,
screen, film), from which the benchmark builds the same scene for our renderer. Then, for
each halt time, it renders from scratch, writes ``OUT_DIR/film_K.npy`` (float32 linear RGB,
(384, 512, 3)) and prints one JSON line ``{"halt_s", "seconds", "samples", "film"}``: the
wall time from the session's start to its end, and the samples LuxCore took.
"""

import array
import json
import sys
import time
from pathlib import Path

import numpy as np

W, H = 512, 384
EYE, LOOK_AT, FOV = (-0.5, 0.5, 6.0), (1.6, -0.7, 0.0), 40.0
RADIUS = 0.04                                                   # the laser beam's
SCREEN = [(3, -3, -1.5), (3, -3, 1.5), (3, 1.5, 1.5), (3, 1.5, -1.5)]   # matte, kd 0.8


def scene_record(c) -> dict:
    """What the scene is, for the benchmark to build it for our renderer too (the prism by
    its bounds: apex up, extruded along z)."""
    pv = np.asarray(c.prism_mesh("z")[0], float)
    return {"width": W, "height": H, "eye": EYE, "look_at": LOOK_AT, "fov_deg": FOV,
            "prism_bounds": [pv.min(0).tolist(), pv.max(0).tolist()],
            "laser_origin": [float(x) for x in c.LASER_P],
            "laser_direction": [float(x) for x in c.LASER_D], "laser_radius": RADIUS,
            "cauchy": [float(x) for x in c.P_CAUCHY], "screen": SCREEN, "screen_kd": 0.8}


def _props(lx, text: str):
    p = lx.Properties()
    p.SetFromString(text)
    return p


def _scene(lx, c):
    """P1 as the peers folder's lux_prism.py defines it (c: its common module)."""
    a, b = c.P_CAUCHY
    target = tuple(float(p + d) for p, d in zip(c.LASER_P, c.LASER_D))
    v = (lambda t: " ".join(str(float(x)) for x in t))
    sc = lx.Scene()
    sc.Parse(_props(lx, f"""
scene.materials.glass.type = glass
scene.materials.glass.kr = 1 1 1
scene.materials.glass.kt = 1 1 1
scene.materials.glass.interiorior = {a}
scene.materials.glass.cauchyb = {b}
scene.camera.type = perspective
scene.camera.lookat.orig = {v(EYE)}
scene.camera.lookat.target = {v(LOOK_AT)}
scene.camera.up = 0 1 0
scene.camera.fieldofview = {FOV}
scene.lights.las.type = laser
scene.lights.las.position = {v(c.LASER_P)}
scene.lights.las.target = {v(target)}
scene.lights.las.radius = {RADIUS}
scene.lights.las.gain = 30 30 30
scene.materials.screen.type = matte
scene.materials.screen.kd = 0.8 0.8 0.8
scene.lights.fill.type = constantinfinite
scene.lights.fill.color = 0.0003 0.0003 0.0003
"""))
    sc.DefineMesh("screen_m", SCREEN, [(0, 1, 2), (0, 2, 3)], None, None, None, None)
    pv, pf = c.prism_mesh("z")
    sc.DefineMesh("prism_m", [tuple(map(float, p)) for p in pv],
                  [tuple(map(int, t)) for t in pf], None, None, None, None)
    sc.Parse(_props(lx, """
scene.objects.screen.shape = screen_m
scene.objects.screen.material = screen
scene.objects.prism.shape = prism_m
scene.objects.prism.material = glass
"""))
    return sc


def _render(lx, c, halt: float, seed: int):
    cfg = _props(lx, f"""
renderengine.type = BIDIRCPU
renderengine.seed = {seed}
sampler.type = RANDOM
native.threads.count = 2
batch.halttime = {halt}
path.pathdepth.total = 12
path.pathdepth.specular = 12
light.maxdepth = 12
film.width = {W}
film.height = {H}
film.outputs.0.type = RGB
film.outputs.0.filename = unused.exr
""")
    t = time.perf_counter()
    sess = lx.RenderSession(lx.RenderConfig(cfg, _scene(lx, c)))
    sess.Start()
    while True:
        time.sleep(0.05)
        sess.UpdateStats()
        if sess.HasDone():
            break
    sess.Stop()
    seconds = time.perf_counter() - t
    samples = sess.GetStats().Get("stats.renderengine.total.samplecount").GetFloat()
    buf = array.array("f", [0.0] * (W * H * 3))
    sess.GetFilm().GetOutputFloat(lx.FilmOutputType.RGB, buf)
    return np.frombuffer(buf, np.float32).reshape(H, W, 3)[::-1].copy(), seconds, samples


def main(argv: list[str]) -> int:
    peers, out = Path(argv[0]), Path(argv[1])
    sys.path.insert(0, str(peers))
    import common as c  # noqa: E402  (the peers folder's, found through argv)
    import pyluxcore as lx
    lx.Init(lambda msg: None)          # LuxCore's log off stdout: only JSON lines there
    print(json.dumps({"scene": scene_record(c)}), flush=True)
    for k, halt in enumerate(float(s) for s in argv[2:]):
        film, seconds, samples = _render(lx, c, halt, 1000 + k)   # a seed each: independent
        path = out / f"film_{k}.npy"
        np.save(path, film)
        print(json.dumps({"halt_s": halt, "seconds": seconds, "samples": samples,
                          "film": str(path)}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
