"""rainbow: parallel white light on a water drop; primary bow at ~42°, secondary at ~51°."""

from scenes._forward import rainbow as build_rainbow


def build() -> dict:
    return build_rainbow("rainbow", "Parallel white light on a water drop: the primary bow at "
                         "about 42° and the secondary at about 51°, colours in opposite order")
