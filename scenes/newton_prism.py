"""newton-prism: benchmark P1, Newton's experiment with a strongly dispersive glass."""

from scenes._forward import P1_GLASS, newton_prism


def build() -> dict:
    return newton_prism(P1_GLASS, "newton-prism", "Newton's experiment (P1): a white slit beam "
                        "through a dense flint prism casts a spectrum on a white screen")
