"""The numbers the built-in scenes were built from, recomputed from ``spectral``'s optics.

The TOML files hold computed values (a screen at a lens's back focus, a frame wide enough
for both rainbows, a beam aimed at a prism face); each is recomputed here from the closed
forms of ``spectral.physics`` so a file that drifts from its own comment fails.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from spectral.physics.dispersion import FRAUNHOFER_NM
from spectral.physics.ior_spec import make_ior
from spectral.physics.elements import back_focal_length, prism_deviation, rainbow_angle
from spectral.physics.glasses import glass
from spectral.scene import read_scene_data


def _data(name: str) -> dict:
    return read_scene_data(name)[0]


@pytest.mark.parametrize("name, line", [("lens-focus", "F"), ("lens-focus-red", "C")])
def test_lens_screen_stands_at_the_back_focus(name, line):
    d = _data(name)
    lens = d["objects"][0]
    n = float(glass("N-BK7").n(FRAUNHOFER_NM[line]))
    z = lens["thickness"] / 2 + float(back_focal_length(n, lens["r1"], lens["r2"],
                                                        lens["thickness"]))
    assert d["objects"][1]["point"][2] == pytest.approx(z, rel=1e-12)
    assert d["camera"]["look_at"][2] == pytest.approx(z, rel=1e-12)
    assert d["camera"]["eye"][2] == pytest.approx(z - 0.08, rel=1e-12)


def test_rainbow_frame_holds_both_bows():
    d = _data("rainbow")
    dist = d["objects"][1]["point"][2]
    half_angle = math.degrees(math.atan(d["camera"]["height_m"] / 2 / dist))
    assert d["camera"]["height_m"] == pytest.approx(2 * dist * math.tan(math.radians(56.0)),
                                                    rel=1e-12)
    assert d["objects"][1]["size"][0] == d["camera"]["height_m"]
    water = make_ior("water")
    for nm in (400.0, 700.0):
        n = float(water.n(nm))
        primary = math.degrees(rainbow_angle(n, 1))
        secondary = math.degrees(rainbow_angle(n, 2))
        assert 40.0 < primary < 43.0 and 50.0 < secondary < 54.5
        assert secondary < half_angle   # the frame holds the secondary bow


PRISMS = ["newton-prism", "newton-prism-bk7", "dispersion-off"]


@pytest.mark.parametrize("name", PRISMS)
def test_beam_meets_the_middle_of_the_left_face_at_48_6_degrees(name):
    d = _data(name)
    beam, prism = d["lights"][0], d["objects"][0]
    u = np.array(beam["direction"], float)
    assert u @ u == pytest.approx(1.0, abs=1e-12)
    assert math.degrees(math.atan2(u[1], u[0])) == pytest.approx(18.6, abs=1e-12)
    half = prism["side"] / 2
    h = half / math.tan(math.radians(prism["apex_deg"] / 2))
    a, b = np.array([-half, 0.0]), np.array([0.0, h])          # the left face
    normal = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
    o = np.array(beam["origin"][:2], float)
    t = np.cross(a - o, b - a) / np.cross(u[:2], b - a)         # where the beam meets it
    hit = o + t * u[:2]
    assert np.linalg.norm(hit - (a + b) / 2) < 4e-3
    incidence = math.degrees(math.acos(-(u[:2] @ normal)))
    assert incidence == pytest.approx(48.6, abs=1e-9)


def test_constant_index_is_the_p1_glass_at_550_nm():
    p1 = make_ior(_data("newton-prism")["materials"]["prism"]["ior"])
    n = _data("dispersion-off")["materials"]["prism"]["ior"]
    assert n == pytest.approx(float(p1.n(550.0)), abs=1e-4)


def test_newton_prism_band_lands_in_view():
    """The 550 nm ray, deviated by the prism's closed-form deviation, meets the screen
    (x = 3) near where the camera looks (y ≈ −2.3)."""
    d = _data("newton-prism")
    n = float(make_ior(d["materials"]["prism"]["ior"]).n(550.0))
    ok, dev = prism_deviation(math.radians(48.6), math.radians(60.0), n)
    assert ok
    out = math.radians(18.6) - float(dev)                              # the ray turns clockwise
    exit_x, exit_y = 0.25, 0.433                                 # about the right face
    y = exit_y + (d["objects"][1]["point"][0] - exit_x) * math.tan(out)
    assert y == pytest.approx(d["camera"]["look_at"][1], abs=0.35)
