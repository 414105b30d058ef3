"""
panhard-demo: sim_node and excitation_node on a scenario, recorded to MCAP, then analysed.

Starts sim_node (its own process, the chosen vehicle's parameters file, recording to
OUT/recording/) and, once sim_node is subscribed, excitation_node (its own process) with the
scenario and its duration. While they run it prints what sim_node publishes every few seconds.
When the scenario ends it stops sim_node with SIGINT (which closes the recording), runs the replay
analysis (panhard-replay) on the recording into OUT/report/, prints its summary, and says where
the report and the recording are. The default is the lane change on the thesis's rough road, 30 s,
on the built-in highway bus.
"""

import argparse
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from . import replay
from ..excitation.scenarios import SCENARIOS
from ..model import parameters
from ..resources import vehicle_config

PRINT_EVERY_S = 5.0


def _stop(proc, timeout_s=10.0):
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        return proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.wait()


def main(argv=None):
    """Entry point of `make demo` / `panhard-demo`; returns the exit code."""
    parser = argparse.ArgumentParser(
        prog='panhard-demo', description=__doc__.strip().split('\n')[0].split(': ', 1)[1],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument('--scenario', default='lane_change_rough_road', choices=list(SCENARIOS))
    parser.add_argument('--duration', type=float, default=30.0, help='scenario length, s')
    parser.add_argument('--vehicle', default='highway_bus',
                        help='a file name in config/ (highway_bus, highway_bus_offset_payload, '
                             'heavy_truck, heavy_truck_offset_payload) or a parameters file')
    parser.add_argument('--seed', type=int, default=0, help='random road seed')
    parser.add_argument('-p', dest='settings', action='append', default=[],
                        metavar='NAME:=VALUE',
                        help='a further excitation_node parameter, e.g. -p road.class:=medium '
                             '(repeatable; excitation_node --help lists them)')
    parser.add_argument('--out', type=Path, default=Path('out/demo'), help='output folder')
    args = parser.parse_args(argv)
    if not args.duration > 0:
        parser.error(f'--duration {args.duration}: must be > 0')
    try:
        vehicle_file = vehicle_config(args.vehicle)
        parameters.load(vehicle_file)
    except (FileNotFoundError, parameters.ParameterError) as exc:
        print(f'panhard-demo: --vehicle {args.vehicle}: {exc}', file=sys.stderr)
        return 2

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState

    from ..model.inputs import stamp_to_s

    recording_dir = args.out / 'recording'
    recording_dir.mkdir(parents=True, exist_ok=True)
    before = set(recording_dir.glob('*.mcap'))
    env = dict(os.environ)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.update(env)
    sim = subprocess.Popen(
        [sys.executable, '-m', 'panhard_ros.ros.sim_node', '--ros-args', '--params-file',
         str(vehicle_file), '-p', f'recording.path:={recording_dir.resolve()}',
         '--log-level', 'warn'], env=env)
    rclpy.init()
    watcher = rclpy.create_node('panhard_demo')
    latest = {}
    for topic, kind in (('sprung/odometry', Odometry), ('load_transfer', JointState),
                        ('forces', JointState), ('/diagnostics', DiagnosticArray)):
        watcher.create_subscription(kind, topic, lambda m, t=topic: latest.__setitem__(t, m), 10)
    excitation = None
    try:
        print(f'sim_node (pid {sim.pid}): {vehicle_file}, recording to {recording_dir}/')
        end = time.monotonic() + 30
        while watcher.count_subscribers('road_profile') == 0 and time.monotonic() < end:
            rclpy.spin_once(watcher, timeout_sec=0.05)
            if sim.poll() is not None:
                print(f'panhard-demo: sim_node exited with {sim.returncode}', file=sys.stderr)
                return 1
        if watcher.count_subscribers('road_profile') == 0:
            print('panhard-demo: sim_node did not subscribe within 30 s', file=sys.stderr)
            return 1
        settings = [f'scenario:={args.scenario}', f'duration_s:={args.duration!r}',
                    f'seed:={args.seed}', *args.settings]
        excitation = subprocess.Popen(
            [sys.executable, '-m', 'panhard_ros.ros.excitation_node', '--ros-args',
             *[a for s in settings for a in ('-p', s)], '--log-level', 'warn'], env=env)
        print(f'excitation_node (pid {excitation.pid}): {" ".join(settings)}\n')
        print(f'{"t s":>5} {"roll deg":>9} {"lat mm":>7} {"LTR":>6} {"tyre L/R kN":>13} '
              f'{"rod kN":>7}')
        start, next_print = time.monotonic(), PRINT_EVERY_S
        while excitation.poll() is None:
            rclpy.spin_once(watcher, timeout_sec=0.05)
            elapsed = time.monotonic() - start
            if elapsed >= next_print and {'sprung/odometry', 'load_transfer',
                                          'forces'} <= set(latest):
                next_print += PRINT_EVERY_S
                pose = latest['sprung/odometry'].pose.pose
                roll = math.degrees(2 * math.atan2(pose.orientation.x, pose.orientation.w))
                f = dict(zip(latest['forces'].name, latest['forces'].effort))
                print(f'{elapsed:5.0f} {roll:9.3f} {pose.position.y * 1e3:7.1f} '
                      f'{latest["load_transfer"].position[0]:6.3f} '
                      f'{f["tyre_left"] / 1e3:6.1f}/{f["tyre_right"] / 1e3:6.1f} '
                      f'{f["panhard_rod"] / 1e3:7.1f}')
            if sim.poll() is not None:
                print(f'panhard-demo: sim_node exited with {sim.returncode}', file=sys.stderr)
                return 1
        if excitation.returncode != 0:
            print(f'panhard-demo: excitation_node exited with {excitation.returncode}',
                  file=sys.stderr)
            return 1
        # Let sim_node take the last samples (all sent before the scenario ended) and report
        # them: wait for a /diagnostics stamped after the end (one comes every second).
        finished_s = time.time()
        end = time.monotonic() + 5.0

        def reported():
            return ('/diagnostics' in latest
                    and stamp_to_s(latest['/diagnostics'].header.stamp) > finished_s + 0.05)
        while time.monotonic() < end and not reported():
            rclpy.spin_once(watcher, timeout_sec=0.05)
        if not reported():
            print('panhard-demo: no /diagnostics from after the scenario within 5 s; the counts '
                  'below are the last ones received', file=sys.stderr)
    finally:
        if excitation is not None:
            _stop(excitation)
        code = _stop(sim)
        watcher.destroy_node()
        rclpy.try_shutdown()
    print(f'\nsim_node exit code {code}')
    diag = latest.get('/diagnostics')
    for status in (diag.status if diag is not None else []):
        if status.name.endswith('simulation'):
            values = {kv.key: kv.value for kv in status.values}
            print('diagnostics: ' + ', '.join(
                f'{key} {values[key]}' for key in ('real_time_factor', 'steps_total',
                                                   'step_overruns', 'road_profile.accepted',
                                                   'lateral_acceleration.accepted',
                                                   'road_profile.late',
                                                   'lateral_acceleration.late',
                                                   'road_profile.queue_full',
                                                   'lateral_acceleration.queue_full')))
            rejected = {k: v for k, v in values.items() if '.rejected.' in k and v != '0'}
            print('rejected inputs: ' + (', '.join(f'{k} {v}' for k, v in rejected.items())
                                         or 'none'))
    recordings = sorted(set(recording_dir.glob('*.mcap')) - before)
    if code != 0 or not recordings:
        print('panhard-demo: no recording was written', file=sys.stderr)
        return 1
    report = args.out / 'report'
    print(f'\npanhard-replay {recordings[-1]} --out {report}')
    result = replay.main([str(recordings[-1]), '--out', str(report)])
    print(f'\nrecording: {recordings[-1]}\nreport:    {report}/ (summary.json, timeseries.csv, '
          'psd.csv, timeseries.png, psd.png)')
    return result


if __name__ == '__main__':
    sys.exit(main())
