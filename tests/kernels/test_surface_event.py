"""The one surface event against the closed forms, and every integrator against the event.

For a table of materials (opaque, mirror, glass with and without the Fresnel split, glass
with Kr, a conductor, frosted glass, a retroreflector, dispersive glass) at normal, oblique
and totally-internally-reflecting incidence:

- ``kernels.interface.surface_event`` gives the branch weights and directions of Snell's law
  eq. (10) and the exact Fresnel equations (``spectral.physics.optics``, numpy float64);
- ``spectral.trace_path`` reports the same weights and directions;
- the Whitted kernel carries the same weights: a camera ray whose reflected (or transmitted)
  branch escapes into a unit white sky sees exactly that branch's weight;
- the light tracer's choice among the branches is unbiased: over stratified random numbers
  its mean outgoing weight per branch is the event's weight.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kernels import codes as C
from kernels import probes
from spectral.device.pack import pack_scene
from spectral.device.runtime import wp
from spectral.optics_bench import trace_path
from spectral.physics.conductors import conductor_nk
from spectral.physics.optics import fresnel_conductor, fresnel_dielectric, reflect, refract
from spectral.physics.spectrum import WAVELENGTHS_NM
from spectral.render import render
from spectral.scene import load_scene

LAM = (450.0, 550.0, 600.0, 650.0)   # on the 1 nm grid: tables are read without interpolation

MATERIALS = {
    "opaque": {"kd": 0.2, "colour": 0.8},
    "mirror": {"kr": 0.9},
    "glass": {"kt": 1.0, "ior": 1.5},
    "glass-no-fresnel": {"kt": 0.8, "ior": 1.5, "fresnel": False},
    "glass+kr": {"kr": 0.3, "kt": 0.7, "ior": 1.5},
    "conductor": {"kr": 1.0, "conductor": "Au"},
    "frosted": {"kt": 1.0, "ior": 1.5, "frost": 0.3},
    "retro": {"kd": 0.1, "retro": 0.5},
    "dispersive": {"kt": 1.0, "ior": "N-BK7"},
}


def _scene(mat: dict) -> dict:
    return {"camera": {"eye": [0.0, 0.0, 5.0], "look_at": [0.0, 0.0, 0.0]},
            "materials": {"m": mat},
            "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1.0, "material": "m"}]}


def _ray(theta_deg: float, inside: bool):
    """A ray meeting the unit sphere at p = (0, 0, 1) at ``theta_deg`` from the normal, from
    outside (entering) or from inside (leaving)."""
    t = math.radians(theta_deg)
    p = np.array([0.0, 0.0, 1.0])
    if inside:
        d = np.array([math.sin(t), 0.0, math.cos(t)])
        return p - math.cos(t) * d, d     # the chord's midpoint: inside the sphere
    d = np.array([math.sin(t), 0.0, -math.cos(t)])
    return p - 2.0 * d, d


def _n(mat: dict, lam) -> np.ndarray:
    from spectral.physics.ior_spec import make_ior

    return np.asarray(make_ior(mat.get("ior", 1.0)).n(np.asarray(lam)), np.float64)


def _event(mat: dict, theta: float, inside: bool, lobes: int = 0):
    packed = pack_scene(load_scene(_scene(mat)), width=1, height=1)
    o, d = _ray(theta, inside)
    arr = lambda v, t: wp.array([v], dtype=t)  # noqa: E731
    out = wp.zeros(1, dtype=probes.SurfaceEvent)
    found = wp.zeros(1, dtype=int)
    media = (0, -1, -1, -1) if inside else (-1, -1, -1, -1)
    wp.launch(probes.probe_surface_event, 1, inputs=[
        packed.scene, arr(wp.vec3(*o), wp.vec3), arr(wp.vec3(*d), wp.vec3),
        arr(wp.vec4(*LAM), wp.vec4), arr(wp.vec4i(*media), wp.vec4i),
        arr(int(inside), int), lobes, out, found])
    assert found.numpy()[0] == 1
    return out.numpy()[0], o, d, out


def _expected(mat: dict, theta: float, inside: bool) -> dict:
    """Branch weights (per λ) and directions from the numpy reference optics."""
    _, d = _ray(theta, inside)
    n_out = np.array([0.0, 0.0, -1.0 if inside else 1.0])     # normal on the incident side
    cos_i = math.cos(math.radians(theta))
    kr, kt = mat.get("kr", 0.0), mat.get("kt", 0.0)
    nglass = _n(mat, LAM)
    eta = 1.0 / nglass if inside else nglass
    mirror = np.full(4, kr)
    if "conductor" in mat:
        cn, ck = conductor_nk(mat["conductor"])
        idx = [int(np.searchsorted(WAVELENGTHS_NM, lam)) for lam in LAM]
        mirror = kr * np.array([fresnel_conductor(cos_i, complex(cn[i], ck[i])) for i in idx])
    out = {"r_d": reflect(d, n_out), "w_mirror": mirror, "kind": C.EVENT_ABSORB,
           "w_fresnel": np.zeros(4), "w_trans": np.zeros(4), "t_d": None}
    if kr > 0:
        out["kind"] = C.EVENT_REFLECT
    if kt <= 0:
        return out
    fres = mat.get("fresnel", True)
    R = np.array([fresnel_dielectric(cos_i, e) for e in eta]) if fres else np.zeros(4)
    ok, t_dir = refract(d, n_out, float(eta[0]))
    if not ok:
        out.update(kind=C.EVENT_TIR, w_fresnel=kt * R,
                   w_trans=np.zeros(4) if fres else np.full(4, kt), t_d=out["r_d"])
        return out
    out.update(kind=C.EVENT_SPLIT, w_fresnel=kt * R, w_trans=kt * (1 - R), t_d=t_dir)
    return out


CASES = [(m, th, inside) for m in MATERIALS for th, inside in ((0.0, False), (50.0, False),
                                                                (60.0, True))]


@pytest.mark.parametrize("name, theta, inside", CASES)
def test_event_follows_snell_and_fresnel(name, theta, inside):
    mat = MATERIALS[name]
    ev, *_ = _event(mat, theta, inside)
    want = _expected(mat, theta, inside)
    assert ev["kind"] == want["kind"], name
    np.testing.assert_allclose(ev["r_d"], want["r_d"], atol=2e-6)
    for k in ("w_mirror", "w_fresnel", "w_trans"):
        np.testing.assert_allclose(ev[k], want[k], atol=2e-6, err_msg=f"{name} {k}")
    if want["t_d"] is not None:
        np.testing.assert_allclose(ev["t_d"], want["t_d"], atol=2e-6)
    # a lossless interface neither makes nor loses light: mirror + R·Kt + (1 − R)·Kt
    if mat.get("fresnel", True) and "conductor" not in mat:
        total = ev["w_mirror"] + ev["w_fresnel"] + ev["w_trans"]
        np.testing.assert_allclose(total, mat.get("kr", 0.0) + mat.get("kt", 0.0), atol=2e-6)


def test_only_a_dispersive_refraction_ends_the_companions():
    assert _event(MATERIALS["dispersive"], 30.0, False)[0]["terminates"] == 1
    np.testing.assert_allclose(_event(MATERIALS["dispersive"], 30.0, False)[0]["n_t"],
                               _n(MATERIALS["dispersive"], LAM), rtol=1e-6)
    for name in ("glass", "glass+kr", "mirror"):
        assert _event(MATERIALS[name], 30.0, False)[0]["terminates"] == 0


@settings(max_examples=25, deadline=None)
@given(name=st.sampled_from(sorted(MATERIALS)), theta=st.floats(0.0, 85.0),
       inside=st.booleans())
def test_event_matches_the_reference_at_any_angle(name, theta, inside):
    mat = MATERIALS[name]
    ev, *_ = _event(mat, theta, inside)
    want = _expected(mat, theta, inside)
    assert ev["kind"] == want["kind"]
    for k in ("w_mirror", "w_fresnel", "w_trans"):
        np.testing.assert_allclose(ev[k], want[k], atol=5e-6)
    assert np.all(np.isfinite(ev["t_d"])) and np.all(np.isfinite(ev["r_d"]))


@pytest.mark.parametrize("name, theta, inside", CASES)
def test_trace_path_reports_the_event(name, theta, inside):
    """trace_path at the hero wavelength (slot 0, whose index decides the refracted
    direction) gives the event's weights and directions."""
    mat = MATERIALS[name]
    ev, o, d, _ = _event(mat, theta, inside)
    lam, i = LAM[0], 0
    for branch in ("reflect", "refract"):
        first = trace_path(_scene(mat), o, d, lam, branch=branch)[0]
        if ev["kind"] == C.EVENT_ABSORB:
            assert first.kind == "absorb"
            continue
        if ev["kind"] in (C.EVENT_REFLECT, C.EVENT_TIR):
            assert first.kind == C.EVENT_NAMES[ev["kind"]]
            total = ev["w_mirror"][i] + ev["w_fresnel"][i] + ev["w_trans"][i]
            assert first.weight == pytest.approx(total, abs=2e-6)
            np.testing.assert_allclose(first.direction_out, ev["r_d"], atol=2e-6)
            continue
        if branch == "reflect":
            assert first.weight == pytest.approx(ev["w_mirror"][i] + ev["w_fresnel"][i],
                                                 abs=2e-6)
            np.testing.assert_allclose(first.direction_out, ev["r_d"], atol=2e-6)
        else:
            assert first.weight == pytest.approx(ev["w_trans"][i], abs=2e-6)
            np.testing.assert_allclose(first.direction_out, ev["t_d"], atol=2e-6)


