"""
Benchmark the offline re-simulation and panhard-replay on long recordings with 1 kHz inputs.

1. Re-simulation core, on the inputs of a --minutes long record at 1 kHz (rough road, 0.3 g lane
   change): the modal filter (exact first-order hold) against scipy's solve_ivp (RK45, rtol 1e-6,
   the same linearly interpolated inputs) in the same run, both scored against the exact solution.
2. End to end: MCAP recordings of --minutes and --long-minutes are written (as sim_node writes its
   inputs), then `panhard-replay` runs on each in its own process: wall time, simulated seconds per
   wall second and peak resident memory. These hold inputs only, so they replay as stamped.
3. As run, on recordings of sim_node's session (`--session-minutes`, 10 and 60 by default: the
   demo's scenario at 100 Hz inputs, 100 Hz ticks and IMU, written by the node's session and
   recorder without a node), end to end in a process of its own with both deviations, memory
   flat in the length: the library's `panhard_ros.replay(path, keep=False).summary()`, and the
   command line, which also writes timeseries.csv and draws the plots; the first once more
   with every block stepped tick by tick (the baseline, same run).
4. As run, on recordings sim_node itself made (in this process, driven on /clock with 100 Hz
   inputs, publishing and recording everything at 100 Hz): a short one (--short-seconds) and a
   long one (--run-seconds); the replay re-runs each tick through the node's own session, in the
   library and through the command line. Besides the end-to-end speed, the speed beyond start-up:
   the extra simulated seconds of the long one over its extra wall time (the short one, in the
   same run, is the baseline).

    .venv/bin/python bench/bench_replay.py [--minutes 10] [--long-minutes 60] [--run-seconds 120]
        [--session-minutes 10 60] [--repeat 3]
"""

import argparse
import math
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from panhard_ros.excitation.road import synthesize, thesis_road  # noqa: E402
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters  # noqa: E402
from panhard_ros.physics.roll_plane import full_inputs, RollPlaneModel  # noqa: E402
from panhard_ros.physics.stepping import simulate  # noqa: E402

DT = 0.001
G = 9.80665


def inputs(minutes, seed=1):
    seconds = minutes * 60.0
    road = synthesize(thesis_road('rough', 110 / 3.6, 2.06, seed=seed), seconds, DT,
                      min_frequency_hz=0.05, max_frequency_hz=50.0)
    t = np.arange(len(road.left_m)) * DT
    return t, full_inputs(road.inputs(0.3 * G * np.sin(2 * np.pi * 0.3 * t)))


def core(minutes):
    from scipy.integrate import solve_ivp
    model = RollPlaneModel(VehicleParameters(), ModelOptions(dof=5))
    t, u = inputs(minutes)
    x0 = model.static_state(u[0])
    runs = []
    for _ in range(5):   # median of five: the first run also pays for page faults
        start = time.perf_counter()
        x = simulate(model, u, DT, x0)
        runs.append(time.perf_counter() - start)
    modal_s = float(np.median(runs))

    # solve_ivp on a shorter stretch (it is slow), the same inputs interpolated linearly.
    n_ivp = min(len(t), int(60.0 / DT) + 1)

    def rhs(tau, s):
        k = min(int(tau / DT), n_ivp - 2)
        w = tau / DT - k
        return model.a @ s + model.b @ ((1 - w) * u[k] + w * u[k + 1]) + model.b0

    start = time.perf_counter()
    sol = solve_ivp(rhs, (0, t[n_ivp - 1]), x0, t_eval=t[:n_ivp], rtol=1e-6)
    ivp_s = time.perf_counter() - start
    exact = solve_ivp(rhs, (0, t[n_ivp - 1]), x0, t_eval=t[:n_ivp], rtol=1e-11, atol=1e-14,
                      max_step=DT)
    roll = model.coordinate_names.index('sprung_roll_rad')
    scale = np.abs(exact.y[roll]).max()
    return {
        'simulated_s': t[-1], 'modal_s': modal_s, 'ivp_simulated_s': t[n_ivp - 1],
        'ivp_s': ivp_s,
        'modal_error': np.abs(x[:n_ivp, roll] - exact.y[roll]).max() / scale,
        'ivp_error': np.abs(sol.y[roll] - exact.y[roll]).max() / scale,
        'modal_vs_ivp': np.abs(x[:n_ivp, roll] - sol.y[roll]).max() / scale,
    }


