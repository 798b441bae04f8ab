"""Checkpoints of a render: its films and how far each slot got, written so nothing is lost.

A long render writes its state every few seconds; resuming continues from it to the image an
uninterrupted render gives, bit for bit (:mod:`spectral.render.film` says why). Resumption is
at unit granularity: a unit that was in flight when the render stopped is redone.

File layout (format version 2, integers little-endian)::

    offset 0   8 bytes   magic  b"SPECCKPT"
           8   4 bytes   uint32 format version (2)
          12   8 bytes   uint64 total file length, trailer included
          20   8 bytes   uint64 header length H
          28   H bytes   header: UTF-8 JSON (scene hash, size, seed, tracks, arrays)
        28+H   ...       the arrays named in the header, C order, back to back; per track T:
                         T.sums <f8 (h, w, 3), T.count <i8 (h, w), T.steps <i8 (slots,)
    end - 32  32 bytes   SHA-256 of every byte before it

It is written through :func:`spectral.output.atomic_write` (flushed to disk, then
renamed), so a render killed mid-write leaves the previous checkpoint intact. On reading, the
length, the checksum, then the header and the arrays' consistency are verified before
anything is used; a file cut short or corrupted raises :class:`CheckpointError` with one line.
"""

from __future__ import annotations

import hashlib
import json
import struct
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spectral.errors import CheckpointError, ParameterError
from spectral.output import OutputError, atomic_write
from spectral.render.film import Progress, TrackFilm
from spectral.render.plan import RenderPlan, track_regions
from spectral.scene import LoadedScene
from spectral.scene.materials import ImageTexture
from spectral.scene.model import MeshObject

class CheckpointWarning(UserWarning):
    """A checkpoint that could not be written; the render goes on."""


MAGIC = b"SPECCKPT"
FORMAT_VERSION = 2
_PREFIX = struct.Struct("<8sIQQ")   # magic, version, total length, header length
_DIGEST = 32


def scene_hash(loaded: LoadedScene) -> str:
    """SHA-256 (hex) of everything in a scene that changes its film.

    The validated model as canonical JSON, without the settings a render may override (size,
    spp, photons, seed, integrator: checked as effective values) and the display settings
    (exposure, tone mapping: applied only when the film becomes an image); plus the bytes of
    the mesh, texture and background files it names, so an edited mesh does not resume into
    an old film.
    """
    data = loaded.model.model_dump(mode="json")
    render = dict(data.get("render", {}))
    for k in ("width", "height", "spp", "seed", "photons", "integrator", "exposure_stops",
              "tonemap"):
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


def _plan_header(plan: RenderPlan) -> dict:
    return {"scene_hash": plan.scene_hash, "width": plan.width, "height": plan.height,
            "seed": plan.seed, "tile": plan.tile, "integrator": plan.integrator,
            "tracks": [{"name": t.name, "total": t.total, "photon_mode": t.photon_mode,
                        "per_step": t.per_step, "steps": [list(s) for s in t.steps]}
                       for t in plan.tracks]}


@dataclass
class Checkpoint:
    """A verified checkpoint: its header and, per track, its film and slot steps."""

    path: Path
    header: dict
    films: list[TrackFilm]
    steps: list[np.ndarray]

    @property
    def seconds(self) -> float:
        return float(self.header.get("seconds", 0.0))

    def check_plan(self, plan: RenderPlan, device: str | None = None) -> None:
        """Refuse (one line) a checkpoint of another scene or of other render settings.

        One from another device is accepted with a warning: the samples are the same
        estimate, but another device may round differently.
        """
        h, p = self.header, self.path
        if h["scene_hash"] != plan.scene_hash:
            raise CheckpointError(f"{p}: checkpoint is of another scene (or the scene "
                                  "changed since): scene hash differs")
        for key, want in (("width", plan.width), ("height", plan.height), ("seed", plan.seed),
                          ("integrator", plan.integrator)):
            if h[key] != want:
                raise CheckpointError(f"{p}: checkpoint has {key} = {h[key]}, this render "
                                      f"{key} = {want}")
        for saved, t in zip(h["tracks"], plan.tracks):
            what = "photons" if t.photons else "spp"
            if saved["total"] != t.total:
                raise CheckpointError(f"{p}: checkpoint has {what} = {saved['total']}, this "
                                      f"render {what} = {t.total}")
            if saved.get("per_step", 0) != t.per_step:
                raise CheckpointError(f"{p}: checkpoint has {saved.get('per_step', 0)} "
                                      f"photons per pass, this render {t.per_step}")
            if [tuple(s) for s in saved["steps"]] != list(t.steps):
                raise CheckpointError(f"{p}: checkpoint splits the {t.what} into other "
                                      "steps (spp_per_pass or the photon batch differs)")
        if device is not None and h.get("device", device) != device:
            warnings.warn(f"{p}: checkpoint was rendered on {h['device']}, resuming on "
                          f"{device}: the image will not be bit-identical to either "
                          "device's", stacklevel=3)

    def progress(self, plan: RenderPlan) -> Progress:
        """The render state to continue from (after :meth:`check_plan`)."""
        return Progress(plan, self.films, self.steps)


