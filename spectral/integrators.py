"""The integrators, declared once: each one's tracks, what it supports, and its line of docs.

A render is one or more **tracks** (:mod:`spectral.render.plan`), each an independent
estimate of the image. A :class:`TrackKind` says how its units are cut (:data:`CAMERA`: the
image in tiles, the samples in passes; :data:`PHOTON`: the photons in batches; :data:`PASS`:
one whole-image pass of photon mapping a unit) and names the Warp kernels its units launch
as ``module:attribute`` text, imported only when a render loads them, so reading this table
never starts Warp. An :class:`Integrator` is its tracks and what it allows.

Everything that depends on the integrator reads this table and nothing else: the scene
model's allowed values and their description (so the schema, ``docs/scene-format.md`` and
``--help``), the plan's tracks, the kernels a :class:`~spectral.render.units.Runner` and a
Dask cluster's warm-up load, and the checks of :func:`spectral.render`. A name not here is
a :class:`~spectral.errors.ParameterError` everywhere. It sits on the ground floor because
the scene package (the model) and the render package both read it.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

from kernels.codes import PHOTONS_ALL, PHOTONS_CAUSTIC, PHOTONS_DELTA_CAUSTIC, WHITTED_STACK
from spectral.errors import ParameterError

CAMERA, PHOTON, PASS = "camera", "photon", "pass"   # how a track's units are cut


@dataclass(frozen=True)
class TrackKind:
    """One kind of estimate: how its units are cut and the kernels they launch."""

    name: str                    # the track's name in plans, checkpoints and progress bars
    cut: str                     # CAMERA, PHOTON or PASS
    kernels: tuple[str, ...]     # "module:attribute" of each Warp kernel its units launch
    film_bytes: int = 0          # bytes a pixel per worker and unit in flight, beyond its film
    branch_stack: int = 0        # entries of its kernel's depth-first branch stack (0: none)

    def load(self) -> tuple:
        """The kernels themselves (this imports their modules, and so Warp)."""
        return tuple(getattr(importlib.import_module(module), attr)
                     for module, attr in (k.split(":") for k in self.kernels))


@dataclass(frozen=True)
class Integrator:
    """An integrator: its tracks (in the plan's order) and what it allows."""

    name: str
    doc: str                              # one line: the scene docs and --help
    tracks: tuple[TrackKind, ...]
    photon_mode: int = PHOTONS_ALL        # which light paths its photon track splats
    polarisation: bool = False            # it can follow polarised light
    transparent_shadows: bool = False     # it honours render.shadows_through_transparent
                                          # (else off: photons or paths carry that light)

    def track(self, cut: str) -> TrackKind | None:
        """Its track cut as ``cut``, or None."""
        return next((t for t in self.tracks if t.cut == cut), None)


WHITTED = TrackKind("whitted", CAMERA, ("kernels.whitted:render_whitted",),
                    branch_stack=WHITTED_STACK)
PATH = TrackKind("path", CAMERA, ("kernels.path_trace:render_path",))
LIGHT = TrackKind("light", PHOTON, ("kernels.light_trace:trace_photons",), film_bytes=12)
SPPM = TrackKind("sppm", PASS, ("kernels.photon_map:sppm_camera",
                                "kernels.photon_map:sppm_photons"), film_bytes=160)

INTEGRATORS = {i.name: i for i in (
    Integrator("whitted", "backward tracing from the eye", (WHITTED,), polarisation=True,
               transparent_shadows=True),
    Integrator("light", "forward tracing from the lights", (LIGHT,), polarisation=True,
               transparent_shadows=True),
    Integrator("both", "Whitted and light tracing summed, each path counted once", (WHITTED, LIGHT),
               PHOTONS_CAUSTIC, polarisation=True),
    Integrator("path", "path tracing, with light bouncing between all surfaces and no "
               "ambient term", (PATH,)),
    Integrator("path+light", "path tracing plus the light tracer's caustics of point, spot "
               "and beam lights", (PATH, LIGHT), PHOTONS_DELTA_CAUSTIC),
    Integrator("sppm", "progressive photon mapping, which also finds caustics seen in "
               "mirrors and through glass: spp passes of photons photons each", (SPPM,)),
)}
NAMES = tuple(INTEGRATORS)
TRACKS = {t.name: t for i in INTEGRATORS.values() for t in i.tracks}


def _lookup(table: dict, what: str, name):
    try:
        return table[name]
    except (KeyError, TypeError):
        raise ParameterError(what, name, f"one of {', '.join(table)}") from None


def integrator(name: str) -> Integrator:
    """The integrator called ``name``; a ParameterError naming ``integrator`` otherwise."""
    return _lookup(INTEGRATORS, "integrator", name)


def track_kind(name: str) -> TrackKind:
    """The track kind called ``name`` (a plan's or a checkpoint's track)."""
    return _lookup(TRACKS, "track", name)


def having(cut: str) -> list[str]:
    """The names of the integrators with a track cut as ``cut``."""
    return [i.name for i in INTEGRATORS.values() if i.track(cut)]


def either(names: list[str]) -> str:
    """``a, b or c``."""
    return ", ".join(names[:-1]) + " or " + names[-1] if len(names) > 1 else "".join(names)


def described() -> str:
    """Every integrator with its line of docs, for the scene docs and ``--help``."""
    return "; ".join(f"{i.name} ({i.doc})" for i in INTEGRATORS.values())
