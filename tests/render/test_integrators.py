"""The integrator registry: every place that depends on an integrator reads the one table,
and an unknown name is refused everywhere."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

import spectral
from spectral import integrators
from spectral.errors import CheckpointError, ParameterError, SceneError
from spectral.integrators import CAMERA, PASS, PHOTON, Integrator
from spectral.render.plan import make_plan

PLAN = dict(spp=4, photons=1000, seed=0, tile=16, scene_hash="x")


@pytest.mark.parametrize("name", integrators.NAMES)
def test_plans_have_the_declared_tracks_in_order(name):
    spec = integrators.integrator(name)
    plan = make_plan(40, 24, integrator=name, **PLAN)
    assert [t.name for t in plan.tracks] == [k.name for k in spec.tracks]
    for t, kind in zip(plan.tracks, spec.tracks):
        assert t.photons == (kind.cut == PHOTON)
        assert len(t.regions) == (6 if kind.cut == CAMERA else 1)   # 40x24 in 16 px tiles
        if kind.cut == PHOTON:
            assert t.photon_mode == spec.photon_mode and t.total == 1000
        if kind.cut == PASS:
            assert len(t.steps) == 4 and t.per_step == 1000


def test_the_scene_model_and_the_command_line_offer_the_registry_names():
    from spectral.cli import build_parser
    from spectral.scene.schema import raw_schema

    prop = raw_schema()["$defs"]["Render"]["properties"]["integrator"]
    assert tuple(prop["enum"]) == integrators.NAMES
    for name in integrators.NAMES:
        assert f"{name} (" in prop["description"]
        scene = spectral.load_scene("whitted", {"render": {"integrator": name}})
        assert scene.model.render.integrator == name
    render_cmd = build_parser()._subparsers._group_actions[0].choices["render"]
    action = next(a for a in render_cmd._actions if a.dest == "integrator")
    assert tuple(action.choices) == integrators.NAMES


def test_an_unknown_integrator_is_refused_everywhere(tmp_path, capsys):
    from spectral.cli import main

    with pytest.raises(ParameterError, match="integrator"):
        integrators.integrator("whitted2")
    with pytest.raises(ParameterError, match="integrator"):
        make_plan(8, 8, integrator="whitted2", **PLAN)
    with pytest.raises(ParameterError, match="integrator"):
        spectral.render("whitted", integrator="whitted2", size=(8, 8), spp=1)
    with pytest.raises(SceneError, match="render.integrator"):
        spectral.load_scene("whitted", {"render": {"integrator": "whitted2"}})
    with pytest.raises(ParameterError, match="track"):
        integrators.track_kind("whitted2")
    with pytest.raises(SystemExit) as exc:    # argparse's choices: status 2, one line
        main(["render", "whitted", "--integrator", "whitted2", "-o", str(tmp_path / "x.png")])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "whitted2" in err[0]


def test_a_checkpoint_of_an_unknown_track_is_refused_in_one_line(tmp_path):
    from spectral.render.checkpoint import read_checkpoint, write_checkpoint
    from spectral.render.film import Progress

    plan = make_plan(8, 8, integrator="whitted", **PLAN)
    ck = write_checkpoint(tmp_path / "a.ckpt", Progress(plan), seconds=0.0)
    blob = ck.read_bytes()
    # the same length, so only the name differs, and a checksum that matches it
    forged = blob.replace(b'"name":"whitted"', b'"name":"whittee"')
    forged = forged[:-32] + hashlib.sha256(forged[:-32]).digest()
    ck.write_bytes(forged)
    with pytest.raises(CheckpointError, match="malformed.*whittee"):
        read_checkpoint(ck)


def test_warm_kernels_loads_each_tracks_own_module(monkeypatch):
    from spectral.device import runtime
    from spectral.render.executors import warm_kernels

    loaded = []
    monkeypatch.setattr(runtime.wp, "load_module", lambda m, device: loaded.append(m.name))
    want = {"whitted": {"kernels.whitted"}, "path": {"kernels.path_trace"},
            "light": {"kernels.light_trace"}, "sppm": {"kernels.photon_map"},
            "both": {"kernels.whitted", "kernels.light_trace"},
            "path+light": {"kernels.path_trace", "kernels.light_trace"}}
    assert set(want) == set(integrators.NAMES)
    for name, modules in want.items():
        loaded.clear()
        warm_kernels(make_plan(8, 8, integrator=name, **PLAN), "cpu")
        assert set(loaded) == modules, name


def test_a_new_integrator_declared_once_renders(monkeypatch):
    """One entry in the table, and the API, the plan and the runner all take it: a twin of
    path tracing renders the same image as path tracing."""
    twin = Integrator("path-twin", "path tracing again", (integrators.PATH,))
    monkeypatch.setitem(integrators.INTEGRATORS, twin.name, twin)
    kw = dict(size=(16, 12), spp=2, threads=1)
    a = spectral.render("whitted", integrator="path-twin", **kw)
    b = spectral.render("whitted", integrator="path", **kw)
    assert a.extra["integrator"] == "path-twin"
    assert np.array_equal(a.xyz, b.xyz) and a.rays == b.rays
    assert json.dumps(a.metadata()["integrator"]) == '"path-twin"'
