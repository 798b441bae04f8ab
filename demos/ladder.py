"""The restrictions ladder: one room rendered eight times, from all seven of Whitted's
restrictions of backward tracing to none, lifting one at a time.

    python demos/ladder.py                      # 320x240, 256 spp: about 80 s on 2 cores
    python demos/ladder.py --size 160 120 --spp 16 --out /tmp/ladder

The scene is ``scenes/ladder.toml``, the modern end (rung 7). Each rung is that file's dict
with the restrictions not yet lifted imposed on it, so consecutive rungs differ in exactly
the settings of the one restriction lifted between them (``LIFTS``).
"""

from __future__ import annotations

import argparse
import copy
import io
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run from a checkout without installing

from spectral.render import render  # noqa: E402
from spectral.scene import read_scene_data  # noqa: E402

SCENE = "ladder"
AMBIENT = 0.08         # Ia of the restricted rungs, W/(m²·sr): about the room's indirect light
MIRROR_KR = 0.8        # the mirror's constant Kr before it becomes aluminium
HIGHLIGHTS = {"floor": (0.3, 30.0), "mirror": (0.2, 200.0), "glass": (0.2, 150.0)}  # ks, p


@dataclass(frozen=True)
class Lift:
    restriction: int   # the source text's number of the restriction
    caption: str       # under the image
    name: str          # the restriction, in the table
    settings: tuple    # the flattened keys of the scene dict it changes
    adds: str          # what lifting it shows, as seen in the images


LIFTS = [
    Lift(7, "− depth stop", "a depth/threshold stop",
         ("render.max_depth", "render.min_contribution"),
         "The prism turns from black to clear and the mirror shows it: rays now get through "
         "the glass and out again instead of stopping after two surfaces."),
    Lift(5, "− no dispersion", "transparency without dispersion", ("render.dispersion",),
         "Hardly visible here: a pixel-wide coloured edge on what is seen through the prism; "
         "no light is yet traced through the prism to the walls, so no spectrum."),
    Lift(1, "− point lights", "point lights only", ("lights",),
         "The lamp is a rectangle on the ceiling: soft shadows, the lamp seen in the mirror, "
         "and the hot spot of the point light 1 cm under the ceiling gone; the walls darken, "
         "as a one-sided lamp sends nothing sideways."),
    Lift(2, "− constant coefficients", "diffuse + specular with constant coefficients",
         ("render.fresnel_split", "materials.mirror.conductor"),
         "A small change: the prism's faces reflect by Fresnel's law, and the mirror takes "
         "aluminium's reflectance (a few per cent darker here, Ks still holding a share)."),
    Lift(3, "− highlights", "reflection vs highlight",
         tuple(f"materials.{m}.{k}" for m in HIGHLIGHTS for k in ("ks", "p"))
         + ("materials.floor.kr", "materials.mirror.kr", "materials.glass.kt"),
         "Subtle: the Phong glow around the lamp's image in the sphere goes, the floor gains "
         "a faint mirror image of prism and sphere (the lamp's own falls outside the view), "
         "and mirror and prism brighten as Ks no longer takes a share."),
    Lift(6, "− ambient", "an ambient term", ("render.ambient",),
         "Everything darkens and the ceiling and the shadows, lit only by the ambient "
         "stand-in, go black."),
    Lift(4, "− direct light only", "diffuse surfaces lit only by the lights",
         ("render.integrator",),
         "Light bounces: ceiling and shadows fill in to about the ambient term's level, the "
         "walls tint the ceiling and floor beside them red and green, the spot's light "
         "through the prism paints a spectrum on the back wall and its Fresnel reflection a "
         "patch on the red wall; the lamp's caustics through mirror and prism leave a grain."),
]


def modern() -> dict:
    """The scene dict of rung 7: the TOML as read, no restriction."""
    # by path: a folder named like the scene in the working directory would shadow the name
    return read_scene_data(ROOT / "scenes" / f"{SCENE}.toml")[0]


