"""Lockstep: sim_node drives /clock a period at a time; a loop across processes repeats exactly."""

import os
from pathlib import Path
import subprocess
import sys
import time

from harness import finish, Harness
from mcap.reader import make_reader
import numpy as np
from panhard_ros.ros.message_batches import stamp_to_ns
import pytest
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'highway_bus.yaml'
LOCKSTEP = (('use_sim_time', False), ('lockstep.enabled', True), ('lockstep.settle_s', 0.5),
            ('actuator.anti_roll_enabled', True))


class LockstepRig(Harness):
    """sim_node in lockstep (its own clock), and a driver that answers its IMU with commands."""

    def __init__(self, context, overrides=()):
        super().__init__(context, overrides=[*LOCKSTEP, *overrides])
        self.clock, self.imu, self.answer = [], [], True
        self.driver.create_subscription(Clock, '/clock', self.clock.append, 100)
        self.driver.create_subscription(Imu, 'imu', self.on_imu, 100)

    def on_imu(self, msg):
        """Answer a sample with its command (while answering)."""
        self.imu.append(msg)
        if self.answer:
            command = JointState()
            command.header.stamp = msg.header.stamp
            command.name = ['anti_roll']
            command.effort = [-30000.0 * msg.angular_velocity.x]
            self.command_pubs['anti_roll_command'].publish(command)


def test_lockstep_steps_a_period_per_command_and_counts_the_periods_without_one(ros_context):
    rig = LockstepRig(ros_context, overrides=[('lockstep.timeout_s', 0.05)])
    node = rig.node
    try:
        assert rig.spin_until(lambda: node._gate.periods >= 50, timeout_s=30.0)
        stamps = [stamp_to_ns(m.header.stamp) for m in rig.imu]
        # One IMU sample a period (imu.rate_hz 100 = 1 / lockstep.period_s), from the first
        # state at lockstep.start_time_s, and a /clock per period.
        assert stamps[:5] == [1_000_000_000 + k * 10_000_000 for k in range(5)]
        assert np.all(np.diff(stamps) == 10_000_000)
        assert sum(node._gate.timeouts.values()) == 0
        clock = sorted({m.clock.sec * 10**9 + m.clock.nanosec for m in rig.clock})
        assert clock[0] == 1_000_000_000 and np.all(np.diff(clock) == 10_000_000)
        # The controller stops: each period waits lockstep.timeout_s, goes on, and is counted.
        rig.answer = False
        periods = node._gate.periods
        assert rig.spin_until(lambda: node._gate.periods >= periods + 12, timeout_s=10.0)
        assert node._gate.timeouts['anti_roll_command'] >= 11
        assert node.session.sim.actuation.timed_out('anti_roll')   # and holds zero
    finally:
        rig.close()


def test_diagnostics_say_lockstep_waits_for_publishers_and_warn_past_the_bound(
        ros_context, monkeypatch):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from panhard_ros.ros import diagnostics as diagnostics_module
    from panhard_ros.ros.sim_node import SimNode
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    monkeypatch.setattr(diagnostics_module, 'PUBLISHER_WAIT_WARN_S', 1.0)
    node = SimNode(context=ros_context, namespace='waiting', parameter_overrides=[
        Parameter(name, value=value) for name, value in
        (*LOCKSTEP, ('diagnostics_period_s', 0.1))])
    driver = rclpy.create_node('listener', context=ros_context)
    seen = []
    driver.create_subscription(DiagnosticArray, '/diagnostics',
                               lambda m: seen.extend(s for s in m.status
                                                     if s.name.endswith('simulation')), 10)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)
    executor.add_node(driver)
    try:
        end = time.monotonic() + 10.0
        while time.monotonic() < end and not any(s.level == DiagnosticStatus.WARN for s in seen):
            executor.spin_once(timeout_sec=0.02)
        waiting = [s for s in seen if 'waiting' in s.message]
        assert waiting and waiting[0].level == DiagnosticStatus.OK, [s.message for s in seen]
        assert '/waiting/anti_roll_command' in waiting[0].message
        assert 'running' not in {s.message for s in seen}
        warned = [s for s in seen if s.level == DiagnosticStatus.WARN]
        assert warned and 'waiting' in warned[0].message, [s.message for s in seen]
    finally:
        executor.shutdown()
        node.destroy_node()
        driver.destroy_node()


