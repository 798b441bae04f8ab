"""Tests of spectral.physics.spectrum, .illuminants and .rgb_spectra against closed forms and
colour-science's own data."""

from __future__ import annotations

import math
from dataclasses import FrozenInstanceError

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, stats

from spectral.physics import illuminants as il
from spectral.physics import rgb_spectra as rs
from spectral.physics import spectrum as sp
from spectral.physics._quiet import colour

CIE_1931 = "CIE 1931 2 Degree Standard Observer"
WIEN_B_NM_K = 2.897771955e6  # CODATA 2018 Wien displacement constant


def xy_of(spectrum: sp.Spectrum) -> np.ndarray:
    return colour.XYZ_to_xy(spectrum.to_xyz())


# Grid and the Spectrum type -------------------------------------------------------------


def test_grid_is_the_cie_1931_table_grid():
    assert sp.WAVELENGTHS_NM.shape == (471,)
    assert sp.WAVELENGTHS_NM[0] == 360.0 and sp.WAVELENGTHS_NM[-1] == 830.0
    np.testing.assert_array_equal(sp.WAVELENGTHS_NM, colour.MSDS_CMFS[CIE_1931].wavelengths)
    assert (sp.VISIBLE_MIN_NM, sp.VISIBLE_MAX_NM) == (380.0, 780.0)


def test_spectrum_is_immutable_and_validated():
    s = sp.constant(2.0)
    with pytest.raises(FrozenInstanceError):
        s.name = "x"
    with pytest.raises(ValueError):
        s.values[0] = 1.0
    with pytest.raises(ValueError, match="shape"):
        sp.Spectrum(np.ones(10))
    with pytest.raises(ValueError, match="finite"):
        sp.Spectrum(np.full(471, np.nan))


def test_interpolation_and_zero_off_grid():
    s = sp.from_samples([400.0, 500.0], [0.0, 1.0])
    np.testing.assert_allclose(s([400.0, 425.5, 450.0, 500.0]), [0.0, 0.255, 0.5, 1.0])
    assert s(300.0) == 0.0 and s(900.0) == 0.0 and s(600.0) == 0.0
    held = sp.from_samples([400.0, 500.0], [0.2, 1.0], extrapolate="constant")
    assert held(360.0) == pytest.approx(0.2) and held(830.0) == pytest.approx(1.0)
    assert held(900.0) == 0.0  # off the grid is always dark
    with pytest.raises(ValueError):
        sp.from_samples([500.0, 400.0], [1.0, 2.0])
    with pytest.raises(ValueError):
        sp.from_samples([400.0, 500.0], [1.0, 2.0], extrapolate="linear")


def test_arithmetic():
    a, b = sp.constant(2.0), sp.constant(3.0)
    np.testing.assert_array_equal((a * b).values, 6.0)
    np.testing.assert_array_equal((a + b).values, 5.0)
    np.testing.assert_array_equal((0.5 * a).values, 1.0)
    np.testing.assert_array_equal((a * 0.5).values, 1.0)
    scaled = np.float64(2.0) * a
    assert isinstance(scaled, sp.Spectrum)
    np.testing.assert_array_equal(scaled.values, 4.0)
    np.testing.assert_array_equal(sum([a, b, a]).values, 7.0)
    assert (a / 4.0).max() == 0.5


def test_scaled_to_luminance():
    s = il.blackbody(2000.0).scaled_to_luminance(3.5)
    assert s.luminance() == pytest.approx(3.5, rel=1e-12)
    with pytest.raises(ValueError):
        sp.constant(0.0).scaled_to_luminance()


# Illuminants ----------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["D65", "A", "E", "white", "d65"])
def test_named_illuminants_have_unit_luminance(name):
    assert il.named(name).luminance() == pytest.approx(1.0, rel=1e-12)


def test_named_rejects_unknown():
    with pytest.raises(ValueError, match="D65"):
        il.named("D50")


def test_d65_is_the_cie_table_up_to_scale():
    table = colour.SDS_ILLUMINANTS["D65"]
    nodes = table.wavelengths[(table.wavelengths >= 360)]
    ratio = il.d65()(nodes) / table[nodes]
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-12)
    # Beyond colour's table (780 nm) CIE 015 defines D65 by the daylight basis; its
    # published 5 nm values there agree with this to the table's rounding.
    xy = colour.temperature.CCT_to_xy_CIE_D(6500 * 1.4388 / 1.4380)
    daylight = colour.sd_CIE_illuminant_D_series(xy)
    tail = np.arange(785.0, 831.0, 5.0)
    np.testing.assert_allclose(il.d65()(tail) / ratio[0], daylight[tail], rtol=1e-12)


