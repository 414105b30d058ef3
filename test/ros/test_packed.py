"""ros.packed: a packed template is the message rclpy serialises, as rclpy reads it back."""

from functools import reduce

from nav_msgs.msg import Odometry
import numpy as np
from panhard_ros.ros import messages
from panhard_ros.ros.packed import PackedMessage
import pytest
from rclpy.serialization import deserialize_message, serialize_message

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

    Byte for byte too, but for the CDR alignment padding, which rclpy leaves as it finds it.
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
        reference = serialize_message(expected)
        assert len(data) == len(reference)
        differ = [i for i in range(len(data)) if data[i] != reference[i]]
        # At most the alignment padding before the doubles, zero in a fresh serialisation.
        assert len(differ) <= 7 and all(reference[i] == 0 for i in differ), differ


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
