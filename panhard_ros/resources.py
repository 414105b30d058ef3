"""Locate the package's config files in a source checkout, a colcon install or a pip install."""

import difflib
import os
from pathlib import Path
import sys

PACKAGE = 'panhard_ros'


def share_directory() -> Path:
    """Return the share directory: the source checkout, else the ament index, else the prefix."""
    source = Path(__file__).resolve().parents[1]
    if (source / 'package.xml').is_file() and (source / 'config').is_dir():
        return source
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(PACKAGE))
    except (ImportError, LookupError, OSError):
        pass
    prefix = Path(sys.prefix) / 'share' / PACKAGE
    if (prefix / 'config').is_dir():
        return prefix
    raise FileNotFoundError(f'cannot find the {PACKAGE} share directory (config/)')


def _shipped_file(kind: str, folder: str, name: str, file_name: str) -> Path:
    """Return share/panhard_ros/<folder>/<file_name>; FileNotFoundError lists those shipped."""
    path = share_directory() / folder / file_name
    if not path.is_file():
        raise FileNotFoundError(not_shipped(kind, name, folder))
    return path


def config_path(name: str = 'highway_bus.yaml') -> Path:
    """Return the path of a config file shipped with the package."""
    return _shipped_file('config', 'config', name, name)


def vehicle_config(name: str) -> Path:
    """
    Resolve a vehicle parameters file: an existing path, or a name in config/ (.yaml optional).

    FileNotFoundError names it and lists the shipped configs (the launch file and the demo).
    """
    path = Path(name)
    if path.is_file():
        return path
    if path.is_absolute() or len(path.parts) > 1:
        raise FileNotFoundError(not_shipped('config', name, 'config'))
    return config_path(name if name.endswith(('.yaml', '.yml')) else f'{name}.yaml')


# The launch files' shared arguments, (name, default, description): the vehicle (all three),
# and with it the scenario's (demo.launch.py, closed_loop.launch.py), typed and checked by
# ros.launching.scenario_parameters.
VEHICLE_LAUNCH_ARGUMENT = (
    'config', 'highway_bus.yaml',
    'vehicle parameters file: a name in share/panhard_ros/config (.yaml optional), or a path')
SCENARIO_LAUNCH_ARGUMENTS = (
    VEHICLE_LAUNCH_ARGUMENT,
    ('scenario', 'lane_change_rough_road', 'excitation scenario (excitation_node --help)'),
    ('duration_s', '30.0', 'scenario length, s'),
    ('seed', '0', 'random road seed'),
    ('recording_path', '', 'MCAP file or folder to record to (empty: off)'),
)


def launch_vehicle_config(name: str, launch_file: str) -> str:
    """Resolve a launch file's `config:=` argument, or stop the launch naming the file and it."""
    try:
        return str(vehicle_config(name))
    except FileNotFoundError as exc:
        raise RuntimeError(f'{launch_file}: config:={name}: {exc}') from None


def definition_prefixes():
    """Return the prefixes whose share/ holds message definitions: ament prefixes, sys.prefix."""
    prefixes = [Path(p) for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    prefixes.append(Path(sys.prefix))
    return prefixes


def shipped(folder: str):
    """Return the names (without .yaml) of the files shipped in share/panhard_ros/<folder>."""
    return sorted(p.stem for p in (share_directory() / folder).glob('*.yaml'))


def not_shipped(kind: str, name: str, folder: str) -> str:
    """Say that `name` is neither a file nor a shipped one, listing those shipped."""
    names = shipped(folder)
    close = difflib.get_close_matches(Path(name).stem, names, n=1)
    hint = f'; did you mean {close[0]}?' if close else ''
    return (f'no {kind} file {name} and no shipped {kind} of that name; shipped: '
            f'{", ".join(names)}{hint}')


def study_path(name: str) -> Path:
    """Return a study file shipped with the package (studies/<name>.yaml)."""
    return _shipped_file('study', 'studies', name,
                         name if name.endswith('.yaml') else f'{name}.yaml')
