"""Import colour-science without its warnings about optional packages reaching the user."""

from __future__ import annotations

import os
import warnings

os.environ.setdefault("COLOUR_SCIENCE__FILTER_USAGE_WARNINGS", "True")
os.environ.setdefault("COLOUR_SCIENCE__FILTER_RUNTIME_WARNINGS", "True")

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import colour  # noqa: E402

colour.utilities.filter_warnings(colour_runtime_warnings=True, colour_usage_warnings=True,
                                 colour_warnings=True, python_warnings=False)

__all__ = ["colour"]
