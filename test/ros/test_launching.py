"""ros.launching: what the launch files check before they start anything, and when they stop."""

from panhard_ros.ros.launching import (
    failure,
    missing_packages,
    require_packages,
    scenario_parameters,
)
import pytest

ARGUMENTS = {'scenario': 'lane_change_rough_road', 'duration_s': '30.0', 'seed': '0'}


@pytest.fixture
def ament_prefix(tmp_path, monkeypatch):
    """Make an ament prefix holding only the package `present` (the index's marker file)."""
    index = tmp_path / 'share' / 'ament_index' / 'resource_index' / 'packages'
    index.mkdir(parents=True)
    (index / 'present').write_text('')
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path))
    return tmp_path


def test_missing_packages_are_found_in_the_ament_index(ament_prefix):
    assert missing_packages(['present', 'rviz2', 'robot_state_publisher']) == [
        'rviz2', 'robot_state_publisher']
    require_packages('x.launch.py', {'present': 'never said'})
    with pytest.raises(RuntimeError) as raised:
        require_packages('view.launch.py', {'present': '-', 'rviz2': 'or launch with rviz:=false'})
    assert str(raised.value) == ('view.launch.py: rviz2 is not installed (or launch with '
                                 'rviz:=false); nothing was started')


@pytest.mark.parametrize('given, value', [('5', 5.0), ('5.0', 5.0), ('0', 0.0)])
def test_duration_is_a_float_whichever_way_it_is_written(given, value):
    typed = scenario_parameters('demo.launch.py', {**ARGUMENTS, 'duration_s': given})
    assert typed['duration_s'] == value and isinstance(typed['duration_s'], float)
    assert typed['seed'] == 0 and isinstance(typed['seed'], int)


@pytest.mark.parametrize('name, given, fragment', [
    ('duration_s', 'abc', 'demo.launch.py: duration_s:=abc: expected a number'),
    ('seed', '1.5', 'demo.launch.py: seed:=1.5: expected an integer'),
    ('seed', '-1', 'seed:=-1: seed = -1'),
    ('duration_s', '-5', 'duration_s = -5.0'),
    ('scenario', 'nope', "scenario = 'nope': must be one of"),
])
def test_a_bad_scenario_argument_stops_the_launch_before_it_starts(name, given, fragment):
    with pytest.raises(RuntimeError) as raised:
        scenario_parameters('demo.launch.py', {**ARGUMENTS, name: given})
    assert fragment in str(raised.value)


def test_a_node_that_fails_stops_the_launch_and_one_that_ends_does_not():
    assert failure('demo.launch.py', 'excitation_node', 2, False) == (
        'demo.launch.py: excitation_node exited with code 2; the launch stops')
    assert failure('demo.launch.py', 'sim_node', -11, False).endswith('code -11; the launch stops')
    assert failure('demo.launch.py', 'sim_node', 0, False) is None
    # Once the launch is stopping, a node stopped with a signal is no news.
    assert failure('demo.launch.py', 'sim_node', -15, True) is None
