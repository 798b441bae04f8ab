"""The optics bench: the path of one ray, event by event, from the renderer's own kernels.

:func:`trace_path` launches :func:`kernels.path.trace_path_events`, which meets every surface
with the same ``@wp.func`` s as the Whitted renderer (``intersect_scene``, ``refract_dir``,
eq. (10), ``fresnel_dielectric``, ``material_ior4`` and the medium stack), and returns the
ordered events: point, incoming and outgoing direction, normal, kind (reflect, refract, tir,
absorb, escape), the indices on both sides, the Fresnel reflectance and the weight.

Precision
---------
``precision="float32"`` runs the renderer's modules as they are, on the scene as
:func:`spectral.pack.pack_scene` packs it (ray offset ``ray_eps`` = 1e-5, scaled by the hit's
coordinates). ``precision="float64"`` runs a float64 twin built from the *same source files*
by one substitution of types (:func:`float64_source`): in ``kernels/structs.py``,
``geometry.py``, ``optics.py``, ``spectra.py``, ``scene_query.py`` and ``path.py`` the
working-precision spellings ``float``, ``wp.vec2/3/4`` and ``wp.mat33`` become
``wp.float64``, ``wp.vec2d/3d/4d`` and ``wp.mat33d``, float literals and ``wp.pi`` become
``wp.float64(...)``, and the sized spellings (``wp.float32``, ``wp.vec3f``) are kept. The
packer (``spectral/pack.py``) gets the same treatment for its vector constructors and
``dtype=float``, so the scene's coefficients (Sellmeier B, C; radii; rotations) reach the
kernel unrounded. The generated modules are written under Warp's kernel cache and imported
as ``_spectral_f64.*``; Warp compiles them once, like any module. float64 traces use a ray
offset of 1e-10 (the float32 offset exists to clear float32 rounding). Triangle meshes are
float32 in Warp's BVH; the float64 path does not take meshes.

Warp generic functions (``typing.Any`` arguments) were the other candidate. They do not reach
structs (``SceneK``, ``ShapeK``, ``Hit`` have one concrete type each), and float literals in
a generic function stay float32, so every func of the renderer would have had to be rewritten
with ``T(1.0)`` casts; the substitution leaves the renderer's source as it is.

Public objects
--------------
:func:`trace_path`, :func:`trace_paths`, :class:`PathTracer`, :class:`RayPath`,
:class:`PathEvent`, :data:`EVENT_KINDS`, :data:`PRECISIONS`, :func:`float64_source`.

References
----------
- [SHADING] The lecture on surface shading methods; eq. (10) is Snell's law
  n1·sin α1 = n2·sin α2.
"""

from __future__ import annotations

import ast
import hashlib
import importlib
import importlib.util
import json
import os
import sys
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np

from spectral.errors import UserError
from spectral.scene import Box, Lens, LoadedScene, MeshObject, Plane, Prism, Sphere, load_scene

__all__ = ["trace_path", "trace_paths", "PathTracer", "RayPath", "PathEvent", "EVENT_KINDS",
           "PRECISIONS", "BRANCHES", "float64_source"]

EVENT_KINDS = ("reflect", "refract", "tir", "absorb", "escape")
"""Event kinds, indexed by the kernel's ``EVENT_*`` codes."""

PRECISIONS = ("float32", "float64")
BRANCHES = ("refract", "reflect", "tree")

#: Ray offset off a surface, in units of (1 + max |coordinate|), per precision; float32 is
#: the renderer's own ``pack_scene`` value.
RAY_EPS = {"float32": 1.0e-5, "float64": 1.0e-10}

_KERNEL_MODULES = ("codes", "structs", "rng", "spectra", "optics", "geometry", "scene_query",
                   "interface", "single_ray")
_F64_PACKAGE = "_spectral_f64"

# --------------------------------------------------------------------------- float64 twin

_VECTOR_TYPES = {"vec2": "vec2d", "vec3": "vec3d", "vec4": "vec4d", "mat22": "mat22d",
                 "mat33": "mat33d", "mat44": "mat44d", "quat": "quatd"}


def _wp_attr(name: str) -> ast.Attribute:
    return ast.Attribute(value=ast.Name(id="wp", ctx=ast.Load()), attr=name, ctx=ast.Load())


def _f64_call(arg: ast.expr) -> ast.Call:
    return ast.Call(func=_wp_attr("float64"), args=[arg], keywords=[])


