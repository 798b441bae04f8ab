"""The optics bench: trace_path's events, the float64 twin, the physics checks, the commands.

Expected values are closed forms written here or in spectral/optics_bench/cases.py (from the numpy reference optics), never
numbers recorded from the code under test.
"""

import json
import math

import numpy as np
import pytest

from spectral.scene import builtin as scenes
from spectral.optics_bench import cases
from spectral.optics_bench import check as pc
from spectral.optics_bench import PathTracer, trace_path, trace_paths
from spectral.optics_bench.float64 import float64_source
from spectral.cli import main
from spectral.physics import elements
from spectral.errors import UserError

N_GLASS = 1.5


def _sphere(ior=N_GLASS, **mat):
    return {"materials": {"g": {"kt": 1.0, "ior": ior, **mat}},
            "objects": [{"type": "sphere", "radius": 1.0, "material": "g"}]}


# --------------------------------------------------------------------------- float64 twin

def test_float64_source_changes_working_types_only():
    src = ('X = wp.constant(-1.0)\n'
           'def f(a: float, v: wp.vec3, m: wp.vec4i, s: wp.float32) -> wp.vec2:\n'
           '    """1.0 stays in a docstring"""\n'
           '    q = wp.mesh_query_ray(m, wp.vec3f(v), wp.vec3f(v), wp.float32(a))\n'
           '    return wp.vec2(float(q.t) * 2.0 + wp.pi, 0.0)\n')
    out = float64_source(src)
    assert "X = wp.constant(wp.float64(-1.0))" in out
    assert "a: wp.float64, v: wp.vec3d, m: wp.vec4i, s: wp.float32) -> wp.vec2d" in out
    assert '"""1.0 stays in a docstring"""' in out
    assert "wp.vec3f(v)" in out and "wp.float32(a)" in out
    assert "wp.float64(q.t) * wp.float64(2.0) + wp.float64(wp.pi)" in out
    host = float64_source("from kernels import structs as K\nx = float(2.0)\n"
                          "a = wp.zeros(3, dtype=float)\nv = wp.vec3(1.0)\n", kernel=False)
    assert "from _spectral_f64 import structs as K" in host
    assert "x = float(2.0)" in host and "dtype=wp.float64" in host and "wp.vec3d(1.0)" in host


def test_float64_twin_runs_in_float64_and_agrees_with_float32():
    o, d = (0.0, 0.3, 5.0), (0.0, 0.0, -1.0)
    p32 = trace_path(_sphere("N-BK7"), o, d, 550.0)
    p64 = trace_path(_sphere("N-BK7"), o, d, 550.0, precision="float64")
    assert p32.kinds == p64.kinds == ["refract", "refract", "escape"]
    # they differ by the float32 ray offset (1e-5 of the coordinates) more than by rounding:
    # on a curved face a shifted origin meets the surface at a slightly different normal
    for a, b in zip(p32, p64):
        np.testing.assert_allclose(a.point, b.point, atol=3e-5)
        np.testing.assert_allclose(a.direction_out, b.direction_out, atol=2e-5)
        assert a.n_out == pytest.approx(b.n_out, abs=1e-6)
    ev, _, _ = PathTracer(_sphere(), "float64").trace_raw([o], [d], 550.0)
    assert ev["point"].dtype.base == np.float64


def test_float64_refuses_meshes():
    with pytest.raises(UserError, match="float32"):
        PathTracer("gem", "float64")


# --------------------------------------------------------------------------- events

def test_normal_incidence_on_a_sphere():
    p = trace_path(_sphere(), (0, 0, 5), (0, 0, -1), 550.0)
    R = ((N_GLASS - 1) / (N_GLASS + 1)) ** 2                      # Fresnel at 0°
    assert p.kinds == ["refract", "refract", "escape"] and not p.truncated
    np.testing.assert_allclose(p[0].point, [0, 0, 1], atol=1e-6)
    np.testing.assert_allclose(p[0].normal, [0, 0, 1], atol=1e-6)   # on the incident side
    np.testing.assert_allclose(p[1].normal, [0, 0, 1], atol=1e-6)   # inside, facing the ray
    assert (p[0].n_in, p[0].n_out, p[1].n_in, p[1].n_out) == pytest.approx((1, 1.5, 1.5, 1))
    assert p[0].fresnel == pytest.approx(R, abs=1e-6)
    assert p[1].weight == pytest.approx((1 - R) ** 2, abs=1e-6)
    assert p[0].material == "g" and p[-1].material == ""
    assert p.branch == "refract"


