"""excitation_node on real rclpy: the published stream is the scenario's, stamped on the clock."""

import os
from pathlib import Path
import subprocess
import sys
import time

from geometry_msgs.msg import AccelStamped
from harness import finish
import numpy as np
from panhard_ros.engine.clocked import s_to_ns
from panhard_ros.excitation.scenarios import SCENARIOS, settings_schema
from panhard_ros.ros import messages
from panhard_ros.ros.excitation_node import ExcitationNode, LOOKAHEAD_S
from panhard_ros.ros.sim_node import SimNode
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, qos_profile_sensor_data, QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[2]
DEEP_SENSOR_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10000,
                             reliability=qos_profile_sensor_data.reliability,
                             durability=qos_profile_sensor_data.durability)


class ClockDriver:
    """A node that owns /clock and records what arrives on the two input topics."""

    def __init__(self, context, nodes):
        self.node = rclpy.create_node('clock_driver', context=context)
        self.clock_pub = self.node.create_publisher(Clock, '/clock', 10)
        self.road, self.lateral = [], []
        self.node.create_subscription(JointState, 'road_profile', self.road.append,
                                      DEEP_SENSOR_QOS)
        self.node.create_subscription(AccelStamped, 'lateral_acceleration', self.lateral.append,
                                      DEEP_SENSOR_QOS)
        self.executor = SingleThreadedExecutor(context=context)
        for n in [self.node, *nodes]:
            self.executor.add_node(n)

    def spin_until(self, condition, timeout_s=10.0):
        end = time.monotonic() + timeout_s
        while time.monotonic() < end and not condition():
            self.executor.spin_once(timeout_sec=0.005)
        return condition()

    def set_clock(self, t):
        msg = Clock()
        messages.s_to_stamp(t, msg.clock)
        self.clock_pub.publish(msg)

    def tick(self, node, t, also=lambda: True):
        """Publish /clock = t and wait until `node` has published all its samples due by t."""
        self.set_clock(t)
        assert self.spin_until(lambda: node.start_time_s is not None and also() and (
            node.published >= node.source.count_until(
                t - node.start_time_s + LOOKAHEAD_S))), (
                t, node.start_time_s, node.published, also())

    def close(self):
        self.executor.shutdown()


def excitation(context, **overrides):
    """Make an ExcitationNode on /clock with ROS-named parameter overrides, all declared."""
    declared = {row['ros_name'] for row in settings_schema()}
    assert set(overrides) <= declared, set(overrides) - declared
    # The driven clock moves only when a test ticks it: start at the tick that finds the match.
    params = [Parameter('use_sim_time', value=True), Parameter('match_settle_s', value=0.0)]
    params += [Parameter(name, value=value) for name, value in overrides.items()]
    return ExcitationNode(context=context, parameter_overrides=params)


def test_published_samples_are_the_scenarios_stamped_from_the_first_tick(ros_context):
    node = excitation(ros_context, **{'scenario': 'lane_change_rough_road', 'seed': 3,
                                      'sample_rate_hz': 200.0})
    driver = ClockDriver(ros_context, [node])
    try:
        assert driver.spin_until(lambda: node.count_subscribers('/clock') > 0
                                 and driver.node.count_publishers('road_profile') > 0)
        t0 = 50.0
        for k in range(101):
            driver.tick(node, t0 + 0.01 * k)
        assert node.start_time_s == pytest.approx(t0 + LOOKAHEAD_S, abs=0.011)
        # Published LOOKAHEAD_S ahead of the clock.
        assert node.published == node.source.count_until(
            t0 + 1.0 + LOOKAHEAD_S - node.start_time_s)
        assert driver.spin_until(lambda: len(driver.road) == node.published
                                 and len(driver.lateral) == node.published)
    finally:
        driver.close()
        node.destroy_node()
    expected = node.source.samples(0, node.published)
    # Stamps are start + t_k to the nanosecond.
    np.testing.assert_array_equal([stamp_ns(m) for m in driver.road],
                                  [s_to_ns(node.start_time_s + t) for t in expected.time_s])
    assert all(m.name == ['left', 'right'] and m.header.frame_id == 'road' for m in driver.road)
    np.testing.assert_array_equal([m.position[0] for m in driver.road], expected.left_m)
    np.testing.assert_array_equal([m.position[1] for m in driver.road], expected.right_m)
    np.testing.assert_array_equal([m.velocity[1] for m in driver.road],
                                  expected.right_rate_m_per_s)
    np.testing.assert_array_equal([m.accel.linear.y for m in driver.lateral],
                                  expected.lateral_acceleration_m_per_s2)
    assert [m.header.stamp for m in driver.lateral] == [m.header.stamp for m in driver.road]


