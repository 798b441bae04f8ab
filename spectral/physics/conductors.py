"""Complex indices of refraction n + ik of mirror metals, for conductor Fresnel reflectance.

Section 1.1 of the source text: a mirror's reflectance depends on wavelength and grows
towards grazing incidence. These tables give both through the Fresnel equations of a
conductor (kernels.optics.fresnel_conductor).

Values are read at 50 nm steps from the published measurements and interpolated linearly
onto the project's grid (held constant outside the tabulated range):

- Ag, Au, Cu: [JohnsonChristy1972] P. B. Johnson and R. W. Christy, "Optical constants of
  the noble metals", Phys. Rev. B 6, 4370 (1972), doi:10.1103/PhysRevB.6.4370.
- Al: [Rakic1995] A. D. Rakić, "Algorithm for the determination of intrinsic optical
  constants of metal films: application to aluminum", Appl. Opt. 34, 4755 (1995),
  doi:10.1364/AO.34.004755.

They are rounded to two or three figures: good for rendering and for the qualitative checks
of the tests (silver and aluminium near 0.9–0.97 at normal incidence, gold and copper
reflecting red far better than blue), not for thin-film metrology.
"""

from __future__ import annotations

import numpy as np

from spectral.physics.spectrum import WAVELENGTHS_NM

_NM = np.array([400.0, 450.0, 500.0, 550.0, 600.0, 650.0, 700.0, 750.0])

# (n, k) at _NM
_TABLES = {
    "Ag": ([0.050, 0.040, 0.050, 0.055, 0.060, 0.070, 0.080, 0.090],
           [2.10, 2.66, 3.09, 3.59, 4.00, 4.40, 4.80, 5.20]),
    "Au": ([1.47, 1.38, 0.97, 0.43, 0.25, 0.17, 0.16, 0.17],
           [1.95, 1.90, 1.87, 2.45, 3.00, 3.50, 3.95, 4.40]),
    "Cu": ([1.18, 1.24, 1.12, 1.02, 0.30, 0.21, 0.21, 0.24],
           [2.21, 2.45, 2.60, 2.58, 3.40, 3.67, 4.20, 4.60]),
    "Al": ([0.49, 0.62, 0.77, 0.96, 1.20, 1.47, 1.83, 2.40],
           [4.86, 5.47, 6.08, 6.69, 7.26, 7.79, 8.31, 8.60]),
}


def conductor_names() -> tuple[str, ...]:
    return tuple(_TABLES)


def conductor_nk(name: str) -> tuple[np.ndarray, np.ndarray]:
    """n(λ) and k(λ) of metal ``name`` ("Al", "Ag", "Au", "Cu") on WAVELENGTHS_NM."""
    if name not in _TABLES:
        raise ValueError(f"unknown conductor {name!r} (known: {', '.join(_TABLES)})")
    n, k = _TABLES[name]
    return np.interp(WAVELENGTHS_NM, _NM, n), np.interp(WAVELENGTHS_NM, _NM, k)
