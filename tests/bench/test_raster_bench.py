"""``spectral bench raster``: its rows file (each stage's milliseconds) and its JSON lines can
both be asked for, after the benchmark's name."""

import json

from spectral.bench.raster import MODES
from spectral.cli import main


def test_rows_file_and_json_lines_after_the_name(tmp_path, capsys):
    rows_file = tmp_path / "rows.json"
    assert main(["bench", "raster", "--json", "--meshes", "ico6", "--frames", "1", "--size",
                 "32", "--threads", "2", "--rows-json", str(rows_file)]) == 0
    lines = [json.loads(s) for s in capsys.readouterr().out.splitlines()]
    measured = [r for r in lines if r["who"].startswith("ours")]
    assert {(r["who"], r["threads"]) for r in measured} == {
        (f"ours ico6 {m}", t) for m in MODES for t in (1, 2)}
    rows = json.loads(rows_file.read_text())["rows"]
    assert len(rows) == 2 * len(MODES)
    for r in rows:
        assert r["fps"] > 0 and r["covered"] > 0 and r["tris"] == 81920
        assert set(r["stages_ms"]) == {"vertices", "bin_count", "bin_write", "tiles"}
