"""Render the showcase scenes into results/ and write the gallery page results/index.html.

    python demos/gallery.py            # every entry (a few minutes on 2 cores)
    python demos/gallery.py whitted    # only the entries named

Each entry is rendered through the public API exactly as the command shown beside it in the
gallery would render it; the page lists the image, the command and the render's figures.
"""

from __future__ import annotations

import html
import json
import sys
from pathlib import Path

import spectral

RESULTS = Path(__file__).resolve().parents[1] / "results"

# name, scene, options, caption
ENTRIES = [
    ("whitted", "whitted", {"spp": 16, "size": (512, 512)},
     "Benchmark S1: Whitted's glass and mirror spheres. The glass splits every ray into "
     "reflected and refracted parts weighted by Fresnel, so it is noise-free at 16 spp."),
    ("prism-view", "prism-view", {"spp": 64, "size": (480, 320)},
     "A checkerboard seen through an N-SF11 prism: every edge fringed, red and blue "
     "displaced in opposite directions."),
    ("glass-slab", "glass-slab", {"spp": 16, "size": (480, 320)},
     "A tilted crown-glass slab shifts the stripes sideways by t·sinθ·(1 − cosθ/√(n²−sin²θ))."),
    ("hot-glass", "hot-glass", {"spp": 32, "size": (480, 320)},
     "Red-hot glass: a sphere that emits a 1100 K blackbody spectrum, reflects and transmits."),
    ("gem", "gem", {"spp": 32, "size": (480, 360)},
     "A brilliant-cut diamond (an OBJ mesh through trimesh): total internal reflection and "
     "fire from diamond's dispersion."),
    ("newton-prism", "newton-prism", {"photons": 8_000_000, "spp": 4},
     "Newton's experiment (benchmark P1): a white slit beam through a dense flint prism "
     "casts a spectrum on the screen, red least deviated. Forward light tracing."),
    ("newton-prism-bk7", "newton-prism-bk7", {"photons": 8_000_000, "spp": 4},
     "The same experiment with N-BK7: less dispersion, a shorter spectrum."),
    ("dispersion-off", "dispersion-off", {"photons": 4_000_000, "spp": 4},
     "The P1 prism with a constant index: the beam is deviated but stays white."),
    ("lens-focus", "lens-focus", {"photons": 8_000_000},
     "An N-BK7 lens at its F-line (486 nm) focus: a blue core in a red halo."),
    ("lens-focus-red", "lens-focus-red", {"photons": 8_000_000},
     "The same lens at its C-line (656 nm) focus: a red core in a blue halo."),
    ("rainbow", "rainbow", {"photons": 24_000_000, "size": (360, 360)},
     "Parallel white light on a water drop: the primary bow at 42°, the secondary at 51°, "
     "colours in opposite order, Alexander's dark band between them."),
    ("whitted-path", "whitted", {"integrator": "path", "spp": 64, "size": (512, 512)},
     "S1 path traced: the floor lit by the floor (the spheres' undersides), the mirror "
     "sphere's reflection of the glass one and its caustic-free shadow; no ambient term."),
    ("prism-mirror", "prism-mirror", {"spp": 256, "size": (320, 240)},
     "Newton's spectrum seen in a mirror, an S D S path (beam → prism → screen → mirror → "
     "eye) that only progressive photon mapping finds: Whitted, path and path+light show a "
     "blank mirror. The fine bands in the blue are the passes' wavelengths; more passes "
     "blend them."),
]


def command(scene: str, opts: dict, out: str) -> str:
    parts = ["spectral render", scene]
    if "integrator" in opts:
        parts.append(f"--integrator {opts['integrator']}")
    if "spp" in opts:
        parts.append(f"--spp {opts['spp']}")
    if "size" in opts:
        parts.append(f"--size {opts['size'][0]}x{opts['size'][1]}")
    if "photons" in opts:
        parts.append(f"--photons {opts['photons']}")
    parts.append(f"-o {out}")
    return " ".join(parts)


def render_entry(name: str, scene: str, opts: dict) -> dict:
    res = spectral.render(scene, progress=True, **opts)   # the scene's own integrator
    res.save(RESULTS / f"{name}.png")
    meta = res.metadata()
    (RESULTS / f"{name}.npy").unlink(missing_ok=True)  # keep results/ small: PNG + JSON
    return meta


def write_page(entries) -> None:
    cards = []
    for name, scene, opts, caption in entries:
        meta_path = RESULTS / f"{name}.json"
        meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
        figures = ", ".join(f"{k} {meta[k]}" for k in ("seconds", "spp", "photons",
                                                       "rays_traced") if k in meta)
        cards.append(
            f"<figure><img src='{name}.png' alt='{html.escape(name)}'>"
            f"<figcaption><b>{html.escape(name)}</b>: {html.escape(caption)}<br>"
            f"<code>{html.escape(command(scene, opts, f'results/{name}.png'))}</code><br>"
            f"<small>{html.escape(figures)} (2-core CPU)</small></figcaption></figure>")
    extra = [("physics.md", "Physics checks against closed forms (spectral check)")]
    for png in sorted(RESULTS.glob("*.png")):
        if png.stem not in {e[0] for e in entries}:
            extra.append((png.name, ""))
    links = "".join(f"<li><a href='{f}'>{f}</a> {html.escape(d)}</li>" for f, d in extra
                    if (RESULTS / f).exists())
    (RESULTS / "index.html").write_text(
        "<!doctype html><meta charset='utf-8'><title>spectral: results</title>"
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
        "figure{display:inline-block;width:520px;vertical-align:top;margin:8px}"
        "img{max-width:100%}code{font-size:85%}</style>"
        "<h1>spectral: results</h1><p>Every image below was made by the command under it "
        "(<code>python demos/gallery.py</code> makes them all).</p>"
        + "".join(cards) + f"<h2>More</h2><ul>{links}</ul>\n")


def main(argv: list[str]) -> int:
    RESULTS.mkdir(exist_ok=True)
    chosen = [e for e in ENTRIES if not argv or e[0] in argv]
    for name, scene, opts, _ in chosen:
        meta = render_entry(name, scene, opts)
        print(f"{name}: {meta['seconds']:.1f} s")
    write_page(ENTRIES)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
