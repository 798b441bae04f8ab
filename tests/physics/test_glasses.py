"""Tests of spectral.physics.glasses against catalogue values and the source text's indices."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spectral.physics.abbe import abbe_number
from spectral.physics.dispersion import FRAUNHOFER_NM, PARAMS_LENGTH
from spectral.physics.glasses import GLASSES, Glass, UnknownGlassError, describe, glass, glass_names

D = FRAUNHOFER_NM["d"]


@pytest.mark.parametrize(
    "name, n_d, tol",
    [("N-BK7", 1.5168, 1e-4), ("N-SF11", 1.78472, 2e-4), ("F2", 1.62004, 2e-4)],
)
def test01_schott_catalogue_n_d(name, n_d, tol):
    assert float(glass(name).n(D)) == pytest.approx(n_d, abs=tol)


@pytest.mark.parametrize("name, v_d, tol", [("N-BK7", 64.17, 0.1), ("F2", 36.37, 0.2), ("N-SF11", 25.68, 0.2)])
def test02_schott_catalogue_abbe(name, v_d, tol):
    assert abbe_number(glass(name)) == pytest.approx(v_d, abs=tol)


def test03_fused_silica_malitson():
    assert float(glass("fused silica").n(587.6)) == pytest.approx(1.4585, abs=2e-4)


def test04_water_and_diamond_at_sodium_d():
    assert float(glass("water").n(589.3)) == pytest.approx(1.333, abs=1e-3)
    assert float(glass("diamond").n(589.3)) == pytest.approx(2.417, abs=3e-3)


def test05_water_refit_matches_published_four_term_formula():
    # Daimon & Masumura (2007), 20 °C, as published (4 terms, C in µm²).
    b = (5.684027565e-1, 1.726177391e-1, 2.086189578e-2, 1.130748688e-1)
    c = (5.101829712e-3, 1.821153936e-2, 2.620722293e-2, 1.069792721e1)
    w = np.linspace(*GLASSES["water"].valid_range_nm, 941)
    lam2 = (w / 1000.0) ** 2
    published = np.sqrt(1 + sum(bi * lam2 / (lam2 - ci) for bi, ci in zip(b, c)))
    assert np.max(np.abs(glass("water").n(w) - published)) < 1e-7


def test06_source_text_glass_endpoints():
    g = glass("glass")
    assert abs(float(g.n(400.0)) - 1.53) < 1e-9
    assert abs(float(g.n(700.0)) - 1.51) < 1e-9
    assert g.kind == "cauchy" and g.c_um4 == 0.0
    w = np.linspace(400.0, 700.0, 31)
    assert np.all(np.diff(g.n(w)) < 0.0)  # normal dispersion: violet bends more


@pytest.mark.parametrize(
    "name, n", [("vacuum", 1.0), ("air", 1.00029), ("light crown", 1.52), ("heavy crown", 1.65)]
)
def test07_source_text_constants(name, n):
    m = glass(name)
    assert m.kind == "constant" and not m.is_dispersive
    np.testing.assert_array_equal(m.n([400.0, 550.0, 700.0]), [n, n, n])


@pytest.mark.parametrize(
    "alias, canonical",
    [
        ("N-BK7", "N-BK7"), ("nbk7", "N-BK7"), ("bk7", "N-BK7"), ("n_bk7", "N-BK7"), (" N BK7 ", "N-BK7"),
        ("BK-7", "N-BK7"), ("dense flint", "N-SF11"), ("Dense_Flint", "N-SF11"), ("sf11", "N-SF11"),
        ("crown", "light crown"), ("Light-Crown", "light crown"), ("lightcrown", "light crown"),
        ("HEAVY CROWN", "heavy crown"), ("Fused-Silica", "fused silica"), ("f2", "F2"), ("Water", "water"),
    ],
)
def test08_names_are_forgiving(alias, canonical):
    assert glass(alias) is GLASSES[canonical].model


def test09_unknown_glass_lists_close_matches():
    with pytest.raises(UnknownGlassError) as info:
        glass("bk8")
    assert isinstance(info.value, ValueError) and isinstance(info.value, KeyError)
    assert "'bk8'" in str(info.value) and "N-BK7" in str(info.value)
    with pytest.raises(ValueError):
        glass(1.5)


def test10_catalogue_entries_are_complete():
    required = {"vacuum", "air", "water", "light crown", "heavy crown", "glass", "N-BK7", "N-SF11",
                "F2", "fused silica", "diamond"}
    assert required <= set(glass_names())
    assert list(glass_names()) == list(GLASSES)
    for name, g in GLASSES.items():
        assert isinstance(g, Glass) and g.name == name
        assert isinstance(g.source, str) and g.source
        lo, hi = g.valid_range_nm
        assert 0.0 <= lo < hi
        # Every entry evaluates to a finite index >= 1 over its range within the visible.
        w = np.linspace(max(lo, 380.0), min(hi, 780.0), 50)
        n = g.model.n(w)
        assert np.all(np.isfinite(n)) and np.all(n >= 1.0)
        p = g.model.params()
        assert len(p) == PARAMS_LENGTH and all(math.isfinite(v) for v in p)


def test11_sellmeier_glasses_are_normally_dispersive():
    w = np.linspace(400.0, 640.0, 25)
    for name in ("water", "N-BK7", "N-SF11", "F2", "fused silica", "diamond"):
        assert np.all(np.diff(glass(name).n(w)) < 0.0), name


def test12_describe():
    line = describe("bk7")
    assert "\n" not in line
    assert line.startswith("N-BK7") and "n_d = 1.51680" in line and "V_d = 64.17" in line
    assert "V_d = inf" in describe("air")
    for name in glass_names():
        assert describe(name).startswith(name)
    with pytest.raises(UnknownGlassError):
        describe("nope")
