"""Index-of-refraction models: the NumPy reference ("oracle") for dispersion.

Every model takes the wavelength in nanometres at the API (``wavelength_nm``) and holds its
coefficients in micrometre units, named in the field (``b_um2``, ``c_um4``, ``c_um2``), because
catalogues quote Cauchy and Sellmeier coefficients for λ in µm. A Cauchy B in nm² is 10⁶ times
larger than in µm²; a Sellmeier formula gives n², not n.

Public objects
--------------
- :class:`ConstantIOR`, :class:`CauchyIOR`, :class:`SellmeierIOR`: frozen models with
  ``n(wavelength_nm)``, ``is_dispersive``, ``kind`` and ``params()``.
- :func:`n_cauchy`, :func:`n_sellmeier`: the formulas as plain functions.
- :data:`FRAUNHOFER_NM`: the spectral lines catalogues quote.
- :func:`cauchy_through`: the two-term Cauchy model through two points.
- :func:`ior_from_params`: the inverse of ``params()``.

The Abbe number and Cauchy fits are in :mod:`spectral.physics.abbe`, the named media in
:mod:`spectral.physics.glasses`, and :func:`spectral.physics.ior_spec.make_ior` turns any
accepted specification (number, name, dict) into a model.

Packed form (what the Warp kernels receive)
-------------------------------------------
``model.params()`` is a tuple of :data:`PARAMS_LENGTH` = 13 floats ``(code, p0, ..., p11)``:

========  ====  =============================================  ==========================
kind      code  p0 .. p11                                      formula, λ = λ_nm / 1000
========  ====  =============================================  ==========================
constant  0     n, 0, ...                                      n
cauchy    1     A, B [µm²], C [µm⁴], 0, ...                    n = A + B/λ² + C/λ⁴
sellmeier 2     B1 .. B6, C1 .. C6 [µm²] (null terms: 0, 0)    n² = 1 + Σ Bᵢλ²/(λ² − Cᵢ)
========  ====  =============================================  ==========================

The code is stored as a float (0.0, 1.0, 2.0) so the tuple packs into one float array.

References
----------
- [Cauchy1836] A.-L. Cauchy, *Mémoire sur la dispersion de la lumière*, Prague (1836).
- [Sellmeier1871] W. Sellmeier, Ann. Phys. Chem. 219, 272-282 (1871).
- [SCHOTT] SCHOTT AG, *Optical Glass* data sheets and TIE-29 "Refractive index and
  dispersion" (2016): the Fraunhofer lines.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Real
from typing import ClassVar, Mapping, Union

import numpy as np

__all__ = [
    "ConstantIOR",
    "CauchyIOR",
    "SellmeierIOR",
    "IORModel",
    "KIND_CODES",
    "PARAMS_LENGTH",
    "FRAUNHOFER_NM",
    "n_cauchy",
    "n_sellmeier",
    "cauchy_through",
    "ior_from_params",
]

SELLMEIER_TERMS = 6
"""The most Sellmeier terms the kernels take (published water and crystal models use 4-5)."""
PARAMS_LENGTH = 1 + 2 * SELLMEIER_TERMS
"""Length of ``params()``: the kind code and twelve coefficients."""

KIND_CODES = {"constant": 0, "cauchy": 1, "sellmeier": 2}
"""Kind name -> code, the first entry of ``params()``."""

FRAUNHOFER_NM = {
    "i": 365.0146,   # Hg
    "h": 404.6561,   # Hg
    "g": 435.8343,   # Hg
    "F'": 479.9914,  # Cd
    "F": 486.1327,   # H
    "e": 546.0740,   # Hg
    "d": 587.5618,   # He
    "D": 589.2938,   # Na, mean of D1 and D2
    "C'": 643.8469,  # Cd
    "C": 656.2725,   # H
    "r": 706.5188,   # He
    "s": 852.11,     # Cs
    "t": 1013.98,    # Hg
}
"""Wavelengths in nm (in air) of the spectral lines glass catalogues quote, after [SCHOTT]."""


def _wavelength_um(wavelength_nm) -> np.ndarray:
    """Wavelength in µm as a float array; raises ValueError unless every value is > 0."""
    w = np.asarray(wavelength_nm, dtype=float)
    if not np.all(w > 0.0) or not np.all(np.isfinite(w)):
        bad = w[~((w > 0.0) & np.isfinite(w))] if w.ndim else w
        raise ValueError(f"wavelength_nm must be positive and finite, got {np.ravel(bad)[:3].tolist()}")
    return w * 1e-3


def _real(name: str, value, *, positive: bool = False, nonnegative: bool = False) -> float:
    """``value`` as a finite float, or ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (Real, np.floating, np.integer)):
        raise ValueError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if positive and v <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    if nonnegative and v < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return v