def test_sim_node_takes_every_sample_of_the_excitation_node(ros_context):
    """The two nodes wired by topic name alone: every sample accepted, none rejected."""
    node = excitation(ros_context, **{'scenario': 'pothole', 'pothole.side': 'both',
                                      'pothole.start_s': 0.5})
    sim = SimNode(context=ros_context, parameter_overrides=[
        Parameter('use_sim_time', value=True),
        Parameter('integration.max_substeps_per_tick', value=100000)])
    driver = ClockDriver(ros_context, [node, sim])
    try:
        assert driver.spin_until(lambda: node.count_subscribers('road_profile') >= 2
                                 and sim.count_publishers('/clock') > 0)
        t0 = 20.0
        tyre = []
        for k in range(150):
            t = t0 + 0.01 * k
            driver.tick(node, t, also=lambda: sim.session.sim.time_s >= t - 0.0011)
            tyre.append(sim.outputs()['tyre_left'])
        assert driver.spin_until(lambda: sim.session.accepted['road_profile'] == node.published)
        assert sim.session.accepted['lateral_acceleration'] == node.published
        assert sum(sim.session.rejected['road_profile'].values()) == 0
        assert node.published == node.source.count_until(
            t - node.start_time_s + LOOKAHEAD_S) > 800
        # The axle saw the 12 ms pothole 0.5 s into the scenario (stamped from LOOKAHEAD_S
        # after the first tick): the tyres unloaded as the wheels dropped in.
        static = tyre[10]
        assert min(tyre) < 0.7 * static and tyre[-1] == pytest.approx(static, rel=0.2)
    finally:
        driver.close()
        node.destroy_node()
        sim.destroy_node()


def truck_sim_node(context, path):
    """Return a sim_node of a full vehicle's file on /clock, stepping as far as each tick needs."""
    from panhard_ros.physics.full_vehicle_parameters import flat_parameters, ros_parameters
    import yaml
    truck = ros_parameters(yaml.safe_load(Path(path).read_text()))
    return SimNode(context=context, parameter_overrides=[
        Parameter('use_sim_time', value=True),
        Parameter('integration.max_substeps_per_tick', value=100000),
        *(Parameter(k, value=v) for k, v in flat_parameters(truck).items())])


def drive_a_truck(context, node, path, ticks, each_tick=lambda sim: None):
    """
    Run excitation `node` into a truck sim_node on /clock for `ticks` of 10 ms; return the driver.

    Every road sample published is taken and none refused; `each_tick(sim)` after each tick.
    """
    sim = truck_sim_node(context, path)
    driver = ClockDriver(context, [node, sim])
    try:
        assert driver.spin_until(lambda: node.count_subscribers('road_profile') >= 2
                                 and sim.count_publishers('/clock') > 0)
        for k in range(ticks):
            t = 20.0 + 0.01 * k
            driver.tick(node, t, also=lambda: sim.session.sim.time_s >= t - 0.0011)
            each_tick(sim)
        assert driver.spin_until(lambda: sim.session.accepted['road_profile'] == node.published)
        assert sum(sim.session.rejected['road_profile'].values()) == 0
    finally:
        driver.close()
        node.destroy_node()
        sim.destroy_node()
    return driver


