"""The optics bench: the path of one ray, event by event, from the renderer's own kernels.

:func:`trace_path` launches :func:`kernels.single_ray.trace_path_events`, which meets every
surface through the renderer's own surface event (:func:`kernels.interface.surface_event`:
Snell's law eq. (10), Fresnel, total internal reflection, the medium stack), and returns
the ordered events: point, incoming and outgoing direction, normal, kind (reflect, refract,
tir, absorb, escape), the indices on both sides, the Fresnel reflectance and the weight.

Precision
---------
``precision="float32"`` runs the renderer's modules as they are, on the scene as
:func:`spectral.device.pack.pack_scene` packs it; ``precision="float64"`` runs the float64
twin of the same source files (:mod:`spectral.optics_bench.float64`). In both, a ray leaving
a surface starts just past the error bound of its hit point (:func:`kernels.scene_query.
spawn_point`), which scales with the shape, not with the scene's units: millimetre optics in
a scene written in metres trace as accurately as the same optics in millimetres. Triangle
meshes are float32 in their BVHs (the 4-wide one or Warp's); the float64 path does not take
meshes.

References
----------
- [SHADING] The lecture on surface shading methods; eq. (10) is Snell's law
  n1·sin α1 = n2·sin α2.
"""

from __future__ import annotations

import numpy as np

from kernels.codes import EVENT_NAMES as EVENT_KINDS
from spectral import limits
from spectral.errors import ParameterError, UserError
from spectral.optics_bench import float64
from spectral.optics_bench.paths import PathEvent, RayPath
from spectral.scene import LoadedScene, MeshObject, load_scene

__all__ = ["trace_path", "trace_paths", "PathTracer", "RayPath", "PathEvent", "EVENT_KINDS",
           "PRECISIONS", "BRANCHES"]

PRECISIONS = ("float32", "float64")
BRANCHES = ("refract", "reflect", "tree")

EVENT_BYTES = 160    # a PathEvent in float64, rounded up: for the memory check
WAVELENGTH_NM = (360.0, 830.0)

def _modules(precision: str):
    if precision == "float32":
        import kernels.single_ray
        import spectral.device.pack

        return kernels.single_ray, spectral.device.pack
    return float64.modules()


# --------------------------------------------------------------------------- results

# --------------------------------------------------------------------------- tracing

def _as_scene(scene) -> LoadedScene:
    return scene if isinstance(scene, LoadedScene) else load_scene(scene)


def _branch_codes(branch) -> tuple[str, list[int], int, bool]:
    """(label, per-split choices, default choice, tree) from the ``branch`` argument; a
    choice is the kernel's BRANCH_* code, 0 reflect and 1 refract."""
    if isinstance(branch, str):
        if branch not in BRANCHES:
            raise ParameterError("branch", branch, f"one of {', '.join(BRANCHES)} or a list "
                                 "of 'refract'/'reflect' per split")
        return branch, [], int(branch != "reflect"), branch == "tree"
    try:
        seq = list(branch)
    except TypeError:
        seq = []
    bad = [b for b in seq if b not in ("refract", "reflect")]
    if bad or not seq:
        raise ParameterError("branch", branch, f"one of {', '.join(BRANCHES)} or a list "
                             "of 'refract'/'reflect' per split")
    return ",".join(seq), [int(b == "refract") for b in seq], 1, False


def _rays(origins, directions, wavelengths_nm):
    """Origins (n, 3), directions (n, 3) and wavelengths (n,), broadcast against each other."""
    o = _floats("origin", origins, 2)
    d = _floats("direction", directions, 2)
    lam = _floats("wavelength_nm", wavelengths_nm, 1)
    for name, a, value in (("origin", o, origins), ("direction", d, directions)):
        if a.ndim != 2 or a.shape[-1] != 3:
            raise ParameterError(name, value, "three numbers x, y, z (or an (n, 3) array)")
    if lam.ndim != 1:
        raise ParameterError("wavelength_nm", wavelengths_nm, "a number or a list of numbers")
    n = max(len(o), len(d), len(lam))
    try:
        return (np.broadcast_to(o, (n, 3)), np.broadcast_to(d, (n, 3)),
                np.broadcast_to(lam, (n,)))
    except ValueError:
        raise UserError(f"{len(o)} origins, {len(d)} directions and {len(lam)} wavelengths do "
                        "not broadcast (give one, or the same number of each)") from None


