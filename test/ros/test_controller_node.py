"""controller_node on real rclpy: its design takes the parameters sim_node has."""

import numpy as np
from panhard_ros.control.roll_lqr import RollController
from panhard_ros.engine.actuators import ActuatorSettings
from panhard_ros.physics.parameters import VehicleParameters
from panhard_ros.ros.controller_node import ControllerNode
import pytest
from rclpy.exceptions import InvalidParameterValueException
from rclpy.parameter import Parameter

pytestmark = pytest.mark.ros


def test_the_design_reads_the_imu_mount_from_the_parameters(ros_context):
    node = ControllerNode(context=ros_context, parameter_overrides=[
        Parameter('actuator.anti_roll_enabled', value=True),
        Parameter('imu.mount_y_m', value=0.6), Parameter('imu.mount_z_m', value=0.9),
        Parameter('vehicle.sprung_mass_kg', value=9000.0)])
    try:
        np.testing.assert_array_equal(node.controller.imu_mount_m, [0.0, 0.6, 0.9])
        vehicle = VehicleParameters().with_values(sprung_mass_kg=9000.0)
        actuator = ActuatorSettings.from_parameters({'actuator.anti_roll_enabled': True})
        design = (vehicle, 0.01, actuator.anti_roll_time_constant_s,
                  actuator.anti_roll_moment_limit_n_m)
        expected = RollController(*design, imu_mount_m=(0.0, 0.6, 0.9))
        np.testing.assert_array_equal(node.controller.c, expected.c)
        np.testing.assert_array_equal(node.controller.gain, expected.gain)
        assert not np.allclose(node.controller.c, RollController(*design).c)
    finally:
        node.destroy_node()


def test_a_mount_out_of_range_is_refused_naming_it(ros_context):
    with pytest.raises(InvalidParameterValueException, match=r'imu\.mount_z_m out of range'):
        ControllerNode(context=ros_context, parameter_overrides=[
            Parameter('imu.mount_z_m', value=25.0)])
