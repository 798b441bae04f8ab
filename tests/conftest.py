"""Shared test set-up: the Warp devices to run on, and an option to check every float.

- ``device`` (a fixture, parametrised): ``"cpu"`` always, and ``"cuda:0"`` where Warp sees a
  CUDA device, so a kernel test written once runs on both.
- ``--verify-fp``: build the kernels with ``wp.config.verify_fp`` (Warp checks every value a
  kernel writes for NaN and Inf), slower; the kernel cache keeps such builds apart.
- The 4-wide BVHs of large meshes are cached in a folder of this session
  (``SPECTRAL_CACHE``), not in the user's ``~/.cache/spectral``.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile

if "SPECTRAL_CACHE" not in os.environ:
    os.environ["SPECTRAL_CACHE"] = tempfile.mkdtemp(prefix="spectral-test-cache-")
    atexit.register(shutil.rmtree, os.environ["SPECTRAL_CACHE"], True)


def pytest_addoption(parser):
    parser.addoption("--verify-fp", action="store_true", default=False,
                     help="build Warp kernels with wp.config.verify_fp (NaN/Inf checks)")


def pytest_configure(config):
    if config.getoption("--verify-fp"):
        import warp as wp

        wp.config.verify_fp = True


def _devices() -> list[str]:
    from spectral.device.runtime import wp

    return ["cpu"] + [str(d) for d in wp.get_cuda_devices()][:1]


def pytest_generate_tests(metafunc):
    if "device" in metafunc.fixturenames:
        metafunc.parametrize("device", _devices())
