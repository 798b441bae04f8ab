"""Polarised rendering against the Fresnel equations and Malus's law.

- Whitted, backward: a camera polariser looking at a glass plate's reflection of a white
  (unpolarised) sky sees Rs/2 with its axis along s, Rp/2 along p (nothing at Brewster's
  angle, where Rp = 0), (Rs + Rp)/2 without it; with polarisation off a polariser passes half
  of whatever arrives.
- Light tracing, forward: a beam through two polariser sheets onto a white screen: crossed
  they pass nothing, parallel 1/2 of unpolarised light, at 45° a quarter (Malus, cos² 45°).
"""

from __future__ import annotations

import math

import pytest

from spectral.physics.optics import brewster_angle, fresnel_p, fresnel_s
from spectral.render import render

N = 1.5
THETA_B = float(brewster_angle(1.0, N))


def _plate(axis, polarisation=True, theta=THETA_B):
    eye = [0.0, 2 * math.cos(theta), 2 * math.sin(theta)]
    cam = {"type": "orthographic", "eye": eye, "look_at": [0, 0, 0], "up": [0, 1, 0],
           "height_m": 0.1}
    if axis is not None:
        cam["polariser_axis"] = axis
    return {"camera": cam,
            "render": {"width": 2, "height": 2, "spp": 256, "max_depth": 1, "filter": "box",
                       "polarisation": polarisation,
                       "background": {"type": "constant", "spectrum": "E", "radiance": 1.0}},
            "materials": {"g": {"kt": 1.0, "ior": N}},
            "objects": [{"type": "box", "center": [0, -0.5, 0], "size": [10, 1, 10],
                         "material": "g"}]}


def _y(data) -> float:
    return float(render(data, threads=1).xyz[..., 1].mean())


S_AXIS = [1.0, 0.0, 0.0]                                     # ⟂ the plane of incidence (yz)
P_AXIS = [0.0, math.sin(THETA_B), -math.cos(THETA_B)]        # in it, ⟂ the view


@pytest.mark.parametrize("theta_deg", [None, 30.0])
def test_camera_polariser_on_a_reflection(theta_deg):
    th = THETA_B if theta_deg is None else math.radians(theta_deg)
    rs, rp = float(fresnel_s(math.cos(th), N)), float(fresnel_p(math.cos(th), N))
    p_axis = [0.0, math.sin(th), -math.cos(th)]
    # a flat spectrum under a constant sky: the spectral estimate is exact to ~1e-3 here
    assert _y(_plate(None, theta=th)) == pytest.approx((rs + rp) / 2, rel=2e-3)
    assert _y(_plate(S_AXIS, theta=th)) == pytest.approx(rs / 2, rel=2e-3)
    assert _y(_plate(p_axis, theta=th)) == pytest.approx(rp / 2, rel=2e-3, abs=1e-7)
    if theta_deg is None:
        assert rp < 1e-12 and _y(_plate(P_AXIS)) < 1e-7        # Brewster: extinction


def test_without_polarisation_a_polariser_passes_half():
    unpol = _y(_plate(None, polarisation=False))
    assert _y(_plate(S_AXIS, polarisation=False)) == pytest.approx(unpol / 2, rel=1e-9)
    assert _y(_plate(P_AXIS, polarisation=False)) == pytest.approx(unpol / 2, rel=1e-9)


def _sheets(angles_deg):
    """A white beam along +z through polariser sheets at z = −0.5, −0.4, ... onto a white
    screen at z = 1, seen by an orthographic camera from the beam's side."""
    mats = {"screen": {"albedo": 1.0}}
    objs = [{"type": "plane", "point": [0, 0, 1.0], "normal": [0, 0, -1.0],
             "u_axis": [1, 0, 0], "size": [1.0, 1.0], "material": "screen"}]
    for k, a in enumerate(angles_deg):
        mats[f"pol{k}"] = {"kt": 1.0, "polariser_axis": [math.cos(math.radians(a)),
                                                         math.sin(math.radians(a)), 0.0]}
        objs.append({"type": "plane", "point": [0, 0, -0.5 + 0.1 * k], "normal": [0, 0, -1.0],
                     "u_axis": [1, 0, 0], "size": [1.0, 1.0], "material": f"pol{k}"})
    return {"camera": {"type": "orthographic", "eye": [0, 0, 0.5], "look_at": [0, 0, 1.0],
                       "up": [0, 1, 0], "height_m": 1.0},
            "render": {"width": 8, "height": 8, "spp": 1, "integrator": "light",
                       "photons": 40_000, "polarisation": True},
            "materials": mats, "objects": objs,
            "lights": [{"type": "beam", "origin": [0, 0, -1.0], "direction": [0, 0, 1.0],
                        "radius": 0.2, "power": 1.0, "spectrum": "E"}]}


@pytest.mark.parametrize("angles, fraction", [((0.0,), 0.5), ((0.0, 0.0), 0.5),
                                              ((0.0, 90.0), 0.0), ((0.0, 45.0), 0.25),
                                              ((0.0, 45.0, 90.0), 0.125)])
def test_polariser_sheets_follow_malus(angles, fraction):
    free = _y(_sheets(()))
    got = _y(_sheets(angles))
    # the same photons reach the screen in every case; only their weights change
    assert got == pytest.approx(fraction * free, rel=1e-5, abs=1e-9 * free)
