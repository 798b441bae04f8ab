"""Field types shared by the scene model: vectors, ranges, the frozen base model, and
:func:`described`, the one way a field declares its meaning, unit and equation."""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, ConfigDict, Field

Vec3 = tuple[float, float, float]
RGB = tuple[Annotated[float, Field(ge=0.0)], Annotated[float, Field(ge=0.0)],
            Annotated[float, Field(ge=0.0)]]
Positive = Annotated[float, Field(gt=0.0)]
NonNegative = Annotated[float, Field(ge=0.0)]
Unit = Annotated[float, Field(ge=0.0, le=1.0)]

VISIBLE_NM = (380.0, 780.0)


class SceneWarning(UserWarning):
    """A scene that is valid but probably not what the user meant."""


class Model(BaseModel):
    # Finite numbers only: an inf or nan in a scene is a typo, and one NaN poisons a film.
    # The one field where infinity means something (a lens face) allows it itself.
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def described(default: Any = ..., text: str = "", *, unit: str | None = None,
              eq: str | None = None, **kw: Any) -> Any:
    """``Field(default, description=text)`` with the unit and the source text's equation
    kept beside it (``unit`` and ``equation`` in the JSON Schema), so the schema and
    ``docs/scene-format.md`` say them; ``...`` as the default makes the field required."""
    extra = {k: v for k, v in (("unit", unit), ("equation", eq)) if v}
    return Field(default, description=text, json_schema_extra=extra or None, **kw)


def _nonzero(v: Vec3) -> Vec3:
    if math.sqrt(sum(c * c for c in v)) == 0.0:
        raise ValueError("must not be the zero vector")
    return v


Direction = Annotated[Vec3, AfterValidator(_nonzero)]   # a direction or normal: not zero
