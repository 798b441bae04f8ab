"""The smooth BSDF of path tracing (kernels.bsdf) against closed forms: the normalised
Phong lobe's albedo at normal incidence is Ks, Lambert's is π·Kd·C, no lobe creates
energy at any incidence, f is reciprocal, the sampling density integrates to one and the
samples follow it."""

import numpy as np
import pytest

from kernels import probes
from kernels import structs as K
from spectral.device.runtime import wp

DEV = "cpu"
N = 200_000
C = (0.9, 0.6, 0.3, 1.0)


def _material(kd=0.0, ks=0.0, p=20.0, retro=0.0, retro_p=10.0):
    m = K.MaterialK()
    m.kd, m.ks, m.p, m.retro, m.retro_p = kd, ks, p, retro, retro_p
    return m


def _run(m, wo, wi_in=None, n=N, seed=1):
    rng = np.random.default_rng(seed)
    u = rng.random((n, 3)).astype(np.float32)
    if wi_in is None:
        wi_in = np.tile([0.0, 0.0, 1.0], (n, 1))
    arrs = [wp.array(u, dtype=wp.vec3, device=DEV),
            wp.array(np.asarray(wi_in, np.float32), dtype=wp.vec3, device=DEV)]
    wi = wp.zeros(n, dtype=wp.vec3, device=DEV)
    weight = wp.zeros(n, dtype=wp.vec4, device=DEV)
    f = wp.zeros(n, dtype=wp.vec4, device=DEV)
    pdf = wp.zeros(n, dtype=float, device=DEV)
    wp.launch(probes.probe_smooth, n, inputs=[m, wp.vec4(*C), wp.vec3(0.0, 0.0, 1.0),
                                              wp.vec3(*wo), *arrs, wi, weight, f, pdf],
              device=DEV)
    return wi.numpy(), weight.numpy().astype(float), f.numpy().astype(float), \
        pdf.numpy().astype(float)


def _wo(theta_deg):
    t = np.radians(theta_deg)
    return (float(np.sin(t)), 0.0, float(np.cos(t)))


def _hemisphere_grid(n=400):
    """Midpoint quadrature over the upper hemisphere: directions and solid angles."""
    th = (np.arange(n) + 0.5) * (np.pi / 2) / n
    ph = (np.arange(2 * n) + 0.5) * (2 * np.pi) / (2 * n)
    T, P = np.meshgrid(th, ph, indexing="ij")
    d = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1).reshape(-1, 3)
    dw = (np.sin(T) * (np.pi / 2 / n) * (2 * np.pi / (2 * n))).reshape(-1)
    return d, dw


@pytest.mark.parametrize("p", [1.0, 20.0, 200.0])
def test_phong_albedo_at_normal_incidence_is_ks(p):
    """∫ Ks·(p+2)/(2π)·cos^p α·cos θ dω = Ks when the lobe's axis is the normal."""
    _, w, _, _ = _run(_material(ks=0.7, p=p), _wo(0.0))
    assert w[:, 0].mean() == pytest.approx(0.7, rel=0.01)


def test_lambert_albedo_is_pi_kd_c():
    kd = 0.8 / np.pi
    _, w, _, _ = _run(_material(kd=kd), _wo(35.0))
    assert w.mean(axis=0) == pytest.approx(np.pi * kd * np.array(C), rel=0.005)


@pytest.mark.parametrize("theta", [0.0, 30.0, 60.0, 85.0])
@pytest.mark.parametrize("lobes", [dict(kd=0.5 / np.pi, ks=0.5, p=8.0),
                                   dict(kd=0.3 / np.pi, ks=0.4, retro=0.3, retro_p=5.0)])
def test_no_energy_is_created(theta, lobes):
    """π·Kd + Ks + Kretro ≤ 1: the albedo stays ≤ 1 at every incidence (the Phong lobe loses
    what falls below the horizon)."""
    m = _material(**lobes)
    _, w, _, _ = _run(m, _wo(theta))
    albedo = w[:, 3].mean()          # C = 1 at the fourth wavelength
    bound = np.pi * m.kd + m.ks + m.retro
    assert 0.0 < albedo <= bound * 1.005


def test_quadrature_albedo_matches_the_sampler():
    """The sampler's estimate f·cos/pdf against a quadrature of f·cos over the hemisphere:
    a wrong pdf (or a lobe sampled by the wrong density) shows here."""
    m = _material(kd=0.3 / np.pi, ks=0.5, p=12.0, retro=0.2, retro_p=4.0)
    wo = _wo(50.0)
    d, dw = _hemisphere_grid()
    _, _, f, pdf = _run(m, wo, wi_in=d, n=len(d))
    albedo_q = (f[:, 3] * d[:, 2] * dw).sum()
    _, w, _, _ = _run(m, wo)
    assert w[:, 3].mean() == pytest.approx(albedo_q, rel=0.01)
    # the density integrates to one less what its lobes put below the horizon
    total = (pdf * dw).sum()
    assert 0.9 < total <= 1.0 + 1e-3


def test_density_integrates_to_one_when_the_lobes_stay_up():
    m = _material(kd=0.2 / np.pi, ks=0.6, p=50.0)
    d, dw = _hemisphere_grid()
    _, _, _, pdf = _run(m, _wo(0.0), wi_in=d, n=len(d))
    assert (pdf * dw).sum() == pytest.approx(1.0, abs=2e-3)


def test_samples_follow_the_density():
    """Histogram of cos θ of the samples against the density's own marginal."""
    m = _material(kd=0.25 / np.pi, ks=0.5, p=15.0)
    wo = _wo(40.0)
    wi, _, _, _ = _run(m, wo)
    up = wi[:, 2] > 0
    d, dw = _hemisphere_grid()
    _, _, _, pdf = _run(m, wo, wi_in=d, n=len(d))
    edges = np.linspace(0.0, 1.0, 11)
    hist = np.histogram(wi[up, 2], edges)[0] / len(wi)
    expect = np.array([(pdf * dw)[(d[:, 2] >= a) & (d[:, 2] < b)].sum()
                       for a, b in zip(edges[:-1], edges[1:])])
    assert hist == pytest.approx(expect, abs=3e-3)


def test_f_is_reciprocal():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(64, 3))
    b = rng.normal(size=(64, 3))
    a[:, 2], b[:, 2] = np.abs(a[:, 2]), np.abs(b[:, 2])
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    m = _material(kd=0.2, ks=0.5, p=10.0, retro=0.2, retro_p=3.0)
    fab = np.array([_run(m, tuple(b[i]), wi_in=a[i:i + 1], n=1)[2][0] for i in range(64)])
    fba = np.array([_run(m, tuple(a[i]), wi_in=b[i:i + 1], n=1)[2][0] for i in range(64)])
    assert fab == pytest.approx(fba, rel=1e-4, abs=1e-7)
