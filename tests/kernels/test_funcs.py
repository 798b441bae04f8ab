"""Each physics @wp.func, launched through a probe kernel, against its numpy twin and against
closed forms (Snell's law eq. (10), Fresnel, catalogue indices, analytic intersections)."""

import numpy as np
import pytest

from spectral.device.runtime import wp
from kernels import probes
from spectral.physics import optics
from spectral.physics.dispersion import FRAUNHOFER_NM
from spectral.physics.dispersion import SellmeierIOR
from spectral.physics.ior_spec import make_ior
from spectral.physics.spectrum import sample_visible_wavelengths

DEV = "cpu"


def _arr(x, dtype):
    return wp.array(np.asarray(x, np.float32), dtype=dtype, device=DEV)


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _refract_kernel(d, n, eta):
    N = len(d)
    ok = wp.zeros(N, dtype=int, device=DEV)
    t = wp.zeros(N, dtype=wp.vec3, device=DEV)
    wp.launch(probes.probe_refract, N, inputs=[_arr(d, wp.vec3), _arr(n, wp.vec3),
                                               _arr(eta, float), ok, t], device=DEV)
    return ok.numpy().astype(bool), t.numpy().astype(float)


@pytest.mark.parametrize("n1,n2", [(1.0, 1.33), (1.0, 1.52), (1.0, 1.65), (1.52, 1.0),
                                   (1.33, 1.65)])
def test_refract_obeys_snell_eq10(n1, n2):
    theta = np.radians(np.arange(0, 90, 1.0))
    d = np.stack([np.sin(theta), -np.cos(theta), np.zeros_like(theta)], axis=1)
    n = np.tile([0.0, 1.0, 0.0], (len(theta), 1))
    ok, t = _refract_kernel(d, n, np.full(len(theta), n2 / n1))
    sin_t = np.hypot(t[:, 0], t[:, 2])
    expect_ok = n1 * np.sin(theta) / n2 < 1.0
    np.testing.assert_array_equal(ok, expect_ok)
    np.testing.assert_allclose(n1 * np.sin(theta[ok]), n2 * sin_t[ok], atol=3e-6)
    assert np.all(t[ok, 1] < 0)  # transmitted into the far side
    # TIR gives the mirror direction, never NaN
    assert np.all(np.isfinite(t))
    np.testing.assert_allclose(t[~ok], optics.reflect(d[~ok], n[~ok]), atol=1e-6)


def test_refract_matches_numpy_twin_random():
    rng = np.random.default_rng(1)
    d = _unit(rng.normal(size=(500, 3)))
    n = _unit(rng.normal(size=(500, 3)))
    n = np.where((np.sum(d * n, axis=1) > 0)[:, None], -n, n)
    eta = rng.uniform(1 / 2.5, 2.5, 500)
    ok, t = _refract_kernel(d, n, eta)
    ok_ref, t_ref = optics.refract(d, n, eta)
    np.testing.assert_array_equal(ok, ok_ref)
    np.testing.assert_allclose(t[ok], t_ref[ok], atol=2e-5)


def test_fresnel_matches_closed_forms():
    cos_i = np.linspace(0.0, 1.0, 101)
    for eta in (1.33, 1.5, 1 / 1.5):
        N = len(cos_i)
        rd = wp.zeros(N, dtype=float, device=DEV)
        rc = wp.zeros(N, dtype=float, device=DEV)
        wp.launch(probes.probe_fresnel, N, inputs=[_arr(cos_i, float), _arr(np.full(N, eta), float),
                                                   _arr(np.full(N, 3.0), float), rd, rc], device=DEV)
        np.testing.assert_allclose(rd.numpy(), optics.fresnel_dielectric(cos_i, eta), atol=1e-5)
        np.testing.assert_allclose(rc.numpy(), optics.fresnel_conductor(cos_i, eta + 3.0j),
                                   atol=1e-5)
    # normal incidence: ((n1 - n2)/(n1 + n2))²
    rd = wp.zeros(1, dtype=float, device=DEV)
    rc = wp.zeros(1, dtype=float, device=DEV)
    wp.launch(probes.probe_fresnel, 1, inputs=[_arr([1.0], float), _arr([1.5], float),
                                               _arr([0.0], float), rd, rc], device=DEV)
    assert rd.numpy()[0] == pytest.approx((0.5 / 2.5) ** 2, abs=1e-7)


@pytest.mark.parametrize("glass", ["N-BK7", "N-SF11", "water", "glass", "fused silica",
                                   {"model": "cauchy", "a": 1.5046, "b_um2": 0.0042}])
