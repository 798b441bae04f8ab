"""Ray diagrams: a plane section of a scene's optics with traced rays, one colour a wavelength.

The outlines are the packed shapes' level sets ``g(q) ≤ 0`` (:mod:`.sections`), sampled on a
grid over the section plane and contoured at 0, so curved faces are drawn smooth and flat
faces straight. Planes (mirrors, screens) are drawn as lines; triangle meshes are not drawn.
The rays are :func:`spectral.optics_bench.trace.trace_paths`: the renderer's own funcs.

Each wavelength is drawn in the colour of monochromatic light of that wavelength: its CIE
1931 XYZ, linear sRGB, desaturated into the gamut at constant luminance (the project's gamut
policy, :func:`spectral.physics.display.gamut_map`), scaled to a maximum channel of 1 and
sRGB-encoded. The PNG is written through :func:`spectral.output.atomic_write`.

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

from kernels.codes import SHAPE_HALFSPACE, SHAPE_PLANE
from spectral.errors import UserError
from spectral.optics_bench.sections import bound_radius, level, packed_shapes
from spectral.optics_bench.trace import PathTracer, _as_scene
from spectral.output import atomic_write
from spectral.scene import BeamLight

__all__ = ["wavelength_rgb", "ray_bundle", "default_bundle", "draw_diagram", "PLANES", "Fan"]

#: plane name → (axis drawn horizontally, axis drawn vertically, axis normal to the plane)
PLANES = {"xy": (0, 1, 2), "xz": (0, 2, 1), "yz": (1, 2, 0), "zy": (2, 1, 0)}

_BG = "#101014"


def wavelength_rgb(wavelength_nm: float) -> tuple[float, float, float]:
    """Display sRGB (each in [0, 1]) of monochromatic light of ``wavelength_nm``.

    Examples
    --------
    >>> r, g, b = wavelength_rgb(650.0)
    >>> r > 0.99 and g < 0.1 < b < 0.5  # red, desaturated towards the grey of its luminance
    True
    """
    from spectral.physics.colour import encode_srgb, xyz_to_linear_srgb  # colour-science: lazy
    from spectral.physics.display import gamut_map
    from spectral.physics.spectrum import WAVELENGTHS_NM, cmf_table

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
    for light in loaded.model.lights:
        if isinstance(light, BeamLight):
            width = 2.0 * light.radius if light.shape == "round" else light.width
            return np.array(light.origin, float), np.array(light.direction, float), \
                Fan("parallel", width, 7)
    cam = loaded.model.camera
    d = np.subtract(cam.look_at, cam.eye)
    return np.array(cam.eye, float), d, Fan("angle", 0.8 * cam.fov_deg, 9)


# --------------------------------------------------------------------------- drawing

def _plane_point(u, v, plane: str, offset: float):
    iu, iv, iw = PLANES[plane]
    p = np.zeros(np.broadcast(u, v).shape + (3,))
    p[..., iu], p[..., iv], p[..., iw] = u, v, offset
    return p


def _polyline(path, plane: str, reach: float) -> np.ndarray:
    iu, iv, _ = PLANES[plane]
    pts = [path.origin]
    for e in path.events:
        if e.kind == "escape":
            pts.append(e.point + reach * e.direction_in)
        else:
            pts.append(e.point)
    return np.array(pts)[:, [iu, iv]]


@dataclass(frozen=True)
class _Section:
    """What a diagram draws: the optics the plane cuts and the rays traced at each wavelength."""

    shapes: list
    paths: list
    origins: np.ndarray
    lams: list
    plane: str
    offset: float


def draw_diagram(scene, out, plane: str = "xy", wavelengths_nm: Sequence[float] = (450, 550, 650),
                 fan: Fan | str | None = None, origin=None, direction=None,
                 branch="refract", max_events: int = 32, precision: str = "float32",
                 title: str | None = None, notes: Sequence[str] = (),
                 extent: tuple[float, float, float, float] | None = None,
                 inset: tuple[float, float, float, float] | None = None,
                 dpi: int = 110, width_in: float = 8.0) -> Path:
    """Draw a plane section of ``scene`` with a bundle of traced rays; write a PNG to ``out``
    and return it as a Path.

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
        The bundle (``"parallel,0.2,9"``, ``"angle,10,9"``); default from the scene.
    origin, direction : sequence of 3 floats, optional
        The central ray; default from the scene (:func:`default_bundle`).
    branch, max_events, precision
        As :func:`spectral.trace_path`.
    title : str, optional
        Default: the scene's name and description.
    notes : sequence of str
        Lines written in the lower left corner (measured values, say).
    extent : (umin, umax, vmin, vmax), optional
        The window in metres; default fits the optics, the ray origins and the rays leaving.
    inset : (umin, umax, vmin, vmax), optional
        A region drawn again, magnified, in the lower right corner.
    """
    plt = _pyplot()
    loaded, sec = _trace_section(scene, plane, wavelengths_nm, fan, origin, direction, branch,
                                 max_events, precision)
    if extent is None:
        extent = _fit_extent(sec.shapes, sec.paths, sec.origins, plane, sec.offset)
    fig, ax = _figure(plt, extent, width_in, dpi)
    reach = 2.0 * math.hypot(extent[1] - extent[0], extent[3] - extent[2])
    _draw_content(ax, sec, extent, reach, lw=0.9)
    _annotate(ax, loaded, sec, title, notes)
    if inset is not None:
        _draw_inset(ax, sec, inset, reach)
    return _save(plt, fig, Path(out))


def _pyplot():
    """matplotlib's pyplot on the Agg backend, or a UserError saying how to install it."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise UserError("diagrams need matplotlib: pip install 'spectral-tracer[plot]'") from None
    return plt


