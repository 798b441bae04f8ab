"""Spectra on the project's wavelength grid, light sources, and visible-wavelength sampling.

Every spectrum in the renderer lives on one grid, :data:`WAVELENGTHS_NM`: 360–830 nm at
1 nm, the range and step of the CIE 1931 2° colour-matching functions, so that no sample of
the CMF table is lost and a flat spectrum integrates to exactly what the CMFs expect (a
renderer whose domain was narrower than its CMF table returned 0.9 in a white furnace).

Public objects
--------------
- :class:`Spectrum`: immutable samples on the grid, with interpolation, arithmetic and
  colorimetry (:meth:`Spectrum.luminance`, :meth:`Spectrum.to_xyz`).
- Constructors: :func:`constant`, :func:`from_samples`, :func:`d65`, :func:`illuminant_a`,
  :func:`illuminant_e`, :func:`blackbody`, :func:`laser`, :func:`reflectance_from_srgb`,
  :func:`light_from_rgb`, :func:`named`; also available as classmethods of
  :class:`Spectrum`.
- :func:`srgb_basis_table`: the (471, 3) reflectance basis used for RGB upsampling, for
  upload to the kernels.
- :func:`sample_visible_wavelengths`, :func:`visible_wavelength_pdf`: the eye-sensitivity
  wavelength sampler of pbrt-v4, the NumPy twin of the kernels' sampler.

Illuminants (:func:`d65`, :func:`illuminant_a`, :func:`illuminant_e`, :func:`blackbody`,
:func:`named`, and :func:`laser` by default) are normalised to unit luminance under the
convention of :mod:`spectral.physics.colour`; a light's intensity then scales them.

References
----------
- CIE 015:2018 Colorimetry, 4th ed. DOI 10.25039/TR.015.2018 (D65, illuminant A, daylight
  basis S0/S1/S2, linear interpolation of D illuminants).
- Mallett, I., Yuksel, C. (2019). Spectral Primary Decomposition for Rendering with sRGB
  Reflectance. EGSR 2019. DOI 10.2312/sr.20191216.
- Radziszewski, M., Boryczko, K., Alda, W. (2009). An improved technique for full spectral
  rendering. Journal of WSCG 17, 9–16.
- Pharr, M., Jakob, W., Humphreys, G. Physically Based Rendering, 4th ed., sec. 4.6.5
  (``SampleVisibleWavelengths``, ``VisibleWavelengthsPDF``).
"""

from __future__ import annotations

import functools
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

# CODATA 2018 exact SI constants, for Planck's law.
PLANCK_H = 6.62607015e-34  # J s
LIGHT_SPEED_C = 299792458.0  # m / s
BOLTZMANN_K = 1.380649e-23  # J / K
PLANCK_C2_M_K = PLANCK_H * LIGHT_SPEED_C / BOLTZMANN_K  # second radiation constant, m K

_CIE_1931 = "CIE 1931 2 Degree Standard Observer"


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
        """CIE XYZ under the project's normalisation (see :mod:`spectral.physics.colour`)."""
        # Imported here: spectral.physics.colour imports this module for the grid.
        from spectral.physics.colour import spectrum_to_xyz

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

    @classmethod
    def d65(cls) -> Spectrum:
        """See :func:`d65`."""
        return d65()

    @classmethod
    def illuminant_a(cls) -> Spectrum:
        """See :func:`illuminant_a`."""
        return illuminant_a()

    @classmethod
    def illuminant_e(cls) -> Spectrum:
        """See :func:`illuminant_e`."""
        return illuminant_e()

    @classmethod
    def blackbody(cls, temperature_K: float) -> Spectrum:
        """See :func:`blackbody`."""
        return blackbody(temperature_K)

    @classmethod
    def laser(cls, wavelength_nm: float, fwhm_nm: float = 1.0, **kwargs) -> Spectrum:
        """See :func:`laser`."""
        return laser(wavelength_nm, fwhm_nm, **kwargs)

    @classmethod
    def reflectance_from_srgb(cls, rgb, **kwargs) -> Spectrum:
        """See :func:`reflectance_from_srgb`."""
        return reflectance_from_srgb(rgb, **kwargs)

    @classmethod
    def light_from_rgb(cls, rgb, **kwargs) -> Spectrum:
        """See :func:`light_from_rgb`."""
        return light_from_rgb(rgb, **kwargs)

    @classmethod
    def named(cls, name: str) -> Spectrum:
        """See :func:`named`."""
        return named(name)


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


