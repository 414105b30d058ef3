"""Locate the package's config files in a source checkout, a colcon install or a pip install."""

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


def config_path(name: str = 'highway_bus.yaml') -> Path:
    """Return the path of a config file shipped with the package."""
    path = share_directory() / 'config' / name
    if not path.is_file():
        raise FileNotFoundError(f'no config {name!r} in {path.parent}')
    return path


def definition_prefixes():
    """Return the prefixes whose share/ holds message definitions: ament prefixes, sys.prefix."""
    prefixes = [Path(p) for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    prefixes.append(Path(sys.prefix))
    return prefixes


def study_path(name: str) -> Path:
    """Return a study file shipped with the package (studies/<name>.yaml)."""
    path = share_directory() / 'studies' / (name if name.endswith('.yaml') else f'{name}.yaml')
    if not path.is_file():
        raise FileNotFoundError(f'no study {name!r} in {path.parent}')
    return path
