"""
Benchmark sim_node in real time: real-time factor, step rate, CPU and input-to-output latency.

sim_node runs as its own process (1 kHz integration, 100 Hz publishing, the built-in bus) for
--duration seconds while this script publishes a 0.3 g / 0.3 Hz lane change and the road at
100 Hz: once with the linear model, once with the nonlinear one, once with the seeds' three-axle
truck as a full vehicle and once as the nonlinear full vehicle (--models: linear, nonlinear,
truck, nonlinear_truck; the truck takes the road under its front wheels at 60 km/h, the axles
behind after their wheelbase delay; its CPU is set against the linear roll plane's of the same
run, the nonlinear truck's against the linear truck's).
Latency probes: at random times (0.05-0.15 s apart) the left road elevation toggles by 5 mm; the
tyre force responds through its direct feedthrough (k_t times the step), so the first `forces`
message whose tyre_left has jumped is the first output that reflects that input. Baselines in the
same run: a raw rclpy ping-pong (std_msgs/Float64, reliable) with an echo process, and the CPU of a
bare rclpy node subscribed to the same input stream. Prints the figures and issue 4's targets.

    .venv/bin/python bench/bench_sim_node.py [--duration 60] [--subscribe-all]
"""

import argparse
import math
import os
from pathlib import Path
import subprocess
import sys
import time

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BARE = """
import rclpy, sys
from geometry_msgs.msg import AccelStamped
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState
rclpy.init()
n = rclpy.create_node('bench_bare')
n.create_subscription(JointState, 'road_profile', lambda m: None, qos_profile_sensor_data)
sensor = qos_profile_sensor_data
n.create_subscription(AccelStamped, 'lateral_acceleration', lambda m: None, sensor)
print('ready', flush=True)
try:
    rclpy.spin(n)
except BaseException:
    pass
"""
ECHO = """
import rclpy, sys
from std_msgs.msg import Float64
rclpy.init()
n = rclpy.create_node('bench_echo')
pub = n.create_publisher(Float64, 'bench_pong', 10)
n.create_subscription(Float64, 'bench_ping', pub.publish, 10)
print('ready', flush=True)
try:
    rclpy.spin(n)
except BaseException:
    pass
"""


# CPU targets of one core: the linear node's (issue 4), the nonlinear one's (issue 13). They were
# set on the host of 2026-12-15, where the bare rclpy node on the same stream cost at most 6.7 %
# (doc/performance.md); on a slower host (the bare node alone past the target) the same targets
# are checked as multiples of the bare node measured in the same run.
CPU_TARGETS = {'linear': 0.10, 'nonlinear': 0.12}
BARE_WHEN_SET = 0.067
# The full vehicle's (issue 24): its CPU at most this multiple of the linear roll plane's.
TRUCK_CPU_RATIO = 1.3
# The nonlinear full vehicle's (issue 25): its CPU at most this multiple of the linear truck's.
NONLINEAR_TRUCK_CPU_RATIO = 1.5
# Each run: its params file, its extra parameters, the `forces` entry the probes toggle.
RUNS = {
    'linear': ('config/highway_bus.yaml', ('model.kind:=linear',), 'tyre_left'),
    'nonlinear': ('config/highway_bus.yaml', ('model.kind:=nonlinear',), 'tyre_left'),
    'truck': ('config/three_axle_truck_load_b.yaml', ('input.road_speed_m_per_s:=16.6667',),
              'front_tyre_left'),
    'nonlinear_truck': ('config/three_axle_truck_load_b.yaml',
                        ('input.road_speed_m_per_s:=16.6667', 'model.kind:=nonlinear'),
                        'front_tyre_left'),
}