def _sky_render(mat: dict, theta: float, inside: bool) -> float:
    """Y of a 1-pixel orthographic Whitted render of the ray of ``_ray``: under a unit white
    sky, at depth 1 only the branch that leaves the sphere at once sees the sky."""
    o, d = _ray(theta, inside)
    data = _scene(mat)
    data["camera"] = {"type": "orthographic", "eye": list(o), "look_at": list(o + d),
                      "up": [0.0, 1.0, 0.0], "height_m": 1e-6}
    data["render"] = {"width": 1, "height": 1, "spp": 1024, "max_depth": 1, "filter": "box",
                      "background": {"type": "constant", "spectrum": "E", "radiance": 1.0}}
    return float(render(data, threads=1).xyz[0, 0, 1])


@pytest.mark.parametrize("name, theta, inside", [
    ("glass", 0.0, False), ("glass", 50.0, False), ("glass+kr", 50.0, False),
    ("mirror", 30.0, False), ("glass-no-fresnel", 40.0, False), ("glass", 20.0, True),
    ("glass+kr", 20.0, True), ("glass", 60.0, True)])
def test_whitted_carries_the_event_weights(name, theta, inside):
    mat = MATERIALS[name]
    ev, *_ = _event(mat, theta, inside)
    # outside: the reflected branches escape; inside: the transmitted one does (TIR: none)
    escaping = ev["w_trans"][1] if inside else ev["w_mirror"][1] + ev["w_fresnel"][1]
    if inside and ev["kind"] == C.EVENT_TIR:
        escaping = 0.0
    # the weights do not depend on λ here, so the estimate's only error is the spectral
    # sampling of a flat spectrum: under 0.5 % at 1024 stratified samples
    assert _sky_render(mat, theta, inside) == pytest.approx(escaping, rel=5e-3, abs=1e-7)


