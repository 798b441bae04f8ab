"""Counter-based random numbers: a PCG hash of (seed, pixel, sample, dimension).

Every random number is a pure function of its coordinates, so a render is the same whatever
the tiling, the number of threads or the device. Pixel positions use the R2 rank-1 lattice
(Roberts 2018) in 32-bit fixed point, rotated per pixel (Cranley–Patterson), which stratifies
any sample count; wavelengths are stratified in an order permuted independently of it.
"""

import warp as wp

R2_A1 = wp.constant(wp.uint32(3242174889))   # 0.7548776662 · 2^32 (plastic number)
R2_A2 = wp.constant(wp.uint32(2447445413))   # 0.5698402910 · 2^32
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


K_M1 = wp.constant(wp.uint32(0xE170893D))
K_M2 = wp.constant(wp.uint32(0x0929EB3F))
K_M3 = wp.constant(wp.uint32(0x6935FA69))
K_M4 = wp.constant(wp.uint32(0x74DCB303))
K_M5 = wp.constant(wp.uint32(0x9E501CC3))
K_M6 = wp.constant(wp.uint32(0xC860A3DF))


@wp.func
def permute(i: int, n: int, seed: wp.uint32) -> int:
    """A pseudo-random permutation of [0, n) (Kensler 2013, correlated multi-jittered
    sampling): decorrelates one stratified dimension from another."""
    w = wp.uint32(n - 1)
    w = w | (w >> wp.uint32(1))
    w = w | (w >> wp.uint32(2))
    w = w | (w >> wp.uint32(4))
    w = w | (w >> wp.uint32(8))
    w = w | (w >> wp.uint32(16))
    x = wp.uint32(i)
    p = seed
    for _k in range(64):  # cycle-walking; leaves the loop on the first value below n
        x = x ^ p
        x = x * K_M1
        x = x ^ (p >> wp.uint32(16))
        x = x ^ ((x & w) >> wp.uint32(4))
        x = x ^ (p >> wp.uint32(8))
        x = x * K_M2
        x = x ^ (p >> wp.uint32(23))
        x = x ^ ((x & w) >> wp.uint32(1))
        x = x * (wp.uint32(1) | (p >> wp.uint32(27)))
        x = x * K_M3
        x = x ^ ((x & w) >> wp.uint32(11))
        x = x * K_M4
        x = x ^ ((x & w) >> wp.uint32(2))
        x = x * K_M5
        x = x ^ ((x & w) >> wp.uint32(2))
        x = x * K_M6
        x = x & w
        x = x ^ (x >> wp.uint32(5))
        if x < wp.uint32(n):
            return int((x + p) % wp.uint32(n))
    return i % n


@wp.func
def stratified1(sample: int, n: int, seed: wp.uint32, jitter: float) -> float:
    """The sample's stratum of [0, 1) in a random order, jittered within it."""
    return (float(permute(sample, n, seed)) + jitter) / float(n)
