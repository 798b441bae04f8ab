"""The case families of the physics checks: rays traced through
:class:`spectral.optics_bench.trace.PathTracer` (the renderer's Warp kernels) against the NumPy
reference optics, which shares no code with the kernels: n(λ) from the catalogue's models
(:mod:`spectral.physics.glasses`, :mod:`spectral.physics.dispersion`), one interface from
:mod:`spectral.physics.optics` (Snell's law, eq. (10) of [SHADING], n1 sin θ1 = n2 sin θ2, and
the Fresnel equations), whole elements from :mod:`spectral.physics.elements`. Only the marginal
ray's focus needs an exact trace through the lens's two spheres, written here on top of the
reference refraction. Extrema (minimum deviation, rainbow angles) are found by zooming a grid
of traced rays onto the extremum and fitting a parabola to the last five points.

References
----------
- [SHADING] The lecture on surface shading methods; eq. (10) Snell's law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from spectral.optics_bench.trace import PathTracer
from spectral.physics.dispersion import FRAUNHOFER_NM
from spectral.physics.elements import (back_focal_length, prism_deviation, prism_min_deviation,
                                       rainbow_angle, slab_lateral_shift, thick_lens_focal_length)
from spectral.physics.glasses import glass
from spectral.physics.optics import critical_angle, fresnel_dielectric, refract, snell_angle

__all__ = ["CheckResult", "TOLERANCES", "LENS", "check_snell", "check_slab", "check_prism",
           "check_lens", "check_rainbow", "check_reverse", "index_of", "exact_marginal_bfl"]

LINES = ("F", "d", "C")
APEX_DEG = 60.0

#: Tolerance per (family, precision); the issue's value unless a note says otherwise.
# float64 tolerances sit 10-100x above what the float64 twin measures (Snell and Fresnel
# ~1e-16, the slab ~6e-11 of t from the 1e-10 ray offset, prisms ~1e-13°, lenses ~8e-11 of f,
# rainbows ~4e-10° from the parabola fit of the extremum, reversal ~9e-11 m), so a float64
# regression to float32 arithmetic anywhere fails them.
TOLERANCES = {
    "snell": {"float32": 1e-5, "float64": 1e-12},       # rad
    "fresnel": {"float32": 1e-5, "float64": 1e-12},     # absolute, R and T
    "tir": {"float32": 0.0, "float64": 0.0},            # mis-classified angles
    "slab": {"float32": 1e-5, "float64": 1e-9},         # fraction of t
    "prism": {"float32": 1e-3, "float64": 1e-10},       # degrees
    "lens": {"float32": 1e-3, "float64": 1e-8},         # fraction of f
    "rainbow": {"float32": 0.05, "float64": 1e-7},      # degrees
    "reverse": {"float32": 1e-4, "float64": 1e-9},      # m, on a scene of size ~1 m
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


# --------------------------------------------------------------------------- helpers

def index_of(name: str, wavelength_nm: float) -> float:
    """n(λ) of a catalogue medium from its reference model (:mod:`spectral.physics.dispersion`)."""
    return float(glass(name).n(wavelength_nm))


def exact_marginal_bfl(n: float, r1: float, r2: float, t: float, h: float) -> float:
    """Back focal distance of a ray parallel to the axis at height h, by an exact meridional
    trace through the two spherical faces (vertices at z = ∓t/2), in the plane (z, y, 0); each
    refraction is :func:`spectral.physics.optics.refract`."""
    p = np.array([-10.0, h, 0.0])
    d = np.array([1.0, 0.0, 0.0])
    for r, zv, n1, n2 in ((r1, -t / 2, 1.0, n), (r2, t / 2, n, 1.0)):
        c = np.array([zv + r, 0.0, 0.0])
        oc = p - c
        b = float(oc @ d)
        disc = b * b - (float(oc @ oc) - r * r)
        s = -b - math.copysign(math.sqrt(disc), r)  # the cap on the vertex's side
        p = p + s * d
        ok, d = refract(d, (p - c) / abs(r), n2 / n1)
        if not ok:  # totally reflected inside the lens: no focus
            return math.nan
    return float(p[0] - p[1] * d[0] / d[1] - t / 2)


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


def _material(ior) -> dict:
    return {"kt": 1.0, "ior": ior}


def _scene(glass_name: str, **obj) -> dict:
    """One object of one glass."""
    return {"materials": {"g": _material(glass_name)}, "objects": [{**obj, "material": "g"}]}


def _prism_scene(glass_name: str) -> dict:
    return _scene(glass_name, type="prism", side=1.0, apex_deg=APEX_DEG, length=2.0)


# --------------------------------------------------------------------------- plane interfaces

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


def _snell_first_event(a: str, b: str, theta: np.ndarray, lam: float, precision: str):
    """The first event of rays at incidence θ onto the top face between media a and b."""
    if a == "air":  # from above, in air, down onto the top face of the second medium
        o = np.stack([-np.sin(theta), np.cos(theta), 0 * theta], 1)
        scene = _snell_scene(a, b)
    else:           # from inside the glass up to its top face, air above
        o = np.stack([-np.sin(theta), -np.cos(theta), 0 * theta], 1)
        scene = _snell_scene(b, a)
    ev, _, _ = PathTracer(scene, precision).trace_raw(o, -o, lam, max_events=2)
    return ev[:, 0]


def _snell_pair(a: str, b: str, precision: str) -> list[CheckResult]:
    """Refraction angle (eq. (10)), Fresnel R and T = 1 − R, and (from glass) the TIR onset."""
    lam = FRAUNHOFER_NM["d"]
    theta = np.radians(np.arange(0.0, 90.0, 1.0))
    n1, n2 = index_of(a, lam), index_of(b, lam)
    first = _snell_first_event(a, b, theta, lam, precision)
    kind = first["kind"]
    ok, expect_t = snell_angle(theta, n1, n2)
    t = np.asarray(first["d_out"], float)
    theta_t = np.arctan2(np.abs(t[:, 0]), np.abs(t[:, 1]))
    label = f"{a} → {b} (n {n1:.5f} → {n2:.5f}), θ 0-89°"
    err = float(np.max(np.abs(theta_t[ok] - expect_t[ok]))) if kind[ok].size else 0.0
    if np.any(kind[ok] != 1):
        err = math.inf
    out = [_row("snell", f"Snell eq. (10) refraction angle, {label}", precision, 0.0, err,
                "rad", error=err)]
    r_cf = fresnel_dielectric(np.cos(theta), n2 / n1)
    # refracted weight T = 1 − R where it refracts; R = 1 where TIR
    err_r = float(np.max(np.abs(np.asarray(first["fresnel"], float) - r_cf)))
    t_ev = np.asarray(first["weight"], float)
    err_t = float(np.max(np.abs(t_ev[ok] - (1.0 - r_cf[ok])))) if ok.any() else 0.0
    out.append(_row("fresnel", f"Fresnel R = (Rs + Rp)/2 and T = 1 − R, {label}", precision,
                    0.0, max(err_r, err_t), "", error=max(err_r, err_t)))
    if a != "air":
        wrong = int(np.count_nonzero((kind == 2) != ~ok))
        crit = math.degrees(critical_angle(n1, n2))
        out.append(_row("tir", f"TIR exactly beyond θc = {crit:.3f}°, {a} → {b}", precision,
                        0, wrong, "angles", error=float(wrong)))
    return out


def check_snell(precision: str) -> list[CheckResult]:
    """Snell, Fresnel and TIR at a plane interface, 0-89° in 1° steps, for each pair."""
    return [row for a, b in SNELL_PAIRS for row in _snell_pair(a, b, precision)]


def check_slab(precision: str) -> list[CheckResult]:
    """A slab's lateral shift against :func:`spectral.physics.elements.slab_lateral_shift`."""
    lam = FRAUNHOFER_NM["d"]
    thick = 1.0
    theta = np.radians(np.arange(0.0, 81.0, 5.0))
    out = []
    for name in ("light crown", "heavy crown", "N-BK7"):
        n = index_of(name, lam)
        scene = _scene(name, type="box", center=[0, 0, 0], size=[40, thick, 40])
        d = np.stack([np.sin(theta), -np.cos(theta), 0 * theta], 1)
        o = np.array([0.0, thick / 2, 0.0]) - 2.0 * d
        ev, _, _ = PathTracer(scene, precision).trace_raw(o, d, lam, max_events=3)
        exit_ = ev[:, 1]
        rel = np.asarray(exit_["point"], float) - o
        shift = np.linalg.norm(rel - np.sum(rel * d, 1)[:, None] * d, axis=1)
        err = float(np.max(np.abs(shift - slab_lateral_shift(thick, theta, n)))) / thick
        if np.any(exit_["kind"] != 1) or \
                float(np.max(_angle(np.asarray(exit_["d_out"], float), d))) > 1e-5:
            err = math.inf
        out.append(_row("slab", f"slab lateral shift d = t sinθ(1 − cosθ/√(n² − sin²θ)), "
                        f"{name} n = {n:.5f}, θ 0-80°", precision, 0.0, err, "of t",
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
    ev, _, _ = tracer.trace_raw(o, d, lam, max_events=3)
    good = (ev[:, 0]["kind"] == 1) & (ev[:, 1]["kind"] == 1) & (ev[:, 2]["kind"] == 4)
    dev = _angle(np.asarray(ev[:, 0]["d_in"], float), np.asarray(ev[:, 1]["d_out"], float))
    return np.where(good, dev, np.nan)


def _prism_line(tracer, name: str, line: str, precision: str) -> list[CheckResult]:
    """Deviation over the incidences that emerge, and the minimum deviation, at one line."""
    apex = math.radians(APEX_DEG)
    lam = FRAUNHOFER_NM[line]
    n = index_of(name, lam)
    # grazing exit: inside, the ray meets the second face at θc, the first at A − θc
    _, graze = snell_angle(apex - critical_angle(n, 1.0), n, 1.0)
    theta1 = np.radians(np.linspace(math.degrees(graze) + 2.0, 85.0, 30))
    dev = _prism_deviation_traced(tracer, lam, theta1)
    emerges, expect = prism_deviation(theta1, apex, n)
    err = float(np.max(np.degrees(np.abs(dev - expect)))) if np.all(emerges) else math.inf
    out = [_row("prism", f"prism deviation δ(θ1), {name} {line} line, θ1 "
                f"{math.degrees(theta1[0]):.1f}-85°", precision, 0.0, err, "deg", error=err)]
    dmin = _extremum(lambda t: _prism_deviation_traced(tracer, lam, t), theta1[0], theta1[-1],
                     maximum=False)
    out.append(_row("prism", f"prism minimum deviation, {name} {line} line (n = {n:.6f})",
                    precision, math.degrees(prism_min_deviation(apex, n)), math.degrees(dmin),
                    "deg"))
    return out


def check_prism(precision: str) -> list[CheckResult]:
    """An equilateral prism of N-BK7 and N-SF11 at the F, d and C lines."""
    out = []
    for name in ("N-BK7", "N-SF11"):
        tracer = PathTracer(_prism_scene(name), precision)
        for line in LINES:
            out += _prism_line(tracer, name, line, precision)
    return out


# --------------------------------------------------------------------------- curved surfaces

LENS = {"r1": 0.5, "r2": -0.5, "thickness": 0.06, "diameter": 0.3}


def _lens_bfl_traced(tracer, lam: float, heights: np.ndarray, lens: dict = LENS) -> np.ndarray:
    o = np.stack([0 * heights, heights, np.full_like(heights, -16.0 * lens["thickness"])], 1)
    d = np.array([[0.0, 0.0, 1.0]])
    ev, _, _ = tracer.trace_raw(o, d, lam, max_events=3)
    ex = ev[:, 1]
    p = np.asarray(ex["point"], float)
    v = np.asarray(ex["d_out"], float)
    z = p[:, 2] - p[:, 1] * v[:, 2] / v[:, 1]
    good = (ev[:, 0]["kind"] == 1) & (ex["kind"] == 1)
    return np.where(good, z - lens["thickness"] / 2, np.nan)


def _lens_paraxial(tracer, precision: str, bfl: dict) -> list[CheckResult]:
    """Paraxial BFL at F, d and C (filling ``bfl[line] = (closed form, traced)``) and the
    longitudinal chromatic aberration."""
    r1, r2, t = LENS["r1"], LENS["r2"], LENS["thickness"]
    small = LENS["diameter"] / 2 * np.linspace(0.01, 0.06, 6)  # BFL(h) = a + b h² + c h⁴
    out = []
    for line in LINES:
        n = index_of("N-BK7", FRAUNHOFER_NM[line])
        f, bfl_cf = thick_lens_focal_length(n, r1, r2, t), back_focal_length(n, r1, r2, t)
        z = _lens_bfl_traced(tracer, FRAUNHOFER_NM[line], small)
        bfl[line] = (bfl_cf, float(np.polyfit(small ** 2, z, 2)[-1]))  # a, at h → 0
        out.append(_row("lens", f"singlet paraxial BFL (thick lens), N-BK7 {line} line, "
                        f"f = {f:.6f} m", precision, bfl_cf, bfl[line][1], "of f", scale=f))
    f_d = thick_lens_focal_length(index_of("N-BK7", FRAUNHOFER_NM["d"]), r1, r2, t)
    lca_cf, lca = (bfl["C"][i] - bfl["F"][i] for i in (0, 1))
    out.append(_row("lens", f"longitudinal chromatic aberration BFL_C − BFL_F (> 0: blue "
                    f"focuses short; thin lens f/V ≈ {f_d / 64.17:.5f} m)", precision, lca_cf,
                    lca, "of f", error=abs(lca - lca_cf) / f_d if lca > 0 else math.inf))
    return out


def check_lens(precision: str) -> list[CheckResult]:
    """A biconvex N-BK7 singlet: paraxial BFL, chromatic and spherical aberration."""
    tracer = PathTracer(_scene("N-BK7", type="lens", **LENS), precision)
    bfl: dict = {}
    out = _lens_paraxial(tracer, precision, bfl)
    r1, r2, t = LENS["r1"], LENS["r2"], LENS["thickness"]
    n_d = index_of("N-BK7", FRAUNHOFER_NM["d"])
    f_d = thick_lens_focal_length(n_d, r1, r2, t)
    h = 0.9 * LENS["diameter"] / 2
    marg_cf = exact_marginal_bfl(n_d, r1, r2, t, h)
    marg = float(_lens_bfl_traced(tracer, FRAUNHOFER_NM["d"], np.array([h]))[0])
    out.append(_row("lens", f"marginal ray focus at h = {h:.3f} m (exact two-sphere trace), "
                    "d line", precision, marg_cf, marg, "of f", scale=f_d))
    lsa_cf, lsa = bfl["d"][0] - marg_cf, bfl["d"][1] - marg
    out.append(_row("lens", "spherical aberration: marginal focus short of paraxial by "
                    "BFL_par − BFL_marg > 0", precision, lsa_cf, lsa, "of f",
                    error=abs(lsa - lsa_cf) / f_d if lsa > 0 else math.inf))
    return out


def _rainbow_traced(tracer, lam: float, k: int, b: np.ndarray, radius: float = 1.0) -> np.ndarray:
    """Angle from the antisolar point, π − angle(d_in, d_out), of rays at impact b (in units
    of the drop's radius)."""
    o = np.stack([0 * b, b * radius, np.full_like(b, 3.0 * radius)], 1)
    d = np.array([[0.0, 0.0, -1.0]])
    seq = ["refract"] + ["reflect"] * k + ["refract"]
    ev, _, _ = tracer.trace_raw(o, d, lam, max_events=k + 3, branch=seq)
    last = ev[:, k + 1]
    kinds_ok = (last["kind"] == 1) & (ev[:, k + 2]["kind"] == 4)
    for j in range(1, k + 1):
        kinds_ok &= ev[:, j]["kind"] == 0
    ang = _angle(np.asarray(ev[:, 0]["d_in"], float), np.asarray(last["d_out"], float))
    return np.where(kinds_ok, math.pi - ang, np.nan)


def check_rainbow(precision: str) -> list[CheckResult]:
    """A water sphere's primary and secondary rainbow angles at 400 and 700 nm."""
    tracer = PathTracer(_scene("water", type="sphere", radius=1.0), precision)
    out = []
    for k, name in ((1, "primary"), (2, "secondary")):
        for lam in (400.0, 700.0):
            n = index_of("water", lam)
            got = _extremum(lambda b: _rainbow_traced(tracer, lam, k, b), 0.02, 0.995,
                            maximum=(k == 1))
            out.append(_row("rainbow", f"rainbow {name} (Descartes), water {lam:.0f} nm, "
                            f"n = {n:.6f}", precision, math.degrees(rainbow_angle(n, k)),
                            math.degrees(got), "deg"))
    return out


# --------------------------------------------------------------------------- reversibility

def _reverse_error(tracer, o: np.ndarray, d: np.ndarray, lam: float) -> float:
    """The worst distance (m) or turn (rad) between each ray's origin and the ray traced back
    along its exit; inf if the way back meets other events."""
    worst = 0.0
    for path, o0, d0 in zip(tracer.trace(o, d, lam), o, d):
        exit_ = [e for e in path if e.kind != "escape"][-1]
        start = exit_.point + 2.0 * exit_.direction_out
        back = tracer.trace(start[None], -exit_.direction_out[None], lam)[0]
        last = [e for e in back if e.kind != "escape"][-1]
        rel = o0 - last.point
        dist = np.linalg.norm(rel - (rel @ last.direction_out) * last.direction_out)
        turn = float(_angle(last.direction_out, -d0)[0])
        ok = len(back) == len(path) and [e.kind for e in back] == path.kinds
        worst = max(worst, dist, turn) if ok else math.inf
    return worst


def check_reverse(precision: str) -> list[CheckResult]:
    """A ray traced back along its exit direction returns to its origin."""
    cases = (
        ("prism N-SF11, F line", _prism_scene("N-SF11"),
         *_prism_rays(np.radians([55.0, 62.0, 70.0]))),
        ("singlet N-BK7, F line", _scene("N-BK7", type="lens", **LENS),
         np.array([[0.0, 0.02, -1.0], [0.03, 0.08, -1.0], [0.0, 0.13, -1.0]]),
         np.array([[0.0, 0.0, 1.0], [0.0, -0.05, 1.0], [0.01, 0.0, 1.0]])),
    )
    out = []
    for label, scene, o, d in cases:
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        worst = _reverse_error(PathTracer(scene, precision), o, d, FRAUNHOFER_NM["F"])
        out.append(_row("reverse", f"reversibility: traced back along its exit, {label}, "
                        "returns to its origin (distance m, angle rad)", precision, 0.0, worst,
                        "m", error=worst))
    return out
