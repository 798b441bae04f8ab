"""Forward (light) tracing against closed forms: the prism's deviation, Fresnel energy
balance, Descartes' rainbow, and agreement with backward tracing where both apply."""

import math

import numpy as np
import pytest

from spectral.scene import builtin as scenes
from spectral.scene import read_scene_data
from spectral.physics.ior_spec import make_ior
from spectral.render import render as render_combined
from spectral.scene import load_scene


def _refract_2d(theta_i, n1, n2):
    s = n1 * math.sin(theta_i) / n2
    return None if abs(s) >= 1 else math.asin(s)


def _fresnel_T(theta_i, n1, n2):
    """Unpolarized Fresnel transmittance from the s and p amplitude formulas."""
    t = _refract_2d(theta_i, n1, n2)
    ci, ct = math.cos(theta_i), math.cos(t)
    rs = (n1 * ci - n2 * ct) / (n1 * ci + n2 * ct)
    rp = (n2 * ci - n1 * ct) / (n2 * ci + n1 * ct)
    return 1 - 0.5 * (rs * rs + rp * rp)


# P1 geometry: beam direction 18.6° above +x, left-face normal at 150°, apex angle 60°.
BEAM_DEG, A_DEG = 18.6, 60.0
THETA1 = math.radians(180 + BEAM_DEG - 150.0)     # incidence on the left face (48.6°)


def _p1_exit(n):
    """Exit point and direction angle (degrees from +x) by the prism deviation formula
    δ = θ1 + θ4 − A, with θ4 from Snell at both faces (eq. (10))."""
    A = math.radians(A_DEG)
    t2 = _refract_2d(THETA1, 1.0, n)
    t3 = A - t2
    t4 = _refract_2d(t3, n, 1.0)
    delta = THETA1 + t4 - A
    # the entry point is the middle of the left face; the internal ray runs at angle
    # (150° + 180°) + θ2 measured from +x, i.e. rotated from the inward normal by θ2
    entry = np.array([-0.25, math.sqrt(3) / 4])
    ang_in = math.radians(150.0 + 180.0) + t2
    d_in = np.array([math.cos(ang_in), math.sin(ang_in)])
    nr = np.array([math.sqrt(3) / 2, 0.5])         # right face outward normal
    apex = np.array([0.0, math.sqrt(3) / 2])
    s = (nr @ apex - nr @ entry) / (nr @ d_in)
    exit_p = entry + s * d_in
    return exit_p, BEAM_DEG - math.degrees(delta), (THETA1, t2, t3, t4)


def _screen_view(data, width=400, height=400, half=2.0, center_y=-2.4):
    """Look straight at the screen (x = 3, facing −x) with an orthographic camera."""
    data["camera"] = {"type": "orthographic", "eye": [1.0, center_y, 0.0],
                      "look_at": [3.0, center_y, 0.0], "up": [0.0, 1.0, 0.0],
                      "height_m": 2 * half}
    data["render"].update(width=width, height=height, ambient=0.0, integrator="light")
    data["materials"]["screen"] = {"albedo": 1.0, "colour": 1.0}
    return data


def _laser(data, nm):
    data["lights"][0]["spectrum"] = {"laser_nm": float(nm), "fwhm_nm": 1.0}
    return data


def newton_prism() -> dict:
    """The built-in P1 scene's dict (a fresh copy to modify)."""
    return read_scene_data("newton-prism")[0]


P1_GLASS = newton_prism()["materials"]["prism"]["ior"]


def rainbow(photons: int, spectrum, width: int, height: int) -> dict:
    data = read_scene_data("rainbow")[0]
    data["render"].update(photons=photons, width=width, height=height)
    data["lights"][0]["spectrum"] = spectrum
    return data


@pytest.fixture(scope="module")
def prism_lines():
    out = {}
    for nm in (450, 550, 650):
        data = _laser(_screen_view(newton_prism()), nm)
        res = render_combined(data, integrator="light", photons=200_000)
        out[nm] = res.xyz[..., 1]
    return out


