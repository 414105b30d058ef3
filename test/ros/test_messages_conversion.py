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
