"""The compiler-flags benchmark and the SPECTRAL_CPU_FLAGS setting it relies on."""

import os
import subprocess
import sys

from spectral.bench import flags


def test_the_flags_setting_reaches_warp():
    probe = "import spectral.device.runtime as r; print(repr(r.wp.config.cpu_compiler_flags))"
    env = {**os.environ, "SPECTRAL_CPU_FLAGS": "-march=native"}
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True,
                         text=True, check=True).stdout
    assert out.strip() == repr("-march=native")
    env.pop("SPECTRAL_CPU_FLAGS")
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True,
                         text=True, check=True).stdout
    assert out.strip() == repr(flags.DEFAULT)       # unset: Warp's own default, unchanged


def test_flags_benchmark_compares_with_the_default(capsys):
    assert flags.main(["--only", "0", "--size", "24", "--spp", "1", "--runs", "1",
                       "--rounds", "1", "--threads", "1"]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.startswith("Warp's default"))
    assert "1.00x" in line and "same bits" in line