def test_illuminant_a_is_the_cie_closed_form():
    lam = sp.WAVELENGTHS_NM
    c2 = 1.435e7  # nm K, the value fixed in the CIE definition of illuminant A
    s_a = 100 * (560 / lam) ** 5 * (np.exp(c2 / (2848 * 560)) - 1) / (np.exp(c2 / (2848 * lam)) - 1)
    ratio = il.illuminant_a().values / s_a
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-10)
    np.testing.assert_allclose(xy_of(il.illuminant_a()), [0.44757, 0.40745], atol=5e-5)


def test_d65_chromaticity_is_the_cie_value():
    np.testing.assert_allclose(xy_of(il.d65()), [0.31272, 0.32903], atol=1e-5)


# Blackbody ------------------------------------------------------------------------------


def test_blackbody_wien_displacement_5000K():
    s = il.blackbody(5000.0)
    i = int(np.argmax(s.values))
    y0, y1, y2 = s.values[i - 1:i + 2]
    peak = sp.WAVELENGTHS_NM[i] + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)  # parabola vertex
    assert peak * 5000.0 == pytest.approx(WIEN_B_NM_K, rel=2e-4)


@pytest.mark.parametrize("temperature_K", [1500.0, 3000.0, 10000.0])
def test_blackbody_shape_is_plancks_law(temperature_K):
    lam_m = sp.WAVELENGTHS_NM * 1e-9
    ref = colour.colorimetry.planck_law(lam_m, temperature_K, c2=il.PLANCK_C2_M_K)
    ratio = il.blackbody(temperature_K).values / ref
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-10)


def test_blackbody_6504K_is_near_d65_and_cooler_is_redder():
    np.testing.assert_allclose(xy_of(il.blackbody(6504.0)), xy_of(il.d65()), atol=0.01)
    x = [xy_of(il.blackbody(t))[0] for t in (2000.0, 3000.0, 6500.0, 12000.0)]
    assert x == sorted(x, reverse=True)
    # Independent reference: the CIE 1960 UCS Planckian locus of colour-science.
    uv = colour.UCS_to_uv(colour.XYZ_to_UCS(il.blackbody(3000.0).to_xyz()))
    np.testing.assert_allclose(uv, colour.temperature.CCT_to_uv_Planck1900(3000.0), atol=2e-4)


@pytest.mark.parametrize("bad", [0.0, -10.0, float("nan"), float("inf")])
def test_blackbody_rejects_bad_temperatures(bad):
    with pytest.raises(ValueError):
        il.blackbody(bad)


# Laser lines ----------------------------------------------------------------------------


@pytest.mark.parametrize("fwhm_nm", [0.0, 0.1, 0.5, 1.0, 2.0, 10.0])
@pytest.mark.parametrize("centre_nm", [450.0, 532.0, 632.8, 700.25])
def test_laser_area_and_centroid_are_exact(centre_nm, fwhm_nm):
    s = il.laser(centre_nm, fwhm_nm, normalise="area")
    area = np.sum(s.values) * sp.STEP_NM
    assert area == pytest.approx(1.0, abs=1e-12)
    assert np.all(s.values >= 0.0)
    centroid = np.sum(s.values * sp.WAVELENGTHS_NM) * sp.STEP_NM
    assert centroid == pytest.approx(centre_nm, abs=1e-9)
    # The trapezoid rule over the piecewise-linear line agrees away from the grid ends.
    assert integrate.trapezoid(s.values, sp.WAVELENGTHS_NM) == pytest.approx(1.0, abs=1e-12)


def test_wide_laser_has_the_gaussian_width():
    fwhm = 10.0
    sigma = fwhm / (2 * math.sqrt(2 * math.log(2)))
    s = il.laser(550.3, fwhm, normalise="area")
    var = np.sum(s.values * (sp.WAVELENGTHS_NM - 550.3) ** 2)
    # Projection onto 1 nm hats adds the hat's variance, 1/6 nm².
    assert var == pytest.approx(sigma**2 + 1.0 / 6.0, rel=1e-6)
    # A wide line is the Gaussian itself, sampled, to within the hat's slight broadening.
    gauss = stats.norm.pdf(sp.WAVELENGTHS_NM, 550.3, sigma)
    np.testing.assert_allclose(s.values, gauss, atol=0.01 * gauss.max())


