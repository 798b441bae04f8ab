"""Spectra on the project's grid (360–830 nm, 1 nm) and the sampling of wavelengths.

A spectrum is a row of a table uploaded by the host; row −1 stands for the constant 1.
Wavelengths follow the eye's sensitivity: p(λ) ∝ 1/cosh²(0.0072(λ − 538)) on [360, 830]
(Radziszewski et al. 2009, as pbrt-v4's SampleVisibleWavelengths), hero wavelength plus
companions evenly rotated in the sampling domain (Wilkie et al. 2014).
"""

import warp as wp

from kernels.codes import N_HERO

LAMBDA_MIN = wp.constant(360.0)
LAMBDA_MAX = wp.constant(830.0)
N_LAMBDA = wp.constant(471)


@wp.struct
class Wavelengths:
    """The wavelengths one camera sample or photon carries: the hero first, then the
    companions; their sampling densities; and whether the companions were dropped."""

    lam: wp.vec4         # nm
    pdf: wp.vec4         # per nm, of each wavelength as it was drawn
    terminated: int      # 1 after a dispersive refraction: only the hero carries weight


@wp.func
def spectrum_at(table: wp.array2d(dtype=float), row: int, lam: float) -> float:
    """Linear interpolation of row ``row`` at λ nm; row < 0 is the constant 1."""
    if row < 0:
        return 1.0
    x = wp.clamp(lam - LAMBDA_MIN, 0.0, float(N_LAMBDA - 1) - 1.0e-3)
    i = int(wp.floor(x))
    f = x - float(i)
    return table[row, i] * (1.0 - f) + table[row, i + 1] * f


@wp.func
def spectrum4(table: wp.array2d(dtype=float), row: int, lam: wp.vec4) -> wp.vec4:
    return wp.vec4(spectrum_at(table, row, lam[0]), spectrum_at(table, row, lam[1]),
                   spectrum_at(table, row, lam[2]), spectrum_at(table, row, lam[3]))


@wp.func
def cmf_at(cmf: wp.array(dtype=wp.vec3), lam: float) -> wp.vec3:
    x = wp.clamp(lam - LAMBDA_MIN, 0.0, float(N_LAMBDA - 1) - 1.0e-3)
    i = int(wp.floor(x))
    f = x - float(i)
    return cmf[i] * (1.0 - f) + cmf[i + 1] * f


@wp.func
def visible_sample(u: float):
    """Inverse CDF of p(λ) = 0.0039398042 / cosh²(0.0072(λ − 538)) on [360, 830] (the
    normalisation: Z = tanh(2.1024) + tanh(1.2816)), and the density there: (λ, p(λ)). With
    x = tanh(0.0072(λ − 538)) the density 0.0039398042/cosh² is 0.0039398042·(1 − x)(1 + x):
    no cosh to call (as (1 − x)(1 + x), not 1 − x², it keeps its digits at the range's ends)."""
    x = 0.85691062 - 1.82750197 * u
    lam = 538.0 - 138.888889 * 0.5 * wp.log((1.0 + x) / (1.0 - x))  # atanh(x)
    return lam, 0.0039398042 * ((1.0 - x) * (1.0 + x))


@wp.func
def companion_u(u: float, i: int) -> float:
    """Wavelength i's number: the hero's u rotated by i/N_HERO (mod 1), so the four are
    evenly spread over the sampling domain (Wilkie et al. 2014)."""
    ui = u + float(i) * (1.0 / float(N_HERO))
    if ui >= 1.0:
        ui -= 1.0
    return ui


@wp.func
def make_wavelengths(lam: wp.vec4, pdf: wp.vec4) -> Wavelengths:
    """Wavelengths as drawn (none terminated)."""
    wl = Wavelengths()
    wl.lam = lam
    wl.pdf = pdf
    wl.terminated = 0
    return wl


@wp.func
def sample_visible(u: float) -> Wavelengths:
    """A camera sample's wavelengths, drawn from :func:`visible_sample`: the hero from u, the
    companions from u + i/4 (mod 1) in the sampling domain."""
    lam = wp.vec4(0.0)
    pdf = wp.vec4(0.0)
    for i in range(N_HERO):
        l, p = visible_sample(companion_u(u, i))
        lam[i] = l
        pdf[i] = p
    return make_wavelengths(lam, pdf)


@wp.func
def single_wavelength(lam_nm: float) -> Wavelengths:
    """One wavelength in every slot (the optics bench's rays): n(λ) is the same in all four,
    so no interface is dispersive for it and nothing is ever terminated."""
    return make_wavelengths(wp.vec4(lam_nm), wp.vec4(1.0))


@wp.func
def with_terminated(wl: Wavelengths, terminated: int) -> Wavelengths:
    """``wl`` with the companions' state set (a Whitted branch keeps its own)."""
    out = make_wavelengths(wl.lam, wl.pdf)
    out.terminated = terminated
    return out


@wp.func
def carried_unit(wl: Wavelengths) -> wp.vec4:
    """1 for each wavelength still carried: all four, or the hero alone once terminated."""
    if wl.terminated != 0:
        return wp.vec4(1.0, 0.0, 0.0, 0.0)
    return wp.vec4(1.0)


@wp.func
def terminate_secondary(w: wp.vec4) -> wp.vec4:
    """Drop the companions, the hero keeps N_HERO times its weight (pbrt-v4's
    TerminateSecondary, with the 1/N of the estimate folded into the weight)."""
    return wp.vec4(float(N_HERO) * w[0], 0.0, 0.0, 0.0)


@wp.func
def radiance_to_xyz(cmf: wp.array(dtype=wp.vec3), wl: Wavelengths, L: wp.vec4,
                    cmf_norm: float) -> wp.vec3:
    """Monte Carlo estimate of ∫ L(λ)·cmf(λ) dλ / ∫ȳ from the four wavelengths."""
    xyz = wp.vec3(0.0)
    for i in range(N_HERO):
        if L[i] != 0.0:
            p = wl.pdf[i]
            if p > 0.0:
                xyz += cmf_at(cmf, wl.lam[i]) * (L[i] / (p * float(N_HERO)))
    return xyz / cmf_norm