def test_reflect_branch_and_per_split_choices():
    r = trace_path(_sphere(), (0, 0.3, 5), (0, 0, -1), 550.0, branch="reflect")
    assert r.kinds == ["reflect", "escape"]
    d = r[0].direction_in
    n = r[0].normal
    np.testing.assert_allclose(r[0].direction_out, d - 2 * (d @ n) * n, atol=1e-6)
    seq = trace_path(_sphere(), (0, 0.3, 5), (0, 0, -1), 550.0,
                     branch=["refract", "reflect", "reflect"])
    assert seq.kinds[:4] == ["refract", "reflect", "reflect", "refract"]


def test_tree_conserves_energy_at_each_split_and_links_parents():
    p = trace_path(_sphere(), (0, 0.4, 5), (0, 0, -1), 550.0, branch="tree", max_events=40)
    assert p.branch == "tree"
    for i, e in enumerate(p):
        assert -1 <= e.parent < i
    # the two events of each split carry R and 1 − R of the incoming weight
    by_parent = {}
    for e in p:
        if e.kind in ("reflect", "refract"):
            by_parent.setdefault((e.parent, tuple(np.round(e.point, 6))), []).append(e)
    pairs = [v for v in by_parent.values() if len(v) == 2]
    assert len(pairs) >= 3
    for a, b in pairs:
        w_in = 1.0 if a.parent < 0 else p[a.parent].weight
        assert a.weight + b.weight == pytest.approx(w_in, rel=1e-5)


def test_total_internal_reflection_is_an_event_not_a_nan():
    scene = {"materials": {"g": {"kt": 1.0, "ior": 1.5}},
             "objects": [{"type": "box", "size": [10, 2, 10], "material": "g"}]}
    th = math.radians(60.0)                      # beyond asin(1/1.5) = 41.8°
    p = trace_path(scene, (0, 0, 0), (math.sin(th), math.cos(th), 0), 550.0, max_events=3)
    assert p[0].kind == "tir" and p[0].fresnel == 1.0
    assert (p[0].n_in, p[0].n_out) == pytest.approx((1.5, 1.0))
    np.testing.assert_allclose(p[0].direction_out, [math.sin(th), -math.cos(th), 0], atol=1e-6)
    assert all(np.all(np.isfinite(e.direction_out)) for e in p)


def test_mirror_diffuse_and_nothing():
    scene = {"materials": {"mirror": {"kr": 0.9}, "wall": {"kd": 0.2}},
             "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0],
                          "material": "mirror"},
                         {"type": "plane", "point": [0, 0, -3], "normal": [0, 0, 1],
                          "material": "wall"}]}
    p = trace_path(scene, (0, 1, 1), (0, -1, -1), 550.0)
    assert p.kinds == ["reflect", "absorb"]
    assert p[0].weight == pytest.approx(0.9)
    np.testing.assert_allclose(p[0].direction_out, np.array([0, 1, -1]) / math.sqrt(2), atol=1e-6)
    assert trace_path(scene, (0, 1, 1), (0, 1, 0), 550.0).kinds == ["escape"]


def test_max_events_truncates_and_batches_broadcast():
    p = trace_path(_sphere(), (0, 0.3, 5), (0, 0, -1), 550.0, max_events=1)
    assert len(p) == 1 and p.truncated
    paths = trace_paths(_sphere("N-SF11"), [(0, 0.5, 5)], [(0, 0, -1)], [450.0, 650.0])
    assert len(paths) == 2
    # normal dispersion: the blue ray bends more on entry
    assert paths[0][0].n_out > paths[1][0].n_out
    assert paths[0][0].direction_out[1] < paths[1][0].direction_out[1]


