"""
Fast decoding of the messages the replay reads, from CDR (little endian, as rclpy serialises them).

The replay reads millions of road and lateral-acceleration messages. One at a time, the decoders
here return plain objects with the message's attribute names (header.stamp.sec/nanosec, name,
position, velocity, effort; accel.linear.x/y/z; pose.pose.position/orientation; an IMU's
vectors and covariances), three times
faster than the generic decoder of mcap-ros2-support. Many at a time, `decode_block` decodes a
chunk's messages of one type with numpy: messages of the same length whose bytes outside the
numbers (strings, sequence lengths) equal those of the first one share its layout, and their
numbers are read as columns. Any other type or encoding goes to the generic decoder. Alignment
is relative to the start of the payload after the 4-byte encapsulation header.
"""

import struct
from types import SimpleNamespace
from typing import Dict, List, NamedTuple, Tuple

import numpy as np

from .reader import rows_of

_U32 = struct.Struct('<I')
_STAMP = struct.Struct('<iI')
_ENCAPSULATION = 4
CDR_LE = b'\x00\x01'   # the encapsulation header of little-endian plain CDR


def _align(pos, n):
    return pos + (-pos % n)


def _header(buf, pos):
    sec, nanosec = _STAMP.unpack_from(buf, pos)
    (length,) = _U32.unpack_from(buf, pos + 8)
    frame = bytes(buf[pos + 12:pos + 12 + length - 1]).decode() if length else ''
    header = SimpleNamespace(stamp=SimpleNamespace(sec=sec, nanosec=nanosec), frame_id=frame)
    return header, pos + 12 + length


def _string(buf, pos):
    pos = _align(pos, 4)
    (length,) = _U32.unpack_from(buf, pos)
    return bytes(buf[pos + 4:pos + 3 + length]).decode() if length else '', pos + 4 + length


def _doubles(buf, pos):
    """Return (start, count) of a float64 sequence at `pos`, and the position after it."""
    pos = _align(pos, 4)
    (count,) = _U32.unpack_from(buf, pos)
    pos += 4
    if count == 0:
        return (pos, 0), pos
    pos = _align(pos, 8)
    return (pos, count), pos + 8 * count


def _values(buf, run):
    start, count = run
    return list(struct.unpack_from(f'<{count}d', buf, start)) if count else []


# A layout: the message as an object, and the runs of float64 values in it (name -> (start,
# count), in bytes from the start of the payload after the encapsulation header).
Runs = Dict[str, Tuple[int, int]]


def _joint_state(buf) -> Tuple[SimpleNamespace, Runs]:
    header, pos = _header(buf, 0)
    pos = _align(pos, 4)
    (count,) = _U32.unpack_from(buf, pos)
    pos += 4
    names = []
    for _ in range(count):
        name, pos = _string(buf, pos)
        names.append(name)
    runs = {}
    for key in ('position', 'velocity', 'effort'):
        runs[key], pos = _doubles(buf, pos)
    msg = SimpleNamespace(header=header, name=names,
                          **{key: _values(buf, run) for key, run in runs.items()})
    return msg, runs


def _vector3(values):
    return SimpleNamespace(x=values[0], y=values[1], z=values[2])


def _accel_stamped(buf) -> Tuple[SimpleNamespace, Runs]:
    header, pos = _header(buf, 0)
    runs = {'accel': (_align(pos, 8), 6)}
    v = _values(buf, runs['accel'])
    accel = SimpleNamespace(linear=_vector3(v[:3]), angular=_vector3(v[3:]))
    return SimpleNamespace(header=header, accel=accel), runs


def _odometry(buf) -> Tuple[SimpleNamespace, Runs]:
    header, pos = _header(buf, 0)
    child, pos = _string(buf, pos)
    start = _align(pos, 8)
    # pose (position, orientation, 36 covariances), twist (linear, angular, 36 covariances)
    runs = {'pose': (start, 7), 'pose_covariance': (start + 56, 36),
            'twist': (start + 344, 6), 'twist_covariance': (start + 392, 36)}
    v = _values(buf, runs['pose'])
    t = _values(buf, runs['twist'])
    pose = SimpleNamespace(
        pose=SimpleNamespace(position=_vector3(v[:3]),
                             orientation=SimpleNamespace(x=v[3], y=v[4], z=v[5], w=v[6])),
        covariance=_values(buf, runs['pose_covariance']))
    twist = SimpleNamespace(twist=SimpleNamespace(linear=_vector3(t[:3]), angular=_vector3(t[3:])),
                            covariance=_values(buf, runs['twist_covariance']))
    return SimpleNamespace(header=header, child_frame_id=child, pose=pose, twist=twist), runs


def _imu(buf) -> Tuple[SimpleNamespace, Runs]:
    header, pos = _header(buf, 0)
    start = _align(pos, 8)
    # orientation (4) and its covariance (9), angular velocity (3) and its covariance (9),
    # linear acceleration (3) and its covariance (9)
    runs = {'orientation': (start, 4), 'orientation_covariance': (start + 32, 9),
            'angular_velocity': (start + 104, 3), 'angular_velocity_covariance': (start + 128, 9),
            'linear_acceleration': (start + 200, 3),
            'linear_acceleration_covariance': (start + 224, 9)}
    v = {key: _values(buf, run) for key, run in runs.items()}
    q = v['orientation']
    msg = SimpleNamespace(
        header=header, orientation=SimpleNamespace(x=q[0], y=q[1], z=q[2], w=q[3]),
        orientation_covariance=v['orientation_covariance'],
        angular_velocity=_vector3(v['angular_velocity']),
        angular_velocity_covariance=v['angular_velocity_covariance'],
        linear_acceleration=_vector3(v['linear_acceleration']),
        linear_acceleration_covariance=v['linear_acceleration_covariance'])
    return msg, runs


