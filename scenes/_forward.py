"""Builders of the forward-traced showcase scenes (prism, lens, rainbow).

Each returns the same dict a TOML scene file gives. Geometry that depends on the optics
(where a band lands, where a focus is) is computed here from the closed forms of
``spectral.optics``, so the screens sit where the physics puts the light.
"""

from __future__ import annotations

import math

P1_GLASS = {"model": "cauchy", "a": 1.60, "b_um2": 0.03}


def newton_prism(ior, name: str, description: str, photons: int = 2_000_000) -> dict:
    """Benchmark P1: a white slit beam through an equilateral prism onto a white screen.

    Prism: side 1 m, apex up, extruded along z in [−1, 1], base on y = 0 centred at x = 0.
    Beam: from (−4.04, −0.84, 0) along (cos 18.6°, sin 18.6°, 0) at the middle of the left
    face, a sheet 2 cm wide in the plane of dispersion and 40 cm tall. Screen: x = 3, facing −x.
    """
    a = math.radians(18.6)
    return {
        "scene": {"name": name, "description": description},
        "camera": {"type": "perspective", "eye": [0.9, -1.2, 2.6], "look_at": [3.0, -2.3, 0.0],
                   "fov_deg": 48.0},
        "render": {"width": 480, "height": 360, "spp": 4, "photons": photons,
                   "integrator": "both", "max_depth": 12, "ambient": 0.02,
                   "ambient_spectrum": "D65", "exposure_stops": 0.0},
        "materials": {
            "screen": {"albedo": 0.9, "ka": 0.9, "colour": [0.95, 0.95, 0.95]},
            "prism": {"kt": 1.0, "ior": ior}},
        "lights": [{"type": "beam", "shape": "slit", "origin": [-4.04, -0.84, 0.0],
                    "direction": [math.cos(a), math.sin(a), 0.0], "up": [0.0, 0.0, 1.0],
                    "width": 0.02, "height": 0.4, "power": 0.2, "spectrum": "D65"}],
        "objects": [
            {"type": "prism", "side": 1.0, "apex_deg": 60.0, "length": 2.0,
             "base_center": [0.0, 0.0, 0.0], "material": "prism"},
            {"type": "plane", "point": [3.0, -2.4, 0.0], "normal": [-1.0, 0.0, 0.0],
             "u_axis": [0.0, 1.0, 0.0], "size": [4.0, 2.4], "material": "screen"}],
    }


def lens_focus(line: str, name: str, description: str, photons: int = 3_000_000) -> dict:
    """A white beam through an N-BK7 biconvex lens onto a screen at the F-line (blue) or
    C-line (red) back focus."""
    from spectral.dispersion import FRAUNHOFER_NM
    from spectral.glasses import glass
    from spectral.optics import back_focal_length

    r1, r2, thick, diameter = 0.5, -0.5, 0.06, 0.3
    n = float(glass("N-BK7").n(FRAUNHOFER_NM[line]))
    bfl = float(back_focal_length(n, r1, r2, thick))
    z_screen = thick / 2 + bfl
    return {
        "scene": {"name": name, "description": description},
        "camera": {"type": "perspective", "eye": [0.02, 0.0, z_screen - 0.08],
                   "look_at": [0.0, 0.0, z_screen], "fov_deg": 0.8},
        "render": {"width": 360, "height": 360, "spp": 2, "photons": photons,
                   "integrator": "light", "max_depth": 8, "exposure_stops": -21.0,
                   "tonemap": "reinhard"},
        "materials": {
            "screen": {"albedo": 0.9, "colour": [0.95, 0.95, 0.95]},
            "bk7": {"kt": 1.0, "ior": "N-BK7"}},
        "lights": [{"type": "beam", "shape": "round", "origin": [0.0, 0.0, -0.5],
                    "direction": [0.0, 0.0, 1.0], "radius": 0.015, "power": 1.0,
                    "spectrum": "D65"}],
        "objects": [
            {"type": "lens", "r1": r1, "r2": r2, "thickness": thick, "diameter": diameter,
             "center": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, 1.0], "material": "bk7"},
            {"type": "plane", "point": [0.0, 0.0, z_screen], "normal": [0.0, 0.0, -1.0],
             "u_axis": [1.0, 0.0, 0.0], "size": [0.4, 0.4], "material": "screen"}],
    }


def rainbow(name: str, description: str, photons: int = 4_000_000, spectrum="D65",
            drop_radius: float = 0.01, screen_distance: float = 10.0, width: int = 480,
            height: int = 480, camera: str = "orthographic") -> dict:
    """Parallel white light on a water sphere; the light it sends back lands on a screen
    facing the drop on the side of the source (the sky as seen with the sun behind you).

    The beam travels along −z onto the drop at the origin; the screen at z = D faces −z;
    a bow at angle θ from the antisolar direction lands at radius D·tan θ.
    """
    d = screen_distance
    half = d * math.tan(math.radians(56.0))
    cam = ({"type": "orthographic", "eye": [0.0, 0.0, 0.5 * d], "look_at": [0.0, 0.0, d],
            "up": [0.0, 1.0, 0.0], "height_m": 2 * half}
           if camera == "orthographic" else
           {"type": "perspective", "eye": [0.0, 0.0, -0.5 * d], "look_at": [0.0, 0.0, d],
            "fov_deg": 2 * math.degrees(math.atan(half / (1.5 * d)))})
    return {
        "scene": {"name": name, "description": description},
        "camera": cam,
        "render": {"width": width, "height": height, "spp": 1, "photons": photons,
                   "integrator": "light", "max_depth": 8, "exposure_stops": 12.0,
                   "tonemap": "reinhard"},
        "materials": {
            "screen": {"albedo": 1.0, "colour": [1.0, 1.0, 1.0]},
            "water": {"kt": 1.0, "ior": "water"}},
        "lights": [{"type": "beam", "shape": "round", "origin": [0.0, 0.0, 0.2 * d],
                    "direction": [0.0, 0.0, -1.0], "radius": drop_radius, "power": 1.0,
                    "spectrum": spectrum}],
        "objects": [
            {"type": "sphere", "center": [0.0, 0.0, 0.0], "radius": drop_radius,
             "material": "water"},
            {"type": "plane", "point": [0.0, 0.0, d], "normal": [0.0, 0.0, -1.0],
             "u_axis": [1.0, 0.0, 0.0], "size": [2 * half, 2 * half], "material": "screen"}],
    }
