"""Ray diagrams: a plane section of a scene's optics with traced rays, one colour a wavelength.

The outlines come from the packed scene (:func:`spectral.device.pack.pack_scene`), i.e. from the
very shape records the kernels intersect: every analytic solid is a level set ``g(q) ≤ 0``
of a function of its local coordinates q (sphere ``|q| − r``; box and prism the largest of
their face planes; lens the largest of the rim and its two spherical caps), sampled on a
grid over the section plane and contoured at 0, so curved faces are drawn smooth and flat
faces straight. Planes (mirrors, screens) are drawn as lines; triangle meshes are not drawn.
The rays are :func:`spectral.optics_bench.trace.trace_paths`: the renderer's own funcs.

Each wavelength is drawn in the colour of monochromatic light of that wavelength: its CIE
1931 XYZ (:func:`spectral.physics.colour.cmf_table`), linear sRGB, desaturated into the gamut at
constant luminance (the project's gamut policy, :func:`spectral.physics.colour.gamut_map`), scaled to
a maximum channel of 1 and sRGB-encoded.

Public objects
--------------
:func:`wavelength_rgb`, :func:`ray_bundle`, :func:`default_bundle`, :func:`draw_diagram`,
:data:`PLANES`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from spectral.errors import UserError

__all__ = ["wavelength_rgb", "ray_bundle", "default_bundle", "draw_diagram", "PLANES", "Fan"]

#: plane name → (axis drawn horizontally, axis drawn vertically, axis normal to the plane)
PLANES = {"xy": (0, 1, 2), "xz": (0, 2, 1), "yz": (1, 2, 0), "zy": (2, 1, 0)}

# Shape kinds of kernels/structs.py (SHAPE_*), repeated here so this module needs no Warp.
_SPHERE, _PLANE, _BOX, _PRISM, _LENS = range(5)


def wavelength_rgb(wavelength_nm: float) -> tuple[float, float, float]:
    """Display sRGB (each in [0, 1]) of monochromatic light of ``wavelength_nm``.

    Examples
    --------
    >>> r, g, b = wavelength_rgb(650.0)
    >>> r > 0.99 and g < 0.1 < b < 0.5  # red, desaturated towards the grey of its luminance
    True
    """
    from spectral.physics.colour import cmf_table, encode_srgb, gamut_map, xyz_to_linear_srgb
    from spectral.physics.spectrum import WAVELENGTHS_NM

    lam = float(np.clip(wavelength_nm, WAVELENGTHS_NM[0], WAVELENGTHS_NM[-1]))
    cmf = cmf_table()
    xyz = np.array([np.interp(lam, WAVELENGTHS_NM, cmf[:, k]) for k in range(3)])
    if xyz[1] <= 0.0:
        return (0.0, 0.0, 0.0)
    rgb, _ = gamut_map(xyz_to_linear_srgb(xyz * (0.2 / xyz[1]))[None])  # keeps hue and Y
    rgb = rgb[0] / max(float(rgb[0].max()), 1e-12)
    return tuple(float(c) for c in encode_srgb(rgb))


@dataclass(frozen=True)
class Fan:
    """A bundle of rays: ``parallel`` rays across ``size`` metres, or an ``angle`` fan of
    ``size`` degrees from one point; ``count`` rays, centred on the central ray."""

    kind: str
    size: float
    count: int

    @classmethod
    def parse(cls, text: str) -> "Fan":
        """``"parallel,0.2,9"`` or ``"angle,10,9"``."""
        parts = [p.strip() for p in str(text).split(",")]
        try:
            kind, size, count = parts[0], float(parts[1]), int(parts[2])
        except (IndexError, ValueError):
            raise UserError(f"--fan takes KIND,SIZE,COUNT (parallel,0.2,9 or angle,10,9), "
                            f"got {text!r}") from None
        if kind not in ("parallel", "angle") or count < 1 or not size >= 0.0:
            raise UserError(f"--fan: KIND is parallel or angle, SIZE >= 0 and COUNT >= 1, "
                            f"got {text!r}")
        return cls(kind, size, count)


def ray_bundle(origin, direction, fan: Fan, plane: str = "xy"):
    """Origins and unit directions of ``fan`` around the central ray, spread in ``plane``."""
    o = np.asarray(origin, float)
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    normal = np.eye(3)[PLANES[plane][2]]
    side = np.cross(normal, d)
    if np.linalg.norm(side) < 1e-9:
        raise UserError(f"the central ray runs along the normal of the {plane} plane: "
                        "nothing to spread in the plane")
    side /= np.linalg.norm(side)
    s = np.linspace(-0.5, 0.5, fan.count) if fan.count > 1 else np.zeros(1)
    if fan.kind == "parallel":
        return o + np.outer(s * fan.size, side), np.tile(d, (fan.count, 1))
    a = np.radians(s * fan.size)
    dirs = np.cos(a)[:, None] * d + np.sin(a)[:, None] * side
    return np.tile(o, (fan.count, 1)), dirs


def default_bundle(loaded, plane: str = "xy") -> tuple[np.ndarray, np.ndarray, Fan]:
    """The central ray and fan a scene suggests: its first beam light (a parallel bundle as
    wide as the beam, 7 rays), else the camera's view (an angle fan over the field, 9 rays)."""
    from spectral.scene import BeamLight

    for light in loaded.model.lights:
        if isinstance(light, BeamLight):
            width = 2.0 * light.radius if light.shape == "round" else light.width
            return np.array(light.origin, float), np.array(light.direction, float), \
                Fan("parallel", width, 7)
    cam = loaded.model.camera
    d = np.subtract(cam.look_at, cam.eye)
    return np.array(cam.eye, float), d, Fan("angle", 0.8 * cam.fov_deg, 9)


