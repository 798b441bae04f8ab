"""Reference optics in NumPy at one interface: the oracle the Warp kernels and the tests
compare against.

Conventions
-----------
- Vectors are arrays of shape ``(..., 3)``; the functions broadcast over the leading axes.
- ``d`` is the incident direction, a unit vector travelling *towards* the surface.
- ``n`` is the unit surface normal on the incident side, so ``dot(d, n) <= 0``. A normal on
  the other side is accepted: the functions flip it where ``dot(d, n) > 0``.
- ``eta = n_t / n_i``: index of the medium the ray enters over that of the medium it leaves.
- ``cos_i = -dot(d, n)`` in [0, 1]; ``cos_t`` is the cosine of the refraction angle.
- Angles are in radians.
- Total internal reflection (TIR) is a normal outcome, flagged by ``ok = False``, never NaN.

Public objects
--------------
:func:`reflect`, :func:`refract`, :func:`fresnel_s`, :func:`fresnel_p`,
:func:`fresnel_dielectric`, :func:`fresnel_conductor`, :func:`critical_angle`,
:func:`brewster_angle`, :func:`snell_angle`. Whole optical elements (slab, prism, drop,
thick lens) are in :mod:`spectral.physics.elements`.

References
----------
- [SHADING] The lecture on surface shading methods the project implements; eq. (10) is Snell's
  law n1·sin α1 = n2·sin α2.
- [BornWolf] M. Born and E. Wolf, *Principles of Optics*, 7th ed., Cambridge University
  Press (1999), §1.5 (Fresnel formulae, Brewster angle, TIR), §14.2 (metals).
- [Pharr] M. Pharr, W. Jakob and G. Humphreys, *Physically Based Rendering*, 4th ed., MIT
  Press (2023), §9.3 (vector refraction, Fresnel equations for conductors).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "reflect",
    "refract",
    "fresnel_s",
    "fresnel_p",
    "fresnel_dielectric",
    "fresnel_conductor",
    "critical_angle",
    "brewster_angle",
    "snell_angle",
]


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sum(a * b, axis=-1, keepdims=True)


def _scalar(x):
    """0-d arrays become NumPy scalars; other arrays pass through."""
    return x[()] if isinstance(x, np.ndarray) and x.ndim == 0 else x


def _positive(name: str, x) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if not np.all(a > 0.0) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be positive and finite, got {x!r}")
    return a


def reflect(d, n):
    """Mirror direction r = d − 2 (d·n) n.

    The sign of ``n`` does not matter. Source: [BornWolf] §1.5 (law of reflection).

    Parameters
    ----------
    d : array_like, (..., 3)
        Incident unit direction, towards the surface.
    n : array_like, (..., 3)
        Unit normal (either side).

    Returns
    -------
    numpy.ndarray, (..., 3)
        Reflected unit direction, away from the surface.

    Examples
    --------
    >>> reflect([1.0, -1.0, 0.0], [0.0, 1.0, 0.0]).tolist()
    [1.0, 1.0, 0.0]
    """
    d = np.asarray(d, dtype=float)
    n = np.asarray(n, dtype=float)
    return d - 2.0 * _dot(d, n) * n


def refract(d, n, eta):
    """Vector form of Snell's law n1·sin α1 = n2·sin α2.

    t = d/η + (cos_i/η − cos_t) n, with cos_i = −d·n, cos_t = √(1 − (1 − cos_i²)/η²).
    Source: [SHADING], eq. (10); vector form after [Pharr] §9.3.

    Parameters
    ----------
    d : array_like, (..., 3)
        Incident unit direction, towards the surface.
    n : array_like, (..., 3)
        Unit normal on the incident side; flipped where dot(d, n) > 0.
    eta : array_like
        n_t / n_i, > 0; broadcasts against the leading axes of ``d``.

    Returns
    -------
    ok : numpy.ndarray of bool, shape (...)
        False at total internal reflection, sin²α_t = (1 − cos_i²)/η² ≥ 1 (the grazing
        limit counts as TIR: R = 1 there, as in kernels.optics.refract_dir).
    t : numpy.ndarray, (..., 3)
        Refracted unit direction (into the far side); where ``ok`` is False, reflect(d, n).
        Never NaN for finite unit inputs, grazing incidence included.

    Examples
    --------
    >>> ok, t = refract([np.sin(0.5), -np.cos(0.5), 0.0], [0.0, 1.0, 0.0], 1.5)
    >>> bool(ok), round(float(np.sin(0.5) / t[0]), 12)
    (True, 1.5)
    """
    d = np.asarray(d, dtype=float)
    n = np.asarray(n, dtype=float)
    eta = _positive("eta", eta)[..., None]
    cos_d = _dot(d, n)
    n = np.where(cos_d > 0.0, -n, n)
    cos_i = np.clip(np.abs(cos_d), 0.0, 1.0)
    sin2_t = (1.0 - cos_i) * (1.0 + cos_i) / (eta * eta)
    ok = sin2_t < 1.0
    cos_t = np.sqrt(np.clip(1.0 - sin2_t, 0.0, 1.0))
    t = d / eta + (cos_i / eta - cos_t) * n
    t = np.where(ok, t, d + 2.0 * cos_i * n)
    return ok[..., 0], t


def _fresnel_amplitudes(cos_i, eta):
    """Dielectric amplitude reflection coefficients (r_s, r_p) and the TIR mask.

    With c = |cos_i| and w = η·cos_t = √(η² − sin²α_i):
    r_s = (c − w)/(c + w), r_p = (η²c − w)/(η²c + w).
    """
    c = np.clip(np.abs(np.asarray(cos_i, dtype=float)), 0.0, 1.0)
    eta = _positive("eta", eta)
    w2 = (eta - 1.0) * (eta + 1.0) + c * c  # η² − sin²α_i; exactly c² at η = 1
    tir = w2 < 0.0
    w = np.sqrt(np.maximum(w2, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        den_s, den_p = c + w, eta * eta * c + w
        # Both denominators vanish only at grazing incidence with η = 1: no interface, r = 0.
        r_s = np.where(den_s > 0.0, (c - w) / np.where(den_s > 0.0, den_s, 1.0), 0.0)
        r_p = np.where(den_p > 0.0, (eta * eta * c - w) / np.where(den_p > 0.0, den_p, 1.0), 0.0)
    return r_s, r_p, tir


def fresnel_s(cos_i, eta):
    """Reflectance for s (TE) polarisation R_s = ((cos_i − η cos_t)/(cos_i + η cos_t))².

    Source: [BornWolf] §1.5.2, exact Fresnel equations.

    Parameters
    ----------
    cos_i : array_like
        Cosine of the angle of incidence; its sign is ignored (``eta`` says which side is
        which) and it is clamped to [0, 1].
    eta : array_like
        n_t / n_i, > 0.

    Returns
    -------
    numpy.ndarray or numpy.float64
        R_s in [0, 1]; 1 under total internal reflection and at grazing incidence (η ≠ 1).

    Examples
    --------
    >>> round(float(fresnel_s(1.0, 1.5)), 6)
    0.04
    """
    r_s, _, tir = _fresnel_amplitudes(cos_i, eta)
    return _scalar(np.where(tir, 1.0, r_s * r_s))


def fresnel_p(cos_i, eta):
    """Reflectance for p (TM) polarisation R_p = ((η cos_i − cos_t)/(η cos_i + cos_t))².

    Zero at Brewster's angle tan α_i = η. Source: [BornWolf] §1.5.2, exact Fresnel equations.

    Parameters
    ----------
    cos_i : array_like
        Cosine of the angle of incidence; sign ignored, clamped to [0, 1].
    eta : array_like
        n_t / n_i, > 0.

    Returns
    -------
    numpy.ndarray or numpy.float64
        R_p in [0, 1]; 1 under total internal reflection and at grazing incidence (η ≠ 1).

    Examples
    --------
    >>> float(fresnel_p(np.cos(np.arctan(1.5)), 1.5)) < 1e-30
    True
    """
    _, r_p, tir = _fresnel_amplitudes(cos_i, eta)
    return _scalar(np.where(tir, 1.0, r_p * r_p))


def fresnel_dielectric(cos_i, eta):
    """Unpolarised dielectric reflectance R = (R_s + R_p)/2, exact (not Schlick).

    Source: [BornWolf] §1.5.2. Transmittance is T = 1 − R (no absorption at the interface).

    Parameters
    ----------
    cos_i : array_like
        Cosine of the angle of incidence; sign ignored, clamped to [0, 1].
    eta : array_like
        n_t / n_i, > 0.

    Returns
    -------
    numpy.ndarray or numpy.float64
        R in [0, 1]; exactly 1 under total internal reflection; ((η − 1)/(η + 1))² at
        normal incidence.

    Examples
    --------
    >>> round(float(fresnel_dielectric(1.0, 1.5)), 6)
    0.04
    """
    r_s, r_p, tir = _fresnel_amplitudes(cos_i, eta)
    return _scalar(np.where(tir, 1.0, 0.5 * (r_s * r_s + r_p * r_p)))


def fresnel_conductor(cos_i, eta_complex):
    """Unpolarised reflectance of an absorbing medium with complex relative index η = n + ik.

    R = (|r_s|² + |r_p|²)/2 with w = √(η² − sin²α_i) (principal root, Re w ≥ 0),
    r_s = (cos_i − w)/(cos_i + w), r_p = (η² cos_i − w)/(η² cos_i + w).
    Source: [BornWolf] §14.2; [Pharr] §9.3 (FrComplex).

    Parameters
    ----------
    cos_i : array_like
        Cosine of the angle of incidence; sign ignored, clamped to [0, 1].
    eta_complex : array_like of complex
        (n + ik) of the conductor over the (real) index of the outer medium; n > 0. The sign
        convention of k does not change R. With k = 0 this equals :func:`fresnel_dielectric`.

    Returns
    -------
    numpy.ndarray or numpy.float64
        R in [0, 1]; ((n − 1)² + k²)/((n + 1)² + k²) at normal incidence.

    Examples
    --------
    >>> round(float(fresnel_conductor(1.0, 0.2 + 3.0j)), 4)
    0.9234
    """
    c = np.clip(np.abs(np.asarray(cos_i, dtype=float)), 0.0, 1.0)
    eta = np.asarray(eta_complex, dtype=complex)
    if not np.all(eta.real > 0.0) or not np.all(np.isfinite(eta)):
        raise ValueError(f"eta_complex must have a positive, finite real part, got {eta_complex!r}")
    eta2 = eta * eta
    w = np.sqrt((eta - 1.0) * (eta + 1.0) + c * c)
    with np.errstate(divide="ignore", invalid="ignore"):
        den_s, den_p = c + w, eta2 * c + w
        r_s = np.where(den_s != 0, (c - w) / np.where(den_s != 0, den_s, 1.0), 0.0)
        r_p = np.where(den_p != 0, (eta2 * c - w) / np.where(den_p != 0, den_p, 1.0), 0.0)
    r = 0.5 * (np.abs(r_s) ** 2 + np.abs(r_p) ** 2)
    return _scalar(np.clip(r, 0.0, 1.0))


def critical_angle(n1, n2):
    """Critical angle of total internal reflection θ_c = asin(n2/n1), going from n1 into n2.

    Source: [SHADING], eq. (10) with α2 = 90°.

    Parameters
    ----------
    n1, n2 : array_like
        Indices of the incident and the far medium, > 0.

    Returns
    -------
    float, None or numpy.ndarray
        θ_c in radians. Where n2 ≥ n1 there is no TIR: scalar inputs give ``None``; array
        inputs give ``np.inf`` there (so ``theta > critical_angle(...)`` is False). Never NaN.

    Examples
    --------
    >>> round(math.degrees(critical_angle(1.5, 1.0)), 4)
    41.8103
    >>> critical_angle(1.0, 1.5) is None
    True
    """
    a1, a2 = _positive("n1", n1), _positive("n2", n2)
    theta = np.where(a2 < a1, np.arcsin(np.minimum(a2 / a1, 1.0)), np.inf)
    if theta.ndim == 0:
        return None if math.isinf(theta) else float(theta)
    return theta


def brewster_angle(n1, n2):
    """Brewster's angle θ_B = atan(n2/n1), where R_p = 0, going from n1 into n2.

    Source: [BornWolf] §1.5.3. Defined for every n1, n2 > 0 (also inside, n2 < n1).

    Returns
    -------
    numpy.ndarray or numpy.float64
        θ_B in radians, in (0, π/2).

    Examples
    --------
    >>> round(math.degrees(brewster_angle(1.0, 1.5)), 4)
    56.3099
    """
    return _scalar(np.arctan(_positive("n2", n2) / _positive("n1", n1)))


def snell_angle(theta_i, n1, n2):
    """Refraction angle from Snell's law n1·sin θ_i = n2·sin θ_t.

    Source: [SHADING], eq. (10).

    Parameters
    ----------
    theta_i : array_like
        Angle of incidence in radians, in [−π/2, π/2] (signed: θ_t has the same sign).
    n1, n2 : array_like
        Indices of the incident and the far medium, > 0.

    Returns
    -------
    ok : numpy.bool_ or numpy.ndarray of bool
        False under total internal reflection, |n1 sin θ_i / n2| ≥ 1.
    theta_t : numpy.float64 or numpy.ndarray
        Refraction angle in radians; where ``ok`` is False, θ_i (the reflected ray's angle,
        as :func:`refract` returns the reflected direction). Never NaN.

    Examples
    --------
    >>> ok, t = snell_angle(math.radians(30.0), 1.0, 1.5)
    >>> bool(ok), round(math.degrees(t), 4)
    (True, 19.4712)
    """
    th = np.asarray(theta_i, dtype=float)
    s = np.sin(th) * _positive("n1", n1) / _positive("n2", n2)
    ok = np.abs(s) < 1.0
    theta_t = np.where(ok, np.arcsin(np.clip(s, -1.0, 1.0)), th)
    return _scalar(ok), _scalar(theta_t)
