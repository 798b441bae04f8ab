"""The peers: their quoted figures (``peers.toml``, data) and the scripts that run them.

The peer scripts (Mitsuba 3, LuxCore, OpenGL side by side with ours) are not part of the
package: they are found in the folder named by ``SPECTRAL_PEERS`` (or a benchmark's
``--peers-dir``), else in ``shared/peers`` beside a checkout of this project. Embree's
(:mod:`spectral.bench.embree_sets`, which casts our own rays) ships with the package and is
named by its path.
"""

from __future__ import annotations

import json
import os
import subprocess
import tomllib
from importlib import resources
from pathlib import Path

ENV = "SPECTRAL_PEERS"


def quoted(section: str) -> dict:
    """The figures of one table of ``peers.toml`` (``"s1"``, ``"raster.ico6"``, ...)."""
    data = tomllib.loads(resources.files("spectral.bench").joinpath("peers.toml")
                         .read_text(encoding="utf-8"))
    for part in section.split("."):
        data = data[part]
    return data


def peers_dir(option: str | None = None) -> Path | None:
    """The folder of the peer scripts: ``option``, ``$SPECTRAL_PEERS``, or the checkout's
    ``../shared/peers``; None if none of them exists."""
    for candidate in (option, os.environ.get(ENV)):
        if candidate:
            p = Path(candidate).expanduser()
            return p if p.is_dir() else None
    # beside the checkout this module runs from (an editable install), or beside the current
    # folder's checkout (a package installed with `pip install .` runs from site-packages)
    checkout = Path(__file__).resolve().parents[2]   # spectral/bench/ → the repository
    for root in (checkout, Path.cwd()):
        p = root.parent / "shared" / "peers"
        if p.is_dir():
            return p
    return None


def _script(script: str | Path, folder: str | None) -> Path | None:
    """A peer script: one of this package's (an absolute path) or one in the peers folder."""
    if Path(script).is_absolute():
        return Path(script) if Path(script).exists() else None
    where = peers_dir(folder)
    return where / script if where is not None and (where / script).exists() else None


def not_available(name: str, venv: str, packages: str, script: str | Path,
                  folder: str | None = None) -> str:
    """The line a benchmark prints for a peer it could not run: why, and what to do."""
    path = _script(script, folder)
    if path is None:
        return (f"{name} (side by side): not run: its script {script} was not found (run from "
                f"the checkout beside shared/peers, or set --peers-dir or ${ENV})")
    if not (Path(venv).expanduser() / "bin" / "python").exists():
        return (f"{name} (side by side): not available (python3 -m venv {venv} && "
                f"{venv}/bin/pip install {packages})")
    return (f"{name} (side by side): {path} ran but printed no figures "
            f"(run it by hand with {venv}/bin/python to see why)")


def _peer_stdout(script: str | Path, args: list[str], venv: str, env: dict | None,
                 folder: str | None) -> list[str] | None:
    path = _script(script, folder)
    py = Path(venv).expanduser() / "bin" / "python"
    if path is None or not py.exists():
        return None
    out = subprocess.run([str(py), str(path), *args], capture_output=True, text=True,
                         timeout=600, env={**os.environ, **(env or {})})
    return out.stdout.splitlines()


def run_peer_rows(script: str | Path, args: list[str], venv: str, env: dict | None = None,
                  folder: str | None = None) -> list[dict] | None:
    """Run a peer script that prints one JSON object per line; all of them (None when the
    script or the environment is missing)."""
    lines = _peer_stdout(script, args, venv, env, folder)
    if lines is None:
        return None
    rows = []
    for line in lines:
        if line.startswith("{"):
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError:
                continue
    return rows


def run_peer(script: str, args: list[str], venv: str, env: dict | None = None,
             folder: str | None = None) -> dict | None:
    """Run a peer script in its own virtual environment; the JSON record it prints last, or
    None when the script or the environment is missing."""
    lines = _peer_stdout(script, args, venv, env, folder)
    if lines is None:
        return None
    for i in range(len(lines) - 1, -1, -1):      # the last JSON object, on one line or many
        if lines[i].startswith("{"):
            try:
                return json.loads("\n".join(lines[i:]))
            except json.JSONDecodeError:
                try:
                    return json.loads(lines[i])
                except json.JSONDecodeError:
                    continue
    return None
