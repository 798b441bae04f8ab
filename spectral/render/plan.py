"""What a render will do, decided before any kernel runs: its tracks, tiles, passes and units.

A render is one or more **tracks**, each an independent estimate of the image; which tracks
an integrator has, and how each is cut, is declared in :mod:`spectral.integrators`:

- a *camera* track (the Whitted or the path-tracing kernel): the image cut into tiles
  (its slots), the samples per pixel cut into passes (its steps); unit (tile k, pass p)
  renders samples [s0, s1) of tile k;
- a *photon* track (light tracing): one slot, the whole image, and the photons cut into
  batches (its steps); unit (0, b) traces photons [a, b);
- a *photon-mapping* track (sppm): one slot, the whole image, one pass a step; unit (0, p)
  is pass p, one camera sample per pixel and ``per_step`` photons.

A unit's result depends only on the scene, the seed and the unit, so units run in any order,
on any thread, process or machine; :class:`~spectral.render.film.Progress` merges them per
slot in step order, which makes every image bit-identical however it was run. The plan is
built without packing the scene, so a distributed render's client never loads kernels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from kernels.codes import PHOTONS_ALL
from spectral import integrators
from spectral.integrators import CAMERA, PHOTON, TrackKind, track_kind

TILE = 32                  # tile side of a local render of a small image (pixels)
LOCAL_TILES = (128, 64)    # larger sides a local render takes where the image has room
PHOTON_BATCH = 1 << 16     # photons per unit of a photon track
DISTRIBUTED_TILES = (64, 512)  # tile sides the automatic choice for Dask stays within


def track_regions(name: str, width: int, height: int, tile: int):
    """The slots of a track: tiles for a camera track, the whole image otherwise."""
    if track_kind(name).cut != CAMERA:
        return ((0, 0, width, height),)
    return tiles(width, height, tile)


def tiles(width: int, height: int, tile: int) -> tuple[tuple[int, int, int, int], ...]:
    """(x, y, w, h) of the tiles, row by row."""
    return tuple((x, y, min(tile, width - x), min(tile, height - y))
                 for y in range(0, height, tile) for x in range(0, width, tile))


def passes(spp: int, spp_per_pass: int | None = None) -> tuple[tuple[int, int], ...]:
    """Sample ranges of the passes.

    By default they grow ×4 (1, 4, 16, ... samples done), then stay at max(spp/4, 16): the
    first image comes at once, and each pixel is launched only a few times (every launch of a
    pixel costs ~0.3 µs of set-up). The split is part of the image (a kernel sums its samples
    in float32), so a checkpoint records it.
    """
    if spp_per_pass is not None:
        return tuple((s, min(s + spp_per_pass, spp)) for s in range(0, spp, spp_per_pass))
    cap = max(-(-spp // 4), 16)
    out, done = [], 0
    while done < spp:
        step = 1 if done == 0 else min(3 * done, cap)
        out.append((done, min(done + step, spp)))
        done = out[-1][1]
    return tuple(out)


def batches(photons: int, batch: int = PHOTON_BATCH) -> tuple[tuple[int, int], ...]:
    """Photon ranges of the batches."""
    return tuple((a, min(a + batch, photons)) for a in range(0, photons, batch))


def default_photons(width: int, height: int) -> int:
    """Photons per frame when the scene does not say: 8 per pixel."""
    return 8 * width * height


def local_tile(width: int, height: int, threads: int) -> int:
    """The tile side of a render on this machine's threads: the largest of LOCAL_TILES that
    still gives every thread four tiles, else TILE.

    Every unit costs Python time (the launch, the copy of its film, the merge) that holds
    the interpreter lock while the other threads wait for it: S1 at 512² and 16 spp on 2
    threads kept the cores 74-82 % busy in 32 px tiles (768 units) and 91-97 % in 128 px
    tiles (48 units), 1.35-1.37 s against 1.75-1.97 s. The image does not depend on it.
    """
    for side in LOCAL_TILES:
        if -(-width // side) * -(-height // side) >= 4 * max(1, threads):
            return side
    return TILE


def auto_tile(width: int, height: int, threads: int) -> int:
    """A tile side giving about two tiles per worker thread, 64-512 px, a multiple of 16.

    Each (tile, pass) unit is one Dask task, and Dask spends scheduler and client time on
    every task, on the same cores as the workers on a LocalCluster: on 2 cores, 512x512 at
    64 spp on 2 workers ran at 0.63-0.69x the local threaded speed in 128 px tiles (288
    tasks) and at 0.95-0.99x in 256 px tiles (72 tasks).
    """
    side = math.sqrt(width * height / max(1, 2 * threads))
    side = int(math.ceil(side / 16.0)) * 16
    return max(DISTRIBUTED_TILES[0], min(DISTRIBUTED_TILES[1], side))


@dataclass(frozen=True)
class Track:
    """One estimate of the image: slots (image regions) × steps (sample or photon ranges)."""

    name: str                                   # a spectral.integrators.TRACKS name
    regions: tuple[tuple[int, int, int, int], ...]
    steps: tuple[tuple[int, int], ...]
    total: int                                  # samples per pixel, or photons
    photon_mode: int = PHOTONS_ALL              # photon tracks: which paths they splat
    per_step: int = 0                           # sppm: photons per pass

    @property
    def kind(self) -> TrackKind:
        return track_kind(self.name)

    @property
    def photons(self) -> bool:
        return self.kind.cut == PHOTON

    @property
    def what(self) -> str:
        """What the track counts: samples (per pixel) or photons."""
        return "photons" if self.photons else "samples"

    @property
    def units(self) -> int:
        return len(self.regions) * len(self.steps)

    def work(self, slot: int, step: int) -> int:
        """Samples (pixels × samples) or photons of one unit: what progress and budgets count."""
        a, b = self.steps[step]
        if self.photons:
            return b - a
        _, _, w, h = self.regions[slot]
        return w * h * (b - a)

    @property
    def total_work(self) -> int:
        return sum(self.work(k, p) for p in range(len(self.steps))
                   for k in range(len(self.regions)))


@dataclass(frozen=True)
class Unit:
    """Slot ``slot`` at step ``step`` of track ``track`` (an index into the plan's tracks)."""

    track: int
    slot: int
    step: int


@dataclass(frozen=True)
class RenderPlan:
    """Size, seed, tracks and the scene's hash: everything a render will do."""

    width: int
    height: int
    seed: int
    tile: int
    integrator: str
    tracks: tuple[Track, ...]
    scene_hash: str

    @property
    def units(self) -> int:
        return sum(t.units for t in self.tracks)

    def track(self, name: str) -> Track | None:
        return next((t for t in self.tracks if t.name == name), None)

    def order(self) -> list[Unit]:
        """Every unit, in the order they are started: each track step-major (a camera
        track's passes one after another, a photon track's batches in order), the tracks
        interleaved by the fraction of their work already started, so a render stopped
        early has made progress on both halves of ``both``."""
        seqs = [[Unit(i, k, p) for p in range(len(t.steps)) for k in range(len(t.regions))]
                for i, t in enumerate(self.tracks)]
        done = [0] * len(seqs)
        started = [0.0] * len(seqs)
        totals = [max(t.total_work, 1) for t in self.tracks]
        out: list[Unit] = []
        while any(done[i] < len(s) for i, s in enumerate(seqs)):
            i = min((j for j in range(len(seqs)) if done[j] < len(seqs[j])),
                    key=lambda j: (started[j] / totals[j], j))
            u = seqs[i][done[i]]
            out.append(u)
            done[i] += 1
            started[i] += self.tracks[i].work(u.slot, u.step)
        return out


def camera_track(width: int, height: int, spp: int, tile: int,
                 spp_per_pass: int | None = None, name: str = "whitted") -> Track:
    return Track(name, tiles(width, height, tile), passes(spp, spp_per_pass), spp)


def photon_track(width: int, height: int, photons: int, mode: int = PHOTONS_ALL,
                 batch: int = PHOTON_BATCH, name: str = "light") -> Track:
    return Track(name, ((0, 0, width, height),), batches(photons, batch), photons, mode)


def make_plan(width: int, height: int, *, integrator: str, spp: int, photons: int, seed: int,
              tile: int, scene_hash: str, spp_per_pass: int | None = None,
              photon_batch: int = PHOTON_BATCH) -> RenderPlan:
    """The plan of a render of ``integrator`` (a :data:`spectral.integrators.NAMES` name):
    its tracks, in the order the registry declares them."""
    spec = integrators.integrator(integrator)
    tracks = []
    for kind in spec.tracks:
        if kind.cut == CAMERA:
            tracks.append(camera_track(width, height, spp, tile, spp_per_pass, kind.name))
        elif kind.cut == PHOTON:
            tracks.append(photon_track(width, height, photons, spec.photon_mode,
                                       photon_batch, kind.name))
        else:   # PASS: one whole-image pass of ``photons`` photons a step
            tracks.append(Track(kind.name, ((0, 0, width, height),),
                                tuple((p, p + 1) for p in range(spp)), spp, per_step=photons))
    return RenderPlan(width, height, seed, tile, integrator, tuple(tracks), scene_hash)
