"""The README tutorial's scene, ``prism-on-table``: its numbers recomputed from closed forms.

The beam is meant to cross the prism at minimum deviation for 550 nm and the spectrum to land
on the wall; both are checked here against the prism formulas of ``spectral.physics`` and
then followed through the renderer's own surface events (``spectral.trace_path``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import spectral
from spectral.physics.elements import prism_deviation
from spectral.physics.ior_spec import make_ior
from spectral.scene import load_scene

SCENE = load_scene("prism-on-table")
BEAM = next(l for l in SCENE.model.lights if l.type == "beam")
PRISM = next(o for o in SCENE.model.objects if o.type == "prism")
WALL = SCENE.model.objects[1]
GLASS = make_ior(SCENE.model.materials["glass"].ior)
APEX = math.radians(PRISM.apex_deg)


def _unit(v) -> np.ndarray:
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _left_face():
    """(middle, outward normal) of the face the beam enters, in world coordinates: the
    prism's left face in its own frame, then its transform."""
    h = PRISM.side / 2 / math.tan(APEX / 2)
    mid = np.array([-PRISM.side / 4, h / 2, 0.0])
    normal = np.array([-math.cos(APEX / 2), math.sin(APEX / 2), 0.0])
    m = PRISM.transform.matrix()
    return m[:3, :3] @ mid + m[:3, 3], m[:3, :3] @ normal


def test_the_prism_stands_on_the_table_with_its_apex_to_the_camera():
    m = PRISM.transform.matrix()
    ends = [m[:3, :3] @ np.array([0, 0, z]) + m[:3, 3] for z in (-PRISM.length / 2,
                                                                  PRISM.length / 2)]
    assert sorted(e[1] for e in ends) == pytest.approx([0.0, PRISM.length])  # y = 0 to L
    apex = m[:3, :3] @ np.array([0.0, 1.0, 0.0])
    assert apex == pytest.approx([0.0, 0.0, 1.0])


def test_the_beam_meets_the_left_face_in_its_middle_at_minimum_deviation():
    mid, normal = _left_face()
    d, o = _unit(BEAM.direction), np.asarray(BEAM.origin, float)
    t = float((mid - o) @ d)
    assert np.linalg.norm(o + t * d - mid) < 1e-3          # within 1 mm of the middle
    incidence = math.acos(float(-d @ normal))
    n550 = float(GLASS.n(550.0))
    # minimum deviation: sin i = n·sin(A/2), the ray inside parallel to the base
    assert math.degrees(incidence) == pytest.approx(
        math.degrees(math.asin(n550 * math.sin(APEX / 2))), abs=0.01)


@pytest.mark.parametrize("nm", [450.0, 550.0, 650.0])
def test_each_colour_leaves_deviated_as_the_prism_formula_says_and_meets_the_wall(nm):
    _, normal = _left_face()
    d = _unit(BEAM.direction)
    path = spectral.trace_path(SCENE, BEAM.origin, BEAM.direction, nm)
    refractions = [e for e in path if e.kind == "refract"]
    assert len(refractions) == 2
    out = refractions[-1].direction_out
    ok, delta = prism_deviation(math.acos(float(-d @ normal)), APEX, float(GLASS.n(nm)))
    assert ok and math.degrees(math.acos(float(out @ d))) == pytest.approx(
        math.degrees(float(delta)), abs=0.01)
    last = path[-1]
    assert last.kind == "absorb" and last.material == "wall"
    y, z = last.point[1], last.point[2]
    half = np.asarray(WALL.size) / 2
    assert abs(z - WALL.point[2]) < half[0] and abs(y - WALL.point[1]) < half[1]


def test_violet_is_bent_further_than_red():
    ends = [spectral.trace_path(SCENE, BEAM.origin, BEAM.direction, nm)[-1].point
            for nm in (420.0, 680.0)]
    # deviation turns the beam towards the prism's base (−z); violet more than red
    assert ends[0][2] < ends[1][2] - 0.05
