"""Physics checks of the renderer's optics, traced through :func:`spectral.trace_path`.

Every expected value is a closed form written here, from the indices of refraction the
catalogue's coefficients give (the formulas n(λ) are written here too); nothing expected
comes from the code under test. The cases (issue "optics bench"):

- Snell at a plane interface, eq. (10) of [SHADING], ``n1 sin θ1 = n2 sin θ2``, incidence
  0-89° in 1° steps, air→water, air→light crown, air→heavy crown, light crown→air (total
  internal reflection beyond the critical angle): refracted angle, the unpolarised Fresnel
  reflectance ``R = (Rs + Rp)/2`` of the s and p formulas [BornWolf §1.5] with ``T = 1 − R``,
  and the TIR onset;
- a thick slab's lateral shift ``d = t sin θ (1 − cos θ/√(n² − sin² θ))`` [Hecht ch. 5];
- an equilateral prism: deviation ``δ(θ1) = θ1 + asin(n sin(A − asin(sin θ1/n))) − A`` and
  the minimum deviation, ``n = sin((A + δmin)/2)/sin(A/2)`` [Hecht ch. 5], at the F, d and C
  lines for N-BK7 and N-SF11;
- a biconvex N-BK7 singlet: paraxial back focal length from the thick-lens formula
  ``1/f = (n−1)(1/R1 − 1/R2 + (n−1)t/(n R1 R2))``, ``BFL = f (1 − (n−1)t/(n R1))``
  [Hecht ch. 6] at F, d and C from rays at small heights; longitudinal chromatic aberration
  ``BFL_C − BFL_F``; spherical aberration: the marginal ray's focus, from an exact meridional
  trace through the two spheres written here, lies short of the paraxial focus;
- a water sphere: the Descartes rainbow angles, ``cos² i = (n² − 1)/(k² + 2k)`` for k
  internal reflections, deviation ``D = 2(i − r) + k(π − 2r)`` [Nussenzveig1977], primary
  ``π − D1``, secondary ``D2 − π``, at 400 and 700 nm;
- reversibility: a ray traced back along its exit direction returns to its origin.

Measured values come from :class:`spectral.optics_bench.trace.PathTracer` (one launch per batch of
rays). Extrema (minimum deviation, rainbow angles) are found by zooming a grid of traced
rays onto the extremum and fitting a parabola to the last five points.

Public objects
--------------
:class:`CheckResult`, :func:`run_checks`, :func:`format_table`, :func:`markdown_report`,
:data:`TOLERANCES`.

References
----------
- [SHADING] The lecture on surface shading methods; eq. (10) Snell's law.
- [BornWolf] M. Born and E. Wolf, *Principles of Optics*, 7th ed. (1999), §1.5.
- [Hecht] E. Hecht, *Optics*, 5th ed. (2017), ch. 5 (prisms, slabs), ch. 6 (thick lenses).
- [Nussenzveig1977] H. M. Nussenzveig, "The theory of the rainbow", Sci. Am. 236(4),
  116-127 (1977).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from spectral.physics.dispersion import FRAUNHOFER_NM, CauchyIOR, ConstantIOR, SellmeierIOR
from spectral.physics.glasses import GLASSES

__all__ = ["CheckResult", "run_checks", "format_table", "markdown_report", "TOLERANCES",
           "FAMILIES"]

LINES = ("F", "d", "C")
APEX_DEG = 60.0

#: Tolerance per (family, precision); the issue's value unless a note says otherwise.
TOLERANCES = {
    "snell": {"float32": 1e-5, "float64": 1e-5},        # rad
    "fresnel": {"float32": 1e-5, "float64": 1e-5},      # absolute, R and T
    "tir": {"float32": 0.0, "float64": 0.0},            # mis-classified angles
    "slab": {"float32": 1e-5, "float64": 1e-5},         # fraction of t
    "prism": {"float32": 1e-3, "float64": 1e-6},        # degrees
    "lens": {"float32": 1e-3, "float64": 1e-3},         # fraction of f
    "rainbow": {"float32": 0.05, "float64": 0.05},      # degrees
    "reverse": {"float32": 1e-4, "float64": 1e-8},      # m, on a scene of size ~1 m
}


@dataclass(frozen=True)
class CheckResult:
    """One row of the report: |measured − expected| against a tolerance."""

    family: str
    case: str
    precision: str
    expected: float
    measured: float
    error: float
    tolerance: float
    unit: str

    @property
    def passed(self) -> bool:
        return bool(np.isfinite(self.error)) and self.error <= self.tolerance


# --------------------------------------------------------------------------- closed forms

def index_of(name: str, wavelength_nm: float) -> float:
    """n(λ) of a catalogue medium, by its formula written here (the coefficients are the
    catalogue's data): constant, Cauchy A + B/λ² + C/λ⁴, Sellmeier n² = 1 + Σ Bλ²/(λ² − C)."""
    model = GLASSES[name].model
    lam = wavelength_nm * 1e-3
    if isinstance(model, ConstantIOR):
        return model.n_value
    if isinstance(model, CauchyIOR):
        return model.a + model.b_um2 / lam ** 2 + model.c_um4 / lam ** 4
    assert isinstance(model, SellmeierIOR)
    return math.sqrt(1.0 + sum(b * lam ** 2 / (lam ** 2 - c)
                               for b, c in zip(model.b, model.c_um2)))


def fresnel_unpolarised(n1: float, n2: float, theta_i: float) -> float:
    """(Rs + Rp)/2 with Rs = ((n1 cos i − n2 cos t)/(n1 cos i + n2 cos t))²,
    Rp = ((n1 cos t − n2 cos i)/(n1 cos t + n2 cos i))²; 1 beyond the critical angle."""
    s = n1 * math.sin(theta_i) / n2
    if s >= 1.0:
        return 1.0
    ci, ct = math.cos(theta_i), math.sqrt(1.0 - s * s)
    rs = (n1 * ci - n2 * ct) / (n1 * ci + n2 * ct)
    rp = (n1 * ct - n2 * ci) / (n1 * ct + n2 * ci)
    return 0.5 * (rs * rs + rp * rp)


def slab_shift(t: float, theta: float, n: float) -> float:
    """Lateral shift d = t sin θ (1 − cos θ / √(n² − sin² θ)) of a slab in vacuum."""
    return t * math.sin(theta) * (1.0 - math.cos(theta) / math.sqrt(n * n - math.sin(theta) ** 2))


def prism_deviation(theta1: float, apex: float, n: float) -> float:
    """δ = θ1 + asin(n sin(A − asin(sin θ1 / n))) − A (radians, prism in vacuum)."""
    return theta1 + math.asin(n * math.sin(apex - math.asin(math.sin(theta1) / n))) - apex


def prism_min_deviation(apex: float, n: float) -> float:
    """δmin from n = sin((A + δmin)/2) / sin(A/2)."""
    return 2.0 * math.asin(n * math.sin(apex / 2.0)) - apex


def thick_lens_bfl(n: float, r1: float, r2: float, t: float) -> tuple[float, float]:
    """(f, BFL): 1/f = (n−1)(1/R1 − 1/R2 + (n−1)t/(n R1 R2)), BFL = f(1 − (n−1)t/(n R1))."""
    f = 1.0 / ((n - 1.0) * (1.0 / r1 - 1.0 / r2 + (n - 1.0) * t / (n * r1 * r2)))
    return f, f * (1.0 - (n - 1.0) * t / (n * r1))


def _refract2(d: np.ndarray, nrm: np.ndarray, n1: float, n2: float) -> np.ndarray:
    """Vector Snell in the meridional plane (nrm against d)."""
    c = -float(d @ nrm)
    k = n1 / n2
    return k * d + (k * c - math.sqrt(1.0 - k * k * (1.0 - c * c))) * nrm


def exact_marginal_bfl(n: float, r1: float, r2: float, t: float, h: float) -> float:
    """Back focal distance of a ray parallel to the axis at height h, by an exact trace
    through the two spherical faces (vertices at z = ∓t/2), in 2-D (z, y)."""
    p = np.array([-10.0, h])
    d = np.array([1.0, 0.0])
    for r, zv, n1, n2 in ((r1, -t / 2, 1.0, n), (r2, t / 2, n, 1.0)):
        c = np.array([zv + r, 0.0])
        oc = p - c
        b = float(oc @ d)
        disc = b * b - (float(oc @ oc) - r * r)
        s = -b - math.copysign(math.sqrt(disc), r)  # the cap on the vertex's side
        p = p + s * d
        nrm = (p - c) / abs(r)
        if nrm @ d > 0:
            nrm = -nrm
        d = _refract2(d, nrm, n1, n2)
    return float(p[0] - p[1] * d[0] / d[1] - t / 2)


def descartes_rainbow(n: float, k: int) -> float:
    """Rainbow angle from the antisolar point, radians: cos² i = (n² − 1)/(k² + 2k),
    D = 2(i − r) + k(π − 2r); primary (k = 1) π − D, secondary (k = 2) D − π."""
    i = math.acos(math.sqrt((n * n - 1.0) / (k * k + 2 * k)))
    r = math.asin(math.sin(i) / n)
    dev = 2.0 * (i - r) + k * (math.pi - 2.0 * r)
    return math.pi - dev if k == 1 else dev - math.pi


# --------------------------------------------------------------------------- helpers

def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Unsigned angle between unit vectors, rows of a and b, well conditioned near 0 and π."""
    a = np.atleast_2d(a)
    b = np.atleast_2d(b)
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1))


def _extremum(f: Callable[[np.ndarray], np.ndarray], lo: float, hi: float, maximum: bool,
              rounds: int = 8, points: int = 33) -> float:
    """The extreme value of f on [lo, hi]: a grid zoomed onto the extremum, then a parabola
    through the last five points. f takes and returns arrays (one launch a round)."""
    sign = -1.0 if maximum else 1.0
    for _ in range(rounds):
        x = np.linspace(lo, hi, points)
        y = sign * f(x)
        i = int(np.clip(np.nanargmin(y), 2, points - 3))
        lo, hi = x[i - 2], x[i + 2]
    x = np.linspace(lo, hi, 5)
    y = sign * f(x)
    c = np.polyfit(x - x[2], y, 2)
    best = c[2] - c[1] ** 2 / (4 * c[0]) if c[0] > 0 else float(np.nanmin(y))
    return sign * float(min(best, float(np.nanmin(y))))


def _row(family, case, precision, expected, measured, unit, error=None, scale=1.0):
    err = abs(measured - expected) / scale if error is None else error
    return CheckResult(family, case, precision, float(expected), float(measured), float(err),
                       TOLERANCES[family][precision], unit)


def _tracer(scene: dict, precision: str):
    from spectral.optics_bench.trace import PathTracer

    return PathTracer(scene, precision)


def _material(ior) -> dict:
    return {"kt": 1.0, "ior": ior}


# --------------------------------------------------------------------------- the checks

SNELL_PAIRS = (("air", "water"), ("air", "light crown"), ("air", "heavy crown"),
               ("light crown", "air"))


def _snell_scene(n1: str, n2: str) -> dict:
    """Medium n2 fills y < 0 inside a larger block of medium n1 (so the media stack holds
    both, as for a camera in air)."""
    return {"materials": {"m1": _material(n1), "m2": _material(n2)},
            "objects": [{"type": "box", "center": [0, 0, 0], "size": [40, 40, 40],
                         "material": "m1"},
                        {"type": "box", "center": [0, -5, 0], "size": [20, 10, 20],
                         "material": "m2"}]}


def check_snell(precision: str) -> list[CheckResult]:
    lam = FRAUNHOFER_NM["d"]
    theta = np.radians(np.arange(0.0, 90.0, 1.0))
    out = []
    for a, b in SNELL_PAIRS:
        n1, n2 = index_of(a, lam), index_of(b, lam)
        if a == "air":  # from above, in air, down onto the top face of the second medium
            o = np.stack([-np.sin(theta), np.cos(theta), 0 * theta], 1)
            scene = _snell_scene(a, b)
        else:           # from inside the glass up to its top face, air above
            o = np.stack([-np.sin(theta), -np.cos(theta), 0 * theta], 1)
            scene = _snell_scene(b, a)
        d = -o
        ev, _, _ = _tracer(scene, precision).trace_raw(o, d, lam, max_events=2)
        first = ev[:, 0]
        kind = first["kind"]
        tir_expected = n1 * np.sin(theta) / n2 >= 1.0
        tir_measured = kind == 2
        ok = ~tir_expected
        t = np.asarray(first["d_out"], float)
        theta_t = np.arctan2(np.abs(t[:, 0]), np.abs(t[:, 1]))
        expect_t = np.arcsin(np.clip(n1 * np.sin(theta) / n2, -1, 1))
        label = f"{a} → {b} (n {n1:.5f} → {n2:.5f}), θ 0-89°"
        err = float(np.max(np.abs(theta_t[ok] - expect_t[ok]))) if kind[ok].size else 0.0
        if np.any(kind[ok] != 1):
            err = math.inf
        out.append(_row("snell", f"Snell eq. (10) refraction angle, {label}", precision, 0.0,
                        err, "rad", error=err))
        r_cf = np.array([fresnel_unpolarised(n1, n2, th) for th in theta])
        r_ev = np.asarray(first["fresnel"], float)
        # refracted weight T = 1 − R where it refracts; R = 1 where TIR
        t_ev = np.asarray(first["weight"], float)
        err_r = float(np.max(np.abs(r_ev - r_cf)))
        err_t = float(np.max(np.abs(t_ev[ok] - (1.0 - r_cf[ok])))) if ok.any() else 0.0
        out.append(_row("fresnel", f"Fresnel R = (Rs + Rp)/2 and T = 1 − R, {label}",
                        precision, 0.0, max(err_r, err_t), "", error=max(err_r, err_t)))
        if a != "air":
            wrong = int(np.count_nonzero(tir_measured != tir_expected))
            crit = math.degrees(math.asin(n2 / n1))
            out.append(_row("tir", f"TIR exactly beyond θc = {crit:.3f}°, {a} → {b}",
                            precision, 0, wrong, "angles", error=float(wrong)))
    return out


def check_slab(precision: str) -> list[CheckResult]:
    lam = FRAUNHOFER_NM["d"]
    thick = 1.0
    theta = np.radians(np.arange(0.0, 81.0, 5.0))
    out = []
    for glass in ("light crown", "heavy crown", "N-BK7"):
        n = index_of(glass, lam)
        scene = {"materials": {"g": _material(glass)},
                 "objects": [{"type": "box", "center": [0, 0, 0], "size": [40, thick, 40],
                              "material": "g"}]}
        d = np.stack([np.sin(theta), -np.cos(theta), 0 * theta], 1)
        o = np.array([0.0, thick / 2, 0.0]) - 2.0 * d
        ev, counts, _ = _tracer(scene, precision).trace_raw(o, d, lam, max_events=3)
        exit_ = ev[:, 1]
        p = np.asarray(exit_["point"], float)
        dout = np.asarray(exit_["d_out"], float)
        rel = p - o
        shift = np.linalg.norm(rel - np.sum(rel * d, 1)[:, None] * d, axis=1)
        expect = np.array([slab_shift(thick, th, n) for th in theta])
        err = float(np.max(np.abs(shift - expect))) / thick
        if np.any(exit_["kind"] != 1) or float(np.max(_angle(dout, d))) > 1e-5:
            err = math.inf
        out.append(_row("slab", f"slab lateral shift d = t sinθ(1 − cosθ/√(n² − sin²θ)), "
                        f"{glass} n = {n:.5f}, θ 0-80°", precision, 0.0, err, "of t",
                        error=err))
    return out


def _prism_rays(theta1: np.ndarray, side: float = 1.0):
    """Rays in z = 0 aimed at the middle of the left face, at incidence θ1 from below the
    face normal (the side that bends towards the base)."""
    apex = math.radians(APEX_DEG)
    height = side / 2 / math.tan(apex / 2)
    face_in = math.atan2(-side / 2, height)  # direction of the inward normal of the left face
    ang = face_in + theta1
    d = np.stack([np.cos(ang), np.sin(ang), 0 * ang], 1)
    mid = np.array([-side / 4, height / 2, 0.0])
    return mid - 2.0 * d, d


def _prism_deviation_traced(tracer, lam: float, theta1: np.ndarray) -> np.ndarray:
    o, d = _prism_rays(theta1)
    ev, counts, _ = tracer.trace_raw(o, d, lam, max_events=3)
    good = (ev[:, 0]["kind"] == 1) & (ev[:, 1]["kind"] == 1) & (ev[:, 2]["kind"] == 4)
    dev = _angle(np.asarray(ev[:, 0]["d_in"], float), np.asarray(ev[:, 1]["d_out"], float))
    return np.where(good, dev, np.nan)


def check_prism(precision: str) -> list[CheckResult]:
    apex = math.radians(APEX_DEG)
    out = []
    for glass in ("N-BK7", "N-SF11"):
        scene = {"materials": {"g": _material(glass)},
                 "objects": [{"type": "prism", "side": 1.0, "apex_deg": APEX_DEG,
                              "length": 2.0, "material": "g"}]}
        tracer = _tracer(scene, precision)
        for line in LINES:
            lam = FRAUNHOFER_NM[line]
            n = index_of(glass, lam)
            # incidences at which the ray emerges from the second face (no TIR there)
            graze = math.asin(n * math.sin(apex - math.asin(1.0 / n)))
            theta1 = np.radians(np.linspace(math.degrees(graze) + 2.0, 85.0, 30))
            dev = _prism_deviation_traced(tracer, lam, theta1)
            expect = np.array([prism_deviation(t, apex, n) for t in theta1])
            err = float(np.max(np.degrees(np.abs(dev - expect))))
            out.append(_row("prism", f"prism deviation δ(θ1), {glass} {line} line, θ1 "
                            f"{math.degrees(theta1[0]):.1f}-85°", precision, 0.0, err, "deg",
                            error=err))
            dmin_cf = prism_min_deviation(apex, n)
            dmin = _extremum(lambda t: _prism_deviation_traced(tracer, lam, t),
                             theta1[0], theta1[-1], maximum=False)
            out.append(_row("prism", f"prism minimum deviation, {glass} {line} line "
                            f"(n = {n:.6f})", precision, math.degrees(dmin_cf),
                            math.degrees(dmin), "deg"))
    return out


LENS = {"r1": 0.5, "r2": -0.5, "thickness": 0.06, "diameter": 0.3}


def _lens_bfl_traced(tracer, lam: float, heights: np.ndarray) -> np.ndarray:
    o = np.stack([0 * heights, heights, np.full_like(heights, -1.0)], 1)
    d = np.array([[0.0, 0.0, 1.0]])
    ev, _, _ = tracer.trace_raw(o, d, lam, max_events=3)
    ex = ev[:, 1]
    p = np.asarray(ex["point"], float)
    v = np.asarray(ex["d_out"], float)
    z = p[:, 2] - p[:, 1] * v[:, 2] / v[:, 1]
    good = (ev[:, 0]["kind"] == 1) & (ex["kind"] == 1)
    return np.where(good, z - LENS["thickness"] / 2, np.nan)


def check_lens(precision: str) -> list[CheckResult]:
    scene = {"materials": {"g": _material("N-BK7")},
             "objects": [{"type": "lens", **LENS, "material": "g"}]}
    tracer = _tracer(scene, precision)
    r1, r2, t = LENS["r1"], LENS["r2"], LENS["thickness"]
    semi = LENS["diameter"] / 2
    small = semi * np.linspace(0.01, 0.06, 6)  # paraxial: BFL(h) = a + b h² + c h⁴, a at h → 0
    out, bfl = [], {}
    f_d = thick_lens_bfl(index_of("N-BK7", FRAUNHOFER_NM["d"]), r1, r2, t)[0]
    for line in LINES:
        n = index_of("N-BK7", FRAUNHOFER_NM[line])
        f, bfl_cf = thick_lens_bfl(n, r1, r2, t)
        z = _lens_bfl_traced(tracer, FRAUNHOFER_NM[line], small)
        a = float(np.polyfit(small ** 2, z, 2)[-1])
        bfl[line] = (bfl_cf, a)
        out.append(_row("lens", f"singlet paraxial BFL (thick lens), N-BK7 {line} line, "
                        f"f = {f:.6f} m", precision, bfl_cf, a, "of f", scale=f))
    lca_cf = bfl["C"][0] - bfl["F"][0]
    lca = bfl["C"][1] - bfl["F"][1]
    out.append(_row("lens", f"longitudinal chromatic aberration BFL_C − BFL_F (> 0: blue "
                    f"focuses short; thin lens f/V ≈ {f_d / 64.17:.5f} m)", precision, lca_cf,
                    lca, "of f", error=abs(lca - lca_cf) / f_d if lca > 0 else math.inf))
    n_d = index_of("N-BK7", FRAUNHOFER_NM["d"])
    h = 0.9 * semi
    marg_cf = exact_marginal_bfl(n_d, r1, r2, t, h)
    marg = float(_lens_bfl_traced(tracer, FRAUNHOFER_NM["d"], np.array([h]))[0])
    out.append(_row("lens", f"marginal ray focus at h = {h:.3f} m (exact two-sphere trace), "
                    "d line", precision, marg_cf, marg, "of f", scale=f_d))
    lsa_cf = bfl["d"][0] - marg_cf
    lsa = bfl["d"][1] - marg
    out.append(_row("lens", "spherical aberration: marginal focus short of paraxial by "
                    "BFL_par − BFL_marg > 0", precision, lsa_cf, lsa, "of f",
                    error=abs(lsa - lsa_cf) / f_d if lsa > 0 else math.inf))
    return out


def _rainbow_traced(tracer, lam: float, k: int, b: np.ndarray) -> np.ndarray:
    """Angle from the antisolar point, π − angle(d_in, d_out), of rays at impact b."""
    o = np.stack([0 * b, b, np.full_like(b, 3.0)], 1)
    d = np.array([[0.0, 0.0, -1.0]])
    seq = ["refract"] + ["reflect"] * k + ["refract"]
    ev, counts, _ = tracer.trace_raw(o, d, lam, max_events=k + 3, branch=seq)
    last = ev[:, k + 1]
    kinds_ok = (last["kind"] == 1) & (ev[:, k + 2]["kind"] == 4)
    for j in range(1, k + 1):
        kinds_ok &= ev[:, j]["kind"] == 0
    ang = _angle(np.asarray(ev[:, 0]["d_in"], float), np.asarray(last["d_out"], float))
    return np.where(kinds_ok, math.pi - ang, np.nan)


def check_rainbow(precision: str) -> list[CheckResult]:
    scene = {"materials": {"w": _material("water")},
             "objects": [{"type": "sphere", "radius": 1.0, "material": "w"}]}
    tracer = _tracer(scene, precision)
    out = []
    for k, name in ((1, "primary"), (2, "secondary")):
        for lam in (400.0, 700.0):
            n = index_of("water", lam)
            expect = descartes_rainbow(n, k)
            got = _extremum(lambda b: _rainbow_traced(tracer, lam, k, b), 0.02, 0.995,
                            maximum=(k == 1))
            out.append(_row("rainbow", f"rainbow {name} (Descartes), water {lam:.0f} nm, "
                            f"n = {n:.6f}", precision, math.degrees(expect), math.degrees(got),
                            "deg"))
    return out


def check_reverse(precision: str) -> list[CheckResult]:
    cases = (
        ("prism N-SF11, F line", {"materials": {"g": _material("N-SF11")}, "objects": [
            {"type": "prism", "side": 1.0, "apex_deg": APEX_DEG, "length": 2.0,
             "material": "g"}]}, *_prism_rays(np.radians([55.0, 62.0, 70.0]))),
        ("singlet N-BK7, F line", {"materials": {"g": _material("N-BK7")}, "objects": [
            {"type": "lens", **LENS, "material": "g"}]},
         np.array([[0.0, 0.02, -1.0], [0.03, 0.08, -1.0], [0.0, 0.13, -1.0]]),
         np.array([[0.0, 0.0, 1.0], [0.0, -0.05, 1.0], [0.01, 0.0, 1.0]])),
    )
    out = []
    lam = FRAUNHOFER_NM["F"]
    for label, scene, o, d in cases:
        tracer = _tracer(scene, precision)
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        fwd = tracer.trace(o, d, lam)
        worst = 0.0
        for path, o0, d0 in zip(fwd, o, d):
            exit_ = [e for e in path if e.kind != "escape"][-1]
            start = exit_.point + 2.0 * exit_.direction_out
            back = tracer.trace(start[None], -exit_.direction_out[None], lam)[0]
            last = [e for e in back if e.kind != "escape"][-1]
            rel = o0 - last.point
            dist = np.linalg.norm(rel - (rel @ last.direction_out) * last.direction_out)
            turn = float(_angle(last.direction_out, -d0)[0])
            ok = len(back) == len(path) and [e.kind for e in back] == path.kinds
            worst = max(worst, dist, turn) if ok else math.inf
        out.append(_row("reverse", f"reversibility: traced back along its exit, {label}, "
                        "returns to its origin (distance m, angle rad)", precision, 0.0, worst,
                        "m", error=worst))
    return out


FAMILIES = {"snell": check_snell, "slab": check_slab, "prism": check_prism,
            "lens": check_lens, "rainbow": check_rainbow, "reverse": check_reverse}


def run_checks(precisions: Iterable[str] = ("float32", "float64"),
               families: Iterable[str] | None = None) -> list[CheckResult]:
    """Run the checks; one :class:`CheckResult` per row, family by family."""
    out = []
    for fam in (families or FAMILIES):
        for p in precisions:
            out += FAMILIES[fam](p)
    return out


# --------------------------------------------------------------------------- reports

def _fmt(v: float) -> str:
    if not np.isfinite(v):
        return "fail"
    if v == 0.0:
        return "0"
    if abs(v) >= 1e-3 and abs(v) < 1e4:
        return f"{v:.7f}".rstrip("0").rstrip(".")
    return f"{v:.2e}"


def format_table(results: list[CheckResult]) -> str:
    """Plain-text table: case, precision, expected, measured, error, tolerance, pass."""
    w = max(len(r.case) for r in results)
    head = f"{'case':<{w}}  {'prec':<7} {'expected':>13} {'measured':>13} {'error':>10} " \
           f"{'tolerance':>10} {'unit':<6} pass"
    lines = [head, "-" * len(head)]
    for r in results:
        lines.append(f"{r.case:<{w}}  {r.precision:<7} {_fmt(r.expected):>13} "
                     f"{_fmt(r.measured):>13} {_fmt(r.error):>10} {_fmt(r.tolerance):>10} "
                     f"{r.unit:<6} {'yes' if r.passed else 'NO'}")
    n_fail = sum(not r.passed for r in results)
    lines.append(f"{len(results) - n_fail}/{len(results)} checks pass")
    return "\n".join(lines)


def markdown_report(results: list[CheckResult]) -> str:
    """``results/physics.md``: the table, what each precision meets, and how it was made."""
    lines = ["# Physics checks of the optics bench", "",
             "Written by `spectral check` (spectral/physics_checks.py). Every ray is traced by "
             "`spectral.trace_path`, i.e. the renderer's Warp funcs; every expected value is a "
             "closed form computed in the check. Errors are |measured − expected| in the unit "
             "shown (\"of f\", \"of t\": as a fraction of the focal length or slab thickness).",
             ""]
    lines += _precision_summary(results) + [""] + _notes(results) + [""]
    lines += ["| case | precision | expected | measured | error | tolerance | unit | pass |",
              "|---|---|---|---|---|---|---|---|"]
    for r in results:
        lines.append(f"| {r.case} | {r.precision} | {_fmt(r.expected)} | {_fmt(r.measured)} | "
                     f"{_fmt(r.error)} | {_fmt(r.tolerance)} | {r.unit} | "
                     f"{'yes' if r.passed else '**NO**'} |")
    n_fail = sum(not r.passed for r in results)
    lines += ["", f"{len(results) - n_fail} of {len(results)} checks pass."]
    return "\n".join(lines) + "\n"


def _precision_summary(results: list[CheckResult]) -> list[str]:
    out = ["## Worst error per family and precision", "",
           "| family | precision | worst error | tolerance | unit | pass |", "|---|---|---|---|---|---|"]
    for fam in FAMILIES if not results else dict.fromkeys(r.family for r in results):
        for p in dict.fromkeys(r.precision for r in results):
            rows = [r for r in results if r.family == fam and r.precision == p]
            if not rows:
                continue
            worst = max(rows, key=lambda r: (not r.passed, r.error / max(r.tolerance, 1e-300)))
            out.append(f"| {fam} | {p} | {_fmt(worst.error)} | {_fmt(worst.tolerance)} | "
                       f"{worst.unit} | {'yes' if all(r.passed for r in rows) else '**NO**'} |")
    return out


_NOTES = (
    "What limits each precision. float32 directions carry float32 rounding: the worst Snell "
    "and Fresnel rows are just below the critical angle of light crown → air, where θt and R "
    "change fastest with the incidence. Positions carry the ray offset off each surface "
    "(1e-5 × (1 + max |coordinate|) in float32, the renderer's `pack_scene` value; 1e-10 in "
    "float64): the slab shift, the focal distances and the reversibility errors scale with it "
    "in both precisions (compare the float32 and float64 rows: about 1e5 apart), while the "
    "prism's deviation, from plane faces, does not depend on it. Expected 0 marks a row whose "
    "measured value is already the worst |traced − closed form| over a sweep (of angles, "
    "incidences or rays). The reversibility tolerance is not in the issue: 10 × the ray "
    "offset in float32, 100 × in float64.",
)


def _notes(results: list[CheckResult]) -> list[str]:
    out = ["## Notes", ""] + list(_NOTES) + [""]
    for fam, tol in TOLERANCES.items():
        if tol["float32"] == tol["float64"]:
            continue
        r32 = [r for r in results if r.family == fam and r.precision == "float32"]
        if not r32:
            continue
        worst = max(r.error for r in r32)
        meets = worst <= tol["float64"]
        out.append(f"- {fam}: float32 worst error {_fmt(worst)} {r32[0].unit} "
                   f"{'meets' if meets else 'does not meet'} the float64 tolerance "
                   f"{_fmt(tol['float64'])} (its own is {_fmt(tol['float32'])}); "
                   + ("both precisions meet it." if meets else "only float64 meets it."))
    return out


def main(precisions=("float32", "float64"), families=None, out_md=None) -> int:
    """Run, print the table, write the Markdown report; 1 if any check fails."""
    t0 = time.perf_counter()
    results = run_checks(precisions, families)
    secs = time.perf_counter() - t0
    print(format_table(results) + f" ({secs:.1f} s)")
    if out_md is not None:
        from pathlib import Path

        Path(out_md).parent.mkdir(parents=True, exist_ok=True)
        Path(out_md).write_text(markdown_report(results), encoding="utf-8")
        print(f"wrote {out_md}")
    return 0 if all(r.passed for r in results) else 1
