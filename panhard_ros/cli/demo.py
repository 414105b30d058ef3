"""
panhard-demo: the linear and the nonlinear vehicle on one scenario, recorded, then analysed.

Starts two sim_nodes (their own processes, the chosen vehicle's parameters file): the linear model
in the root namespace, recording to OUT/recording/, and the nonlinear model (model.kind
nonlinear) under /nonlinear, on the same input topics, recording to OUT/nonlinear/recording/.
Once both are subscribed it starts excitation_node (its own process) with the scenario and its
duration, and prints what both publish every few seconds side by side. When the scenario ends it
stops them with SIGINT (which closes the recordings), runs the replay analysis (panhard-replay) on
each recording into OUT/report/ and OUT/nonlinear/report/, prints their summaries, and compares the
two runs (roll, LTR, tyre forces, lift-offs) in a table and in OUT/comparison.png. `--models`
runs one of them only. The default is the lane change on the thesis's rough road, 30 s, on the
built-in highway bus. `--vehicle three_axle_truck` (or its loads, `_load_a`, `_b`, `_e`) runs the
seeds' truck as a full vehicle (linear): the scenario's two tracks under its front wheels at the
scenario's speed, each axle behind meeting them its wheelbase later, or with `-p
pothole.wheels:=V` (I, III) the pothole under those wheels at once.
"""

import argparse
import json
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from . import replay
from ..excitation.scenarios import from_ros_names, SCENARIOS
from ..physics.full_vehicle_parameters import FullVehicleParameters, load_vehicle_file
from ..physics.kernels import kernel_for, prepare
from ..physics.parameters import ParameterError
from ..resources import vehicle_config

