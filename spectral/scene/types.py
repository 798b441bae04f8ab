"""Field types shared by the scene model: vectors, ranges, the frozen base model."""

from __future__ import annotations

import math
from typing import Annotated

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
    model_config = ConfigDict(extra="forbid", frozen=True)


def _nonzero(v: Vec3) -> Vec3:
    if math.sqrt(sum(c * c for c in v)) == 0.0:
        raise ValueError("must not be the zero vector")
    return v


Direction = Annotated[Vec3, AfterValidator(_nonzero)]   # a direction or normal: not zero
