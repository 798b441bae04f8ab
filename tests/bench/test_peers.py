"""Peers run in the same command where their environments exist; their JSON records parse."""

from pathlib import Path

import pytest

from spectral.bench import rays

HAVE_EMBREE = (Path.home() / ".venvs" / "peer-ray" / "bin" / "python").exists()


@pytest.mark.skipif(not HAVE_EMBREE, reason="embreex is not installed in ~/.venvs/peer-ray")
def test_rays_runs_embree_beside_ours(capsys):
    assert rays.main(["--rays", "20000", "--runs", "1", "--subdivisions", "3", "--peers"]) == 0
    out = capsys.readouterr().out
    assert "Embree 4 (embreex), 2 thread(s), this run" in out


def test_a_missing_peer_is_said_not_failed(tmp_path, capsys):
    assert rays.main(["--rays", "2000", "--runs", "1", "--subdivisions", "2", "--peers",
                      "--peers-dir", str(tmp_path)]) == 0
    assert "Embree 4 (side by side): not available" in capsys.readouterr().out
