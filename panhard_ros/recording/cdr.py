"""
Fast decoding of the two input message types from CDR (little endian, as rclpy serialises them).

The replay reads hundreds of thousands of road and lateral-acceleration messages; the generic
decoder of mcap-ros2-support spends most of the replay's time on them. These decoders return plain
objects with the same attribute names (header.stamp.sec/nanosec, name, position, velocity, effort,
accel.linear.x/y/z); any other type goes to the generic decoder. Alignment is relative to the start
of the payload after the 4-byte encapsulation header.
"""

import struct
from types import SimpleNamespace

_U32 = struct.Struct('<I')
_STAMP = struct.Struct('<iI')
_VEC3 = struct.Struct('<3d')


def _align(pos, n):
    return pos + (-pos % n)


def _header(buf, pos):
    sec, nanosec = _STAMP.unpack_from(buf, pos)
    (length,) = _U32.unpack_from(buf, pos + 8)
    frame = bytes(buf[pos + 12:pos + 12 + length - 1]).decode() if length else ''
    header = SimpleNamespace(stamp=SimpleNamespace(sec=sec, nanosec=nanosec), frame_id=frame)
    return header, pos + 12 + length


def _doubles(buf, pos):
    pos = _align(pos, 4)
    (count,) = _U32.unpack_from(buf, pos)
    pos += 4
    if count == 0:
        return [], pos
    pos = _align(pos, 8)
    return list(struct.unpack_from(f'<{count}d', buf, pos)), pos + 8 * count


def decode_joint_state(data: bytes):
    """Decode sensor_msgs/msg/JointState."""
    buf = memoryview(data)[4:]
    header, pos = _header(buf, 0)
    pos = _align(pos, 4)
    (count,) = _U32.unpack_from(buf, pos)
    pos += 4
    names = []
    for _ in range(count):
        pos = _align(pos, 4)
        (length,) = _U32.unpack_from(buf, pos)
        names.append(bytes(buf[pos + 4:pos + 3 + length]).decode())
        pos += 4 + length
    position, pos = _doubles(buf, pos)
    velocity, pos = _doubles(buf, pos)
    effort, _ = _doubles(buf, pos)
    return SimpleNamespace(header=header, name=names, position=position, velocity=velocity,
                           effort=effort)


def decode_accel_stamped(data: bytes):
    """Decode geometry_msgs/msg/AccelStamped."""
    buf = memoryview(data)[4:]
    header, pos = _header(buf, 0)
    pos = _align(pos, 8)
    lx, ly, lz = _VEC3.unpack_from(buf, pos)
    ax, ay, az = _VEC3.unpack_from(buf, pos + 24)
    accel = SimpleNamespace(linear=SimpleNamespace(x=lx, y=ly, z=lz),
                            angular=SimpleNamespace(x=ax, y=ay, z=az))
    return SimpleNamespace(header=header, accel=accel)


FAST_DECODERS = {
    'sensor_msgs/msg/JointState': decode_joint_state,
    'geometry_msgs/msg/AccelStamped': decode_accel_stamped,
}

CDR_LE = b'\x00\x01'   # the encapsulation header of little-endian plain CDR


def decoder(type_name, generic):
    """Return a decoder for `type_name`: the fast one on little-endian CDR, `generic` else."""
    fast = FAST_DECODERS.get(type_name)
    if fast is None:
        return generic

    def decode(data):
        return fast(data) if bytes(data[:2]) == CDR_LE else generic(data)
    return decode