# --------------------------------------------------------------------------- sections

def _level(kind: int, a: np.ndarray, b: np.ndarray, q: np.ndarray) -> np.ndarray:
    """g(q) ≤ 0 inside, for local coordinates q (..., 3) of the shape (kernels/geometry.py
    frames)."""
    if kind == _SPHERE:
        return np.linalg.norm(q, axis=-1) - a[0]
    if kind == _BOX:
        return np.max(np.abs(q) - a, axis=-1)
    if kind == _PRISM:
        side, height, length = a
        nl = np.array([-height, 0.5 * side, 0.0]) / math.hypot(height, 0.5 * side)
        nr = np.array([height, 0.5 * side, 0.0]) / math.hypot(height, 0.5 * side)
        apex = np.array([0.0, height, 0.0])
        return np.max(np.stack([-q[..., 1], q @ nl - nl @ apex, q @ nr - nr @ apex,
                                np.abs(q[..., 2]) - 0.5 * length]), axis=0)
    r1, r2, thick = a
    h = b[0]
    rho = np.hypot(q[..., 0], q[..., 1])

    def sag(r):
        if r == 0.0:
            return 0.0 * rho
        return np.sign(r) * (abs(r) - np.sqrt(np.maximum(r * r - rho * rho, 0.0)))

    return np.max(np.stack([rho - h, -0.5 * thick + sag(r1) - q[..., 2],
                            q[..., 2] - 0.5 * thick - sag(r2)]), axis=0)


def _bound_radius(kind: int, a: np.ndarray, b: np.ndarray) -> float:
    if kind == _SPHERE:
        return float(a[0])
    if kind == _BOX:
        return float(np.linalg.norm(a))
    if kind == _PRISM:
        return float(math.sqrt((a[0] / 2) ** 2 + a[1] ** 2 + (a[2] / 2) ** 2))
    return float(math.hypot(b[0], a[2] / 2 + max(abs(a[0]), abs(a[1]))))


def _shapes(packed) -> list[dict]:
    out = []
    for s in packed.scene.shapes.numpy()[:packed.scene.n_shapes]:
        out.append({"kind": int(s["kind"]), "material": int(s["material"]),
                    "center": np.array(s["center"], float),
                    "rot": np.array(s["rot"], float).reshape(3, 3),
                    "scale": float(s["scale"]), "a": np.array(s["a"], float),
                    "b": np.array(s["b"], float), "light": int(s["light"])})
    return out


def _plane_point(u, v, plane: str, offset: float):
    iu, iv, iw = PLANES[plane]
    p = np.zeros(np.broadcast(u, v).shape + (3,))
    p[..., iu], p[..., iv], p[..., iw] = u, v, offset
    return p


# --------------------------------------------------------------------------- drawing

def _polyline(path, plane: str, reach: float) -> np.ndarray:
    iu, iv, _ = PLANES[plane]
    pts = [path.origin]
    for e in path.events:
        if e.kind == "escape":
            pts.append(e.point + reach * e.direction_in)
        else:
            pts.append(e.point)
    return np.array(pts)[:, [iu, iv]]