PRINT_EVERY_S = 5.0
# Each model's sim_node: its namespace and its output folder under --out.
NAMESPACES = {'linear': '', 'nonlinear': '/nonlinear'}
FOLDERS = {'linear': '', 'nonlinear': 'nonlinear'}
DIAGNOSTIC_KEYS = ('real_time_factor', 'steps_total', 'step_overruns', 'road_profile.accepted',
                   'lateral_acceleration.accepted', 'road_profile.late',
                   'lateral_acceleration.late', 'road_profile.queue_full',
                   'lateral_acceleration.queue_full')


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
                             'heavy_truck, heavy_truck_offset_payload; the full vehicles '
                             'three_axle_truck, three_axle_truck_load_a, _b, _e) or a '
                             'parameters file')
    parser.add_argument('--seed', type=int, default=0, help='random road seed')
    parser.add_argument('-p', dest='settings', action='append', default=[],
                        metavar='NAME:=VALUE',
                        help='a further excitation_node parameter, e.g. -p road.class:=medium '
                             '(repeatable; excitation_node --help lists them)')
    parser.add_argument('--out', type=Path, default=Path('out/demo'), help='output folder')
    parser.add_argument('--models', default=None,
                        help='model.kind of the sim_nodes: linear, nonlinear or both (default: '
                             'both; a full vehicle: linear)')
    args = parser.parse_args(argv)
    if not args.duration > 0:
        parser.error(f'--duration {args.duration}: must be > 0')
    try:
        vehicle_file = vehicle_config(args.vehicle)
        vehicle, _ = load_vehicle_file(vehicle_file)
    except (FileNotFoundError, ParameterError) as exc:
        print(f'panhard-demo: --vehicle {args.vehicle}: {exc}', file=sys.stderr)
        return 2
    full = isinstance(vehicle, FullVehicleParameters)
    kinds = (args.models or ('linear' if full else 'linear,nonlinear')).split(',')
    if not kinds or any(k not in NAMESPACES for k in kinds) or len(set(kinds)) < len(kinds):
        parser.error(f'--models {args.models}: linear, nonlinear or linear,nonlinear')
    if full and kinds != ['linear']:
        parser.error(f'--models {args.models}: the full vehicle ({args.vehicle}) is linear '
                     'for now')
    settings = [f'scenario:={args.scenario}', f'duration_s:={args.duration!r}',
                f'seed:={args.seed}', *args.settings]
    try:
        scenario = scenario_settings(settings)
    except (ParameterError, ValueError) as exc:
        print(f'panhard-demo: {exc}', file=sys.stderr)
        return 2
    road = []   # a full vehicle's: where its road comes from
    if full and scenario.pothole_wheels != 'track':
        settings.append(f'axles:=[{",".join(vehicle.axle_names)}]')
    elif full:
        road = ['-p', f'input.road_speed_m_per_s:={scenario.track_speed_m_per_s!r}']

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState

    from ..ros.message_batches import stamp_to_s

    if 'nonlinear' in kinds:
        # The nonlinear model's kernel compiled (or loaded) here first, as `panhard-prepare`
        # does, so that its sim_node starts at once.
        prepare([kernel_for('nonlinear', full)], report=lambda line: print(line, flush=True))
    env = dict(os.environ)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.update(env)
    sims, folders, before = {}, {}, {}
    for kind in kinds:
        folders[kind] = args.out / FOLDERS[kind]
        recording_dir = folders[kind] / 'recording'
        recording_dir.mkdir(parents=True, exist_ok=True)
        before[kind] = set(recording_dir.glob('*.mcap'))
        # The nonlinear node under its namespace, on the root's input topics.
        where = ([] if not NAMESPACES[kind] else
                 ['-r', f'__ns:={NAMESPACES[kind]}', '-r', 'road_profile:=/road_profile',
                  '-r', 'lateral_acceleration:=/lateral_acceleration'])
        sims[kind] = subprocess.Popen(
            [sys.executable, '-m', 'panhard_ros.ros.sim_node', '--ros-args', '--params-file',
             str(vehicle_file), '-p', f'model.kind:={kind}', *road,
             '-p', f'recording.path:={recording_dir.resolve()}', *where,
             '--log-level', 'warn'], env=env)
    rclpy.init()
    watcher = rclpy.create_node('panhard_demo')
    latest, diagnostics = {}, {}
    for kind in kinds:
        for topic, msg_type in (('sprung/odometry', Odometry), ('load_transfer', JointState),
                                ('forces', JointState)):
            name = f'{NAMESPACES[kind]}/{topic}' if NAMESPACES[kind] else topic
            watcher.create_subscription(
                msg_type, name, lambda m, key=(kind, topic): latest.__setitem__(key, m), 10)

    def on_diagnostics(msg):
        for status in msg.status:
            if status.name.endswith(': simulation'):
                diagnostics[status.name.split(':')[0]] = (msg, status)
    watcher.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 10)
    excitation = None

    def failed():
        for kind, sim in sims.items():
            if sim.poll() is not None:
                print(f'panhard-demo: sim_node ({kind}) exited with {sim.returncode}',
                      file=sys.stderr)
                return True
        return False
    try:
        for kind, sim in sims.items():
            where = f', namespace {NAMESPACES[kind]}' if NAMESPACES[kind] else ''
            print(f'sim_node {kind} (pid {sim.pid}{where}): {vehicle_file}, recording to '
                  f'{folders[kind] / "recording"}/')
        end = time.monotonic() + 60
        while watcher.count_subscribers('road_profile') < len(sims) and time.monotonic() < end:
            rclpy.spin_once(watcher, timeout_sec=0.05)
            if failed():
                return 1
        if watcher.count_subscribers('road_profile') < len(sims):
            print('panhard-demo: sim_node did not subscribe within 60 s', file=sys.stderr)
            return 1
        # Each sim_node must have matched before the first sample: one that matches later
        # loses what was sent before.
        matched = [f'min_subscribers:={len(sims)}']
        excitation = subprocess.Popen(
            [sys.executable, '-m', 'panhard_ros.ros.excitation_node', '--ros-args',
             *[a for s in settings + matched for a in ('-p', s)], '--log-level', 'warn'],
            env=env)
        print(f'excitation_node (pid {excitation.pid}): {" ".join(settings)}\n')
        front = vehicle.axle_names[0] if full else None
        if full:
            print(f'{"t s":>5} {"roll deg":>9} {"pitch deg":>9} {"lat mm":>7} {"LTR":>6} '
                  f'{f"{front} tyres L/R kN":>22}')
        else:
            print(f'{"t s":>5} {"model":>9} {"roll deg":>9} {"lat mm":>7} {"LTR":>6} '
                  f'{"tyre L/R kN":>13} {"rod kN":>7}')
        wanted = {(kind, topic) for kind in kinds
                  for topic in ('sprung/odometry', 'load_transfer', 'forces')}
        start, next_print = time.monotonic(), PRINT_EVERY_S
        while excitation.poll() is None:
            rclpy.spin_once(watcher, timeout_sec=0.05)
            elapsed = time.monotonic() - start
            if elapsed >= next_print and wanted <= set(latest):
                next_print += PRINT_EVERY_S
                for kind in kinds:
                    pose = latest[kind, 'sprung/odometry'].pose.pose
                    q = pose.orientation
                    roll = math.degrees(2 * math.atan2(q.x, q.w))
                    forces = latest[kind, 'forces']
                    f = dict(zip(forces.name, forces.effort))
                    ltr = latest[kind, 'load_transfer'].position[0]
                    if full:   # Ry(pitch) Rx(roll): the pitch from its half-angle
                        print(f'{elapsed:5.0f} {roll:9.3f} '
                              f'{math.degrees(2 * math.atan2(q.y, q.w)):9.3f} '
                              f'{pose.position.y * 1e3:7.1f} {ltr:6.3f} '
                              f'{f[f"{front}_tyre_left"] / 1e3:11.1f}/'
                              f'{f[f"{front}_tyre_right"] / 1e3:6.1f}')
                        continue
                    print(f'{elapsed:5.0f} {kind:>9} {roll:9.3f} {pose.position.y * 1e3:7.1f} '
                          f'{ltr:6.3f} '
                          f'{f["tyre_left"] / 1e3:6.1f}/{f["tyre_right"] / 1e3:6.1f} '
                          f'{f["panhard_rod"] / 1e3:7.1f}')
            if failed():
                return 1
        if excitation.returncode != 0:
            print(f'panhard-demo: excitation_node exited with {excitation.returncode}',
                  file=sys.stderr)
            return 1
        # Let the sim_nodes take the last samples (all sent before the scenario ended) and
        # report them: wait for a /diagnostics of each stamped after the end (one a second).
        finished_s = time.time()
        end = time.monotonic() + 5.0

        def reported():
            return len(diagnostics) == len(sims) and all(
                stamp_to_s(msg.header.stamp) > finished_s + 0.05
                for msg, _ in diagnostics.values())
        while time.monotonic() < end and not reported():
            rclpy.spin_once(watcher, timeout_sec=0.05)
        if not reported():
            print('panhard-demo: no /diagnostics from after the scenario within 5 s; the counts '
                  'below are the last ones received', file=sys.stderr)
    finally:
        if excitation is not None:
            _stop(excitation)
        codes = {kind: _stop(sim) for kind, sim in sims.items()}
        watcher.destroy_node()
        rclpy.try_shutdown()
    results = {}
    for kind in kinds:
        print(f'\nsim_node {kind} exit code {codes[kind]}')
        fqn = f'{NAMESPACES[kind]}/sim_node' if NAMESPACES[kind] else '/sim_node'
        if fqn in diagnostics:
            values = {kv.key: kv.value for kv in diagnostics[fqn][1].values}
            print('diagnostics: ' + ', '.join(
                f'{key} {values[key]}' for key in DIAGNOSTIC_KEYS))
            rejected = {k: v for k, v in values.items() if '.rejected.' in k and v != '0'}
            print('rejected inputs: ' + (', '.join(f'{k} {v}' for k, v in rejected.items())
                                         or 'none'))
        recordings = sorted(set((folders[kind] / 'recording').glob('*.mcap')) - before[kind])
        if codes[kind] != 0 or not recordings:
            print(f'panhard-demo: no recording was written ({kind})', file=sys.stderr)
            return 1
        results[kind] = recordings[-1]
    for kind, recording in results.items():
        report = folders[kind] / 'report'
        print(f'\npanhard-replay {recording} --out {report}')
        odometry = f'{NAMESPACES[kind]}/sprung/odometry'
        code = replay.main([str(recording), '--out', str(report), '--odometry-topic', odometry])
        if code != 0:
            return code
    for kind, recording in results.items():
        print(f'\nrecording ({kind}): {recording}\nreport ({kind}):    '
              f'{folders[kind] / "report"}/ (summary.json, timeseries.csv, psd.csv, '
              'timeseries.png, psd.png)')
    if len(results) == 2:
        _compare(results, {kind: folders[kind] / 'report' for kind in results}, args.out)
    return 0


