"""The README's tutorial and library example say what the code does.

- The tutorial's TOML blocks, taken one after another, are the step files it renders
  (``scenes/tutorial/``) and, all of them, the built-in ``prism-on-table``;
- the library example of "Using it" runs as written and its ``replace`` calls do what the
  comments say. (The ``sh`` commands run in tests/cli/test_readme.py.)
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

from spectral.errors import SceneError
from spectral.scene import builtin, load_scene

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
STEPS = [ROOT / "scenes" / "tutorial" / "prism-1-room.toml",
         ROOT / "scenes" / "tutorial" / "prism-2-glass.toml",
         builtin.find("prism-on-table")]


def _section(title: str) -> str:
    start = README.index(f"\n## {title}")
    end = README.find("\n## ", start + 1)
    return README[start:end if end > 0 else len(README)]


def test_each_step_file_is_the_readme_blocks_so_far():
    blocks = re.findall(r"```toml\n(.*?)```", _section("Tutorial: a prism on a table"), re.S)
    assert len(blocks) == len(STEPS)
    for k, path in enumerate(STEPS):
        written = tomllib.loads("\n".join(blocks[:k + 1]))
        assert written == tomllib.loads(path.read_text(encoding="utf-8")), path.name


def test_the_tutorial_renders_each_step_file():
    commands = re.findall(r"^spectral render (\S+)", _section("Tutorial: a prism on a table"),
                          re.M)
    for path in STEPS[:2]:
        assert f"scenes/tutorial/{path.name}" in commands
    assert "prism-on-table" in commands


def test_the_library_example_runs_as_written(tmp_path, monkeypatch):
    code = re.findall(r"```python\n(.*?)```", _section("Using it"), re.S)[0]
    monkeypatch.chdir(tmp_path)
    names: dict = {}
    exec(compile(code, "README.md", "exec"), names)
    scene, flint, small = names["scene"], names["flint"], names["small"]
    assert (tmp_path / "prism.png").is_file()
    assert names["xyz"].shape == (180, 240, 3)
    assert flint.model.materials["prism"].ior == "N-SF11"
    assert flint.model.objects[0].apex_deg == 45.0
    assert small.model.render.spp == 1 and small.model.render.photons == 100_000
    # everything else as in the scene it was copied from
    assert flint.model.lights == scene.model.lights and flint.model.camera == scene.model.camera
    assert scene.model.objects[0].apex_deg == 60.0


def test_the_example_error_message_is_the_one_replace_gives():
    with pytest.raises(SceneError) as exc:
        load_scene("newton-prism").replace({"objects.0.apex_deg": 200.0})
    assert str(exc.value).startswith(f"{builtin.find('newton-prism')}: objects[0].apex_deg: ")
    assert "/newton-prism.toml: objects[0].apex_deg: " in _section("Using it")
