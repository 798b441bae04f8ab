"""Build ``demos/tour.ipynb``, a short tour of the public API, from the cells below.

    python demos/build_tour.py

The notebook is committed without outputs (this script writes none); run it in Jupyter, or
``tests/demos/test_tour.py`` runs it top to bottom. Renders are small so the whole tour
runs in seconds once the Warp kernels are cached.
"""

from __future__ import annotations

from pathlib import Path

import nbformat

from spectral.output import write_text

NOTEBOOK = Path(__file__).with_name("tour.ipynb")

CELLS = [
    ("markdown", """\
# A tour of `spectral`

Light through glass, wavelength by wavelength: a prism's spectrum, a lens's chromatic
focus, a rainbow, and single rays on the optics bench. Every image is a small, quick
render (`size`, `spp`, `photons`); drop those arguments for the scenes' own settings."""),
    ("code", """\
import matplotlib.pyplot as plt
import numpy as np

import spectral
from spectral.optics_bench.diagram import wavelength_rgb
from spectral.physics.elements import prism_deviation
from spectral.physics.ior_spec import make_ior


def show(*renders):
    \"\"\"Show (title, RenderResult) pairs side by side, as display sRGB.\"\"\"
    fig, axes = plt.subplots(1, len(renders), figsize=(4.2 * len(renders), 3.2),
                             squeeze=False)
    for ax, (title, result) in zip(axes[0], renders):
        ax.imshow(result.srgb8())
        ax.set_title(title)
        ax.axis("off")
    plt.show()"""),
    ("markdown", """\
## Newton's prism

A white slit beam through a dense flint prism. A camera tracing backwards never finds the
path beam → glass → screen → eye, so the scene asks for light tracing too
(`integrator = "both"`). `replace` makes a copy with a change at a dotted path: without
dispersion every wavelength sees the same index and the spectrum collapses to a white
stripe."""),
    ("code", """\
prism = spectral.load_scene("newton-prism")
quick = dict(size=(200, 150), spp=1, photons=300_000)
show(("dispersive flint", spectral.render(prism, **quick)),
     ("render.dispersion = false",
      spectral.render(prism.replace({"render.dispersion": False}), **quick)))"""),
    ("markdown", """\
## A lens's chromatic focus

An N-BK7 singlet focuses a white beam; the screen stands at the blue (F-line) focus in one
scene and at the red (C-line) focus in the other: a blue core in a red halo, then the
reverse."""),
    ("code", """\
lens = dict(size=(120, 120), spp=1, photons=400_000)
show(("screen at the F-line focus", spectral.render("lens-focus", **lens)),
     ("screen at the C-line focus", spectral.render("lens-focus-red", **lens)))"""),
    ("markdown", """\
## A rainbow

Parallel white light on a water drop: the primary bow near 42° and the secondary near 51°,
with their colours in opposite order."""),
    ("code", """\
show(("rainbow", spectral.render("rainbow", size=(200, 200), spp=1, photons=4_000_000)))"""),
    ("markdown", """\
## The optics bench

`spectral.trace_path` follows one ray through the scene with the renderer's own kernels and
returns its events. Here a ray crosses the bench's N-SF11 prism; the deviation it reports
is compared with the closed form δ = θ1 + θ2 − A of the prism."""),
    ("code", """\
origin, direction = (-1.0, -0.29, 0.0), (0.884, 0.467, 0.0)
path = spectral.trace_path("bench-prism", origin, direction, 589.3)
for event in path:
    print(f"{event.kind:8s} at {np.round(event.point, 4)}  n {event.n_in:.4f} -> {event.n_out:.4f}")"""),
    ("code", """\
glass = make_ior("N-SF11")
d0 = np.asarray(direction) / np.linalg.norm(direction)
fig, ax = plt.subplots(figsize=(6, 3.5))
for nm in (420, 480, 540, 600, 660):
    p = spectral.trace_path("bench-prism", origin, direction, nm)
    points = np.array([origin] + [e.point for e in p if e.kind != "escape"])
    out = [e for e in p if e.kind == "refract"][-1].direction_out
    end = points[-1] + 0.8 * out
    ax.plot(*np.vstack([points, end])[:, :2].T, color=wavelength_rgb(nm), label=f"{nm} nm")
    incidence = np.arccos(-d0 @ p[0].normal)
    _, closed_form = prism_deviation(incidence, np.radians(60.0), float(glass.n(nm)))
    traced = np.degrees(np.arccos(out @ d0))
    print(f"{nm} nm: deviation {traced:.3f}° traced, {np.degrees(closed_form):.3f}° closed form")
ax.fill([-0.3, 0.3, 0.0], [0.0, 0.0, 0.5196], color="0.85", zorder=0)
ax.set_aspect("equal")
ax.legend(fontsize=7)
plt.show()"""),
]


def build() -> nbformat.NotebookNode:
    """The notebook of :data:`CELLS`, without outputs."""
    make = {"markdown": nbformat.v4.new_markdown_cell, "code": nbformat.v4.new_code_cell}
    nb = nbformat.v4.new_notebook()
    nb.cells = [make[kind](source) for kind, source in CELLS]
    for i, cell in enumerate(nb.cells):
        cell["id"] = f"cell-{i}"  # fixed ids: the same notebook every build
    nb.metadata = {"kernelspec": {"display_name": "Python 3", "language": "python",
                                  "name": "python3"},
                   "language_info": {"name": "python"}}
    return nb


def main() -> int:
    print(write_text(NOTEBOOK, nbformat.writes(build()) + "\n"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