def write_recording(path, minutes):
    """Write an MCAP of 1 kHz road and lateral-acceleration messages, as sim_node records them."""
    from geometry_msgs.msg import AccelStamped
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from panhard_ros.recording.definitions import message_definition, type_hash
    from panhard_ros.recording.writer import McapRecorder, qos_yaml, Topic
    from panhard_ros.resources import definition_prefixes
    from panhard_ros.ros.messages import s_to_stamp
    prefixes = definition_prefixes()
    rec = McapRecorder(path)
    for topic, kind in (('/road_profile', 'sensor_msgs/msg/JointState'),
                        ('/lateral_acceleration', 'geometry_msgs/msg/AccelStamped')):
        rec.add_topic(Topic(topic, kind, message_definition(kind, prefixes),
                            qos_yaml(False, 5), type_hash(kind, prefixes)))
    road, ay = JointState(name=['left', 'right']), AccelStamped()
    t0 = 1000.0
    for minute in range(math.ceil(minutes)):
        t, u = inputs(min(1.0, minutes - minute), seed=minute)
        for k in range(len(t)):
            stamp = t0 + minute * 60.0 + t[k]
            ns = int(round(stamp * 1e9))
            s_to_stamp(stamp, road.header.stamp)
            road.position = [float(u[k, 0]), float(u[k, 1])]
            road.velocity = [float(u[k, 2]), float(u[k, 3])]
            rec.write('/road_profile', serialize_message(road), ns, ns)
            s_to_stamp(stamp, ay.header.stamp)
            ay.accel.linear.y = float(u[k, 4])
            rec.write('/lateral_acceleration', serialize_message(ay), ns, ns)
    rec.close()


def sim_node_recording(path, seconds):
    """Record a sim_node run of `seconds` on /clock (the tests' harness: real rclpy, no mocks)."""
    sys.path.insert(0, str(ROOT / 'test' / 'ros'))
    from harness import Harness
    from rclpy.context import Context
    import rclpy
    context = Context()
    rclpy.init(context=context)
    rig = Harness(context, overrides=[('recording.path', str(path))])
    try:
        t0 = rig.start(100.0)
        for k in range(1, int(round(seconds / 0.01)) + 1):
            t = t0 + 0.01 * k
            tau = t - t0
            rig.deliver(lambda: rig.road(t, 0.01 * np.sin(7.0 * tau), 0.006 * np.sin(11.0 * tau)),
                        'road_profile')
            rig.deliver(lambda: rig.lateral(t, 0.3 * G * np.sin(2 * np.pi * 0.3 * tau)),
                        'lateral_acceleration')
            rig.advance(t)
    finally:
        rig.close()
        rclpy.shutdown(context=context)
    return next(Path(path).parent.glob(Path(path).name + '*'))


# The replay in a process of its own, reporting its peak resident memory: VmHWM of its own
# address space (getrusage's maxrss would count the benchmark's, copied at the fork, too).
REPLAY = """
import sys
if '--tick-by-tick' in sys.argv:   # the baseline: every block stepped tick by tick
    sys.argv.remove('--tick-by-tick')
    from panhard_ros.replay_engine.engines import AsRun
    AsRun.ticks_at_once = lambda self, checked, ticks: False
if '--library' in sys.argv:
    import panhard_ros
    summary = panhard_ros.replay(sys.argv[1], keep=False).summary()
    status = 0 if {'max_deviation_as_run', 'max_deviation_as_stamped'} <= set(summary) else 1
else:
    from panhard_ros.cli import replay
    status = replay.main(sys.argv[1:])
with open('/proc/self/status') as f:
    print(next(line for line in f if line.startswith('VmHWM')).split()[1], file=sys.stderr)
sys.exit(status)
"""


def session_recording(path, minutes):
    """
    Record `minutes` of the demo's scenario (100 Hz inputs) through sim_node's session.

    sim_node's session and recorder without a node (`ros.offline_recording`): its parameters,
    the inputs at their accept readings, the odometry at 100 Hz ticks and the IMU at 100 Hz.
    """
    from panhard_ros.excitation.scenarios import ExcitationSource, ScenarioSettings
    from panhard_ros.ros.offline_recording import record_offline
    seconds = minutes * 60.0
    source = ExcitationSource(ScenarioSettings(scenario='lane_change_rough_road',
                                               duration_s=seconds, sample_rate_hz=100.0))
    record_offline(path, source.samples(0, source.count_until(seconds)), seconds)


