"""sim_node as a process: invalid parameters at start, clean exit on signals, namespacing."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from harness import finish
from nav_msgs.msg import Odometry
from panhard_ros.ros.sim_node import SimNode
import pytest
import rclpy

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'highway_bus.yaml'


def default_signals():
    """Put SIGINT and SIGTERM at their default disposition in the child (before exec)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def start(*ros_args, env=None):
    # The signals at their default disposition, as a terminal's process has them: a child of a
    # shell's background job would start with SIGINT ignored and never be killed by one.
    env = dict(os.environ if env is None else env, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, '-m', 'panhard_ros.ros.sim_node', '--ros-args',
                             *ros_args], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=default_signals)


def ignored_signals(pid) -> int:
    """Return the process's mask of ignored signals (/proc/PID/status SigIgn)."""
    status = Path(f'/proc/{pid}/status').read_text()
    return int(next(line for line in status.splitlines() if line.startswith('SigIgn:'))
               .split()[1], 16)


@pytest.mark.parametrize('override,fragment', [
    ('vehicle.sprung_mass_kg:=-1.0', 'vehicle.sprung_mass_kg'),
    ('vehicle.sprung_cg_above_base_m:=0.9', 'sprung_cg_above_base_m (0.9)'),
    ('vehicle.rod_axle_end_side:=middle', "rod_axle_end_side = 'middle'"),
    ('integration.hold:=cubic', "integration.hold = 'cubic'"),
    ('model.dof:=7', 'model.dof'),
    ('vehicle.spring_rate_n_per_m:=-5.0', 'vehicle.spring_rate_n_per_m'),
    ('imu.rate_hz:=300.0', 'imu.rate_hz = 300: its period must be a whole number'),
    ('imu.accelerometer_noise_m_per_s2:=-0.1', 'imu.accelerometer_noise_m_per_s2'),
])
def test_invalid_parameter_at_start_exits_non_zero_naming_it(override, fragment):
    proc = start('--params-file', str(CONFIG), '-p', override)
    out, err = finish(proc, 30)
    assert proc.returncode == 2, (out, err)
    assert fragment in err


def wait_for_message(topic, timeout_s=20.0):
    from rclpy.context import Context
    context = Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('probe', context=context)
        got = []
        node.create_subscription(Odometry, topic, got.append, 10)
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        end = time.monotonic() + timeout_s
        while not got and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        executor.shutdown()
        node.destroy_node()
        return got[0] if got else None
    finally:
        rclpy.shutdown(context=context)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_gives_clean_exit(sig):
    proc = start('--params-file', str(CONFIG), '-r', '__ns:=/sig_test')
    try:
        assert wait_for_message('/sig_test/sprung/odometry') is not None
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert 'Traceback' not in err


@pytest.mark.parametrize('sig,gap_s,starts', [
    (signal.SIGINT, 0.002, 3), (signal.SIGINT, 0.05, 10), (signal.SIGINT, 0.2, 10),
    (signal.SIGTERM, 0.05, 5),
], ids=['SIGINT-2ms', 'SIGINT-50ms', 'SIGINT-200ms', 'SIGTERM-50ms'])
def test_a_second_signal_while_stopping_still_gives_a_clean_exit_and_a_whole_recording(
        tmp_path, sig, gap_s, starts):
    # A double Ctrl-C (or ros2 launch's SIGINT after the terminal's): the second lands while
    # the node is destroyed and its recording closed, or while the interpreter exits, which
    # puts a Python handler back to the default action. Each start a fresh process.
    from mcap.reader import make_reader
    for attempt in range(starts):
        path = tmp_path / f'run{attempt}.mcap'
        namespace = f'/double_{sig.name.lower()}{attempt}'
        proc = start('--params-file', str(CONFIG), '-r', f'__ns:={namespace}', '-p',
                     f'recording.path:={path}')
        try:
            assert wait_for_message(f'{namespace}/sprung/odometry') is not None
            assert not ignored_signals(proc.pid) & (1 << (sig - 1)), 'started with it ignored'
            proc.send_signal(sig)
            time.sleep(gap_s)
            if proc.poll() is None:
                proc.send_signal(sig)
            out, err = proc.communicate(timeout=10)
        finally:
            if proc.poll() is None:
                proc.kill()
        assert proc.returncode == 0, (attempt, proc.returncode, err)
        assert 'Traceback' not in err, (attempt, err)
        with open(path, 'rb') as f:   # closed: a summary and footer a seeking reader takes
            summary = make_reader(f).get_summary()
        assert summary is not None and summary.statistics.message_count > 0, attempt