def n_cauchy(wavelength_nm, a: float, b_um2: float, c_um4: float = 0.0):
    """Cauchy dispersion n(λ) = A + B/λ² + C/λ⁴.

    Source: [Cauchy1836]; λ in µm, so B is in µm² and C in µm⁴ (λ_µm = λ_nm / 1000).
    Valid in the transparent range the coefficients were fitted to (usually the visible).

    Parameters
    ----------
    wavelength_nm : array_like
        Vacuum wavelength in nm, > 0.
    a : float
        A, dimensionless.
    b_um2 : float
        B in µm². 4200 nm² is 0.0042 µm².
    c_um4 : float, optional
        C in µm⁴.

    Returns
    -------
    numpy.ndarray or numpy.float64
        n, same shape as ``wavelength_nm``.

    Raises
    ------
    ValueError
        If a wavelength is not positive and finite.

    Examples
    --------
    >>> round(float(n_cauchy(500.0, 1.5, 0.0042)), 6)
    1.5168
    """
    inv_l2 = 1.0 / np.square(_wavelength_um(wavelength_nm))
    return (a + inv_l2 * (b_um2 + c_um4 * inv_l2))[()]


def n_sellmeier(wavelength_nm, b, c_um2):
    """Sellmeier dispersion n² = 1 + Σᵢ Bᵢλ²/(λ² − Cᵢ); returns n = √(n²).

    Source: [Sellmeier1871]; λ in µm, Cᵢ in µm² (some catalogues quote √Cᵢ in µm: square it).
    Valid between the resonances, in the range the coefficients were fitted to.

    Parameters
    ----------
    wavelength_nm : array_like
        Vacuum wavelength in nm, > 0.
    b : sequence of float
        Oscillator strengths Bᵢ, dimensionless.
    c_um2 : sequence of float
        Resonance terms Cᵢ in µm², same length as ``b``.

    Returns
    -------
    numpy.ndarray or numpy.float64
        n, same shape as ``wavelength_nm``.

    Raises
    ------
    ValueError
        If a wavelength is not positive and finite, sits on a resonance, or gives n² ≤ 0
        (inside an absorption band, where the formula has no real index).

    Examples
    --------
    >>> bk7 = ((1.03961212, 0.231792344, 1.01046945), (0.00600069867, 0.0200179144, 103.560653))
    >>> round(float(n_sellmeier(587.5618, *bk7)), 4)
    1.5168
    """
    l2 = np.square(_wavelength_um(wavelength_nm))
    n2 = np.ones_like(l2)
    with np.errstate(divide="ignore", invalid="ignore"):
        for bi, ci in zip(b, c_um2):
            n2 = n2 + bi * l2 / (l2 - ci)
    if not np.all(np.isfinite(n2) & (n2 > 0.0)):
        bad = (np.sqrt(l2) * 1e3)[~(np.isfinite(n2) & (n2 > 0.0))] if n2.ndim else np.sqrt(l2) * 1e3
        raise ValueError(f"Sellmeier n² is not positive at wavelength_nm = {np.ravel(bad)[:3].tolist()} "
                         f"(a resonance or absorption band of B={tuple(b)}, C_um2={tuple(c_um2)})")
    return np.sqrt(n2)[()]