def test_prism_lines_land_where_deviation_formula_says(prism_lines):
    half, height, center_y = 2.0, 400, -2.4
    rows_y = center_y + half - (np.arange(height) + 0.5) / height * 2 * half
    model = make_ior(P1_GLASS)
    angles = {}
    for nm, Y in prism_lines.items():
        profile = Y.sum(axis=1)
        y_hit = float((profile * rows_y).sum() / profile.sum())
        exit_p, expect_deg, _ = _p1_exit(float(model.n(nm)))
        measured = math.degrees(math.atan2(y_hit - exit_p[1], 3.0 - exit_p[0]))
        # one pixel seen from the exit point, or 0.1°
        dist = math.hypot(3.0 - exit_p[0], y_hit - exit_p[1])
        tol = max(math.degrees(2 * half / height / dist), 0.1)
        assert measured == pytest.approx(expect_deg, abs=tol), nm
        angles[nm] = measured
    # red is deviated least: it exits highest (smallest downward angle)
    assert angles[650] > angles[550] > angles[450]


def test_prism_energy_is_emitted_power_times_fresnel_transmittance(prism_lines):
    """Power on the screen = P·T1·T2; the screen (albedo 1) has L = E/π, so the power is
    π·Σ L·(pixel area) around the line."""
    Y = prism_lines[550]
    pixel_area = (4.0 / 400) ** 2
    peak = int(np.argmax(Y.sum(axis=1)))
    band = Y[max(peak - 20, 0):peak + 20].sum()
    power = math.pi * band * pixel_area
    n = float(make_ior(P1_GLASS).n(550))
    _, _, (t1, _t2, t3, _t4) = _p1_exit(n)
    expect = 1.0 * _fresnel_T(t1, 1.0, n) * _fresnel_T(t3, n, 1.0)   # beam power P = 1
    data = newton_prism()
    P = data["lights"][0]["power"]
    assert power == pytest.approx(P * expect, rel=0.02)


def _descartes(n, k):
    """Scattering angle from the antisolar point of the k-th order rainbow ray."""
    i = math.acos(math.sqrt((n * n - 1) / (k * k + 2 * k)))
    r = math.asin(math.sin(i) / n)
    dev = 2 * (i - r) + k * (math.pi - 2 * r)
    return abs(180.0 - math.degrees(dev) % 360.0) if k == 1 else math.degrees(dev) - 180.0


def _bow_profile(nm, photons=1_500_000):
    data = rainbow(photons, {"laser_nm": float(nm)}, 360, 360)
    Y = render_combined(data, integrator="light").xyz[..., 1]
    half = data["camera"]["height_m"] / 2
    D = data["objects"][1]["point"][2]
    c = (np.arange(360) + 0.5) / 360 * 2 * half - half
    r = np.hypot(*np.meshgrid(c, c))
    theta = np.degrees(np.arctan(r / D))
    bins = np.arange(30.0, 56.0, 0.1)
    # mean radiance per angular ring: pixel areas differ, their radiance does not
    s, _ = np.histogram(theta, bins, weights=Y)
    cnt, _ = np.histogram(theta, bins)
    return bins[:-1] + 0.05, s / np.maximum(cnt, 1)


def test_rainbow_primary_at_42_degrees_for_600nm():
    n = float(make_ior("water").n(600.0))
    angles, prof = _bow_profile(600)
    primary = angles < 46.0
    peak = angles[primary][np.argmax(prof[primary])]
    assert peak == pytest.approx(42.0, abs=0.5)
    assert peak == pytest.approx(_descartes(n, 1), abs=0.5)
    # Alexander's dark band: darker between the bows than inside the primary
    dark = (angles > 44) & (angles < 49)
    assert prof[dark].mean() < 0.2 * prof[primary].max()


def test_secondary_bow_reverses_colour_order():
    peaks = {}
    for nm in (450, 650):
        angles, prof = _bow_profile(nm, photons=1_000_000)
        p1 = angles < 46.0
        p2 = angles > 48.0
        peaks[nm] = (angles[p1][np.argmax(prof[p1])], angles[p2][np.argmax(prof[p2])])
    (b1, b2), (r1, r2) = peaks[450], peaks[650]
    assert r1 > b1          # primary: red outside
    assert r2 < b2          # secondary: red inside
    n = float(make_ior("water").n(650.0))
    assert r2 == pytest.approx(_descartes(n, 2), abs=0.5)


