"""engine.acceptance: the input checks, in their order, on batches of samples (no ROS)."""

import math
from types import SimpleNamespace

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
from panhard_ros.engine.acceptance import check_batch, InputLimits, REJECT_REASONS, SampleBatch
from panhard_ros.ros.message_batches import (batch_from_messages, lateral_batch, lateral_value,
                                             road_batch)
import pytest

LIMITS = InputLimits()
ACCEL = 'geometry_msgs/msg/AccelStamped'


def stamp(t):
    sec = math.floor(t)
    return SimpleNamespace(sec=sec, nanosec=int(round((t - sec) * 1e9)))


def road(names=('left', 'right'), position=(0.01, 0.02), velocity=(), t=10.0):
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp(t)), name=list(names),
                           position=list(position), velocity=list(velocity))


def accel(a_y, t=10.0):
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp(t)),
                           accel=SimpleNamespace(linear=SimpleNamespace(y=a_y)))


def check_one(msg, topic='road_profile', now_s=10.0, latest_s=None):
    batch = batch_from_messages(topic, [msg], ACCEL)
    return check_batch(batch, now_s, latest_s, LIMITS).rejection(0)


def test_road_profile_names_in_either_order():
    batch = batch_from_messages('road_profile', [road(('right', 'left'), (0.02, 0.01),
                                                      (0.2, 0.1)), road()])
    np.testing.assert_array_equal(batch.values, [[0.01, 0.02, 0.1, 0.2], [0.01, 0.02, 0, 0]])
    assert batch.has_rate.tolist() == [True, False]
    np.testing.assert_array_equal(batch.track_rows(slice(None))[:, 4], [1.0, 0.0])


@pytest.mark.parametrize('msg,reason,field', [
    (road(names=('left', 'left')), 'malformed', 'road_profile.name'),
    (road(position=(0.0,)), 'malformed', 'road_profile.position'),
    (road(velocity=(1.0,)), 'malformed', 'road_profile.velocity'),
    (road(position=(float('nan'), 0.0)), 'non_finite', 'road_profile.position[left]'),
    (road(velocity=(0.0, float('inf'))), 'non_finite', 'road_profile.velocity[right]'),
    (road(position=(0.0, 0.51)), 'out_of_range', 'road_profile.position[right] = 0.51 m'),
    (road(velocity=(0.0, -10.5)), 'out_of_range', 'road_profile.velocity[right] = -10.5 m/s'),
])
def test_road_profile_faults_by_reason(msg, reason, field):
    fault = check_one(msg)
    assert fault.reason == reason and field in fault.detail


def test_lateral_acceleration_and_its_fields():
    assert check_one(accel(2.0), 'lateral_acceleration') is None
    fault = check_one(accel(20.0), 'lateral_acceleration')
    assert fault.reason == 'out_of_range'
    assert fault.detail.startswith('lateral_acceleration.accel.linear.y = 20.0 m/s^2')
    imu = SimpleNamespace(linear_acceleration=SimpleNamespace(y=-0.5))
    assert lateral_value(accel(1.5), ACCEL) == 1.5
    assert lateral_value(imu, 'sensor_msgs/msg/Imu') == -0.5


def test_stamps():
    bad = road()
    bad.header.stamp.nanosec = 1_000_000_000
    assert check_one(bad).reason == 'malformed'
    for t, latest, reason in ((9.0, None, 'stale'), (11.0, None, 'future'),
                              (10.0, 10.1, 'out_of_order')):
        assert check_one(road(t=t), now_s=10.2, latest_s=latest).reason == reason
    assert check_one(road(t=10.0), now_s=10.2, latest_s=9.0) is None
    zero = check_batch(batch_from_messages('road_profile', [road(t=0.0)]), 10.2, None, LIMITS)
    assert zero.rejection(0) is None and zero.time_s[0] == 10.2   # a zero stamp means now


def test_the_first_fault_in_check_order_counts():
    # Non-finite and stale at once: non_finite; stale and out of order: stale.
    msgs = [road(position=(math.nan, 0.0), t=5.0), road(t=5.0), road(t=10.0)]
    checked = check_batch(batch_from_messages('road_profile', msgs), 10.0, 10.1, LIMITS)
    assert [checked.reason_name(i) for i in range(3)] == ['non_finite', 'stale',
                                                          'out_of_order']
    assert checked.counts() == {'non_finite': 1, 'stale': 1, 'out_of_order': 1}


def test_arrays_and_messages_make_the_same_batch():
    msgs = [road(position=(0.01 * k, -0.01 * k), velocity=(0.1, 0.2), t=10 + k / 8)
            for k in range(4)]
    from_msgs = batch_from_messages('road_profile', msgs)
    from_arrays = road_batch([m.header.stamp.sec for m in msgs],
                             [m.header.stamp.nanosec for m in msgs], ['left', 'right'],
                             [m.position for m in msgs], [m.velocity for m in msgs])
    for a, b in zip(from_msgs[2:6], from_arrays[2:6]):
        np.testing.assert_array_equal(a, b)
    merged = SampleBatch.merge([([0, 2], batch_from_messages('road_profile', msgs[0::2])),
                                ([1, 3], batch_from_messages('road_profile', msgs[1::2]))])
    np.testing.assert_array_equal(merged.values, from_msgs.values)
    broken = road_batch([10, 10], [0, 1], ['left', 'middle'], [[0, 0]] * 2, [[], []])
    assert sorted(broken.faults) == [0, 1] and 'middle' in broken.faults[1]


def oracle(samples, now_s, latest_s):
    """Apply the README's rules one sample at a time: the reason of each, or None."""
    reasons = []
    for sec, nanosec, value in samples:
        if not 0 <= nanosec < 1_000_000_000:
            reasons.append('malformed')
            continue
        t = sec + nanosec * 1e-9
        t = now_s if t == 0.0 else t
        if not math.isfinite(value):
            reasons.append('non_finite')
        elif abs(value) > LIMITS.max_lateral_acceleration_m_per_s2:
            reasons.append('out_of_range')
        elif t < now_s - LIMITS.max_age_s:
            reasons.append('stale')
        elif t > now_s + LIMITS.max_age_s:
            reasons.append('future')
        elif latest_s is not None and t < latest_s:
            reasons.append('out_of_order')
        else:
            reasons.append(None)
            latest_s = t
    return reasons


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(9, 11), st.sampled_from([0, 1, 250_000_000, 999_999_999,
                                                               1_000_000_000]),
                          st.sampled_from([0.0, 1.0, -3.0, 25.0, math.nan, math.inf])),
                max_size=30),
       st.sampled_from([None, 9.5, 10.25]))
def test_a_batch_is_checked_as_its_samples_one_by_one(samples, latest_s):
    batch = lateral_batch([s[0] for s in samples], [s[1] for s in samples],
                          [s[2] for s in samples], ACCEL)
    checked = check_batch(batch, 10.0, latest_s, LIMITS)
    expected = oracle(samples, 10.0, latest_s)
    assert [checked.reason_name(i) for i in range(len(samples))] == expected
    for i in range(len(samples)):
        fault = checked.rejection(i)
        assert fault is None or (fault.reason in REJECT_REASONS and fault.detail)
