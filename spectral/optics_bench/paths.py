"""What the optics bench returns: the events of a ray's path, with their Stokes vectors."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Iterator

import numpy as np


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
    stokes : numpy.ndarray
        The Stokes vector (I, Q, U, V) of the outgoing light, followed through every event
        with the Mueller matrices of :mod:`kernels.polarisation`; its I is the light's true
        intensity, where ``weight`` averages s and p at each interface as an unpolarised
        renderer does.
    frame : numpy.ndarray
        The Stokes vector's frame: unit x ⟂ the outgoing direction (y = direction × x).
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
    stokes: np.ndarray
    frame: np.ndarray

    @property
    def incidence_deg(self) -> float:
        """Angle of incidence at the surface, degrees (0 for an escape)."""
        if not np.any(self.normal):
            return 0.0
        return float(np.degrees(np.arccos(np.clip(-self.direction_in @ self.normal, -1, 1))))

    @property
    def degree_of_polarisation(self) -> float:
        """√(Q² + U² + V²)/I of the outgoing light."""
        i = float(self.stokes[0])
        return float(np.linalg.norm(self.stokes[1:]) / i) if i > 0 else 0.0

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

    @property
    def deviation_deg(self) -> float:
        """Angle between the ray's first direction and the last event's outgoing one."""
        last = next((e.direction_out for e in reversed(self.events)
                     if np.any(e.direction_out)), self.direction)
        c = float(np.clip(self.direction @ last, -1.0, 1.0))
        return float(np.degrees(np.arccos(c)))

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
