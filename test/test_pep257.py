"""Docstring style as ament_pep257 checks it for ROS 2 Python packages."""

from ament_pep257.main import main
import pytest


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    rc = main(argv=['.', 'test', '--exclude', 'build', 'install', 'log'])
    assert rc == 0, 'Found code style errors / warnings'