class _Retype(ast.NodeTransformer):
    """The type substitution, on the syntax tree (so strings and comments are never touched).

    ``kernel=True``: Warp source, where ``float`` and float literals are types to change;
    ``kernel=False``: host source (the packer), where only Warp vector types, ``dtype=float``
    and the imports of ``kernels`` change.
    """

    def __init__(self, kernel: bool):
        self.kernel = kernel

    def visit_ImportFrom(self, node: ast.ImportFrom):
        if node.module == "kernels":
            node.module = _F64_PACKAGE
        elif node.module and node.module.startswith("kernels."):
            node.module = _F64_PACKAGE + node.module[len("kernels"):]
        return node

    def visit_Attribute(self, node: ast.Attribute):
        self.generic_visit(node)
        if isinstance(node.value, ast.Name) and node.value.id == "wp":
            if node.attr in _VECTOR_TYPES:
                return _wp_attr(_VECTOR_TYPES[node.attr])
            if self.kernel and node.attr in ("pi", "tau", "e"):
                return _f64_call(node)
        return node

    def visit_Name(self, node: ast.Name):
        if self.kernel and node.id == "float" and isinstance(node.ctx, ast.Load):
            return _wp_attr("float64")
        return node

    def visit_keyword(self, node: ast.keyword):
        self.generic_visit(node)
        if node.arg == "dtype" and isinstance(node.value, ast.Name) and node.value.id == "float":
            node.value = _wp_attr("float64")
        return node

    def visit_UnaryOp(self, node: ast.UnaryOp):
        # −1.0 is one literal, so wp.constant(−1.0) stays a constant expression.
        if (self.kernel and isinstance(node.op, ast.USub) and isinstance(node.operand, ast.Constant)
                and type(node.operand.value) is float):
            return _f64_call(ast.Constant(-node.operand.value))
        self.generic_visit(node)
        return node

    def visit_Constant(self, node: ast.Constant):
        if self.kernel and type(node.value) is float:
            return _f64_call(node)
        return node


def float64_source(source: str, kernel: bool = True) -> str:
    """The float64 twin of a module's source, by the substitution of the module docstring.

    Parameters
    ----------
    source : str
        Python source of a kernel module (``kernel=True``) or of the packer (``False``).
    kernel : bool
        Whether ``float`` and float literals are Warp types to change.

    Returns
    -------
    str
        The substituted source (comments dropped, docstrings kept).

    Examples
    --------
    >>> print(float64_source("def f(x: float) -> wp.vec3:\\n    return wp.vec3(x * 2.0)"), end="")
    def f(x: wp.float64) -> wp.vec3d:
        return wp.vec3d(x * wp.float64(2.0))
    """
    tree = _Retype(kernel).visit(ast.parse(source))
    return ast.unparse(ast.fix_missing_locations(tree)) + "\n"


_F64_LOCK = threading.Lock()


def _float64_modules():
    """Generate (once per process) and import the float64 twins; returns (path, pack)."""
    with _F64_LOCK:
        if f"{_F64_PACKAGE}.single_ray" in sys.modules:
            return (sys.modules[f"{_F64_PACKAGE}.single_ray"],
                    sys.modules[f"{_F64_PACKAGE}.pack"])
        from spectral._warp import wp
        import kernels
        import spectral.pack

        kdir = Path(kernels.__file__).parent
        sources = {f"{m}.py": float64_source((kdir / f"{m}.py").read_text("utf-8"))
                   for m in _KERNEL_MODULES}
        sources["pack.py"] = float64_source(Path(spectral.pack.__file__).read_text("utf-8"),
                                            kernel=False)
        sources["__init__.py"] = '"""float64 twins generated by spectral.bench_optics."""\n'
        digest = hashlib.sha256("".join(k + v for k, v in sorted(sources.items()))
                                .encode()).hexdigest()[:16]
        root = Path(wp.config.kernel_cache_dir or Path.home() / ".cache" / "warp")
        pkg = root / "spectral_f64_src" / digest / _F64_PACKAGE
        pkg.mkdir(parents=True, exist_ok=True)
        for name, text in sources.items():
            target = pkg / name
            if not target.is_file() or target.read_text("utf-8") != text:
                tmp = pkg / f".{name}.{os.getpid()}.tmp"
                tmp.write_text(text, "utf-8")
                os.replace(tmp, target)  # atomic: other processes see the old or new file
        spec = importlib.util.spec_from_file_location(
            _F64_PACKAGE, pkg / "__init__.py", submodule_search_locations=[str(pkg)])
        module = importlib.util.module_from_spec(spec)
        sys.modules[_F64_PACKAGE] = module
        spec.loader.exec_module(module)
        return (importlib.import_module(f"{_F64_PACKAGE}.single_ray"),
                importlib.import_module(f"{_F64_PACKAGE}.pack"))


