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


def test_json_gives_one_record_per_measurement(capsys):
    import json

    from spectral.cli import main

    assert main(["bench", "stages", "--json", "--size", "16", "--spp", "2", "--runs", "1"]) == 0
    captured = capsys.readouterr()
    records = [json.loads(line) for line in captured.out.splitlines()]
    assert len(records) == 3 and "launch set-up" in captured.err     # the table on stderr
    for r in records:
        assert r["bench"] == "stages" and r["who"].startswith("ours") and r["threads"] == 1
        assert r["seconds"] > 0 and r["ns_per_sample"] > 0
        assert {"load_before", "load_after"} <= set(r)