# Illuminants ------------------------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def d65() -> Spectrum:
    """CIE standard illuminant D65, normalised to unit luminance.

    colour-science tabulates D65 on 300–780 nm at 5 nm; CIE 015 defines it to 830 nm from
    the daylight basis S0 + M1·S1 + M2·S2, which reproduces colour's table to < 1e-3 (table
    rounding). So 785–830 nm come from that basis (CCT 6500·1.4388/1.4380 K), and the
    5 nm table is interpolated linearly to 1 nm, as CIE 015 recommends for D illuminants.

    Examples
    --------
    >>> round(d65().luminance(), 12)
    1.0
    """
    table = _colour.SDS_ILLUMINANTS["D65"]
    xy = _colour.temperature.CCT_to_xy_CIE_D(6500.0 * 1.4388 / 1.4380)
    daylight = _colour.sd_CIE_illuminant_D_series(xy)
    tail = daylight.wavelengths > table.wavelengths[-1]
    w = np.concatenate([table.wavelengths, daylight.wavelengths[tail]])
    v = np.concatenate([table.values, daylight.values[tail]])
    return from_samples(w, v, name="D65").scaled_to_luminance(1.0)


@functools.lru_cache(maxsize=None)
def illuminant_a() -> Spectrum:
    """CIE standard illuminant A (2856 K tungsten, CIE 015 closed form), unit luminance."""
    shape = _colour.SpectralShape(LAMBDA_MIN_NM, LAMBDA_MAX_NM, STEP_NM)
    sd = _colour.sd_CIE_standard_illuminant_A(shape)
    return Spectrum(sd.values, "A").scaled_to_luminance(1.0)


@functools.lru_cache(maxsize=None)
def illuminant_e() -> Spectrum:
    """CIE illuminant E (equal energy): flat, and with unit luminance by construction."""
    return Spectrum(np.ones(N_WAVELENGTHS), "E")


def planck_radiance(wavelength_nm, temperature_K: float) -> np.ndarray:
    """Planck's law, B_λ(T) = 2hc²/λ⁵ / (exp(hc/(λkT)) − 1), in W·sr⁻¹·m⁻²·m⁻¹.

    Parameters
    ----------
    wavelength_nm : array_like
        Wavelengths in nm (vacuum; refractive index of the medium taken as 1).
    temperature_K : float
        Temperature in kelvin, > 0.

    Examples
    --------
    >>> f"{planck_radiance(500.0, 5000.0):.4e}"
    '1.2107e+13'
    """
    lam_m = np.asarray(wavelength_nm, dtype=np.float64) * 1e-9
    x = PLANCK_C2_M_K / (lam_m * float(temperature_K))
    # expm1 keeps precision at long wavelength / high T where the exponent is small.
    return 2.0 * PLANCK_H * LIGHT_SPEED_C**2 / lam_m**5 / np.expm1(x)


def blackbody(temperature_K: float) -> Spectrum:
    """Blackbody spectral radiance at ``temperature_K`` (Planck's law), unit luminance.

    Only the shape matters for rendering, so the absolute radiance of
    :func:`planck_radiance` is rescaled to luminance 1.

    Raises
    ------
    ValueError
        If the temperature is not a finite positive number, or so low that the spectrum
        underflows to zero on the grid (below ~100 K).

    Examples
    --------
    >>> s = blackbody(5000.0)
    >>> int(WAVELENGTHS_NM[np.argmax(s.values)])  # Wien: 2.8978e6 nm K / 5000 K = 579.6 nm
    580
    """
    t = float(temperature_K)
    if not (math.isfinite(t) and t > 0.0):
        raise ValueError(f"blackbody temperature must be a positive number of kelvin, got {t!r}")
    with np.errstate(over="ignore"):
        values = planck_radiance(WAVELENGTHS_NM, t)
    if not np.any(values > 0.0):
        raise ValueError(f"blackbody at {t:g} K emits nothing between 360 and 830 nm")
    values = values / values.max()  # avoid denormals before the luminance scaling
    return Spectrum(values, f"blackbody {t:g} K").scaled_to_luminance(1.0)


