"""`pip install '.[ros]'` into a fresh venv, as the README says: a node that runs and records."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time
import venv

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.install


def test_pip_install_with_the_ros_extra_gives_a_working_recording_node(tmp_path):
    env_dir = tmp_path / 'venv'
    venv.create(env_dir, with_pip=True)
    python = env_dir / 'bin' / 'python'
    result = subprocess.run([str(python), '-m', 'pip', 'install', '--quiet', f'{ROOT}[ros]'],
                            capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    recording = tmp_path / 'fresh.mcap'
    env = {k: v for k, v in os.environ.items() if k not in ('PYTHONPATH', 'VIRTUAL_ENV')}
    proc = subprocess.Popen([str(env_dir / 'bin' / 'sim_node'), '--ros-args', '-r',
                             '__ns:=/fresh_install', '-p', f'recording.path:={recording}'],
                            env=env, cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        # Until the recording has begun (the node is up; a loaded host may take a while),
        # then two more seconds of running.
        deadline = time.monotonic() + 60.0
        while (not recording.exists() and proc.poll() is None
               and time.monotonic() < deadline):
            time.sleep(0.2)
        time.sleep(2.0)
        assert proc.poll() is None, proc.communicate()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert 'vehicle from defaults' in out + err
    assert 'Traceback' not in err and 'ModuleNotFoundError' not in err
    check = subprocess.run(
        [sys.executable, '-c', 'import sys; from rosbags.highlevel import AnyReader; '
         'from pathlib import Path; r = AnyReader([Path(sys.argv[1])]); r.open(); '
         'print(sum(c.msgcount for c in r.connections))', str(recording)],
        capture_output=True, text=True, timeout=60)
    assert check.returncode == 0 and int(check.stdout) > 100, check
    replay = subprocess.run([str(env_dir / 'bin' / 'panhard-replay'), '--help'], env=env,
                            capture_output=True, text=True, timeout=60)
    assert replay.returncode == 0 and 'usage: panhard-replay' in replay.stdout, replay
