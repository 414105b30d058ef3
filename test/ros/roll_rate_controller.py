"""
A minimal controller in its own process, for the lockstep tests.

It answers each IMU sample with an anti-roll command stamped as the sample: a moment against
the roll rate, within the actuator's default limit. It waits for nothing else, so a lockstep
loop with it is deterministic.
"""

import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState

GAIN_N_M_S_PER_RAD = -30000.0
LIMIT_N_M = 60000.0


class RollRateController(Node):
    """Anti-roll moment = gain x roll rate, stamped as the IMU sample it answers."""

    def __init__(self):
        super().__init__('roll_rate_controller')
        self.publisher = self.create_publisher(JointState, 'anti_roll_command', 100)
        self.create_subscription(Imu, 'imu', self.on_imu, 100)

    def on_imu(self, msg):
        """Publish the command for this sample."""
        command = JointState()
        command.header.stamp = msg.header.stamp
        command.name = ['anti_roll']
        moment = GAIN_N_M_S_PER_RAD * msg.angular_velocity.x
        command.effort = [max(-LIMIT_N_M, min(LIMIT_N_M, moment))]
        self.publisher.publish(command)


def main():
    """Spin until SIGINT/SIGTERM."""
    rclpy.init(args=sys.argv)
    node = RollRateController()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