def test_forward_and_backward_agree_on_a_spot_lit_screen():
    data = {
        "camera": {"type": "perspective", "eye": [0.0, 0.0, 3.0], "look_at": [0, 0, 0],
                   "fov_deg": 40.0},
        "render": {"width": 48, "height": 48, "spp": 16, "photons": 1_500_000,
                   "filter": "box"},
        "materials": {"screen": {"albedo": 0.8, "colour": [0.9, 0.6, 0.3]}},
        "lights": [{"type": "spot", "position": [0.3, 0.4, 2.0],
                    "direction": [-0.15, -0.2, -1.0], "cone_deg": 25.0, "falloff_deg": 5.0,
                    "intensity": 3.0, "spectrum": "D65"}],
        "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
                     "size": [4.0, 4.0], "material": "screen"}],
    }
    back = render_combined(data, integrator="whitted").xyz
    fwd = render_combined(data, integrator="light").xyz
    np.testing.assert_allclose(fwd.mean(axis=(0, 1)), back.mean(axis=(0, 1)), rtol=0.01)
    lit = back[..., 1] > 0.5 * back[..., 1].max()
    assert lit.sum() > 100
    # 4×4 blocks average the photon noise; each block within 6 %
    b = back[..., 1].reshape(12, 4, 12, 4).mean(axis=(1, 3))
    f = fwd[..., 1].reshape(12, 4, 12, 4).mean(axis=(1, 3))
    m = b > 0.5 * b.max()
    np.testing.assert_allclose(f[m], b[m], rtol=0.06)


def test_both_integrator_adds_caustics_without_double_counting():
    """A spot-lit screen with nothing specular: 'both' equals Whitted alone (the photons may
    add only paths with an event before the screen, and there are none)."""
    data = {
        "camera": {"eye": [0.0, 0.0, 3.0], "look_at": [0, 0, 0], "fov_deg": 40.0},
        "render": {"width": 32, "height": 32, "spp": 4, "photons": 100_000},
        "materials": {"screen": {"albedo": 0.8}},
        "lights": [{"type": "point", "position": [0.3, 0.4, 2.0], "intensity": 3.0}],
        "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
                     "material": "screen"}],
    }
    back = render_combined(data, integrator="whitted").xyz
    both = render_combined(data, integrator="both").xyz
    np.testing.assert_array_equal(both, back)


def test_photon_render_is_reproducible_across_threads():
    data = _laser(_screen_view(newton_prism(), 64, 64), 550)
    a = render_combined(data, integrator="light", photons=100_000, threads=1).xyz
    b = render_combined(data, integrator="light", photons=100_000, threads=2).xyz
    assert np.array_equal(a, b)


@pytest.mark.parametrize("photons", [20_000, 100_000])
def test_a_white_beams_spectrum_is_whole_at_any_photon_count(photons):
    """Through the prism only each photon's hero wavelength goes on, so the heroes of any
    photon count must cover the spectrum: the band's X, Y and Z (its colour and power) are
    those of a long render of another seed, for counts that are no multiple of anything
    (a stratification over a fixed number of photons left a part of the spectrum out)."""
    def band_xyz(n, seed):
        data = _screen_view(newton_prism(), 96, 96)
        data["render"]["seed"] = seed
        return render_combined(data, integrator="light", photons=n).xyz

    ref = band_xyz(2_000_000, 1)
    band = ref[..., 1] > 0.1 * ref[..., 1].max()
    ratio = band_xyz(photons, 0)[band].sum(0) / ref[band].sum(0)
    np.testing.assert_allclose(ratio, 1.0, atol=0.05)


FORWARD_SCENES = [n for n in scenes.names()
                  if load_scene(n).model.render.integrator != "whitted"]


@pytest.mark.parametrize("name", FORWARD_SCENES)
def test_forward_scenes_render_finite(name):
    scene = load_scene(name)
    res = render_combined(scene, integrator=scene.model.render.integrator, size=(32, 24),
                          spp=1, photons=20_000)
    assert np.all(np.isfinite(res.xyz)) and np.all(res.xyz >= -1e-6)
    assert res.xyz[..., 1].max() > 0.0


