"""A scene's spectrum specifications as :class:`~spectral.physics.spectrum.Spectrum` values.

A spectrum in a scene is a name ("D65", "A", "E", "white"), a number, an RGB triple or a
table (blackbody, laser line, samples); what it means depends on its role: a light's shape
(normalised to unit luminance), a reflectance (values as given; RGB by Mallett–Yuksel 2019),
or an absorption coefficient per metre.
"""

from __future__ import annotations

import numpy as np

from spectral.physics import illuminants as IL
from spectral.physics import rgb_spectra as RGB
from spectral.physics import spectrum as S
from spectral.scene.materials import SpectrumTable


def resolve_spectrum(spec, role: str) -> S.Spectrum:
    """A scene's spectrum spec as a :class:`Spectrum`.

    ``role`` is ``"light"`` (shape normalised to unit luminance; RGB via D65),
    ``"reflectance"`` (values as given; RGB by Mallett–Yuksel 2019) or ``"coefficient"``
    (absorption per metre; RGB taken as the per-channel coefficients in the same basis).
    """
    if isinstance(spec, str):
        s = IL.named(spec)
        return s if role == "light" else s * (1.0 / s.max())
    if isinstance(spec, (int, float)):
        s = S.constant(float(spec))
        return s.scaled_to_luminance(1.0) if role == "light" else s
    if isinstance(spec, tuple):  # an RGB triple
        rgb = np.asarray(spec, float)
        if role == "light":
            return RGB.light_from_rgb(np.clip(rgb, 0, 1)).scaled_to_luminance(1.0)
        if role == "coefficient":
            return S.Spectrum(RGB.srgb_basis_table() @ rgb)
        return RGB.reflectance_from_srgb(np.clip(rgb, 0, 1))
    assert isinstance(spec, SpectrumTable)
    if spec.blackbody_K is not None:
        s = IL.blackbody(spec.blackbody_K)
    elif spec.laser_nm is not None:
        s = IL.laser(spec.laser_nm, spec.fwhm_nm)
    elif spec.rgb is not None:
        return resolve_spectrum(tuple(spec.rgb), role)
    elif spec.constant is not None:
        s = S.constant(spec.constant)
    else:
        s = S.from_samples(spec.wavelengths_nm, spec.values)
    if role == "light":
        return s.scaled_to_luminance(1.0)
    return s


def spectrum_key(spec, role):
    """A hashable key: the same spectrum in the same role gets the same table row."""
    return (role, spec if not isinstance(spec, SpectrumTable) else spec.model_dump_json())
