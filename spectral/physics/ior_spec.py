"""IOR specifications → models: what a scene may write for a medium's index of refraction.

A number, a model, a catalogue name or a dict (``{"model": "cauchy", ...}``), read by one
entry point, :func:`make_ior`. It sits above the models (:mod:`spectral.physics.dispersion`),
the Abbe form (:mod:`spectral.physics.abbe`) and the catalogue (:mod:`spectral.physics.glasses`),
so none of those imports another's user.

Public objects
--------------
:func:`make_ior`.
"""

from __future__ import annotations

from numbers import Real
from typing import Mapping

import numpy as np

from spectral.physics.abbe import cauchy_from_abbe
from spectral.physics.dispersion import CauchyIOR, ConstantIOR, IORModel, SellmeierIOR, _sequence
from spectral.physics.glasses import glass

__all__ = ["make_ior"]


_DICT_KEYS = {
    "constant": (("n",), ()),
    "cauchy": (("a", "b_um2"), ("c_um4",)),
    "sellmeier": (("b", "c_um2"), ()),
    "abbe": (("nd", "vd"), ()),
}


def make_ior(spec) -> IORModel:
    """One n(λ) model from any of the accepted specifications.

    Parameters
    ----------
    spec : float, model, str or dict
        - a number: :class:`ConstantIOR`;
        - a :class:`ConstantIOR`, :class:`CauchyIOR` or :class:`SellmeierIOR`: returned as is;
        - a name: the catalogue glass (:func:`spectral.physics.glasses.glass`, forgiving of case,
          spaces, dashes and underscores);
        - a dict with ``"model"`` and that model's keys:
          ``{"model": "constant", "n": ...}``,
          ``{"model": "cauchy", "a": ..., "b_um2": ..., "c_um4": ...}`` (c_um4 optional),
          ``{"model": "sellmeier", "b": [...], "c_um2": [...]}``,
          ``{"model": "abbe", "nd": ..., "vd": ...}`` (see :func:`cauchy_from_abbe`).

    Raises
    ------
    ValueError
        Naming the bad key or value. An unknown glass raises
        :class:`spectral.physics.glasses.UnknownGlassError`, a ValueError.

    Examples
    --------
    >>> make_ior({"model": "cauchy", "a": 1.5, "b_um2": 0.0042})
    CauchyIOR(a=1.5, b_um2=0.0042, c_um4=0.0)
    """
    if isinstance(spec, (ConstantIOR, CauchyIOR, SellmeierIOR)):
        return spec
    if isinstance(spec, str):
        return glass(spec)
    if isinstance(spec, Mapping):
        return _ior_from_dict(spec)
    if isinstance(spec, (Real, np.floating, np.integer)) and not isinstance(spec, bool):
        return ConstantIOR(spec)
    raise ValueError(f"IOR must be a number, a glass name, a model or a dict with 'model', got {spec!r}")


def _ior_from_dict(spec: Mapping) -> IORModel:
    if "model" not in spec:
        raise ValueError(f"IOR dict needs a 'model' key (one of {', '.join(_DICT_KEYS)}), got keys {sorted(spec)}")
    kind = spec["model"]
    key = kind.strip().lower() if isinstance(kind, str) else kind
    if key not in _DICT_KEYS:
        raise ValueError(f"IOR 'model' must be one of {', '.join(_DICT_KEYS)}, got {kind!r}")
    required, optional = _DICT_KEYS[key]
    allowed = set(required) | set(optional) | {"model"}
    for k in spec:
        if k not in allowed:
            hint = " (write b_um2, B in µm²)" if key == "cauchy" and k in ("b", "B") else ""
            raise ValueError(f"IOR model {key!r}: unknown key {k!r}{hint}; "
                             f"expected {', '.join(required + optional)}")
    for k in required:
        if k not in spec:
            raise ValueError(f"IOR model {key!r}: missing key {k!r}")
    if key == "constant":
        return ConstantIOR(spec["n"])
    if key == "cauchy":
        return CauchyIOR(spec["a"], spec["b_um2"], spec.get("c_um4", 0.0))
    if key == "sellmeier":
        return SellmeierIOR(_sequence("b", spec["b"]), _sequence("c_um2", spec["c_um2"]))
    return cauchy_from_abbe(spec["nd"], spec["vd"])
