"""Named media: index-of-refraction models with their source and range of validity.

Names are forgiving: case, spaces, dashes and underscores are ignored, and each glass has
aliases, so ``"N-BK7"``, ``"nbk7"`` and ``"bk7"`` are the same entry.

Public objects
--------------
- :data:`GLASSES`: canonical name -> :class:`Glass` (model, source, valid_range_nm, aliases).
- :func:`glass`: name -> model; :class:`UnknownGlassError` lists close matches.
- :func:`glass_names`, :func:`describe`.

References
----------
- [SHADING] The lecture on surface shading methods the project implements: vacuum 1, air
  1.00029, water 1.33, light crown 1.52, heavy crown 1.65; glass 1.53 at 400 nm to 1.51 at
  700 nm.
- [SCHOTT] SCHOTT AG, Optical Glass data sheets, Zemax catalogue (2017): N-BK7, N-SF11, F2.
- [Malitson1965] I. H. Malitson, "Interspecimen comparison of the refractive index of fused
  silica", J. Opt. Soc. Am. 55, 1205-1209 (1965), doi:10.1364/JOSA.55.001205.
- [Daimon2007] M. Daimon and A. Masumura, "Measurement of the refractive index of distilled
  water from the near-infrared region to the ultraviolet region", Appl. Opt. 46, 3811-3820
  (2007), doi:10.1364/AO.46.003811.
- [Peter1923] F. Peter, "Über Brechungsindizes und Absorptionskonstanten des Diamanten
  zwischen 644 und 226 mμ", Z. Phys. 15, 358-368 (1923).
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass

from spectral.physics.abbe import abbe_number
from spectral.physics.dispersion import (
    FRAUNHOFER_NM,
    ConstantIOR,
    IORModel,
    SellmeierIOR,
    cauchy_through,
)

__all__ = ["Glass", "GLASSES", "UnknownGlassError", "glass", "glass_names", "describe"]


class UnknownGlassError(KeyError, ValueError):
    """A glass name that is not in the catalogue; the message lists close matches.

    A ValueError (a bad input value) and a KeyError (a failed look-up) at once.
    """

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


@dataclass(frozen=True)
class Glass:
    """One catalogue entry.

    Attributes
    ----------
    name : str
        Canonical name, e.g. ``"N-BK7"``.
    model : ConstantIOR, CauchyIOR or SellmeierIOR
        n(λ), λ in nm at the API.
    source : str
        Where the numbers come from (a reference key and a short note).
    valid_range_nm : (float, float)
        Wavelength range in nm over which the source vouches for the model.
    aliases : tuple of str
        Other names that find this entry.
    """

    name: str
    model: IORModel
    source: str
    valid_range_nm: tuple[float, float]
    aliases: tuple[str, ...] = ()


_VISIBLE_NM = (380.0, 780.0)

_ENTRIES = (
    Glass("vacuum", ConstantIOR(1.0), "exact; [SHADING] lists 1", (0.0, math.inf)),
    Glass("air", ConstantIOR(1.00029), "[SHADING]: 1.00029, constant (no dispersion)", _VISIBLE_NM),
    Glass(
        "water",
        # 3-term refit of the published 4-term formula (|Δn| < 1e-8 over 360-830 nm), so that it
        # packs into the 6-coefficient params(): published B = (5.684027565e-1, 1.726177391e-1,
        # 2.086189578e-2, 1.130748688e-1), C = (5.101829712e-3, 1.821153936e-2, 2.620722293e-2,
        # 1.069792721e1) µm².
        SellmeierIOR((0.597729835, 0.164150553, 0.112907872), (0.00540532527, 0.0204694891, 10.6846504)),
        "[Daimon2007] Sellmeier, distilled water at 20 °C, refit to 3 terms (|Δn| < 1e-8 in range)",
        (360.0, 830.0),
        ("h2o",),
    ),
    Glass("light crown", ConstantIOR(1.52), "[SHADING]: 1.52, constant", _VISIBLE_NM, ("crown",)),
    Glass("heavy crown", ConstantIOR(1.65), "[SHADING]: 1.65, constant", _VISIBLE_NM),
    Glass(
        "glass",
        cauchy_through((400.0, 1.53), (700.0, 1.51)),
        "[SHADING]: 1.53 at 400 nm (violet) to 1.51 at 700 nm (red); two-term Cauchy through both",
        (400.0, 700.0),
        ("ordinary glass",),
    ),
    Glass(
        "N-BK7",
        SellmeierIOR((1.03961212, 0.231792344, 1.01046945), (0.00600069867, 0.0200179144, 103.560653)),
        "[SCHOTT] N-BK7 data sheet, Sellmeier",
        (300.0, 2500.0),
        ("bk7",),
    ),
    Glass(
        "N-SF11",
        SellmeierIOR((1.73759695, 0.313747346, 1.89878101), (0.013188707, 0.0623068142, 155.23629)),
        "[SCHOTT] N-SF11 data sheet, Sellmeier",
        (370.0, 2500.0),
        ("sf11", "dense flint"),
    ),
    Glass(
        "F2",
        SellmeierIOR((1.34533359, 0.209073176, 0.937357162), (0.00997743871, 0.0470450767, 111.886764)),
        "[SCHOTT] F2 data sheet, Sellmeier",
        (320.0, 2500.0),
    ),
    Glass(
        "fused silica",
        SellmeierIOR((0.6961663, 0.4079426, 0.8974794), (0.0684043**2, 0.1162414**2, 9.896161**2)),
        "[Malitson1965] Sellmeier at 20 °C (published as √Cᵢ in µm: 0.0684043, 0.1162414, 9.896161)",
        (210.0, 3710.0),
        ("silica", "fused quartz", "sio2"),
    ),
    Glass(
        "diamond",
        SellmeierIOR((0.3306, 4.3356), (0.1750**2, 0.1060**2)),
        "[Peter1923] two-term Sellmeier (published as √Cᵢ in µm: 0.1750, 0.1060); measured "
        "226-644 nm, extrapolated beyond",
        (226.0, 644.0),
    ),
)

GLASSES: dict[str, Glass] = {g.name: g for g in _ENTRIES}
"""Canonical name -> :class:`Glass`, in catalogue order."""


def _key(name: str) -> str:
    """The look-up key: lower case, without spaces, dashes or underscores."""
    return re.sub(r"[\s\-_]+", "", name).lower()


_INDEX: dict[str, Glass] = {}
for _g in _ENTRIES:
    for _n in (_g.name, *_g.aliases):
        assert _key(_n) not in _INDEX, f"duplicate glass name {_n!r}"
        _INDEX[_key(_n)] = _g
del _g, _n


def _entry(name: str) -> Glass:
    if not isinstance(name, str):
        raise UnknownGlassError(f"glass name must be a string, got {name!r}")
    try:
        return _INDEX[_key(name)]
    except KeyError:
        pass
    close = list(dict.fromkeys(_INDEX[k].name for k in difflib.get_close_matches(_key(name), _INDEX, n=3, cutoff=0.6)))
    hint = f"did you mean {', '.join(repr(c) for c in close)}? " if close else ""
    raise UnknownGlassError(f"unknown glass {name!r}; {hint}known: {', '.join(GLASSES)}")


def glass(name: str) -> IORModel:
    """The n(λ) model of a named medium.

    Parameters
    ----------
    name : str
        A canonical name or alias; case, spaces, dashes and underscores are ignored.

    Raises
    ------
    UnknownGlassError
        A ValueError (and KeyError) whose message lists close matches.

    Examples
    --------
    >>> round(float(glass("bk7").n(587.5618)), 4)
    1.5168
    """
    return _entry(name).model


def glass_names() -> tuple[str, ...]:
    """Canonical names in catalogue order (aliases not included)."""
    return tuple(GLASSES)


def describe(name: str) -> str:
    """One line: canonical name, model kind, n_d, V_d, valid range and source.

    Examples
    --------
    >>> describe("bk7").split(",")[0]
    'N-BK7: sellmeier'
    """
    g = _entry(name)
    n_d = float(g.model.n(FRAUNHOFER_NM["d"]))
    v_d = abbe_number(g.model)
    v_text = "inf (no dispersion)" if math.isinf(v_d) else f"{v_d:.2f}"
    lo, hi = g.valid_range_nm
    return (f"{g.name}: {g.model.kind}, n_d = {n_d:.5f}, V_d = {v_text}, "
            f"valid {lo:g}-{hi:g} nm; {g.source}")
