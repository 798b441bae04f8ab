"""The gamut mapping at constant perceptual hue, against the spectral locus.

References are colour-science's: the CIE 1931 2° colour-matching functions give the locus,
its Oklab (Ottosson 2020) the hue a colour is seen with. The gamut is the project's sRGB
(its matrix is tested against colour-science's in test_colour.py; the two whites differ by
4e-4, which a round trip through both would amplify near the violet end).
"""

from __future__ import annotations

import colour
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from spectral.physics import display as disp
from spectral.physics.colour import linear_srgb_to_xyz as to_xyz
from spectral.physics.colour import xyz_to_linear_srgb as to_rgb

CMFS = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]


def locus(lams, y: float) -> np.ndarray:
    """Monochromatic XYZ of luminance ``y`` at each wavelength."""
    xyz = np.stack([CMFS[float(lam)] for lam in lams])
    return xyz * (y / xyz[:, 1:2])


def oklab_hue_deg(xyz) -> np.ndarray:
    lab = colour.XYZ_to_Oklab(xyz)
    return np.degrees(np.arctan2(lab[..., 2], lab[..., 1]))


def hue_diff(a, b):
    return (np.asarray(a) - b + 180.0) % 360.0 - 180.0


@pytest.mark.parametrize("y", [0.05, 0.3, 0.7])
def test_spectral_colours_keep_their_oklab_hue_and_luminance(y):
    lams = np.arange(420.0, 681.0, 5.0)
    xyz = locus(lams, y)
    rgb = to_rgb(xyz)
    mapped, oog = disp.gamut_map(rgb)
    assert oog.all()                                 # the locus lies outside sRGB
    assert mapped.min() >= 0.0 and mapped.max() <= 1.0
    back = to_xyz(mapped)
    np.testing.assert_allclose(back[:, 1], xyz[:, 1], rtol=1e-9)
    # Oklab's matrix is scaled to the project's white (by < 2e-4): the hue to 0.1°
    assert np.abs(hue_diff(oklab_hue_deg(back), oklab_hue_deg(xyz))).max() < 0.1
    # as much chroma as sRGB allows: the colour sits on the gamut's boundary
    edge = np.minimum(mapped, 1.0 - mapped).min(axis=-1)
    assert edge.max() < 1e-6


def test_the_grey_mix_shifts_hue_where_the_oklch_mapping_does_not():
    xyz = locus([450.0, 650.0], 0.2)
    shift = {m: np.abs(hue_diff(oklab_hue_deg(to_xyz(disp.gamut_map(to_rgb(xyz), m)[0])),
                                oklab_hue_deg(xyz))).max() for m in ("oklch", "desaturate")}
    assert shift["desaturate"] > 5.0 and shift["oklch"] < 0.3


def test_in_gamut_colours_and_extremes_are_kept():
    rgb = np.random.default_rng(2).random((200, 3))
    mapped, oog = disp.gamut_map(rgb)
    np.testing.assert_array_equal(mapped, rgb)
    assert not oog.any()
    mapped, _ = disp.gamut_map(np.array([[2.0, 3.0, 0.5], [-0.5, -0.1, 0.2]]))
    np.testing.assert_array_equal(mapped, [[1.0, 1.0, 1.0], [0.0, 0.0, 0.0]])


rgb_arrays = hnp.arrays(np.float64, st.integers(1, 20).map(lambda n: (n, 3)),
                        elements=st.floats(-2.0, 6.0, allow_nan=False))


@settings(max_examples=150, deadline=None)
@given(rgb_arrays)
def test_any_colour_maps_into_gamut_keeping_y_and_hue(rgb):
    from spectral.physics.colour import linear_srgb_to_oklab, luminance_weights

    mapped, _ = disp.gamut_map(rgb)
    assert np.all(np.isfinite(mapped)) and mapped.min() >= 0.0 and mapped.max() <= 1.0
    w = luminance_weights()
    y_in, y_out = rgb @ w, mapped @ w
    ok = (y_in > 1e-3) & (y_in < 1.0 - 1e-3)
    np.testing.assert_allclose(y_out[ok], y_in[ok], atol=1e-9)
    lab_in, lab_out = linear_srgb_to_oklab(rgb), linear_srgb_to_oklab(mapped)
    c_in, c_out = np.hypot(*lab_in[:, 1:].T), np.hypot(*lab_out[:, 1:].T)
    keep = ok & (c_in > 1e-3) & (c_out > 1e-3) & (lab_in[:, 0] > 0)
    h_in = np.degrees(np.arctan2(lab_in[keep, 2], lab_in[keep, 1]))
    h_out = np.degrees(np.arctan2(lab_out[keep, 2], lab_out[keep, 1]))
    np.testing.assert_allclose(hue_diff(h_out, h_in), 0.0, atol=1e-5)
    assert np.all(c_out[keep] <= c_in[keep] * (1 + 1e-9) + 1e-12)


def test_auto_exposure_and_clipped_fraction():
    y = np.zeros((10, 10))
    y.flat[:50] = np.linspace(0.1, 10.0, 50)
    xyz = y[..., None] * np.array([0.95047, 1.0, 1.08883])   # grey: R = G = B = Y
    e = disp.auto_exposure(xyz)
    lit = y[y > 0] * 2.0 ** e
    assert np.percentile(lit, disp.AUTO_PERCENTILE) == pytest.approx(disp.AUTO_KEY, rel=0.01)
    assert disp.clipped_fraction(xyz, e) <= 0.01 * 0.5 + 1e-12
    assert disp.auto_exposure(np.zeros((3, 3, 3))) == 0.0
    assert disp.clipped_fraction(xyz, 0.0) == pytest.approx(np.mean(y > 1.001))


def test_auto_exposure_keeps_a_saturated_green_below_the_displays_edge():
    """A spectral green (the locus at 530 nm) reaches the edge of sRGB at a lower Y than
    grey: auto exposure keys on the brightest linear channel, so the green is exposed
    darker than a grey of the same luminance would be."""
    import colour

    xy = colour.XYZ_to_xy(colour.wavelength_to_XYZ(530.0))
    green = colour.xyY_to_XYZ([xy[0], xy[1], 1.0])
    grey = np.array([0.95047, 1.0, 1.08883])
    img_green = np.tile(green, (4, 4, 1))
    img_grey = np.tile(grey, (4, 4, 1))
    assert disp.auto_exposure(img_grey) == pytest.approx(np.log2(disp.AUTO_KEY), abs=0.01)
    assert disp.auto_exposure(img_green) < disp.auto_exposure(img_grey) - 0.3
