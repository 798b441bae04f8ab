"""Spectra on the project's wavelength grid, their CIE XYZ, and visible-wavelength sampling.

Every spectrum in the renderer lives on one grid, :data:`WAVELENGTHS_NM`: 360–830 nm at
1 nm, the range and step of the CIE 1931 2° colour-matching functions, so that no sample of
the CMF table is lost and a flat spectrum integrates to exactly what the CMFs expect (a
renderer whose domain was narrower than its CMF table returned 0.9 in a white furnace).

Exposure convention
-------------------
For a spectral radiance L(λ) on the grid::

    XYZ = Σ L(λᵢ) cmf(λᵢ) Δλ / Σ ȳ(λᵢ) Δλ,      Δλ = 1 nm

with the CIE 1931 2° colour-matching functions from colour-science, tabulated on exactly this
grid (no interpolation). So a flat spectrum of value 1 (illuminant E) has Y = 1, as do a
unit-luminance D65 and a perfect white reflector under a unit-luminance light. The sum is
colour-science's ``"Integration"`` method with k = 1 / Σ ȳ Δλ, i.e. values on the [0, 1]
scale, not colour's default [0, 100]. Y = 1 is display white at exposure 0.

Public objects
--------------
- :class:`Spectrum`: immutable samples on the grid, with interpolation, arithmetic and
  colorimetry (:meth:`Spectrum.luminance`, :meth:`Spectrum.to_xyz`).
- :func:`constant`, :func:`from_samples`. Light sources are in
  :mod:`spectral.physics.illuminants`, RGB upsampling in :mod:`spectral.physics.rgb_spectra`.
- :func:`cmf_table`, :data:`CMF_Y_INTEGRAL`, :func:`spectrum_to_xyz`: the convention above.
- :func:`sample_visible_wavelengths`, :func:`visible_wavelength_pdf`: the eye-sensitivity
  wavelength sampler of pbrt-v4, the NumPy twin of the kernels' sampler.

References
----------
- CIE 015:2018 Colorimetry, 4th ed. DOI 10.25039/TR.015.2018.
- Radziszewski, M., Boryczko, K., Alda, W. (2009). An improved technique for full spectral
  rendering. Journal of WSCG 17, 9–16.
- Pharr, M., Jakob, W., Humphreys, G. Physically Based Rendering, 4th ed., sec. 4.6.5
  (``SampleVisibleWavelengths``, ``VisibleWavelengthsPDF``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from spectral.physics._quiet import colour as _colour

LAMBDA_MIN_NM = 360.0
LAMBDA_MAX_NM = 830.0
STEP_NM = 1.0
WAVELENGTHS_NM = np.arange(LAMBDA_MIN_NM, LAMBDA_MAX_NM + STEP_NM, STEP_NM)
WAVELENGTHS_NM.setflags(write=False)
N_WAVELENGTHS = WAVELENGTHS_NM.size  # 471

VISIBLE_MIN_NM = 380.0
VISIBLE_MAX_NM = 780.0

# CIE 1931 colour-matching functions --------------------------------------------------------

_CIE_1931 = "CIE 1931 2 Degree Standard Observer"


def _load_cmfs() -> np.ndarray:
    cmfs = _colour.MSDS_CMFS[_CIE_1931]
    shape = _colour.SpectralShape(WAVELENGTHS_NM[0], WAVELENGTHS_NM[-1], STEP_NM)
    if cmfs.shape != shape:  # colour ships 360-830 nm at 1 nm; align only if that changes
        cmfs = cmfs.copy().align(shape)
    table = np.array(cmfs.values, dtype=np.float64)
    table.setflags(write=False)
    return table


_CMFS = _load_cmfs()

#: ∫ȳ dλ on the grid, in nm (Σ ȳ(λᵢ)·Δλ ≈ 106.857 nm).
CMF_Y_INTEGRAL = float(_CMFS[:, 1].sum() * STEP_NM)


def cmf_table() -> np.ndarray:
    """CIE 1931 2° colour-matching functions on the grid.

    Returns
    -------
    numpy.ndarray
        float64, shape (471, 3), columns x̄, ȳ, z̄ at :data:`WAVELENGTHS_NM` (a copy, for
        uploading to the kernels).

    Examples
    --------
    >>> t = cmf_table()
    >>> t.shape, round(float(t[WAVELENGTHS_NM == 555.0, 1][0]), 4)
    ((471, 3), 1.0)
    """
    return _CMFS.copy()


@dataclass(frozen=True, eq=False)
class Spectrum:
    """A spectral function sampled on :data:`WAVELENGTHS_NM`.

    ``eq=False`` keeps identity equality and hashing: a field-wise ``==`` on a NumPy array
    has no single truth value. The values are copied and made read-only, so a spectrum can
    be shared (the illuminants are cached).

    Parameters
    ----------
    values : numpy.ndarray
        Shape (471,), float64, finite: the value at each grid wavelength.
    name : str, optional
        A label for messages and metadata.

    Examples
    --------
    >>> s = constant(0.5)
    >>> float(s(555.5)), float(s(900.0))
    (0.5, 0.0)
    """

    values: np.ndarray
    name: str = ""

    # Make NumPy defer to our reflected operators, so ``np.float64(2) * s`` is a Spectrum.
    __array_ufunc__ = None

    def __post_init__(self) -> None:
        values = np.array(self.values, dtype=np.float64, copy=True)
        if values.shape != (N_WAVELENGTHS,):
            raise ValueError(
                f"Spectrum values must have shape ({N_WAVELENGTHS},) on the 360-830 nm grid, "
                f"got {values.shape}")
        if not np.all(np.isfinite(values)):
            raise ValueError("Spectrum values must be finite")
        values.setflags(write=False)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "name", str(self.name))

    def __repr__(self) -> str:
        return (f"Spectrum(name={self.name!r}, min={self.values.min():.6g}, "
                f"max={self.values.max():.6g})")

    def __call__(self, wavelength_nm):
        """Linearly interpolated value at ``wavelength_nm`` (scalar or array); 0 off the grid."""
        return np.interp(wavelength_nm, WAVELENGTHS_NM, self.values, left=0.0, right=0.0)

    # Arithmetic -------------------------------------------------------------------------

    def _operand(self, other) -> np.ndarray | float | None:
        if isinstance(other, Spectrum):
            return other.values
        if np.isscalar(other) and np.isreal(other):
            return float(other)
        return None

    def __mul__(self, other) -> Spectrum:
        o = self._operand(other)
        if o is None:
            return NotImplemented
        return Spectrum(self.values * o, self.name)

    __rmul__ = __mul__

    def __truediv__(self, other) -> Spectrum:
        o = self._operand(other)
        if o is None:
            return NotImplemented
        return Spectrum(self.values / o, self.name)

    def __add__(self, other) -> Spectrum:
        o = self._operand(other)
        if o is None:
            return NotImplemented
        return Spectrum(self.values + o, self.name)

    # ``sum(spectra)`` starts from 0.
    __radd__ = __add__

    # Colorimetry ------------------------------------------------------------------------

    def to_xyz(self) -> np.ndarray:
        """CIE XYZ under the module's exposure convention (:func:`spectrum_to_xyz`)."""
        return spectrum_to_xyz(self.values)

    def luminance(self) -> float:
        """Luminance Y = ∫L ȳ dλ / ∫ȳ dλ; a flat spectrum of value 1 has Y = 1."""
        return float(self.to_xyz()[1])

    def scaled_to_luminance(self, Y: float = 1.0) -> Spectrum:
        """This spectrum times the factor that makes :meth:`luminance` equal ``Y``.

        Raises
        ------
        ValueError
            If the spectrum has no luminance (e.g. zero, or only outside the CMFs' support).
        """
        current = self.luminance()
        if not current > 0.0:
            raise ValueError(f"cannot scale spectrum {self.name!r} with luminance {current!r}")
        return Spectrum(self.values * (float(Y) / current), self.name)

    def max(self) -> float:
        """The largest sample value."""
        return float(self.values.max())

    # Constructors as classmethods (the module functions are the primary spelling) ------

    @classmethod
    def constant(cls, v: float) -> Spectrum:
        """See :func:`constant`."""
        return constant(v)

    @classmethod
    def from_samples(cls, wavelengths_nm, values, extrapolate: str = "zero") -> Spectrum:
        """See :func:`from_samples`."""
        return from_samples(wavelengths_nm, values, extrapolate=extrapolate)


