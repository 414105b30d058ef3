"""README and doc/ document every parameter, topic and executable; the README's example runs."""

import doctest
import os
from pathlib import Path
import re

from panhard_ros.engine.acceptance import REJECT_REASONS
from panhard_ros.physics.roll_plane import FORCE_NAMES
from panhard_ros.ros import excitation_node, sim_node

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / 'README.md').read_text()
DOC = {path.stem: path.read_text() for path in (ROOT / 'doc').glob('*.md')}


def test_readme_starts_with_the_two_commands():
    head = README.split('\n\n', 2)[1]
    assert 'make demo' in head and 'make test' in head


def test_every_doc_page_is_reached_from_the_readme_and_every_link_resolves():
    for name in DOC:
        assert f'(doc/{name}.md)' in README, name
    for page, text in [('README', README), *DOC.items()]:
        base = ROOT if page == 'README' else ROOT / 'doc'
        for target in re.findall(r'\]\(([^)#\s]+)(?:#[^)]*)?\)', text):
            if not target.startswith('http'):
                assert (base / target).exists(), f'{page}: {target}'


def test_every_speed_figure_in_the_readme_is_doc_performances():
    """A speed quoted in the README (such as 205x) is one doc/performance.md measured."""
    quoted = set(re.findall(r'(?<![\w.])(\d+(?:\.\d+)?) ?x\b', README))
    measured = set(re.findall(r'(?<![\w.])(\d+(?:\.\d+)?) ?x\b', DOC['performance']))
    assert quoted <= measured, sorted(quoted - measured)


def test_parameters_doc_is_the_one_generated_from_the_specs():
    """doc/parameters.md: every parameter, description, unit, range and default, from the code."""
    from panhard_ros.ros import parameter_docs
    assert DOC['parameters'] == parameter_docs.document(), (
        'doc/parameters.md is stale: python -m panhard_ros.ros.parameter_docs doc/parameters.md')
    for spec in (*sim_node.PARAMETERS, *excitation_node.PARAMETERS):
        assert f'| `{spec.name}` | {spec.shown_default()} |' in DOC['parameters'], spec.name


def test_topics_forces_and_reject_reasons_are_documented():
    for topic in ('road_profile', 'lateral_acceleration', 'sprung/odometry', 'unsprung/odometry',
                  'sprung/acceleration', 'roll_centre', 'forces', 'load_transfer', 'tyre_contact',
                  'markers', 'joint_states', 'robot_description', 'imu', 'suspension',
                  'actuators', '/diagnostics', '~/reset', '~/pause'):
        assert f'`{topic}`' in DOC['ros_interface'], topic
        assert topic in README, topic
    assert ', '.join(FORCE_NAMES) in DOC['ros_interface']
    for reason in REJECT_REASONS:
        assert f'`{reason}`' in DOC['ros_interface'] and f'`{reason}`' in README, reason


def test_every_scenario_is_documented():
    from panhard_ros.excitation.scenarios import SCENARIOS
    for name in SCENARIOS:
        assert f'| `{name}` |' in DOC['ros_interface'], name
        assert f'`{name}`' in README, name


def test_every_config_file_executable_launch_file_and_view_is_documented():
    for path in (ROOT / 'config').glob('*.yaml'):
        assert f'`config/{path.name}`' in README, path.name
    for exe in ('sim_node', 'excitation_node', 'controller_node', 'panhard-replay',
                'panhard-demo', 'panhard-study', 'panhard-closed-loop', 'reproduce'):
        assert f'`{exe}`' in README, exe
    for launch in (ROOT / 'launch').glob('*.launch.py'):
        assert launch.name in README, launch.name
    assert '(roll_plane_view.png)' in DOC['ros_interface']
    for view in (ROOT / 'views').iterdir():
        assert f'`{view.name}`' in DOC['ros_interface'], view.name


def test_every_study_metric_is_documented():
    from panhard_ros.analysis.study import METRICS, MODES
    for metric in METRICS:
        named = f'`{metric}`' in DOC['studies'] or any(
            metric == f'{mode}_{suffix}' for mode in MODES
            for suffix in ('frequency_hz', 'damping_ratio'))
        assert named, metric
    assert '`<mode>_frequency_hz`' in DOC['studies'] and all(
        f'`{m}`' in DOC['studies'] for m in MODES)


def test_the_readmes_python_example_runs(tmp_path, monkeypatch):
    """Run the example as a doctest on the demo's recording (its scenario, the node's session)."""
    from panhard_ros.excitation.scenarios import ExcitationSource, ScenarioSettings
    from panhard_ros.ros.offline_recording import record_offline
    folder = tmp_path / 'out' / 'demo' / 'recording'
    folder.mkdir(parents=True)
    source = ExcitationSource(ScenarioSettings(scenario='lane_change_rough_road', duration_s=5.0))
    record_offline(folder / 'panhard_ros_0.mcap', source.samples(0, source.count_until(5.0)), 5.0)
    monkeypatch.chdir(tmp_path)
    example = README[README.index('```python\n') + 10:]
    example = example[:example.index('```')]
    parser = doctest.DocTestParser()
    test = parser.get_doctest(example, {}, 'README', 'README.md', 0)
    assert len(test.examples) >= 8
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    report = []
    runner.run(test, out=report.append)
    assert runner.failures == 0, ''.join(report)
    assert os.getcwd() == str(tmp_path)
