"""newton-prism-bk7: the same experiment with crown glass N-BK7: a shorter spectrum."""

from scenes._forward import newton_prism


def build() -> dict:
    return newton_prism("N-BK7", "newton-prism-bk7", "Newton's experiment with an N-BK7 prism: "
                        "less dispersion, a shorter spectrum, a smaller deviation")