def spectrum_to_xyz(spectrum_or_values) -> np.ndarray:
    """CIE XYZ of a spectral radiance under the module's normalisation.

    XYZ = Σ L(λᵢ) cmf(λᵢ) / Σ ȳ(λᵢ) over the 1 nm grid.

    Parameters
    ----------
    spectrum_or_values : Spectrum or array_like
        A :class:`Spectrum`, or values of shape (..., 471).

    Returns
    -------
    numpy.ndarray
        Shape (..., 3).

    Examples
    --------
    >>> [round(float(v), 4) for v in spectrum_to_xyz(np.ones(471))]
    [1.0001, 1.0, 1.0003]
    """
    if isinstance(spectrum_or_values, Spectrum):
        values = spectrum_or_values.values
    else:
        values = np.asarray(spectrum_or_values, dtype=np.float64)
    if values.shape[-1:] != (N_WAVELENGTHS,):
        raise ValueError(f"spectral values must have a last axis of {N_WAVELENGTHS}, "
                         f"got shape {values.shape}")
    return values @ _CMFS * (STEP_NM / CMF_Y_INTEGRAL)


# Generic constructors ---------------------------------------------------------------------


def constant(v: float) -> Spectrum:
    """A flat spectrum of value ``v`` (``v = 1`` is illuminant E, and has luminance 1).

    Examples
    --------
    >>> round(constant(1.0).luminance(), 12)
    1.0
    """
    return Spectrum(np.full(N_WAVELENGTHS, float(v)), f"constant {v:g}")


