"""
Write doc/parameters.md from the nodes' ParameterSpecs: `python -m panhard_ros.ros.parameter_docs`.

The tables are the specs the nodes declare (description, unit, range, default, read-only), so
the document cannot drift from the code; test_readme checks the file against this output.
"""

from pathlib import Path
import sys

from . import controller_node, excitation_node, sim_node
from ..engine.session import FULL_VEHICLE_SESSION_PARAMETERS
from ..physics.full_vehicle_parameters import section_specs

HEADER = """# Parameters

Generated from the parameter specs the nodes declare (`python -m panhard_ros.ros.parameter_docs
doc/parameters.md`); `sim_node --help` and `excitation_node --help` print the same. Every value
is validated when it is set: rclpy refuses one outside its range, the cross-field checks
(geometry that cannot close, a model that cannot be built) refuse it with the reason, and at
start-up the node prints it and exits with 2. A name that is not declared (a typo, on `-p` or
in a params file) also stops the node with 2, naming the closest declared names. Run-time
changes of `vehicle.*` and `model.*` rebuild the model outside the stepping thread and swap it
in only if the whole rebuild succeeded; otherwise the change is refused and the old model goes
on. Units are SI unless the column says otherwise; read-only parameters are set at start only:
a `ros2 param dump` starts a node again as it was (`--params-file`), while `ros2 param load` of
it onto a running node reports each read-only one as failed (ROS's rule) and sets the others.
"""


def _cell(text) -> str:
    return str(text).replace('|', '\\|')


def table(specs) -> str:
    """Return a markdown table of specs: name, default, unit, range, read-only, meaning."""
    lines = ['| parameter | default | unit | range | read-only | meaning; source |',
             '| --- | --- | --- | --- | --- | --- |']
    for spec in specs:
        meaning = spec.description + (f'; {spec.source}' if spec.source else '')
        lines.append(f'| `{spec.name}` | {_cell(spec.shown_default())} | {spec.unit or "-"} | '
                     f'{_cell(spec.allowed())} | {"yes" if spec.read_only else "no"} | '
                     f'{_cell(meaning)} |')
    return '\n'.join(lines)


def document() -> str:
    """Return the whole of doc/parameters.md."""
    vehicle = [s for s in sim_node.PARAMETERS if s.name.startswith(('vehicle.', 'model.'))]
    return '\n'.join([
        HEADER,
        '## sim_node: vehicle and model',
        '',
        "The defaults are the thesis's highway bus (`config/highway_bus.yaml`). The physics "
        'library reads the same\nYAML file (`panhard_ros.physics.parameters.load`).',
        '',
        table(vehicle),
        '',
        '## sim_node: the node',
        '',
        table(sim_node.NODE_PARAMETERS),
        '',
        '## sim_node: a full vehicle',
        '',
        'A params file that lists `vehicle.axles` describes a full vehicle '
        "([full_vehicle.md](full_vehicle.md); the\nseeds' truck: "
        '`config/three_axle_truck.yaml`): sim_node then declares these instead of the roll '
        "plane's\nvehicle and model parameters, a section `axle.<name>.*` for each axle listed "
        '(of its `lateral_location`\nonly), `bogie.<name>.*` and `payload.<name>.*` likewise, '
        "beside the node's own above and this one:",
        '',
        table([*section_specs(), *FULL_VEHICLE_SESSION_PARAMETERS]),
        '',
        '## excitation_node',
        '',
        "The scenario settings (`excitation_node --help` lists the scenarios) and the node's "
        'own.',
        '',
        table(excitation_node.PARAMETERS),
        '',
        '## controller_node',
        '',
        "Its own settings; it also takes sim_node's vehicle, model, actuator and IMU parameters "
        '(the same params file),\nto design the controller for that vehicle, actuator and IMU '
        'mount.',
        '',
        table(controller_node.CONTROL_PARAMETERS),
        '',
    ])


def main(argv=None):
    """Print the document, or write it to the path given."""
    argv = sys.argv[1:] if argv is None else argv
    if argv:
        Path(argv[0]).write_text(document())
    else:
        sys.stdout.write(document())
    return 0


if __name__ == '__main__':
    sys.exit(main())
