"""Running a script in two fresh processes on one empty numba cache: compiled, then loaded."""

import os
from pathlib import Path
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]


def compiled_then_cached(script: str, cache_dir: Path) -> list:
    """
    Return the stdout of `script` run twice, each in a fresh process, on one numba cache.

    The first run compiles the kernels it uses and writes `cache_dir`; the second loads them.
    Raise AssertionError if the first wrote no cache.
    """
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir),
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get('PYTHONPATH', '')]))
    runs = [subprocess.run([sys.executable, '-c', script], env=env, check=True,
                           capture_output=True, text=True).stdout for _ in range(2)]
    assert any(Path(cache_dir).rglob('*.nbi')), 'the first run wrote no cache'
    return runs