def test_namespace_puts_a_second_vehicle_beside_the_first(ros_context):
    a = SimNode(context=ros_context, namespace='bus_a')
    b = SimNode(context=ros_context, namespace='bus_b')
    try:
        names = {n for n, _ in a.get_publisher_names_and_types_by_node('sim_node', '/bus_a')}
        assert {'/bus_a/sprung/odometry', '/bus_a/forces', '/bus_a/roll_centre',
                '/bus_a/load_transfer', '/bus_a/markers', '/diagnostics'} <= names
        subs = {n for n, _ in b.get_subscriber_names_and_types_by_node('sim_node', '/bus_b')}
        assert {'/bus_b/road_profile', '/bus_b/lateral_acceleration'} <= subs
    finally:
        a.destroy_node()
        b.destroy_node()


def run_module(module, *args, timeout=30):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, '-m', module, *args], env=env, capture_output=True,
                          text=True, timeout=timeout)


@pytest.mark.parametrize('module,args,named,closest', [
    ('panhard_ros.ros.sim_node', ('-p', 'vehicle.sprung_mas_kg:=1000.0'),
     'vehicle.sprung_mas_kg', 'vehicle.sprung_mass_kg'),
    ('panhard_ros.ros.excitation_node', ('-p', 'scenaro:=pothole'), 'scenaro', 'scenario'),
])
def test_an_undeclared_parameter_name_stops_the_node_naming_the_closest(
        module, args, named, closest):
    result = run_module(module, '--ros-args', *args)
    assert result.returncode == 2, result
    line = result.stderr.strip().splitlines()[-1]
    assert repr(named) in line and closest in line, result.stderr


def test_an_undeclared_name_in_a_params_file_stops_sim_node(tmp_path):
    params = tmp_path / 'typo.yaml'
    params.write_text(CONFIG.read_text().replace('sprung_mass_kg:', 'sprung_mas_kg:'))
    result = run_module('panhard_ros.ros.sim_node', '--ros-args', '--params-file', str(params))
    assert result.returncode == 2, result
    assert "'vehicle.sprung_mas_kg'" in result.stderr and 'vehicle.sprung_mass_kg' in result.stderr


@pytest.mark.parametrize('content,fragment', [
    (None, 'no such file'),
    ('/**:\n  ros__parameters: {vehicle: [1,\n', 'does not parse'),
    ('- just a list\n', 'ros__parameters'),
    ((CONFIG.parent / 'three_axle_truck.yaml').read_text(), 'describes a full vehicle'),
])
def test_a_params_file_that_is_missing_or_broken_exits_2_in_one_line(tmp_path, content,
                                                                     fragment):
    # (A full vehicle's file is sim_node's to run: controller_node's roll-plane LQR refuses it.)
    path = tmp_path / 'vehicle.yaml'
    if content is not None:
        path.write_text(content)
    module = 'controller_node' if fragment == 'describes a full vehicle' else 'sim_node'
    result = run_module(f'panhard_ros.ros.{module}', '--ros-args', '--params-file', str(path))
    assert result.returncode == 2, result
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0] and fragment in lines[0], result.stderr
    assert 'Traceback' not in result.stderr


def test_help_lists_every_parameter_without_starting_the_node():
    from panhard_ros.ros.sim_node import PARAMETERS
    result = run_module('panhard_ros.ros.sim_node', '--help', timeout=20)
    assert result.returncode == 0, result
    for spec in PARAMETERS:
        assert f'  {spec.name} ' in result.stdout, spec.name
    assert 'usage: ros2 run panhard_ros sim_node' in result.stdout


def test_start_up_line_names_the_vehicle_file_and_the_model(tmp_path):
    # As launch_ros starts it: the vehicle's file, then a temporary file of the launch file's
    # other parameters, which the line does not name.
    others = tmp_path / 'launch_params_x1y2'
    others.write_text('/**:\n  ros__parameters:\n    publish_rate_hz: 50.0\n')
    proc = start('--params-file', str(CONFIG), '--params-file', str(others), '-p',
                 'model.dof:=9', '-r', '__ns:=/start_line')
    try:
        assert wait_for_message('/start_line/sprung/odometry') is not None
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()
    line = next((line for line in (out + err).splitlines() if 'vehicle from' in line), err)
    assert f'vehicle from {CONFIG};' in line and '9-DOF' in line, (out, err, proc.returncode)
    assert str(others) not in line