def _polarisation(stokes, frame, n: int):
    S = np.atleast_2d(np.asarray(stokes, np.float64))
    x = np.atleast_2d(np.asarray(frame, np.float64))
    if S.shape[-1] != 4 or not np.all(np.isfinite(S)):
        raise ParameterError("stokes", stokes, "4 finite numbers (I, Q, U, V)")
    if x.shape[-1] != 3 or not np.all(np.isfinite(x)) or np.any(np.linalg.norm(x, axis=1) == 0):
        raise ParameterError("frame", frame, "a non-zero vector x, y, z")
    if np.any(S[:, 0] < np.linalg.norm(S[:, 1:], axis=1) * (1 - 1e-12)):
        raise ParameterError("stokes", stokes, "real light: I >= sqrt(Q² + U² + V²)")
    try:
        return np.broadcast_to(S, (n, 4)), np.broadcast_to(x, (n, 3))
    except ValueError:
        raise UserError(f"{len(S)} Stokes vectors for {n} rays (give one, or one per "
                        "ray)") from None


def _floats(name: str, value, ndim: int) -> np.ndarray:
    """``value`` as a float64 array of at least ``ndim`` dimensions, or a ParameterError."""
    try:
        a = np.asarray(value, np.float64)
    except (TypeError, ValueError):
        what = "a number or a list of numbers" if ndim == 1 else "three numbers x, y, z"
        raise ParameterError(name, value, what) from None
    return np.atleast_2d(a) if ndim == 2 else np.atleast_1d(a)


def _check_rays(o, d, lam, max_events, min_weight) -> int:
    """The rays' values, ``max_events`` and ``min_weight``, checked as the command line
    checks them."""
    for name, a in (("origin", o), ("direction", d), ("wavelength_nm", lam)):
        bad = ~np.isfinite(a)
        if bad.any():
            raise ParameterError(name, float(a[bad][0]), "finite numbers")
    if np.any(np.linalg.norm(d, axis=1) == 0.0):
        raise ParameterError("direction", (0.0, 0.0, 0.0), "a non-zero vector")
    lo, hi = WAVELENGTH_NM
    out = (lam < lo) | (lam > hi)
    if np.any(out):
        raise ParameterError("wavelength_nm", float(lam[out][0]),
                             f"in {lo:g}-{hi:g} nm (the spectral grid)")
    if not (np.isfinite(min_weight) and min_weight >= 0.0):
        raise ParameterError("min_weight", min_weight, "a number >= 0")
    n = limits.integer("max_events", max_events)
    limits.check_memory(len(lam) * n * EVENT_BYTES, "max_events", n,
                        f"{len(lam)} ray(s) of {n} events")
    return n


