"""Ray diagrams of the optics bench's three scenes, with the numbers traced on them.

Writes ``results/diagram_prism.png`` (the prism's fan of colours), ``results/diagram_lens.png``
(the singlet's chromatic focal shift, magnified in an inset) and ``results/diagram_raindrop.png``
(a water drop's rainbow rays). Every number in the notes is measured on rays traced by
:func:`spectral.trace_paths`, the renderer's own kernels.

Run: ``python demos/diagrams.py`` (about 10 s once the kernels are compiled).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import spectral
from spectral.optics_bench.trace import trace_paths
from spectral.optics_bench.diagram import draw_diagram

OUT = Path(__file__).resolve().parents[1] / "results"
SPECTRUM_NM = (420, 470, 520, 570, 620, 670)


def angle_deg(a, b) -> float:
    return math.degrees(math.atan2(np.linalg.norm(np.cross(a, b)), np.dot(a, b)))


def prism() -> Path:
    beam = spectral.load_scene("bench-prism").model.lights[1]
    notes = ["deviation of the central ray:"]
    for lam, path in zip(SPECTRUM_NM, trace_paths("bench-prism", [beam.origin], [beam.direction],
                                                  SPECTRUM_NM)):
        notes.append(f"  {lam} nm  {angle_deg(path[0].direction_in, path[-1].direction_in):7.3f}°")
    return draw_diagram("bench-prism", OUT / "diagram_prism.png", wavelengths_nm=SPECTRUM_NM,
                        fan="parallel,0.03,5", notes=notes, extent=(-1.05, 1.25, -0.75, 0.65))


def lens() -> Path:
    lams = (450, 550, 650)
    heights = np.array([0.002, 0.12])  # a paraxial and a marginal ray
    notes = ["back focal distance (m):    paraxial   h = 0.12 m"]
    for lam in lams:
        z = []
        for path in trace_paths("bench-lens", [[0, h, -0.4] for h in heights], [0, 0, 1], lam):
            p, d = path[1].point, path[1].direction_out  # the ray leaving the back face
            z.append(p[2] - p[1] * d[2] / d[1] - 0.03)
        notes.append(f"  {lam} nm                  {z[0]:.5f}    {z[1]:.5f}")
    return draw_diagram("bench-lens", OUT / "diagram_lens.png", plane="zy", wavelengths_nm=lams,
                        fan="parallel,0.24,9", notes=notes, extent=(-0.62, 0.62, -0.34, 0.3),
                        inset=(0.40, 0.49, -0.012, 0.012))


def raindrop() -> Path:
    lams = (420, 530, 680)
    b = np.linspace(0.005, 0.495, 2000)  # impact heights on the 0.5 m drop
    notes = ["primary bow (max angle from the antisolar point):"]
    for lam in lams:
        paths = trace_paths("bench-drop", np.stack([np.full_like(b, -1.5), b, 0 * b], 1),
                            [1, 0, 0], lam, branch=["refract", "reflect", "refract"])
        bow = max(180.0 - angle_deg(p[0].direction_in, p[2].direction_out) for p in paths)
        notes.append(f"  {lam} nm  {bow:6.3f}°")
    return draw_diagram("bench-drop", OUT / "diagram_raindrop.png", wavelengths_nm=lams,
                        fan="parallel,0.48,11", branch=["refract", "reflect", "refract"],
                        notes=notes, extent=(-1.6, 0.65, -1.3, 0.6), dpi=100)


if __name__ == "__main__":
    for made in (prism(), lens(), raindrop()):
        print(f"wrote {made} ({made.stat().st_size // 1024} KB)")
