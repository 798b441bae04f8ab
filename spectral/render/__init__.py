"""Rendering: a plan of units (:mod:`.plan`), the film they merge into (:mod:`.film`), where
they run (:mod:`.executors`), THE loop that runs them (:mod:`.driver`), checkpoints, results
and animations (files are written by :mod:`spectral.output`).

``spectral.render(scene, ...)`` is :func:`spectral.render.api.render`: this package is
callable, so the top-level function and the subpackage share the name.
"""

import sys
import types

from spectral.render.api import render
from spectral.render.driver import StopSignal
from spectral.render.plan import RenderPlan, make_plan
from spectral.render.result import RenderResult

__all__ = ["render", "RenderResult", "RenderPlan", "make_plan", "StopSignal"]


class _CallableModule(types.ModuleType):
    """``spectral.render`` is both this package and the function that renders; importing a
    submodule binds the package to the name, so the package forwards calls to the function."""

    def __call__(self, *args, **kwargs):
        return render(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
