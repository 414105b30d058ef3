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
    with pytest.raises(FileNotFoundError,
                       match='shipped: seeds_potholes, thesis_4_5; did you mean thesis_4_5'):
        resources.study_path('thesis_45')


@pytest.mark.parametrize('launch_file', ['demo.launch.py', 'view.launch.py',
                                         'closed_loop.launch.py'])
def test_the_launch_files_resolve_their_config_through_the_tested_resolver(launch_file):
    """launch_ros is not on PyPI: a launch file's config goes through launch_vehicle_config."""
    tree = ast.parse((ROOT / 'launch' / launch_file).read_text())
    called = {getattr(n.func, 'id', '') for n in ast.walk(tree) if isinstance(n, ast.Call)}
    assert 'launch_vehicle_config' in called and 'OpaqueFunction' in called
    assert 'FindPackageShare' not in called   # a missing file would only warn


def test_a_launch_config_that_is_not_shipped_stops_the_launch_naming_the_file_and_the_name():
    with pytest.raises(RuntimeError, match=r'view.launch.py: config:=hevy_truck: .*did you mean'):
        resources.launch_vehicle_config('hevy_truck', 'view.launch.py')
    assert resources.launch_vehicle_config('heavy_truck', 'view.launch.py').endswith(
        'heavy_truck.yaml')
