"""The stage breakdown benchmark runs and reports each stage in nanoseconds per sample."""

import re

from spectral.bench import stages


def test_stages_prints_each_stage_and_the_launch_set_up(capsys):
    assert stages.main(["--size", "32", "--spp", "2", "--runs", "1"]) == 0
    out = capsys.readouterr().out
    values = [float(v) for v in re.findall(r"\s(\d+\.\d) ns  \(stage", out)]
    assert len(values) == 3 and all(v > 0 for v in values)
    assert values[0] < values[2]                      # the full kernel costs more than its part
    assert "launch set-up per pixel and pass" in out
