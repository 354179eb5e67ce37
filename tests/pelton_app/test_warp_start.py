"""Warp's start-up on a CPU run: no missing-driver notice, nothing else lost."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from pelton_app.warp_start import DRIVER_NOTICE

REPO = Path(__file__).resolve().parents[2]


def start(code):
    """Run Python ``code`` in a fresh process (this checkout's packages) and return it done."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True, timeout=300)


def test_a_cpu_start_drops_the_driver_notice_and_keeps_the_rest():
    plain = start("import warp; warp.init()")
    if DRIVER_NOTICE not in plain.stderr:
        pytest.skip("this machine has a CUDA driver: Warp prints no notice to drop")
    quiet = start("import sys; from pelton_app.warp_start import start_warp; start_warp('cpu'); "
                  "import warp; print(warp.config.log_level == warp.LOG_WARNING); print('after', file=sys.stderr)")
    assert quiet.returncode == 0, quiet.stderr
    assert quiet.stdout.strip() == "True"
    assert quiet.stderr == "after\n"  # the notice gone, what comes after it still written
    gpu = start("from pelton_app.warp_start import start_warp; start_warp('cuda')")
    assert DRIVER_NOTICE in gpu.stderr  # asked for a GPU, the notice says why there is none