def _gaussian_hat_weights(offsets_nm: np.ndarray, sigma_nm: float) -> np.ndarray:
    """E[hat(X − x_i)] for X ~ N(0, σ²), hat the unit triangle of half-width 1 nm.

    With m = −offset (the line centre relative to node i), this is the integral of the
    Gaussian against the linear-interpolation basis function of node i, so the weights
    sum to 1 (the hats partition unity) and keep the centroid. σ = 0 gives the hat itself.
    """
    from scipy.special import ndtr

    m = -offsets_nm
    if sigma_nm == 0.0:
        return np.maximum(0.0, 1.0 - np.abs(m))
    s = sigma_nm

    def phi(z):
        return np.exp(-0.5 * z * z) / math.sqrt(2.0 * math.pi)

    zm1, z0, z1 = (-1.0 - m) / s, (0.0 - m) / s, (1.0 - m) / s
    # E[(Y+1) 1{-1<Y<0}] + E[(1-Y) 1{0<Y<1}] for Y ~ N(m, s²), using
    # E[Y 1{a<Y<b}] = m (Φ(zb) − Φ(za)) − s (φ(zb) − φ(za)).
    left = (m + 1.0) * (ndtr(z0) - ndtr(zm1)) - s * (phi(z0) - phi(zm1))
    right = (1.0 - m) * (ndtr(z1) - ndtr(z0)) + s * (phi(z1) - phi(z0))
    return np.maximum(left + right, 0.0)


def laser(wavelength_nm: float, fwhm_nm: float = 1.0, *,
          normalise: Literal["luminance", "area"] = "luminance") -> Spectrum:
    """A narrow Gaussian emission line centred on ``wavelength_nm``.

    The Gaussian is projected onto the grid's linear-interpolation basis (each sample is
    the Gaussian integrated against that sample's 1 nm triangle), not point-sampled, so the
    line's area and centroid are exact on the 1 nm grid for any width. For fwhm < ~2 nm the
    result is in effect a one- or two-bin triangle line with the same area and centroid
    (``fwhm_nm = 0`` is allowed and gives exactly that); only wider lines show the Gaussian
    profile.

    Parameters
    ----------
    wavelength_nm : float
        Line centre, within [360, 830] nm.
    fwhm_nm : float
        Full width at half maximum, ≥ 0 (σ = fwhm / (2√(2 ln 2))).
    normalise : {"luminance", "area"}
        ``"luminance"`` (default, like every illuminant here): luminance 1. ``"area"``:
        unit radiant area, Σ L(λᵢ)·Δλ = 1 (1 nm steps), i.e. equal power for every colour;
        a 400 nm line then looks much dimmer than a 555 nm one, as on the bench.

    Raises
    ------
    ValueError
        If the centre is off the grid or the width is negative, or (luminance mode) if the
        line has no luminance.

    Examples
    --------
    >>> s = laser(550.3, 0.0, normalise="area")
    >>> [round(float(v), 6) for v in s.values[190:192]]  # 550 nm and 551 nm
    [0.7, 0.3]
    """
    w0 = float(wavelength_nm)
    fwhm = float(fwhm_nm)
    if not (LAMBDA_MIN_NM <= w0 <= LAMBDA_MAX_NM):
        raise ValueError(f"laser wavelength {w0!r} nm is outside {LAMBDA_MIN_NM:g}-"
                         f"{LAMBDA_MAX_NM:g} nm")
    if not (math.isfinite(fwhm) and fwhm >= 0.0):
        raise ValueError(f"laser fwhm_nm must be >= 0, got {fwhm!r}")
    sigma = fwhm / (2.0 * math.sqrt(2.0 * math.log(2.0)))
    weights = _gaussian_hat_weights((WAVELENGTHS_NM - w0) / STEP_NM, sigma / STEP_NM)
    # Renormalise: near 360 or 830 nm part of the line falls off the grid.
    values = weights / (weights.sum() * STEP_NM)
    spec = Spectrum(values, f"laser {w0:g} nm")
    if normalise == "area":
        return spec
    if normalise == "luminance":
        return spec.scaled_to_luminance(1.0)
    raise ValueError(f"normalise must be 'luminance' or 'area', got {normalise!r}")