def _named(prefix, names):
    return tuple(f'{prefix}.{name}' for name in names)


_XYZ = ('x', 'y', 'z')
# The fields of the float64 runs of fixed size, in order (dotted paths in the message).
RUN_FIELDS = {
    'geometry_msgs/msg/AccelStamped': {
        'accel': _named('accel.linear', _XYZ) + _named('accel.angular', _XYZ)},
    'nav_msgs/msg/Odometry': {
        'pose': _named('pose.pose.position', _XYZ) + _named('pose.pose.orientation', 'xyzw'),
        'twist': _named('twist.twist.linear', _XYZ) + _named('twist.twist.angular', _XYZ)},
    'sensor_msgs/msg/Imu': {
        'orientation': _named('orientation', 'xyzw'),
        'angular_velocity': _named('angular_velocity', _XYZ),
        'linear_acceleration': _named('linear_acceleration', _XYZ)},
}

LAYOUTS = {
    'sensor_msgs/msg/JointState': _joint_state,
    'geometry_msgs/msg/AccelStamped': _accel_stamped,
    'nav_msgs/msg/Odometry': _odometry,
    'sensor_msgs/msg/Imu': _imu,
}


def _fast(layout):
    def decode(data: bytes):
        return layout(memoryview(data)[_ENCAPSULATION:])[0]
    return decode


decode_joint_state = _fast(_joint_state)
decode_accel_stamped = _fast(_accel_stamped)
decode_odometry = _fast(_odometry)
decode_imu = _fast(_imu)


def decoder(type_name, generic):
    """Return a decoder for `type_name`: the fast one on little-endian CDR, `generic` else."""
    layout = LAYOUTS.get(type_name)
    if layout is None:
        return generic
    fast = _fast(layout)

    def decode(data):
        return fast(data) if bytes(data[:2]) == CDR_LE else generic(data)
    return decode


class Columns(NamedTuple):
    """
    Messages of one layout, decoded as columns.

    `rows` are their indices in the block; `template` is the first one as an object (its
    strings, names and sequence lengths are everyone's); then their stamps (sec, nanosec) and
    their float64 runs (name -> (n, count) array).
    """

    type_name: str
    rows: np.ndarray
    template: SimpleNamespace
    sec: np.ndarray
    nanosec: np.ndarray
    runs: Dict[str, np.ndarray]

    def field(self, path: str) -> np.ndarray:
        """Return the column of a float64 field by its dotted path (see RUN_FIELDS)."""
        for run, names in RUN_FIELDS[self.type_name].items():
            if path in names:
                return self.runs[run][:, names.index(path)]
        raise KeyError(f'{self.type_name} has no column {path}')


class DecodedBlock(NamedTuple):
    """The messages of a block decoded: column groups, and the rest one by one (row, object)."""

    groups: List[Columns]
    singles: List[Tuple[int, object]]


MIN_GROUP = 8      # a layout shared by fewer messages than this is decoded one by one
SMALL_GROUPS = 8   # after this many such layouts, the rest of their length is too


def decode_block(block, rows: np.ndarray, type_name: str, generic) -> DecodedBlock:
    """Decode the messages `rows` (ascending indices) of a `reader.MessageBlock`, of one type."""
    layout = LAYOUTS.get(type_name)
    groups, singles = [], []
    if layout is None:
        return DecodedBlock([], [(int(i), generic(block.payload(i))) for i in rows])
    one = decoder(type_name, generic)
    view = np.frombuffer(block.data, np.uint8)
    lengths = block.length[rows]
    for length in np.unique(lengths):
        pending = rows[lengths == length]
        small = 0
        while len(pending):
            first = int(pending[0])
            payload = block.payload(first)
            if length < 12 or payload[:2] != CDR_LE:
                singles.append((first, generic(payload)))
                pending = pending[1:]
                continue
            template, runs = layout(memoryview(payload)[_ENCAPSULATION:])
            matrix = rows_of(view, block.start[pending], int(length))
            numbers = np.zeros(int(length), bool)
            numbers[_ENCAPSULATION:_ENCAPSULATION + 8] = True   # the stamp
            for start, count in runs.values():
                numbers[_ENCAPSULATION + start:_ENCAPSULATION + start + 8 * count] = True
            form = np.flatnonzero(~numbers)
            same = (matrix[:, form] == matrix[0, form]).all(axis=1)
            if np.count_nonzero(same) < MIN_GROUP:
                # Too few to be worth columns: one by one (and all the rest of this length
                # after SMALL_GROUPS such layouts, so that many layouts cost no more than that).
                small += 1
                rest = pending if small >= SMALL_GROUPS else pending[same]
                singles.extend((int(i), one(block.payload(i))) for i in rest)
                pending = pending[~same] if small < SMALL_GROUPS else pending[:0]
                continue
            matrix = matrix[same]

            def column(start, dtype, count=1):
                start += _ENCAPSULATION
                size = np.dtype(dtype).itemsize * count
                return np.ascontiguousarray(matrix[:, start:start + size]).view(dtype)

            groups.append(Columns(
                type_name, pending[same], template, column(0, '<i4')[:, 0].astype(np.int64),
                column(4, '<u4')[:, 0].astype(np.int64),
                {name: column(start, '<f8', count) for name, (start, count) in runs.items()}))
            pending = pending[~same]
    singles.sort(key=lambda single: single[0])
    return DecodedBlock(groups, singles)