def _modules(precision: str):
    if precision == "float32":
        import kernels.single_ray
        import spectral.pack

        return kernels.single_ray, spectral.pack
    return _float64_modules()


# --------------------------------------------------------------------------- results

@dataclass(frozen=True)
class PathEvent:
    """One event of a ray's path.

    Attributes
    ----------
    kind : str
        ``"reflect"``, ``"refract"``, ``"tir"`` (total internal reflection), ``"absorb"``
        (an opaque surface ends the path) or ``"escape"`` (nothing more is hit).
    point : numpy.ndarray
        Hit point (m); for an escape, where the escaping ray started.
    direction_in, direction_out : numpy.ndarray
        Unit directions before and after; ``direction_out`` is 0 for an absorption.
    normal : numpy.ndarray
        Unit surface normal on the incident side (0 for an escape).
    n_in, n_out : float
        Index of refraction at the wavelength on the incident and on the far side.
    fresnel : float
        Unpolarised Fresnel reflectance R at the interface; 1 under TIR.
    weight : float
        Throughput of the outgoing ray: product of the branch weights R·Kt or (1 − R)·Kt and
        of the absorption along the way.
    material : str
        The surface's material (its name, or ``objects[i]`` for an inline one); ``""`` for an
        escape.
    parent : int
        Index of the event whose outgoing ray this event's ray is; −1 for the first.
    depth : int
        Surfaces met before this one.
    """

    kind: str
    point: np.ndarray
    direction_in: np.ndarray
    direction_out: np.ndarray
    normal: np.ndarray
    n_in: float
    n_out: float
    fresnel: float
    weight: float
    material: str
    parent: int
    depth: int

    def as_dict(self) -> dict:
        out = {}
        for k, v in self.__dict__.items():
            out[k] = [float(c) for c in v] if isinstance(v, np.ndarray) else v
        return out


@dataclass
class RayPath:
    """The ordered events of one ray (a sequence: ``len``, indexing and iteration work).

    ``truncated`` is True when ``max_events`` (or the kernel's stack) ended the path before
    it escaped or was absorbed.
    """

    events: list[PathEvent]
    origin: np.ndarray
    direction: np.ndarray
    wavelength_nm: float
    precision: str
    branch: str
    truncated: bool = False

    def __len__(self) -> int:
        return len(self.events)

    def __getitem__(self, i):
        return self.events[i]

    def __iter__(self) -> Iterator[PathEvent]:
        return iter(self.events)

    @property
    def kinds(self) -> list[str]:
        return [e.kind for e in self.events]

    def as_dict(self) -> dict:
        return {"origin": [float(c) for c in self.origin],
                "direction": [float(c) for c in self.direction],
                "wavelength_nm": self.wavelength_nm, "precision": self.precision,
                "branch": self.branch, "truncated": self.truncated,
                "events": [e.as_dict() for e in self.events]}

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.as_dict(), indent=indent)

    def table(self) -> str:
        """A fixed-width text table, one event a line."""
        head = (f"{'#':>3} {'kind':<8} {'point (m)':<32} {'direction out':<29} "
                f"{'n_in':>8} {'n_out':>8} {'R':>8} {'weight':>8}  material")
        rows = [head]
        for i, e in enumerate(self.events):
            p = ", ".join(f"{c:9.5f}" for c in e.point)
            d = ", ".join(f"{c:8.5f}" for c in e.direction_out)
            rows.append(f"{i:>3} {e.kind:<8} {p:<32} {d:<29} {e.n_in:8.5f} {e.n_out:8.5f} "
                        f"{e.fresnel:8.5f} {e.weight:8.5f}  {e.material}")
        if self.truncated:
            rows.append("    (truncated: raise max_events)")
        return "\n".join(rows)


# --------------------------------------------------------------------------- tracing

_ANALYTIC = (Sphere, Plane, Box, Prism, Lens)


