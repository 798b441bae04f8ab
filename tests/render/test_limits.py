"""The library checks its arguments with the command line's rules and messages, and refuses
up front what the machine's memory cannot hold (``spectral.render``, ``spectral.raster``,
``spectral.trace_path``)."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import spectral
from spectral import limits
from spectral.errors import ParameterError, UserError
from spectral.geometry.meshes import icosphere

ROOT = Path(__file__).resolve().parents[2]

RENDER_CASES = [
    # (keyword, value, flag, flag text)
    ("spp", 0, "--spp", "0"),
    ("spp", -4, "--spp", "-4"),
    ("size", (0, 0), "--size", "0x0"),
    ("size", (100000, 100000), "--size", "100000x100000"),
    ("seed", -1, "--seed", "-1"),
    ("threads", -1, "--threads", "-1"),
    ("photons", 2 ** 31, "--photons", str(2 ** 31)),
    ("exposure", float("nan"), "--exposure", "nan"),
    ("exposure", float("inf"), "--exposure", "inf"),
    ("time_budget", float("nan"), "--time", "nan"),
]


@pytest.mark.parametrize("key, value, flag, text", RENDER_CASES,
                         ids=[f"{c[0]}={c[1]}" for c in RENDER_CASES])
def test_render_refuses_what_the_cli_refuses_with_the_same_words(key, value, flag, text):
    with pytest.raises(ParameterError) as info:
        spectral.render("whitted", **{key: value})
    err = info.value
    assert isinstance(err, UserError) and err.parameter == key
    p = subprocess.run([sys.executable, "-m", "spectral", "render", "whitted", flag, text,
                        "--quiet"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    line = p.stderr.strip()
    assert line == f"spectral render: error: {err.as_flag(flag)}"
    assert str(err).replace(key, flag, 1).split(" (got")[0] in line


def test_the_scenes_own_values_are_checked_too():
    # 8 photons per pixel by default (whitted.toml names none): a 16384x16384 light render
    # would need 2^31 of them, which the kernels' 32-bit photon index cannot count
    with pytest.raises(ParameterError, match="photons"):
        spectral.render("whitted", integrator="light", size=(16384, 16384))


def test_memory_is_checked_before_anything_is_allocated(monkeypatch):
    monkeypatch.setattr(limits, "machine_memory", lambda: 2 ** 30)     # a 1 GiB machine
    t0 = time.perf_counter()
    with pytest.raises(limits.MemoryLimitError) as info:
        spectral.render("whitted", size=(8000, 8000))
    assert time.perf_counter() - t0 < 5.0
    msg = str(info.value)
    # two float64 films' worth at least: 8000² × (32 + 32) bytes = 3.8 GiB
    need = float(msg.split("needs ")[1].split(" GiB")[0])
    assert need >= 8000 * 8000 * 64 / 2 ** 30 and "this machine has 1.0 GiB" in msg
    assert info.value.parameter == "size"
    with pytest.raises(limits.MemoryLimitError, match="size"):
        spectral.raster(icosphere(0), size=(8000, 8000))


def test_absurd_unit_counts_are_refused_before_the_plan_is_made():
    t0 = time.perf_counter()
    with pytest.raises(ParameterError, match="photon_batch"):
        spectral.render("newton-prism", photons=2 ** 31 - 1, photon_batch=1)
    with pytest.raises(ParameterError, match="spp_per_pass"):
        spectral.render("whitted", size=(4096, 4096), spp=10 ** 6, spp_per_pass=1)
    assert time.perf_counter() - t0 < 5.0


@pytest.mark.parametrize("kw, name", [({"ssaa": 0}, "ssaa"), ({"ssaa": 17}, "ssaa"),
                                      ({"size": (0, 4)}, "size"), ({"shading": "toon"}, "shading"),
                                      ({"size": (40000, 10)}, "size")])
def test_raster_checks_its_arguments(kw, name):
    with pytest.raises(ParameterError) as info:
        spectral.raster(icosphere(0), **kw)
    assert info.value.parameter == name


@pytest.mark.parametrize("args, kw, name", [
    (((1, 2), (1, 0, 0), 550.0), {}, "origin"),
    (((0, 0, 5), (0, 0, 0), 550.0), {}, "direction"),
    (((0, 0, 5), (0, 0, -1), 1000.0), {}, "wavelength_nm"),
    (((0, 0, 5), (0, 0, -1), float("nan")), {}, "wavelength_nm"),
    (((0, 0, 5), (0, 0, -1), 550.0), {"max_events": 0}, "max_events"),
    (((0, 0, 5), (0, 0, -1), 550.0), {"branch": "sideways"}, "branch"),
    (((0, 0, 5), (0, 0, -1), 550.0), {"precision": "float16"}, "precision"),
])
def test_trace_path_checks_its_arguments_before_packing(args, kw, name):
    with pytest.raises(ParameterError) as info:
        spectral.trace_path("bench-prism", *args, **kw)
    assert info.value.parameter == name


def test_limits_rules():
    assert limits.integer("n", np.int64(3)) == 3
    for bad in (True, 1.5, "2", 0):
        with pytest.raises(ParameterError):
            limits.integer("n", bad)
    assert limits.exposure("e", "AUTO") == "auto" and limits.exposure("e", -2) == -2.0
    with pytest.raises(ParameterError, match='"auto"'):
        limits.exposure("e", "bright")
    assert limits.vector3("v", "123") == (1.0, 2.0, 3.0)     # any three numbers
    with pytest.raises(ParameterError, match="three finite numbers"):
        limits.vector3("v", (1.0, float("inf"), 0.0))