def test_narrow_laser_xyz_is_the_cmf_at_its_wavelength():
    for lam in (450, 555, 610):
        xyz = il.laser(float(lam), 0.0, normalise="area").to_xyz()
        ref = colour.wavelength_to_XYZ(lam) / np.sum(colour.MSDS_CMFS[CIE_1931].values[:, 1])
        np.testing.assert_allclose(xyz, ref, rtol=1e-12)


def test_laser_default_unit_luminance_and_edges():
    assert il.laser(610.0).luminance() == pytest.approx(1.0, rel=1e-12)
    edge = il.laser(360.0, 4.0, normalise="area")
    assert np.sum(edge.values) == pytest.approx(1.0, abs=1e-12)
    with pytest.raises(ValueError):
        il.laser(900.0)
    with pytest.raises(ValueError):
        il.laser(500.0, -1.0)


# RGB upsampling -------------------------------------------------------------------------


def render_under_d65(reflectance: sp.Spectrum) -> np.ndarray:
    """Encoded sRGB of a reflectance lit by unit-luminance D65 (white reflector: Y = 1)."""
    from spectral.physics.colour import encode_srgb, xyz_to_linear_srgb

    return encode_srgb(xyz_to_linear_srgb((reflectance * il.d65()).to_xyz()))


def test_srgb_reflectance_round_trip_grid():
    levels = np.linspace(0.0, 1.0, 6)
    for rgb in np.stack(np.meshgrid(levels, levels, levels), -1).reshape(-1, 3):
        np.testing.assert_allclose(render_under_d65(rs.reflectance_from_srgb(rgb)), rgb,
                                   atol=1e-3)


def test_srgb_reflectance_round_trip_through_colour_science():
    # Independent pipeline: colour's D65 table, its 'Integration' sd_to_XYZ and its
    # (IEC-rounded) sRGB matrix; the remaining differences are those matrices' rounding.
    cmfs = colour.MSDS_CMFS[CIE_1931]
    d65 = colour.SDS_ILLUMINANTS["D65"].copy().align(cmfs.shape)
    rng = np.random.default_rng(7)
    for rgb in rng.random((20, 3)):
        r = rs.reflectance_from_srgb(rgb)
        sd = colour.SpectralDistribution(r.values, sp.WAVELENGTHS_NM)
        xyz = colour.sd_to_XYZ(sd, cmfs, d65, method="Integration") / 100.0
        linear = colour.XYZ_to_sRGB(xyz, apply_cctf_encoding=False)
        np.testing.assert_allclose(linear, colour.cctf_decoding(rgb, "sRGB"), atol=5e-4)


def test_reflectance_is_mallett_basis_extended_constant():
    rng = np.random.default_rng(3)
    for rgb in rng.random((10, 3)):
        ref = colour.recovery.RGB_to_sd_Mallett2019(rgb)  # takes linear RGB
        ours = rs.reflectance_from_srgb(rgb, encoded=False)
        # The only change is the documented 3x3 re-balance, which is within 1e-3.
        np.testing.assert_allclose(ours(ref.wavelengths), ref.values, atol=1e-3)
        np.testing.assert_allclose(ours.values[:20], ours(380.0))
        np.testing.assert_allclose(ours.values[-50:], ours(780.0))
    enc = np.array([0.2, 0.6, 0.9])
    np.testing.assert_allclose(
        rs.reflectance_from_srgb(enc).values,
        rs.reflectance_from_srgb(colour.cctf_decoding(enc, "sRGB"), encoded=False).values,
        rtol=1e-12)


def test_white_and_black_reflectances():
    np.testing.assert_allclose(rs.reflectance_from_srgb([1, 1, 1]).values, 1.0, atol=1e-12)
    np.testing.assert_allclose(rs.reflectance_from_srgb([0, 0, 0]).values, 0.0, atol=1e-15)
    with pytest.raises(ValueError):
        rs.reflectance_from_srgb([1.2, 0.0, 0.0])
    with pytest.raises(ValueError):
        rs.reflectance_from_srgb([0.5, 0.5])


