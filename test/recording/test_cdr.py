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


def test_odometry():
    from nav_msgs.msg import Odometry
    from panhard_ros.recording.cdr import decode_odometry
    msg = Odometry()
    msg.header.frame_id, msg.child_frame_id = 'road', 'sprung_mass'
    msg.pose.pose.position.y, msg.pose.pose.orientation.x = 0.25, 0.1
    msg.pose.pose.orientation.w, msg.pose.covariance[35] = 0.995, 4.0
    msg.twist.twist.angular.x, msg.twist.covariance[0] = -0.5, 3.0
    fast = decode_odometry(serialize_message(msg))
    assert (fast.header.frame_id, fast.child_frame_id) == ('road', 'sprung_mass')
    assert fast.pose.pose.position.y == 0.25 and fast.pose.pose.orientation.w == 0.995
    assert fast.pose.covariance[35] == 4.0 and fast.twist.covariance[0] == 3.0
    assert fast.twist.twist.angular.x == -0.5


def _block(payloads):
    """Return a MessageBlock of serialised messages, as a chunk holds them (back to back)."""
    import struct
    from panhard_ros.recording.reader import _message_block
    data, positions = b'', []
    for k, payload in enumerate(payloads):
        positions.append(len(data))
        data += struct.pack('<BQHIQQ', 5, 22 + len(payload), 1, k, 1000 + k, 2000 + k) + payload
    return _message_block(data, positions)


def test_a_block_decodes_as_columns_where_the_layout_is_shared():
    import numpy as np
    from panhard_ros.recording.cdr import decode_block
    generic = DecoderFactory().decoder_for('cdr', _schema('sensor_msgs/msg/JointState'))
    msgs = []
    for k in range(40):
        names = ['left', 'right'] if k % 10 else ['right', 'left']   # the same length
        velocity = [0.1 * k, -0.1 * k] if k < 30 else []
        msg = JointState(name=names, position=[0.001 * k, -0.002 * k], velocity=velocity)
        msg.header.stamp.sec, msg.header.stamp.nanosec = 100 + k, 1000 * k
        msgs.append(msg)
    block = _block([serialize_message(m) for m in msgs])
    assert block.log_time_ns.tolist() == list(range(1000, 1040))
    decoded = decode_block(block, np.arange(40), 'sensor_msgs/msg/JointState', generic)
    seen = {}
    for group in decoded.groups:
        for j, row in enumerate(group.rows):
            seen[int(row)] = (group.template.name, group.sec[j], group.nanosec[j],
                              group.runs['position'][j].tolist(),
                              group.runs['velocity'][j].tolist())
    for row, msg in decoded.singles:
        seen[row] = (msg.name, msg.header.stamp.sec, msg.header.stamp.nanosec, msg.position,
                     msg.velocity)
    assert sorted(seen) == list(range(40))
    # The rows with the other names (k = 0, 10, 20 and, without velocities, 30) share their
    # layout with too few: they are decoded one by one.
    assert [row for row, _ in decoded.singles] == [0, 10, 20, 30]
    assert len(decoded.groups) == 2
    for k, msg in enumerate(msgs):
        names, sec, nanosec, position, velocity = seen[k]
        assert list(names) == list(msg.name) and (sec, nanosec) == (100 + k, 1000 * k)
        assert position == list(msg.position) and velocity == list(msg.velocity)