class _MediaIndex:
    """What :func:`spectral.pack.camera_media` asks of a packer, answered from a packed scene."""

    def __init__(self, model, mats: dict[int, int]):
        self.model = model
        self._mats = mats

    def model_material(self, obj):
        return self.model.material_of(obj)

    def material_of(self, obj, i: int) -> int:
        return self._mats[i]


def _as_scene(scene) -> LoadedScene:
    return scene if isinstance(scene, LoadedScene) else load_scene(scene)


def _branch_codes(branch) -> tuple[str, list[int], int, bool]:
    """(label, per-split choices, default choice, tree) from the ``branch`` argument; a
    choice is the kernel's BRANCH_* code, 0 reflect and 1 refract."""
    if isinstance(branch, str):
        if branch not in BRANCHES:
            raise UserError(f"branch must be one of {', '.join(BRANCHES)} or a list of "
                            f"'refract'/'reflect' per split, got {branch!r}")
        return branch, [], int(branch != "reflect"), branch == "tree"
    seq = list(branch)
    bad = [b for b in seq if b not in ("refract", "reflect")]
    if bad or not seq:
        raise UserError(f"a branch sequence holds 'refract' or 'reflect' per split, got {seq!r}")
    return ",".join(seq), [int(b == "refract") for b in seq], 1, False


def _rays(origins, directions, wavelengths_nm):
    """Origins (n, 3), directions (n, 3) and wavelengths (n,), broadcast against each other."""
    o = np.atleast_2d(np.asarray(origins, np.float64))
    d = np.atleast_2d(np.asarray(directions, np.float64))
    lam = np.atleast_1d(np.asarray(wavelengths_nm, np.float64))
    if o.shape[-1] != 3 or d.shape[-1] != 3 or o.ndim != 2 or d.ndim != 2 or lam.ndim != 1:
        raise UserError("origins and directions are (n, 3) or one 3-vector; wavelengths a "
                        "number or a list")
    n = max(len(o), len(d), len(lam))
    try:
        return (np.broadcast_to(o, (n, 3)), np.broadcast_to(d, (n, 3)),
                np.broadcast_to(lam, (n,)))
    except ValueError:
        raise UserError(f"{len(o)} origins, {len(d)} directions and {len(lam)} wavelengths do "
                        "not broadcast (give one, or the same number of each)") from None


