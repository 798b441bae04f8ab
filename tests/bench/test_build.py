"""``spectral bench build`` times both mesh structures and reports them, per mesh."""

import json
import re

from spectral.cli import main


def test_build_prints_a_row_and_two_records_per_mesh(capsys):
    assert main(["bench", "--json", "build", "--subdivisions", "1", "2", "--runs", "1"]) == 0
    captured = capsys.readouterr()
    rows = re.findall(r"^\s+([\d,]+)\s+([\d.]+) s\s+([\d,]+)\s+(\d+)\s+([\d.]+) s",
                      captured.err, re.M)
    assert [int(r[0].replace(",", "")) for r in rows] == [80, 320]   # 20·4^k triangles
    records = [json.loads(line) for line in captured.out.splitlines()]
    assert len(records) == 4
    for r in records:
        assert r["bench"] == "build" and r["seconds"] > 0 and r["mtris_per_s"] > 0
        assert {"load_before", "load_after"} <= set(r)
    assert sum(r["who"].startswith("ours") for r in records) == 2
