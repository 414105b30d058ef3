"""The demo: sim_node in its own process on the built-in bus, driven and reported."""

import os
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.ros
def test_demo_runs_and_reports():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    result = subprocess.run([sys.executable, '-m', 'panhard_ros.cli.demo', '--duration', '3'],
                            env=env, capture_output=True, text=True, timeout=90, cwd=ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    out = result.stdout
    assert 'sim_node exit code 0' in out and 'rejected inputs: none' in out
    rows = [line for line in out.splitlines() if line[:6].strip().replace('.', '').isdigit()]
    assert len(rows) >= 3
    rtf = float(out.split('real_time_factor ')[1].split(',')[0])
    assert 0.9 < rtf < 1.1