@dataclass(frozen=True)
class ConstantIOR:
    """A non-dispersive index: n(λ) = n for every λ.

    Parameters
    ----------
    n : float
        The index, > 0.

    Examples
    --------
    >>> float(ConstantIOR(1.33).n(550.0))
    1.33
    """

    n_value: float
    kind: ClassVar[str] = "constant"

    def __init__(self, n: float):
        object.__setattr__(self, "n_value", _real("n", n, positive=True))

    def n(self, wavelength_nm):
        """n at ``wavelength_nm`` (array_like, nm, > 0): an array of the constant, same shape."""
        w = _wavelength_um(wavelength_nm)
        return np.full_like(w, self.n_value)[()]

    @property
    def is_dispersive(self) -> bool:
        """Always False."""
        return False

    def params(self) -> tuple[float, ...]:
        """Packed form ``(0.0, n, 0, ...)``; see the module docstring."""
        return (0.0, self.n_value) + (0.0,) * (PARAMS_LENGTH - 2)

    def __repr__(self) -> str:
        return f"ConstantIOR(n={self.n_value!r})"


@dataclass(frozen=True)
class CauchyIOR:
    """Cauchy dispersion n(λ) = A + B/λ² + C/λ⁴, λ in µm; see :func:`n_cauchy`.

    Parameters
    ----------
    a : float
        A, > 0.
    b_um2 : float
        B in µm². |B| ≥ 1 µm² is rejected: that is a B given in nm² (typical glass: 0.004).
    c_um4 : float, optional
        C in µm⁴. |C| ≥ 1 µm⁴ is rejected for the same reason.

    Examples
    --------
    >>> round(float(CauchyIOR(1.5, 0.0042).n(500.0)), 6)
    1.5168
    """

    a: float
    b_um2: float
    c_um4: float = 0.0
    kind: ClassVar[str] = "cauchy"

    def __post_init__(self):
        object.__setattr__(self, "a", _real("a", self.a, positive=True))
        for name, unit, scale in (("b_um2", "nm²", 1e6), ("c_um4", "nm⁴", 1e12)):
            v = _real(name, getattr(self, name))
            if abs(v) >= 1.0:
                raise ValueError(f"{name}={v!r} is implausible in µm units (glass: B ~ 0.004 µm², "
                                 f"C ~ 1e-4 µm⁴); if it is in {unit}, divide by {scale:g}")
            object.__setattr__(self, name, v)

    def n(self, wavelength_nm):
        """n at ``wavelength_nm`` (array_like, nm, > 0), same shape."""
        return n_cauchy(wavelength_nm, self.a, self.b_um2, self.c_um4)

    @property
    def is_dispersive(self) -> bool:
        """True unless B = C = 0."""
        return self.b_um2 != 0.0 or self.c_um4 != 0.0

    def params(self) -> tuple[float, ...]:
        """Packed form ``(1.0, A, B_um2, C_um4, 0, ...)``; see the module docstring."""
        return (1.0, self.a, self.b_um2, self.c_um4) + (0.0,) * (PARAMS_LENGTH - 4)


