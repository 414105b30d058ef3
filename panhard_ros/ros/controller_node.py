"""
controller_node: the example anti-roll controller (panhard_ros.control.roll_lqr) as a ROS node.

It reads what a vehicle's own sensors give, sim_node's `imu` (sensor_msgs/Imu, at the mounting
point imu.mount_*, as sim_node has it) and `suspension` (sensor_msgs/JointState, the spring
compressions), and
answers each pair stamped alike with an `anti_roll_command` (sensor_msgs/JointState,
name anti_roll, effort N m) stamped the same: in lockstep, the command for the period that
starts there. The design (LQR on the linear model with the actuator's lag, a Kalman filter on
the sensors) is made at start from the vehicle parameters (the same params file as sim_node's),
the anti-roll actuator's settings (actuator.*) and the IMU's mounting point (imu.mount_*), as
sim_node has them.
"""

import sys

import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState

from .message_batches import message_reading, stamp_to_ns
from .node_main import run_node
from .parameter_descriptors import declare, help_lines, refuse_undeclared
from ..control.roll_lqr import RollController, Weights
from ..engine.actuators import ACTUATOR_PARAMETERS, ActuatorSettings
from ..engine.imu import IMU_PARAMETERS, ImuSettings
from ..physics.parameters import from_flat, ModelOptions, schema_specs, VehicleParameters
from ..physics.parameters import ParameterSpec as P

_DEFAULT = Weights()
CONTROL_PARAMETERS = (
    P('control.period_s', 0.01, "the control period: sim_node's lockstep.period_s", 's', 1e-4,
      1.0, read_only=True),
    P('control.max_roll_deg', float(np.degrees(_DEFAULT.sprung_roll_rad)),
      "the LQR weights (Bryson's rule): the sprung roll accepted", 'deg', 0.01, 45.0,
      read_only=True),
    P('control.max_lateral_acceleration_m_per_s2',
      _DEFAULT.sprung_lateral_acceleration_m_per_s2,
      "the LQR weights: the sprung mass's lateral acceleration accepted", 'm/s^2', 0.01, 100.0,
      read_only=True),
    P('control.max_moment_n_m', _DEFAULT.moment_n_m,
      'the LQR weights: the anti-roll moment accepted', 'N m', 1.0, 1e8, read_only=True),
)
PARAMETERS = (*schema_specs(VehicleParameters, 'vehicle', read_only=True),
              *schema_specs(ModelOptions, 'model', read_only=True), *ACTUATOR_PARAMETERS,
              *IMU_PARAMETERS, *CONTROL_PARAMETERS)


class ControllerNode(Node):
    """Answers each (imu, suspension) pair with an anti-roll command stamped alike."""

    def __init__(self, **kwargs):
        super().__init__('controller_node', **kwargs)
        declare(self, PARAMETERS)
        refuse_undeclared(self)
        values = {name: self.get_parameter(name).value
                  for name in (spec.name for spec in PARAMETERS)}
        vehicle, _ = from_flat({f'vehicle.{k}': p.value for k, p in
                                self.get_parameters_by_prefix('vehicle').items()})
        actuators = ActuatorSettings.from_parameters(values)
        imu = ImuSettings.from_parameters(values)
        weights = Weights(np.radians(values['control.max_roll_deg']),
                          values['control.max_lateral_acceleration_m_per_s2'],
                          values['control.max_moment_n_m'])
        self.controller = RollController(vehicle, values['control.period_s'],
                                         actuators.anti_roll_time_constant_s,
                                         actuators.anti_roll_moment_limit_n_m, weights,
                                         imu_mount_m=imu.mount_m)
        self.answered = 0
        self._imu, self._suspension = {}, {}
        reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self._command_pub = self.create_publisher(JointState, 'anti_roll_command', reliable)
        self.create_subscription(Imu, 'imu', self._on_imu, reliable)
        self.create_subscription(JointState, 'suspension', self._on_suspension, reliable)
        self.get_logger().info(
            f'anti-roll LQR for a {vehicle.sprung_mass_kg:g} kg body, period '
            f'{values["control.period_s"] * 1e3:g} ms, moment within '
            f'{actuators.anti_roll_moment_limit_n_m:g} N m, IMU at '
            f'({", ".join(f"{v:g}" for v in imu.mount_m)}) m from the sprung cg')

    def _on_imu(self, msg):
        self._imu[stamp_to_ns(msg.header.stamp)] = msg
        self._answer()

    def _on_suspension(self, msg):
        self._suspension[stamp_to_ns(msg.header.stamp)] = msg
        self._answer()

    def _answer(self):
        """Answer every stamp both sensors have given, in time order."""
        for stamp_ns in sorted(set(self._imu) & set(self._suspension)):
            imu, suspension = self._imu.pop(stamp_ns), self._suspension.pop(stamp_ns)
            compression = dict(zip(suspension.name, suspension.position))
            g = self.controller.model.params.gravity_m_per_s2
            rate, force_y, force_z = message_reading(imu)
            measurement = (rate, force_y, force_z - g, compression['left'],
                           compression['right'])
            command = JointState()
            command.header.stamp = imu.header.stamp
            command.name = ['anti_roll']
            command.effort = [self.controller.command(measurement)]
            self._command_pub.publish(command)
            self.answered += 1
        # Forget what can no longer be paired (a sample lost on the other topic).
        for pending in (self._imu, self._suspension):
            for stamp_ns in sorted(pending)[:-100]:
                del pending[stamp_ns]


def help_text() -> str:
    """Compose --help: usage, topics and every parameter."""
    lines = [
        'usage: ros2 run panhard_ros controller_node [--ros-args --params-file FILE ...]',
        '',
        'The example anti-roll controller: reads imu (sensor_msgs/Imu) and suspension',
        '(sensor_msgs/JointState) from sim_node, publishes anti_roll_command stamped as the',
        'samples it answers (lockstep: the command for the period starting there).',
        '',
        'parameters (default unit, range or choices: description):',
    ]
    return '\n'.join(lines + help_lines(PARAMETERS))


def main(args=None):
    """Run `ros2 run panhard_ros controller_node`: 0 on a signal, 2 on bad parameters."""
    return run_node('controller_node', ControllerNode, args, help_text=help_text,
                    restore_signals=False)


if __name__ == '__main__':
    sys.exit(main())
