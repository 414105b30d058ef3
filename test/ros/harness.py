"""A sim_node in this process, driven on /clock by a test node, with real rclpy (no mocks)."""

import time

from geometry_msgs.msg import AccelStamped
from panhard_ros.ros import messages
from panhard_ros.ros.sim_node import SimNode
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState


class Harness:
    """sim_node with use_sim_time plus a driver node that owns /clock and the inputs."""

    def __init__(self, context, overrides=(), namespace='', imu=False):
        """Start sim_node (lateral acceleration as sensor_msgs/Imu if `imu`) and the driver."""
        params = [Parameter('use_sim_time', value=True),
                  Parameter('integration.max_substeps_per_tick', value=100000)]
        if imu:
            params.append(Parameter('input.lateral_acceleration_type', value='imu'))
        params += [Parameter(name, value=value) for name, value in overrides]
        self.context = context
        self.node = SimNode(context=context, parameter_overrides=params, namespace=namespace)
        self.driver = rclpy.create_node('driver', context=context, namespace=namespace)
        self.clock_pub = self.driver.create_publisher(Clock, '/clock', 10)
        self.road_pub = self.driver.create_publisher(JointState, 'road_profile',
                                                     qos_profile_sensor_data)
        self.imu = imu
        self.ay_pub = self.driver.create_publisher(Imu if imu else AccelStamped,
                                                   'lateral_acceleration', qos_profile_sensor_data)
        # The enabled actuators' command publishers (reliable, as sim_node subscribes).
        self.command_pubs = {
            topic: self.driver.create_publisher(JointState, topic, 100)
            for topic in self.node.session.command_topics}
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.driver)
        self.now = 0.0

    def close(self):
        """Destroy both nodes (once: a test may close before its fixture does)."""
        if getattr(self, 'closed', False):
            return
        self.closed = True
        self.executor.shutdown()
        self.node.destroy_node()
        self.driver.destroy_node()

    def spin_until(self, condition, timeout_s=10.0):
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if condition():
                return True
            self.executor.spin_once(timeout_sec=0.005)
        return condition()

    def wait_for_discovery(self):
        """Wait until sim_node sees the driver's publishers and the driver's /clock reaches it."""
        ok = self.spin_until(lambda: self.road_pub.get_subscription_count() > 0
                             and self.ay_pub.get_subscription_count() > 0
                             and self.clock_pub.get_subscription_count() > 0
                             and all(p.get_subscription_count() > 0
                                     for p in self.command_pubs.values()))
        assert ok, 'sim_node did not discover the driver'

    def set_clock(self, t):
        msg = Clock()
        messages.s_to_stamp(t, msg.clock)
        self.clock_pub.publish(msg)
        self.now = t

    def start(self, t0=100.0):
        """Bring up the clock at t0 and wait for the node's first tick."""
        self.wait_for_discovery()
        for k in range(200):
            self.set_clock(t0 + 0.01 * k)
            if self.spin_until(lambda: self.node.session.start_time_s is not None, 0.05):
                return self.node.session.start_time_s
        raise AssertionError('sim_node did not start on /clock')

    def advance(self, t):
        """Publish /clock = t and wait until the simulation has stepped up to it."""
        dt = self.node.session.sim.dt_s
        self.set_clock(t)
        ok = self.spin_until(lambda: self.node.session.sim.time_s >= t - dt * 1.0001)
        assert ok, f'simulation stuck at {self.node.session.sim.time_s} s, clock {t} s'

    def road(self, t, left, right, rates=None, names=('left', 'right')):
        msg = JointState()
        messages.s_to_stamp(t, msg.header.stamp)
        msg.name = list(names)
        msg.position = [float(left), float(right)]
        msg.velocity = [] if rates is None else [float(r) for r in rates]
        self.road_pub.publish(msg)

    def lateral(self, t, a_y):
        if self.imu:
            msg = Imu()
            msg.linear_acceleration.y = float(a_y)
        else:
            msg = AccelStamped()
            msg.accel.linear.y = float(a_y)
        messages.s_to_stamp(t, msg.header.stamp)
        self.ay_pub.publish(msg)

    def command(self, t, actuator, effort=None, position=None, name=None):
        """Publish an actuator's command stamped t (JointState: effort or position)."""
        msg = JointState()
        messages.s_to_stamp(t, msg.header.stamp)
        msg.name = [name or actuator]
        msg.effort = [] if effort is None else [float(effort)]
        msg.position = [] if position is None else [float(position)]
        topic = {'panhard_rod': 'panhard_rod_command', 'anti_roll': 'anti_roll_command'}[actuator]
        self.command_pubs[topic].publish(msg)

    def counts(self):
        """Count accepted plus rejected samples per topic, to wait for delivery."""
        n = self.node
        return {t: n.session.accepted[t] + sum(n.session.rejected[t].values())
                for t in n.session.topics}

    def deliver(self, send, topic):
        """Call send() and wait until sim_node has taken (or rejected) one more sample on topic."""
        before = self.counts()[topic]
        send()
        assert self.spin_until(lambda: self.counts()[topic] > before), f'{topic} not delivered'


def finish(proc, timeout_s):
    """Return (stdout, stderr) of a test's process; past `timeout_s` kill it, then raise."""
    import subprocess
    try:
        return proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()   # no node outlives its test (it would publish into the next ones)
        proc.communicate()
        raise
