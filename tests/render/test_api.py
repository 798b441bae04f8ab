"""``spectral.render`` renders what the scene says; keyword overrides; parameter errors."""

from __future__ import annotations

import sys

import numpy as np
import pytest

import spectral
from spectral.errors import ParameterError
from spectral.render.plan import RenderPlan, make_plan
from spectral.scene import load_scene

SMALL = {"size": (48, 32), "spp": 2, "photons": 60_000}


def test_render_of_a_scene_is_the_cli_render(tmp_path):
    from spectral.cli import main

    lib = spectral.render(load_scene("newton-prism"), **SMALL)
    out = tmp_path / "p.png"
    assert main(["render", "newton-prism", "--size", "48x32", "--spp", "2", "--photons",
                 "60000", "-o", str(out), "--quiet"]) == 0
    assert np.array_equal(np.load(out.with_suffix(".npy")), lib.xyz.astype(np.float32))


def test_render_follows_the_scene_integrator_and_its_override():
    both = spectral.render("newton-prism", **SMALL)
    assert both.extra["integrator"] == "both" and both.extra["photons"] == SMALL["photons"]
    whitted = spectral.render("newton-prism", integrator="whitted", **SMALL)
    light = spectral.render("newton-prism", integrator="light", **SMALL)
    assert whitted.extra["integrator"] == "whitted" and "photons" not in whitted.extra
    # each path counted once: both = Whitted + the photons that reached the screen through
    # the glass; every photon of the beam meets the prism first, so the light-only image is
    # exactly those caustic photons (the same photons: same seed and count)
    np.testing.assert_allclose(both.xyz - whitted.xyz, light.xyz, rtol=1e-9, atol=1e-12)
    assert light.xyz[..., 1].sum() > 10 * light.xyz[..., 1].max()   # a band, not a dot


def test_the_package_is_callable_and_the_function_is_the_same():
    import spectral.render as package

    a = package("whitted", size=(16, 16), spp=1)
    b = spectral.render("whitted", size=(16, 16), spp=1)
    assert np.array_equal(a.xyz, b.xyz)


@pytest.mark.parametrize("kw, name", [({"spp": 0}, "spp"), ({"spp": -4}, "spp"),
                                      ({"size": (0, 0)}, "size"), ({"seed": -1}, "seed"),
                                      ({"threads": -1}, "threads"),
                                      ({"time_budget": float("nan")}, "time_budget"),
                                      ({"integrator": "path?"}, "integrator"),
                                      ({"photons": 0}, "photons")])
def test_bad_parameters_name_themselves(kw, name):
    with pytest.raises(ParameterError) as exc:
        spectral.render("whitted", **kw)
    assert exc.value.parameter == name and str(exc.value).startswith(name)
    assert "\n" not in str(exc.value)


def test_cli_names_the_flag_of_a_bad_parameter(capsys):
    from spectral.cli import main

    assert main(["render", "whitted", "--integrator", "light", "--size", "8x8", "--seed",
                 "1", "--device", "cuda:7", "-o", "/tmp/never.png", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("spectral render: error: --device must be") and "cuda:7" in err


def test_plan_interleaves_the_tracks_of_both():
    plan = make_plan(64, 64, integrator="both", spp=16, photons=4 * 65536, seed=0, tile=32,
                     scene_hash="x")
    assert isinstance(plan, RenderPlan) and [t.name for t in plan.tracks] == ["whitted", "light"]
    order = plan.order()
    assert len(order) == plan.units == len(set(order))
    # in every prefix both tracks have started about the same fraction of their work
    done = [0, 0]
    worst = 0.0
    for u in order:
        done[u.track] += plan.tracks[u.track].work(u.slot, u.step)
        f = [done[i] / plan.tracks[i].total_work for i in range(2)]
        worst = max(worst, abs(f[0] - f[1]))
    largest = max(max(t.work(u.slot, u.step) for u in order if u.track == i) / t.total_work
                  for i, t in enumerate(plan.tracks))
    assert worst <= largest + 1e-12


@pytest.mark.skipif(sys.platform == "win32", reason="signals")
def test_a_stop_request_ends_the_render_with_the_samples_done():
    from spectral.render import StopSignal

    stop = StopSignal()
    calls = []

    def hook(unit):
        calls.append(unit)
        if len(calls) == 3:
            stop.request()

    res = spectral.render("whitted", size=(64, 32), spp=64, threads=1, stop=stop, hook=hook)
    assert res.interrupted and res.signal == "stop"
    assert 0 < res.samples.max() < 64 and np.all(np.isfinite(res.xyz))


def test_local_tiles_grow_with_the_image_and_the_image_does_not_depend_on_them():
    from spectral.render.plan import LOCAL_TILES, TILE, local_tile

    assert local_tile(64, 48, 2) == TILE                   # small: the old tile size
    assert local_tile(512, 512, 2) == max(LOCAL_TILES)      # 16 tiles, 8 a thread
    for w, h, threads in [(256, 256, 2), (640, 480, 4), (1920, 1080, 8), (100, 700, 1)]:
        side = local_tile(w, h, threads)
        if side != TILE:                                    # every thread has four tiles
            assert -(-w // side) * -(-h // side) >= 4 * threads
    scene = load_scene("whitted")
    a, b = (spectral.render(scene, size=(160, 128), spp=3, threads=2, tile=t).xyz
            for t in (32, 128))
    np.testing.assert_array_equal(a, b)
