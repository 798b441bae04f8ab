"""Animations: one parameter of a scene swept over frames, each frame an independent render.

A sweep is written ``KIND:ARGS`` (the ``--sweep`` option of ``spectral render``):

``camera-orbit:DEG``
    The eye orbits the look-at point about the camera's up axis, DEG degrees in all.
``rotate:OBJINDEX:AXIS:DEG``
    Object number OBJINDEX (0-based, in file order) turns DEG degrees in all about an axis
    through its own reference point (a sphere's, box's or lens's ``center``, a prism's
    ``base_center``, a plane's ``point``, a mesh's origin), placed by its transform. AXIS is
    ``x``, ``y`` or ``z`` for the object's own axes (a prism's ``z`` is its length: the
    classic turning prism), or ``world-x``, ``world-y``, ``world-z``.
``wavelength:START:END[:LIGHT]``
    Every light (or light number LIGHT) becomes a laser line swept from START to END nm,
    keeping its line width if it already was one (1 nm otherwise).
``polariser:DEG``
    The camera's polariser turns DEG degrees in all about the viewing direction, from its
    ``polariser_axis`` (the camera's up when it has none).

Frame ``i`` of ``n`` takes the value at ``t = i / (n - 1)``, so the first and last frames hit
both ends, except for angular sweeps of whole turns, where ``t = i / n`` so that a looping
GIF does not show the same view twice. Frame 0 is the scene itself (no rounding through a
transform), so it is the still render of the same seed. Every frame uses the same seed: for
a static view the noise stays still instead of crawling.

The frames are rendered by :mod:`spectral.render.animation`.
"""


from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from spectral.errors import UserError
from spectral.geometry.shapes import pivot
from spectral.scene import LoadedScene, parse_scene

VISIBLE = (380.0, 780.0)
SWEEP_HELP = ("camera-orbit:DEG | rotate:OBJINDEX:AXIS:DEG (AXIS x|y|z or world-x|y|z) | "
              "polariser:DEG | "
              "wavelength:START:END[:LIGHT]")


@dataclass(frozen=True)
class Sweep:
    """A parsed ``--sweep``: what changes per frame, and over which range."""

    kind: str                     # "camera-orbit", "rotate" or "wavelength"
    start: float
    end: float
    index: int | None = None      # the object (rotate) or the light (wavelength)
    axis: str = ""                # rotate: x, y, z, world-x, world-y, world-z
    text: str = ""

    def values(self, n: int) -> list[float]:
        """The swept value of each of ``n`` frames."""
        if n < 1:
            raise UserError(f"--frames must be >= 1 (got {n})")
        span = self.end - self.start
        whole_turn = self.kind != "wavelength" and span != 0 and math.isclose(
            abs(span) % 360.0, 0.0, abs_tol=1e-9)
        den = n if whole_turn else max(n - 1, 1)
        return [self.start + span * i / den for i in range(n)]

    def apply(self, loaded: LoadedScene, value: float) -> LoadedScene:
        """``loaded`` with the swept parameter set to ``value`` (validated again)."""
        if self.kind != "wavelength" and value == 0.0:
            return loaded
        data = loaded.model.model_dump()
        if self.kind == "camera-orbit":
            cam = data["camera"]
            axis = np.asarray(cam["up"], float)
            look = np.asarray(cam["look_at"], float)
            eye = look + _rotation(axis, value) @ (np.asarray(cam["eye"], float) - look)
            cam["eye"] = tuple(float(v) for v in eye)
        elif self.kind == "polariser":
            data["camera"]["polariser_axis"] = _turned_polariser(loaded.model.camera, value)
        elif self.kind == "rotate":
            objs = loaded.model.objects
            if not 0 <= self.index < len(objs):
                raise UserError(f"--sweep {self.text}: object index {self.index} is out of "
                                f"range (the scene has {len(objs)} objects)")
            tr = _rotated_transform(objs[self.index], self.axis, value)
            data["objects"][self.index]["transform"] = tr
        else:
            lights = data["lights"]
            if not lights:
                raise UserError(f"--sweep {self.text}: the scene has no lights")
            picked = range(len(lights)) if self.index is None else [self.index]
            if self.index is not None and not 0 <= self.index < len(lights):
                raise UserError(f"--sweep {self.text}: light index {self.index} is out of "
                                f"range (the scene has {len(lights)} lights)")
            for j in picked:
                old = lights[j].get("spectrum")
                fwhm = (old.get("fwhm_nm", 1.0) if isinstance(old, dict)
                        and old.get("laser_nm") is not None else 1.0)
                lights[j]["spectrum"] = {"laser_nm": float(value), "fwhm_nm": fwhm}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the scene's own warnings were shown once
            return parse_scene(data, loaded.source, loaded.base_dir, check_files=False)


