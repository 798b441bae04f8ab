"""colour-science is imported without its plotting package (and matplotlib's pyplot, half a
second of every command's start) until something asks for it; then it is the real one."""

import subprocess
import sys

CHECK = """
import sys
import spectral.render, spectral.cli, spectral.physics.spectrum
print("pyplot before:", "matplotlib.pyplot" in sys.modules)
import colour
from colour.plotting import plot_single_sd
import colour.plotting.diagrams
print("plotting works:", callable(plot_single_sd), colour.plotting.plot_single_sd is plot_single_sd,
      type(sys.modules["colour.plotting"]).__name__, "matplotlib.pyplot" in sys.modules)
"""


def test_colour_plotting_waits_for_its_first_use():
    p = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    assert "pyplot before: False" in p.stdout
    assert "plotting works: True True module True" in p.stdout