class PathTracer:
    """A scene packed once for the path kernel in one precision; trace many rays with it.

    Parameters
    ----------
    scene : str, Path, dict or LoadedScene
        Anything :func:`spectral.load_scene` takes.
    precision : {"float32", "float64"}
    device : str
        Warp device.
    """

    def __init__(self, scene, precision: str = "float32", device: str = "cpu"):
        if precision not in PRECISIONS:
            raise ParameterError("precision", precision, f"one of {', '.join(PRECISIONS)}")
        self.loaded = _as_scene(scene)
        self.precision = precision
        self.device = device
        model = self.loaded.model
        if precision == "float64" and any(isinstance(o, MeshObject) for o in model.objects):
            raise UserError("precision float64 traces analytic shapes only (Warp's mesh BVH is "
                            "float32); use precision float32 for scenes with meshes",
                            source=self.loaded.source)
        self._path, pack = _modules(precision)
        from spectral.device.runtime import wp

        self._wp = wp
        self._float = np.float64 if precision == "float64" else np.float32
        self._vec3 = wp.vec3d if precision == "float64" else wp.vec3
        self._vec4 = wp.vec4d if precision == "float64" else wp.vec4
        packed = pack.pack_scene(self.loaded, device=device, width=1, height=1)
        self.packed = packed
        self._object_material = packed.object_materials
        self._pack = pack
        self._labels = self._material_labels()

    def _material_labels(self) -> dict[int, str]:
        """Packed material index → the material's name (``objects[i]`` for inline ones)."""
        objs = self.loaded.model.objects

        def name(i: int) -> str:
            return objs[i].material if isinstance(objs[i].material, str) else f"objects[{i}]"

        labels: dict[int, str] = {}
        for i, mat in sorted(self._object_material.items()):  # meshes included
            labels.setdefault(mat, name(i))
        return labels

    def start_media(self, origin) -> tuple[tuple[int, int, int, int], int]:
        """The media around ``origin`` (outermost first), as the renderer finds the camera's."""
        media, count = self._pack.media_around(self.loaded.model, self._object_material,
                                               np.asarray(origin, float))
        return tuple(int(media[k]) for k in range(4)), int(count)

    def trace_raw(self, origins, directions, wavelengths_nm, max_events: int = 32,
                  branch="refract", min_weight: float = 1e-6, stokes=(1.0, 0.0, 0.0, 0.0),
                  frame=(0.0, 1.0, 0.0)):
        """Launch the path kernel on many rays, the light starting with Stokes vector
        ``stokes`` in frame ``frame`` (made ⟂ the direction; one, or one per ray).

        Returns
        -------
        events : numpy.ndarray
            Structured array (n_rays, max_events) of the kernel's ``PathEvent`` fields.
        counts : numpy.ndarray
            Events written per ray.
        truncated : numpy.ndarray
            bool per ray.
        """
        wp = self._wp
        o, d, lam = _rays(origins, directions, wavelengths_nm)
        S, x = _polarisation(stokes, frame, len(lam))
        max_events = _check_rays(o, d, lam, max_events, min_weight)
        _, choices, default, tree = _branch_codes(branch)
        media = [self.start_media(p) for p in o]
        dev, f, K, n_rays = self.device, self._float, self._path, len(lam)
        events = wp.zeros((n_rays, int(max_events)), dtype=K.PathEvent, device=dev)
        counts = wp.zeros(n_rays, dtype=int, device=dev)
        trunc = wp.zeros(n_rays, dtype=int, device=dev)
        vec = lambda a, t: wp.array(a.astype(f), dtype=t, device=dev)  # noqa: E731
        wp.launch(K.trace_path_events, n_rays, device=dev, inputs=[
            self.packed.scene, vec(o, self._vec3), vec(d, self._vec3),
            vec(lam, wp.float64 if f is np.float64 else float),
            wp.array(np.array([m for m, _ in media], np.int32), dtype=wp.vec4i, device=dev),
            wp.array(np.array([c for _, c in media], np.int32), dtype=int, device=dev),
            vec(S, self._vec4), vec(x, self._vec3),
            wp.array(np.array(choices or [0], np.int32), dtype=int, device=dev),
            len(choices), default, int(tree), float(min_weight), events, counts, trunc])
        return events.numpy(), counts.numpy(), trunc.numpy().astype(bool)

    def trace(self, origins, directions, wavelengths_nm, max_events: int = 32,
              branch="refract", min_weight: float = 1e-6, stokes=(1.0, 0.0, 0.0, 0.0),
              frame=(0.0, 1.0, 0.0)) -> list[RayPath]:
        """Like :meth:`trace_raw`, as one :class:`RayPath` per ray."""
        ev, counts, trunc = self.trace_raw(origins, directions, wavelengths_nm, max_events,
                                           branch, min_weight, stokes, frame)
        label = _branch_codes(branch)[0]
        o, d, lam = _rays(origins, directions, wavelengths_nm)
        out = []
        for r in range(len(counts)):
            evs = [self._event(ev[r, k]) for k in range(counts[r])]
            out.append(RayPath(evs, o[r].copy(), d[r] / np.linalg.norm(d[r]), float(lam[r]),
                               self.precision, label, bool(trunc[r])))
        return out

    def _event(self, e) -> PathEvent:
        vec = lambda name: np.array(e[name], dtype=np.float64)  # noqa: E731
        mat = int(e["material"])
        return PathEvent(kind=EVENT_KINDS[int(e["kind"])], point=vec("point"),
                         direction_in=vec("d_in"), direction_out=vec("d_out"),
                         normal=vec("normal"), n_in=float(e["n_i"]), n_out=float(e["n_t"]),
                         fresnel=float(e["fresnel"]), weight=float(e["weight"]),
                         material="" if mat < 0 else self._labels.get(mat, f"material {mat}"),
                         parent=int(e["parent"]), depth=int(e["depth"]),
                         stokes=vec("stokes"), frame=vec("frame"))


