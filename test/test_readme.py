"""The README and doc/ document every declared parameter, topic and executable the code has."""

from pathlib import Path

from panhard_ros.engine.acceptance import REJECT_REASONS
from panhard_ros.physics.roll_plane import FORCE_NAMES
from panhard_ros.ros import excitation_node, sim_node

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / 'README.md').read_text()
PARAMETERS_DOC = (ROOT / 'doc' / 'parameters.md').read_text()


def test_readme_starts_with_the_two_commands():
    head = README.split('\n\n', 2)[1]
    assert 'make demo' in head and 'make test' in head


def test_parameters_doc_is_the_one_generated_from_the_specs():
    """doc/parameters.md: every parameter, description, unit, range and default, from the code."""
    from panhard_ros.ros import parameter_docs
    assert PARAMETERS_DOC == parameter_docs.document(), (
        'doc/parameters.md is stale: python -m panhard_ros.ros.parameter_docs doc/parameters.md')
    for spec in (*sim_node.PARAMETERS, *excitation_node.PARAMETERS):
        assert f'| `{spec.name}` | {spec.shown_default()} |' in PARAMETERS_DOC, spec.name
    assert '(doc/parameters.md)' in README


def test_topics_forces_and_reject_reasons_are_documented():
    for topic in ('road_profile', 'lateral_acceleration', 'sprung/odometry', 'unsprung/odometry',
                  'sprung/acceleration', 'roll_centre', 'forces', 'load_transfer', 'tyre_contact',
                  'markers', 'joint_states', 'robot_description',
                  '/diagnostics', '~/reset', '~/pause'):
        assert f'`{topic}`' in README, topic
    assert ', '.join(FORCE_NAMES) in README
    for reason in REJECT_REASONS:
        assert f'`{reason}`' in README, reason


def test_every_scenario_is_documented():
    from panhard_ros.excitation.scenarios import SCENARIOS
    for name in SCENARIOS:
        assert f'| `{name}` |' in README, name


def test_every_config_file_and_executable_is_documented():
    root = Path(__file__).resolve().parents[1]
    for path in (root / 'config').glob('*.yaml'):
        assert f'`config/{path.name}`' in README, path.name
    for exe in ('sim_node', 'excitation_node', 'controller_node', 'panhard-replay',
                'panhard-demo', 'panhard-closed-loop', 'reproduce'):
        assert exe in README, exe
    for launch in (root / 'launch').glob('*.launch.py'):
        assert launch.name in README, launch.name
    assert '(doc/roll_plane_view.png)' in README and (root / 'doc/roll_plane_view.png').is_file()
    for view in (root / 'views').iterdir():
        assert f'`{view.name}`' in README, view.name


def test_every_study_metric_is_documented():
    from panhard_ros.analysis.study import METRICS, MODES
    for metric in METRICS:
        named = f'`{metric}`' in README or any(
            metric == f'{mode}_{suffix}' for mode in MODES
            for suffix in ('frequency_hz', 'damping_ratio'))
        assert named, metric
    assert '`<mode>_frequency_hz`' in README and all(f'`{m}`' in README for m in MODES)