def cpu_seconds(pid):
    """User plus system CPU time of a process, from /proc."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


# The system clock (the node's, and its stamps) less the perf counter (this script's receive
# and send times), read once: both run at the same rate over a benchmark.
WALL_MINUS_PERF = time.time() - time.perf_counter()


def percentile(values, q):
    return float(np.percentile(np.asarray(values), q)) if values else float('nan')


def stop(proc, timeout_s=10.0):
    """End a helper process: SIGTERM, and SIGKILL if its rclpy shutdown hangs past `timeout_s`."""
    proc.terminate()
    try:
        proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--duration', type=float, default=60.0)
    parser.add_argument('--pings', type=int, default=2000)
    parser.add_argument('--subscribe-all', action='store_true',
                        help='subscribe to every output, as a full graph would (each is then '
                             "packed and sent); by default only forces, the probes' topic")
    parser.add_argument('--models', default='linear,nonlinear,truck,nonlinear_truck',
                        help='the sim_node runs, in order (comma separated): linear, nonlinear '
                             '(the bus), truck (the full vehicle), nonlinear_truck')
    args = parser.parse_args()
    os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 50))
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env = dict(os.environ, PYTHONPATH=str(ROOT))

    import rclpy
    from geometry_msgs.msg import AccelStamped
    from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    sys.path.insert(0, str(ROOT))
    from panhard_ros.physics.full_vehicle_parameters import load_full_vehicle
    from panhard_ros.physics.parameters import VehicleParameters
    from panhard_ros.ros.message_batches import stamp_to_s
    from panhard_ros.ros.messages import s_to_stamp

    rclpy.init()
    node = rclpy.create_node('bench_driver')
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)

    # --- baseline: ping-pong with an echo process ------------------------------------------------
    echo = subprocess.Popen(
        [sys.executable, '-c', ECHO], env=env, stdout=subprocess.PIPE, text=True
    )
    echo.stdout.readline()
    ping_pub = node.create_publisher(Float64, 'bench_ping', reliable)
    pongs = []
    node.create_subscription(
        Float64, 'bench_pong', lambda m: pongs.append(time.perf_counter()), reliable
    )
    end = time.monotonic() + 20
    while ping_pub.get_subscription_count() == 0 and time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    rtts = []
    for i in range(args.pings + 50):
        before = len(pongs)
        sent = time.perf_counter()
        ping_pub.publish(Float64(data=float(i)))
        deadline = sent + 0.5
        while len(pongs) == before and time.perf_counter() < deadline:
            rclpy.spin_once(node, timeout_sec=0.01)
        if len(pongs) > before and i >= 50:
            rtts.append(pongs[-1] - sent)
    stop(echo)

    road_pub = node.create_publisher(JointState, 'road_profile', qos_profile_sensor_data)
    ay_pub = node.create_publisher(AccelStamped, 'lateral_acceleration', qos_profile_sensor_data)
    forces = []  # (receive wall time, stamp, the probed tyre's force)
    probed = {'name': 'tyre_left', 'index': None}

    def on_forces(m):
        # (A late message of the run before, of another vehicle, is not this run's.)
        names = list(m.name)
        if probed['name'] not in names:
            return
        if probed['index'] is None:
            probed['index'] = names.index(probed['name'])
        forces.append((time.perf_counter(), stamp_to_s(m.header.stamp),
                       m.effort[probed['index']]))
    node.create_subscription(JointState, 'forces', on_forces, reliable)
    if args.subscribe_all:
        from geometry_msgs.msg import PointStamped
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import Imu
        for kind, topic in ((Odometry, 'sprung/odometry'), (Odometry, 'unsprung/odometry'),
                            (AccelStamped, 'sprung/acceleration'),
                            (AccelStamped, 'unsprung/acceleration'),
                            (PointStamped, 'roll_centre'), (JointState, 'load_transfer'),
                            (JointState, 'joint_states'), (JointState, 'suspension'),
                            (JointState, 'tyre_contact'), (Imu, 'imu')):
            node.create_subscription(kind, topic, lambda m: None, reliable)
    step_m = 0.005

    def stream(pid, duration):
        """Publish the inputs at 100 Hz plus probes for `duration`; return (probes, wall, cpu)."""
        road, ay = JointState(), AccelStamped()
        road.name = ['left', 'right']
        probes = []  # send wall times
        level = 0.0
        cpu0, wall0 = cpu_seconds(pid), time.perf_counter()
        k = 0
        rng = np.random.default_rng(1)
        next_probe = 0.5
        while True:
            elapsed = time.perf_counter() - wall0
            if elapsed >= duration:
                break
            probe = elapsed >= next_probe
            if probe:
                # At random times, not locked to either side's 100 Hz: toggle the road level.
                level = step_m - level
                next_probe = elapsed + rng.uniform(0.05, 0.15)
                probes.append(time.perf_counter())
            if k / 100.0 <= elapsed or probe:
                stamp = node.get_clock().now().nanoseconds * 1e-9
                s_to_stamp(stamp, road.header.stamp)
                road.position = [level, 0.0]
                road_pub.publish(road)
                s_to_stamp(stamp, ay.header.stamp)
                ay.accel.linear.y = 0.3 * 9.81 * math.sin(2 * math.pi * 0.3 * k / 100.0)
                ay_pub.publish(ay)
                if k / 100.0 <= elapsed:
                    k += 1
            rclpy.spin_once(node, timeout_sec=0.001)
        return probes, time.perf_counter() - wall0, cpu_seconds(pid) - cpu0

    def sim_node_run(kind):
        """Run sim_node's run `kind` (RUNS) under the stream; return its figures."""
        config, extra, probed['name'] = RUNS[kind]
        probed['index'] = None
        if kind in ('truck', 'nonlinear_truck'):
            vehicle, _ = load_full_vehicle(ROOT / config)
            k_t = vehicle.axles[0].tyre_vertical_stiffness_n_per_m
        else:
            k_t = VehicleParameters().tyre_vertical_stiffness_n_per_m
        sim = subprocess.Popen(
            [sys.executable, '-m', 'panhard_ros.ros.sim_node', '--ros-args', '--params-file',
             str(ROOT / config), *(a for value in extra for a in ('-p', value)),
             '--log-level', 'warn'],
            env=env,
        )
        try:
            forces.clear()
            end = time.monotonic() + 60   # a first nonlinear start compiles its kernel
            while ((road_pub.get_subscription_count() == 0 or not forces)
                   and time.monotonic() < end):
                rclpy.spin_once(node, timeout_sec=0.05)
            if not forces:
                raise SystemExit(f'sim_node ({kind}) published no forces within 60 s')
            first_force = len(forces)
            probes, wall, cpu = stream(sim.pid, args.duration)
        finally:
            stop(sim)   # never left running (it would hold this script's output open)
        end = time.monotonic() + 10   # until DDS has seen it go (not for ever: another may stay)
        while road_pub.get_subscription_count() > 0 and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        run = forces[first_force:]
        times = np.array([r[0] for r in run])
        stamps = np.array([r[1] for r in run])
        tyre = np.array([r[2] for r in run])
        # Slope of simulation time against receive time (least squares): robust to the
        # delivery jitter of single messages, which the end points alone are not.
        rtf = float(np.polyfit(times - times[0], stamps - stamps[0], 1)[0])
        jumps = np.abs(np.diff(tyre)) > 0.5 * k_t * step_m
        jump_times = times[1:][jumps]
        jump_stamps = stamps[1:][jumps]
        latencies, waits, deliveries = [], [], []
        for sent in probes:
            after = np.nonzero(jump_times > sent)[0]
            if len(after) and jump_times[after[0]] - sent < 0.1:
                latencies.append(jump_times[after[0]] - sent)
                # Where it went: the tick that took the sample (its stamp, on the system clock
                # the node ticks on) after the send, then from that tick to the receipt here.
                tick = jump_stamps[after[0]] - WALL_MINUS_PERF
                waits.append(tick - sent)
                deliveries.append(jump_times[after[0]] - tick)
        return {'kind': kind, 'wall': wall, 'messages': len(run), 'probes': len(probes),
                'latencies': latencies, 'waits': waits, 'deliveries': deliveries, 'rtf': rtf,
                'cpu': cpu / wall}

    runs = [sim_node_run(kind) for kind in args.models.split(',')]

    # --- baseline: a bare rclpy node subscribed to the same input stream ------
    bare = subprocess.Popen(
        [sys.executable, '-c', BARE], env=env, stdout=subprocess.PIPE, text=True
    )
    bare.stdout.readline()
    end = time.monotonic() + 20
    while road_pub.get_subscription_count() == 0 and time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(1.0)
    _, bare_wall, bare_cpu = stream(bare.pid, min(args.duration, 20.0))
    stop(bare)

    # --- figures ------
    publish_period = 0.01
    ping_p99 = percentile(rtts, 99)
    bound = 1.5 * ping_p99 + publish_period
    bare_share = bare_cpu / bare_wall
    print(
        f'ping-pong RTT (Float64, reliable): median {percentile(rtts, 50) * 1e3:.3f} ms, '
        f'p99 {ping_p99 * 1e3:.3f} ms ({len(rtts)} pings); bare rclpy node on the same input '
        f'stream: {100 * bare_share:.1f} % of one core'
    )
    linear_cpu = next((r['cpu'] for r in runs if r['kind'] == 'linear'), None)
    truck_cpu = next((r['cpu'] for r in runs if r['kind'] == 'truck'), None)
    for r in runs:
        latencies, rtf, cpu = r['latencies'], r['rtf'], r['cpu']
        lat_p99 = percentile(latencies, 99)
        if r['kind'] in ('truck', 'nonlinear_truck'):
            nonlinear = r['kind'] == 'nonlinear_truck'
            base, target, against = ((truck_cpu, NONLINEAR_TRUCK_CPU_RATIO, 'the linear truck')
                                     if nonlinear else
                                     (linear_cpu, TRUCK_CPU_RATIO, 'the linear roll plane'))
            print(f'sim_node, the three-axle truck ({"nonlinear" if nonlinear else "linear"} '
                  f'full vehicle, 14 DOF): {r["wall"]:.1f} s wall, {r["messages"]} force '
                  'messages')
            ratio = cpu / base if base else float('nan')
            print(f'  real-time factor: {rtf:.5f} (|RTF - 1| = {abs(rtf - 1) * 100:.3f} %, '
                  f'target <= 0.5 % -> {"met" if abs(rtf - 1) <= 0.005 else "NOT met"}); '
                  f'publish rate {r["messages"] / r["wall"]:.1f} Hz')
            print(f'  CPU: {100 * cpu:.1f} % of one core, {ratio:.2f} x {against} node in this '
                  f'run (target <= {target:g} x -> {"met" if ratio <= target else "NOT met"}); '
                  f'input -> output p99 {lat_p99 * 1e3:.3f} ms')
            continue
        cpu_target = CPU_TARGETS[r['kind']]
        print(f'sim_node, model.kind {r["kind"]}: {r["wall"]:.1f} s wall, {r["messages"]} force '
              f'messages, {r["probes"]} probes, {len(latencies)} detected')
        print(
            f'  real-time factor (published stamps / wall): {rtf:.5f}  '
            f'(|RTF - 1| = {abs(rtf - 1) * 100:.3f} %, target <= 0.5 %); step rate '
            f'{rtf * 1000.0:.1f} steps/s (1 ms steps); publish rate '
            f'{r["messages"] / r["wall"]:.1f} Hz'
        )
        ratio_target = cpu_target / BARE_WHEN_SET
        print(
            f'  CPU: {100 * cpu:.1f} % of one core (target <= {100 * cpu_target:.0f} %); '
            f'{cpu / bare_share:.2f} x the bare node (target as a multiple of it, set where it '
            f'cost {100 * BARE_WHEN_SET:.1f} %: <= {ratio_target:.2f} x)'
        )
        print(
            f'  input -> first output reflecting it: median '
            f'{percentile(latencies, 50) * 1e3:.3f} ms, p99 {lat_p99 * 1e3:.3f} ms, max '
            f'{max(latencies) * 1e3:.3f} ms; target p99 <= 1.5 x ping-pong p99 + one publish '
            f'period = {bound * 1e3:.3f} ms -> {"met" if lat_p99 <= bound else "NOT met"}'
        )
        waits, deliveries = ([v * 1e3 for v in r[key]] for key in ('waits', 'deliveries'))
        print(
            f'    of which send -> the tick that takes it (its stamp): median '
            f'{percentile(waits, 50):.3f} ms, p99 {percentile(waits, 99):.3f} ms; that tick -> '
            f'received here: median {percentile(deliveries, 50):.3f} ms, p99 '
            f'{percentile(deliveries, 99):.3f} ms'
        )
        print(
            f'  RTF target {"met" if abs(rtf - 1) <= 0.005 else "NOT met"}; CPU target '
            f'{"met" if cpu <= cpu_target else "NOT met"}; as a multiple of the bare node '
            f'{"met" if cpu / bare_share <= ratio_target else "NOT met"}'
        )
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
