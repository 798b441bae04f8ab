"""Import colour-science without its warnings about optional packages reaching the user, and
without its plotting package until something uses it.

colour's ``__init__`` imports ``colour.plotting``, and with it matplotlib's pyplot: about
0.5 s of every command's start, for figures this project never draws through colour (its
plots import matplotlib themselves). A stand-in module takes the name first and imports the
real one at its first attribute access, so ``colour.plotting`` still works for whoever asks.
"""

from __future__ import annotations

import gc
import importlib
import os
import sys
import types
import warnings

os.environ.setdefault("COLOUR_SCIENCE__FILTER_USAGE_WARNINGS", "True")
os.environ.setdefault("COLOUR_SCIENCE__FILTER_RUNTIME_WARNINGS", "True")


class _LazyModule(types.ModuleType):
    """A module imported at its first attribute access (then it is the real one's copy)."""

    def __getattr__(self, name: str):
        if sys.modules.get(self.__name__) is self:
            del sys.modules[self.__name__]
        real = importlib.import_module(self.__name__)
        self.__dict__.update(real.__dict__)
        return getattr(real, name)


if "colour" not in sys.modules and "colour.plotting" not in sys.modules:
    sys.modules["colour.plotting"] = _LazyModule("colour.plotting")

# colour's import makes some 10^5 objects; collecting them as they come costs more than the
# collections find, so the collector waits for the import
_was_enabled = gc.isenabled()
gc.disable()
try:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import colour  # noqa: E402
finally:
    if _was_enabled:
        gc.enable()

colour.utilities.filter_warnings(colour_runtime_warnings=True, colour_usage_warnings=True,
                                 colour_warnings=True, python_warnings=False)

__all__ = ["colour"]
