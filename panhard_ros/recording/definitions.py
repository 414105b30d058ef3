"""
Message definitions for MCAP schemas, as rosbag2 writes them (encoding `ros2msg`).

The schema text of `pkg/msg/Type` is its own .msg text, then each type it depends on, once, after a
line of 80 '=' and `MSG: pkg/msg/Dep`. The .msg files and the type-description JSON (for the
RIHS01 type hash) are looked up in the `share/` folders of the given prefixes.
"""

import json
from pathlib import Path
import re
from typing import Iterable, List, Optional

PRIMITIVES = {
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32',
    'uint32', 'int64', 'uint64', 'string', 'wstring',
}
SEPARATOR = '=' * 80


class DefinitionNotFound(LookupError):
    """No .msg file for a type in any of the search prefixes."""


def _msg_path(type_name: str, prefixes: Iterable[Path]) -> Path:
    package, _, name = type_name.split('/')
    for prefix in prefixes:
        path = Path(prefix) / 'share' / package / 'msg' / f'{name}.msg'
        if path.is_file():
            return path
    raise DefinitionNotFound(f'no definition of {type_name} under {list(map(str, prefixes))}')


def _dependencies(text: str, package: str) -> List[str]:
    deps = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        field_type = line.split()[0]
        if '=' in line.split()[1 if len(line.split()) > 1 else 0]:
            continue   # a constant
        base = re.sub(r'\[.*\]$', '', field_type)
        base = re.sub(r'<=\d+$', '', base)
        if base in PRIMITIVES or base.startswith(('string<', 'wstring<')):
            continue
        if '/' not in base:
            base = 'std_msgs/Header' if base == 'Header' else f'{package}/{base}'
        pkg, name = base.split('/')[0], base.split('/')[-1]
        deps.append(f'{pkg}/msg/{name}')
    return deps


def message_definition(type_name: str, prefixes: Iterable[Path]) -> str:
    """Concatenated ros2msg definition of `type_name` (e.g. 'nav_msgs/msg/Odometry')."""
    prefixes = list(prefixes)
    own = _msg_path(type_name, prefixes).read_text()
    seen, order = {type_name}, []
    stack = list(reversed(_dependencies(own, type_name.split('/')[0])))
    while stack:
        dep = stack.pop()
        if dep in seen:
            continue
        seen.add(dep)
        text = _msg_path(dep, prefixes).read_text()
        order.append((dep, text))
        stack.extend(reversed(_dependencies(text, dep.split('/')[0])))
    parts = [own.rstrip('\n')]
    for dep, text in order:
        parts.append(f'{SEPARATOR}\nMSG: {dep}\n{text.rstrip(chr(10))}')
    return '\n'.join(parts) + '\n'


def type_hash(type_name: str, prefixes: Iterable[Path]) -> Optional[str]:
    """RIHS01 type hash from the installed type description, or None where there is none."""
    package, _, name = type_name.split('/')
    for prefix in prefixes:
        path = Path(prefix) / 'share' / package / 'msg' / f'{name}.json'
        if path.is_file():
            for entry in json.loads(path.read_text()).get('type_hashes', []):
                if entry.get('type_name') == type_name:
                    return entry.get('hash_string')
    return None
