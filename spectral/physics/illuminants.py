"""Light sources on the grid: CIE illuminants D65, A and E, blackbodies and laser lines.

Each is normalised to unit luminance (Y = 1 under the exposure convention of
:mod:`spectral.physics.spectrum`; :func:`laser` optionally to unit area instead), so a light's
intensity alone sets its brightness.

Public objects
--------------
:func:`d65`, :func:`illuminant_a`, :func:`illuminant_e`, :func:`planck_radiance`,
:func:`blackbody`, :func:`laser`, :func:`named`, :data:`PLANCK_C2_M_K`.

References
----------
- CIE 015:2018 Colorimetry, 4th ed. DOI 10.25039/TR.015.2018 (D65, illuminant A, daylight
  basis S0/S1/S2, linear interpolation of D illuminants).
- CODATA 2018 values of the fundamental constants (h, c, k, exact in the SI).
"""

from __future__ import annotations

import functools
import math
from typing import Literal

import numpy as np
from scipy.special import ndtr

from spectral.physics._quiet import colour as _colour
from spectral.physics.spectrum import (LAMBDA_MAX_NM, LAMBDA_MIN_NM, N_WAVELENGTHS, STEP_NM,
                                       WAVELENGTHS_NM, Spectrum, from_samples)

# CODATA 2018 exact SI constants, for Planck's law.
PLANCK_H = 6.62607015e-34  # J s
LIGHT_SPEED_C = 299792458.0  # m / s
BOLTZMANN_K = 1.380649e-23  # J / K
PLANCK_C2_M_K = PLANCK_H * LIGHT_SPEED_C / BOLTZMANN_K  # second radiation constant, m K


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


__all__ = [
    "PLANCK_H", "LIGHT_SPEED_C", "BOLTZMANN_K", "PLANCK_C2_M_K", "d65", "illuminant_a",
    "illuminant_e", "planck_radiance", "blackbody", "laser", "named",
]
