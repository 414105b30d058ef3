"""model.inputs: the input checks, in their order, on plain objects (no ROS)."""

from types import SimpleNamespace

from panhard_ros.model.inputs import (
    check_stamp,
    InputLimits,
    InputRejected,
    lateral_value,
    parse_lateral_acceleration,
    parse_road_profile,
    parse_stamp,
    RoadSample,
)
import pytest

LIMITS = InputLimits()


def road(names=('left', 'right'), position=(0.01, 0.02), velocity=()):
    return SimpleNamespace(name=list(names), position=list(position), velocity=list(velocity))


def test_road_profile_names_in_either_order():
    sample = parse_road_profile(road(('right', 'left'), (0.02, 0.01), (0.2, 0.1)), LIMITS)
    assert sample == RoadSample(0.01, 0.02, 0.1, 0.2, True)
    assert parse_road_profile(road(), LIMITS).has_rate is False


@pytest.mark.parametrize('msg,reason', [
    (road(names=('left', 'left')), 'malformed'),
    (road(position=(0.0,)), 'malformed'),
    (road(velocity=(1.0,)), 'malformed'),
    (road(position=(float('nan'), 0.0)), 'non_finite'),
    (road(velocity=(0.0, float('inf'))), 'non_finite'),
    (road(position=(0.0, 0.51)), 'out_of_range'),
    (road(velocity=(0.0, -10.5)), 'out_of_range'),
])
def test_road_profile_faults_by_reason(msg, reason):
    with pytest.raises(InputRejected) as info:
        parse_road_profile(msg, LIMITS)
    assert info.value.reason == reason and 'road_profile.' in str(info.value)


def test_lateral_acceleration_and_its_fields():
    assert parse_lateral_acceleration(2.0, 'f', LIMITS) == 2.0
    with pytest.raises(InputRejected, match='out_of_range'):
        parse_lateral_acceleration(20.0, 'f', LIMITS)
    accel = SimpleNamespace(accel=SimpleNamespace(linear=SimpleNamespace(y=1.5)))
    imu = SimpleNamespace(linear_acceleration=SimpleNamespace(y=-0.5))
    assert lateral_value(accel, 'geometry_msgs/msg/AccelStamped') == 1.5
    assert lateral_value(imu, 'sensor_msgs/msg/Imu') == -0.5


def test_stamps():
    assert parse_stamp(SimpleNamespace(sec=3, nanosec=500_000_000), 't') == 3.5
    with pytest.raises(InputRejected, match='malformed'):
        parse_stamp(SimpleNamespace(sec=3, nanosec=1_000_000_000), 't')
    check_stamp(10.0, 9.0, 10.2, 0.5, 't')
    for t, last, reason in ((9.0, None, 'stale'), (11.0, None, 'future'),
                            (10.0, 10.1, 'out_of_order')):
        with pytest.raises(InputRejected, match=reason):
            check_stamp(t, last, 10.2, 0.5, 't')