def _trace_section(scene, plane, wavelengths_nm, fan, origin, direction, branch, max_events,
                   precision):
    """The loaded scene and its :class:`_Section`: the bundle (the scene's, unless given)
    traced at every wavelength, and the optics to outline (lights' own shapes left out)."""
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
    shapes = [s for s in packed_shapes(tracer.packed) if s["light"] < 0]
    paths = tracer.trace(np.repeat(origins, len(lams), 0), np.repeat(dirs, len(lams), 0),
                         np.tile(lams, len(origins)), max_events=max_events, branch=branch)
    return loaded, _Section(shapes, paths, origins, lams, plane, float(o0[PLANES[plane][2]]))


def _figure(plt, extent, width_in: float, dpi: int):
    """A figure as wide as ``width_in``, as tall as the window's aspect asks (3-9 in)."""
    umin, umax, vmin, vmax = extent
    aspect = (vmax - vmin) / (umax - umin)
    fig, ax = plt.subplots(figsize=(width_in, float(np.clip(width_in * aspect, 3.0, 9.0)) + 0.8),
                           dpi=dpi)
    fig.patch.set_facecolor(_BG)
    return fig, ax


def _annotate(ax, loaded, sec: _Section, title, notes) -> None:
    """Legend (one colour a wavelength), axis labels, title and notes."""
    for lam in sec.lams:
        ax.plot([], [], color=wavelength_rgb(lam), lw=2, label=f"{lam:g} nm")
    ax.legend(loc="upper right", fontsize=8, frameon=False, labelcolor="#dddddd")
    iu, iv, _ = PLANES[sec.plane]
    ax.set_xlabel(f"{'xyz'[iu]} (m)", color="#bbbbbb")
    ax.set_ylabel(f"{'xyz'[iv]} (m)", color="#bbbbbb")
    info = loaded.model.scene
    ax.set_title(title if title is not None else (info.name or str(loaded.source))
                 + (f": {info.description}" if info.description else ""),
                 color="#dddddd", fontsize=9, wrap=True)
    if notes:
        ax.text(0.01, 0.02, "\n".join(notes), transform=ax.transAxes, color="#dddddd",
                fontsize=7.5, va="bottom", ha="left", family="monospace")


def _draw_inset(ax, sec: _Section, inset, reach: float) -> None:
    """``inset`` drawn again, magnified, in the lower right corner."""
    sub = ax.inset_axes([0.6, 0.03, 0.38, 0.3])
    _draw_content(sub, sec, inset, reach, lw=0.7)
    sub.set_aspect("auto")  # stretched across the rays, so the foci separate
    sub.set_xticks([])
    sub.set_yticks([])
    sub.set_title("magnified (stretched across)", color="#bbbbbb", fontsize=7)
    ax.indicate_inset_zoom(sub, edgecolor="#cccccc")


def _save(plt, fig, out: Path) -> Path:
    """The PNG, written atomically (a temporary file renamed into place)."""
    try:
        fig.tight_layout()
        with atomic_write(out) as tmp:
            fig.savefig(tmp, format="png", facecolor=_BG)
    finally:
        plt.close(fig)
    return out


def _fit_extent(shapes, paths, origins, plane, offset):
    """The optics cut by the plane, where the rays start, and the rays leaving as far again
    as they came."""
    iu, iv, iw = PLANES[plane]
    pts = [origins[:, [iu, iv]]]
    for s in shapes:
        if s["kind"] in (SHAPE_PLANE, SHAPE_HALFSPACE):   # unbounded: the rays set the box
            continue
        r = bound_radius(s["kind"], s["a"], s["b"]) * s["scale"]
        if abs(s["center"][iw] - offset) >= r:
            continue
        # the section's own box, from a coarse grid over the bounding circle
        c = s["center"][[iu, iv]]
        U, V = np.meshgrid(np.linspace(c[0] - r, c[0] + r, 201), np.linspace(c[1] - r, c[1] + r, 201))
        q = (_plane_point(U, V, plane, offset) - s["center"]) @ s["rot"] / s["scale"]
        inside = level(s["kind"], s["a"], s["b"], q) <= 0.0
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


def _draw_content(ax, sec: _Section, extent, reach: float, lw: float) -> None:
    """Outlines and rays into ``ax`` over ``extent``."""
    plane, offset = sec.plane, sec.offset
    umin, umax, vmin, vmax = extent
    ax.set_facecolor(_BG)
    n = 700
    U, V = np.meshgrid(np.linspace(umin, umax, n), np.linspace(vmin, vmax, n))
    P = _plane_point(U, V, plane, offset)
    for s in sec.shapes:
        if s["kind"] == SHAPE_PLANE:
            _draw_plane(ax, s, plane, offset, extent)
            continue
        q = (P - s["center"]) @ s["rot"] / s["scale"]  # rotᵀ (p − c) / scale, row-wise
        g = level(s["kind"], s["a"], s["b"], q)
        if g.min() > 0.0:
            continue
        ax.contourf(U, V, g, levels=[g.min() - 1.0, 0.0], colors=["#6fa8dc"], alpha=0.18)
        if g.max() > 0.0:
            ax.contour(U, V, g, levels=[0.0], colors=["#9fc5e8"], linewidths=1.0)
    for k, path in enumerate(sec.paths):
        col = wavelength_rgb(sec.lams[k % len(sec.lams)])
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
