"""Tests of spectral.physics.dispersion, .abbe and .ior_spec: formulas, units, the packed form
and the spec parser."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spectral.physics.abbe import abbe_number, cauchy_from_abbe, fit_cauchy
from spectral.physics.dispersion import (
    FRAUNHOFER_NM,
    KIND_CODES,
    PARAMS_LENGTH,
    CauchyIOR,
    ConstantIOR,
    SellmeierIOR,
    cauchy_through,
    ior_from_params,
    n_cauchy,
    n_sellmeier,
)
from spectral.physics.ior_spec import make_ior

# SCHOTT N-BK7 catalogue data: n_d = 1.51680, V_d = 64.17.
BK7_B = (1.03961212, 0.231792344, 1.01046945)
BK7_C = (0.00600069867, 0.0200179144, 103.560653)
LINES_FDC = [FRAUNHOFER_NM["F"], FRAUNHOFER_NM["d"], FRAUNHOFER_NM["C"]]


def test01_fraunhofer_lines():
    assert FRAUNHOFER_NM["F"] == 486.1327
    assert FRAUNHOFER_NM["d"] == 587.5618
    assert FRAUNHOFER_NM["C"] == 656.2725
    assert FRAUNHOFER_NM["e"] == 546.074


def test02_cauchy_b_is_in_um2():
    # B = 0.0042 µm² at 500 nm = 0.5 µm: B/λ² = 0.0042/0.25 = 0.0168.
    m = CauchyIOR(1.5, b_um2=0.0042)
    assert float(m.n(500.0)) == pytest.approx(1.5 + 0.0168, abs=1e-12)
    m3 = CauchyIOR(1.5, 0.0042, c_um4=0.0001)
    assert float(m3.n(500.0)) == pytest.approx(1.5 + 0.0168 + 0.0001 / 0.0625, abs=1e-12)


def test03_cauchy_rejects_nm_units():
    with pytest.raises(ValueError, match="nm²"):
        CauchyIOR(1.5, b_um2=4200.0)
    with pytest.raises(ValueError, match="c_um4"):
        CauchyIOR(1.5, 0.0042, c_um4=1e8)


def test04_sellmeier_gives_n_not_n2():
    n_d = float(SellmeierIOR(BK7_B, BK7_C).n(587.5618))
    assert n_d == pytest.approx(1.5168, abs=1e-4)
    assert float(n_sellmeier(587.5618, BK7_B, BK7_C)) == n_d


def test05_sellmeier_pads_short_term_lists():
    m = SellmeierIOR((0.5,), (0.01,))
    assert m.b == (0.5, 0.0, 0.0) and m.c_um2 == (0.01, 0.0, 0.0)
    lam = 0.55
    assert float(m.n(550.0)) == pytest.approx(math.sqrt(1 + 0.5 * lam**2 / (lam**2 - 0.01)), abs=1e-14)
    with pytest.raises(ValueError):
        SellmeierIOR((1.0, 2.0), (0.1,))
    assert len(SellmeierIOR((1.0,) * 6, (0.1,) * 6).b) == 6   # up to six terms
    with pytest.raises(ValueError, match="1 to 6"):
        SellmeierIOR((1.0,) * 7, (0.1,) * 7)
    with pytest.raises(ValueError, match="c_um2"):
        SellmeierIOR((1.0,), (-0.1,))


def test06_n_is_vectorised():
    models = [ConstantIOR(1.4), CauchyIOR(1.5, 0.004), SellmeierIOR(BK7_B, BK7_C)]
    w = np.linspace(400.0, 700.0, 12).reshape(3, 4)
    for m in models:
        out = m.n(w)
        assert out.shape == (3, 4)
        assert np.all(np.isfinite(out))
        np.testing.assert_array_equal(out[1], [m.n(x) for x in w[1]])
        assert np.ndim(m.n(550.0)) == 0
        assert np.asarray(m.n([550.0])).shape == (1,)


def test07_bad_wavelengths_raise():
    for m in (ConstantIOR(1.4), CauchyIOR(1.5, 0.004), SellmeierIOR(BK7_B, BK7_C)):
        for bad in (0.0, -500.0, math.nan, math.inf, [500.0, -1.0]):
            with pytest.raises(ValueError, match="wavelength_nm"):
                m.n(bad)
    # On the resonance C = 0.25 µm² (λ = 500 nm), and just below it where n² < 0.
    for w in (500.0, 490.0, [600.0, 490.0]):
        with pytest.raises(ValueError, match="Sellmeier"):
            SellmeierIOR((1.0,), (0.25,)).n(w)


def test08_kind_and_is_dispersive():
    assert ConstantIOR(1.3).kind == "constant" and not ConstantIOR(1.3).is_dispersive
    assert CauchyIOR(1.5, 0.004).kind == "cauchy" and CauchyIOR(1.5, 0.004).is_dispersive
    assert not CauchyIOR(1.5, 0.0).is_dispersive
    assert SellmeierIOR(BK7_B, BK7_C).kind == "sellmeier" and SellmeierIOR(BK7_B, BK7_C).is_dispersive
    assert not SellmeierIOR((0.0,), (0.0,)).is_dispersive
    assert KIND_CODES == {"constant": 0, "cauchy": 1, "sellmeier": 2}


def test09_params_layout():
    z3 = (0.0, 0.0, 0.0)
    assert ConstantIOR(1.33).params() == (0.0, 1.33) + (0.0,) * 11
    assert CauchyIOR(1.5, 0.0042, 1e-4).params() == (1.0, 1.5, 0.0042, 1e-4) + (0.0,) * 9
    assert SellmeierIOR(BK7_B, BK7_C).params() == (2.0, *BK7_B, *z3, *BK7_C, *z3)
    water4 = SellmeierIOR((0.57, 0.17, 0.02, 0.11), (0.0051, 0.018, 0.026, 10.7))
    assert water4.params() == (2.0, 0.57, 0.17, 0.02, 0.11, 0.0, 0.0,
                               0.0051, 0.018, 0.026, 10.7, 0.0, 0.0)
    assert ior_from_params(water4.params()) == water4
    for m in (ConstantIOR(1.33), CauchyIOR(1.5, 0.0042, 1e-4), SellmeierIOR(BK7_B, BK7_C)):
        p = m.params()
        assert len(p) == PARAMS_LENGTH and all(type(v) is float for v in p)
        assert p[0] == KIND_CODES[m.kind]
        assert ior_from_params(p) == m


def test10_params_evaluate_like_the_kernel_will():
    """The packed tuple alone determines n(λ): evaluate it the way a kernel does."""
    w = np.array([400.0, 486.1327, 587.5618, 700.0])
    lam2 = (w / 1000.0) ** 2
    for m in (ConstantIOR(1.33), CauchyIOR(1.5, 0.0042, 1e-4), SellmeierIOR(BK7_B, BK7_C)):
        code, *p = m.params()
        if code == 0:
            ref = np.full_like(w, p[0])
        elif code == 1:
            ref = p[0] + p[1] / lam2 + p[2] / lam2**2
        else:
            ref = np.sqrt(1 + sum(p[i] * lam2 / (lam2 - p[6 + i]) for i in range(6)))
        np.testing.assert_allclose(m.n(w), ref, rtol=0, atol=1e-14)


def test11_abbe_number_of_bk7():
    assert abbe_number(SellmeierIOR(BK7_B, BK7_C)) == pytest.approx(64.17, abs=0.1)
    assert abbe_number(ConstantIOR(1.5)) == math.inf


@settings(max_examples=60, deadline=None)
@given(n_d=st.floats(1.3, 2.0), v_d=st.floats(15.0, 95.0))
def test12_cauchy_from_abbe_is_exact(n_d, v_d):
    m = cauchy_from_abbe(n_d, v_d)
    n_f, n_dd, n_c = (float(v) for v in m.n(LINES_FDC))
    assert n_dd == pytest.approx(n_d, abs=1e-13)
    assert (n_f - n_c) == pytest.approx((n_d - 1.0) / v_d, rel=1e-9)
    assert abbe_number(m) == pytest.approx(v_d, rel=1e-9)
    assert m.c_um4 == 0.0


def test13_cauchy_from_abbe_infinite_vd_is_constant():
    m = cauchy_from_abbe(1.5, math.inf)
    assert m.b_um2 == 0.0 and not m.is_dispersive and m.a == 1.5
    for bad in ((1.0, 50.0), (0.9, 50.0), (1.5, 0.0), (1.5, -3.0), (1.5, math.nan)):
        with pytest.raises(ValueError):
            cauchy_from_abbe(*bad)


def test14_three_spec_forms_agree_at_f_d_c():
    """(A, B), (n_d, V_d) and a named glass give one n(λ) at the F, d and C lines."""
    bk7 = make_ior("N-BK7")
    abbe = make_ior({"model": "abbe", "nd": 1.5168, "vd": 64.17})
    fit = fit_cauchy(bk7)
    cauchy = make_ior({"model": "cauchy", "a": fit.a, "b_um2": fit.b_um2})
    for m in (abbe, cauchy):
        np.testing.assert_allclose(m.n(LINES_FDC), bk7.n(LINES_FDC), atol=2e-4)
    # n_d and the F-C dispersion of the (n_d, V_d) form are the catalogue values.
    n_f, n_d, n_c = abbe.n(LINES_FDC)
    assert n_d == pytest.approx(1.5168, abs=1e-12)
    assert n_f - n_c == pytest.approx(0.5168 / 64.17, rel=1e-9)


def test15_cauchy_through_two_points():
    m = cauchy_through((400.0, 1.53), (700.0, 1.51))
    assert abs(float(m.n(400.0)) - 1.53) < 1e-12 and abs(float(m.n(700.0)) - 1.51) < 1e-12
    # Closed form: B = 0.02 / (1/0.16 − 1/0.49) µm².
    assert m.b_um2 == pytest.approx(0.02 / (1 / 0.16 - 1 / 0.49), rel=1e-12)
    with pytest.raises(ValueError):
        cauchy_through((500.0, 1.5), (500.0, 1.6))


def test16_fit_cauchy_bk7_within_5e4():
    bk7 = SellmeierIOR(BK7_B, BK7_C)
    w = np.linspace(400.0, 700.0, 3001)
    for terms in (2, 3):
        fit = fit_cauchy(bk7, terms=terms, range_nm=(400, 700))
        assert isinstance(fit, CauchyIOR)
        assert np.max(np.abs(fit.n(w) - bk7.n(w))) < 5e-4
        assert (fit.c_um4 == 0.0) == (terms == 2)


def test17_fit_cauchy_recovers_a_cauchy_exactly():
    m = CauchyIOR(1.6, 0.0075, 2e-4)
    fit = fit_cauchy(m, terms=3, range_nm=(380, 780))
    assert (fit.a, fit.b_um2, fit.c_um4) == pytest.approx((1.6, 0.0075, 2e-4), rel=1e-9)
    with pytest.raises(ValueError, match="terms"):
        fit_cauchy(m, terms=4)
    with pytest.raises(ValueError, match="range_nm"):
        fit_cauchy(m, range_nm=(700, 400))


def test18_make_ior_accepts_every_form():
    assert make_ior(1.33) == ConstantIOR(1.33)
    assert make_ior(2) == ConstantIOR(2.0)
    assert make_ior(np.float32(1.5)).kind == "constant"
    m = CauchyIOR(1.5, 0.004)
    assert make_ior(m) is m
    assert make_ior({"model": "constant", "n": 1.2}) == ConstantIOR(1.2)
    assert make_ior({"model": "Cauchy", "a": 1.5, "b_um2": 0.004}) == CauchyIOR(1.5, 0.004)
    assert make_ior({"model": "cauchy", "a": 1.5, "b_um2": 0.004, "c_um4": 1e-4}) == CauchyIOR(1.5, 0.004, 1e-4)
    s = make_ior({"model": "sellmeier", "b": list(BK7_B), "c_um2": list(BK7_C)})
    assert s == SellmeierIOR(BK7_B, BK7_C)
    assert make_ior("bk7") == s
    assert make_ior({"model": "abbe", "nd": 1.5, "vd": 50}) == cauchy_from_abbe(1.5, 50)


@pytest.mark.parametrize(
    "spec, words",
    [
        ({"a": 1.5}, ["'model'"]),
        ({"model": "drude"}, ["'drude'"]),
        ({"model": "cauchy", "a": 1.5}, ["missing", "'b_um2'"]),
        ({"model": "cauchy", "a": 1.5, "b": 0.004}, ["'b'", "b_um2"]),
        ({"model": "cauchy", "a": 1.5, "b_um2": 0.004, "colour": 1}, ["'colour'"]),
        ({"model": "cauchy", "a": "1.5", "b_um2": 0.004}, ["a", "'1.5'"]),
        ({"model": "cauchy", "a": True, "b_um2": 0.004}, ["a"]),
        ({"model": "sellmeier", "b": [1.0, 2.0], "c_um2": [0.1]}, ["same length"]),
        ({"model": "sellmeier", "b": 1.0, "c_um2": [0.1]}, ["b"]),
        ({"model": "abbe", "nd": 1.5}, ["'vd'"]),
        ({"model": "constant", "n": -1.0}, ["n", "-1.0"]),
        (None, ["None"]),
        (True, ["True"]),
        ([1.5], ["[1.5]"]),
        ("unobtainium", ["unobtainium"]),
    ],
)
def test19_make_ior_errors_name_the_problem(spec, words):
    with pytest.raises(ValueError) as info:
        make_ior(spec)
    for w in words:
        assert w in str(info.value)


def test20_n_cauchy_matches_class():
    w = np.array([420.0, 550.0, 680.0])
    np.testing.assert_array_equal(n_cauchy(w, 1.5, 0.004, 1e-4), CauchyIOR(1.5, 0.004, 1e-4).n(w))