@dataclass(frozen=True)
class SellmeierIOR:
    """Sellmeier dispersion n² = 1 + Σᵢ Bᵢλ²/(λ² − Cᵢ) with 1 to 6 terms, λ in µm; see
    :func:`n_sellmeier`.

    Parameters
    ----------
    b : sequence of 1 to 6 floats
        Bᵢ, dimensionless. Fewer than three terms are padded to three with B = C = 0 (a null
        term), so the common three-term catalogue form compares equal however it is given.
    c_um2 : sequence of floats, same length as ``b``
        Cᵢ in µm², ≥ 0. Malitson-style √Cᵢ values in µm must be squared first.

    Examples
    --------
    >>> silica = SellmeierIOR((0.6961663, 0.4079426, 0.8974794),
    ...                       (0.0684043**2, 0.1162414**2, 9.896161**2))
    >>> round(float(silica.n(587.5618)), 4)
    1.4585
    """

    b: tuple[float, ...]
    c_um2: tuple[float, ...]
    kind: ClassVar[str] = "sellmeier"

    def __post_init__(self):
        b, c = _sequence("b", self.b), _sequence("c_um2", self.c_um2)
        if len(b) != len(c) or not 1 <= len(b) <= SELLMEIER_TERMS:
            raise ValueError(f"b and c_um2 must have the same length, 1 to {SELLMEIER_TERMS}; "
                             f"got {len(b)} and {len(c)}")
        pad = (0.0,) * max(0, 3 - len(b))
        b = tuple(_real(f"b[{i}]", v) for i, v in enumerate(b)) + pad
        c = tuple(_real(f"c_um2[{i}]", v, nonnegative=True) for i, v in enumerate(c)) + pad
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "c_um2", c)

    def n(self, wavelength_nm):
        """n at ``wavelength_nm`` (array_like, nm, > 0), same shape; ValueError where n² ≤ 0."""
        return n_sellmeier(wavelength_nm, self.b, self.c_um2)

    @property
    def is_dispersive(self) -> bool:
        """True unless every term is null (B = 0, or C = 0, which only adds the constant B)."""
        return any(bi != 0.0 and ci != 0.0 for bi, ci in zip(self.b, self.c_um2))

    def params(self) -> tuple[float, ...]:
        """Packed form ``(2.0, B1..B6, C1_um2..C6_um2)``, null terms padded; see the module
        docstring."""
        pad = (0.0,) * (SELLMEIER_TERMS - len(self.b))
        return (2.0, *self.b, *pad, *self.c_um2, *pad)


IORModel = Union[ConstantIOR, CauchyIOR, SellmeierIOR]


def _sequence(name: str, value) -> tuple:
    if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__len__"):
        raise ValueError(f"{name} must be a list of numbers, got {value!r}")
    return tuple(value)


def ior_from_params(params) -> IORModel:
    """The model whose ``params()`` is ``params`` (13 floats; see the module docstring).

    Examples
    --------
    >>> ior_from_params((1.0, 1.5, 0.0042) + (0.0,) * 10)
    CauchyIOR(a=1.5, b_um2=0.0042, c_um4=0.0)
    """
    p = [float(v) for v in params]
    if len(p) != PARAMS_LENGTH:
        raise ValueError(f"params must have {PARAMS_LENGTH} entries, got {len(p)}")
    code = p[0]
    if code == 0.0:
        return ConstantIOR(p[1])
    if code == 1.0:
        return CauchyIOR(p[1], p[2], p[3])
    if code == 2.0:
        b, c = p[1:1 + SELLMEIER_TERMS], p[1 + SELLMEIER_TERMS:]
        keep = max([i + 1 for i in range(SELLMEIER_TERMS) if b[i] or c[i]] or [1])
        return SellmeierIOR(tuple(b[:keep]), tuple(c[:keep]))
    raise ValueError(f"params[0] must be a kind code 0, 1 or 2, got {code!r}")


def cauchy_through(point1, point2) -> CauchyIOR:
    """Two-term Cauchy n = A + B/λ² through two points ``(wavelength_nm, n)``, solved exactly.

    B = (n₁ − n₂)/(1/λ₁² − 1/λ₂²), A = n₁ − B/λ₁², λ in µm.

    Examples
    --------
    >>> g = cauchy_through((400.0, 1.53), (700.0, 1.51))
    >>> round(float(g.n(400.0)), 12), round(float(g.n(700.0)), 12)
    (1.53, 1.51)
    """
    (w1, n1), (w2, n2) = point1, point2
    x1, x2 = (1.0 / float(_wavelength_um(w)) ** 2 for w in (w1, w2))
    if x1 == x2:
        raise ValueError(f"cauchy_through needs two different wavelengths, got {w1!r} twice")
    b = (n1 - n2) / (x1 - x2)
    return CauchyIOR(n1 - b * x1, b)
