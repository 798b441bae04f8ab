"""The command line as a user meets it: exit statuses, one-line errors, files written whole."""

import json
import os
import subprocess
import sys
import venv
from pathlib import Path

import numpy as np
import pytest

from spectral.scene import builtin as scenes

ROOT = Path(__file__).resolve().parents[2]


def run(*args, cwd=None, env=None):
    return subprocess.run([sys.executable, "-m", "spectral", *args], capture_output=True,
                          text=True, cwd=cwd or ROOT, env=env, timeout=600)


def _one_error_line(p):
    assert p.returncode == 2, p.stderr
    lines = [l for l in p.stderr.splitlines() if l.strip()]
    assert len(lines) == 1, p.stderr
    assert "Traceback" not in p.stderr
    return lines[0]


def test_help_lists_subcommands():
    p = run("--help")
    assert p.returncode == 0
    for sub in ("render", "scenes", "validate", "schema", "bench"):
        assert sub in p.stdout


def test_scenes_lists_every_builtin_with_a_description():
    p = run("scenes")
    assert p.returncode == 0
    lines = p.stdout.strip().splitlines()
    assert [l.split()[0] for l in lines] == scenes.names()
    assert all(len(l.split(None, 1)) == 2 for l in lines)


def test_validate_prints_summary():
    p = run("validate", "whitted")
    assert p.returncode == 0
    assert "camera" in p.stdout and "objects  3" in p.stdout


def test_validate_missing_file_exits_2_naming_it():
    line = _one_error_line(run("validate", "/no/such/file.toml"))
    assert "/no/such/file.toml" in line


def test_validate_bad_value_names_file_field_value(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('[materials.g]\nkt = 1.0\nior = 0.5\n'
                 '[[objects]]\ntype = "sphere"\nradius = 1.0\nmaterial = "g"\n')
    line = _one_error_line(run("validate", str(f)))
    assert str(f) in line and "materials.g.ior" in line and "0.5" in line


def test_schema_is_json():
    p = run("schema")
    assert p.returncode == 0
    schema = json.loads(p.stdout)
    assert schema["title"] == "spectral scene"


def test_bad_size_is_one_line():
    line = _one_error_line(run("render", "whitted", "--size", "12by4"))
    assert "12by4" in line


def test_render_writes_png_npy_json_and_nothing_partial(tmp_path):
    out = tmp_path / "w.png"
    p = run("render", "whitted", "--size", "32x24", "--spp", "2", "-o", str(out), "--quiet")
    assert p.returncode == 0, p.stderr
    assert out.exists() and out.with_suffix(".npy").exists()
    meta = json.loads(out.with_suffix(".json").read_text())
    assert meta["width"] == 32 and meta["spp"] == 2 and meta["rays_traced"] > 0
    xyz = np.load(out.with_suffix(".npy"))
    assert xyz.shape == (24, 32, 3) and np.isfinite(xyz).all()
    assert not list(tmp_path.glob("*.part"))


def test_render_to_non_png_writes_nothing(tmp_path):
    out = tmp_path / "w.jpg"
    line = _one_error_line(run("render", "whitted", "--size", "8x8", "-o", str(out)))
    assert "png" in line
    assert not list(tmp_path.iterdir())


def test_unknown_scene_name():
    line = _one_error_line(run("render", "whitteddd"))
    assert "whitteddd" in line


def test_no_colour_science_warnings_reach_the_user():
    code = "import spectral.physics.colour, spectral.physics.rgb_spectra; spectral.physics.rgb_spectra.reflectance_from_srgb([0.2, 0.5, 0.7])"
    p = subprocess.run([sys.executable, "-W", "default", "-c", code], capture_output=True,
                       text=True, cwd=ROOT)
    assert p.returncode == 0
    assert "Warning" not in p.stderr, p.stderr


@pytest.mark.slow
def test_fresh_virtual_environment_installs_and_runs(tmp_path):
    """pip install . into a new venv (dependencies from this machine's site-packages, so no
    download), then the console script works from another directory."""
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(system_site_packages=True, with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    inst = subprocess.run([str(py), "-m", "pip", "install", "--no-deps",
                           "-q", str(ROOT)], capture_output=True, text=True, timeout=600)
    assert inst.returncode == 0, inst.stderr
    exe = env_dir / "bin" / "spectral"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    p = subprocess.run([str(exe), "scenes"], capture_output=True, text=True, cwd=tmp_path,
                       env=env)
    assert p.returncode == 0, p.stderr
    assert "whitted" in p.stdout and "newton-prism" in p.stdout
    p = subprocess.run([str(exe), "validate", "/no/such/file.toml"], capture_output=True,
                       text=True, cwd=tmp_path, env=env)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1
    assert "/no/such/file.toml" in p.stderr


def test_negative_vector_options_parse():
    p = run("trace", "bench-prism", "--origin", "-1,-0.29,0", "--direction", "0.884,0.467,0",
            "--wavelength", "589.3", "--json")
    assert p.returncode == 0, p.stderr
    events = json.loads(p.stdout)
    events = events.get("events", events) if isinstance(events, dict) else events
    assert [e["kind"] for e in events][:2] == ["refract", "refract"]


def test_animation_time_budget_and_checkpoints_mean_what_they_mean_for_a_still(
        tmp_path, capsys):
    from spectral.cli import main

    out = tmp_path / "a.png"
    args = ["render", "whitted", "--frames", "2", "--sweep", "camera-orbit:90", "--size",
            "24x16", "--spp", "4", "-o", str(out), "--quiet", "--checkpoint"]
    assert main(args + ["--time", "1e-9"]) == 0, capsys.readouterr().err
    spp = [json.loads((tmp_path / f"a_000{i}.json").read_text())["spp"] for i in (0, 1)]
    assert spp == [1, 1]                           # the budget spent: first passes only
    assert (tmp_path / "a_0000.ckpt").exists() and (tmp_path / "a_0001.ckpt").exists()
    capsys.readouterr()
    assert main(args) == 2                         # a fresh run would overwrite them
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "a_0000.ckpt" in err[0]
    assert main(args + ["--resume"]) == 0, capsys.readouterr().err
    spp = [json.loads((tmp_path / f"a_000{i}.json").read_text())["spp"] for i in (0, 1)]
    assert spp == [4, 4]
