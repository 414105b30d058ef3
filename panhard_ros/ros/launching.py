"""
What the launch files share: the checks before anything starts, the rule for a node that fails.

A launch file resolves its arguments and checks that the packages it starts are installed before
it returns a single node, so that a bad argument or a missing package starts nothing. Once the
nodes run, a node that exits with a non-zero code stops the launch: `stop_on_failure` raises in
the process-exit handler, which launch reports ("Caught exception in launch: <file>: <node>
exited with code N") and answers with its shutdown (every other process is stopped) and a
non-zero exit of `ros2 launch`. The parts here that need no launch package are the rules; the
actions are built where launch is imported.
"""

from typing import Dict, Iterable, List, Mapping, Optional

from ..excitation.scenarios import from_ros_names
from ..physics.parameters import ParameterError

# The scenario's launch arguments (resources.SCENARIO_LAUNCH_ARGUMENTS) and their node parameters.
SCENARIO_ARGUMENTS = ('scenario', 'duration_s', 'seed')


def missing_packages(packages: Iterable[str]) -> List[str]:
    """Return the packages of `packages` that the ament index does not know."""
    from ament_index_python.packages import get_package_prefix, PackageNotFoundError
    missing = []
    for package in packages:
        try:
            get_package_prefix(package)
        except PackageNotFoundError:
            missing.append(package)
    return missing


def require_packages(launch_file: str, needs: Mapping[str, str]):
    """
    Raise RuntimeError naming each package of `needs` (package -> what to do without it) missing.

    Called before any node is returned: the launch then starts nothing.
    """
    missing = missing_packages(needs)
    if missing:
        raise RuntimeError(f'{launch_file}: ' + '; '.join(
            f'{package} is not installed ({needs[package]})' for package in missing)
            + '; nothing was started')


def scenario_parameters(launch_file: str, arguments: Mapping[str, str]) -> Dict[str, object]:
    """
    Return excitation_node's parameters from a launch file's scenario arguments, typed.

    `arguments` holds each of SCENARIO_ARGUMENTS as text (as launch gives them): duration_s is a
    float (5 and 5.0 alike), seed an integer; the values are checked as excitation_node checks
    them (excitation.scenarios), and a bad one raises RuntimeError naming the argument.
    """
    text = {name: arguments[name] for name in SCENARIO_ARGUMENTS}
    values = {'scenario': text['scenario']}
    for name, kind, expected in (('duration_s', float, 'a number'), ('seed', int, 'an integer')):
        try:
            values[name] = kind(text[name])
        except ValueError:
            raise RuntimeError(f'{launch_file}: {name}:={text[name]}: expected '
                               f'{expected}') from None
    try:
        from_ros_names(values)
    except ParameterError as exc:
        given = ' '.join(f'{name}:={text[name]}' for name in SCENARIO_ARGUMENTS)
        raise RuntimeError(f'{launch_file}: {given}: {exc}') from None
    return values


def failure(launch_file: str, node_name: str, returncode: Optional[int],
            shutting_down: bool) -> Optional[str]:
    """Return why a node's exit stops the launch (a non-zero code, not while stopping), or None."""
    if returncode in (0, None) or shutting_down:
        return None
    return f'{launch_file}: {node_name} exited with code {returncode}; the launch stops'


def stop_on_failure(launch_file: str, nodes: Mapping[str, object]) -> list:
    """Return, for each launch_ros Node of `nodes` (name -> Node), the handler of its failure."""
    from launch.actions import RegisterEventHandler
    from launch.event_handlers import OnProcessExit

    def handler(name):
        def on_exit(event, context):
            message = failure(launch_file, name, event.returncode, context.is_shutdown)
            if message is not None:
                raise RuntimeError(message)
        return on_exit

    return [RegisterEventHandler(OnProcessExit(target_action=node, on_exit=handler(name)))
            for name, node in nodes.items()]