@settings(max_examples=200, deadline=None)
@given(st.tuples(*[st.floats(0.0, 1.0, allow_nan=False)] * 3))
def test_reflectance_stays_in_unit_interval(rgb):
    values = rs.reflectance_from_srgb(rgb).values
    assert values.min() >= 0.0 and values.max() <= 1.0


def test_light_from_rgb():
    np.testing.assert_allclose(rs.light_from_rgb([1, 1, 1]).values, il.d65().values,
                               rtol=1e-12)
    from spectral.physics.colour import xyz_to_linear_srgb

    rgb = np.array([0.9, 0.4, 0.1])
    light = rs.light_from_rgb(rgb)
    np.testing.assert_allclose(xyz_to_linear_srgb(light.to_xyz()),
                               colour.cctf_decoding(rgb, "sRGB"), atol=1e-9)
    grey = rs.light_from_rgb([0.5, 0.5, 0.5], encoded=False)
    assert grey.luminance() == pytest.approx(0.5, rel=1e-9)


def test_basis_table_partition_of_unity():
    table = rs.srgb_basis_table()
    assert table.shape == (471, 3)
    np.testing.assert_allclose(table.sum(axis=1), 1.0, atol=1e-12)
    assert table.min() > 0.0 and table.max() < 1.0


# Wavelength sampling --------------------------------------------------------------------


def test_visible_pdf_integrates_to_one_and_matches_pbrt_constants():
    total, _ = integrate.quad(sp.visible_wavelength_pdf, 360.0, 830.0, epsabs=1e-12)
    assert total == pytest.approx(1.0, abs=1e-9)
    assert sp.visible_wavelength_pdf(538.0) == pytest.approx(0.0039398042, abs=1e-10)
    assert sp.visible_wavelength_pdf(359.0) == 0.0 and sp.visible_wavelength_pdf(831.0) == 0.0
    u = np.linspace(0.0, 0.999, 101)
    pbrt = 538 - 138.888889 * np.arctanh(0.85691062 - 1.82750197 * u)
    np.testing.assert_allclose(sp.sample_visible_wavelengths(u, n=1)[0][:, 0], pbrt, atol=1e-4)


def _numeric_cdf():
    grid = np.linspace(360.0, 830.0, 20001)
    cdf = integrate.cumulative_trapezoid(sp.visible_wavelength_pdf(grid), grid, initial=0.0)
    return lambda lam: np.interp(lam, grid, cdf)


def test_sampled_wavelengths_follow_the_pdf():
    cdf = _numeric_cdf()
    u = np.random.default_rng(12345).random(100_000)
    lam, pdf = sp.sample_visible_wavelengths(u, n=1)
    lam = lam[:, 0]
    assert stats.kstest(lam, cdf).pvalue > 1e-3
    # chi-square on 40 equal-width bins, expected counts from the integrated pdf
    edges = np.linspace(360.0, 830.0, 41)
    observed, _ = np.histogram(lam, edges)
    expected = np.diff(cdf(edges)) * lam.size
    assert stats.chisquare(observed, expected * observed.sum() / expected.sum()).pvalue > 1e-3
    np.testing.assert_allclose(pdf[:, 0], sp.visible_wavelength_pdf(lam))


def test_companions_are_stratified():
    cdf = _numeric_cdf()
    u = np.random.default_rng(1).random((3, 5))
    lam, pdf = sp.sample_visible_wavelengths(u, n=4)
    assert lam.shape == pdf.shape == (3, 5, 4)
    expected_u = (u[..., None] + np.arange(4) / 4) % 1.0
    np.testing.assert_allclose(cdf(lam), expected_u, atol=1e-6)


def test_weighted_estimate_of_cmf_integral_is_unbiased():
    # Σ ȳ(λ)/p(λ) / N estimates ∫ȳ dλ: the pdf weights every sample correctly.
    lam, pdf = sp.sample_visible_wavelengths(np.random.default_rng(5).random(20_000), n=4)
    ybar = np.interp(lam, sp.WAVELENGTHS_NM, colour.MSDS_CMFS[CIE_1931].values[:, 1])
    estimate = np.mean(ybar / pdf)
    reference = integrate.trapezoid(colour.MSDS_CMFS[CIE_1931].values[:, 1], sp.WAVELENGTHS_NM)
    assert estimate == pytest.approx(reference, rel=5e-3)
