"""Quantities derived from an n(λ) model, and Cauchy models fitted to data.

The Abbe number V_d summarises a glass's dispersion in one number; a two-term Cauchy model
with a given (n_d, V_d), or fitted to a Sellmeier glass, is what simpler scene formats and the
source text quote.

Public objects
--------------
:func:`abbe_number`, :func:`cauchy_from_abbe`, :func:`fit_cauchy`.

References
----------
- [SCHOTT] SCHOTT AG, *Optical Glass* data sheets and TIE-29 "Refractive index and
  dispersion" (2016): Abbe number V_d = (n_d − 1)/(n_F − n_C) and the Fraunhofer lines.
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np

from spectral.physics.dispersion import FRAUNHOFER_NM, CauchyIOR, IORModel, _real

__all__ = ["abbe_number", "cauchy_from_abbe", "fit_cauchy"]


def abbe_number(model: IORModel) -> float:
    """Abbe number V_d = (n_d − 1)/(n_F − n_C).

    Source: [SCHOTT]; d = 587.5618 nm (He), F = 486.1327 nm, C = 656.2725 nm (H).

    Parameters
    ----------
    model : ConstantIOR, CauchyIOR or SellmeierIOR
        The n(λ) model (for a spec, :func:`spectral.physics.ior_spec.make_ior` first).

    Returns
    -------
    float
        V_d; ``math.inf`` for a non-dispersive model (n_F = n_C).

    Examples
    --------
    >>> round(abbe_number(cauchy_from_abbe(1.5168, 64.17)), 6)
    64.17
    """
    n_f, n_d, n_c = (float(v) for v in model.n([FRAUNHOFER_NM["F"], FRAUNHOFER_NM["d"], FRAUNHOFER_NM["C"]]))
    if n_f == n_c:
        return math.inf
    return (n_d - 1.0) / (n_f - n_c)


def cauchy_from_abbe(n_d: float, v_d: float) -> CauchyIOR:
    """Two-term Cauchy n = A + B/λ² with the given n_d and Abbe number V_d, solved exactly.

    B = (n_d − 1) / (V_d (1/λ_F² − 1/λ_C²)), A = n_d − B/λ_d², λ in µm (lines of
    :data:`FRAUNHOFER_NM`), so that n(d) = n_d and (n_d − 1)/(n_F − n_C) = V_d exactly.
    Source: [SCHOTT] for V_d; the same (n_d, V_d) form as the glTF dispersion extension.

    Parameters
    ----------
    n_d : float
        Index at the d line, > 1.
    v_d : float
        Abbe number, > 0; ``math.inf`` gives B = 0 (no dispersion).

    Examples
    --------
    >>> m = cauchy_from_abbe(1.5168, 64.17)
    >>> round(float(m.n(587.5618)), 12)
    1.5168
    """
    n_d = _real("nd", n_d)
    if n_d <= 1.0:
        raise ValueError(f"nd must be > 1, got {n_d!r}")
    if isinstance(v_d, bool) or not isinstance(v_d, (Real, np.floating, np.integer)) or not v_d > 0:
        raise ValueError(f"vd must be a number > 0, got {v_d!r}")
    x_f, x_d, x_c = ((1e3 / FRAUNHOFER_NM[k]) ** 2 for k in ("F", "d", "C"))
    b = 0.0 if math.isinf(v_d) else (n_d - 1.0) / (float(v_d) * (x_f - x_c))
    return CauchyIOR(n_d - b * x_d, b)


def fit_cauchy(model: IORModel, terms: int = 2, range_nm: tuple[float, float] = (400.0, 700.0),
               samples: int = 256) -> CauchyIOR:
    """Least-squares Cauchy fit n ≈ A + B/λ² (+ C/λ⁴) to ``model`` over ``range_nm``.

    Linear least squares in x = 1/λ², λ in µm, on ``samples`` wavelengths evenly spaced in nm.

    Parameters
    ----------
    model : ConstantIOR, CauchyIOR or SellmeierIOR
        The n(λ) model to fit (for a spec, :func:`spectral.physics.ior_spec.make_ior` first).
    terms : {2, 3}
        2 fits (A, B); 3 fits (A, B, C).
    range_nm : (float, float)
        Fit range in nm, 0 < lo < hi.
    samples : int
        Number of wavelengths, ≥ terms.

    Examples
    --------
    >>> from spectral.physics.glasses import glass
    >>> fit = fit_cauchy(glass("N-BK7"))
    >>> abs(float(fit.n(550.0) - glass("N-BK7").n(550.0))) < 5e-4
    True
    """
    if terms not in (2, 3):
        raise ValueError(f"terms must be 2 or 3, got {terms!r}")
    lo, hi = (float(v) for v in range_nm)
    if not 0.0 < lo < hi:
        raise ValueError(f"range_nm must satisfy 0 < lo < hi, got {range_nm!r}")
    if samples < terms:
        raise ValueError(f"samples must be >= terms, got {samples!r}")
    w = np.linspace(lo, hi, int(samples))
    x = 1.0 / np.square(w * 1e-3)
    coef, *_ = np.linalg.lstsq(np.vander(x, terms, increasing=True), model.n(w), rcond=None)
    return CauchyIOR(*(float(v) for v in coef))