def test_sim_node_runs_the_three_axle_truck_from_its_file_and_stops_cleanly():
    truck = CONFIG.parent / 'three_axle_truck_load_b.yaml'
    proc = start('--params-file', str(truck), '-r', '__ns:=/truck_process')
    try:
        for topic in ('sprung', 'front', 'rear2'):
            odometry = wait_for_message(f'/truck_process/{topic}/odometry')
            assert odometry is not None, topic
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    line = next((line for line in (out + err).splitlines() if 'vehicle from' in line), err)
    assert f'vehicle from {truck};' in line and 'full vehicle on 3 axles' in line, line
    assert odometry.child_frame_id == 'rear2_axle'
    assert odometry.pose.pose.position.x == -3.091   # the axle's x (config), m


@pytest.mark.parametrize('overrides,fragment', [
    (('lockstep.period_s:=0.0105',), 'lockstep.period_s = 0.0105: must be a whole number'),
    (('use_sim_time:=true',), 'use_sim_time must be false'),
])
def test_a_lockstep_that_cannot_run_exits_2_naming_it(overrides, fragment):
    args = ['--params-file', str(CONFIG), '-p', 'lockstep.enabled:=true']
    for override in overrides:
        args += ['-p', override]
    proc = start(*args)
    out, err = finish(proc, 30)
    assert proc.returncode == 2, (out, err)
    assert fragment in err


def test_a_first_nonlinear_start_compiles_its_kernel_while_the_services_answer(tmp_path):
    # On an empty numba cache: the log says at once what is being prepared, the parameter
    # services answer, a change is refused with the reason, /diagnostics says "starting", and
    # the simulation follows. (The roll plane's kernel, a few seconds; the full vehicle's takes
    # the same path, for longer.)
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import ListParameters, SetParameters
    import threading
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / 'numba'))
    proc = start('--params-file', str(CONFIG), '-p', 'model.kind:=nonlinear', '-r',
                 '__ns:=/first_start', env=env)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(iter(proc.stderr.readline, '')),
                              daemon=True)
    reader.start()
    started = time.monotonic()
    from rclpy.context import Context
    context = Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('probe', context=context)
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        statuses, odometry = [], []
        node.create_subscription(
            DiagnosticArray, '/diagnostics',
            lambda m: statuses.extend(s.message for s in m.status
                                      if s.name == '/first_start/sim_node: simulation'), 10)
        node.create_subscription(Odometry, '/first_start/sprung/odometry', odometry.append, 10)

        def call(client, request):
            assert client.wait_for_service(timeout_sec=10.0)
            future = client.call_async(request)
            executor.spin_until_future_complete(future, timeout_sec=10.0)
            return future.result()

        listed = call(node.create_client(ListParameters, '/first_start/sim_node/list_parameters'),
                      ListParameters.Request())
        assert 'vehicle.sprung_mass_kg' in listed.result.names
        change = SetParameters.Request(parameters=[Parameter(
            name='vehicle.spring_rate_n_per_m',
            value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=5e5))])
        result = call(node.create_client(SetParameters, '/first_start/sim_node/set_parameters'),
                      change).results[0]
        assert not odometry, 'the kernel was compiled before the probe asked'
        assert not result.successful and 'starting: compiling' in result.reason, result
        while not odometry and time.monotonic() < started + 120 and proc.poll() is None:
            executor.spin_once(timeout_sec=0.05)
        assert odometry, ''.join(lines)
        assert statuses and statuses[0].startswith(
            "starting: compiling the nonlinear roll plane's kernel"), statuses
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        finally:
            if proc.poll() is None:
                proc.kill()
        reader.join(timeout=5)
    assert proc.returncode == 0, ''.join(lines)
    first = lines[0]
    assert "preparing the nonlinear roll plane's kernel: compiling it" in first, lines
    assert any("the nonlinear roll plane's kernel: compiled in" in line for line in lines)