def scenario_settings(settings):
    """Return the ScenarioSettings of excitation_node's `name:=value` settings (ROS names)."""
    import yaml
    from ..ros.excitation_node import NODE_PARAMETERS
    own = {spec.name for spec in NODE_PARAMETERS}
    values = {}
    for setting in settings:
        name, sep, value = setting.partition(':=')
        if not sep:
            raise ValueError(f'-p {setting}: expected NAME:=VALUE')
        if name not in own:
            values[name] = yaml.safe_load(value)
    return from_ros_names(values)


def _compare(recordings, reports, out):
    """
    Print the two runs' figures side by side and plot them (OUT/comparison.png).

    The figures are the replays' (every step re-simulated as run, from the first input sample;
    the nonlinear lift-offs its integrator's count); the plot is of the recordings (100 Hz).
    """
    from ..analysis.compare import Figures, table
    from .compare import plot

    summaries = {kind: json.loads((reports[kind] / 'summary.json').read_text())
                 for kind in reports}
    print('\nthe two vehicles on the same inputs (their replays, every step from the first '
          'input sample):\n')
    print(table(*(Figures.from_metrics(summaries[kind], summaries[kind]['tyre_contact_events'])
                  for kind in ('linear', 'nonlinear'))))
    runs = {kind: recorded_signals(path, NAMESPACES[kind]) for kind, path in recordings.items()}
    # Over the same span of simulation time, from the first stamp both have.
    start = max(run['time_s'][0] for run in runs.values())
    for run in runs.values():
        keep = run['time_s'] >= start
        for key in run:
            run[key] = run[key][keep]
        run['time_s'] = run['time_s'] - start
    plot(None, runs, out / 'comparison.png', 'linear and nonlinear on the same inputs')
    print(f'\ncomparison: {out / "comparison.png"}')


def recorded_signals(path, namespace):
    """Read a sim_node recording's sprung roll and tyre forces over its stamps (s)."""
    import numpy as np
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    prefix = f'{namespace}/' if namespace else '/'
    wanted = {f'{prefix}sprung/odometry', f'{prefix}forces'}
    rows = {name: [] for name in wanted}
    with open(path, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages(topics=sorted(wanted)):
            stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            if channel.topic.endswith('odometry'):
                q = msg.pose.pose.orientation
                rows[channel.topic].append((stamp, 2 * math.atan2(q.x, q.w)))
            else:
                f = dict(zip(msg.name, msg.effort))
                rows[channel.topic].append((stamp, f['tyre_left'], f['tyre_right']))
    odometry = np.array(rows[f'{prefix}sprung/odometry'])
    forces = np.array(rows[f'{prefix}forces'])
    n = min(len(odometry), len(forces))
    return {'time_s': odometry[:n, 0], 'sprung_roll_rad': odometry[:n, 1],
            'tyre_left': forces[:n, 1], 'tyre_right': forces[:n, 2]}


if __name__ == '__main__':
    sys.exit(main())