def parse_sweep(text: str) -> Sweep:
    """Parse ``--sweep`` text (see the module docstring); :class:`UserError` if malformed."""
    parts = text.strip().split(":")
    kind = parts[0].lower()

    def num(s: str, what: str) -> float:
        try:
            v = float(s)
        except ValueError:
            raise UserError(f"--sweep {text}: {what} must be a number (got {s!r})") from None
        if not math.isfinite(v):
            raise UserError(f"--sweep {text}: {what} must be finite (got {s!r})")
        return v

    def idx(s: str, what: str) -> int:
        try:
            v = int(s)
        except ValueError:
            raise UserError(f"--sweep {text}: {what} must be an integer >= 0 (got {s!r})") \
                from None
        if v < 0:
            raise UserError(f"--sweep {text}: {what} must be an integer >= 0 (got {s!r})")
        return v

    if kind == "polariser" and len(parts) == 2:
        return Sweep("polariser", 0.0, num(parts[1], "DEG"), text=text)
    if kind == "camera-orbit" and len(parts) == 2:
        return Sweep("camera-orbit", 0.0, num(parts[1], "DEG"), text=text)
    if kind == "rotate" and len(parts) == 4:
        axis = parts[2].lower()
        if axis not in ("x", "y", "z", "world-x", "world-y", "world-z"):
            raise UserError(f"--sweep {text}: AXIS must be x, y, z, world-x, world-y or "
                            f"world-z (got {parts[2]!r})")
        return Sweep("rotate", 0.0, num(parts[3], "DEG"), idx(parts[1], "OBJINDEX"), axis,
                     text=text)
    if kind == "wavelength" and len(parts) in (3, 4):
        a, b = num(parts[1], "START"), num(parts[2], "END")
        for v, what in ((a, "START"), (b, "END")):
            if not VISIBLE[0] <= v <= VISIBLE[1]:
                raise UserError(f"--sweep {text}: {what} = {v:g} nm is outside the visible "
                                f"range {VISIBLE[0]:.0f}-{VISIBLE[1]:.0f} nm")
        light = idx(parts[3], "LIGHT") if len(parts) == 4 else None
        return Sweep("wavelength", a, b, light, text=text)
    raise UserError(f"--sweep {text}: expected {SWEEP_HELP}")


# --------------------------------------------------------------------------- rotations

def _rotation(axis, deg: float) -> np.ndarray:
    """Rotation matrix of ``deg`` degrees about ``axis`` (right-handed, Rodrigues)."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    t = math.radians(deg)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(t) * k + (1 - math.cos(t)) * (k @ k)


def euler_xyz_deg(r: np.ndarray) -> tuple[float, float, float]:
    """Angles (degrees) about X, Y, Z with ``r = Rz @ Ry @ Rx``: the order of
    :class:`spectral.scene.Transform`."""
    sy = -float(np.clip(r[2, 0], -1.0, 1.0))
    b = math.asin(sy)
    if abs(math.cos(b)) > 1e-9:
        a = math.atan2(r[2, 1], r[2, 2])
        c = math.atan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: only a ± c is defined; put it all in a
        a, c = math.atan2(-r[1, 2], r[1, 1]), 0.0
    return tuple(math.degrees(v) for v in (a, b, c))


def _rotated_transform(obj, axis: str, deg: float) -> dict:
    """The transform of ``obj`` turned ``deg`` about ``axis`` through its reference point."""
    m = obj.transform.matrix()
    s = obj.transform.scale
    r = m[:3, :3] / s
    t = m[:3, 3]
    e = np.eye(3)["xyz".index(axis[-1])]
    world_axis = e if axis.startswith("world-") else r @ e
    ra = _rotation(world_axis, deg)
    pw = m[:3, :3] @ pivot(obj) + t          # where the pivot is in the world
    # x' = pw + Ra (M x - pw) = (Ra R s) x + (pw + Ra (t - pw))
    new_t = pw + ra @ (t - pw)
    return {"translate": tuple(float(v) for v in new_t),
            "rotate_deg": euler_xyz_deg(ra @ r), "scale": s}


def _turned_polariser(cam, deg: float) -> tuple[float, float, float]:
    """The camera polariser's axis turned ``deg`` about the viewing direction."""
    view = np.subtract(cam.look_at, cam.eye)
    view = view / np.linalg.norm(view)
    axis = np.asarray(cam.polariser_axis if cam.polariser_axis is not None else cam.up, float)
    axis = axis - (axis @ view) * view
    turned = _rotation(view, deg) @ (axis / np.linalg.norm(axis))
    return tuple(float(v) for v in turned)

