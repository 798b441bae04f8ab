"""Physics checks of the renderer's optics: the runner, the report and ``spectral check``.

Rays are traced by :class:`spectral.optics_bench.trace.PathTracer`, i.e. the renderer's Warp
funcs; every expected value comes from the NumPy reference optics of :mod:`spectral.physics`,
which shares no code with the kernels (the families are in :mod:`spectral.optics_bench.cases`).
The cases (issue "optics bench"):

- Snell at a plane interface, eq. (10) of [SHADING], ``n1 sin θ1 = n2 sin θ2``, incidence
  0-89° in 1° steps, air→water, air→light crown, air→heavy crown, light crown→air (total
  internal reflection beyond the critical angle): refracted angle, the unpolarised Fresnel
  reflectance ``R = (Rs + Rp)/2`` [BornWolf §1.5] with ``T = 1 − R``, and the TIR onset;
- a thick slab's lateral shift ``d = t sin θ (1 − cos θ/√(n² − sin² θ))`` [Hecht ch. 5];
- an equilateral prism: deviation ``δ(θ1)`` and the minimum deviation [Hecht ch. 5], at the
  F, d and C lines for N-BK7 and N-SF11;
- a biconvex N-BK7 singlet: paraxial back focal length from the thick-lens formula
  [Hecht ch. 6] at F, d and C from rays at small heights; longitudinal chromatic aberration
  ``BFL_C − BFL_F``; spherical aberration: the marginal ray's focus, from an exact meridional
  trace through the two spheres, lies short of the paraxial focus;
- a water sphere: the Descartes rainbow angles [Nussenzveig1977], primary and secondary, at
  400 and 700 nm;
- reversibility: a ray traced back along its exit direction returns to its origin.

Public objects
--------------
:data:`FAMILIES`, :func:`run_checks`, :func:`format_table`, :func:`markdown_report`,
:func:`main`; the rows (:class:`~spectral.optics_bench.cases.CheckResult`) and their
:data:`~spectral.optics_bench.cases.TOLERANCES` are defined with the cases.

References
----------
- [SHADING] The lecture on surface shading methods; eq. (10) Snell's law.
- [BornWolf] M. Born and E. Wolf, *Principles of Optics*, 7th ed. (1999), §1.5.
- [Hecht] E. Hecht, *Optics*, 5th ed. (2017), ch. 5 (prisms, slabs), ch. 6 (thick lenses).
- [Nussenzveig1977] H. M. Nussenzveig, "The theory of the rainbow", Sci. Am. 236(4),
  116-127 (1977).
"""

from __future__ import annotations

import time
from typing import Iterable

import numpy as np

from spectral.optics_bench.cases import (TOLERANCES, CheckResult, check_lens, check_prism,
                                         check_rainbow, check_reverse, check_slab, check_snell)
from spectral.optics_bench.polar_cases import check_polarisation
from spectral.optics_bench.scale_cases import check_scale
from spectral.output import write_text

__all__ = ["FAMILIES", "run_checks", "format_table", "markdown_report", "main"]

FAMILIES = {"snell": check_snell, "slab": check_slab, "prism": check_prism,
            "lens": check_lens, "rainbow": check_rainbow, "reverse": check_reverse,
            "scale": check_scale, "polarisation": check_polarisation}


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
             "Written by `spectral check` (spectral/optics_bench/check.py). Every ray is traced "
             "by `spectral.trace_path`, i.e. the renderer's Warp funcs; every expected value is "
             "a closed form of the NumPy reference optics (`spectral.physics`), which shares no "
             "code with the kernels. Errors are |measured − expected| in the unit shown "
             "(\"of f\", \"of t\": as a fraction of the focal length or slab thickness).",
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
        write_text(out_md, markdown_report(results))
        print(f"wrote {out_md}")
    return 0 if all(r.passed for r in results) else 1
