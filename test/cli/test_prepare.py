"""panhard-prepare: the kernels compiled into numba's cache once, loaded from it after."""

import os
from pathlib import Path
import subprocess
import sys

from panhard_ros.physics.kernels import kernel_for, kernel_named
import pytest

ROOT = Path(__file__).resolve().parents[2]


def prepare(*args, cache):
    env = dict(os.environ, PYTHONPATH=str(ROOT), NUMBA_CACHE_DIR=str(cache))
    return subprocess.run([sys.executable, '-m', 'panhard_ros.cli.prepare', *args], env=env,
                          capture_output=True, text=True, timeout=300)


def test_a_first_prepare_compiles_and_says_so_a_second_loads_the_cache(tmp_path):
    first = prepare('roll_plane', cache=tmp_path)
    assert first.returncode == 0, first.stderr
    lines = first.stdout.splitlines()
    assert lines[0].startswith("compiling the nonlinear roll plane's kernel (about 5 s")
    assert str(tmp_path) in lines[0]
    assert lines[1].startswith("the nonlinear roll plane's kernel: compiled in")
    second = prepare('roll_plane', cache=tmp_path)
    assert second.returncode == 0, second.stderr
    lines = second.stdout.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("the nonlinear roll plane's kernel: loaded from the cache in")


def test_an_unknown_kernel_is_refused_naming_the_kernels(tmp_path):
    result = prepare('roll_plain', cache=tmp_path)
    assert result.returncode == 2
    assert "kernel 'roll_plain': one of roll_plane, full_vehicle" in result.stderr


def test_each_nonlinear_model_names_its_kernel_and_a_linear_one_none():
    assert kernel_for('nonlinear', full_vehicle=False) is kernel_named('roll_plane')
    assert kernel_for('nonlinear', full_vehicle=True) is kernel_named('full_vehicle')
    assert kernel_for('linear', full_vehicle=True) is None
    with pytest.raises(ValueError, match='one of roll_plane, full_vehicle'):
        kernel_named('bogie')
