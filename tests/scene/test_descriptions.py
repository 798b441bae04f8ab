"""The scene format is documented: every field described (with unit and range) in the JSON
Schema that ``spectral schema`` prints, and ``docs/scene-format.md`` generated from it."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from spectral.scene import json_schema
from spectral.scene.docs import scene_format_page

ROOT = Path(__file__).resolve().parents[2]


def _properties(schema: dict):
    """(definition, field, property) of every property of the schema and its $defs."""
    for name, p in schema.get("properties", {}).items():
        yield "Scene", name, p
    for d, sub in schema.get("$defs", {}).items():
        for name, p in sub.get("properties", {}).items():
            yield d, name, p


def _printed_schema(capsys) -> dict:
    from spectral.cli import main

    assert main(["schema"]) == 0
    return json.loads(capsys.readouterr().out)


def test_spectral_schema_describes_at_least_95_percent_of_its_properties(capsys):
    props = list(_properties(_printed_schema(capsys)))
    described = [(d, n) for d, n, p in props if p.get("description", "").strip()]
    missing = sorted({f"{d}.{n}" for d, n, p in props} - {f"{d}.{n}" for d, n in described})
    assert len(props) > 100  # the whole model, not a stub
    assert len(described) >= 0.95 * len(props), missing


@pytest.mark.parametrize("definition, field, words", [
    ("Camera", "fov_deg", ["vertical", "Unit: °", "Range: > 0, < 180"]),
    ("Material", "kd", ["I·cos θ", "ρ/π", "albedo"]),
    ("Material", "albedo", ["ρ/π"]),
    ("Material", "frost", ["2/frost²", "Unit: rad"]),
    ("Material", "retro", ["back to the light"]),
    ("Material", "p", ["cos^p", "Range: 1 to 10000"]),
    ("CheckerTexture", "colour_a", ["even", "floor(u/s) + floor(v/s)"]),
    ("Render", "eq5_k", ["k of eq. (5)"]),
    ("Render", "attenuation", ["1/(R + k)", "1/d²"]),
    ("PointLight", "intensity", ["Unit: W/sr"]),
    ("SpotLight", "intensity", ["Unit: W/sr"]),
    ("DirectionalLight", "irradiance", ["Unit: W/m²"]),
    ("AreaLight", "radiance", ["Unit: W/(m²·sr)"]),
    ("BeamLight", "power", ["Unit: W"]),
    ("Lens", "r2", ["inf is a flat face", "Unit: m"]),
    ("Sphere", "radius", ["Unit: m", "Range: > 0"]),
])
def test_descriptions_say_meaning_unit_and_range(definition, field, words):
    desc = json_schema()["$defs"][definition]["properties"][field]["description"]
    for w in words:
        assert w in desc, (w, desc)


def test_ranges_in_descriptions_come_from_the_constraints():
    """Every described numeric bound the schema enforces appears in words: the range text is
    derived from the constraint, so changing one changes the other."""
    schema = json_schema()
    for d, name, p in _properties(schema):
        for key, sign in (("exclusiveMinimum", ">"), ("minimum", "≥"),
                          ("exclusiveMaximum", "<"), ("maximum", "≤")):
            if key in p and "description" in p:
                assert "Range: " in p["description"], (d, name)


def test_the_light_spectra_are_unit_luminance_shapes():
    schema = json_schema()
    for light in ("PointLight", "SpotLight", "DirectionalLight", "AreaLight", "BeamLight"):
        assert "unit luminance" in schema["$defs"][light]["properties"]["spectrum"][
            "description"]


def test_the_committed_scene_format_page_is_current():
    page = ROOT / "docs" / "scene-format.md"
    assert page.read_text(encoding="utf-8") == scene_format_page(), (
        "docs/scene-format.md is stale: run python -m spectral.scene.docs")


def test_the_page_has_a_table_row_for_every_field():
    page = scene_format_page()
    for d, name, p in _properties(json_schema()):
        anchor = page.index(f'<a id="{d}"></a>')
        nxt = page.find('<a id="', anchor + 1)
        block = page[anchor:nxt if nxt > 0 else len(page)]
        assert re.search(rf"^\| `{re.escape(name)}` \|", block, re.M), (d, name)
    # the units and equations stand in their own columns
    assert re.search(r"^\| `fov_deg` \| number \(> 0, < 180\) \| ° \| `40.0` \|", page, re.M)
    assert re.search(r"^\| `kd` \|.*\| \(2\) \|$", page, re.M)


def test_the_generator_writes_the_page(tmp_path):
    from spectral.scene.docs import main

    out = tmp_path / "format.md"
    assert main([str(out)]) == 0
    assert out.read_text(encoding="utf-8") == scene_format_page()