def end_to_end(path, minutes, *extra, repeat=1):
    """Replay in a process of its own, `repeat` times: the fastest (the least disturbed) run."""
    out = Path(path).with_suffix('')
    walls = []
    for _ in range(repeat):
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, '-c', REPLAY, str(path), '--out', str(out),
                               *extra], env=dict(os.environ, PYTHONPATH=str(ROOT)),
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        walls.append(time.perf_counter() - start)
        assert proc.returncode == 0, f'replay failed on {path}: {proc.stderr}'
    wall = min(walls)
    peak_kb = int(proc.stderr.strip().splitlines()[-1])
    return {'minutes': minutes, 'wall_s': wall, 'speed': minutes * 60.0 / wall,
            'peak_rss_mb': peak_kb / 1024.0, 'file_mb': Path(path).stat().st_size / 1e6}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('--minutes', type=float, default=10.0)
    ap.add_argument('--long-minutes', type=float, default=60.0)
    ap.add_argument('--run-seconds', type=float, default=120.0,
                    help='length of the sim_node recording replayed as run')
    ap.add_argument('--short-seconds', type=float, default=10.0,
                    help='length of the short sim_node recording (the start-up baseline)')
    ap.add_argument('--session-minutes', type=float, nargs='+', default=[10.0, 60.0],
                    help="lengths of the recordings of sim_node's session replayed as run")
    ap.add_argument('--repeat', type=int, default=3,
                    help="runs of the first session recording's replays (the fastest is quoted)")
    ap.add_argument('--core-only', action='store_true', help='skip the end-to-end replays')
    args = ap.parse_args()
    c = core(args.minutes)
    print(f're-simulation core, 5-DOF, 1 kHz inputs, {c["simulated_s"]:.0f} s simulated:')
    print(f'  modal filter (median of 5): {c["modal_s"]:.3f} s -> '
          f'{c["simulated_s"] / c["modal_s"]:.0f}x real time (target >= 2000x); error vs exact '
          f'{c["modal_error"]:.1e} (relative to peak roll)')
    ivp_speed = c['ivp_simulated_s'] / c['ivp_s']
    print(f'  solve_ivp RK45 rtol 1e-6 ({c["ivp_simulated_s"]:.0f} s of it): {c["ivp_s"]:.2f} s '
          f'-> {ivp_speed:.1f}x real time; error vs exact {c["ivp_error"]:.1e}')
    ratio = (c['simulated_s'] / c['modal_s']) / ivp_speed
    print(f'  modal / solve_ivp speed: {ratio:.0f}x (target >= 100x at equal or better accuracy); '
          f'largest difference between them {c["modal_vs_ivp"]:.1e}')
    if args.core_only:
        return
    with tempfile.TemporaryDirectory() as tmp:
        for minutes in (args.minutes, args.long_minutes):
            path = Path(tmp) / f'inputs_{minutes:g}min.mcap'
            start = time.perf_counter()
            write_recording(path, minutes)
            written = time.perf_counter() - start
            r = end_to_end(path, minutes)
            print(f'replay of a {minutes:g} min recording ({r["file_mb"]:.0f} MB, written in '
                  f'{written:.0f} s): {r["wall_s"]:.1f} s -> {r["speed"]:.1f}x real time, peak '
                  f'memory {r["peak_rss_mb"]:.0f} MB')
        for minutes in args.session_minutes:
            path = Path(tmp) / f'session_{minutes:g}min.mcap'
            start = time.perf_counter()
            session_recording(path, minutes)
            written = time.perf_counter() - start
            first = minutes == args.session_minutes[0]
            r = end_to_end(path, minutes, '--library', repeat=args.repeat if first else 1)
            print(f"replay as run of a {minutes:g} min recording of sim_node's session "
                  f'({r["file_mb"]:.0f} MB, 100 Hz ticks and IMU, written in {written:.0f} s), '
                  f'both deviations, panhard_ros.replay(...).summary(): {r["wall_s"]:.2f} s -> '
                  f'{r["speed"]:.0f}x real time (target >= 200x), peak memory '
                  f'{r["peak_rss_mb"]:.0f} MB')
            c = end_to_end(path, minutes)
            print(f'  the command line (the same, and timeseries.csv and the plots): '
                  f'{c["wall_s"]:.2f} s -> {c["speed"]:.0f}x real time, peak memory '
                  f'{c["peak_rss_mb"]:.0f} MB')
            if first:
                b = end_to_end(path, minutes, '--library', '--tick-by-tick', repeat=args.repeat)
                print(f'  the library, every block tick by tick (the baseline): '
                      f'{b["wall_s"]:.2f} s -> {b["speed"]:.0f}x real time; ratio '
                      f'{b["wall_s"] / r["wall_s"]:.1f}x')
        runs = {'library': [], 'command line': []}
        for seconds in (args.short_seconds, args.run_seconds):
            start = time.perf_counter()
            path = sim_node_recording(Path(tmp) / f'run_{seconds:g}s.mcap', seconds)
            written = time.perf_counter() - start
            runs['library'].append(end_to_end(path, seconds / 60.0, '--library',
                                              repeat=args.repeat))
            runs['command line'].append(end_to_end(path, seconds / 60.0, repeat=args.repeat))
            for how, r in ((how, done[-1]) for how, done in runs.items()):
                print(f'replay as run of a {seconds:g} s sim_node recording ({r["file_mb"]:.1f} '
                      f'MB, recorded in {written:.0f} s), {how}: {r["wall_s"]:.2f} s -> '
                      f'{r["speed"]:.1f}x real time, peak memory {r["peak_rss_mb"]:.0f} MB')
        extra_s = (args.run_seconds - args.short_seconds)
        for how, (short, long) in runs.items():
            extra_wall = long['wall_s'] - short['wall_s']
            print(f'  {how}, beyond start-up ({short["wall_s"]:.2f} s for the '
                  f'{args.short_seconds:g} s one): {extra_s:g} s more in {extra_wall:.2f} s more '
                  f'-> {extra_s / extra_wall:.0f}x real time')


if __name__ == '__main__':
    main()