@pytest.mark.parametrize("name, theta, inside", CASES)
def test_light_tracer_choice_is_unbiased(name, theta, inside):
    """Mean outgoing weight of the photons that take each branch = the event's weight."""
    ev_np, _, _, ev = _event(MATERIALS[name], theta, inside)
    k = 200_000
    u = wp.array(((np.arange(k) + 0.5) / k).astype(np.float32), dtype=float)
    alive, w = wp.zeros(k, dtype=int), wp.zeros(k, dtype=wp.vec4)
    d_out, count = wp.zeros(k, dtype=wp.vec3), wp.zeros(k, dtype=int)
    wp.launch(probes.probe_follow_event, k, inputs=[ev, wp.vec4(*LAM), u, alive, w, d_out,
                                                     count])
    alive, w, d_out = alive.numpy().astype(bool), w.numpy().astype(np.float64), d_out.numpy()
    refl = alive & np.all(np.abs(d_out - ev_np["r_d"]) < 1e-6, axis=1)
    trans = alive & ~refl
    want_r = ev_np["w_mirror"] + ev_np["w_fresnel"]
    want_t = ev_np["w_trans"].copy()
    if ev_np["terminates"]:   # the hero goes on alone, with N_HERO times its weight
        want_t = np.array([C.N_HERO * want_t[0], 0.0, 0.0, 0.0])
    if ev_np["kind"] == C.EVENT_TIR:   # every branch leaves along the mirror direction
        want_r, want_t = want_r + want_t, np.zeros(4)
    np.testing.assert_allclose(w[refl].sum(0) / k, want_r, atol=1e-4)
    np.testing.assert_allclose(w[trans].sum(0) / k, want_t, atol=1e-4)


def test_frosted_glass_samples_its_lobe_and_keeps_the_weights():
    clear, *_ = _event(MATERIALS["glass"], 30.0, False)
    ideal, *_ = _event(MATERIALS["frosted"], 30.0, False, lobes=0)
    lobe, *_ = _event(MATERIALS["frosted"], 30.0, False, lobes=1)
    np.testing.assert_allclose(ideal["t_d"], clear["t_d"], atol=1e-6)
    for k in ("w_mirror", "w_fresnel", "w_trans"):
        np.testing.assert_allclose(lobe[k], clear[k], atol=1e-6)
    angle = math.degrees(math.acos(np.clip(np.dot(lobe["t_d"], clear["t_d"]), -1, 1)))
    assert 0.0 < angle < 60.0 and lobe["t_d"][2] < 0.0   # off the ideal, into the glass
