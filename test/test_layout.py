"""The layout's rules: physics needs nothing of ours, the engines no ROS, only ros/ has rclpy."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / 'panhard_ros'
# What each folder may import of the package (besides itself).
ALLOWED = {
    'physics': set(),
    'engine': {'physics', 'analysis'},
    'recording': set(),
    'replay_engine': {'physics', 'engine', 'analysis', 'recording', 'ros.message_batches', 'run'},
}
ROS_MODULES = ('rclpy', 'rosidl_runtime_py', 'launch', 'launch_ros')


def imports(path):
    """Yield (package-relative module, is ROS) of each import of a module."""
    tree = ast.parse(path.read_text())
    folder = path.relative_to(PACKAGE).parts[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = list(folder[:len(folder) - (node.level - 1)])
            yield '.'.join(base + ([node.module] if node.module else [])), False
        elif isinstance(node, ast.ImportFrom):
            yield node.module, node.module.split('.')[0] in ROS_MODULES or node.module.split(
                '.')[0].endswith(('_msgs', '_srvs'))
        elif isinstance(node, ast.Import):
            for alias in node.names:
                top = alias.name.split('.')[0]
                yield alias.name, top in ROS_MODULES or top.endswith(('_msgs', '_srvs'))


@pytest.mark.parametrize('folder', sorted(ALLOWED))
def test_a_folder_imports_only_what_lies_below_it_and_no_ros(folder):
    for path in sorted((PACKAGE / folder).glob('*.py')):
        for module, ros in imports(path):
            assert not ros, f'{path.name} imports {module}'
            if module.startswith('panhard_ros.'):
                module = module[len('panhard_ros.'):]
            top = module.split('.')[0]
            if top in ('physics', 'engine', 'analysis', 'recording', 'replay_engine', 'ros',
                       'cli', 'control', 'excitation', 'run', 'simulation', 'resources'):
                allowed = ALLOWED[folder] | {folder}
                assert top in allowed or module in allowed, f'{folder}/{path.name}: {module}'


def test_message_fields_live_in_ros():
    """The engine reads samples, not messages: their fields are mapped in ros/."""
    for path in (PACKAGE / 'engine').glob('*.py'):
        text = path.read_text()
        for name in ('geometry_msgs/msg', 'sensor_msgs/msg', 'header.stamp',
                     'linear_acceleration'):
            assert name not in text, f'engine/{path.name} names {name}'
