"""``docs/scene-format.md``, generated from the scene model: one table per TOML section.

Every row comes from the model's own declaration (:mod:`spectral.scene.schema`): the
field, its type and range, unit, default, meaning and the source text's equation, so the
page says what validation enforces. ``python -m spectral.scene.docs [PATH]`` rewrites the
page; a test fails when the committed page differs from :func:`scene_format_page`.
"""

from __future__ import annotations

import sys
from pathlib import Path

from spectral.output import write_text
from spectral.scene.schema import bounds_text, raw_schema
from spectral.scene.toml_writer import value

PAGE = Path("docs") / "scene-format.md"

# (definition, heading: where the table sits in a scene file)
SECTIONS = (
    ("Scene", "The file: top-level tables"),
    ("SceneInfo", "`[scene]`"),
    ("Camera", "`[camera]`"),
    ("Render", "`[render]`"),
    ("Background", "`[render.background]`"),
    ("Material", "`[materials.NAME]`, or an object's inline `material = {...}`"),
    ("SpectrumTable", "A spectrum table, e.g. `spectrum = {blackbody_K = 3200}`"),
    ("CheckerTexture", "`texture = {type = \"checker\", ...}`"),
    ("ImageTexture", "`texture = {type = \"image\", ...}`"),
    ("Transform", "An object's `transform = {...}`"),
    *((cls, f"`[[objects]]` type = \"{tag}\"") for cls, tag in (
        ("Sphere", "sphere"), ("Plane", "plane"), ("Box", "box"), ("Prism", "prism"),
        ("Lens", "lens"), ("MeshObject", "mesh"))),
    *((cls, f"`[[lights]]` type = \"{tag}\"") for cls, tag in (
        ("PointLight", "point"), ("SpotLight", "spot"), ("DirectionalLight", "directional"),
        ("AreaLight", "area"), ("BeamLight", "beam"))),
)

INTRO = """\
# The scene format

<!-- Generated from the scene model by `python -m spectral.scene.docs`; do not edit. -->

A scene is a TOML file (or a dict of the same shape, or TOML text) validated by the
pydantic model of `spectral/scene/`; `spectral schema` prints the same declarations as a
JSON Schema. Every mistake is one line naming the file, the field and the value.

Conventions: right-handed coordinates, Y up, lengths in metres, angles in degrees unless a
field says otherwise, wavelengths in nm (the visible range 380-780 nm). A light's spectrum
is a shape of unit luminance (Y = 1) scaled by the light's own quantity: a point or spot
light's `intensity` in W/sr, a directional light's `irradiance` in W/m², an area light's
`radiance` in W/(m²·sr), a beam's `power` in W. A spectrum is a name (`"D65"`, `"A"`,
`"E"`, `"white"`), a number (flat), or a [spectrum table](#SpectrumTable); where a colour
is asked for, an sRGB triple `[r, g, b]` (display-encoded, 0 to 1) also works.

Equations are those of the source text (see `shared/DESIGN.md`): (1) Phong specular
`Is = I·Ks·cos^p α`; (2) Lambert `Id = I·Kd·cos θ`; (4) ambient `Ia·Ka`; (5) distance
`1/(R + k)`; (6) vertex normals; (10) Snell `n1·sin α1 = n2·sin α2`; (11) Whitted
`I = Ka·Ia·C + Kd·Id·C + Ks·Is + Kr·Ir + Kt·It`.
"""


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _ref(p: dict) -> str:
    name = p["$ref"].rsplit("/", 1)[-1]
    return f"[{name}](#{name})"


def type_text(p: dict) -> str:
    """A property's type in words: ``number``, ``[number, number, number]``, links to
    the tables of nested models, alternatives joined by "or"."""
    if "$ref" in p:
        return _ref(p)
    for key in ("anyOf", "oneOf"):
        if key in p:
            return " or ".join(type_text(s) for s in p[key] if s.get("type") != "null")
    if "const" in p:
        return value(p["const"])
    if "enum" in p:
        return " or ".join(value(v) for v in p["enum"])
    kind = p.get("type", "any")
    if kind == "array" and "prefixItems" in p:
        return "[" + ", ".join(type_text(s) for s in p["prefixItems"]) + "]"
    if kind == "array":
        return "list of " + type_text(p.get("items", {}))
    if kind == "object" and isinstance(p.get("additionalProperties"), dict):
        return "table of " + type_text(p["additionalProperties"])
    return {"object": "table", "boolean": "true or false"}.get(kind, kind)


def _default(p: dict, required: bool) -> str:
    if required:
        return "required"
    if "default" not in p or p["default"] is None:
        return "none"
    d = p["default"]
    if isinstance(d, dict) and d:
        return "see its table"
    return f"`{value(d)}`"


def _row(name: str, p: dict, required: bool) -> str:
    kind = type_text(p)
    if bounds := bounds_text(p):
        kind += f" ({bounds})"
    cells = (f"`{name}`", kind, p.get("unit", ""), _default(p, required),
             p.get("description", ""), p.get("equation", ""))
    return "| " + " | ".join(_cell(c) for c in cells) + " |"


def section(name: str, heading: str, schema: dict) -> str:
    """One definition's table under its heading, with an anchor named after it."""
    intro = _cell(schema.get("description", ""))
    lines = [f'<a id="{name}"></a>', "", f"## {heading}", ""]
    if intro:
        lines += [intro, ""]
    lines += ["| field | type | unit | default | meaning | eq. |",
              "| --- | --- | --- | --- | --- | --- |"]
    required = set(schema.get("required", []))
    props = sorted(schema.get("properties", {}).items(), key=lambda kv: kv[0] != "type")
    lines += [_row(k, p, k in required) for k, p in props]  # type first, as scenes write it
    return "\n".join(lines) + "\n"


def scene_format_page() -> str:
    """The text of ``docs/scene-format.md``: every definition of the schema, in the order
    of :data:`SECTIONS` (any definition not listed there follows, so none is left out)."""
    schema = raw_schema()
    defs = dict(schema.get("$defs", {}))
    defs["Scene"] = {k: v for k, v in schema.items() if k != "$defs"}
    order = [(n, h) for n, h in SECTIONS if n in defs]
    order += [(n, f"`{n}`") for n in sorted(defs) if n not in dict(SECTIONS)]
    return "\n".join([INTRO] + [section(n, h, defs[n]) for n, h in order])


def main(argv: list[str] | None = None) -> int:
    """Write the page (to ``argv[0]``, default ``docs/scene-format.md``)."""
    args = sys.argv[1:] if argv is None else argv
    path = write_text(Path(args[0]) if args else PAGE, scene_format_page())
    print(path)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
