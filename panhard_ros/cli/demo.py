"""
panhard-demo: sim_node on the built-in highway bus, driven through a lane change on a rough road.

Starts sim_node as its own process with the built-in configuration (or --params), publishes a
0.3 g / 0.3 Hz harmonic lateral acceleration and a rough random road (Yin 1997, Table 3.1, at
110 km/h, random cross-slope phase) on its input topics at 100 Hz on the wall clock, and prints
what sim_node publishes twice a second, then a summary with its /diagnostics.
"""

import argparse
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from ..excitation.road import synthesize, thesis_road
from ..model import parameters
from ..resources import config_path

G = 9.81


def _inputs(vehicle, duration_s, seed):
    rate_hz = 100.0
    road = synthesize(thesis_road('rough', 110 / 3.6, 2 * vehicle.half_tyre_track_m, seed=seed),
                      duration_s + 5.0, 1.0 / rate_hz, min_frequency_hz=0.05,
                      max_frequency_hz=40.0)
    return rate_hz, road


def main(argv=None):
    """Entry point of `make demo` / `python -m panhard_ros.cli.demo`."""
    parser = argparse.ArgumentParser(prog='panhard-demo', description=__doc__.split('\n')[1])
    parser.add_argument('--duration', type=float, default=10.0, help='seconds to run (10)')
    parser.add_argument('--params', type=Path, help='parameters file (default: built-in bus)')
    parser.add_argument('--lateral-g', type=float, default=0.3, help='lane-change amplitude, g')
    parser.add_argument('--frequency', type=float, default=0.3, help='lane-change frequency, Hz')
    parser.add_argument('--seed', type=int, default=1, help='random road seed')
    args = parser.parse_args(argv)
    params_file = args.params or config_path()
    try:
        vehicle, _ = parameters.load(params_file)
    except parameters.ParameterError as exc:
        print(f'panhard-demo: {exc}', file=sys.stderr)
        return 2

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import AccelStamped, PointStamped
    from nav_msgs.msg import Odometry
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import JointState

    from ..ros.messages import s_to_stamp

    env = dict(os.environ)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.update(env)
    node_proc = subprocess.Popen(
        [sys.executable, '-m', 'panhard_ros.ros.sim_node', '--ros-args', '--params-file',
         str(params_file), '--log-level', 'warn'], env=env)
    rclpy.init()
    driver = rclpy.create_node('panhard_demo_driver')
    road_pub = driver.create_publisher(JointState, 'road_profile', qos_profile_sensor_data)
    ay_pub = driver.create_publisher(AccelStamped, 'lateral_acceleration', qos_profile_sensor_data)
    latest = {}
    for topic, kind in (('sprung/odometry', Odometry), ('unsprung/odometry', Odometry),
                        ('forces', JointState), ('load_transfer', JointState),
                        ('roll_centre', PointStamped), ('/diagnostics', DiagnosticArray)):
        driver.create_subscription(kind, topic, lambda m, t=topic: latest.__setitem__(t, m), 10)

    print(f'sim_node (pid {node_proc.pid}) with {params_file}')
    print('waiting for sim_node ...')
    end = time.monotonic() + 30
    while road_pub.get_subscription_count() == 0 and time.monotonic() < end:
        rclpy.spin_once(driver, timeout_sec=0.05)
    if road_pub.get_subscription_count() == 0:
        print('panhard-demo: sim_node did not come up', file=sys.stderr)
        node_proc.kill()
        return 1
    rate_hz, road = _inputs(vehicle, args.duration, args.seed)
    a0 = args.lateral_g * G
    print(f'lane change {args.lateral_g:g} g at {args.frequency:g} Hz on a rough road '
          f'(110 km/h), {args.duration:g} s\n')
    header = (f'{"t s":>6} {"a_y g":>6} {"road L/R mm":>13} {"roll deg":>9} {"lat mm":>7} '
              f'{"axle roll":>9} {"LTR":>6} {"rc z m":>7} {"rod kN":>7} {"tyre L/R kN":>13}')
    print(header)
    peak = {'roll': 0.0, 'ltr': 0.0}
    road_msg, ay_msg = JointState(), AccelStamped()
    road_msg.name = ['left', 'right']
    start = time.monotonic()
    k, next_print = 0, 0.5
    try:
        while True:
            elapsed = time.monotonic() - start
            if elapsed >= args.duration or node_proc.poll() is not None:
                break
            while k / rate_hz <= elapsed:
                now_s = driver.get_clock().now().nanoseconds * 1e-9
                s_to_stamp(now_s, road_msg.header.stamp)
                road_msg.position = [float(road.left_m[k]), float(road.right_m[k])]
                road_msg.velocity = [float(road.left_rate_m_per_s[k]),
                                     float(road.right_rate_m_per_s[k])]
                road_pub.publish(road_msg)
                s_to_stamp(now_s, ay_msg.header.stamp)
                ay_msg.accel.linear.y = a0 * math.sin(2 * math.pi * args.frequency * k / rate_hz)
                ay_pub.publish(ay_msg)
                k += 1
            rclpy.spin_once(driver, timeout_sec=0.002)
            odom = latest.get('sprung/odometry')
            if odom is not None:
                o = odom.pose.pose.orientation
                peak['roll'] = max(peak['roll'], abs(math.degrees(2 * math.atan2(o.x, o.w))))
            if 'load_transfer' in latest:
                peak['ltr'] = max(peak['ltr'], abs(latest['load_transfer'].position[0]))
            if elapsed >= next_print and {'sprung/odometry', 'unsprung/odometry', 'forces',
                                          'load_transfer', 'roll_centre'} <= set(latest):
                next_print += 0.5
                o = latest['sprung/odometry'].pose
                os_ = o.pose.orientation
                ou = latest['unsprung/odometry'].pose.pose.orientation
                f = dict(zip(latest['forces'].name, latest['forces'].effort))
                i = min(k, len(road.left_m) - 1)
                print(f'{elapsed:6.1f} {ay_msg.accel.linear.y / G:6.3f} '
                      f'{road.left_m[i] * 1e3:6.1f}/{road.right_m[i] * 1e3:6.1f} '
                      f'{math.degrees(2 * math.atan2(os_.x, os_.w)):9.3f} '
                      f'{o.pose.position.y * 1e3:7.1f} '
                      f'{math.degrees(2 * math.atan2(ou.x, ou.w)):9.3f} '
                      f'{latest["load_transfer"].position[0]:6.3f} '
                      f'{latest["roll_centre"].point.z:7.3f} {f["panhard_rod"] / 1e3:7.1f} '
                      f'{f["tyre_left"] / 1e3:6.1f}/{f["tyre_right"] / 1e3:6.1f}')
        # One more diagnostics period so the summary covers the whole run.
        end = time.monotonic() + 1.5
        while time.monotonic() < end:
            rclpy.spin_once(driver, timeout_sec=0.05)
    finally:
        node_proc.send_signal(signal.SIGINT)
        try:
            code = node_proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            node_proc.kill()
            code = node_proc.wait()
        driver.destroy_node()
        rclpy.try_shutdown()
    print(f'\npeak |sprung roll| {peak["roll"]:.2f} deg, peak |LTR| {peak["ltr"]:.3f}; '
          f'sim_node exit code {code}')
    diag = latest.get('/diagnostics')
    if diag is not None:
        for status in diag.status:
            values = {kv.key: kv.value for kv in status.values}
            if status.name.endswith('simulation'):
                keys = ('real_time_factor', 'step_rate_hz', 'steps_total', 'step_overruns',
                        'road_profile.accepted', 'lateral_acceleration.accepted')
                print('diagnostics: ' + ', '.join(f'{key} {values[key]}' for key in keys))
                rejected = {key: v for key, v in values.items()
                            if '.rejected.' in key and v != '0'}
                print('rejected inputs: ' + (', '.join(f'{a} {b}' for a, b in rejected.items())
                                             or 'none'))
    return 0 if code == 0 else 1


if __name__ == '__main__':
    sys.exit(main())
