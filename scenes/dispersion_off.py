"""dispersion-off: the P1 prism with a constant index (its value at 550 nm): a white band."""

from scenes._forward import newton_prism


def build() -> dict:
    return newton_prism(1.6991, "dispersion-off", "The P1 prism with a constant index "
                        "n = 1.699: the beam is deviated but not split, a white band")