def test_a_seeds_pattern_dips_its_wheels_of_the_truck_in_sim_node(ros_context):
    """Pattern V (left front and left rear wheels) on the truck: its left tyres unload."""
    axles = ['front', 'rear1', 'rear2']
    node = ExcitationNode(context=ros_context, parameter_overrides=[
        Parameter('use_sim_time', value=True), Parameter('match_settle_s', value=0.0),
        Parameter('scenario', value='pothole'), Parameter('pothole.wheels', value='V'),
        Parameter('pothole.start_s', value=0.5), Parameter('pothole.length_m', value=2.0),
        Parameter('axles', value=axles)])
    tyres = []

    def each_tick(sim):
        y = sim.outputs()
        tyres.append([y[f'{a}_tyre_{side}'] for a in axles for side in ('left', 'right')])
    driver = drive_a_truck(ros_context, node, ROOT / 'config' / 'three_axle_truck.yaml', 120,
                           each_tick)
    assert driver.road[0].name == [f'{a}_{side}' for a in axles for side in ('left', 'right')]
    dips = np.array([m.position for m in driver.road]).min(axis=0)
    np.testing.assert_allclose(dips, [-0.025, 0.0, -0.025, 0.0, -0.025, 0.0], atol=1e-4)
    tyres = np.array(tyres)
    # Each axle's left tyre unloads the more (the right ones through the body's heave and roll).
    drop = tyres[10] - tyres.min(axis=0)   # from rest, N
    assert all(drop[0::2] > drop[1::2] + 1000.0) and drop[0] > 3 * drop[1], drop


def test_given_a_full_vehicles_file_it_feeds_every_wheel_each_axle_its_wheelbase_later(
        ros_context):
    """vehicle:=three_axle_truck_load_b, plain pothole: every wheel, the axles behind delayed."""
    from panhard_ros.physics.full_vehicle_parameters import load_vehicle_file
    node = ExcitationNode(context=ros_context, parameter_overrides=[
        Parameter('use_sim_time', value=True), Parameter('match_settle_s', value=0.0),
        Parameter('scenario', value='pothole'), Parameter('pothole.start_s', value=0.2),
        Parameter('vehicle', value='three_axle_truck_load_b')])
    path = ROOT / 'config' / 'three_axle_truck_load_b.yaml'
    driver = drive_a_truck(ros_context, node, path, 80)
    vehicle, _ = load_vehicle_file(path)
    wheels = [f'{a}_{side}' for a in vehicle.axle_names for side in ('left', 'right')]
    assert driver.road[0].name == wheels
    heights = np.array([m.position for m in driver.road])
    rates = np.array([m.velocity for m in driver.road])
    times = node.source.times(0, len(heights))   # the scenario's (stamps: start + these)
    front = heights[:, 0]
    speed = node.settings.pothole_speed_m_per_s
    for axle, delay in zip(vehicle.axle_names, vehicle.axle_delays_s(speed)):
        left = heights[:, wheels.index(f'{axle}_left')]
        # The front track's piecewise-linear interpolant, later by the axle's delay.
        np.testing.assert_allclose(left, np.interp(times - delay, times, front, left=0.0),
                                   rtol=0.0, atol=1e-15)
        assert left.min() == pytest.approx(-0.025, abs=1e-3), axle
        assert np.all(heights[:, wheels.index(f'{axle}_right')] == 0.0)   # a left pothole
    assert rates.shape == heights.shape   # the pothole's rates, delayed likewise