def test_ior_kernel_matches_models(glass):
    model = make_ior(glass)
    p = model.params()
    lam = np.linspace(380, 780, 41)
    out = wp.zeros(len(lam), dtype=float, device=DEV)
    wp.launch(probes.probe_ior, len(lam), inputs=[int(p[0]), *_ior_vectors(p),
                                                  _arr(lam, float), out], device=DEV)
    np.testing.assert_allclose(out.numpy(), model.n(lam), atol=2e-6)


def _ior_vectors(p):
    """params() (code, B1..B6, C1..C6) as the kernel's a, b, c, e vectors."""
    return (wp.vec3(*p[1:4]), wp.vec3(*p[7:10]), wp.vec3(*p[4:7]), wp.vec3(*p[10:13]))


def test_ior_kernel_bk7_d_line():
    p = make_ior("N-BK7").params()
    out = wp.zeros(1, dtype=float, device=DEV)
    wp.launch(probes.probe_ior, 1, inputs=[int(p[0]), *_ior_vectors(p),
                                           _arr([FRAUNHOFER_NM["d"]], float), out], device=DEV)
    assert out.numpy()[0] == pytest.approx(1.5168, abs=1e-4)


def test_wavelength_sampling_matches_numpy_twin():
    u = np.linspace(0.0, 0.999, 200)
    lam = wp.zeros(len(u), dtype=wp.vec4, device=DEV)
    pdf = wp.zeros(len(u), dtype=wp.vec4, device=DEV)
    wp.launch(probes.probe_wavelengths, len(u), inputs=[_arr(u, float), lam, pdf], device=DEV)
    ref_l, ref_p = zip(*(sample_visible_wavelengths(x, 4) for x in u))
    np.testing.assert_allclose(lam.numpy(), np.array(ref_l), atol=2e-3)
    np.testing.assert_allclose(pdf.numpy(), np.array(ref_p), rtol=1e-4)
    assert np.all((lam.numpy() >= 360) & (lam.numpy() <= 830))


def test_reflection_model_eq1_eq2():
    rng = np.random.default_rng(3)
    n = _unit(rng.normal(size=(300, 3)))
    l = _unit(rng.normal(size=(300, 3)))
    v = _unit(rng.normal(size=(300, 3)))
    out = wp.zeros(300, dtype=wp.vec2, device=DEV)
    kd, ks, p = 0.7, 0.3, 20.0
    wp.launch(probes.probe_reflection_model, 300, inputs=[_arr(n, wp.vec3), _arr(l, wp.vec3),
                                                          _arr(v, wp.vec3), kd, ks, p, out],
              device=DEV)
    cos_t = np.sum(n * l, axis=1)
    r = 2 * cos_t[:, None] * n - l
    cos_a = np.clip(np.sum(r * v, axis=1), 0, 1)
    diff = kd * np.maximum(cos_t, 0)                       # eq. (2)
    spec = np.where(cos_t > 0, ks * cos_a ** p, 0.0)        # eq. (1)
    np.testing.assert_allclose(out.numpy()[:, 0], diff, atol=1e-6)
    np.testing.assert_allclose(out.numpy()[:, 1], spec, atol=1e-5)


def _hits(kind, params, extra, o, d):
    N = len(o)
    t = wp.zeros(N, dtype=float, device=DEV)
    nn = wp.zeros(N, dtype=wp.vec3, device=DEV)
    wp.launch(probes.probe_hits, N, inputs=[kind, wp.vec3(*params), extra, _arr(o, wp.vec3),
                                            _arr(d, wp.vec3), t, nn], device=DEV)
    return t.numpy(), nn.numpy()


def test_sphere_hits_from_outside_and_inside():
    rng = np.random.default_rng(5)
    o = _unit(rng.normal(size=(200, 3))) * 3.0
    target = rng.uniform(-0.5, 0.5, size=(200, 3))
    d = _unit(target - o)
    t, n = _hits(0, (1.0, 0, 0), 0.0, o, d)
    p = o + t[:, None] * d
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 1.0, atol=2e-5)
    np.testing.assert_allclose(n, p, atol=2e-5)     # outward unit normal
    assert np.all(np.sum(n * d, axis=1) < 0)
    # from the centre every ray exits at t = r with an outward normal
    t, n = _hits(0, (1.0, 0, 0), 0.0, np.zeros((50, 3)), _unit(rng.normal(size=(50, 3))))
    np.testing.assert_allclose(t, 1.0, atol=1e-6)


