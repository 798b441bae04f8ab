"""Render a converted scene with Mitsuba 3 (run in Mitsuba's own environment, not ours).

usage: python mi_path.py JOB.json — JOB holds ``scene`` (from
:func:`spectral.bench.mitsuba_scene.to_mitsuba`), ``variant``, ``seeds``, ``spp``, ``runs``
(timed renders of the first seed after a warm-up) and ``out`` (a folder). Writes
``mitsuba_seed{S}.npy`` (H×W×3 XYZ, float64) per seed and prints one JSON line: the files
and the seconds of each timed render. It imports nothing of this project.
"""

import json
import sys
import time

import numpy as np


def _transforms(node, mi):
    """4×4 row lists under ``to_world`` and ``look_at`` tables into Mitsuba transforms."""
    if isinstance(node, dict):
        out = {}
        for k, v in node.items():
            if k == "to_world":
                out[k] = mi.ScalarTransform4f(v)
            elif k == "look_at":
                out["to_world"] = mi.ScalarTransform4f().look_at(**v)
            else:
                out[k] = _transforms(v, mi)
        return out
    return node


def main(path):
    job = json.load(open(path))
    import mitsuba as mi
    mi.set_variant(job["variant"])
    scene = mi.load_dict(_transforms(job["scene"], mi))
    files, seconds = [], []
    for seed in job["seeds"]:
        img = np.array(mi.render(scene, spp=job["spp"], seed=seed), dtype=np.float64)
        name = f"{job['out']}/mitsuba_seed{seed}.npy"
        np.save(name, img[..., :3])
        files.append(name)
    for _ in range(job.get("runs", 0)):
        t0 = time.perf_counter()
        np.array(mi.render(scene, spp=job["spp"], seed=job["seeds"][0]))
        seconds.append(time.perf_counter() - t0)
    print(json.dumps({"files": files, "seconds": seconds, "version": mi.__version__,
                      "variant": job["variant"]}))


if __name__ == "__main__":
    main(sys.argv[1])