def draw_diagram(scene, out, plane: str = "xy", wavelengths_nm: Sequence[float] = (450, 550, 650),
                 fan: Fan | str | None = None, origin=None, direction=None,
                 branch="refract", max_events: int = 32, precision: str = "float32",
                 title: str | None = None, notes: Sequence[str] = (),
                 extent: tuple[float, float, float, float] | None = None,
                 inset: tuple[float, float, float, float] | None = None,
                 dpi: int = 110, width_in: float = 8.0) -> Path:
    """Draw a plane section of ``scene`` with a bundle of traced rays and write a PNG.

    Parameters
    ----------
    scene : str, Path, dict or LoadedScene
    out : str or Path
        The PNG to write.
    plane : {"xy", "xz", "yz", "zy"}
        The section plane, through the central ray's origin.
    wavelengths_nm : sequence of float
        One colour each. The first segment of every ray, before any surface, is the same at
        every wavelength and is drawn white.
    fan : Fan or str, optional
        The bundle (``"parallel,0.2,9"``, ``"angle,10,9"``); default from the scene
        (:func:`default_bundle`).
    origin, direction : sequence of 3 floats, optional
        The central ray; default from the scene.
    branch : str or sequence
        As :func:`spectral.trace_path`.
    title : str, optional
        Default: the scene's name and description.
    notes : sequence of str
        Lines written in the lower left corner (measured values, say).
    extent : (umin, umax, vmin, vmax), optional
        The window in metres; default fits the optics, the ray origins and the rays leaving.
    inset : (umin, umax, vmin, vmax), optional
        A region drawn again, magnified, in the lower right corner.

    Returns
    -------
    Path
        ``out``.
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise UserError("diagrams need matplotlib: pip install 'spectral-tracer[plot]'") from None
    from spectral.optics_bench.trace import PathTracer, _as_scene

    if plane not in PLANES:
        raise UserError(f"plane must be one of {', '.join(PLANES)}, got {plane!r}")
    lams = [float(w) for w in wavelengths_nm]
    if not lams:
        raise UserError("give at least one wavelength")
    loaded = _as_scene(scene)
    o0, d0, fan0 = default_bundle(loaded, plane)
    o0 = o0 if origin is None else np.asarray(origin, float)
    d0 = d0 if direction is None else np.asarray(direction, float)
    fan = fan0 if fan is None else (Fan.parse(fan) if isinstance(fan, str) else fan)
    origins, dirs = ray_bundle(o0, d0, fan, plane)
    tracer = PathTracer(loaded, precision)
    iu, iv, iw = PLANES[plane]
    offset = float(o0[iw])
    shapes = [s for s in _shapes(tracer.packed) if s["light"] < 0]
    paths = tracer.trace(np.repeat(origins, len(lams), 0), np.repeat(dirs, len(lams), 0),
                         np.tile(lams, len(origins)), max_events=max_events, branch=branch)
    if extent is None:
        extent = _fit_extent(shapes, paths, origins, plane, offset)
    umin, umax, vmin, vmax = extent
    aspect = (vmax - vmin) / (umax - umin)
    fig, ax = plt.subplots(figsize=(width_in, float(np.clip(width_in * aspect, 3.0, 9.0)) + 0.8),
                           dpi=dpi)
    fig.patch.set_facecolor(_BG)
    reach = 2.0 * math.hypot(umax - umin, vmax - vmin)
    _draw_content(ax, shapes, paths, lams, plane, offset, extent, reach, lw=0.9)
    for lam in lams:
        ax.plot([], [], color=wavelength_rgb(lam), lw=2, label=f"{lam:g} nm")
    ax.legend(loc="upper right", fontsize=8, frameon=False, labelcolor="#dddddd")
    names = "xyz"
    ax.set_xlabel(f"{names[iu]} (m)", color="#bbbbbb")
    ax.set_ylabel(f"{names[iv]} (m)", color="#bbbbbb")
    info = loaded.model.scene
    ax.set_title(title if title is not None else (info.name or str(loaded.source))
                 + (f": {info.description}" if info.description else ""),
                 color="#dddddd", fontsize=9, wrap=True)
    if notes:
        ax.text(0.01, 0.02, "\n".join(notes), transform=ax.transAxes, color="#dddddd",
                fontsize=7.5, va="bottom", ha="left", family="monospace")
    if inset is not None:
        sub = ax.inset_axes([0.6, 0.03, 0.38, 0.3])
        _draw_content(sub, shapes, paths, lams, plane, offset, inset, reach, lw=0.7)
        sub.set_aspect("auto")  # stretched across the rays, so the foci separate
        sub.set_xticks([])
        sub.set_yticks([])
        sub.set_title("magnified (stretched across)", color="#bbbbbb", fontsize=7)
        ax.indicate_inset_zoom(sub, edgecolor="#cccccc")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, facecolor=_BG)
    plt.close(fig)
    return out


_BG = "#101014"


def _fit_extent(shapes, paths, origins, plane, offset):
    """The optics cut by the plane, where the rays start, and the rays leaving as far again
    as they came."""
    iu, iv, iw = PLANES[plane]
    pts = [origins[:, [iu, iv]]]
    for s in shapes:
        if s["kind"] == _PLANE:
            continue
        r = _bound_radius(s["kind"], s["a"], s["b"]) * s["scale"]
        if abs(s["center"][iw] - offset) >= r:
            continue
        # the section's own box, from a coarse grid over the bounding circle
        c = s["center"][[iu, iv]]
        U, V = np.meshgrid(np.linspace(c[0] - r, c[0] + r, 201), np.linspace(c[1] - r, c[1] + r, 201))
        q = (_plane_point(U, V, plane, offset) - s["center"]) @ s["rot"] / s["scale"]
        inside = _level(s["kind"], s["a"], s["b"], q) <= 0.0
        if inside.any():
            step = r / 100
            pts.append(np.array([[U[inside].min() - step, V[inside].min() - step],
                                 [U[inside].max() + step, V[inside].max() + step]]))
    for path in paths:
        hits = [e for e in path.events if e.kind != "escape"]
        if hits:
            run = np.linalg.norm(hits[0].point - path.origin)
            for e in path.events:
                if e.kind == "escape":
                    pts.append((e.point + run * e.direction_in)[None, [iu, iv]])
    pts = np.concatenate(pts)
    lo, hi = pts.min(0), pts.max(0)
    pad = 0.06 * (hi - lo).max()
    return (lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad)


def _draw_content(ax, shapes, paths, lams, plane, offset, extent, reach, lw) -> None:
    """Outlines and rays into ``ax`` over ``extent``."""
    umin, umax, vmin, vmax = extent
    ax.set_facecolor(_BG)
    n = 700
    U, V = np.meshgrid(np.linspace(umin, umax, n), np.linspace(vmin, vmax, n))
    P = _plane_point(U, V, plane, offset)
    for s in shapes:
        if s["kind"] == _PLANE:
            _draw_plane(ax, s, plane, offset, extent)
            continue
        q = (P - s["center"]) @ s["rot"] / s["scale"]  # rotᵀ (p − c) / scale, row-wise
        g = _level(s["kind"], s["a"], s["b"], q)
        if g.min() > 0.0:
            continue
        ax.contourf(U, V, g, levels=[g.min() - 1.0, 0.0], colors=["#6fa8dc"], alpha=0.18)
        if g.max() > 0.0:
            ax.contour(U, V, g, levels=[0.0], colors=["#9fc5e8"], linewidths=1.0)
    for k, path in enumerate(paths):
        col = wavelength_rgb(lams[k % len(lams)])
        for line in _branches(path, plane, reach):
            ax.plot(line[:2, 0], line[:2, 1], color="#f2f2f2", lw=lw, alpha=0.6)
            ax.plot(line[1:, 0], line[1:, 1], color=col, lw=lw, alpha=0.85)
    ax.set_xlim(umin, umax)
    ax.set_ylim(vmin, vmax)
    ax.set_aspect("equal")
    ax.tick_params(colors="#888888", labelsize=8)
    for sp in ax.spines.values():
        sp.set_color("#444444")


def _branches(path, plane: str, reach: float):
    """Polylines of a path: one for a single-branch path; per leaf for a tree (each event's
    chain of parents back to the origin)."""
    if path.branch != "tree":
        yield _polyline(path, plane, reach)
        return
    iu, iv, _ = PLANES[plane]
    ev = path.events
    children = {e.parent for e in ev}
    for i, e in enumerate(ev):
        if i in children:
            continue
        chain = []
        j = i
        while j >= 0:
            chain.append(j)
            j = ev[j].parent
        pts = [path.origin] + [ev[c].point for c in reversed(chain)]
        if e.kind == "escape":
            pts[-1] = e.point + reach * e.direction_in
        yield np.array(pts)[:, [iu, iv]]


def _draw_plane(ax, s: dict, plane: str, offset: float, extent) -> None:
    """A plane object's trace in the section plane: a line, clipped to its rectangle or disk
    when it has one, else to the window."""
    iu, iv, iw = PLANES[plane]
    c, rot = s["center"], s["rot"]
    nrm = rot[:, 1]
    w = np.eye(3)[iw]
    dirn = np.cross(nrm, w)
    if np.linalg.norm(dirn) < 1e-9:
        return  # the plane is the section plane itself
    dirn /= np.linalg.norm(dirn)
    # a point on both planes: solve n·p = n·c, w·p = offset, nearest to c
    A = np.stack([nrm, w, dirn])
    p0 = np.linalg.solve(A, np.array([nrm @ c, offset, dirn @ c]))
    span = 2.0 * math.hypot(extent[1] - extent[0], extent[3] - extent[2])
    t = np.linspace(-span, span, 4001)
    pts = p0 + np.outer(t, dirn)
    q = (pts - c) @ rot
    hx, hz, rad = s["a"]
    keep = np.ones(len(t), bool)
    if hx > 0.0:
        keep &= (np.abs(q[:, 0]) <= hx) & (np.abs(q[:, 2]) <= hz)
    if rad > 0.0:
        keep &= q[:, 0] ** 2 + q[:, 2] ** 2 <= rad * rad
    if keep.any():
        seg = pts[keep]
        ax.plot(seg[:, iu], seg[:, iv], color="#999999", lw=1.5)
