"""Every script in bench/ runs, in a short smoke mode: figures printed, not asserted."""

import os
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Each script's arguments for a run of seconds; a script without an entry fails the test below.
SMOKE = {
    'bench_cold_tick.py': ['--ticks', '20'],
    'bench_first_compile.py': ['--smoke'],
    'bench_full_vehicle.py': ['--minutes', '0.05', '--repeat', '1'],
    'bench_kernel_flags.py': ['--smoke'],
    'bench_nonlinear.py': ['--duration', '0.5', '--repeat', '1', '--energy-duration', '0.5'],
    'bench_replay.py': ['--minutes', '0.05', '--long-minutes', '0.1', '--short-seconds', '0.5',
                        '--run-seconds', '1', '--session-minutes', '0.05', '--repeat', '1'],
    'bench_sim_node.py': ['--duration', '2', '--pings', '50'],
    'bench_study.py': ['--cases', '3', '--duration', '1', '--repeats', '1'],
    'probe_match_race.py': ['--trials', '1', '--settle', '0.02'],
}
SCRIPTS = sorted(p.name for p in (ROOT / 'bench').glob('*.py'))


def test_every_bench_script_has_a_smoke_run():
    assert sorted(SMOKE) == SCRIPTS


@pytest.mark.ros
@pytest.mark.parametrize('script', SCRIPTS)
def test_the_bench_script_runs(script, tmp_path):
    # A DDS domain of its own (the suite's are 100-199): no node of this process is seen there.
    env = dict(os.environ, PYTHONPATH=str(ROOT), ROS_DOMAIN_ID=str(200 + os.getpid() % 30))
    result = subprocess.run([sys.executable, str(ROOT / 'bench' / script), *SMOKE[script]],
                            cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.strip(), f'{script} printed no figures'
