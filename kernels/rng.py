"""Counter-based random numbers: a PCG hash of (seed, pixel, sample, dimension).

Every random number is a pure function of its coordinates, so a render is the same whatever
the tiling, the number of threads or the device. A pixel's camera samples follow a 3-D
Kronecker sequence in 32-bit fixed point: the R2 sequence (Roberts 2018) for the position
and the golden ratio's for the hero wavelength, rotated per pixel (Cranley–Patterson), so
every prefix of them is evenly spread (a render stopped early is as good as one planned for
the samples it has). The light tracer's photons k = 0, 1, ... take their hero wavelengths from
the golden ratio's sequence too, rotated once per render.

The table of dimensions
-----------------------
Every random number a kernel draws is named here; two uses never share coordinates.

================  ===========================================  ===============================
stream            coordinates                                  hash input
================  ===========================================  ===============================
camera            lens u, lens v                               ``rand01(seed, pixel, s, 4|5)``
pixel constants   sequence rotations x, y, wavelength          ``hash4(seed, pixel, 7, 1|2|3)``
photon emission   light pick, position/direction (4)           ``rand01(seed, k, 1, 0..4)``
photon λ          the sequence's rotation, once per render     ``hash4(seed, −1, 1, 5)``
photon bounce     event choice, roulette, lens u, v (splat)    ``rand01(seed, k, 2 + depth, 0..3)``
STREAM_LIGHT      direct light: (branch, light i, sample j, a)  ``event_rand(..., i·2048 + 2j + a)``
STREAM_LOBE       a sampled lobe (frosted glass): (branch, a)   ``event_rand(..., a)``
STREAM_BSDF       path tracing: BSDF sample at a bounce         ``event_rand(..., a)``
STREAM_RR         path tracing: Russian roulette at a bounce    ``event_rand(..., 0)``
STREAM_EMIT       sppm photon: light pick, position/direction  ``event_rand(..., 0..4)``
================  ===========================================  ===============================

``s`` is the camera sample, ``k`` the photon index, ``a`` an axis (0, 1, ...); an sppm
photon's event streams use ``(seed, k, −2, ...)`` (kernels.photon_map.PHOTON_SLOT), the
light tracer's frosted lobes ``(seed, k, −1, ...)``. The camera and photon rows keep four
hash inputs; the event streams hash five,
``(seed, pixel, sample, stream·2²⁴ + branch, index)``, where ``branch`` counts the rays of a
camera sample (the Whitted stack's pops, or a path's bounces) up to 2²⁴, and ``index`` packs
a light (up to 2¹⁹ of them), one of its at most 1024 samples and an axis. The packing is
one-to-one over those ranges (:func:`event_dims`, tested), so any light count a scene can
hold and any depth get their own numbers.
"""

import warp as wp

# Event streams (the STREAM_* rows of the table)
STREAM_LIGHT = 1
STREAM_LOBE = 2
STREAM_BSDF = 3
STREAM_RR = 4
STREAM_EMIT = 5

CAMERA_LENS_U = 4
CAMERA_LENS_V = 5
PIXEL_SLOT = 7              # the sample slot of the per-pixel constants
PIXEL_ROT_X = 1
PIXEL_ROT_Y = 2
PIXEL_ROT_LAMBDA = 3
PHOTON_EMIT = 1             # the sample slot of a photon's emission; bounce d uses 2 + d
PHOTON_BOUNCE = 2
PHOTON_LENS_U = 2           # a splat's point on a thin lens (axes of a photon bounce slot)
PHOTON_LENS_V = 3
PHOTON_GLOBAL = -1          # the photon index of a render's photon constants (k >= 0 else)
PHOTON_ROT_LAMBDA = 5

BRANCH_BITS = 24
LIGHT_SAMPLE_STRIDE = 2048  # index = light·2048 + 2·sample + axis (samples <= 1024)

R2_A1 = wp.constant(wp.uint32(3242174889))   # 0.7548776662 · 2^32 (plastic number)
R2_A2 = wp.constant(wp.uint32(2447445413))   # 0.5698402910 · 2^32
WEYL_LAMBDA = wp.constant(wp.uint32(2654435769))  # 0.6180339887 · 2^32 (golden ratio)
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
def event_dims(stream: int, branch: int, index: int) -> wp.vec2i:
    """The two hash inputs of an event-stream number (see the table above)."""
    return wp.vec2i(stream * (1 << BRANCH_BITS) + branch, index)


@wp.func
def event_rand(seed: int, pixel: int, sample: int, stream: int, branch: int,
               index: int) -> float:
    """A number of one of the STREAM_* rows: five coordinates, hashed like :func:`hash4`."""
    dims = event_dims(stream, branch, index)
    h = pcg(wp.uint32(seed) + pcg(wp.uint32(pixel) + pcg(wp.uint32(sample) + pcg(
        wp.uint32(dims[0]) + pcg(wp.uint32(dims[1]))))))
    return u32_to_unit(h)


@wp.func
def light_index(light: int, k: int, axis: int) -> int:
    """The STREAM_LIGHT index of axis ``axis`` of sample ``k`` of light ``light``."""
    return light * LIGHT_SAMPLE_STRIDE + 2 * k + axis


@wp.func
def lattice1(sample: int, rot: wp.uint32, a: wp.uint32) -> float:
    """frac(rot + sample·a) in 32-bit fixed point: exact for any sample count."""
    return u32_to_unit(rot + wp.uint32(sample) * a)


@wp.func
def photon_lambda_rotation(seed: int) -> wp.uint32:
    """The rotation of the photons' wavelength sequence: one per render (seed)."""
    return hash4(seed, PHOTON_GLOBAL, PHOTON_EMIT, PHOTON_ROT_LAMBDA)