def write_checkpoint(path, progress: Progress, *, seconds: float, device: str = "cpu",
                     scene_name: str = "") -> Path:
    """Write ``progress`` to ``path`` atomically (a temporary file, fsync, rename)."""
    plan = progress.plan
    arrays = []
    for t, film, steps in zip(plan.tracks, progress.films, progress.steps):
        arrays += [(f"{t.name}.sums", np.ascontiguousarray(film.sums, "<f8")),
                   (f"{t.name}.count", np.ascontiguousarray(film.count, "<i8")),
                   (f"{t.name}.steps", np.ascontiguousarray(steps, "<i8"))]
    header = {"format": "spectral-checkpoint", "version": FORMAT_VERSION,
              "scene": scene_name, **_plan_header(plan),
              "rays": [int(f.rays) for f in progress.films],
              "units_done": progress.units_done, "units": plan.units,
              "seconds": round(float(seconds), 6), "device": device,
              "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
              "checksum": "sha256 of all preceding bytes, in the last 32 bytes",
              "arrays": [{"name": n, "dtype": a.dtype.str, "shape": list(a.shape)}
                         for n, a in arrays]}
    hbytes = json.dumps(header, separators=(",", ":")).encode()
    total = _PREFIX.size + len(hbytes) + sum(a.nbytes for _, a in arrays) + _DIGEST
    digest = hashlib.sha256()
    with atomic_write(path, fsync=True) as tmp, open(tmp, "wb") as f:
        for chunk in (_PREFIX.pack(MAGIC, FORMAT_VERSION, total, len(hbytes)), hbytes,
                      *(memoryview(a).cast("B") for _, a in arrays)):
            digest.update(chunk)
            f.write(chunk)
        f.write(digest.digest())
    return Path(path)


def _verified_body(path: Path, blob: bytes) -> tuple[memoryview, int]:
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
    return body, hlen


def read_checkpoint(path) -> Checkpoint:
    """Read and verify a checkpoint; :class:`CheckpointError` (one line) if it is not sound."""
    path = Path(path)
    try:
        blob = path.read_bytes()
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no checkpoint to resume from") from None
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read checkpoint: {exc.strerror or exc}") from None
    body, hlen = _verified_body(path, blob)
    # The checksum held, so what follows only fails for a file written by something else.
    try:
        header = json.loads(bytes(body[_PREFIX.size:_PREFIX.size + hlen]))
        if header.get("format") != "spectral-checkpoint":
            raise ValueError("format field")
        arrays, off = {}, _PREFIX.size + hlen
        for spec in header["arrays"]:
            dt = np.dtype(spec["dtype"])
            n = int(np.prod(spec["shape"], dtype=np.int64))
            arrays[spec["name"]] = np.frombuffer(body, dt, count=n, offset=off).reshape(
                spec["shape"]).copy()
            off += n * dt.itemsize
        if off != len(body):
            raise ValueError("array sizes do not add up to the file")
        ck = _assemble(path, header, arrays)
    except (ValueError, KeyError, TypeError, ParameterError) as exc:  # an unknown track too
        raise CheckpointError(f"{path}: checkpoint is malformed ({exc})") from None
    return ck


def _assemble(path: Path, header: dict, arrays: dict) -> Checkpoint:
    w, h = int(header["width"]), int(header["height"])
    films, steps = [], []
    for i, t in enumerate(header["tracks"]):
        name = t["name"]
        film = TrackFilm(w, h)
        film.sums[...] = arrays[f"{name}.sums"]
        film.count[...] = arrays[f"{name}.count"]
        film.rays = int(header["rays"][i])
        regions = track_regions(name, w, h, int(header["tile"]))
        _check_consistent(film, arrays[f"{name}.steps"], regions,
                          [tuple(s) for s in t["steps"]], name)
        films.append(film)
        steps.append(arrays[f"{name}.steps"])
    return Checkpoint(path, header, films, steps)


def _check_consistent(film: TrackFilm, steps: np.ndarray, regions, ranges, name: str) -> None:
    if steps.shape != (len(regions),):
        raise ValueError(f"{name}: slot steps do not match the slots")
    done = np.concatenate([[0], np.cumsum([b - a for a, b in ranges])])
    for k, (x, y, tw, th) in enumerate(regions):
        q = int(steps[k])
        if not 0 <= q <= len(ranges):
            raise ValueError(f"{name}: slot {k} claims {q} steps of {len(ranges)}")
        if np.any(film.count[y:y + th, x:x + tw] != done[q]):
            raise ValueError(f"{name}: counts of slot {k} do not match its steps")
    if not np.all(np.isfinite(film.sums)):
        raise ValueError(f"{name}: non-finite sums")


@dataclass
class Checkpointer:
    """Writes the render state every ``every`` seconds, and when told to at the end.

    A write that fails (a full disk, a folder gone read-only) must not cost the render: it
    warns once, the render goes on, and the next write (at the latest the final one) tries
    again. ``current`` says whether the last write that was asked for succeeded, so a
    caller knows whether the checkpoint holds the samples.
    """

    path: Path | None
    every: float = 5.0
    device: str = "cpu"
    scene_name: str = ""
    seconds_before: float = 0.0
    t0: float = field(default_factory=time.perf_counter)
    last: float = field(default_factory=time.perf_counter)
    writes: int = 0
    current: bool = False
    failures: int = 0

    def maybe(self, progress: Progress, force: bool = False) -> None:
        if self.path is None:
            return
        now = time.perf_counter()
        if force or now - self.last >= self.every:
            try:
                write_checkpoint(self.path, progress, seconds=self.elapsed(),
                                 device=self.device, scene_name=self.scene_name)
            except OutputError as exc:
                self.current = False
                self.failures += 1
                if self.failures == 1:
                    warnings.warn(f"checkpoint not written ({exc}); the render goes on and "
                                  "will try again", CheckpointWarning, stacklevel=2)
            else:
                self.current = True
                self.writes += 1
            self.last = time.perf_counter()

    def elapsed(self) -> float:
        return self.seconds_before + time.perf_counter() - self.t0
