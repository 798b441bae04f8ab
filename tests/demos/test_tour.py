"""``demos/tour.ipynb`` runs top to bottom, shows its images inline, and is committed
without outputs, as ``demos/build_tour.py`` builds it."""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = ROOT / "demos" / "tour.ipynb"

MISSING = [m for m in ("nbclient", "nbformat", "ipykernel")
           if importlib.util.find_spec(m) is None]
pytestmark = pytest.mark.skipif(
    bool(MISSING), reason=f"{', '.join(MISSING)} not installed (pip install '.[test]')")


def _read():
    import nbformat

    return nbformat.read(NOTEBOOK, as_version=4)


def test_the_notebook_is_committed_without_outputs():
    for cell in _read().cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None


def test_the_notebook_is_what_its_builder_builds():
    import nbformat

    spec = importlib.util.spec_from_file_location("build_tour", ROOT / "demos" / "build_tour.py")
    builder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(builder)
    assert nbformat.writes(builder.build()) + "\n" == NOTEBOOK.read_text(encoding="utf-8")


def test_the_notebook_runs_top_to_bottom_with_inline_images(tmp_path):
    from nbclient import NotebookClient

    nb = _read()
    started = time.monotonic()
    NotebookClient(nb, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    seconds = time.monotonic() - started
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) == 4  # prism pair, lens pair, rainbow, the bench's ray plot
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    # the bench cell prints each traced deviation beside the closed form's: they agree
    lines = [l for l in text.splitlines() if "closed form" in l]
    assert len(lines) == 5
    for line in lines:
        traced, closed = (float(w.rstrip("°")) for w in line.split() if w.endswith("°"))
        assert traced == pytest.approx(closed, abs=2e-3)
    assert seconds < 120, f"the tour took {seconds:.0f} s; it is meant to take seconds"
