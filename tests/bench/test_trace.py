"""``spectral bench trace`` reports each render's rates and how many cores it kept busy."""

import json
import re

from spectral.cli import main


def test_trace_prints_rates_cores_busy_and_scaling(capsys):
    assert main(["bench", "--json", "trace", "--size", "24", "--spp", "2", "--runs", "1"]) == 0
    captured = capsys.readouterr()
    busy = [float(v) for v in re.findall(r"([\d.]+) cores busy\)", captured.err)]
    assert len(busy) >= 2 and all(0.0 < b < 8.0 for b in busy)
    records = [json.loads(line) for line in captured.out.splitlines()]
    ours = [r for r in records if r["who"].startswith("ours")]
    assert ours and all(r["cores_busy"] > 0 and r["samples_per_s"] > 0 for r in ours)