def _sunlit_floor(integrator, extra=(), sun=(0.3, -1.0, 0.2)):
    return {"scene": {"name": "sun"},
            "camera": {"type": "orthographic", "eye": [0, 5, 0.001], "look_at": [0, 0, 0],
                       "up": [0, 0, -1], "height_m": 3.0},
            "render": {"width": 32, "height": 32, "spp": 16, "max_depth": 4, "filter": "box",
                       "integrator": integrator, "photons": 1_000_000},
            "objects": [{"type": "plane", "normal": [0, 1, 0], "size": [4, 4],
                         "material": {"albedo": 0.5}}, *extra],
            "lights": [{"type": "directional", "direction": list(sun),
                        "irradiance": 2.0, "spectrum": "E"}]}


def test_the_sun_sends_photons_over_the_scene():
    """A directional light's photons leave a disc across the scene's bounding sphere: the
    floor they light is Whitted's ρ/π·E·cos θ (to the photon noise)."""
    cos_t = 1.0 / np.linalg.norm([0.3, -1.0, 0.2])
    expect = 0.5 / math.pi * 2.0 * cos_t
    light = render_combined(_sunlit_floor("light"), threads=2).xyz[..., 1]
    whitted = render_combined(_sunlit_floor("whitted"), threads=2).xyz[..., 1]
    assert whitted.mean() == pytest.approx(expect, rel=1e-3)   # per pixel: the wavelength
    assert whitted == pytest.approx(expect, rel=0.03)           # samples' noise
    assert light.mean() == pytest.approx(expect, rel=0.01)


def test_the_sun_focused_by_a_glass_ball_in_path_plus_light():
    """path cannot find the sun through glass; path+light adds the light the ball sends on
    to the floor: about its cross-section's share of the sun (ρ/π·E·πr², less Fresnel)."""
    ball = {"type": "sphere", "center": [0.0, 0.6, 0.0], "radius": 0.5,
            "material": {"kt": 1.0, "ior": 1.5}}
    sun = (1.0, -1.0, 0.0)       # the focus lands on the floor beside the ball, in view
    path = render_combined(_sunlit_floor("path", [ball], sun), threads=2).xyz[..., 1]
    plus = render_combined(_sunlit_floor("path+light", [ball], sun), threads=2).xyz[..., 1]
    pixel_area = (3.0 / 32) ** 2
    added = (plus - path).sum() * pixel_area
    through = 0.5 / math.pi * 2.0 * math.pi * 0.5 ** 2
    assert 0.6 * through < added < 1.0 * through
    assert plus.max() > 1.4 * path.max()    # the focus is brighter than the sunlit floor


def _checker_through_a_lens(integrator, aperture):
    return {"scene": {"name": "dof"},
            "camera": {"type": "thin_lens", "eye": [0, 1.5, 3], "look_at": [0, 0, 0],
                       "up": [0, 1, 0], "fov_deg": 40, "aperture_radius_m": aperture,
                       "focus_distance_m": 2.0},
            "render": {"width": 48, "height": 32, "spp": 64, "max_depth": 2, "filter": "box",
                       "integrator": integrator, "photons": 2_000_000},
            "objects": [{"type": "plane", "normal": [0, 1, 0], "size": [6, 6], "material": {
                "albedo": 0.8, "texture": {"type": "checker", "scale_m": 0.25,
                                           "colour_a": 0.9, "colour_b": 0.05}}}],
            "lights": [{"type": "point", "position": [0.5, 2, 1], "intensity": 5.0}]}


def test_photons_splat_through_a_thin_lens_with_its_depth_of_field():
    """Light tracing through a thin lens blurs what is out of focus as the camera rays do:
    the checkerboard's contrast (the pixels' spread) falls by the same amount."""
    spread = {}
    for integ in ("whitted", "light"):
        for ap in (0.0, 0.15):
            y = render_combined(_checker_through_a_lens(integ, ap), threads=2).xyz[..., 1]
            spread[integ, ap] = (y.mean(), y.std())
    for ap in (0.0, 0.15):
        assert spread["light", ap][0] == pytest.approx(spread["whitted", ap][0], rel=0.02)
        assert spread["light", ap][1] == pytest.approx(spread["whitted", ap][1], rel=0.02)
    assert spread["whitted", 0.15][1] < 0.95 * spread["whitted", 0.0][1]
