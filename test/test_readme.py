"""The README documents every declared parameter, topic and executable the code has."""

from pathlib import Path

from panhard_ros.model.parameters import ModelOptions, schema, VehicleParameters
from panhard_ros.model.roll_plane import FORCE_NAMES
from panhard_ros.ros.messages import REJECT_REASONS
from panhard_ros.ros.sim_node import NODE_PARAMETERS

README = (Path(__file__).resolve().parents[1] / 'README.md').read_text()


def test_readme_starts_with_the_two_commands():
    head = README.split('\n\n', 2)[1]
    assert 'make demo' in head and 'make test' in head


def test_every_parameter_is_documented_with_its_default():
    for prefix, cls in (('vehicle', VehicleParameters), ('model', ModelOptions)):
        for row in schema(cls):
            assert f'`{prefix}.{row["name"]}`' in README, row['name']
    for name, (default, *_rest) in NODE_PARAMETERS.items():
        line = next(line for line in README.splitlines() if line.startswith(f'| `{name}` |'))
        shown = default if isinstance(default, str) else f'{default:g}'
        assert f'| {shown} |' in line, name


def test_topics_forces_and_reject_reasons_are_documented():
    for topic in ('road_profile', 'lateral_acceleration', 'sprung/odometry', 'unsprung/odometry',
                  'sprung/acceleration', 'roll_centre', 'forces', 'load_transfer', 'markers',
                  '/diagnostics', '~/reset', '~/pause'):
        assert f'`{topic}`' in README, topic
    assert ', '.join(FORCE_NAMES) in README
    for reason in REJECT_REASONS:
        assert f'`{reason}`' in README, reason


def test_every_scenario_and_excitation_parameter_is_documented_with_its_default():
    from panhard_ros.excitation.scenarios import SCENARIOS, settings_schema
    for name in SCENARIOS:
        assert f'| `{name}` |' in README, name
    for row in settings_schema():
        line = next(line for line in README.splitlines()
                    if line.startswith(f'| `{row["ros_name"]}` |'))
        default = row['default']
        shown = f'{default:g}' if isinstance(default, float) else (str(default) or '(empty)')
        assert f'| {shown} |' in line, row['ros_name']
    from panhard_ros.ros.excitation_node import FRAME_PARAMETERS, SETTLE_PARAMETER, WAIT_PARAMETER
    rows = [(name, default) for name, (default, _) in FRAME_PARAMETERS.items()]
    rows += [WAIT_PARAMETER[:2], SETTLE_PARAMETER[:2]]
    for name, default in rows:
        line = next(line for line in README.splitlines() if line.startswith(f'| `{name}` |'))
        shown = f'{default:g}' if isinstance(default, float) else str(default)
        assert f'| {shown} |' in line, name


def test_every_config_file_and_executable_is_documented():
    root = Path(__file__).resolve().parents[1]
    for path in (root / 'config').glob('*.yaml'):
        assert f'`config/{path.name}`' in README, path.name
    for exe in ('sim_node', 'excitation_node', 'panhard-replay', 'panhard-demo', 'reproduce'):
        assert exe in README, exe
    assert 'demo.launch.py' in README


def test_every_study_metric_is_documented():
    from panhard_ros.analysis.study import METRICS, MODES
    for metric in METRICS:
        named = f'`{metric}`' in README or any(
            metric == f'{mode}_{suffix}' for mode in MODES
            for suffix in ('frequency_hz', 'damping_ratio'))
        assert named, metric
    assert '`<mode>_frequency_hz`' in README and all(f'`{m}`' in README for m in MODES)