def _impose_depth(d: dict) -> None:
    d["render"].update(max_depth=2, min_contribution=0.05)


def _impose_no_dispersion(d: dict) -> None:
    d["render"]["dispersion"] = False


def _impose_point_lights(d: dict) -> None:
    """Each area rectangle becomes a point light at its centre with the rectangle's
    intensity along its normal (radiance × area), so the floor under it is lit alike."""
    lights = []
    for li in d["lights"]:
        if li["type"] == "area":
            c, u, v = (np.asarray(li[k], float) for k in ("corner", "u", "v"))
            area = float(np.linalg.norm(np.cross(u, v)))
            li = {"type": "point", "name": li.get("name", ""),
                  "spectrum": li.get("spectrum", "D65"),
                  "position": [round(float(x), 6) for x in c + (u + v) / 2],
                  "intensity": round(li.get("radiance", 1.0) * area, 6)}
        lights.append(li)
    d["lights"] = lights


def _impose_constant_coefficients(d: dict) -> None:
    d["render"]["fresnel_split"] = False
    mirror = d["materials"]["mirror"]
    mirror.pop("conductor", None)
    mirror["kr"] = MIRROR_KR


def _impose_highlights(d: dict) -> None:
    """Phong highlights stand for the lights' reflections; the floor's true sheen goes.
    Ks takes its share from Kr and Kt, so no surface returns more light than it gets."""
    d["materials"]["floor"].pop("kr", None)
    for name, (ks, p) in HIGHLIGHTS.items():
        m = d["materials"][name]
        m.update(ks=ks, p=p)
        for key in ("kr", "kt"):
            if key in m:
                m[key] = min(m[key], round(1.0 - ks, 6))


def _impose_ambient(d: dict) -> None:
    d["render"]["ambient"] = AMBIENT


def _impose_direct_only(d: dict) -> None:
    d["render"]["integrator"] = "whitted"


IMPOSE = {7: _impose_depth, 5: _impose_no_dispersion, 1: _impose_point_lights,
          2: _impose_constant_coefficients, 3: _impose_highlights, 6: _impose_ambient,
          4: _impose_direct_only}


def rung(k: int, data: dict | None = None) -> dict:
    """The scene dict of rung ``k`` (0-7): the restrictions of ``LIFTS[k:]`` imposed."""
    d = copy.deepcopy(modern() if data is None else data)
    for lift in LIFTS[k:]:
        IMPOSE[lift.restriction](d)
    return d


def rungs() -> list[dict]:
    data = modern()
    return [rung(k, data) for k in range(len(LIFTS) + 1)]


def caption(k: int) -> str:
    return f"{k} Whitted: all seven" if k == 0 else f"{k} {LIFTS[k - 1].caption}"


def flatten(d: dict, prefix: str = "") -> dict:
    """``{"render.max_depth": 2, ...}``: nested tables joined by dots, lists kept whole."""
    out = {}
    for key, value in d.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, path + "."))
        else:
            out[path] = value
    return out


def changed(a: dict, b: dict) -> set[str]:
    """The flattened keys whose values differ between scene dicts a and b."""
    fa, fb = flatten(a), flatten(b)
    return {k for k in fa.keys() | fb.keys() if fa.get(k) != fb.get(k)}


def render_rungs(size=None, spp=None, photons=None, threads=None, log=print) -> list:
    """Render every rung; a line per rung to ``log``. Returns the RenderResults."""
    ds = rungs()
    for d in (ds[0], ds[-1]):  # load the kernels first, so no rung's seconds count that
        render(d, size=(8, 8), spp=1, photons=1000, threads=threads)
    results = []
    for k, d in enumerate(ds):
        res = render(d, size=size, spp=spp, photons=photons, threads=threads)
        log(f"rung {k} ({d['render']['integrator']}): {res.seconds:.1f} s, "
            f"{res.rays:,} rays  {caption(k)}")
        results.append(res)
    return results


