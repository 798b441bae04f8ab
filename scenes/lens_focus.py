"""lens-focus: white light through an N-BK7 lens, screen at the blue (F-line) focus."""

from scenes._forward import lens_focus


def build() -> dict:
    return lens_focus("F", "lens-focus", "Chromatic aberration: an N-BK7 lens focuses a white "
                      "beam; at the F-line (blue) focus a blue core with a red halo")
