"""The fast CDR decoders agree with rclpy's serialiser and mcap-ros2-support's decoder."""

from geometry_msgs.msg import AccelStamped
from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory
from panhard_ros.recording.cdr import decode_accel_stamped, decode_joint_state
from panhard_ros.recording.definitions import message_definition
from panhard_ros.resources import definition_prefixes
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState


def _schema(name):
    return Schema(id=1, name=name, encoding='ros2msg',
                  data=message_definition(name, definition_prefixes()).encode())


@pytest.mark.parametrize('names,position,velocity,effort,frame', [
    (['left', 'right'], [0.012, -0.3], [0.1, 2.5], [], 'road'),
    (['right', 'left'], [1e-9, 0.5], [], [], ''),
    (['a'], [], [], [1.0, 2.0, 3.0], 'x' * 7),
    ([], [], [], [], 'frame'),
])
def test_joint_state(names, position, velocity, effort, frame):
    msg = JointState(name=names, position=position, velocity=velocity, effort=effort)
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1234, 567890123
    msg.header.frame_id = frame
    data = serialize_message(msg)
    fast = decode_joint_state(data)
    generic = DecoderFactory().decoder_for('cdr', _schema('sensor_msgs/msg/JointState'))(data)
    for decoded in (fast, generic):
        assert list(decoded.name) == names and decoded.header.frame_id == frame
        assert list(decoded.position) == position and list(decoded.velocity) == velocity
        assert list(decoded.effort) == effort
        assert (decoded.header.stamp.sec, decoded.header.stamp.nanosec) == (1234, 567890123)


@pytest.mark.parametrize('frame', ['', 'base_link', 'abc'])
def test_accel_stamped(frame):
    msg = AccelStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 7, 8
    msg.header.frame_id = frame
    msg.accel.linear.x, msg.accel.linear.y, msg.accel.linear.z = 0.1, -2.943, 9.8
    msg.accel.angular.x = 0.25
    fast = decode_accel_stamped(serialize_message(msg))
    assert (fast.accel.linear.x, fast.accel.linear.y, fast.accel.linear.z) == (0.1, -2.943, 9.8)
    assert fast.accel.angular.x == 0.25 and fast.header.frame_id == frame
    assert (fast.header.stamp.sec, fast.header.stamp.nanosec) == (7, 8)
