"""``demos/ladder.py``: eight rungs, each lifting one of Whitted's restrictions, rendered
small; the scene dicts differ by exactly the documented settings and the images change as
the physics says."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _load():
    spec = importlib.util.spec_from_file_location("ladder_demo", ROOT / "demos" / "ladder.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # its dataclass looks its module up there
    spec.loader.exec_module(mod)
    return mod


ladder = _load()


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    out = tmp_path_factory.mktemp("ladder")
    results = ladder.render_rungs(size=(48, 36), spp=4, photons=20_000, threads=2,
                                  log=lambda line: None)
    ladder.write_outputs(results, out, 0.0)
    return results, out


def test_rung_7_is_the_scene_file_and_rung_0_has_every_restriction():
    rungs = ladder.rungs()
    assert len(rungs) == 8
    assert rungs[7] == ladder.modern()
    r = rungs[0]["render"]
    assert r["integrator"] == "whitted" and r["ambient"] > 0
    assert r["fresnel_split"] is False and r["dispersion"] is False
    assert (r["max_depth"], r["min_contribution"]) == (2, 0.05)
    assert {li["type"] for li in rungs[0]["lights"]} == {"point", "spot"}
    mats = rungs[0]["materials"]
    assert "conductor" not in mats["mirror"] and "kr" not in mats["floor"]
    assert all(mats[m]["ks"] > 0 for m in ladder.HIGHLIGHTS)


def test_each_rung_differs_from_the_last_in_exactly_its_restrictions_settings():
    rungs = ladder.rungs()
    for k, lift in enumerate(ladder.LIFTS, start=1):
        assert ladder.changed(rungs[k - 1], rungs[k]) == set(lift.settings), lift.caption
    assert [lift.restriction for lift in ladder.LIFTS] == [7, 5, 1, 2, 3, 6, 4]


def test_the_point_stand_in_sits_at_the_lamp_centre_with_its_normal_intensity():
    lamp = next(li for li in ladder.modern()["lights"] if li["type"] == "area")
    point = next(li for li in ladder.rung(2)["lights"] if li["type"] == "point")
    c, u, v = (np.array(lamp[k]) for k in ("corner", "u", "v"))
    assert point["position"] == pytest.approx(list(c + (u + v) / 2))
    assert point["intensity"] == pytest.approx(lamp["radiance"] * np.linalg.norm(np.cross(u, v)))


def test_no_rung_reflects_more_light_than_it_receives():
    for d in ladder.rungs():
        for name, m in d["materials"].items():
            total = m.get("albedo", 0.0) + m.get("ks", 0.0) + m.get("kr", 0.0) + m.get("kt", 0.0)
            assert total <= 1.0 + 1e-9, name


def test_every_image_is_finite_and_non_negative(rendered):
    results, _ = rendered
    assert len(results) == 8
    for res in results:
        assert res.xyz.shape == (36, 48, 3)
        assert np.isfinite(res.xyz).all() and (res.xyz >= 0).all()
        assert res.seconds > 0 and res.rays > 0


def test_without_ambient_darker_and_path_tracing_lights_what_ambient_stood_for(rendered):
    results, _ = rendered
    y5, y6, y7 = (results[k].xyz[..., 1] for k in (5, 6, 7))
    assert y6.mean() < 0.95 * y5.mean()
    # lit by the ambient term alone: the ceiling and the shadows
    indirect = (y5 > 0.01) & (y6 < 0.2 * y5)
    assert indirect.sum() >= 20
    assert y7[indirect].mean() > 2.0 * y6[indirect].mean() + 0.005
    assert y7.mean() > y6.mean()


def test_the_outputs_grid_and_table(rendered):
    _, out = rendered
    from PIL import Image

    png = Image.open(out / "ladder.png")
    assert png.size[0] == 4 * 48 and png.size[1] > 2 * 36
    rows = [l for l in (out / "ladder.md").read_text(encoding="utf-8").splitlines()
            if l.startswith("| ") and not l.startswith("| rung") and "---" not in l]
    assert len(rows) == 8
    assert rows[0].startswith("| 0 Whitted: all seven |")
    for row in rows:
        seconds, rays = row.rstrip(" |").split(" | ")[-2:]
        assert float(seconds) > 0 and int(rays.replace(",", "")) > 0
