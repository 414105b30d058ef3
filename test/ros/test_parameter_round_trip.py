"""sim_node's parameters as the ros2 param verbs handle them: dump, load, set (rclpy's client)."""

from pathlib import Path

from panhard_ros.ros.sim_node import SimNode
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
import yaml

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'highway_bus.yaml'
SPRING_TABLE = {'vehicle.spring_table_compression_m': [-0.1, 0.0, 0.1],
                'vehicle.spring_table_force_n': [-40000.0, 0.0, 50000.0]}


class Rig:
    """A sim_node started from params files, and a client node with the ros2 param calls."""

    def __init__(self, *params_files, overrides=()):
        self.context = Context()
        args = ['sim_node', '--ros-args']
        for path in params_files:
            args += ['--params-file', str(path)]
        rclpy.init(args=args, context=self.context)
        self.node = SimNode(context=self.context, parameter_overrides=[
            Parameter(name, value=value) for name, value in overrides])
        self.cli = rclpy.create_node('ros2param', context=self.context)
        self.client = AsyncParameterClient(self.cli, '/sim_node')
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.cli)
        assert self.client.wait_for_services(timeout_sec=10.0)

    def call(self, start):
        future = start()
        if future is None:
            return None
        self.executor.spin_until_future_complete(future, timeout_sec=10.0)
        assert future.done()
        return future.result()

    def dump(self, path):
        """Write the node's parameters as `ros2 param dump` does (names split at the dots)."""
        names = self.call(lambda: self.client.list_parameters()).result.names
        values = self.call(lambda: self.client.get_parameters(names)).values
        tree = {}
        for name, value in zip(names, values):
            place = tree
            *sections, key = name.split('.')
            for section in sections:
                place = place.setdefault(section, {})
            place[key] = parameter_value_to_python(value)
        path.write_text(yaml.dump({'/sim_node': {'ros__parameters': tree}},
                                  default_flow_style=False))
        return path

    def values(self):
        return {name: parameter_value_to_python(self.node.get_parameter(name)
                                                .get_parameter_value())
                for name in sorted(self.node._parameters)}

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.cli.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.mark.parametrize('overrides', [
    (),
    (('model.kind', 'nonlinear'),),
    (('model.kind', 'nonlinear'), *SPRING_TABLE.items()),
], ids=['linear', 'nonlinear', 'nonlinear_with_a_table'])
def test_a_dump_of_a_running_node_loads_back_to_the_same_parameters(overrides, tmp_path):
    first = Rig(CONFIG, overrides=overrides)
    try:
        dumped = first.dump(tmp_path / 'p.yaml')
        expected = first.values()
    finally:
        first.close()
    # The empty tables dump as [] (not null, which nothing loads back).
    assert 'null' not in dumped.read_text()
    second = Rig(dumped)
    try:
        assert second.values() == expected
        assert second.node.session.model.params == first.node.session.model.params
    finally:
        second.close()


def test_ros2_param_load_sets_a_table_pair_one_list_at_a_time(tmp_path):
    # `ros2 param load` sends the file's parameters in one non-atomic set: the first list of a
    # pair is taken and held (the model goes on, /diagnostics says so) until the second makes
    # the pair whole; then the model is rebuilt with the table.
    path = tmp_path / 'pair.yaml'
    path.write_text(yaml.dump({'/sim_node': {'ros__parameters': dict(SPRING_TABLE)}}))
    rig = Rig(CONFIG, overrides=[('model.kind', 'nonlinear')])
    try:
        results = rig.call(lambda: rig.client.load_parameter_file(str(path))).results
        assert [r.successful for r in results] == [True, True], results
        table = rig.node.session.model.params.spring_table
        assert list(table.x) == SPRING_TABLE['vehicle.spring_table_compression_m']
        assert rig.node.held_tables == ''
        # One list alone stays held and says so; another change meanwhile is refused naming it.
        one = [Parameter('vehicle.spring_table_force_n', value=[-30000.0, 0.0])]
        result = rig.call(lambda: rig.client.set_parameters(one)).results[0]
        assert result.successful, result.reason
        assert 'the two lists must have the same length (3 against 2)' in rig.node.held_tables
        assert list(rig.node.session.model.params.spring_table.f) == SPRING_TABLE[
            'vehicle.spring_table_force_n']
        other = [Parameter('vehicle.sprung_mass_kg', value=13000.0)]
        result = rig.call(lambda: rig.client.set_parameters(other)).results[0]
        assert not result.successful and 'spring_table_force_n' in result.reason
    finally:
        rig.close()


def test_integers_are_taken_for_doubles_at_start_and_at_run_time():
    rig = Rig(CONFIG, overrides=[('vehicle.unsprung_mass_kg', 3600),
                                 ('vehicle.spring_table_force_n', [])])
    try:
        assert rig.node.get_parameter('vehicle.unsprung_mass_kg').value == 3600.0
        assert rig.node.session.model.params.unsprung_mass_kg == 3600.0
        change = [Parameter('vehicle.sprung_mass_kg', value=15000),   # ros2 param set ... 15000
                  Parameter('vehicle.spring_table_compression_m', value=[-1, 0, 1])]
        results = rig.call(lambda: rig.client.set_parameters(change[:1])).results
        assert results[0].successful, results[0].reason
        value = rig.node.get_parameter('vehicle.sprung_mass_kg')
        assert value.type_ == Parameter.Type.DOUBLE and value.value == 15000.0
        assert rig.node.session.model.params.sprung_mass_kg == 15000.0
        rig.call(lambda: rig.client.set_parameters(change[1:]))
        table = rig.node.get_parameter('vehicle.spring_table_compression_m')
        assert table.type_ == Parameter.Type.DOUBLE_ARRAY and list(table.value) == [-1.0, 0, 1]
    finally:
        rig.close()
