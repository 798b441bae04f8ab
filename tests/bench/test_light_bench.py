"""``spectral bench light``: the band error it judges both renderers by, LuxCore's P1 scene
rebuilt for ours, and LuxCore run in the same command where its environment exists."""

import ast
import math
import re
from pathlib import Path

import numpy as np

import pytest

from spectral.bench import light
from spectral.scene import load_scene

HAVE_LUX = (Path.home() / ".venvs" / "peer-lux" / "bin" / "python").exists()

# The record lux_p1.py prints, with the peers folder's P1 (common.py) as of December 2026.
RECORD = {"width": 512, "height": 384, "eye": [-0.5, 0.5, 6.0], "look_at": [1.6, -0.7, 0.0],
          "fov_deg": 40.0, "prism_bounds": [[-0.5, 0.0, -1.0], [0.5, 0.8660254, 1.0]],
          "laser_origin": [-4.0393, -0.8422, 0.0],
          "laser_direction": [0.94783, 0.31877, 0.0], "laser_radius": 0.04,
          "cauchy": [1.5, 0.03], "screen_kd": 0.8,
          "screen": [[3, -3, -1.5], [3, -3, 1.5], [3, 1.5, 1.5], [3, 1.5, -1.5]]}


@pytest.mark.parametrize("ratio", [1 / 16, 1 / 4, 1.0])
def test_band_error_is_the_error_against_the_truth(ratio):
    """A render and a reference of 1/ratio its samples, with independent noise: the error
    net of the reference's noise is the render's own error against the truth."""
    rng = np.random.default_rng(3)
    truth = rng.uniform(1.0, 2.0, (200, 300, 3))
    band = truth[..., 1] > 1.2
    sigma = 0.1
    img = truth + rng.normal(0.0, sigma, truth.shape)
    ref = truth + rng.normal(0.0, sigma * math.sqrt(ratio), truth.shape)
    true = np.sqrt(np.mean((img[band] - truth[band]) ** 2)) / np.sqrt(np.mean(truth[band] ** 2))
    assert light.band_error(img, ref, band, ratio) == pytest.approx(true, rel=0.02)


def test_luxcores_scene_is_ours_with_its_field_of_view_on_the_wider_side():
    data = light.lux_scene(RECORD, 20_000)
    # LuxCore's 40° spans the 512 px side; ours spans the height: tan(v/2) = tan(20°)·384/512
    assert math.tan(math.radians(data["camera"]["fov_deg"]) / 2) == pytest.approx(
        math.tan(math.radians(20.0)) * 384 / 512)
    prism, screen = data["objects"]
    assert prism["side"] == 1.0 and prism["length"] == 2.0 and prism["base_center"] == [0, 0, 0]
    assert prism["apex_deg"] == pytest.approx(60.0, abs=1e-5)          # equilateral
    assert screen["point"] == [3, -0.75, 0.0] and screen["size"] == [4.5, 3.0]
    loaded = load_scene(data)
    assert loaded.model.render.width == 512 and loaded.model.lights[0].radius == 0.04
    _, res = light._render(data, 50_000, 1)
    y = res.xyz[..., 1]
    assert np.isfinite(res.xyz).all() and (y > 0.1 * y.max()).sum() > 20   # a band, lit


def test_the_luxcore_script_runs_on_its_own():
    """lux_p1.py runs in LuxCore's environment: numpy, pyluxcore and the standard library,
    and the peers folder's common.py, nothing of this package."""
    tree = ast.parse(light.LUX_SCRIPT.read_text(encoding="utf-8"))
    names = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import)
             for a in n.names}
    names |= {n.module.split(".")[0] for n in ast.walk(tree)
              if isinstance(n, ast.ImportFrom) and n.module}
    assert names <= {"array", "json", "sys", "time", "pathlib", "numpy", "pyluxcore", "common"}


def test_a_missing_luxcore_is_said_not_failed(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(light, "LUX_ENV", str(tmp_path / "no-such-venv"))
    assert light.main(["--quick", "--size", "48x36", "--peers", "--lux-max", "0.1",
                       "--peers-dir", str(tmp_path)]) == 0
    assert "LuxCoreRender P1 (side by side): not available" in capsys.readouterr().out
    # no peers folder: its common.py (LuxCore's P1 scene) is what is missing
    assert light.main(["--quick", "--size", "48x36", "--peers", "--lux-max", "0.1",
                       "--peers-dir", str(tmp_path / "nowhere")]) == 0
    assert "not run: its script common.py was not found" in capsys.readouterr().out


def test_a_bad_lux_max_is_one_line_and_status_2(capsys):
    from spectral.cli import main

    assert main(["bench", "light", "--lux-max", "0"]) == 2
    err = capsys.readouterr().err
    assert "--lux-max" in err and "Traceback" not in err


@pytest.mark.skipif(not HAVE_LUX, reason="pyluxcore is not installed in ~/.venvs/peer-lux")
def test_luxcore_and_ours_render_its_p1_in_one_run(capsys):
    assert light.main(["--quick", "--size", "48x36", "--peers", "--lux-max", "0.64"]) == 0
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.strip().startswith("halt ")]
    errors = [float(line.split("error")[1].strip(" %")) for line in rows]
    samples = [float(re.search(r"([\d,]+) samples", line)[1].replace(",", ""))
               for line in rows]
    assert len(errors) == 4 and samples == sorted(samples)
    # LuxCore halts on time, so a loaded machine may give two halts the same samples, and
    # one band's error scatters by ~20 %: compare the ends, ≥ 2× the samples apart
    # (expected error ratio ≤ 0.71).
    if samples[-1] >= 2 * samples[0]:
        assert errors[-1] < errors[0]
    assert "time to a clean band on LuxCore's P1: ours" in out


def test_json_gives_the_rates_and_the_time_to_a_clean_band(capsys):
    import json

    from spectral.cli import main

    assert main(["bench", "light", "--json", "--quick", "--size", "48x36", "--clean",
                 "0.5"]) == 0
    records = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    rates = [r for r in records if r["who"] == "ours newton-prism (P1)"]
    assert sorted(r["threads"] for r in rates)[0] == 1      # and all threads, if more
    assert all(r["photons_per_s"] > 0 and {"load_before", "load_after"} <= set(r)
               for r in rates)
    clean = [r for r in records if r["who"].endswith("time to a clean band")]
    assert len(clean) == 1 and clean[0]["seconds"] > 0     # 50 %: clean at once
