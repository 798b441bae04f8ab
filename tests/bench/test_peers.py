"""Peers run in the same command where their environments exist; their JSON records parse."""

from pathlib import Path

import numpy as np
import pytest

from spectral.bench import rays
from spectral.geometry.morton import morton_codes

HAVE_EMBREE = (Path.home() / ".venvs" / "peer-ray" / "bin" / "python").exists()


@pytest.mark.skipif(not HAVE_EMBREE, reason="embreex is not installed in ~/.venvs/peer-ray")
def test_rays_runs_embree_beside_ours_on_the_same_rays(capsys):
    """Embree casts our rays at our mesh: an independent reference for the 4-wide BVH's
    hits (every hit or miss the same, distances to float32 round-off) and its rates."""
    assert rays.main(["--rays", "20000", "--runs", "1", "--subdivisions", "3", "--peers"]) == 0
    out = capsys.readouterr().out
    for kind in ("random", "camera", "sorted"):
        line = next(x for x in out.splitlines() if x.startswith(f"Embree 4 (embreex), {kind}"))
        same, total = (int(x.replace(",", "")) for x in
                       line.split("as ours on ")[1].split(" rays")[0].split(" of "))
        assert total > 19000 and same >= total - 2  # a grazing ray may go either way
        assert float(line.split("distances within ")[1].split()[0]) < 1e-4
    assert out.count("2 threads, this run:") == 3 and out.count("ours/peer") >= 6


def test_a_missing_peer_is_said_not_failed(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(rays, "EMBREE_ENV", str(tmp_path / "no-venv"))
    assert rays.main(["--rays", "2000", "--runs", "1", "--subdivisions", "2", "--peers"]) == 0
    out = capsys.readouterr().out
    assert "Embree 4 (side by side): not available (python3 -m venv " in out
    assert "pip install embreex numpy" in out
    # both mesh structures, on random, camera and sorted random rays, agreeing on every ray
    for rays_kind in ("random rays", "camera rays", "sorted rays"):
        assert rays_kind in out
    assert out.count("agree on 100.0000 % of the rays") == 3
    assert out.count("4-wide / wp.mesh_query_ray") == 6
    assert out.count("the random rays sorted by where they go run") == 2   # 1 and 2 threads


def test_the_sorted_rays_are_the_random_rays_in_another_order():
    """The sorted set's rate compares with the random set's only if every ray is the same
    and only the order changed; and the order must actually gather rays aimed alike."""
    o, d = rays._rays(5000, seed=3)
    so, sd = rays._sorted_rays(o, d)
    pair = lambda a, b: np.lexsort(np.hstack([a, b]).T[::-1])
    assert np.array_equal(np.hstack([o, d])[pair(o, d)], np.hstack([so, sd])[pair(so, sd)])
    step = lambda a: float(np.median(np.linalg.norm(np.diff(a, axis=0), axis=1)))
    aim, s_aim = o + 3.0 * d, so + 3.0 * sd
    assert step(s_aim) < 0.2 * step(aim)          # neighbours aim at nearby points
    # Morton keys: interleaved bits, x lowest
    q = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [3, 0, 0], [1023, 1023, 1023]])
    assert morton_codes(q).tolist() == [1, 2, 4, 9, (1 << 30) - 1]


def test_the_embree_script_runs_on_its_own(tmp_path):
    """The script Embree runs imports nothing of this package (its environment has none)."""
    import ast

    tree = ast.parse(rays.EMBREE_SCRIPT.read_text(encoding="utf-8"))
    names = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import)
             for a in n.names}
    names |= {n.module.split(".")[0] for n in ast.walk(tree)
              if isinstance(n, ast.ImportFrom) and n.module}
    assert names <= {"json", "statistics", "sys", "threading", "time", "numpy", "embreex"}


