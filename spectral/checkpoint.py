"""Checkpoints of a render: the film's XYZ sums and sample counts, written so nothing is lost.

A long render writes its state every few seconds; ``resume`` continues from it to the image an
uninterrupted render gives, bit for bit. That holds because a pixel's film value is a float64
sum of per-pass kernel results added in pass order (:mod:`spectral.render_trace`), and a pass's
kernel result depends only on (scene, seed, pixel, sample range). So the state at any moment is
exactly "tile k has merged its first ``tile_passes[k]`` passes", and continuing the remaining
passes in order reproduces the same additions. Resumption is at pass granularity: a pass that
was in flight when the render stopped is redone.

File layout (format version 1, all integers little-endian)::

    offset 0   8 bytes   magic  b"SPECCKPT"
           8   4 bytes   uint32 format version (1)
          12   8 bytes   uint64 total file length, trailer included
          20   8 bytes   uint64 header length H
          28   H bytes   header: UTF-8 JSON (scene hash, size, seed, spp, tile, passes, arrays)
        28+H   ...       the arrays named in the header, C order, back to back
                         (sums <f8 (h, w, 3); count <i8 (h, w); tile_passes <i8 (n_tiles,))
    end - 32  32 bytes   SHA-256 of every byte before it

A file is written to ``NAME.part`` and renamed over ``NAME`` (``os.replace``, atomic on POSIX
and Windows), so a render killed mid-write leaves the previous checkpoint intact. On reading,
the length, then the checksum, then the header and the arrays' consistency are verified
before anything is used; a file cut short or corrupted raises :class:`CheckpointError` with
one line, and is never read as data.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import signal
import struct
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spectral.errors import CheckpointError, UserError
from spectral.scene import ImageTexture, LoadedScene, MeshObject, load_scene

MAGIC = b"SPECCKPT"
FORMAT_VERSION = 1
_PREFIX = struct.Struct("<8sIQQ")   # magic, version, total length, header length
_DIGEST = 32


# --------------------------------------------------------------------------- identity

def scene_hash(loaded: LoadedScene) -> str:
    """SHA-256 (hex) of everything in a scene that changes its film.

    The validated model is hashed as canonical JSON, with the fields a render may override
    (size, spp, seed: checked separately as effective values) and the display settings
    (exposure, tone mapping: applied only when the film becomes a PNG) left out; the bytes
    of referenced mesh, texture and background files are hashed too, so an edited mesh does
    not resume into an old film.
    """
    data = loaded.model.model_dump(mode="json")
    render = dict(data.get("render", {}))
    for k in ("width", "height", "spp", "seed", "exposure_stops", "tonemap"):
        render.pop(k, None)
    data["render"] = render
    h = hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode())
    for f in _referenced_files(loaded):
        h.update(b"\0file\0")
        try:
            h.update(hashlib.sha256(f.read_bytes()).digest())
        except OSError:
            h.update(str(f).encode())  # missing here: the worker that packs it will say so
    return h.hexdigest()


def _referenced_files(loaded: LoadedScene) -> list[Path]:
    m = loaded.model
    files = [loaded.resolve(o.file) for o in m.objects if isinstance(o, MeshObject)]
    files += [loaded.resolve(mat.texture.file) for _, mat in sorted(m.materials.items())
              if isinstance(mat.texture, ImageTexture)]
    if m.render.background.type == "image" and m.render.background.file:
        files.append(loaded.resolve(m.render.background.file))
    return files


def pass_schedule(spp: int, spp_per_pass: int | None = None) -> tuple[tuple[int, int], ...]:
    """The sample ranges of the passes, exactly as :class:`~spectral.render_trace.TileRenderer`
    splits them (the split is part of the image: a kernel sums its samples in float32)."""
    from spectral.render_trace import _passes

    if spp_per_pass is None:
        return tuple(_passes(spp))
    return tuple((s, min(s + spp_per_pass, spp)) for s in range(0, spp, spp_per_pass))


@dataclass(frozen=True)
class RenderPlan:
    """What a render will do: its size, samples, seed, tiles and passes, and the scene's hash.

    Built on the client without packing the scene, so a distributed render's client never
    needs to load kernels.
    """

    width: int
    height: int
    spp: int
    seed: int
    tile: int
    passes: tuple[tuple[int, int], ...]
    tiles: tuple[tuple[int, int, int, int], ...]
    scene_hash: str

    @property
    def units(self) -> int:
        return len(self.passes) * len(self.tiles)


def plan_render(loaded: LoadedScene, *, size: tuple[int, int] | None = None,
                spp: int | None = None, seed: int | None = None, tile: int = 32,
                spp_per_pass: int | None = None) -> RenderPlan:
    """Resolve a render's settings the way :class:`TileRenderer` does (arguments over the
    scene's ``[render]`` table)."""
    from spectral.render_trace import _tiles

    r = loaded.model.render
    width, height = size or (r.width, r.height)
    spp_ = int(spp or r.spp)
    seed_ = int(r.seed if seed is None else seed)
    if tile < 1:
        raise UserError(f"tile size must be >= 1 (got {tile})")
    if spp_per_pass is not None and spp_per_pass < 1:
        raise UserError(f"spp_per_pass must be >= 1 (got {spp_per_pass})")
    return RenderPlan(int(width), int(height), spp_, seed_, int(tile),
                      pass_schedule(spp_, spp_per_pass), tuple(_tiles(width, height, tile)),
                      scene_hash(loaded))


