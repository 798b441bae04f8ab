"""Closed forms of whole optical elements: slab, prism, raindrop and thick lens.

Each element is a sequence of plane or spherical interfaces obeying Snell's law, eq. (10) of
[SHADING], n1·sin α1 = n2·sin α2 (one interface: :mod:`spectral.physics.optics`). These are
the expected values of the optics bench's checks, independent of the Warp kernels.

Public objects
--------------
:func:`slab_lateral_shift`, :func:`prism_deviation`, :func:`prism_min_deviation`,
:func:`rainbow_angle`, :func:`thick_lens_focal_length`, :func:`back_focal_length`.

References
----------
- [SHADING] The lecture on surface shading methods the project implements; eq. (10) is Snell's
  law n1·sin α1 = n2·sin α2.
- [Hecht] E. Hecht, *Optics*, 5th ed., Pearson (2017): ch. 5 (prisms), ch. 6 (thick lenses).
- [Nussenzveig1977] H. M. Nussenzveig, "The theory of the rainbow", Sci. Am. 236(4), 116-127
  (1977) (Descartes' rays).
"""

from __future__ import annotations

import numpy as np

from spectral.physics.optics import _positive, _scalar

__all__ = [
    "slab_lateral_shift",
    "prism_deviation",
    "prism_min_deviation",
    "rainbow_angle",
    "thick_lens_focal_length",
    "back_focal_length",
]


def slab_lateral_shift(t, theta, n):
    """Lateral displacement of a ray through a plane-parallel slab.

    d = t·sin θ·(1 − cos θ / √(n² − sin² θ)): [SHADING], eq. (10) at two parallel faces.

    Parameters
    ----------
    t : array_like
        Slab thickness (any length unit; d comes out in the same unit).
    theta : array_like
        Angle of incidence in radians, in [−π/2, π/2].
    n : array_like
        Index of the slab relative to the medium around it, > 0.

    Returns
    -------
    numpy.ndarray or numpy.float64
        Perpendicular distance between the incident and the emerging ray (signed with θ).

    Raises
    ------
    ValueError
        If n² ≤ sin² θ somewhere: the ray is totally reflected and never crosses the slab.

    Examples
    --------
    >>> round(float(slab_lateral_shift(10.0, np.radians(45.0), 1.5)), 4)
    3.2914
    """
    th = np.asarray(theta, dtype=float)
    n = _positive("n", n)
    s2 = np.sin(th) ** 2
    if np.any(n * n <= s2):
        raise ValueError(f"no ray crosses the slab where n² <= sin²(theta): n={n!r}, theta={theta!r}")
    return _scalar(np.asarray(t, dtype=float) * np.sin(th) * (1.0 - np.cos(th) / np.sqrt(n * n - s2)))


def prism_deviation(theta_i, apex_rad, n):
    """Deviation of a ray crossing a prism in its principal section.

    δ = θ1 + θ2 − A, with sin θ1' = sin θ1 / n, θ2' = A − θ1', sin θ2 = n sin θ2'.
    Source: [Hecht] ch. 5; each face follows [SHADING], eq. (10).

    Parameters
    ----------
    theta_i : array_like
        Angle of incidence θ1 on the first face in radians, in [−π/2, π/2], measured from the
        face normal, positive on the side away from the apex (the usual textbook sense).
    apex_rad : array_like
        Apex angle A in radians, in (0, π).
    n : array_like
        Index of the prism relative to the surrounding medium, > 0.

    Returns
    -------
    ok : numpy.bool_ or numpy.ndarray of bool
        False where the ray is trapped by total internal reflection at the second face,
        |n sin θ2'| ≥ 1.
    deviation : numpy.float64 or numpy.ndarray
        δ in radians. Where ``ok`` is False the value is the grazing-exit limit (θ2 = ±90°):
        finite, but not a deviation of any emerging ray.

    Examples
    --------
    >>> ok, dev = prism_deviation(np.radians(48.6), np.radians(60.0), 1.5)
    >>> bool(ok), round(float(np.degrees(dev)), 2)
    (True, 37.18)
    """
    th1 = np.asarray(theta_i, dtype=float)
    a = np.asarray(apex_rad, dtype=float)
    n = _positive("n", n)
    th1_in = np.arcsin(np.clip(np.sin(th1) / n, -1.0, 1.0))
    s2 = n * np.sin(a - th1_in)
    ok = np.abs(s2) < 1.0
    th2 = np.arcsin(np.clip(s2, -1.0, 1.0))
    return _scalar(ok), _scalar(th1 + th2 - a)


