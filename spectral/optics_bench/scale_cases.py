"""Scale-free precision: millimetre optics written in metres, and the same scenes scaled.

A ray leaving a surface starts past the error bound of its hit point, which scales with the
shape (:func:`kernels.scene_query.spawn_point`), so optics traced in float32 are as accurate
at any scale: a 1 mm water drop, a 10 mm glass plate and a 5 mm-thick singlet, written in
metres, each also scaled ×1e-3 and ×1e3, against the closed forms of
:mod:`spectral.physics.elements`. The tolerances are the issue's (float32): rainbow angles
within 2e-3° of Descartes, the plate's shift within 1e-4 of its thickness, the singlet's
paraxial back focal length within 1e-5 of itself.
"""

from __future__ import annotations

import math

import numpy as np

from spectral.optics_bench.cases import (LENS, CheckResult, _angle, _extremum,
                                         _lens_bfl_traced, _rainbow_traced, _scene, index_of)
from spectral.optics_bench.trace import PathTracer
from spectral.physics.dispersion import FRAUNHOFER_NM
from spectral.physics.elements import back_focal_length, rainbow_angle, slab_lateral_shift

SCALES = (1e-3, 1.0, 1e3)
DROP_M = 1e-3       # radius of the water drop
PLATE_M = 1e-2      # thickness of the glass plate
SINGLET_M = 5e-3    # centre thickness of the singlet (the bench singlet, scaled down)
TOLERANCES = {"drop": {"float32": 2e-3, "float64": 1e-9},         # degrees
              "plate": {"float32": 1e-4, "float64": 1e-12},       # of the thickness
              "singlet": {"float32": 1e-5, "float64": 1e-10}}     # of the BFL


def _row(kind: str, case: str, precision: str, expected: float, measured: float, err: float,
         unit: str) -> CheckResult:
    return CheckResult("scale", case, precision, float(expected), float(measured), float(err),
                       TOLERANCES[kind][precision], unit)


def _drop(precision: str, scale: float) -> list[CheckResult]:
    radius = DROP_M * scale
    tracer = PathTracer(_scene("water", type="sphere", radius=radius), precision)
    n = index_of("water", 550.0)
    out = []
    for k, name in ((1, "primary"), (2, "secondary")):
        got = math.degrees(_extremum(lambda b: _rainbow_traced(tracer, 550.0, k, b, radius),
                                     0.02, 0.995, maximum=(k == 1)))
        want = math.degrees(rainbow_angle(n, k))
        out.append(_row("drop", f"1 mm water drop in metres ×{scale:g}: rainbow {name}, "
                        "550 nm", precision, want, got, abs(got - want), "deg"))
    return out


def _plate(precision: str, scale: float) -> list[CheckResult]:
    thick = PLATE_M * scale
    lam = FRAUNHOFER_NM["d"]
    n = index_of("N-BK7", lam)
    theta = np.radians(np.arange(0.0, 81.0, 5.0))
    d = np.stack([np.sin(theta), -np.cos(theta), 0 * theta], 1)
    o = np.array([0.0, thick / 2, 0.0]) - 2.0 * thick * d
    scene = _scene("N-BK7", type="box", center=[0, 0, 0], size=[40 * thick, thick, 40 * thick])
    ev, _, _ = PathTracer(scene, precision).trace_raw(o, d, lam, max_events=3)
    exit_ = ev[:, 1]
    rel = np.asarray(exit_["point"], float) - o
    shift = np.linalg.norm(rel - np.sum(rel * d, 1)[:, None] * d, axis=1)
    err = float(np.max(np.abs(shift - slab_lateral_shift(thick, theta, n)))) / thick
    if np.any(exit_["kind"] != 1) or \
            float(np.max(_angle(np.asarray(exit_["d_out"], float), d))) > 1e-5:
        err = math.inf
    return [_row("plate", f"10 mm N-BK7 plate in metres ×{scale:g}: lateral shift, θ 0-80°",
                 precision, 0.0, err, err, "of t")]


def _singlet(precision: str, scale: float) -> list[CheckResult]:
    k = SINGLET_M / LENS["thickness"] * scale
    lens = {key: v * k for key, v in LENS.items()}
    tracer = PathTracer(_scene("N-BK7", type="lens", **lens), precision)
    lam = FRAUNHOFER_NM["d"]
    n = index_of("N-BK7", lam)
    small = lens["diameter"] / 2 * np.linspace(0.01, 0.06, 6)   # BFL(h) = a + b h² + c h⁴
    z = _lens_bfl_traced(tracer, lam, small, lens)
    got = float(np.polyfit(small ** 2, z, 2)[-1])
    want = float(back_focal_length(n, lens["r1"], lens["r2"], lens["thickness"]))
    return [_row("singlet", f"5 mm-thick N-BK7 singlet in metres ×{scale:g}: paraxial BFL",
                 precision, want, got, abs(got - want) / want, "of BFL")]


def check_scale(precision: str) -> list[CheckResult]:
    """Every case at every scale."""
    out = []
    for scale in SCALES:
        out += _drop(precision, scale) + _plate(precision, scale) + _singlet(precision, scale)
    return out
