"""Shipped files are found by name; one that is not shipped is refused, listing those that are."""

import ast
from pathlib import Path

from panhard_ros import resources
import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_a_shipped_config_is_found_by_name_with_or_without_yaml():
    assert resources.vehicle_config('heavy_truck') == resources.vehicle_config('heavy_truck.yaml')
    assert resources.vehicle_config(str(ROOT / 'config/highway_bus.yaml')).is_file()


@pytest.mark.parametrize('name', ['nope.yaml', '/tmp/no/such/vehicle.yaml', 'heavy_truk'])
def test_a_config_that_does_not_exist_is_named_with_the_shipped_list(name):
    with pytest.raises(FileNotFoundError) as info:
        resources.vehicle_config(name)
    message = str(info.value)
    assert name in message
    assert all(stem in message for stem in resources.shipped('config'))
    if name == 'heavy_truk':
        assert 'did you mean heavy_truck?' in message


def test_a_study_name_that_is_not_shipped_lists_the_shipped_ones():
    with pytest.raises(FileNotFoundError, match='shipped: thesis_4_5; did you mean thesis_4_5'):
        resources.study_path('thesis_45')


def test_the_launch_file_resolves_its_config_through_vehicle_config():
    """launch_ros is not on PyPI: the launch file's config goes through the tested resolver."""
    tree = ast.parse((ROOT / 'launch/demo.launch.py').read_text())
    called = {getattr(n.func, 'id', '') for n in ast.walk(tree) if isinstance(n, ast.Call)}
    assert 'vehicle_config' in called and 'OpaqueFunction' in called
    assert 'FindPackageShare' not in called   # a missing file would only warn