def test_missing_raster_and_s1_peers_are_said_not_failed(tmp_path, capsys):
    from types import SimpleNamespace

    from spectral.bench import raster, trace

    assert raster.main(["--meshes", "ico6", "--frames", "1", "--size", "32", "--peers",
                        "--peers-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "OpenGL llvmpipe (side by side): not run: its script mgl_anchor.py" in out
    a = SimpleNamespace(size=32, spp=1, peers_dir=str(tmp_path))
    assert trace.run_s1_peers(a) == {name: None for name, *_ in trace.S1_PEERS}


HAVE_GL = (Path.home() / ".venvs" / "peer-gl" / "bin" / "python").exists()


def test_raster_peer_figures_are_this_runs_or_marked_quoted():
    from spectral.bench import raster

    runs = [[{"mesh": "ico6_82k", "mode": "flat", "fps": 50.0}],
            [{"mesh": "ico6_82k", "mode": "flat", "fps": 70.0}]]
    assert raster._peer_fps(runs, "ico6", "flat", 512) == (60.0, "run")
    assert raster._peer_fps(runs, "ico6", "phong", 512) == (raster.PEER_FPS["ico6"]["phong"],
                                                            "quoted")
    assert raster._peer_fps(None, "ico8", "flat", 512)[1] == "quoted"


@pytest.mark.skipif(not HAVE_GL, reason="moderngl is not installed in ~/.venvs/peer-gl")
def test_raster_runs_llvmpipe_beside_ours(capsys):
    from spectral.bench import raster

    assert raster.main(["--meshes", "ico6", "--frames", "2", "--size", "64", "--peers"]) == 0
    out = capsys.readouterr().out
    assert " run " in out and "OpenGL llvmpipe (side by side):" not in out


def test_s1_peers_print_this_runs_median_or_say_they_are_missing(capsys):
    from types import SimpleNamespace

    from spectral.bench import trace

    a = SimpleNamespace(peers=True, peers_dir=None)
    runs = [{"Mitsuba 3 llvm_ad_spectral": 0.4, "LuxCoreRender PATHCPU": None},
            {"Mitsuba 3 llvm_ad_spectral": 0.6, "LuxCoreRender PATHCPU": None}]
    trace._peers(a, 1.0, 512 * 512 * 16, runs)
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if "Mitsuba 3 llvm_ad_spectral  " in ln
                and "in this run" not in ln and "(0.40" in ln)
    assert "0.50 s" in line and "ratio  0.50" in line
    # why it has no figure depends on this machine (not installed, or installed: it ran
    # and printed none); the reasons are tested one by one below
    assert "LuxCoreRender PATHCPU (side by side): " in out


def test_a_peer_not_run_says_which_step_is_missing(tmp_path):
    from spectral.bench.peers import not_available

    args = ("Embree 4", str(tmp_path / "venv"), "embreex", "bench_rays.py", str(tmp_path))
    assert "its script bench_rays.py was not found" in not_available(*args)
    (tmp_path / "bench_rays.py").write_text("print('no figures')\n")
    line = not_available(*args)
    assert "not available" in line and "pip install embreex" in line
    (tmp_path / "venv" / "bin").mkdir(parents=True)
    (tmp_path / "venv" / "bin" / "python").write_text("")
    assert "ran but printed no figures" in not_available(*args)


def test_peer_scripts_are_found_beside_the_current_folders_checkout(tmp_path, monkeypatch):
    """A package installed with ``pip install .`` runs from site-packages, not the checkout:
    the scripts are then looked for beside the folder it is run from."""
    from spectral.bench import peers

    (tmp_path / "shared" / "peers").mkdir(parents=True)
    (tmp_path / "repo").mkdir()
    monkeypatch.delenv(peers.ENV, raising=False)
    site = tmp_path / "lib" / "site-packages"
    monkeypatch.setattr(peers, "__file__", str(site / "spectral" / "bench" / "peers.py"))
    monkeypatch.chdir(tmp_path / "repo")
    assert peers.peers_dir() == tmp_path / "shared" / "peers"
    monkeypatch.chdir(tmp_path)
    assert peers.peers_dir() is None