def grid_png(results, path: Path, exposure: float) -> None:
    """The eight images in a 4x2 grid at their own pixel size, a caption under each,
    stored as a 256-colour palette PNG so the file stays small."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from PIL import Image

    h, w = results[0].xyz.shape[:2]
    cap, dpi, cols = 22, 100, 4
    rows = -(-len(results) // cols)
    fig = plt.figure(figsize=(cols * w / dpi, rows * (h + cap) / dpi), dpi=dpi,
                     facecolor="white")
    for k, res in enumerate(results):
        r, c = divmod(k, cols)
        bottom = 1 - (r + 1) * (h + cap) / (rows * (h + cap))
        ax = fig.add_axes([c / cols, bottom + cap / (rows * (h + cap)), 1 / cols,
                           h / (rows * (h + cap))])
        ax.imshow(res.to_srgb(exposure), interpolation="nearest")
        ax.set_axis_off()
        fig.text((c + 0.5) / cols, bottom + 0.45 * cap / (rows * (h + cap)), caption(k),
                 ha="center", va="center", fontsize=max(6, min(11, w / 30)))
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, facecolor="white")
    plt.close(fig)
    buf.seek(0)
    Image.open(buf).convert("RGB").save(path, optimize=True)


def table_md(results) -> str:
    lines = ["| rung | restriction lifted | what it adds | seconds | rays |",
             "| --- | --- | --- | ---: | ---: |",
             f"| {caption(0)} | none (Whitted 1980: point lights, constant coefficients, "
             f"Phong highlights, direct light only, no dispersion, ambient, depth 2) | "
             f"The baseline: hard shadows, Phong spots, a flat ambient grey on the ceiling "
             f"and in the shadows, and a black prism. | "
             f"{results[0].seconds:.2f} | {results[0].rays:,} |"]
    for k, (lift, res) in enumerate(zip(LIFTS, results[1:]), start=1):
        lines.append(f"| {caption(k)} | ({lift.restriction}) {lift.name} | {lift.adds} | "
                     f"{res.seconds:.2f} | {res.rays:,} |")
    return "\n".join(lines) + "\n"


def write_outputs(results, out: Path, exposure: float) -> tuple[Path, Path]:
    out.mkdir(parents=True, exist_ok=True)
    png, md = out / "ladder.png", out / "ladder.md"
    grid_png(results, png, exposure)
    h, w = results[0].xyz.shape[:2]
    md.write_text(f"# The restrictions ladder\n\n`python demos/ladder.py`: scene `{SCENE}`, "
                  f"{w}x{h}, {results[0].spp} spp, the same exposure "
                  f"({exposure:+.1f} stops) for every rung. Seconds: 2 CPU cores, Warp.\n\n"
                  f"![the ladder](ladder.png)\n\n" + table_md(results), encoding="utf-8")
    return png, md


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", nargs=2, type=int, metavar=("W", "H"), default=None,
                    help="image size (default the scene's, 320x240)")
    # rung 7's caustics of the lamp through mirror and prism stay grainy below ~200 spp
    ap.add_argument("--spp", type=int, default=256, help="samples per pixel (default 256)")
    ap.add_argument("--photons", type=int, default=8_000_000,
                    help="photons of rung 7's light tracer (default 8M)")
    ap.add_argument("--threads", type=int, default=None, help="worker threads")
    ap.add_argument("--out", type=Path, default=ROOT / "results", help="output folder")
    args = ap.parse_args(argv)
    results = render_rungs(tuple(args.size) if args.size else None, args.spp, args.photons,
                           args.threads)
    exposure = float(modern()["render"].get("exposure_stops", 0.0))
    png, md = write_outputs(results, args.out, exposure)
    print(f"wrote {png} ({png.stat().st_size // 1024} KB) and {md}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