# RGB upsampling ---------------------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def srgb_basis_table() -> np.ndarray:
    """The sRGB → reflectance basis on the grid, shape (471, 3), columns red, green, blue.

    It is the Mallett–Yuksel (2019) basis shipped by colour-science
    (``colour.recovery.MSDS_BASIS_FUNCTIONS_sRGB_MALLETT2019``, 380–780 nm at 5 nm) with
    three changes, each small, each for a reason:

    1. Interpolated linearly to 1 nm (no Sprague overshoot, so values stay in [0, 1]) and
       extended to 360–830 nm by holding the end values constant; the basis is smooth and
       nearly flat at both ends, and a zero tail would darken every surface's violet/red.
    2. Each row divided by its sum, which is 1 up to the table's rounding (1e-5), so a
       white input gives a reflectance of exactly 1.
    3. Re-balanced by a 3×3 matrix, B' = B·(Aᵀ)⁻¹, where row i of A is the linear sRGB of
       basis column i under D65 as integrated by :mod:`spectral.physics.colour`. The published
       basis was fitted under a 5 nm, 380–780 nm integration; on this grid it is off by up
       to 1.2e-3 in linear sRGB, enough to shift dark encoded colours by ~1e-2. A is within
       1e-3 of the identity and has unit column sums (white maps to white), so B' keeps the
       partition of unity and stays inside [0.004, 0.98]. The round trip
       sRGB → reflectance → sRGB under D65 is then exact to rounding.

    Returns
    -------
    numpy.ndarray
        Read-only float64 array, shape (471, 3), every row summing to 1.
    """
    from spectral.physics.colour import spectrum_to_xyz, xyz_to_linear_srgb

    basis = _colour.recovery.MSDS_BASIS_FUNCTIONS_sRGB_MALLETT2019
    table = np.stack(
        [np.interp(WAVELENGTHS_NM, basis.wavelengths, basis.values[:, i]) for i in range(3)],
        axis=1)  # np.interp holds the end values outside 380-780 nm
    table /= table.sum(axis=1, keepdims=True)
    rendered = xyz_to_linear_srgb(spectrum_to_xyz(table.T * d65().values))  # (3, 3): A
    table = table @ np.linalg.inv(rendered.T)
    table.setflags(write=False)
    return table


def _check_rgb(rgb, what: str) -> np.ndarray:
    a = np.asarray(rgb, dtype=np.float64)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be three finite numbers, got {rgb!r}")
    if np.any(a < 0.0) or np.any(a > 1.0):
        raise ValueError(f"{what} components must lie in [0, 1], got {rgb!r}")
    return a


def reflectance_from_srgb(rgb, *, encoded: bool = True) -> Spectrum:
    """A reflectance spectrum that renders as ``rgb`` under D65 (Mallett–Yuksel 2019).

    The reflectance is the basis of :func:`srgb_basis_table` weighted by the *linear* sRGB
    components (``colour.recovery.RGB_to_sd_Mallett2019`` takes linear RGB too), so it
    lies in [0, 1] for any input in [0, 1]³ and is smooth.

    Parameters
    ----------
    rgb : array_like
        Three components in [0, 1]; display-encoded sRGB (as in a colour picker) unless
        ``encoded=False``.
    encoded : bool
        Whether ``rgb`` is IEC 61966-2-1 encoded (decoded before use) or already linear.

    Examples
    --------
    >>> bool(np.allclose(reflectance_from_srgb([1, 1, 1]).values, 1.0))
    True
    """
    from spectral.physics.colour import decode_srgb

    a = _check_rgb(rgb, "sRGB colour")
    linear = decode_srgb(a) if encoded else a
    values = np.clip(srgb_basis_table() @ linear, 0.0, 1.0)  # clip: rounding guard only
    return Spectrum(values, f"reflectance sRGB {tuple(float(c) for c in a)}")


def light_from_rgb(rgb, *, encoded: bool = True) -> Spectrum:
    """An emission spectrum whose colour is ``rgb``: Mallett reflectance × unit-luminance D65.

    White gives exactly the D65 shape with luminance 1; other colours are not renormalised,
    so their luminance is the colour's own (about 0.2126 R + 0.7152 G + 0.0722 B in linear
    terms): a grey of linear 0.5 is half as bright as white.

    Parameters
    ----------
    rgb : array_like
        Three components in [0, 1]; encoded sRGB unless ``encoded=False``.
    encoded : bool

    Examples
    --------
    >>> round(light_from_rgb([1, 1, 1]).luminance(), 9)
    1.0
    """
    a = _check_rgb(rgb, "light colour")
    spec = reflectance_from_srgb(a, encoded=encoded) * d65()
    return Spectrum(spec.values, f"light sRGB {tuple(float(c) for c in a)}")


_NAMED = {"d65": d65, "a": illuminant_a, "e": illuminant_e, "white": illuminant_e}


def named(name: str) -> Spectrum:
    """Resolve an illuminant name, case-insensitively: "D65", "A", "E", "white" (= E).

    Raises
    ------
    ValueError
        For any other name; the message lists the valid ones.
    """
    key = str(name).strip().lower()
    if key not in _NAMED:
        raise ValueError(f"unknown spectrum name {name!r}; expected one of D65, A, E, white")
    return _NAMED[key]()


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
    "VISIBLE_MIN_NM", "VISIBLE_MAX_NM", "PLANCK_C2_M_K",
    "Spectrum", "constant", "from_samples", "d65", "illuminant_a", "illuminant_e",
    "planck_radiance", "blackbody", "laser", "srgb_basis_table", "reflectance_from_srgb",
    "light_from_rgb", "named", "visible_wavelength_pdf", "sample_visible_wavelengths",
]
