"""Message conversions, without a running node."""

from fractions import Fraction
import math

from panhard_ros.ros import messages
from panhard_ros.ros.message_batches import stamp_to_s
import pytest
from sensor_msgs.msg import JointState


def test_quaternion_about_x_and_stamps():
    x, y, z, w = messages.quaternion_about_x(0.1)
    assert 2 * math.atan2(x, w) == pytest.approx(0.1) and y == z == 0.0
    msg = JointState()
    messages.s_to_stamp(12.345678901, msg.header.stamp)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 345678901)
    assert stamp_to_s(msg.header.stamp) == pytest.approx(12.345678901, abs=1e-9)
    # At wall-clock times (a float resolves 0.24 us) the stamp is the float's own nanosecond and
    # reads back as the same float.
    wall_s = 1.797e9 + 0.123456789
    messages.s_to_stamp(wall_s, msg.header.stamp)
    exact_ns = round(Fraction(wall_s) * 10**9)   # the float's exact value, in ns
    assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == exact_ns
    assert stamp_to_s(msg.header.stamp) == wall_s


@pytest.mark.parametrize('roll,pitch', [(0.0, 0.0), (0.3, -0.2), (-1.2, 0.7)])
def test_the_full_vehicles_body_odometry_is_its_attitude_and_body_rates(roll, pitch):
    """Ry(pitch) Rx(roll) as a quaternion; twist: R^T v and the IMU's body rates."""
    import numpy as np
    from panhard_ros.engine.imu import body_reading
    from panhard_ros.ros.full_vehicle_messages import body_odometry_values
    from scipy.spatial.transform import Rotation
    y = {'sprung_roll_rad': roll, 'sprung_pitch_rad': pitch, 'sprung_y_m': 0.1,
         'sprung_z_m': 1.2, 'sprung_vy_m_per_s': 0.4, 'sprung_vz_m_per_s': -0.3,
         'sprung_vroll_rate_rad_per_s': 0.5, 'sprung_vpitch_rate_rad_per_s': -0.8}
    values = body_odometry_values(y, -0.25)
    rotation = Rotation.from_euler('YX', [pitch, roll])   # intrinsic: Ry(pitch) Rx(roll)
    np.testing.assert_allclose(Rotation.from_quat(values[3:7]).as_matrix(),
                               rotation.as_matrix(), atol=1e-15)
    assert values[:3] == (-0.25, 0.1, 1.2)
    np.testing.assert_allclose(values[7:10], rotation.inv().apply([0.0, 0.4, -0.3]),
                               atol=1e-15)
    rate, _ = body_reading((roll, pitch, 0.5, -0.8, 0.0, 0.0, 0.0, 0.0), 0.0, (0, 0, 0), 9.81)
    np.testing.assert_allclose(values[10:], rate, atol=1e-15)


def test_a_full_vehicles_road_given_two_tracks_is_refused_saying_both_ways_to_feed_it():
    """A pothole scenario's left/right on a truck that takes every wheel: the fix is named."""
    from panhard_ros.engine.acceptance import InputRejected
    from panhard_ros.ros.message_batches import road_layout
    wheels = ('front_left', 'front_right', 'rear1_left', 'rear1_right', 'rear2_left',
              'rear2_right')
    with pytest.raises(InputRejected) as refused:
        road_layout(['left', 'right'], 2, 0, wheels)
    detail = str(refused.value)
    assert refused.value.reason == 'malformed'
    assert 'expected ["front_left", "front_right"' in detail
    assert 'vehicle:=<its file>' in detail and 'input.road_speed_m_per_s > 0' in detail
    # The other way round: every wheel's names to a node that takes the front tracks.
    with pytest.raises(InputRejected) as refused:
        road_layout(list(wheels), 6, 0)
    assert 'with input.road_speed_m_per_s = 0' in str(refused.value)
    # A roll plane's left and right in another order are no fault.
    assert road_layout(['right', 'left'], 2, 2) == (1, 0, True)
