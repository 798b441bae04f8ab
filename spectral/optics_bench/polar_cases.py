"""Polarisation checks: Stokes vectors traced through the renderer's kernels (each event's
Mueller matrix, :mod:`kernels.polarised`) against the Fresnel equations of
:mod:`spectral.physics.optics`, s and p followed separately.

- a lossless slab transmits (1 − Rs)/(1 + Rs) of s light and (1 − Rp)/(1 + Rp) of p light,
  summing every internal reflection (the tree of rays), at 0-89°;
- at Brewster's angle, tan θ_B = n, p light is not reflected at all;
- unpolarised light reflected at Brewster's angle is s-polarised, so a polariser whose axis
  lies in the plane of incidence (crossed with it) passes nothing;
- the primary rainbow's light is polarised tangentially: along Descartes' ray (refraction,
  one internal reflection, refraction) the degree of polarisation is
  (Is − Ip)/(Is + Ip), Is = Ts·Rs'·Ts', Ip = Tp·Rp'·Tp' (primes: inside the drop).
"""

from __future__ import annotations

import math

import numpy as np

from spectral.optics_bench.cases import CheckResult, _scene, index_of
from spectral.optics_bench.trace import PathTracer
from spectral.physics.optics import brewster_angle, fresnel_p, fresnel_s

TOLERANCES = {"float32": 1e-5, "float64": 1e-9}
S_LIGHT, P_LIGHT = (1.0, 1.0, 0.0, 0.0), (1.0, -1.0, 0.0, 0.0)   # frame x = s = +z below


def _row(case: str, precision: str, expected: float, measured: float, unit: str = "",
         tol: float | None = None) -> CheckResult:
    return CheckResult("polarisation", case, precision, float(expected), float(measured),
                       abs(float(measured) - float(expected)),
                       TOLERANCES[precision] if tol is None else tol, unit)


def _slab_rays(theta: float, thick: float = 1.0):
    d = np.array([math.sin(theta), -math.cos(theta), 0.0])   # the plane of incidence is xy
    return np.array([0.0, thick / 2, 0.0]) - 2.0 * d, d


def _slab_transmission(tracer, theta: float, stokes) -> float:
    """The intensity of all the light leaving the slab's far side (the tree of rays)."""
    o, d = _slab_rays(theta)
    path = tracer.trace([o], [d], 550.0, max_events=4000, branch="tree", min_weight=1e-15,
                        stokes=stokes, frame=(0.0, 0.0, 1.0))[0]
    return sum(float(e.stokes[0]) for e in path if e.kind == "escape" and e.point[1] < 0)


def check_slab_polarised(precision: str) -> list[CheckResult]:
    n = 1.5
    scene = _scene(1.5, type="box", center=[0, 0, 0], size=[1e6, 1.0, 1e6])
    tracer = PathTracer(scene, precision)
    worst = {"s": 0.0, "p": 0.0}
    for deg in (*range(0, 90, 5), 89):
        th = math.radians(deg)
        for name, light, refl in (("s", S_LIGHT, fresnel_s), ("p", P_LIGHT, fresnel_p)):
            r = float(refl(math.cos(th), n))
            got = _slab_transmission(tracer, th, light)
            worst[name] = max(worst[name], abs(got - (1 - r) / (1 + r)))
    return [_row(f"slab n = 1.5, θ 0-89°: {k} transmittance (1 − R{k})/(1 + R{k}), all "
                 "internal reflections", precision, 0.0, v, "", tol=TOLERANCES[precision])
            for k, v in worst.items()]


def check_brewster(precision: str) -> list[CheckResult]:
    n = 1.5
    th = float(brewster_angle(1.0, n))
    tracer = PathTracer(_scene(n, type="box", center=[0, 0, 0], size=[400, 1.0, 400]),
                        precision)
    o, d = _slab_rays(th)
    p_refl = tracer.trace([o], [d], 550.0, branch="reflect", stokes=P_LIGHT,
                          frame=(0.0, 0.0, 1.0))[0][0]
    un = tracer.trace([o], [d], 550.0, branch="reflect")[0][0]
    out = [_row(f"Brewster's angle θ_B = {math.degrees(th):.4f}°: p light reflected (Rp = 0)",
                precision, 0.0, p_refl.stokes[0])]
    # the reflected light, through a polariser along the frame's y (in the plane of
    # incidence): (I − Q)/2
    assert abs(abs(un.frame[2]) - 1.0) < 1e-6   # the reflected light's frame is s (= ±z)
    crossed = 0.5 * (un.stokes[0] - un.stokes[1])
    out.append(_row("unpolarised light reflected at θ_B through a polariser crossed with s",
                    precision, 0.0, crossed))
    return out


def check_rainbow_polarisation(precision: str) -> list[CheckResult]:
    n = index_of("water", 550.0)
    i = math.acos(math.sqrt((n * n - 1.0) / 3.0))       # Descartes' primary ray
    r = math.asin(math.sin(i) / n)
    t_s, t_p = 1 - fresnel_s(math.cos(i), n), 1 - fresnel_p(math.cos(i), n)
    r_s, r_p = fresnel_s(math.cos(r), 1 / n), fresnel_p(math.cos(r), 1 / n)
    i_s, i_p = t_s * r_s * t_s, t_p * r_p * t_p
    expected = (i_s - i_p) / (i_s + i_p)
    tracer = PathTracer(_scene("water", type="sphere", radius=1.0), precision)
    b = math.sin(i)                                        # impact parameter of that ray
    path = tracer.trace([[0.0, b, 3.0]], [0.0, 0.0, -1.0], 550.0,
                        branch=["refract", "reflect", "refract"])[0]
    out_ev = path[2]
    return [_row(f"primary rainbow's light, water n = {n:.6f}: degree of polarisation along "
                 "Descartes' ray", precision, expected, out_ev.degree_of_polarisation,
                 tol=1e-4 if precision == "float32" else 1e-9)]


def check_polarisation(precision: str) -> list[CheckResult]:
    return (check_slab_polarised(precision) + check_brewster(precision)
            + check_rainbow_polarisation(precision))