class PathTracer:
    """A scene packed once for the path kernel in one precision; trace many rays with it.

    Parameters
    ----------
    scene : str, Path, dict or LoadedScene
        Anything :func:`spectral.load_scene` takes.
    precision : {"float32", "float64"}
    device : str
        Warp device.
    ray_eps : float, optional
        Offset off surfaces; default :data:`RAY_EPS` of the precision.
    """

    def __init__(self, scene, precision: str = "float32", device: str = "cpu",
                 ray_eps: float | None = None):
        if precision not in PRECISIONS:
            raise UserError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
        self.loaded = _as_scene(scene)
        self.precision = precision
        self.device = device
        model = self.loaded.model
        if precision == "float64" and any(isinstance(o, MeshObject) for o in model.objects):
            raise UserError("precision float64 traces analytic shapes only (Warp's mesh BVH is "
                            "float32); use precision float32 for scenes with meshes",
                            source=self.loaded.source)
        self._path, pack = _modules(precision)
        from spectral._warp import wp

        self._wp = wp
        self._float = np.float64 if precision == "float64" else np.float32
        self._vec3 = wp.vec3d if precision == "float64" else wp.vec3
        packed = pack.pack_scene(self.loaded, device=device, width=1, height=1)
        packed.scene.ray_eps = RAY_EPS[precision] if ray_eps is None else float(ray_eps)
        self.packed = packed
        shapes = packed.scene.shapes.numpy()
        analytic = [i for i, o in enumerate(model.objects) if isinstance(o, _ANALYTIC)]
        self._object_material = {i: int(shapes[j]["material"]) for j, i in enumerate(analytic)}
        self._pack = pack
        self._labels = self._material_labels()

    def _material_labels(self) -> dict[int, str]:
        """Packed material index → the material's name (``objects[i]`` for inline ones)."""
        objs = self.loaded.model.objects

        def name(i: int) -> str:
            return objs[i].material if isinstance(objs[i].material, str) else f"objects[{i}]"

        labels: dict[int, str] = {}
        for i, mat in self._object_material.items():
            labels.setdefault(mat, name(i))
        # meshes: their faces follow in object order, one material a mesh (pack_scene)
        if self.packed.scene.has_mesh:
            fm = self.packed.scene.face_mat.numpy()
            runs = fm[np.r_[True, fm[1:] != fm[:-1]]]
            meshes = [i for i, o in enumerate(objs) if isinstance(o, MeshObject)]
            k = 0
            for j, i in enumerate(meshes):
                if k < len(runs):
                    labels.setdefault(int(runs[k]), name(i))
                nxt = meshes[j + 1] if j + 1 < len(meshes) else None
                if nxt is None or not (isinstance(objs[i].material, str)
                                       and objs[nxt].material == objs[i].material):
                    k += 1
        return labels

    def start_media(self, origin) -> tuple[tuple[int, int, int, int], int]:
        """The media around ``origin`` (outermost first), as the renderer finds the camera's."""
        media, count = self._pack.camera_media(_MediaIndex(self.loaded.model,
                                                           self._object_material),
                                               np.asarray(origin, float))
        return tuple(int(media[k]) for k in range(4)), int(count)

    def trace_raw(self, origins, directions, wavelengths_nm, max_events: int = 32,
                  branch="refract", min_weight: float = 1e-6):
        """Launch the path kernel on many rays.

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
        n_rays = len(lam)
        if not (np.all(np.isfinite(o)) and np.all(np.isfinite(d)) and np.all(np.isfinite(lam))):
            raise UserError("origin, direction and wavelength must be finite numbers")
        if np.any(np.linalg.norm(d, axis=1) == 0.0):
            raise UserError("direction must not be the zero vector")
        if np.any((lam < 360.0) | (lam > 830.0)):
            raise UserError(f"wavelength must lie in 360-830 nm (the spectral grid), got "
                            f"{float(lam[(lam < 360.0) | (lam > 830.0)][0]):g}")
        if int(max_events) < 1:
            raise UserError(f"max_events must be at least 1, got {max_events}")
        _, choices, default, tree = _branch_codes(branch)
        media = [self.start_media(p) for p in o]
        dev = self.device
        f = self._float
        K = self._path
        events = wp.zeros((n_rays, int(max_events)), dtype=K.PathEvent, device=dev)
        counts = wp.zeros(n_rays, dtype=int, device=dev)
        trunc = wp.zeros(n_rays, dtype=int, device=dev)
        wp.launch(K.trace_path_events, n_rays, device=dev, inputs=[
            self.packed.scene,
            wp.array(o.astype(f), dtype=self._vec3, device=dev),
            wp.array(d.astype(f), dtype=self._vec3, device=dev),
            wp.array(lam.astype(f), dtype=wp.float64 if f is np.float64 else float, device=dev),
            wp.array(np.array([m for m, _ in media], np.int32), dtype=wp.vec4i, device=dev),
            wp.array(np.array([c for _, c in media], np.int32), dtype=int, device=dev),
            wp.array(np.array(choices or [0], np.int32), dtype=int, device=dev),
            len(choices), default, int(tree), float(min_weight), events, counts, trunc])
        return events.numpy(), counts.numpy(), trunc.numpy().astype(bool)

    def trace(self, origins, directions, wavelengths_nm, max_events: int = 32,
              branch="refract", min_weight: float = 1e-6) -> list[RayPath]:
        """Like :meth:`trace_raw`, as one :class:`RayPath` per ray."""
        ev, counts, trunc = self.trace_raw(origins, directions, wavelengths_nm, max_events,
                                           branch, min_weight)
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
                         parent=int(e["parent"]), depth=int(e["depth"]))


def trace_paths(scene, origins, directions, wavelengths_nm, max_events: int = 32,
                branch="refract", precision: str = "float32",
                device: str = "cpu") -> list[RayPath]:
    """The paths of many rays in one launch (origins, directions and wavelengths broadcast).

    See :func:`trace_path` for the arguments.
    """
    return PathTracer(scene, precision, device).trace(origins, directions, wavelengths_nm,
                                                      max_events, branch)


def trace_path(scene, origin, direction, wavelength_nm: float, max_events: int = 32,
               branch="refract", precision: str = "float32", device: str = "cpu") -> RayPath:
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
        each event names its ``parent``; branches under weight 1e-6 are dropped). A sequence
        such as ``["refract", "reflect", "refract"]`` chooses per split, then refracts.
    precision : {"float32", "float64"}
        float32 is the renderer's arithmetic; float64 the same source built in float64 (see
        the module docstring).
    device : str
        Warp device.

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
                       precision, device)[0]
