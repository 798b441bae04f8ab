"""lens-focus-red: the same lens, screen at the red (C-line) focus."""

from scenes._forward import lens_focus


def build() -> dict:
    return lens_focus("C", "lens-focus-red", "Chromatic aberration: at the C-line (red) focus "
                      "of the N-BK7 lens a red core with a blue halo")