def prism_min_deviation(apex_rad, n):
    """Minimum deviation of a prism δ_min = 2·asin(n·sin(A/2)) − A (symmetric passage).

    Source: [Hecht] ch. 5.

    Parameters
    ----------
    apex_rad : array_like
        Apex angle A in radians, in (0, π).
    n : array_like
        Index of the prism relative to the surrounding medium, > 0.

    Returns
    -------
    numpy.ndarray or numpy.float64
        δ_min in radians.

    Raises
    ------
    ValueError
        If n·sin(A/2) > 1: no ray crosses the prism symmetrically (none crosses at all).

    Examples
    --------
    >>> round(float(np.degrees(prism_min_deviation(np.radians(60.0), 1.5))), 4)
    37.1808
    """
    a = np.asarray(apex_rad, dtype=float)
    s = _positive("n", n) * np.sin(0.5 * a)
    if np.any(s > 1.0):
        raise ValueError(f"no ray crosses a prism with n*sin(A/2) > 1: n={n!r}, apex_rad={apex_rad!r}")
    return _scalar(2.0 * np.arcsin(s) - a)


def rainbow_angle(n, order: int = 1):
    """Rainbow angle: Descartes' minimum-deviation ray through a drop with ``order`` reflections.

    With k = order internal reflections, the ray of minimum deviation enters at
    cos² θ = (n² − 1)/(k(k + 2)); sin θ' = sin θ / n; its deviation is
    D = 2(θ − θ') + k(π − 2θ'). Returned is the angle between the direction the observer
    looks and the antisolar point, π − arccos(cos D): 180° − D for the primary (k = 1,
    D ≈ 138°), D − 180° for the secondary (k = 2, D ≈ 231°).
    Source: [Nussenzveig1977]; each refraction follows [SHADING], eq. (10).

    Parameters
    ----------
    n : array_like
        Index of the drop relative to the air, in (1, k + 1].
    order : int
        Number of internal reflections k ≥ 1.

    Returns
    -------
    numpy.ndarray or numpy.float64
        Angle from the antisolar point in radians (about 42° and 51° for water).

    Examples
    --------
    >>> round(float(np.degrees(rainbow_angle(1.333))), 2)
    42.08
    """
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
        raise ValueError(f"order must be an integer >= 1, got {order!r}")
    k = int(order)
    n = _positive("n", n)
    if np.any(n <= 1.0) or np.any(n > k + 1):
        raise ValueError(f"rainbow of order {k} needs 1 < n <= {k + 1}, got n={n!r}")
    cos_th = np.sqrt((n * n - 1.0) / (k * (k + 2)))
    th = np.arccos(np.clip(cos_th, 0.0, 1.0))
    th_in = np.arcsin(np.sin(th) / n)
    dev = 2.0 * (th - th_in) + k * (np.pi - 2.0 * th_in)
    return _scalar(np.pi - np.arccos(np.clip(np.cos(dev), -1.0, 1.0)))


def _lens_power(n, r1, r2, t):
    n = _positive("n", n)
    r1, r2, t = (np.asarray(v, dtype=float) for v in (r1, r2, t))
    if np.any(r1 == 0.0) or np.any(r2 == 0.0):
        raise ValueError("radii must be nonzero (use inf for a flat surface)")
    with np.errstate(divide="ignore", invalid="ignore"):
        return n, r1, (n - 1.0) * (1.0 / r1 - 1.0 / r2 + (n - 1.0) * t / (n * r1 * r2))


def thick_lens_focal_length(n, r1, r2, t):
    """Effective focal length of a thick lens in air, lensmaker's formula.

    1/f = (n − 1)[1/R1 − 1/R2 + (n − 1)t/(n R1 R2)]. Source: [Hecht] ch. 6.

    Parameters
    ----------
    n : array_like
        Index of the lens relative to the surrounding medium, > 0.
    r1, r2 : array_like
        Radii of the first and second surface, positive when the centre of curvature lies
        beyond the surface (light travelling in +z); ``np.inf`` for a flat surface; nonzero.
        A biconvex lens has r1 > 0 > r2.
    t : array_like
        Centre thickness, same length unit as the radii.

    Returns
    -------
    numpy.ndarray or numpy.float64
        f, same unit as the radii; ``inf`` for an afocal lens (zero power).

    Examples
    --------
    >>> round(float(thick_lens_focal_length(1.5, 100.0, -100.0, 10.0)), 4)
    101.6949
    """
    _, _, power = _lens_power(n, r1, r2, t)
    with np.errstate(divide="ignore"):
        return _scalar(np.where(power != 0.0, 1.0 / np.where(power != 0.0, power, 1.0), np.inf))


def back_focal_length(n, r1, r2, t):
    """Back focal length of a thick lens in air: distance from the last vertex to the focus.

    BFL = f·(1 − (n − 1)t/(n R1)), f from :func:`thick_lens_focal_length`.
    Source: [Hecht] ch. 6. Parameters as :func:`thick_lens_focal_length`.

    Returns
    -------
    numpy.ndarray or numpy.float64
        BFL, same unit as the radii; ``inf`` for an afocal lens.

    Examples
    --------
    >>> round(float(back_focal_length(1.5, 100.0, -100.0, 10.0)), 4)
    98.3051
    """
    n, r1, power = _lens_power(n, r1, r2, t)
    f = np.where(power != 0.0, 1.0 / np.where(power != 0.0, power, 1.0), np.inf)
    t = np.asarray(t, dtype=float)
    return _scalar(np.where(power != 0.0, f * (1.0 - (n - 1.0) * t / (n * r1)), np.inf))
