"""Counter-based random numbers: a PCG hash of (seed, pixel, sample, dimension).

Every random number is a pure function of its coordinates, so a render is the same whatever
the tiling, the number of threads or the device. Camera positions and wavelengths use rank-1
lattices (R2 / golden ratio, Roberts 2018) in 32-bit fixed point, rotated per pixel
(Cranley–Patterson), which stratify any sample count.
"""

import warp as wp

R2_A1 = wp.constant(wp.uint32(3242174889))   # 0.7548776662 · 2^32 (plastic number)
R2_A2 = wp.constant(wp.uint32(2447445413))   # 0.5698402910 · 2^32
GOLDEN = wp.constant(wp.uint32(2654435769))  # 0.6180339887 · 2^32
PCG_MUL = wp.constant(wp.uint32(747796405))
PCG_INC = wp.constant(wp.uint32(2891336453))
PCG_OUT = wp.constant(wp.uint32(277803737))


@wp.func
def pcg(v: wp.uint32) -> wp.uint32:
    """PCG-RXS-M-XS 32-bit hash (Jarzynski and Olano 2020)."""
    state = v * PCG_MUL + PCG_INC
    word = ((state >> ((state >> wp.uint32(28)) + wp.uint32(4))) ^ state) * PCG_OUT
    return (word >> wp.uint32(22)) ^ word


@wp.func
def hash4(a: int, b: int, c: int, d: int) -> wp.uint32:
    h = pcg(wp.uint32(a) + pcg(wp.uint32(b) + pcg(wp.uint32(c) + pcg(wp.uint32(d)))))
    return h


@wp.func
def u32_to_unit(h: wp.uint32) -> float:
    """The top 24 bits as a float in [0, 1)."""
    return float(h >> wp.uint32(8)) * (1.0 / 16777216.0)


@wp.func
def rand01(seed: int, pixel: int, sample: int, dim: int) -> float:
    return u32_to_unit(hash4(seed, pixel, sample, dim))


@wp.func
def lattice1(sample: int, rot: wp.uint32, a: wp.uint32) -> float:
    """frac(rot + sample·a) in 32-bit fixed point: exact for any sample count."""
    return u32_to_unit(rot + wp.uint32(sample) * a)