def test_bad_arguments_are_user_errors():
    for kw in ({"branch": "sideways"}, {"branch": ["refract", "up"]}, {"precision": "half"},
               {"wavelength_nm": 100.0}, {"max_events": 0}):
        args = {"scene": _sphere(), "origin": (0, 0, 5), "direction": (0, 0, -1),
                "wavelength_nm": 550.0, **kw}
        with pytest.raises(UserError):
            trace_path(**args)
    with pytest.raises(UserError):
        trace_path(_sphere(), (0, 0, 5), (0, 0, 0), 550.0)


# --------------------------------------------------------------------------- physics

@pytest.mark.parametrize("precision", ["float32", "float64"])
@pytest.mark.parametrize("family", list(pc.FAMILIES))
def test_physics_checks(family, precision):
    rows = pc.run_checks([precision], [family])
    assert rows
    failed = [r for r in rows if not r.passed]
    assert not failed, pc.format_table(failed)


def test_check_closed_forms_against_known_numbers():
    # published: N-BK7 n_d = 1.5168; water n ≈ 1.333 at 589 nm; Descartes 42° and 51°
    assert cases.index_of("N-BK7", 587.5618) == pytest.approx(1.5168, abs=1e-4)
    assert cases.index_of("water", 589.0) == pytest.approx(1.3330, abs=5e-4)
    assert math.degrees(elements.rainbow_angle(1.333, 1)) == pytest.approx(42.0, abs=0.1)
    assert math.degrees(elements.rainbow_angle(1.333, 2)) == pytest.approx(50.9, abs=0.2)
    # minimum deviation through the symmetric ray, and the slab shift at 0° and small t
    n, a = 1.5, math.radians(60)
    th = math.asin(n * math.sin(a / 2))
    _, dev = elements.prism_deviation(th, a, n)
    assert dev == pytest.approx(elements.prism_min_deviation(a, n))
    assert elements.slab_lateral_shift(1.0, 0.0, 1.5) == 0.0
    # a thin lens's exact paraxial limit: the exact trace approaches the paraxial BFL
    f = elements.thick_lens_focal_length(1.5, 1.0, -1.0, 1e-6)
    bfl = elements.back_focal_length(1.5, 1.0, -1.0, 1e-6)
    assert f == pytest.approx(1.0, rel=1e-5)
    assert cases.exact_marginal_bfl(1.5, 1.0, -1.0, 1e-6, 1e-4) == pytest.approx(bfl, rel=1e-6)


# --------------------------------------------------------------------------- commands