def test_prism_hits_faces_and_normals():
    side, height, length = 1.0, np.sqrt(3) / 2, 2.0
    # horizontal rays at y = 0.3 from the left hit the left face x = -(side/2)(1 - y/H)
    y = np.linspace(0.05, 0.8, 10)
    o = np.stack([np.full(10, -3.0), y, np.zeros(10)], axis=1)
    d = np.tile([1.0, 0, 0], (10, 1))
    t, n = _hits(1, (side, height, length), 0.0, o, d)
    x_face = -(side / 2) * (1 - y / height)
    np.testing.assert_allclose(o[:, 0] + t, x_face, atol=1e-5)
    np.testing.assert_allclose(n, np.tile(_unit([-height, side / 2, 0]), (10, 1)), atol=1e-5)
    # a ray from inside exits through the base
    t, n = _hits(1, (side, height, length), 0.0, np.array([[0.0, 0.2, 0.0]]),
                 np.array([[0.0, -1.0, 0.0]]))
    assert t[0] == pytest.approx(0.2, abs=1e-6) and n[0] == pytest.approx([0, -1, 0])
    # misses above the apex
    t, _ = _hits(1, (side, height, length), 0.0, np.array([[-3.0, 0.9, 0.0]]),
                 np.array([[1.0, 0, 0]]))
    assert t[0] < 0


def test_lens_axial_thickness_and_sag():
    r1, r2, thick, h = 0.5, -0.8, 0.1, 0.2
    # On axis: front vertex at -T/2, and from inside the back vertex at +T/2.
    t, n = _hits(2, (r1, r2, thick), h, np.array([[0, 0, -1.0]]), np.array([[0, 0, 1.0]]))
    assert t[0] == pytest.approx(1.0 - thick / 2, abs=1e-6) and n[0] == pytest.approx([0, 0, -1])
    t, n = _hits(2, (r1, r2, thick), h, np.zeros((1, 3)), np.array([[0, 0, 1.0]]))
    assert t[0] == pytest.approx(thick / 2, abs=1e-6) and n[0] == pytest.approx([0, 0, 1])
    # at height y the front face is at z = -T/2 + sag(R1, y)
    y = np.linspace(0.0, 0.19, 8)
    o = np.stack([np.zeros(8), y, np.full(8, -1.0)], axis=1)
    t, n = _hits(2, (r1, r2, thick), h, o, np.tile([0, 0, 1.0], (8, 1)))
    sag = r1 - np.sqrt(r1 ** 2 - y ** 2)
    np.testing.assert_allclose(-1.0 + t, -thick / 2 + sag, atol=2e-6)
    # outside the semi-diameter the ray misses (a lens, not a sphere)
    t, _ = _hits(2, (r1, r2, thick), h, np.array([[0, 0.25, -1.0]]), np.array([[0, 0, 1.0]]))
    assert t[0] < 0
    # a flat (R = 0 stands for infinity) back face
    t, n = _hits(2, (r1, 0.0, thick), h, np.array([[0.0, 0.1, 0.0]]), np.array([[0, 0, 1.0]]))
    assert t[0] == pytest.approx(thick / 2, abs=1e-6) and n[0] == pytest.approx([0, 0, 1])


def test_small_distant_sphere_hits_are_precise():
    """A 1 cm sphere seen from 2 m: b² − c cancels in float32 and would snap the hits to
    rings of the impact parameter; the geometric discriminant keeps them on the surface."""
    r = 0.01
    b = np.linspace(0.0, 0.98, 99) * r
    o = np.stack([b, np.zeros_like(b), np.full_like(b, 2.0)], axis=1)
    d = np.tile([0.0, 0.0, -1.0], (len(b), 1))
    t, n = _hits(0, (r, 0, 0), 0.0, o, d)
    z_hit = 2.0 - t
    np.testing.assert_allclose(z_hit, np.sqrt(r * r - b * b), atol=2e-6)
    np.testing.assert_allclose(n[:, 2], np.sqrt(r * r - b * b) / r, atol=5e-4)


def test_ior_kernel_takes_a_four_term_sellmeier_water():
    """Daimon and Masumura (2007), water at 20 °C, four terms: the kernel's n(λ) equals the
    numpy formula with every term."""
    b = (5.684027565e-1, 1.726177391e-1, 2.086189578e-2, 1.130748688e-1)
    c = (5.101829712e-3, 1.821153936e-2, 2.620722293e-2, 1.069792721e1)
    model = SellmeierIOR(b, c)
    lam = np.linspace(400, 750, 15)
    out = wp.zeros(len(lam), dtype=float, device=DEV)
    p = model.params()
    wp.launch(probes.probe_ior, len(lam), inputs=[int(p[0]), *_ior_vectors(p),
                                                  _arr(lam, float), out], device=DEV)
    l2 = (lam * 1e-3) ** 2
    want = np.sqrt(1 + sum(bi * l2 / (l2 - ci) for bi, ci in zip(b, c)))
    np.testing.assert_allclose(out.numpy(), want, atol=2e-6)
    assert 1.33 < float(model.n(589.3)) < 1.334