def test_the_scenario_waits_for_its_subscribers(ros_context):
    """No sample goes out before DDS has matched a subscriber on both topics and settled."""
    node = ExcitationNode(context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)
    try:
        end = time.monotonic() + 0.5
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
        assert node.start_time_s is None and node.published == 0
        listener = rclpy.create_node('listener', context=ros_context)
        got = []
        listener.create_subscription(JointState, 'road_profile', got.append, DEEP_SENSOR_QOS)
        listener.create_subscription(AccelStamped, 'lateral_acceleration', got.append,
                                     DEEP_SENSOR_QOS)
        executor.add_node(listener)
        end = time.monotonic() + 5.0
        while time.monotonic() < end and len(got) < 20:
            executor.spin_once(timeout_sec=0.01)
        assert node.start_time_s is not None and len(got) >= 20
        settled_s = node.start_time_s - LOOKAHEAD_S - node.matched_time_s
        assert 0.25 <= settled_s < 0.25 + 0.1, settled_s
        # Sample 0 arrived: stamped at the start to the nanosecond (a float of wall-clock
        # seconds is only good to about 0.2 us, so the comparison is in integer nanoseconds).
        assert min(stamp_ns(m) for m in got) == s_to_ns(node.start_time_s)
    finally:
        executor.shutdown()
        node.destroy_node()


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def run(*args, timeout=30):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, '-m', 'panhard_ros.ros.excitation_node', *args],
                          env=env, capture_output=True, text=True, timeout=timeout)


def test_help_lists_every_scenario_and_parameter():
    out = run('--help')
    assert out.returncode == 0, out.stderr
    for name in SCENARIOS:
        assert f'  {name} ' in out.stdout
    for row in settings_schema():
        assert f'  {row["ros_name"]} ' in out.stdout
    for name in ('road_frame_id', 'acceleration_frame_id', 'wait_for_subscribers',
                 'match_settle_s'):
        assert f'  {name} ' in out.stdout


@pytest.mark.parametrize('override, fragment', [
    ('road.class:=Q', "road.class = 'Q'"),
    ('scenario:=csv', "csv.path = ''"),
    ('pothole.depth_m:=-0.1', 'pothole.depth_m'),
    ('duration_s:=-5', 'duration_s'),
    ('match_settle_s:=-1.0', 'match_settle_s'),
    ('pothole.wheels:=V', "pothole.wheels = 'V'"),
    ('axles:=[front,rear]', 'a road wheel by wheel is a pothole pattern'),
    ('vehicle:=highway_bus', 'is a roll plane (no vehicle.axles)'),
    ('vehicle:=no_such_truck', "vehicle = 'no_such_truck'"),
])
def test_invalid_parameter_exits_2_naming_it(override, fragment):
    out = run('--ros-args', '-p', override)
    assert out.returncode == 2, (out.stdout, out.stderr)
    assert fragment in out.stderr


def test_a_scenario_with_a_duration_ends_with_exit_0():
    start = time.monotonic()
    out = run('--ros-args', '-p', 'scenario:=lane_change', '-p', 'duration_s:=0.5',
              '-p', 'wait_for_subscribers:=false')
    assert out.returncode == 0, out.stderr
    assert time.monotonic() - start < 20
    assert 'scenario finished: 101 samples over 0.5 s' in out.stderr
    # An integer is taken for a double, as every launch file passes duration_s:=5.
    out = run('--ros-args', '-p', 'scenario:=lane_change', '-p', 'duration_s:=1', '-p',
              'sample_rate_hz:=100', '-p', 'wait_for_subscribers:=false')
    assert out.returncode == 0, out.stderr
    assert 'scenario finished: 101 samples over 1 s' in out.stderr


def test_waiting_for_subscribers_is_said_once():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, '-m', 'panhard_ros.ros.excitation_node',
                             '--ros-args', '-r', '__ns:=/nobody_listens'], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(4.0)   # started, ticking, and no subscriber anywhere
    finally:
        proc.send_signal(2)
        out, err = finish(proc, 10)
    assert proc.returncode == 0, err
    said = [line for line in (out + err).splitlines() if 'waiting for 1 subscriber' in line]
    assert len(said) == 1, out + err
    assert ('/nobody_listens/road_profile and /nobody_listens/lateral_acceleration' in said[0])