def test_trace_command_table_and_json(capsys):
    assert main(["trace", "bench-prism", "--origin=-0.987,-0.2877,0",
                 "--direction", "0.8368,0.5476,0", "--wavelength", "486.13"]) == 0
    out = capsys.readouterr().out
    assert [line.split()[1] for line in out.splitlines()[2:]] == ["refract", "refract", "escape"]
    assert main(["trace", "bench-drop", "--origin=-1.5,0.4,0", "--direction", "1,0,0",
                 "--branch", "refract,reflect,refract", "--json",
                 "--precision", "float64"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [e["kind"] for e in data["events"]] == ["refract", "reflect", "refract", "escape"]
    assert data["precision"] == "float64"


def test_commands_report_mistakes_in_one_line(capsys):
    assert main(["trace", "bench-prism", "--origin", "1,2", "--direction", "1,0,0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--origin" in err[0]
    assert main(["check", "--only", "optics"]) == 2


def test_check_command_exit_status_and_report(tmp_path, capsys):
    md = tmp_path / "physics.md"
    assert main(["check", "--only", "snell,slab", "--precision", "float32", "-o", str(md)]) == 0
    assert "checks pass" in capsys.readouterr().out
    text = md.read_text()
    assert "| case | precision |" in text and "**NO**" not in text


def test_diagram_command_writes_a_small_png(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "d.png"
    assert main(["diagram", "bench-prism", "-o", str(out), "--wavelengths", "450,650",
                 "--fan", "parallel,0.02,3"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert 5_000 < out.stat().st_size < 200_000


def test_wavelength_colours_and_bench_scenes():
    from spectral.optics_bench.diagram import wavelength_rgb

    blue, green, red = wavelength_rgb(450), wavelength_rgb(540), wavelength_rgb(650)
    assert np.argmax(blue) == 2 and np.argmax(green) == 1 and np.argmax(red) == 0
    for name in ("bench-prism", "bench-lens", "bench-drop"):
        assert name in scenes.names() and scenes.description(name)


# --------------------------------------------------------------------------- independent reference

@pytest.mark.filterwarnings("ignore")
@pytest.mark.parametrize("precision,atol_m,atol_deg", [("float32", 5e-5, 1e-3),
                                                       ("float64", 1e-8, 1e-8)])
def test_singlet_and_prism_against_optiland(precision, atol_m, atol_deg):
    """optiland's sequential real-ray trace (an optical-design package, not this project) of
    the same singlet and prism: back focal distances of real rays and prism deviations."""
    pytest.importorskip("optiland")
    import optiland.backend as be
    from optiland import optic
    from spectral.physics.dispersion import FRAUNHOFER_NM

    def system(surfaces, epd_mm, wl_um):
        o = optic.Optic()
        o.surfaces.add(index=0, radius=be.inf, thickness=be.inf)
        for i, s in enumerate(surfaces, 1):
            o.surfaces.add(index=i, **s)
        o.surfaces.add(index=len(surfaces) + 1)
        o.set_aperture(aperture_type="EPD", value=epd_mm)
        o.fields.set_type(field_type="angle")
        o.fields.add(y=0)
        o.wavelengths.add(value=wl_um, is_primary=True)
        return o

    lens = cases.LENS  # metres; optiland works in mm
    lens_tracer = PathTracer({"materials": {"g": {"kt": 1.0, "ior": "N-BK7"}},
                              "objects": [{"type": "lens", **lens, "material": "g"}]}, precision)
    prism_tracer = PathTracer({"materials": {"g": {"kt": 1.0, "ior": "N-SF11"}},
                               "objects": [{"type": "prism", "side": 1.0, "apex_deg": 60.0,
                                            "length": 2.0, "material": "g"}]}, precision)
    heights = np.array([0.0015, 0.06, 0.135])
    theta1 = np.radians([55.0, 62.0, 70.0])
    semi_mm = lens["diameter"] / 2 * 1e3
    for line in ("F", "d", "C"):
        lam = FRAUNHOFER_NM[line]
        singlet = system([{"radius": lens["r1"] * 1e3, "thickness": lens["thickness"] * 1e3,
                           "material": "N-BK7", "is_stop": True},
                          {"radius": lens["r2"] * 1e3, "thickness": 400.0}],
                         2 * semi_mm, lam * 1e-3)
        r = singlet.trace_generic(0.0, 0.0, 0.0, heights * 1e3 / semi_mm, lam * 1e-3)
        y, z, m, nz = (np.asarray(v, float) for v in (r.y, r.z, r.M, r.N))
        expect = (z - y * nz / m) * 1e-3 - lens["thickness"]
        np.testing.assert_allclose(cases._lens_bfl_traced(lens_tracer, lam, heights), expect,
                                   atol=atol_m, rtol=0)
        dev = cases._prism_deviation_traced(prism_tracer, lam, theta1)
        for th, got in zip(theta1, dev):
            o = system([{"thickness": 10.0, "material": "N-SF11", "is_stop": True, "rx": th},
                        {"thickness": 20.0, "rx": th - math.radians(60.0)}], 1.0, lam * 1e-3)
            ray = o.trace_generic(0.0, 0.0, 0.0, 0.0, lam * 1e-3)
            ref = math.degrees(math.acos(float(np.asarray(ray.N, float).ravel()[0])))
            assert math.degrees(got) == pytest.approx(ref, abs=atol_deg)
