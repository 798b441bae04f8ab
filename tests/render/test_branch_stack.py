"""The Whitted tracer's branch stack holds WHITTED_STACK entries: a tree whose events push b
branches needs 1 + (b − 1)·max_depth of them, and a render that would need more is refused
before any work instead of dropping branches without a word."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import spectral
from kernels.codes import WHITTED_STACK
from spectral.errors import UserError
from spectral.render.preflight import event_branches

GLASS_MIRROR = {"kt": 0.8, "kr": 0.2, "ior": 1.5}     # mirror + Fresnel + transmission: 3
DEEPEST = (WHITTED_STACK - 1) // 2                     # 11 for a 24-entry stack


def _scene(material: dict, depth: int, **render) -> dict:
    return {"camera": {"eye": [0, 0, 4], "look_at": [0, 0, 0]},
            "render": {"width": 8, "height": 6, "spp": 1, "max_depth": depth,
                       "background": {"type": "constant"}, **render},
            "lights": [{"type": "point", "position": [2, 3, 4], "intensity": 10.0}],
            "materials": {"m": material},
            "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1.0,
                         "material": "m"}]}


def _material(kr=0.0, kt=0.0, fresnel=True, polariser=None):
    return SimpleNamespace(kr=kr, kt=kt, fresnel=fresnel, polariser_axis=polariser)


def test_branches_of_one_event():
    assert event_branches(_material(kr=0.3, kt=0.7), True)[0] == 3
    assert event_branches(_material(kt=1.0), True)[0] == 2            # Fresnel + refraction
    assert event_branches(_material(kt=1.0), False)[0] == 1
    assert event_branches(_material(kr=0.3, kt=0.7), False)[0] == 2
    assert event_branches(_material(kr=0.3, kt=0.7, fresnel=False), True)[0] == 2
    assert event_branches(_material(kt=0.9, polariser=(0, 1, 0)), True)[0] == 1  # sheet
    assert event_branches(_material(kr=0.2, kt=0.7, polariser=(0, 1, 0)), True)[0] == 2
    assert event_branches(_material(kr=1.0), True)[0] == 1            # a mirror
    assert event_branches(_material(), True)[0] == 0                  # diffuse


@pytest.mark.parametrize("integrator", ["whitted", "both"])
def test_one_level_above_the_stack_is_refused_at_the_limit_it_renders(integrator):
    ok = spectral.render(_scene(GLASS_MIRROR, DEEPEST), integrator=integrator, photons=1000)
    assert np.all(np.isfinite(ok.xyz)) and ok.xyz.max() > 0
    with pytest.raises(UserError) as exc:
        spectral.render(_scene(GLASS_MIRROR, DEEPEST + 1), integrator=integrator)
    msg = str(exc.value)
    assert exc.value.field == "render.max_depth" and "\n" not in msg
    assert f"render.max_depth: {DEEPEST + 1} " in msg
    assert f"max_depth <= {DEEPEST}" in msg and "integrator path" in msg


def test_other_materials_options_and_integrators_are_not_refused_at_that_depth():
    deep = DEEPEST + 1
    for material in ({"kt": 1.0, "ior": 1.5}, {"kr": 1.0}, {"albedo": 0.5}):   # b <= 2
        spectral.render(_scene(material, deep))
    spectral.render(_scene(GLASS_MIRROR, deep, fresnel_split=False))   # b = 2
    spectral.render(_scene(GLASS_MIRROR, deep), integrator="path")     # no branch stack
    with pytest.raises(UserError, match="max_depth <= 23"):            # b = 2: 1 + 24 > 24
        spectral.render(_scene({"kt": 1.0, "ior": 1.5}, WHITTED_STACK))


def test_the_command_line_refuses_it_in_one_line_naming_the_file(tmp_path, capsys):
    from spectral.cli import main
    from spectral.scene import export_toml, load_scene

    path = tmp_path / "deep.toml"
    path.write_text(export_toml(load_scene(_scene(GLASS_MIRROR, 20))))
    out = tmp_path / "deep.png"
    assert main(["render", str(path), "-o", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0] and "render.max_depth: 20" in err[0]
    assert not out.exists()
