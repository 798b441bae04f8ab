"""Tests of spectral.physics.optics and .elements against Snell's law, the Fresnel equations
and closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from spectral.physics.elements import (
    back_focal_length,
    prism_deviation,
    prism_min_deviation,
    rainbow_angle,
    slab_lateral_shift,
    thick_lens_focal_length,
)
from spectral.physics.optics import (
    brewster_angle,
    critical_angle,
    fresnel_conductor,
    fresnel_dielectric,
    fresnel_p,
    fresnel_s,
    reflect,
    refract,
    snell_angle,
)

AIR, WATER, CROWN, HEAVY = 1.00029, 1.33, 1.52, 1.65
PAIRS = [(AIR, WATER), (AIR, CROWN), (CROWN, AIR), (WATER, HEAVY), (HEAVY, WATER), (WATER, AIR),
         (1.0, 2.417), (2.417, 1.0)]
UP = np.array([0.0, 1.0, 0.0])

settings.register_profile("optics", max_examples=150, deadline=None)
settings.load_profile("optics")

unit = (
    st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False)] * 3)
    .map(np.array)
    .filter(lambda v: np.linalg.norm(v) > 1e-3)
    .map(lambda v: v / np.linalg.norm(v))
)
etas = st.floats(1 / 2.5, 2.5)


def incident(theta):
    """Direction towards a surface with normal +y, at angle theta from the normal, in the xy plane."""
    theta = np.asarray(theta, dtype=float)
    return np.stack([np.sin(theta), -np.cos(theta), np.zeros_like(theta)], axis=-1)


def sin_between(a, b):
    return np.linalg.norm(np.cross(a, b), axis=-1)


# --- reflection and refraction -------------------------------------------------------------


def test01_reflect_mirror_law():
    d = incident(np.radians(30.0))
    r = reflect(d, UP)
    np.testing.assert_allclose(r, [0.5, np.cos(np.radians(30.0)), 0.0], atol=1e-15)
    np.testing.assert_allclose(reflect(d, -UP), r, atol=1e-15)


@pytest.mark.parametrize("n1, n2", PAIRS)
def test02_snell_over_incidence(n1, n2):
    theta = np.radians(np.linspace(0.0, 89.0, 891))
    d = incident(theta)
    ok, t = refract(d, np.broadcast_to(UP, d.shape), n2 / n1)
    expect_ok = n1 * np.sin(theta) < n2
    np.testing.assert_array_equal(ok, expect_ok)
    sin_t = np.abs(t[:, 0])
    # n1 sin θ1 = n2 sin θ2, eq. (10), wherever light is transmitted.
    np.testing.assert_allclose((n1 * np.sin(theta))[ok], (n2 * sin_t)[ok], rtol=0, atol=1e-6)
    assert np.all(t[ok, 1] < 0.0) and np.all(t[ok, 0] >= 0.0)  # into the far side, same tangent sense
    np.testing.assert_allclose(np.linalg.norm(t, axis=-1), 1.0, atol=1e-12)
    np.testing.assert_allclose(t[~ok], reflect(d[~ok], UP), atol=1e-15)


@given(d=unit, n=unit, eta=etas)
def test03_refraction_properties(d, n, eta):
    assume(abs(np.dot(d, n)) > 1e-9)
    ok, t = refract(d, n, eta)
    assert np.all(np.isfinite(t))
    n_in = n if np.dot(d, n) <= 0 else -n
    plane = np.cross(d, n_in)
    assert abs(np.dot(t, plane)) < 1e-9  # in the plane of incidence
    assert abs(np.linalg.norm(t) - 1.0) < 1e-9
    sin_i = sin_between(d, n_in)
    if ok:
        assert sin_i == pytest.approx(eta * sin_between(t, n_in), abs=1e-9)  # Snell, eq. (10)
        assert np.dot(t, n_in) <= 0.0
    else:
        assert sin_i >= eta * (1 - 1e-12)
        np.testing.assert_allclose(t, d - 2 * np.dot(d, n_in) * n_in, atol=1e-12)


@given(d=unit, n=unit, eta=etas)
def test04_refraction_is_reversible(d, n, eta):
    ok, t = refract(d, n, eta)
    n_in = n if np.dot(d, n) <= 0 else -n
    # Away from grazing on either side, where the angle map is ill-conditioned (dθ_t/dθ_i → ∞).
    assume(ok and -np.dot(d, n_in) > 1e-2 and -np.dot(t, n_in) > 1e-2)
    ok_back, back = refract(-t, n, 1.0 / eta)
    assert ok_back
    np.testing.assert_allclose(back, -d, atol=1e-9)


@pytest.mark.parametrize("n1, n2", [(CROWN, AIR), (WATER, AIR), (HEAVY, WATER), (2.417, 1.0)])
def test05_tir_starts_at_the_critical_angle(n1, n2):
    theta_c = math.asin(n2 / n1)
    assert critical_angle(n1, n2) == pytest.approx(theta_c, abs=1e-15)
    below, above = incident([theta_c - 1e-7, theta_c + 1e-7])
    ok_below, _ = refract(below, UP, n2 / n1)
    ok_above, t_above = refract(above, UP, n2 / n1)
    assert ok_below and not ok_above
    np.testing.assert_allclose(t_above, reflect(above, UP), atol=1e-15)
    assert fresnel_dielectric(math.cos(theta_c + 1e-7), n2 / n1) == 1.0
    assert fresnel_dielectric(math.cos(theta_c - 1e-7), n2 / n1) < 1.0
    ok_s, _ = snell_angle(np.array([theta_c - 1e-7, theta_c + 1e-7]), n1, n2)
    assert ok_s.tolist() == [True, False]


def test06_critical_angle_without_tir():
    assert critical_angle(1.0, 1.5) is None
    assert critical_angle(1.5, 1.5) is None
    out = critical_angle(np.array([1.5, 1.0]), np.array([1.0, 1.5]))
    assert out[0] == pytest.approx(math.asin(1 / 1.5)) and out[1] == np.inf
    assert not np.any(np.isnan(out))


def test07_refract_is_vectorised_and_flips_normals():
    rng = np.random.default_rng(3)
    d = rng.normal(size=(4, 5, 3))
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    n = rng.normal(size=(4, 5, 3))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    eta = rng.uniform(0.5, 2.0, size=(4, 5))
    ok, t = refract(d, n, eta)
    assert ok.shape == (4, 5) and t.shape == (4, 5, 3)
    for idx in np.ndindex(4, 5):
        ok1, t1 = refract(d[idx], -n[idx], eta[idx])
        assert ok1 == ok[idx]
        np.testing.assert_allclose(t1, t[idx], atol=1e-15)


# --- Fresnel ---------------------------------------------------------------------------------


def transmittance(cos_i, n1, n2):
    """T_s, T_p from the amplitude transmission coefficients and the transmitted power."""
    sin_t = n1 * math.sqrt(1.0 - cos_i**2) / n2
    cos_t = math.sqrt(1.0 - sin_t**2)
    t_s = 2 * n1 * cos_i / (n1 * cos_i + n2 * cos_t)
    t_p = 2 * n1 * cos_i / (n2 * cos_i + n1 * cos_t)
    k = (n2 * cos_t) / (n1 * cos_i)
    return k * t_s**2, k * t_p**2


@given(cos_i=st.floats(1e-6, 1.0), n1=st.floats(1.0, 2.5), n2=st.floats(1.0, 2.5))
def test08_energy_conservation(cos_i, n1, n2):
    assume(n1 * math.sqrt(1.0 - cos_i**2) < n2 * (1 - 1e-9))  # below TIR
    t_s, t_p = transmittance(cos_i, n1, n2)
    eta = n2 / n1
    assert fresnel_s(cos_i, eta) + t_s == pytest.approx(1.0, abs=1e-9)
    assert fresnel_p(cos_i, eta) + t_p == pytest.approx(1.0, abs=1e-9)
    assert fresnel_dielectric(cos_i, eta) + 0.5 * (t_s + t_p) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("n1, n2", PAIRS)
def test09_normal_incidence(n1, n2):
    r0 = ((n1 - n2) / (n1 + n2)) ** 2
    for f in (fresnel_s, fresnel_p, fresnel_dielectric):
        assert f(1.0, n2 / n1) == pytest.approx(r0, abs=1e-15)


@pytest.mark.parametrize("n1, n2", PAIRS)
def test10_brewster(n1, n2):
    theta_b = brewster_angle(n1, n2)
    ok, theta_t = snell_angle(theta_b, n1, n2)
    assert ok and theta_b + theta_t == pytest.approx(math.pi / 2, abs=1e-12)  # reflected ⟂ refracted
    assert fresnel_p(math.cos(theta_b), n2 / n1) < 1e-25
    assert fresnel_s(math.cos(theta_b), n2 / n1) > 1e-4


def test11_fresnel_limits():
    assert fresnel_dielectric(0.0, 1.5) == 1.0  # grazing
    assert fresnel_dielectric(0.3, 1.0) == 0.0 and fresnel_dielectric(0.0, 1.0) == 0.0  # no interface
    assert fresnel_dielectric(-0.8, 1.5) == fresnel_dielectric(0.8, 1.5)  # sign of cos_i ignored
    c = np.linspace(0.0, 1.0, 11)
    assert fresnel_dielectric(c, 1.5).shape == (11,)


def test12_conductor():
    for eta in (0.2 + 3.0j, 1.5 + 0.0j, 0.05 + 4.2j, 2.9 + 3.1j):
        n, k = eta.real, eta.imag
        assert fresnel_conductor(1.0, eta) == pytest.approx(((n - 1) ** 2 + k**2) / ((n + 1) ** 2 + k**2), abs=1e-14)
    c = np.linspace(0.0, 1.0, 101)
    for eta in (1.5, 0.7, 1 / 2.5, 2.5):  # k = 0 is the dielectric, TIR included
        np.testing.assert_allclose(fresnel_conductor(c, eta + 0j), fresnel_dielectric(c, eta), atol=1e-13)
    r = fresnel_conductor(c, 0.2 + 3.0j)
    assert np.all((r >= 0) & (r <= 1)) and r[0] == pytest.approx(1.0)


@given(d=unit, n=unit, eta=st.one_of(etas, st.just(1.0), st.just(1 / 2.5), st.just(2.5)),
       eps=st.sampled_from([0.0, 1e-300, 1e-12, -1e-12]))
def test13_no_nan_even_at_grazing(d, n, eta, eps):
    tangent = np.cross(n, d)
    assume(np.linalg.norm(tangent) > 1e-3)
    tangent /= np.linalg.norm(tangent)
    for direction in (d, n, -n, tangent, (tangent - eps * n) / np.linalg.norm(tangent - eps * n)):
        ok, t = refract(direction, n, eta)
        assert np.all(np.isfinite(t)) and isinstance(bool(ok), bool)
        r = reflect(direction, n)
        assert np.all(np.isfinite(r))
        cos_i = float(np.dot(direction, n))
        for f in (fresnel_s, fresnel_p, fresnel_dielectric):
            v = f(cos_i, eta)
            assert np.isfinite(v) and 0.0 <= v <= 1.0
        v = fresnel_conductor(cos_i, eta + 0.5j)
        assert np.isfinite(v) and 0.0 <= v <= 1.0


@given(cos_i=st.one_of(st.floats(-1.0, 1.0), st.sampled_from([0.0, -0.0, 1.0, -1.0, 1e-300])), eta=etas)
def test14_fresnel_in_range(cos_i, eta):
    for f in (fresnel_s, fresnel_p, fresnel_dielectric):
        v = f(cos_i, eta)
        assert np.isfinite(v) and 0.0 <= v <= 1.0


def test15_bad_eta_raises():
    with pytest.raises(ValueError, match="eta"):
        refract(incident(0.3), UP, 0.0)
    with pytest.raises(ValueError, match="eta"):
        fresnel_dielectric(0.5, -1.5)


# --- angles ----------------------------------------------------------------------------------


@pytest.mark.parametrize("n1, n2", PAIRS)
def test16_snell_angle_matches_refract(n1, n2):
    theta = np.radians(np.linspace(0.0, 89.0, 90))
    ok, theta_t = snell_angle(theta, n1, n2)
    ok_v, t = refract(incident(theta), UP, n2 / n1)
    np.testing.assert_array_equal(ok, ok_v)
    np.testing.assert_allclose(theta_t[ok], np.arcsin(np.abs(t[ok, 0])), atol=1e-9)
    np.testing.assert_array_equal(theta_t[~ok], theta[~ok])
    assert not np.any(np.isnan(theta_t))


def test17_slab_lateral_shift():
    assert slab_lateral_shift(5.0, 0.0, 1.5) == 0.0
    # Independent: trace through the slab with refract, measure the offset between the lines.
    for theta in np.radians([10.0, 30.0, 60.0, 85.0]):
        thick, n = 2.0, 1.5
        d = incident(theta)
        ok, t = refract(d, UP, n)
        exit_point = t * (thick / -t[1])  # entry at the origin, exit face at y = -thick
        shift = np.linalg.norm(np.cross(exit_point, d))  # distance of exit point from incident line
        assert slab_lateral_shift(thick, theta, n) == pytest.approx(shift, rel=1e-12)
    with pytest.raises(ValueError):
        slab_lateral_shift(1.0, math.radians(60.0), 0.8)


# --- prism -----------------------------------------------------------------------------------


@pytest.mark.parametrize("apex_deg, n", [(60.0, 1.5168), (60.0, 1.78472), (45.0, 1.33), (30.0, 2.417), (10.0, 1.5)])
def test18_prism_min_deviation_by_brute_force(apex_deg, n):
    apex = math.radians(apex_deg)
    theta = np.linspace(-math.pi / 2, math.pi / 2, 200001)
    ok, dev = prism_deviation(theta, apex, n)
    assert ok.any()
    i = np.argmin(np.where(ok, dev, np.inf))
    res = minimize_scalar(lambda th: float(prism_deviation(th, apex, n)[1]),
                          bounds=(theta[max(i - 1, 0)], theta[min(i + 1, theta.size - 1)]),
                          method="bounded", options={"xatol": 1e-12})
    expected = prism_min_deviation(apex, n)
    assert res.fun == pytest.approx(expected, abs=1e-9)
    assert dev[i] == pytest.approx(expected, abs=1e-8)
    # At minimum deviation the passage is symmetric: θ1 = (δ_min + A)/2.
    assert res.x == pytest.approx((expected + apex) / 2, abs=1e-5)


def test19_prism_deviation_matches_a_vector_trace():
    apex, n = math.radians(60.0), 1.5
    # Face 1 normal (outward) at angle -apex/2, face 2 at +apex/2, apex pointing +y.
    n1 = np.array([-math.cos(apex / 2), math.sin(apex / 2), 0.0])
    n2 = np.array([math.cos(apex / 2), math.sin(apex / 2), 0.0])
    for theta1 in np.radians([30.0, 40.0, 48.59, 60.0, 80.0]):
        # Incident ray at theta1 from the inward face-1 normal, turned towards the apex.
        ang = math.atan2(-n1[1], -n1[0]) + theta1
        d = np.array([math.cos(ang), math.sin(ang), 0.0])
        ok_a, t = refract(d, n1, n)
        ok_b, out = refract(t, n2, 1.0 / n)
        ok, dev = prism_deviation(theta1, apex, n)
        assert ok_a and ok == ok_b
        assert dev == pytest.approx(math.acos(np.clip(np.dot(d, out), -1, 1)), abs=1e-12)


def test20_prism_tir_at_second_face():
    apex, n = math.radians(60.0), 1.5
    # Exit is possible iff n sin(A − asin(sin θ1 / n)) <= 1.
    theta_lim = math.asin(n * math.sin(apex - math.asin(1 / n)))
    ok, dev = prism_deviation(np.array([theta_lim - 1e-6, theta_lim + 1e-6, math.radians(20.0)]), apex, n)
    assert ok.tolist() == [False, True, False]
    assert np.all(np.isfinite(dev))
    with pytest.raises(ValueError):
        prism_min_deviation(math.radians(100.0), 1.6)


# --- rainbow ---------------------------------------------------------------------------------


def test21_rainbow_angles_for_water():
    assert math.degrees(rainbow_angle(1.333)) == pytest.approx(42.0, abs=0.5)
    assert math.degrees(rainbow_angle(1.333, order=2)) == pytest.approx(51.0, abs=0.5)


@pytest.mark.parametrize("n", [1.331, 1.333, 1.343])
@pytest.mark.parametrize("k", [1, 2])
def test22_rainbow_is_descartes_minimum(n, k):
    theta = np.linspace(0.0, math.pi / 2, 400001)
    th_in = np.arcsin(np.sin(theta) / n)
    dev = 2 * (theta - th_in) + k * (math.pi - 2 * th_in)
    d_min = dev.min()
    expected = math.pi - d_min if k == 1 else d_min - math.pi
    assert rainbow_angle(n, order=k) == pytest.approx(expected, abs=1e-9)


def test23_rainbow_red_outside_violet():
    # Red (lower n) has the larger primary angle; vectorised over n.
    red, violet = rainbow_angle(np.array([1.331, 1.343]))
    assert red > violet
    with pytest.raises(ValueError):
        rainbow_angle(1.0)
    with pytest.raises(ValueError):
        rainbow_angle(1.33, order=0)


# --- thick lens ------------------------------------------------------------------------------


def paraxial(n, r1, r2, t):
    """Effective and back focal length from the ray-transfer (ABCD) matrix of the lens in air."""
    refraction = lambda n_i, n_t, r: np.array([[1.0, 0.0], [(n_i - n_t) / (n_t * r), n_i / n_t]])
    gap = np.array([[1.0, t], [0.0, 1.0]])
    m = refraction(n, 1.0, r2) @ gap @ refraction(1.0, n, r1)
    (a, _), (c, _) = m
    return -1.0 / c, -a / c


@pytest.mark.parametrize(
    "n, r1, r2, t",
    [(1.5, 100.0, -100.0, 10.0), (1.5168, 50.0, -80.0, 6.0), (1.78, 40.0, 200.0, 4.0),
     (1.5, -60.0, 60.0, 3.0), (1.33, 20.0, -20.0, 40.0), (1.6, 25.0, np.inf, 5.0)],
)
def test24_thick_lens_against_matrix_optics(n, r1, r2, t):
    f, bfl = paraxial(n, r1, r2, t)
    assert thick_lens_focal_length(n, r1, r2, t) == pytest.approx(f, rel=1e-12)
    assert back_focal_length(n, r1, r2, t) == pytest.approx(bfl, rel=1e-12)


def test25_lens_limits():
    n, r = 1.5, 100.0
    assert thick_lens_focal_length(n, r, -r, 0.0) == pytest.approx(1 / ((n - 1) * 2 / r))  # thin lens
    assert thick_lens_focal_length(n, np.inf, -r, 7.0) == pytest.approx(r / (n - 1))  # plano-convex
    assert back_focal_length(n, np.inf, -r, 7.0) == pytest.approx(r / (n - 1))
    assert back_focal_length(n, r, np.inf, 7.0) == pytest.approx(r / (n - 1) - 7.0 / n)
    assert thick_lens_focal_length(n, np.inf, np.inf, 5.0) == np.inf  # a window is afocal
    f = thick_lens_focal_length(np.array([1.50, 1.52]), r, -r, 5.0)
    assert f.shape == (2,) and f[0] > f[1]  # higher index, shorter focus
    with pytest.raises(ValueError):
        thick_lens_focal_length(n, 0.0, -r, 1.0)