def _start(*command, numba_cache=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    if numba_cache is not None:
        env['NUMBA_CACHE_DIR'] = str(numba_cache)
    return subprocess.Popen([sys.executable, *command], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


# The IMU off the cg with noise (the lever arms and the noise's draws in the loop).
IMU_OFF_CG = ('imu.accelerometer_noise_m_per_s2:=0.05', 'imu.mount_y_m:=0.4',
              'imu.mount_z_m:=0.8')


def _closed_loop(path, numba_cache):
    """Run sim_node (lockstep, recording), excitation_node and the controller; stop at 3 s."""
    imu = [arg for setting in IMU_OFF_CG for arg in ('-p', setting)]
    sim = _start('-m', 'panhard_ros.ros.sim_node', '--ros-args', '--params-file', str(CONFIG),
                 '-p', 'lockstep.enabled:=true', '-p', 'lockstep.end_time_s:=3.0',
                 '-p', 'lockstep.inputs_start_s:=1.2', '-p', 'actuator.anti_roll_enabled:=true',
                 '-p', 'model.kind:=nonlinear', *imu, '-p', f'recording.path:={path}',
                 numba_cache=numba_cache)
    others = [
        _start('-m', 'panhard_ros.ros.excitation_node', '--ros-args', '-p', 'use_sim_time:=true',
               '-p', 'start_time_s:=1.2', '-p', 'duration_s:=10.0'),
        _start('-m', 'panhard_ros.ros.controller_node', '--ros-args', '--params-file',
               str(CONFIG), '-p', 'actuator.anti_roll_enabled:=true', '-p',
               'use_sim_time:=true'),
    ]
    try:
        _, err = finish(sim, 120)
        assert sim.returncode == 0, err
    finally:
        for process in others:
            process.terminate()
            try:
                process.communicate(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.communicate()
    return err


# Published on the wall clock (a lockstep node's timers run on it), so neither their count nor
# their presence in a short run is the run's: /diagnostics, each diagnostics_period_s of wall time.
WALL_CLOCK_TOPICS = frozenset({'/diagnostics'})


def _messages(path):
    """Return {topic: [(log time, bytes), ...]} of a recording, in file order."""
    topics = {}
    with open(path, 'rb') as f:
        for _, channel, message in make_reader(f).iter_messages(log_time_order=False):
            topics.setdefault(channel.topic, []).append((message.log_time, message.data))
    return topics


def test_a_lockstep_closed_loop_across_processes_gives_the_same_recording_three_times(tmp_path):
    """
    Run the same closed loop three times: every message of every topic, the same bytes.

    The first run starts on an empty numba cache (it compiles the kernel, the others load it).
    /diagnostics is the exception (WALL_CLOCK_TOPICS): its figures, and when it comes, are the
    wall clock's.
    """
    runs = []
    for i in range(3):
        path = tmp_path / f'run{i}.mcap'
        log = _closed_loop(path, tmp_path / 'numba_cache')
        assert 'reached after 200 periods' in log, log
        runs.append(_messages(path))
    first = runs[0]
    commands = first['/anti_roll_command']
    assert len(commands) == 200   # one per period (the answer to the last state comes late)
    assert len(first['/imu']) == 201
    assert len(first['/road_profile']) > 300 and len(first['/actuators']) == 201
    # The replay re-simulates the closed loop from its recorded commands, as run: the same bits
    # in this process, which compiled or loaded the kernel on its own; the roll is compared
    # through the recorded quaternion, whose conversion rounds within a few ulp of 0.03 rad.
    from panhard_ros.cli import replay
    import json
    assert replay.main([str(tmp_path / 'run0.mcap'), '--out', str(tmp_path / 'report')]) == 0
    summary = json.loads((tmp_path / 'report' / 'summary.json').read_text())
    assert summary['replayed'] == 'as_run' and summary['model_kind'] == 'nonlinear'
    as_run = summary['max_deviation_as_run']
    assert as_run['sprung_y_m'] == 0.0 and as_run['sprung_z_m'] == 0.0, as_run
    assert as_run['sprung_roll_rad'] < 2e-17, as_run
    for run in runs[1:]:
        assert set(run) - WALL_CLOCK_TOPICS == set(first) - WALL_CLOCK_TOPICS
        for topic in set(first) - WALL_CLOCK_TOPICS:
            assert [data for _, data in run[topic]] == [data for _, data in first[topic]], topic
            assert sorted(t for t, _ in run[topic]) == sorted(t for t, _ in first[topic]), topic


def test_the_example_controller_closes_the_loop_in_lockstep(ros_context):
    """controller_node answers every period; in a steady turn the body rolls far less."""
    from panhard_ros.ros.controller_node import ControllerNode
    from rclpy.parameter import Parameter
    rig = LockstepRig(ros_context)
    controller = ControllerNode(context=ros_context, parameter_overrides=[
        Parameter('actuator.anti_roll_enabled', value=True)])
    rig.answer = False   # the controller answers instead of the rig
    rig.executor.add_node(controller)
    node = rig.node
    try:
        passive_roll = node.session.model.static_coordinates([0, 0, 0, 0, 3.0])[1]
        rig.lateral(0.0, 3.0)   # stamped 0: now, from the start on
        assert rig.spin_until(lambda: node._gate.periods >= 300, timeout_s=60.0)
        assert sum(node._gate.timeouts.values()) == 0
        assert controller.answered >= 300
        y = node.outputs()
        assert y['sprung_roll_rad'] > 0.0   # leaning out of the turn, but
        assert y['sprung_roll_rad'] < 0.4 * passive_roll
        assert y['anti_roll_moment_n_m'] < -1000.0   # the moment leans it back
    finally:
        controller.destroy_node()
        rig.close()
