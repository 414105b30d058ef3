"""
sim_node under bad input, refused rebuilds and internal errors, recording on (real rclpy, MCAP).

The fuzz draws both input topics' fields at random (hypothesis): stamps negative, huge and with
nanosec >= 1e9, NaN and inf anywhere, empty and oversized arrays, duplicate and missing names.
An oracle written from the README's rules says which reason each sample must be counted under.
"""

import math
import os

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import AccelStamped
from harness import Harness
from hypothesis import given, HealthCheck, settings, strategies as st
from nav_msgs.msg import Odometry
from panhard_ros.engine.acceptance import REJECT_REASONS
from panhard_ros.ros.node_main import run_node
from panhard_ros.ros.sim_node import SimNode
import pytest
import rclpy
from rclpy.parameter import Parameter
from readers import decode_everything
from sensor_msgs.msg import JointState

pytestmark = pytest.mark.ros
G = 9.80665
NOW_S = 101   # the clock while fuzzing: a whole second, so stamps near it are exact
MAX_AGE_S, MAX_ROAD_M, MAX_RATE_M_PER_S, MAX_AY = 0.5, 0.5, 10.0, 2 * G
EXAMPLES = int(os.environ.get('PANHARD_FUZZ_EXAMPLES', '400'))


def stamp_parts(stamp_ns):
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    return sec, nanosec


def expected_reason(names, position, velocity, sec, nanosec, a_y, last_s, road):
    """Return the reason the README's rules, in their order, reject a sample for, or None."""
    if not 0 <= nanosec < 1_000_000_000:
        return 'malformed'
    if road:
        if sorted(names) != ['left', 'right'] or len(position) != 2 or len(velocity) not in (0, 2):
            return 'malformed'
        il, ir = names.index('left'), names.index('right')
        pos = [position[il], position[ir]]
        vel = [velocity[il], velocity[ir]] if velocity else [0.0, 0.0]
        if not all(math.isfinite(v) for v in pos + vel):
            return 'non_finite'
        if any(abs(v) > MAX_ROAD_M for v in pos) or any(abs(v) > MAX_RATE_M_PER_S for v in vel):
            return 'out_of_range'
    else:
        if not math.isfinite(a_y):
            return 'non_finite'
        if abs(a_y) > MAX_AY:
            return 'out_of_range'
    t = sec + nanosec * 1e-9
    t = NOW_S if t == 0.0 else t
    if t < NOW_S - MAX_AGE_S:
        return 'stale'
    if t > NOW_S + MAX_AGE_S:
        return 'future'
    if last_s is not None and t < last_s:
        return 'out_of_order'
    return None


floats = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                   st.floats(min_value=-0.6, max_value=0.6),
                   st.sampled_from([0.0, -0.0, 0.5, -0.5, 1e308, -1e308, 5e-324]))
# Stamps: near the clock (in ms, so no float lands on a limit), or anything a field holds.
near_ns = st.integers(-700, 700).filter(lambda ms: abs(ms) != 500).map(
    lambda ms: NOW_S * 1_000_000_000 + ms * 1_000_000)
stamps = st.one_of(
    near_ns.map(stamp_parts),
    st.tuples(st.integers(-2**31, 2**31 - 1), st.integers(0, 2**32 - 1)),
    st.sampled_from([(-1, 0), (-2**31, 0), (2**31 - 1, 999_999_999), (0, 0),
                     (NOW_S, 1_000_000_000), (NOW_S, 2**32 - 1)]))
names = st.one_of(st.sampled_from([['left', 'right'], ['right', 'left']]),
                  st.lists(st.sampled_from(['left', 'right', 'centre', '', 'LEFT']), max_size=4),
                  st.lists(st.text(max_size=8), max_size=3))


def arrays(size):
    return st.one_of(st.lists(floats, min_size=size, max_size=size),
                     st.lists(floats, max_size=4),
                     st.integers(100, 3000).map(lambda n: [0.0] * n))


road_samples = st.tuples(names, arrays(2), st.one_of(st.just([]), arrays(2)), stamps)
lateral_samples = st.tuples(floats, stamps)


@pytest.fixture
def recorded_rig(ros_context, tmp_path):
    path = tmp_path / 'fuzz.mcap'
    rig = Harness(ros_context, overrides=[('recording.path', str(path))])
    yield rig, path
    rig.close()


