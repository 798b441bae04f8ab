"""Flat, Gouraud and Phong shading side by side, as in figure 9.6 of the source text.

Writes to ``results/``:

- ``raster_shading.png`` — a surface of revolution made of triangles, rendered flat (one
  colour per face), Gouraud (intensities at the vertices, interpolated along edges and
  scanlines, eq. 7–9) and Phong (normals interpolated, the model eq. (1)–(4) per pixel);
- ``raster_scanline.png`` — the luminance along one scanline for the three methods: steps for
  flat shading, kinks at the triangle edges for Gouraud (where Mach bands are seen), a smooth
  highlight for Phong;
- ``raster_lowpoly_highlight.png`` — a low-polygon sphere whose highlight falls inside a face:
  Gouraud, which lights only the vertices, misses it; Phong keeps it;
- ``raster_showcase.json`` — the numbers behind the figures.

Run: ``python demos/raster_showcase.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from spectral.geometry import meshes  # noqa: E402
from spectral.raster import (RasterLight, RasterMaterial, geometry_from_meshes,  # noqa: E402
                             raster, to_srgb8)
from spectral.output import atomic_write, write_text  # noqa: E402
from spectral.scene import Camera  # noqa: E402

OUT = Path(__file__).resolve().parent.parent / "results"
MODES = ("flat", "gouraud", "phong")
Y = np.array([0.2126, 0.7152, 0.0722])           # luminance of linear sRGB


def vase() -> meshes.MeshData:
    """A vase: a profile of 11 points revolved in 18 steps (a few hundred triangles)."""
    profile = [(0.0, -1.0), (0.55, -1.0), (0.8, -0.75), (0.9, -0.35), (0.8, 0.05),
               (0.55, 0.35), (0.4, 0.6), (0.42, 0.8), (0.55, 0.95), (0.6, 1.05), (0.0, 1.05)]
    return meshes.surface_of_revolution(profile, segments=18, name="vase")


def _save(fig, name: str) -> None:
    """Write a figure to results/ atomically (the temporary name hides the format)."""
    with atomic_write(OUT / name) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)


def shading_figure() -> dict:
    geom = geometry_from_meshes([(vase(), RasterMaterial(0.1, 0.6, 0.6, 40.0, (0.85, 0.5, 0.3)),
                                  True)])
    cam = Camera(eye=(0.0, 0.9, 4.6), look_at=(0.0, 0.0, 0.0), fov_deg=32.0)
    light = [RasterLight((-3.0, 3.5, 5.0), (1.0, 1.0, 1.0))]
    size = (300, 300)
    res = {m: raster(geom, shading=m, size=size, camera=cam, lights=light, ambient=1.0)
           for m in MODES}

    fig, axes = plt.subplots(1, 3, figsize=(9, 3.2), dpi=100)
    for ax, m in zip(axes, MODES):
        ax.imshow(to_srgb8(res[m].image))
        ax.set_title(m.capitalize() if m != "gouraud" else "Gouraud")
        ax.axis("off")
    row = 168
    for ax in axes:
        ax.axhline(row, color="w", lw=0.5, ls=":")
    fig.suptitle("Flat, Gouraud and Phong shading of a surface of revolution (cf. fig. 9.6)",
                 fontsize=10)
    fig.tight_layout()
    _save(fig, "raster_shading.png")

    # the luminance along the dotted scanline
    fig, ax = plt.subplots(figsize=(8, 3.6), dpi=100)
    lum = {m: res[m].image[row] @ Y for m in MODES}
    ids = res["flat"].face_id[row]
    xs = np.arange(size[0])
    cols = np.flatnonzero(ids >= 0)
    lo, hi = cols.min(), cols.max() + 1
    for x in np.flatnonzero((ids[1:] != ids[:-1]) & (ids[1:] >= 0) & (ids[:-1] >= 0)) + 1:
        ax.axvline(x, color="0.85", lw=0.6, zorder=0)
    for m, style in zip(MODES, ("-", "-", "-")):
        ax.plot(xs[lo:hi], lum[m][lo:hi], style, lw=1.2,
                label={"flat": "flat: steps", "gouraud": "Gouraud: kinks at edges (Mach bands)",
                       "phong": "Phong: smooth highlight"}[m])
    ax.set_xlabel(f"x (pixels) along scanline y = {row}; grey lines: triangle edges")
    ax.set_ylabel("luminance Y (linear)")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    _save(fig, "raster_scanline.png")

    d2 = {m: float(np.abs(np.diff(lum[m][lo:hi], 2)).max()) for m in MODES}
    return {"scanline_row": row, "max_abs_second_difference": d2,
            "peak_luminance": {m: float(lum[m][lo:hi].max()) for m in MODES},
            "triangles": int(len(geom.faces))}


def lowpoly_figure() -> dict:
    """A light placed so that the mirror direction at the middle of one face meets the eye."""
    sphere = meshes.icosphere(1)                                     # 80 faces
    tri = sphere.vertices[sphere.faces]
    eye = np.array([0.0, 0.35, 4.0])
    centres = tri.mean(1)
    k = int(np.argmax(centres @ (eye / np.linalg.norm(eye))))       # the face facing the eye
    n = np.linalg.norm(tri[k].mean(0))
    normal = meshes.vertex_normals(sphere.vertices, sphere.faces)[sphere.faces[k]].mean(0)
    normal /= np.linalg.norm(normal)
    p = centres[k]
    v = (eye - p) / np.linalg.norm(eye - p)
    l_dir = 2 * (normal @ v) * normal - v                            # mirror of v about n
    light = [RasterLight(tuple(p + 6.0 * l_dir), (1.0, 1.0, 1.0))]
    geom = geometry_from_meshes([(sphere, RasterMaterial(0.1, 0.55, 0.6, 60.0, (0.3, 0.5, 0.85)),
                                  True)])
    cam = Camera(eye=tuple(eye), look_at=(0.0, 0.0, 0.0), fov_deg=34.0)
    res = {m: raster(geom, shading=m, size=(260, 260), camera=cam, lights=light, ambient=1.0,
                     perspective_correct=True) for m in MODES}
    inside = res["phong"].face_id == k
    peak = {m: float((res[m].image[inside] @ Y).max()) for m in MODES}

    fig, axes = plt.subplots(1, 3, figsize=(9, 3.3), dpi=100)
    for ax, m in zip(axes, MODES):
        ax.imshow(to_srgb8(res[m].image))
        ax.set_title(f"{m.capitalize() if m != 'gouraud' else 'Gouraud'}: peak Y {peak[m]:.2f}",
                     fontsize=9)
        ax.axis("off")
    fig.suptitle("80-face sphere, highlight in the middle of a face: Gouraud misses it, "
                 "Phong keeps it", fontsize=10)
    fig.tight_layout()
    _save(fig, "raster_lowpoly_highlight.png")
    return {"face": k, "face_centroid_radius": float(n), "peak_luminance_in_face": peak}


def main() -> None:
    OUT.mkdir(exist_ok=True)
    numbers = {"shading": shading_figure(), "lowpoly": lowpoly_figure()}
    write_text(OUT / "raster_showcase.json", json.dumps(numbers, indent=1) + "\n")
    for name in ("raster_shading.png", "raster_scanline.png", "raster_lowpoly_highlight.png"):
        print(f"wrote results/{name} ({(OUT / name).stat().st_size / 1024:.0f} KB)")
    print(json.dumps(numbers["lowpoly"]["peak_luminance_in_face"]))


if __name__ == "__main__":
    main()