# --------------------------------------------------------------------------- progress

class Progress:
    """A film plus, per tile, how many passes it has merged; merges strictly in pass order.

    Work units may finish in any order (threads, worker processes, a rerun after a worker
    died); a unit that arrives before its tile's previous passes is held until they do, so
    every pixel sees the same float64 additions in the same order as the local renderer.
    """

    def __init__(self, plan: RenderPlan, film=None, tile_passes: np.ndarray | None = None):
        from spectral.render_trace import Film

        self.plan = plan
        self.film = film if film is not None else Film(plan.width, plan.height)
        self.tile_passes = (np.zeros(len(plan.tiles), np.int64) if tile_passes is None
                            else np.asarray(tile_passes, np.int64).copy())
        self._held: dict[tuple[int, int], tuple[np.ndarray, int]] = {}

    @property
    def complete(self) -> bool:
        return bool(np.all(self.tile_passes >= len(self.plan.passes)))

    @property
    def units_done(self) -> int:
        return int(self.tile_passes.sum())

    def remaining(self) -> list[tuple[int, int]]:
        """(pass index, tile index) of every unit not merged yet, pass-major."""
        n = len(self.plan.passes)
        return [(p, k) for p in range(n) for k in range(len(self.plan.tiles))
                if p >= self.tile_passes[k]]

    def offer(self, k: int, p: int, xyz: np.ndarray, rays: int) -> int:
        """Merge unit (tile k, pass p) now if its tile is ready for it, else hold it.

        Returns the number of units merged by this call (held successors included). A
        duplicate of a unit already merged (a task Dask ran twice) is ignored.
        """
        if p < self.tile_passes[k] or (k, p) in self._held:
            return 0
        self._held[(k, p)] = (xyz, rays)
        merged = 0
        while (k, int(self.tile_passes[k])) in self._held:
            q = int(self.tile_passes[k])
            x, r = self._held.pop((k, q))
            s0, s1 = self.plan.passes[q]
            with deferred_sigint():  # the film and tile_passes change together or not at all
                self.film.add(self.plan.tiles[k], np.asarray(x, np.float64), s1 - s0, int(r))
                self.tile_passes[k] = q + 1
            merged += 1
        return merged


