"""Bad inputs and environment faults, run through the command line in subprocesses.

Every case asserts the exit status (2 for the user's input, 1 for the environment), exactly
one line on stderr that names the culprit (the flag, the file, the field), no traceback, and
no file left behind: no ``*.part``, no half-written output, nothing in the output folder.

Output-path faults use real file systems: a read-only tmpfs and a 64 KiB tmpfs (a full
disk), mounted here as root; where mounting is not possible they are skipped with the
reason. The full disk is also made with ``RLIMIT_FSIZE`` in the child (SIGXFSZ ignored, so a
write past the limit fails with EFBIG), which works everywhere.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
SMALL = ["--size", "32x24", "--spp", "2", "--quiet"]


def spectral(*args, cwd, env=None, stdout=None, preexec_fn=None, timeout=300):
    full_env = {**os.environ, "PYTHONPATH": str(ROOT), "PYTHONDONTWRITEBYTECODE": "1",
                **(env or {})}
    return subprocess.run([sys.executable, "-m", "spectral", *map(str, args)], cwd=cwd,
                          env=full_env, stdout=stdout or subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, timeout=timeout,
                          preexec_fn=preexec_fn)


def one_line(p, status: int, *culprits: str) -> str:
    """The single stderr line of a run that exited with ``status``, naming ``culprits``."""
    assert p.returncode == status, (p.returncode, p.stderr)
    assert "Traceback" not in p.stderr, p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, p.stderr
    for c in culprits:
        assert c in lines[0], (c, lines[0])
    return lines[0]


def files_in(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


# --------------------------------------------------------------------------- bad input

LONG = "n" * 300

BAD_INPUT = [
    # (arguments, culprit named in the line)
    (["render", "whitted", "-o", "x.jpg"], "x.jpg"),
    (["render", "whitted", "-o", "x"], "format"),
    (["render", "whitted", "-o", "folder.png"], "folder.png"),
    (["render", "whitted", "-o", "afile/x.png"], "afile"),
    (["render", "whitted", "-o", f"{LONG}.png"], "longer than 255"),
    (["render", "whitted", "-o", "/".join(["d"] * 2100) + "/x.png"], "too long"),
    (["render", "whitted", "--size", "0x24"], "--size"),
    (["render", "whitted", "--size", "20000x24"], "--size"),
    (["render", "whitted", "--spp", "0"], "--spp"),
    (["render", "whitted", "--spp", "-4"], "--spp"),
    (["render", "whitted", "--seed", "-1"], "--seed"),
    (["render", "whitted", "--threads", "-1"], "--threads"),
    (["render", "whitted", "--threads", "0"], "--threads"),
    (["render", "whitted", "--exposure", "nan"], "--exposure"),
    (["render", "whitted", "--exposure", "inf"], "--exposure"),
    (["render", "whitted", "--time", "nan"], "--time"),
    (["render", "whitted", "--time", "-1"], "--time"),
    (["render", "newton-prism", "--photons", "2147483648"], "--photons"),
    (["render", "whitted", "--checkpoint", "folder"], "folder"),
    (["render", "whitted", "--frames", "2", "--sweep", "camera-orbit:90", "-o", "a.exr"],
     ".png"),
    (["raster", "scenes/meshes/gem.obj", "--ssaa", "0"], "--ssaa"),
    (["raster", "scenes/meshes/gem.obj", "--threads", "0"], "--threads"),
    (["raster", "scenes/meshes/gem.obj", "--size", "0x10"], "--size"),
    (["raster", "scenes/meshes/gem.obj", "-o", "folder.png"], "folder.png"),
    (["raster", "scenes/meshes/gem.obj", "-o", "x.tif"], "x.tif"),
    (["trace", "bench-prism", "--origin", "1,2", "--direction", "1,0,0"], "--origin"),
    (["trace", "bench-prism", "--origin", "0,0,0", "--direction", "0,0,0"], "--direction"),
    (["trace", "bench-prism", "--origin", "0,0,0", "--direction", "1,0,0",
      "--wavelength", "1000"], "--wavelength"),
    (["trace", "bench-prism", "--origin", "0,0,0", "--direction", "1,0,0",
      "--max-events", "0"], "--max-events"),
    (["trace", "bench-prism", "--origin", "nan,0,0", "--direction", "1,0,0"], "--origin"),
    (["diagram", "bench-prism", "-o", "folder.png"], "folder.png"),
    (["diagram", "bench-prism", "-o", "afile/d.png"], "afile"),
    (["check", "-o", "folder.png", "--only", "snell"], "folder.png"),
]


@pytest.fixture
def workdir(tmp_path):
    (tmp_path / "scenes").symlink_to(ROOT / "scenes")
    (tmp_path / "folder.png").mkdir()
    (tmp_path / "folder").mkdir()
    (tmp_path / "afile").write_text("a file where a folder should be")
    return tmp_path


@pytest.mark.parametrize("args, culprit", BAD_INPUT, ids=lambda v: " ".join(map(str, v))[:60]
                         if isinstance(v, list) else None)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(workdir, args, culprit):
    before = files_in(workdir)
    one_line(spectral(*args, cwd=workdir), 2, culprit)
    assert files_in(workdir) == before


def test_a_render_larger_than_memory_is_refused_up_front(workdir):
    from spectral.limits import machine_memory

    pixels = 16384 * 16384
    if (machine_memory() or 0) > 3 * 32 * pixels:   # films of two tracks + the result
        pytest.skip("this machine could hold a 16384x16384 'both' render")
    p = spectral("render", "whitted", "--size", "16384x16384", "--integrator", "both",
                 "--photons", "1000", cwd=workdir, timeout=60)
    line = one_line(p, 2, "--size", "16384x16384", "GiB")
    assert "this machine has" in line


def _textured_scene(folder: Path, texture: str) -> Path:
    f = folder / "textured.toml"
    f.write_text(f'''[render]
width = 8
height = 8
spp = 1
[materials.t]
texture = {{ type = "image", file = "{texture}" }}
[[objects]]
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]
material = "t"
[[lights]]
type = "point"
position = [0, 0, 5]
''')
    return f


@pytest.mark.parametrize("command", ["validate", "render"])
def test_a_texture_that_is_not_an_image_is_one_line_in_validate_and_render(workdir, command):
    (workdir / "tex.png").write_text("not an image")
    scene = _textured_scene(workdir, "tex.png")
    extra = ["-o", "t.png", "--quiet"] if command == "render" else []
    line = one_line(spectral(command, scene, *extra, cwd=workdir), 2,
                    "materials.t.texture.file", "tex.png")
    assert "plugin" not in line and "pip install" not in line


def test_validate_and_render_refuse_a_missing_texture_with_the_same_line(workdir):
    scene = _textured_scene(workdir, "missing.png")
    a = one_line(spectral("validate", scene, cwd=workdir), 2, "missing.png")
    b = one_line(spectral("render", scene, "-o", "t.png", "--quiet", cwd=workdir), 2)
    assert a.split("error: ", 1)[1] == b.split("error: ", 1)[1]


def test_validate_refuses_a_mesh_render_would_refuse(workdir):
    (workdir / "bad.obj").write_text("v 0 0 0\nv 1 0 0\n")        # no faces
    f = workdir / "m.toml"
    f.write_text('[materials.m]\nkd = 0.2\n'
                 '[[objects]]\ntype = "mesh"\nfile = "bad.obj"\nmaterial = "m"\n'
                 '[[lights]]\ntype = "point"\nposition = [0, 0, 5]\n')
    a = one_line(spectral("validate", f, cwd=workdir), 2, "objects[0].file")
    b = one_line(spectral("render", f, "-o", "m.png", "--quiet", cwd=workdir), 2)
    assert a.split("error: ", 1)[1] == b.split("error: ", 1)[1]


@pytest.mark.parametrize("command", [["schema"], ["validate", "whitted"], ["scenes"]])
def test_a_full_standard_output_is_one_line_exit_1(workdir, command):
    with open("/dev/full", "w") as full:
        p = spectral(*command, cwd=workdir, stdout=full)
    one_line(p, 1, "standard output", "No space left")


def test_help_states_the_exit_statuses(workdir):
    text = spectral("render", "--help", cwd=workdir).stdout
    for status in ("130", "143", " 1 ", " 2 "):
        assert status in text
    assert "exit status" in spectral("schema", "--help", cwd=workdir).stdout


# --------------------------------------------------------------------------- real file systems

def _mount(path: Path, options: str) -> str | None:
    """Mount a tmpfs at ``path``; None, or why it could not be mounted."""
    path.mkdir(exist_ok=True)
    if shutil.which("mount") is None:
        return "no mount command"
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)],
                       capture_output=True, text=True)
    return None if p.returncode == 0 else f"cannot mount a tmpfs ({p.stderr.strip()})"


@pytest.fixture
def readonly(tmp_path):
    d = tmp_path / "ro"
    why = _mount(d, "ro,size=1m")
    if why:
        pytest.skip(f"read-only folder: {why}")
    yield d
    subprocess.run(["umount", str(d)], check=False)


@pytest.fixture
def full_disk(tmp_path):
    d = tmp_path / "full"
    why = _mount(d, "size=64k")
    if why:
        pytest.skip(f"full disk: {why}")
    yield d
    subprocess.run(["umount", str(d)], check=False)


READONLY = [
    (["render", "whitted", *SMALL], "x.png"),
    (["render", "whitted", *SMALL], "sub/x.png"),
    (["raster", "scenes/meshes/gem.obj", "--size", "32x32"], "x.png"),
    (["diagram", "bench-prism"], "x.png"),
    (["check", "--only", "snell"], "physics.md"),
    (["render", "whitted", *SMALL, "--checkpoint"], "x.ckpt"),
]


@pytest.mark.parametrize("args, name", READONLY, ids=lambda v: " ".join(v)[:40]
                         if isinstance(v, list) else v)
def test_a_read_only_folder_fails_before_the_work_with_exit_1(workdir, readonly, args, name):
    dest = readonly / name
    if args[-1] == "--checkpoint":
        args = [*args, dest, "-o", workdir / "ok.png"]
    else:
        args = [*args, "-o", dest]
    one_line(spectral(*args, cwd=workdir), 1, str(readonly), "ead-only")
    assert files_in(readonly) == []
    assert not list(workdir.glob("ok.*"))


def test_a_full_disk_keeps_the_samples_and_says_where(workdir, full_disk, tmp_path):
    keep = tmp_path / "tmp"
    keep.mkdir()
    args = ["render", "whitted", "--size", "128x96", "--spp", "2", "--quiet"]
    p = spectral(*args, "-o", full_disk / "x.png", cwd=workdir, env={"TMPDIR": str(keep)})
    line = one_line(p, 1, str(full_disk / "x"), "No space left on device", str(keep))
    assert files_in(full_disk) == []
    kept = list(keep.glob("spectral-whitted-*.npy"))
    assert len(kept) == 1 and str(kept[0]) in line
    ok = spectral(*args, "-o", workdir / "ok.png", cwd=workdir)
    assert ok.returncode == 0, ok.stderr
    np.testing.assert_array_equal(np.load(kept[0]), np.load(workdir / "ok.npy"))


def test_a_full_disk_names_the_checkpoint_that_holds_the_samples(workdir, full_disk):
    ckpt = workdir / "x.ckpt"
    p = spectral("render", "whitted", "--size", "128x96", "--spp", "2", "--quiet",
                 "-o", full_disk / "x.png", "--checkpoint", ckpt, cwd=workdir)
    one_line(p, 1, "No space left on device", f"checkpoint {ckpt}")
    assert files_in(full_disk) == []
    done = spectral("render", "whitted", "--size", "128x96", "--spp", "2", "--quiet",
                    "-o", workdir / "y.png", "--checkpoint", ckpt, "--resume", cwd=workdir)
    assert done.returncode == 0, done.stderr
    assert json.loads((workdir / "y.json").read_text())["resumed"] is True


def test_a_checkpoint_on_a_full_disk_warns_once_and_the_render_goes_on(workdir, full_disk):
    p = spectral("render", "whitted", "--size", "128x96", "--spp", "2", "--quiet",
                 "--exposure", "0", "-o", workdir / "x.png", "--checkpoint",
                 full_disk / "x.ckpt", cwd=workdir)
    assert p.returncode == 0, p.stderr
    warnings = [ln for ln in p.stderr.splitlines() if "warning" in ln]
    assert len(warnings) == 1 and "checkpoint not written" in warnings[0], p.stderr
    assert (workdir / "x.png").exists() and files_in(full_disk) == []


@pytest.mark.parametrize("args", [["raster", "scenes/meshes/gem.obj", "--size", "1024x1024"],
                                  ["diagram", "bench-prism"]], ids=["raster", "diagram"])
def test_a_full_disk_leaves_no_partial_file(workdir, full_disk, args):
    one_line(spectral(*args, "-o", full_disk / "x.png", cwd=workdir), 1,
             str(full_disk / "x.png"), "No space left on device")
    assert files_in(full_disk) == []


def _file_size_limit(limit: int):
    def set_limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)   # EFBIG instead of death
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return set_limit


def test_a_file_size_limit_is_one_line_and_leaves_nothing(workdir):
    args = ["render", "whitted", "--size", "128x96", "--spp", "2", "--quiet", "-o", "o/x.png"]
    warm = spectral(*args[:-2], "-o", "warm.png", cwd=workdir)   # compile outside the limit
    assert warm.returncode == 0, warm.stderr
    p = spectral(*args, cwd=workdir, preexec_fn=_file_size_limit(64 * 1024))
    one_line(p, 1, "o/x.npy", "too large")
    assert not (workdir / "o").exists()
    assert not list(workdir.rglob("*.part"))
