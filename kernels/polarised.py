"""The surface event's branches for polarised light: their Mueller matrices, and how a
Stokes vector (travelling with the light) or a measurement row (traced back from the camera)
passes through them.

Each branch's Mueller matrix has the event's scalar factor as its M₀₀ for unpolarised light
(:func:`kernels.interface.surface_event`): Kr·reflectance times a conductor's (or a perfect
mirror's) matrix, R·Kt → Kt times the dielectric reflection matrix, (1 − R)·Kt → Kt times the
transmission matrix; a polariser sheet passes Kt times an ideal linear polariser along its
axis, 1/2 of unpolarised light. Without the Fresnel split the glass changes no polarisation.
"""

import warp as wp

from kernels.codes import EVENT_TIR
from kernels.interface import SurfaceEvent
from kernels.polarisation import (frame_for, frame_rotation, mueller_polariser,
                                  mueller_reflection, mueller_transmission, perfect_mirror,
                                  s_direction)
from kernels.spectra import Wavelengths, spectrum_at
from kernels.structs import MaterialK, SceneK

BRANCH_MIRROR = wp.constant(0)
BRANCH_FRESNEL = wp.constant(1)
BRANCH_TRANS = wp.constant(2)


@wp.func
def identity44() -> wp.mat44:
    return wp.mat44(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
                    0.0, 0.0, 0.0, 1.0)


@wp.func
def mirror_mueller(sc: SceneK, m: MaterialK, ev: SurfaceEvent, i: int, lam: float) -> wp.mat44:
    w = m.kr * spectrum_at(sc.spectra, m.reflect, lam)
    if m.cond_n >= 0:
        n = spectrum_at(sc.spectra, m.cond_n, lam) / ev.n_i[i]
        k = spectrum_at(sc.spectra, m.cond_k, lam) / ev.n_i[i]
        return mueller_reflection(ev.cos_i, wp.vec2(n, k)) * w
    return perfect_mirror() * w


@wp.func
def branch_mueller(sc: SceneK, ev: SurfaceEvent, material: int, branch: int, i: int,
                   lam: float) -> wp.mat44:
    """The Mueller matrix of ``branch`` (BRANCH_*) of the event at wavelength slot i, in the
    branch's frames (see :func:`branch_frame`)."""
    m = sc.materials[material]
    if branch == BRANCH_MIRROR:
        if m.kr <= 0.0:
            return identity44() * 0.0
        return mirror_mueller(sc, m, ev, i, lam)
    eta = ev.n_t[i] / ev.n_i[i]
    fres = sc.fresnel_split != 0 and m.fresnel != 0
    if branch == BRANCH_FRESNEL:
        if not fres or m.kt <= 0.0 or m.polariser != 0:
            return identity44() * 0.0
        return mueller_reflection(ev.cos_i, wp.vec2(eta, 0.0)) * m.kt
    if m.kt <= 0.0:
        return identity44() * 0.0
    if m.polariser != 0:
        return mueller_polariser() * m.kt
    if ev.kind == EVENT_TIR:
        if fres:
            return identity44() * 0.0
        return mueller_reflection(ev.cos_i, wp.vec2(eta, 0.0)) * m.kt
    if fres:
        return mueller_transmission(ev.cos_i, eta) * m.kt
    return identity44() * m.kt


@wp.func
def branch_frame(sc: SceneK, ev: SurfaceEvent, material: int, branch: int, k: wp.vec3,
                 x_now: wp.vec3) -> wp.vec3:
    """The frame x in which the branch's matrix applies, for light along k arriving (or, for
    a polariser, crossing): the s direction, or a polariser's axis made ⟂ k."""
    m = sc.materials[material]
    if branch == BRANCH_TRANS and m.polariser != 0:
        return frame_for(k, m.pol_axis)
    return s_direction(k, ev.ng, x_now)


@wp.func
def stokes_through(sc: SceneK, ev: SurfaceEvent, material: int, branch: int, d_in: wp.vec3,
                   d_out: wp.vec3, S: wp.vec4, x: wp.vec3, i: int, lam: float):
    """Light along d_in with Stokes S in frame x leaves along d_out: (S', x')."""
    xb = branch_frame(sc, ev, material, branch, d_in, x)
    S_b = frame_rotation(x, xb, d_in) * S
    S_out = branch_mueller(sc, ev, material, branch, i, lam) * S_b
    return S_out, frame_for(d_out, xb)


@wp.func
def row_through(sc: SceneK, ev: SurfaceEvent, material: int, branch: int, d_cam: wp.vec3,
                d_next: wp.vec3, row: wp.vec4, x: wp.vec3, i: int, lam: float):
    """Backward: a measurement row (frame x, of the light travelling back along −d_cam
    towards the camera) through the branch whose ray continues along d_next; returns the row
    for the light arriving along −d_next, and its frame."""
    k_in = -d_next
    xb = branch_frame(sc, ev, material, branch, k_in, x)
    x_out = frame_for(-d_cam, xb)
    M = branch_mueller(sc, ev, material, branch, i, lam)
    R = frame_rotation(x_out, x, -d_cam)          # out frame → the row's frame
    r = wp.transpose(M) * (wp.transpose(R) * row)  # row·R·M as a column: Mᵀ·Rᵀ·rowᵀ
    return r, frame_for(k_in, xb)



@wp.func
def unpolarised_rows(w: wp.vec4) -> wp.mat44:
    """Four wavelengths' Stokes vectors (rows) of unpolarised light of intensities w."""
    return wp.mat44(w[0], 0.0, 0.0, 0.0, w[1], 0.0, 0.0, 0.0, w[2], 0.0, 0.0, 0.0,
                    w[3], 0.0, 0.0, 0.0)


@wp.func
def scale_rows(S: wp.mat44, f: wp.vec4) -> wp.mat44:
    """Row i times f[i] (an absorption per wavelength)."""
    return wp.diag(f) * S


@wp.func
def weights_of(S: wp.mat44) -> wp.vec4:
    """The first Stokes component (or a measurement row's weight for unpolarised light) of
    the four wavelengths' rows."""
    return wp.vec4(S[0, 0], S[1, 0], S[2, 0], S[3, 0])


@wp.func
def rows_through(sc: SceneK, ev: SurfaceEvent, material: int, branch: int, d_cam: wp.vec3,
                 d_next: wp.vec3, rows: wp.mat44, x: wp.vec3, wl: Wavelengths):
    """:func:`row_through` for the four wavelengths' rows."""
    out = wp.mat44(0.0)
    x_new = x
    for i in range(4):
        r = wp.vec4(rows[i, 0], rows[i, 1], rows[i, 2], rows[i, 3])
        r, x_new = row_through(sc, ev, material, branch, d_cam, d_next, r, x, i, wl.lam[i])
        for j in range(4):
            out[i, j] = r[j]
    return out, x_new