def from_samples(wavelengths_nm, values, extrapolate: Literal["zero", "constant"] = "zero",
                 name: str = "") -> Spectrum:
    """Resample tabulated ``(wavelengths_nm, values)`` linearly onto the grid.

    Parameters
    ----------
    wavelengths_nm, values : array_like
        1-D, same length (at least 2), wavelengths strictly increasing, in nm.
    extrapolate : {"zero", "constant"}
        Outside the tabulated range the spectrum is 0 (``"zero"``, the default: an
        emission or reflectance measured over part of the range says nothing of the rest)
        or holds the end values (``"constant"``).
    name : str, optional

    Examples
    --------
    >>> s = from_samples([400, 500], [0.0, 1.0])
    >>> float(s(450.0)), float(s(600.0))
    (0.5, 0.0)
    """
    w = np.asarray(wavelengths_nm, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    if w.ndim != 1 or v.shape != w.shape or w.size < 2:
        raise ValueError("from_samples needs two 1-D arrays of the same length (at least 2), "
                         f"got shapes {w.shape} and {v.shape}")
    if not (np.all(np.isfinite(w)) and np.all(np.isfinite(v))):
        raise ValueError("from_samples: wavelengths and values must be finite")
    if np.any(np.diff(w) <= 0):
        raise ValueError("from_samples: wavelengths must be strictly increasing")
    if extrapolate == "zero":
        left = right = 0.0
    elif extrapolate == "constant":
        left, right = v[0], v[-1]
    else:
        raise ValueError(f"extrapolate must be 'zero' or 'constant', got {extrapolate!r}")
    return Spectrum(np.interp(WAVELENGTHS_NM, w, v, left=left, right=right), name)


# Wavelength sampling ----------------------------------------------------------------------

# pbrt-v4's visible-wavelength pdf p(λ) ∝ 1/cosh²(a(λ − 538)), a = 0.0072 nm⁻¹. Its CDF is
# (tanh(a(λ − 538)) + T0)/(T0 + T1); the constants are derived from the range end points
# and equal pbrt's 0.85691062 and 1.82750197 (and 0.0039398042 = a/(T0 + T1)) to 1e-9.
_VIS_A = 0.0072
_VIS_CENTER_NM = 538.0
_VIS_T0 = math.tanh(_VIS_A * (_VIS_CENTER_NM - LAMBDA_MIN_NM))  # 0.85691062
_VIS_NORM = _VIS_T0 + math.tanh(_VIS_A * (LAMBDA_MAX_NM - _VIS_CENTER_NM))  # 1.82750197


def visible_wavelength_pdf(wavelength_nm) -> np.ndarray:
    """pdf of :func:`sample_visible_wavelengths`: a / (T·cosh²(a(λ − 538))) on [360, 830].

    a = 0.0072 nm⁻¹ and T = 1.82750197 normalises it over [360, 830] nm; 0 outside.
    Units nm⁻¹.

    Examples
    --------
    >>> f"{visible_wavelength_pdf(538.0):.10f}"
    '0.0039398042'
    """
    lam = np.asarray(wavelength_nm, dtype=np.float64)
    pdf = _VIS_A / (_VIS_NORM * np.cosh(_VIS_A * (lam - _VIS_CENTER_NM)) ** 2)
    return np.where((lam >= LAMBDA_MIN_NM) & (lam <= LAMBDA_MAX_NM), pdf, 0.0)


def _visible_inverse_cdf(u: np.ndarray) -> np.ndarray:
    lam = _VIS_CENTER_NM - np.arctanh(_VIS_T0 - _VIS_NORM * u) / _VIS_A
    return np.clip(lam, LAMBDA_MIN_NM, LAMBDA_MAX_NM)


def sample_visible_wavelengths(u, n: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Draw ``n`` stratified wavelengths per ``u`` from the eye-sensitivity pdf.

    λ = 538 − 138.888889·atanh(0.85691062 − 1.82750197·u) (Radziszewski et al. 2009), the
    hero wavelength from ``u`` and its companions from frac(u + i/n), i = 1..n−1, as in
    pbrt-v4's ``SampleVisibleWavelengths``: each falls in its own 1/n quantile stratum.

    Parameters
    ----------
    u : float or array_like
        Uniform numbers in [0, 1).
    n : int
        Wavelengths per sample (4 by default).

    Returns
    -------
    wavelengths_nm, pdfs : numpy.ndarray
        Each of shape ``np.shape(u) + (n,)``; the hero is index 0; pdf in nm⁻¹.

    Examples
    --------
    >>> lam, pdf = sample_visible_wavelengths(0.0, n=2)
    >>> [round(float(x), 3) for x in lam]
    [360.0, 545.903]
    """
    if int(n) != n or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    u = np.asarray(u, dtype=np.float64)
    offsets = np.arange(int(n), dtype=np.float64) / int(n)
    us = u[..., None] + offsets
    us = us - np.floor(us)
    lam = _visible_inverse_cdf(us)
    return lam, visible_wavelength_pdf(lam)


__all__ = [
    "LAMBDA_MIN_NM", "LAMBDA_MAX_NM", "STEP_NM", "WAVELENGTHS_NM", "N_WAVELENGTHS",
    "VISIBLE_MIN_NM", "VISIBLE_MAX_NM", "CMF_Y_INTEGRAL", "cmf_table", "spectrum_to_xyz",
    "Spectrum", "constant", "from_samples", "visible_wavelength_pdf",
    "sample_visible_wavelengths",
]
