"""Every command the README shows is run here, as written, and must succeed.

Commands run in a temporary folder (so their outputs do not touch the checkout's
``results/``) where ``scenes`` points at the project's scene files. ``pip install`` lines are
the fresh-environment test's (tests/cli/test_cli.py); the test command itself is this suite.
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    out = []
    for block in re.findall(r"```sh\n(.*?)```", text, re.S):
        for line in block.splitlines():
            line = re.split(r"\s+#", line)[0].strip()
            for part in (p.strip() for p in line.split("&&")):
                if part.startswith("spectral "):
                    out.append(part)
    return out


COMMANDS = readme_commands()


def test_the_readme_has_its_commands():
    assert any(c.startswith("spectral render whitted") for c in COMMANDS)
    assert len(COMMANDS) >= 10


HAVE_MITSUBA = (Path.home() / ".venvs" / "peer-mi" / "bin" / "python").exists()


@pytest.mark.parametrize("command", COMMANDS)
def test_readme_command_runs(command, tmp_path):
    if "bench mitsuba" in command and not HAVE_MITSUBA:
        pytest.skip("Mitsuba 3 is not installed in ~/.venvs/peer-mi")
    (tmp_path / "scenes").symlink_to(ROOT / "scenes")
    cmd = command.replace("spectral ", f"{shlex.quote(sys.executable)} -m spectral ", 1)
    p = subprocess.run(cmd, shell=True, cwd=tmp_path, capture_output=True, text=True,
                       timeout=300, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin",
                                         "HOME": str(Path.home())})
    assert p.returncode == 0, f"{command}\n{p.stderr[-2000:]}"
    assert "Traceback" not in p.stderr