def trace_paths(scene, origins, directions, wavelengths_nm, max_events: int = 32,
                branch="refract", precision: str = "float32", device: str = "cpu",
                min_weight: float = 1e-6, stokes=(1.0, 0.0, 0.0, 0.0),
                frame=(0.0, 1.0, 0.0)) -> list[RayPath]:
    """The paths of many rays in one launch (origins, directions, wavelengths and Stokes
    vectors broadcast). See :func:`trace_path` for the arguments.
    """
    _check_rays(*_rays(origins, directions, wavelengths_nm), max_events, min_weight)  # first
    _branch_codes(branch)
    return PathTracer(scene, precision, device).trace(origins, directions, wavelengths_nm,
                                                      max_events, branch, min_weight, stokes,
                                                      frame)


def trace_path(scene, origin, direction, wavelength_nm: float, max_events: int = 32,
               branch="refract", precision: str = "float32", device: str = "cpu",
               min_weight: float = 1e-6, stokes=(1.0, 0.0, 0.0, 0.0),
               frame=(0.0, 1.0, 0.0)) -> RayPath:
    """The ordered events of one ray, computed by the renderer's Warp funcs.

    Parameters
    ----------
    scene : str, Path, dict or LoadedScene
        A built-in scene name, a TOML path, a scene dict or a loaded scene.
    origin, direction : sequence of 3 floats
        Where the ray starts (m) and where it goes (normalised here). The media around the
        origin are found as the renderer finds the camera's.
    wavelength_nm : float
        Vacuum wavelength, 360-830 nm.
    max_events : int
        At most this many events; the path says ``truncated`` if it had more.
    branch : {"refract", "reflect", "tree"} or sequence of them
        At a split at glass follow the refracted ray, the reflected one, or both (the tree:
        each event names its ``parent``; branches under ``min_weight`` are dropped). A
        sequence such as ``["refract", "reflect", "refract"]`` chooses per split, then
        refracts.
    precision : {"float32", "float64"}
        float32 is the renderer's arithmetic; float64 the same source built in float64 (see
        the module docstring).
    device : str
        Warp device.
    min_weight : float
        Tree mode: the weight under which a branch is not followed.
    stokes, frame : sequence of 4 floats, sequence of 3 floats
        The light's Stokes vector (I, Q, U, V) at the origin (unpolarised by default) and its
        frame's x axis (made perpendicular to the direction): every event reports the Stokes
        vector of the light leaving it (:class:`PathEvent`).

    Returns
    -------
    RayPath
        A sequence of :class:`PathEvent`.

    Examples
    --------
    >>> p = trace_path({"materials": {"g": {"kt": 1.0, "ior": 1.5}}, "objects": [
    ...     {"type": "sphere", "radius": 1.0, "material": "g"}]}, (0, 0, 5), (0, 0, -1), 550.0)
    >>> p.kinds, round(p[0].fresnel, 4)
    (['refract', 'refract', 'escape'], 0.04)
    """
    return trace_paths(scene, [origin], [direction], [wavelength_nm], max_events, branch,
                       precision, device, min_weight, [stokes], [frame])[0]