def test_fuzz_of_both_inputs_counts_every_sample_once_and_the_node_goes_on(recorded_rig):
    rig, path = recorded_rig
    odometry = []
    rig.driver.create_subscription(Odometry, 'sprung/odometry', odometry.append, 1000)
    t0 = rig.start()
    assert t0 < NOW_S
    rig.advance(NOW_S)
    node = rig.node
    expected = {'road_profile': {}, 'lateral_acceleration': {}}
    accepted = {'road_profile': 0, 'lateral_acceleration': 0}
    last = {'road_profile': None, 'lateral_acceleration': None}

    def tally(topic, reason, t):
        if reason is None:
            accepted[topic] += 1
            last[topic] = t
        else:
            expected[topic][reason] = expected[topic].get(reason, 0) + 1

    @settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(road=road_samples, lateral=lateral_samples)
    def fuzz(road, lateral):
        sample_names, position, velocity, (sec, nanosec) = road
        msg = JointState(name=sample_names, position=position, velocity=velocity)
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        reason = expected_reason(sample_names, position, velocity, sec, nanosec, None,
                                 last['road_profile'], road=True)
        rig.deliver(lambda: rig.road_pub.publish(msg), 'road_profile')
        tally('road_profile', reason, (sec + nanosec * 1e-9) or NOW_S)
        a_y, (sec, nanosec) = lateral
        accel = AccelStamped()
        accel.accel.linear.y = a_y
        accel.header.stamp.sec, accel.header.stamp.nanosec = sec, nanosec
        reason = expected_reason(None, None, None, sec, nanosec, a_y,
                                 last['lateral_acceleration'], road=False)
        rig.deliver(lambda: rig.ay_pub.publish(accel), 'lateral_acceleration')
        tally('lateral_acceleration', reason, (sec + nanosec * 1e-9) or NOW_S)

    fuzz()
    for topic in expected:
        assert dict(node.session.rejected[topic]) == expected[topic], topic
        assert node.session.accepted[topic] == accepted[topic], topic
        assert set(expected[topic]) <= set(REJECT_REASONS)
    assert sum(expected['road_profile'].values()) > EXAMPLES / 4   # the fuzz did find faults
    assert accepted['road_profile'] > 0 and accepted['lateral_acceleration'] > 0
    # Alive and publishing at its rate: one second of /clock at the publish period gives 100
    # odometry messages.
    assert node.failure is None and node._loop.is_alive()
    odometry.clear()
    for k in range(1, 101):
        rig.advance(NOW_S + 0.01 * k)
    assert rig.spin_until(lambda: len(odometry) >= 100, 5.0)
    assert 100 <= len(odometry) <= 101
    rig.close()
    # Every sample is recorded as received, good or bad, and reads with all three readers.
    counts = decode_everything(path)
    for topic in expected:
        assert counts[f'/{topic}'] == accepted[topic] + sum(expected[topic].values()), topic


def test_negative_and_extreme_stamps_are_counted_and_recorded(recorded_rig):
    """A stamp of sec -1 once stopped the stepping thread when recording (MCAP times: uint64)."""
    rig, path = recorded_rig
    t0 = rig.start()
    rig.advance(t0 + 1.0)
    cases = [('road_profile', -1, 0, 'stale'), ('lateral_acceleration', -2**31, 0, 'stale'),
             ('road_profile', 2**31 - 1, 999_999_999, 'future'),
             ('lateral_acceleration', int(t0), 1_000_000_000, 'malformed')]
    for topic, sec, nanosec, _ in cases:
        if topic == 'road_profile':
            msg, pub = JointState(name=['left', 'right'], position=[0.0, 0.0]), rig.road_pub
        else:
            msg, pub = AccelStamped(), rig.ay_pub
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        rig.deliver(lambda: pub.publish(msg), topic)
    for topic in ('road_profile', 'lateral_acceleration'):
        want = {}
        for case_topic, _, _, reason in cases:
            if case_topic == topic:
                want[reason] = want.get(reason, 0) + 1
        assert dict(rig.node.session.rejected[topic]) == want
    rig.advance(t0 + 2.0)   # still stepping
    assert rig.node.failure is None and rig.node.recording.state == 'recording'
    rig.close()
    counts = decode_everything(path)
    assert counts['/road_profile'] == 2 and counts['/lateral_acceleration'] == 2


@pytest.mark.parametrize('name,value', [('vehicle.spring_rate_n_per_m', 1.0e10),
                                        ('vehicle.spring_rate_n_per_m', 1.0e12),
                                        ('vehicle.sprung_mass_kg', 1e-12)])
def test_a_change_whose_rebuild_would_fail_is_refused_and_the_old_model_goes_on(rig, name,
                                                                                value):
    t0 = rig.start()
    node = rig.node
    before = node.session.model.params
    result = node.set_parameters([Parameter(name, value=value)])[0]
    assert not result.successful
    assert 'refused' in result.reason and 'equilibrium' in result.reason, result.reason
    assert node.get_parameter(name).value == getattr(before, name.split('.', 1)[1])
    assert node.session.model.params is before
    rig.advance(t0 + 0.5)
    assert node.failure is None


def test_an_error_in_the_stepping_thread_is_reported_as_error_on_diagnostics(rig):
    diagnostics = []
    rig.driver.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
    t0 = rig.start()
    node = rig.node

    def broken(now_s):
        raise ZeroDivisionError('injected fault')
    node.session.sim.advance_to = broken
    rig.set_clock(t0 + 0.5)
    assert rig.spin_until(lambda: node.failure is not None, 5.0)
    assert node.failure == 'ZeroDivisionError: injected fault'

    def error_status():
        for d in diagnostics:
            for s in d.status:
                if s.name.endswith('simulation') and s.level == DiagnosticStatus.ERROR:
                    return s
        return None
    assert rig.spin_until(lambda: error_status() is not None, 5.0)
    status = error_status()
    assert 'injected fault' in status.message
    assert {kv.key: kv.value for kv in status.values}['failure'] == node.failure
    assert not node._loop.is_alive()


def test_run_node_exits_1_when_the_stepping_thread_fails(capsys):
    """The process's main loop: a failed stepping thread ends it with exit code 1."""
    def make_node():
        node = SimNode(parameter_overrides=[Parameter('use_sim_time', value=False)])

        def broken(now_s):
            raise RuntimeError('injected fault')
        node.session.sim.advance_to = broken
        return node
    assert not rclpy.ok()
    code = run_node('sim_node', make_node, args=['sim_node'], failure=lambda n: n.failure)
    assert code == 1
    assert 'RuntimeError: injected fault' in capsys.readouterr().err
