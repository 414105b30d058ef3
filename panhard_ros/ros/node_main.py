"""
The `main` of both nodes: spin until a signal (or done), exit 0; 2 on bad parameters; 1 on failure.

A params file that does not exist or does not parse is refused here, in one line, before rcl
would print its own error and rclpy a traceback.
"""

from pathlib import Path
import signal
import sys

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import uninstall_signal_handlers
import yaml

from ..physics.parameters import ParameterError


def ros_arguments(argv):
    """Return the arguments inside --ros-args ... [--] sections, in order."""
    out, inside = [], False
    for arg in argv:
        if arg == '--ros-args':
            inside = True
        elif arg == '--' and inside:
            inside = False
        elif inside:
            out.append(arg)
    return out


def wants_help(argv):
    """Return True if -h or --help is among the arguments outside --ros-args sections."""
    inside = False
    for arg in argv[1:]:
        if arg == '--ros-args':
            inside = True
        elif arg == '--' and inside:
            inside = False
        elif not inside and arg in ('-h', '--help'):
            return True
    return False


def params_files(argv):
    """Return the paths given to --params-file, in order."""
    ros = ros_arguments(argv)
    return [ros[i + 1] for i, arg in enumerate(ros[:-1]) if arg == '--params-file']


def check_params_file(path, full_vehicle=False):
    """
    Raise ParameterError naming `path` unless it exists and is a ROS 2 parameters file.

    A full vehicle's file (`vehicle.axles`) is refused unless the node takes one
    (`full_vehicle`).
    """
    file = Path(path)
    if not file.is_file():
        raise ParameterError(f'params file {path}: no such file')
    try:
        content = yaml.safe_load(file.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        detail = ' '.join(str(exc).split())
        raise ParameterError(f'params file {path} does not parse: {detail}') from exc
    if not _node_entries(content):
        raise ParameterError(f'params file {path}: expected <node name or /**>: ros__parameters: '
                             f'{{...}} (under namespaces if any) at the top level')
    if not full_vehicle and _sets_vehicle(content, 'axles'):
        raise ParameterError(
            f'params file {path} describes a full vehicle (vehicle.axles): this node takes '
            'roll-plane vehicles only; sim_node runs a full vehicle (doc/full_vehicle.md)')


def _node_entries(entry) -> bool:
    """Return True if `entry` is a mapping of node names (or namespaces) to ros__parameters."""
    if not isinstance(entry, dict) or not entry:
        return False
    if 'ros__parameters' in entry:
        return isinstance(entry['ros__parameters'], dict)
    return all(_node_entries(value) for value in entry.values())


def vehicle_source(argv):
    """
    Name the params files that set a node's vehicle (vehicle.* parameters), or None.

    Files without any (a launch file's temporary files of its other parameters) are not named:
    the start-up line says where the vehicle came from.
    """
    files = [path for path in params_files(argv) if _sets_vehicle(_file_content(path))]
    return ', '.join(files) if files else None


def _file_content(path):
    try:
        return yaml.safe_load(Path(path).read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return None   # check_params_file says what is wrong with it


def _sets_vehicle(entry, field=None) -> bool:
    """Return True if a params file's entry sets a vehicle.* parameter (or vehicle.`field`)."""
    if not isinstance(entry, dict):
        return False
    parameters = entry.get('ros__parameters')
    if isinstance(parameters, dict):
        if field is not None:
            section = parameters.get('vehicle')
            return f'vehicle.{field}' in parameters or (isinstance(section, dict)
                                                        and field in section)
        return any(name == 'vehicle' or name.startswith('vehicle.') for name in parameters)
    return any(_sets_vehicle(value, field) for value in entry.values())


def run_node(name, make_node, args=None, errors=(), done=None, failure=None, help_text=None,
             full_vehicle=False, restore_signals=True):
    """
    Create a node with `make_node()` and spin it; return the process exit code.

    With -h or --help among the arguments, print `help_text()` instead and give 0. Bad
    parameters (ParameterError, rclpy's ParameterException and `errors`), including a params
    file that is missing or does not parse, print one line naming them and give 2;
    SIGINT/SIGTERM, or `done(node)` becoming true, give a clean 0; `failure(node)` returning a
    message (the node has stopped on an unexpected error) gives 1. A full vehicle's params
    file is refused unless `full_vehicle`.

    From the first SIGINT or SIGTERM on, both are ignored, so that a second one (a double
    Ctrl-C, or ros2 launch's SIGINT after the terminal's) cannot cut the node's destruction and
    its recording's close short. A node's `main` passes ``restore_signals=False``: the process
    ends with them still ignored, through the interpreter's exit, which would otherwise put
    SIGINT back to its default action and be killed by the second one.
    """
    argv = sys.argv if args is None else args
    if help_text is not None and wants_help(argv):
        print(help_text())
        return 0
    try:
        for path in params_files(argv):
            check_params_file(path, full_vehicle)
        rclpy.init(args=args)
    except ParameterError as exc:
        print(f'{name}: invalid parameters: {exc}', file=sys.stderr)
        return 2
    except RCLError as exc:
        print(f'{name}: invalid arguments: {" ".join(str(exc).split())}', file=sys.stderr)
        return 2
    node = None
    code = 0
    try:
        try:
            executor = SingleThreadedExecutor()
            node = make_node()
            executor.add_node(node)
            while rclpy.ok() and not (done is not None and done(node)):
                if failure is not None and failure(node):
                    print(f'{name}: stopped on an unexpected error: {failure(node)}',
                          file=sys.stderr)
                    code = 1
                    break
                executor.spin_once(timeout_sec=0.1)
        except (ParameterError, ParameterException, *errors) as exc:
            print(f'{name}: invalid parameters: {exc}', file=sys.stderr)
            code = 2
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        except RCLError:
            if rclpy.ok():
                raise
            # A signal shut the context down while the node was starting or spinning: that is a
            # clean stop.
    except KeyboardInterrupt:
        # One Ctrl-C can surface twice (the context's shutdown, then the interrupt), the second
        # while the first is being handled: still a clean stop.
        pass
    finally:
        _stop(node, restore_signals)
    return code


def _stop(node, restore_signals):
    """Destroy `node` and shut rclpy down with SIGINT and SIGTERM ignored throughout."""
    previous = {}
    while len(previous) < 2:
        try:
            for stop in (signal.SIGINT, signal.SIGTERM):
                if stop not in previous:
                    previous[stop] = signal.signal(stop, signal.SIG_IGN)
        except KeyboardInterrupt:
            continue   # a second Ctrl-C before the signals were set aside: taken as done
    try:
        if node is not None:
            node.destroy_node()
        # Not rclpy's uninstall here: it puts back the handlers that rclpy's replaced at init
        # (Python's for SIGINT, the default action for SIGTERM) while the process still runs.
        rclpy.try_shutdown(uninstall_handlers=False)
    finally:
        if restore_signals:
            uninstall_signal_handlers()
            for stop, handler in previous.items():
                signal.signal(stop, handler)