@contextlib.contextmanager
def deferred_sigint():
    """Hold Ctrl-C until the block ends, so a merge is never left half-done.

    Only the main thread receives signals in Python, so elsewhere this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got: list[int] = []
    old = signal.signal(signal.SIGINT, lambda s, f: got.append(s))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
        if got:
            if callable(old):
                old(signal.SIGINT, None)
            elif old == signal.SIG_DFL:
                signal.raise_signal(signal.SIGINT)


# --------------------------------------------------------------------------- the file

@dataclass
class Checkpoint:
    """A verified checkpoint: its header and arrays."""

    path: Path
    header: dict
    sums: np.ndarray
    count: np.ndarray
    tile_passes: np.ndarray

    @property
    def seconds(self) -> float:
        return float(self.header.get("seconds", 0.0))

    @property
    def rays(self) -> int:
        return int(self.header.get("rays", 0))

    def check_plan(self, plan: RenderPlan, device: str | None = None) -> None:
        """Refuse (one line) a checkpoint of another scene or other render settings.

        A checkpoint from another device is accepted with a warning: the samples are the
        same estimate, but another device may round differently, so the finished image is
        then not bit-identical to either device's uninterrupted render.
        """
        h = self.header
        if h["scene_hash"] != plan.scene_hash:
            raise CheckpointError(f"{self.path}: checkpoint is of another scene (or the scene "
                                  "changed since): scene hash differs")
        for key, want in (("width", plan.width), ("height", plan.height), ("spp", plan.spp),
                          ("seed", plan.seed)):
            if h[key] != want:
                raise CheckpointError(f"{self.path}: checkpoint has {key} = {h[key]}, this "
                                      f"render {key} = {want}")
        if [tuple(p) for p in h["passes"]] != list(plan.passes):
            raise CheckpointError(f"{self.path}: checkpoint splits the samples into other "
                                  "passes (spp_per_pass differs)")
        if device is not None and h.get("device", device) != device:
            import warnings

            warnings.warn(f"{self.path}: checkpoint was rendered on {h['device']}, resuming on "
                          f"{device}: the image will not be bit-identical to either device's",
                          stacklevel=3)

    def progress(self, plan: RenderPlan) -> Progress:
        """The render state to continue from (after :meth:`check_plan`)."""
        from spectral.render_trace import Film

        film = Film(plan.width, plan.height)
        film.sums[...] = self.sums
        film.count[...] = self.count
        film.rays = self.rays
        return Progress(plan, film, self.tile_passes)


def write_checkpoint(path: str | Path, progress: Progress, *, seconds: float,
                     device: str = "cpu", scene_name: str = "") -> Path:
    """Write ``progress`` to ``path`` atomically (``path.part``, fsync, rename)."""
    path = Path(path)
    plan, film = progress.plan, progress.film
    arrays = [("sums", np.ascontiguousarray(film.sums, "<f8")),
              ("count", np.ascontiguousarray(film.count, "<i8")),
              ("tile_passes", np.ascontiguousarray(progress.tile_passes, "<i8"))]
    header = {"format": "spectral-checkpoint", "version": FORMAT_VERSION,
              "scene": scene_name, "scene_hash": plan.scene_hash,
              "width": plan.width, "height": plan.height, "spp": plan.spp, "seed": plan.seed,
              "tile": plan.tile, "passes": [list(p) for p in plan.passes],
              "units_done": progress.units_done, "units": plan.units,
              "rays": int(film.rays), "seconds": round(float(seconds), 6), "device": device,
              "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
              "checksum": "sha256 of all preceding bytes, in the last 32 bytes",
              "arrays": [{"name": n, "dtype": a.dtype.str, "shape": list(a.shape)}
                         for n, a in arrays]}
    hbytes = json.dumps(header, separators=(",", ":")).encode()
    total = _PREFIX.size + len(hbytes) + sum(a.nbytes for _, a in arrays) + _DIGEST
    prefix = _PREFIX.pack(MAGIC, FORMAT_VERSION, total, len(hbytes))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    digest = hashlib.sha256()
    try:
        with open(tmp, "wb") as f:
            for chunk in (prefix, hbytes, *(memoryview(a).cast("B") for _, a in arrays)):
                digest.update(chunk)
                f.write(chunk)
            f.write(digest.digest())
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def read_checkpoint(path: str | Path) -> Checkpoint:
    """Read and verify a checkpoint; :class:`CheckpointError` (one line) if it is not sound."""
    path = Path(path)
    try:
        blob = path.read_bytes()
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no checkpoint to resume from") from None
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read checkpoint: {exc.strerror or exc}") from None
    if len(blob) < _PREFIX.size:
        if not blob or blob[:len(MAGIC)] == MAGIC[:len(blob)]:
            raise CheckpointError(f"{path}: checkpoint is cut short ({len(blob)} bytes)")
        raise CheckpointError(f"{path}: not a spectral checkpoint")
    magic, version, total, hlen = _PREFIX.unpack_from(blob)
    if magic != MAGIC:
        raise CheckpointError(f"{path}: not a spectral checkpoint (bad magic bytes)")
    if version != FORMAT_VERSION:
        raise CheckpointError(f"{path}: checkpoint format version {version} is not supported "
                              f"(this build reads version {FORMAT_VERSION})")
    if len(blob) < total:
        raise CheckpointError(f"{path}: checkpoint is cut short ({len(blob)} of {total} bytes)")
    if len(blob) > total:
        raise CheckpointError(f"{path}: checkpoint is corrupted ({len(blob) - total} bytes "
                              f"beyond its recorded length {total})")
    body, stored = memoryview(blob)[:-_DIGEST], blob[-_DIGEST:]
    if total < _PREFIX.size + hlen + _DIGEST or hashlib.sha256(body).digest() != stored:
        raise CheckpointError(f"{path}: checkpoint is corrupted (SHA-256 mismatch)")
    # The checksum held, so what follows only fails for a file written by something else.
    try:
        header = json.loads(bytes(body[_PREFIX.size:_PREFIX.size + hlen]))
        if header.get("format") != "spectral-checkpoint":
            raise ValueError("format field")
        arrays, off = {}, _PREFIX.size + hlen
        for spec in header["arrays"]:
            dt = np.dtype(spec["dtype"])
            n = int(np.prod(spec["shape"], dtype=np.int64)) * dt.itemsize
            arrays[spec["name"]] = np.frombuffer(body, dt, count=n // dt.itemsize,
                                                 offset=off).reshape(spec["shape"]).copy()
            off += n
        if off != len(body):
            raise ValueError("array sizes do not add up to the file")
        ck = Checkpoint(path, header, arrays["sums"], arrays["count"], arrays["tile_passes"])
        _check_consistent(ck)
    except (ValueError, KeyError, TypeError) as exc:
        raise CheckpointError(f"{path}: checkpoint is malformed ({exc})") from None
    return ck


def _check_consistent(ck: Checkpoint) -> None:
    from spectral.render_trace import _tiles

    h = ck.header
    w, hh = int(h["width"]), int(h["height"])
    tiles = _tiles(w, hh, int(h["tile"]))
    passes = [tuple(p) for p in h["passes"]]
    if ck.sums.shape != (hh, w, 3) or ck.count.shape != (hh, w):
        raise ValueError("array shapes do not match the image size")
    if ck.tile_passes.shape != (len(tiles),):
        raise ValueError("tile_passes does not match the tiles")
    done = np.concatenate([[0], np.cumsum([s1 - s0 for s0, s1 in passes])])
    for k, (x, y, tw, th) in enumerate(tiles):
        q = int(ck.tile_passes[k])
        if not 0 <= q <= len(passes):
            raise ValueError(f"tile {k} claims {q} passes of {len(passes)}")
        if np.any(ck.count[y:y + th, x:x + tw] != done[q]):
            raise ValueError(f"sample counts of tile {k} do not match its passes")
    if not np.all(np.isfinite(ck.sums)):
        raise ValueError("non-finite sums")


def open_or_start(path: str | Path | None, resume: bool, plan_for_tile,
                  device: str | None = None) -> tuple:
    """Common start of a checkpointed render.

    ``plan_for_tile(tile or None)`` builds the plan; on resume the checkpoint's own tile size
    is used (the image does not depend on it, but its per-tile progress does).

    Returns
    -------
    (plan, progress, seconds_before, resumed)
    """
    if resume and path is None:
        raise UserError("resume needs a checkpoint path")
    if path is not None and resume:
        ck = read_checkpoint(path)
        plan = plan_for_tile(int(ck.header["tile"]))
        ck.check_plan(plan, device)
        return plan, ck.progress(plan), ck.seconds, True
    if path is not None and Path(path).exists():
        raise CheckpointError(f"{path}: a checkpoint already exists; resume it, or remove it "
                              "to start afresh")
    plan = plan_for_tile(None)
    return plan, Progress(plan), 0.0, False


@dataclass
class Checkpointer:
    """Writes the render state every ``every`` seconds (and when told to, at the end)."""

    path: Path | None
    every: float = 5.0
    device: str = "cpu"
    scene_name: str = ""
    seconds_before: float = 0.0
    t0: float = field(default_factory=time.perf_counter)
    last: float = field(default_factory=time.perf_counter)
    writes: int = 0

    def maybe(self, progress: Progress, force: bool = False) -> None:
        if self.path is None:
            return
        now = time.perf_counter()
        if force or now - self.last >= self.every:
            write_checkpoint(self.path, progress, seconds=self.elapsed(),
                             device=self.device, scene_name=self.scene_name)
            self.last = time.perf_counter()
            self.writes += 1

    def elapsed(self) -> float:
        return self.seconds_before + time.perf_counter() - self.t0


# --------------------------------------------------------------------------- local driver

def render_checkpointed(scene: LoadedScene | str | dict, *, checkpoint: str | Path | None,
                        resume: bool = False, checkpoint_every: float = 5.0,
                        spp: int | None = None, size: tuple[int, int] | None = None,
                        seed: int | None = None, threads: int | None = None,
                        device: str = "cpu", time_budget: float | None = None,
                        progress: bool = False, tile: int = 32, overrides: dict | None = None,
                        spp_per_pass: int | None = None):
    """The local threaded render of :func:`spectral.render_trace.render`, with checkpoints.

    Called by ``render(..., checkpoint=..., resume=...)``; see there for the parameters. The
    rounds run like the plain renderer's passes (every tile's next pass on the thread pool,
    merged in tile order), so a fresh render is the same image as ``render`` without a
    checkpoint, and a resumed one is the image the uninterrupted render would have given.
    A Ctrl-C or a spent time budget writes a last checkpoint before returning.
    """
    from concurrent.futures import ThreadPoolExecutor

    from spectral.render_trace import TileRenderer, _progress, default_threads

    loaded = scene if isinstance(scene, LoadedScene) else load_scene(scene, overrides)
    t0 = time.perf_counter()
    plan, prog, before, resumed = open_or_start(
        checkpoint, resume, lambda t: plan_render(loaded, size=size, spp=spp, seed=seed,
                                                  tile=t or tile, spp_per_pass=spp_per_pass),
        device)
    name = loaded.model.scene.name or loaded.source
    ckp = Checkpointer(Path(checkpoint) if checkpoint is not None else None,
                       checkpoint_every, device, name, before, t0, t0)
    n_threads = threads or default_threads()
    interrupted = False
    tr = None
    bar = _progress(len(plan.passes), progress, name)
    bar.update(int(prog.tile_passes.min()) if len(plan.tiles) else 0)
    pool = ThreadPoolExecutor(max_workers=n_threads)
    try:
        tr = TileRenderer(loaded, size=(plan.width, plan.height), spp=plan.spp,
                          seed=plan.seed, device=device, tile=plan.tile)
        while not prog.complete:
            # One round: each unfinished tile's next pass (a fresh render: one whole pass).
            todo = [(k, int(prog.tile_passes[k])) for k in range(len(plan.tiles))
                    if prog.tile_passes[k] < len(plan.passes)]
            futures = [pool.submit(tr.run, k, *plan.passes[p]) for k, p in todo]
            results = [f.result() for f in futures]
            for (k, p), (xyz, nr) in zip(todo, results):  # fixed order
                prog.offer(k, p, xyz, nr)
            bar.update(1)
            ckp.maybe(prog)
            if time_budget is not None and time.perf_counter() - t0 >= time_budget:
                break
    except KeyboardInterrupt:
        interrupted = True  # keep the rounds merged; drop the one in flight
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        bar.close()
    ckp.maybe(prog, force=True)
    seconds = ckp.elapsed()
    extra = {"threads": n_threads, "checkpoint": str(checkpoint) if checkpoint else None,
             "resumed": resumed}
    if tr is None:  # pragma: no cover - interrupted while packing
        from spectral.distributed import film_result

        return film_result(loaded, prog.film, seconds, plan.seed, True, extra)
    return tr.result(prog.film, seconds, interrupted, **extra)
