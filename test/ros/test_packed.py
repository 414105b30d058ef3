"""ros.packed: a packed template is the message rclpy serialises, as rclpy reads it back."""

from functools import reduce

from nav_msgs.msg import Odometry
import numpy as np
from panhard_ros.ros import messages
from panhard_ros.ros.packed import PackedMessage, serialize
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import get_typestore, Stores
from sensor_msgs.msg import JointState

TYPESTORE = get_typestore(Stores.ROS2_KILTED)

OUTPUTS = {
    'odometry': (lambda frame: messages.odometry_prototype(frame, 'sprung_mass'),
                 messages.ODOMETRY_FIELDS),
    'acceleration': (messages.acceleration_prototype, messages.ACCELERATION_FIELDS),
    'point': (messages.point_prototype, messages.POINT_FIELDS),
    'forces': (lambda frame: messages.forces_prototype(), messages.FORCES_FIELDS),
    'load_transfer': (lambda frame: messages.load_transfer_prototype(),
                      messages.LOAD_TRANSFER_FIELDS),
}


def expected_message(prototype_of, frame, fields, stamp_ns, values):
    """Set the same message attribute by attribute, as rclpy users write it."""
    msg = prototype_of(frame)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    k = 0
    for field in fields:
        path, count = (field, None) if isinstance(field, str) else field
        *parents, leaf = path.split('.')
        target = reduce(getattr, parents, msg)
        if count is None:
            setattr(target, leaf, values[k])
            k += 1
        else:
            setattr(target, leaf, list(values[k:k + count]))
            k += count
    return msg


@pytest.mark.parametrize('kind', sorted(OUTPUTS))
@pytest.mark.parametrize('frame', ['road', 'r', 'vehicle_2/road_frame'])
def test_packed_bytes_are_the_message(kind, frame):
    """
    Deserialised by rclpy: the message set field by field, for frame ids of every alignment.

    And by rosbags, whose CDR reader refuses bytes past the content.
    """
    prototype_of, fields = OUTPUTS[kind]
    packed = PackedMessage(prototype_of(frame), fields)
    rng = np.random.default_rng(len(frame))
    msg_type = type(prototype_of(frame))
    for stamp_ns in (0, 1, 999_999_999, 1_797_295_688_311_606_400, 2**31 * 10**9 - 1):
        values = list(rng.normal(scale=1e4, size=packed.value_count))
        values[0] = -0.0 if stamp_ns == 1 else values[0]
        data = packed.pack(stamp_ns, values)
        expected = expected_message(prototype_of, frame, fields, stamp_ns, values)
        assert deserialize_message(data, msg_type) == expected
        # rosbags' strict CDR reader: no bytes past the content but CDR's padding to 4.
        TYPESTORE.deserialize_cdr(data, messages.type_name(msg_type))
        reference = serialize(expected)
        # The same length; the bytes may differ in CDR's alignment padding, which rclpy leaves
        # as it finds it in memory.
        assert len(data) == len(reference)


def test_serialize_cuts_what_rclpy_leaves_past_the_content():
    """A JointState with effort only: rclpy's buffer has 8 bytes more, which rosbags refuses."""
    msg = JointState(name=['a', 'b'], effort=[1.0, -2.0])
    raw, cut = serialize_message(msg), serialize(msg)
    assert len(raw) - len(cut) == 8
    assert deserialize_message(cut, JointState) == msg
    assert list(TYPESTORE.deserialize_cdr(cut, 'sensor_msgs/msg/JointState').effort) == [1, -2]
    full = JointState(name=['a'], position=[1.0], velocity=[2.0], effort=[3.0])
    assert len(serialize(full)) == len(serialize_message(full))


def test_unpacked_fields_keep_the_prototype():
    """Strings and fields not packed (covariances here) are the prototype's."""
    prototype = messages.odometry_prototype('road', 'unsprung_mass')
    prototype.pose.covariance[0] = 0.25
    packed = PackedMessage(prototype, messages.ODOMETRY_FIELDS)
    msg = deserialize_message(packed.pack(5, [1.0] * 13), Odometry)
    assert (msg.header.frame_id, msg.child_frame_id) == ('road', 'unsprung_mass')
    assert msg.pose.covariance[0] == 0.25 and msg.header.stamp.nanosec == 5


def test_wrong_value_count_is_refused():
    packed = PackedMessage(messages.point_prototype('road'), messages.POINT_FIELDS)
    with pytest.raises(ValueError, match='3 values expected, got 2'):
        packed.pack(0, [1.0, 2.0])


def test_a_field_that_is_not_float64_is_refused():
    """A sentinel that cannot be found (not a float64 field) is an error, not a wrong offset."""
    with pytest.raises((ValueError, AssertionError, TypeError)):
        PackedMessage(messages.forces_prototype(), ('header.frame_id',))


def test_serialised_messages_have_their_padding_zeroed_as_an_independent_encoder_writes_it():
    """
    Zero the CDR alignment padding, which rclpy leaves as it finds it in memory.

    The bytes are then rosbags' own encoding of the same message (which pads with zeros):
    the same message always gives the same bytes, and a lockstep run repeats exactly.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    drawing = {'body': [(0.0, 1.0), (1.0, 2.0), (2.0, 3.0)], 'axle': [(0.0, 0.0)] * 4,
               'springs': [[(0.0, 0.0), (1.0, 1.0)]] * 2, 'rod': [(0.0, 0.0), (1.0, 1.0)],
               'road': [(0.0, 0.0)] * 4, 'roll_centre': (0.1, 0.5)}
    diagnostics = DiagnosticArray()
    diagnostics.status = [messages.diagnostic_status('/sim_node: simulation', '/sim_node', 1,
                                                     'running', [('a', 1.5), ('bb', 'x')])]
    for msg in (messages.roll_plane_markers('road', 1.5, drawing), diagnostics,
                messages.imu_prototype('imu_link', 0.1, 0.2),
                messages.odometry_prototype('road', 'sprung_mass'),
                JointState(name=['left', 'right'], position=[0.1, 0.2])):
        name = messages.type_name(type(msg))
        # Dirty the heap the serialiser will take its buffer from.
        for _ in range(20):
            serialize_message(JointState(name=['x' * 97], position=[float('nan')] * 31))
        data = serialize(msg)
        reencoded = TYPESTORE.serialize_cdr(TYPESTORE.deserialize_cdr(data, name), name)
        assert data == bytes(reencoded), name
