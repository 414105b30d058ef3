"""
Conversions between ROS messages and the model's SI/REP 103 numbers, with input checks.

Parsing raises `InputRejected(reason, detail)`; `reason` is one of REJECT_REASONS and is what the
node counts on /diagnostics. Nothing here imports rclpy: only message types.
"""

import math

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import AccelStamped, Point, PointStamped
from nav_msgs.msg import Odometry
import numpy as np
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from ..model.realtime import NS_PER_S, s_to_ns
from ..model.roll_plane import FORCE_NAMES

REJECT_REASONS = ('malformed', 'non_finite', 'out_of_range', 'out_of_order', 'stale', 'future')


class InputRejected(ValueError):
    """An input sample the node does not use; `reason` names the class of fault."""

    def __init__(self, reason: str, detail: str):
        super().__init__(f'{reason}: {detail}')
        self.reason = reason
        self.detail = detail


def type_name(msg_type) -> str:
    """ROS name of a message class, pkg/msg/Type (as schemas and the graph spell it)."""
    package, kind = msg_type.__module__.split('.')[:2]
    return f'{package}/{kind}/{msg_type.__name__}'


def stamp_to_s(stamp) -> float:
    """builtin_interfaces/Time to seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def stamp_to_ns(stamp) -> int:
    """builtin_interfaces/Time to integer nanoseconds (negative before the epoch)."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def parse_stamp(stamp, topic: str) -> float:
    """Return an input's header stamp in seconds; `malformed` if nanosec is not below 1e9."""
    if not 0 <= stamp.nanosec < NS_PER_S:
        raise InputRejected(
            'malformed',
            f'{topic}.header.stamp.nanosec = {stamp.nanosec}: must be below {NS_PER_S}')
    return stamp_to_s(stamp)


def s_to_stamp(time_s: float, stamp) -> None:
    """Write seconds into a builtin_interfaces/Time (in place), to the nanosecond."""
    stamp.sec, stamp.nanosec = divmod(s_to_ns(time_s), NS_PER_S)


def parse_road_profile(msg: JointState, max_elevation_m: float, max_rate_m_per_s: float):
    """[left, right, left_rate, right_rate, has_rate] from a road_profile JointState."""
    names = list(msg.name)
    if sorted(names) != ['left', 'right']:
        raise InputRejected(
            'malformed', f'road_profile.name = {names!r}: expected ["left", "right"] in any order'
        )
    if len(msg.position) != 2:
        raise InputRejected(
            'malformed', f'road_profile.position has {len(msg.position)} values: expected 2'
        )
    if len(msg.velocity) not in (0, 2):
        raise InputRejected(
            'malformed', f'road_profile.velocity has {len(msg.velocity)} values: expected 0 or 2'
        )
    il, ir = names.index('left'), names.index('right')
    pos = (float(msg.position[il]), float(msg.position[ir]))
    vel = (float(msg.velocity[il]), float(msg.velocity[ir])) if len(msg.velocity) else (0.0, 0.0)
    for field, values in (('position', pos), ('velocity', vel)):
        for side, v in zip(('left', 'right'), values):
            if not math.isfinite(v):
                raise InputRejected('non_finite', f'road_profile.{field}[{side}] = {v!r}')
    limits = (('position', pos, 'm', 'input.max_road_elevation_m', max_elevation_m),
              ('velocity', vel, 'm/s', 'input.max_road_rate_m_per_s', max_rate_m_per_s))
    for field, values, unit, parameter, limit in limits:
        for side, v in zip(('left', 'right'), values):
            if abs(v) > limit:
                raise InputRejected(
                    'out_of_range',
                    f'road_profile.{field}[{side}] = {v!r} {unit}: |value| > '
                    f'{parameter} = {limit}')
    return [pos[0], pos[1], vel[0], vel[1], 1.0 if len(msg.velocity) else 0.0]


def parse_lateral_acceleration(value: float, field: str, max_m_per_s2: float) -> float:
    """Check one lateral-acceleration value (m/s^2, + to the left)."""
    value = float(value)
    if not math.isfinite(value):
        raise InputRejected('non_finite', f'{field} = {value!r}')
    if abs(value) > max_m_per_s2:
        raise InputRejected(
            'out_of_range',
            f'{field} = {value!r} m/s^2: |value| > '
            f'input.max_lateral_acceleration_m_per_s2 = {max_m_per_s2}',
        )
    return value


def check_stamp(time_s: float, last_s, now_s: float, max_age_s: float, topic: str) -> None:
    """Reject a stamp more than max_age_s off the clock, or before the latest accepted one."""
    if time_s < now_s - max_age_s:
        raise InputRejected(
            'stale',
            f'{topic} stamp {time_s:.6f} s is {now_s - time_s:.3f} s old: > '
            f'input.max_age_s = {max_age_s}',
        )
    if time_s > now_s + max_age_s:
        raise InputRejected(
            'future',
            f'{topic} stamp {time_s:.6f} s is {time_s - now_s:.3f} s ahead of the clock: > '
            f'input.max_age_s = {max_age_s}',
        )
    if last_s is not None and time_s < last_s:
        raise InputRejected(
            'out_of_order',
            f'{topic} stamp {time_s:.6f} s precedes the latest accepted {last_s:.6f} s',
        )


def quaternion_about_x(angle_rad: float):
    """(x, y, z, w) of a rotation about +x."""
    return math.sin(0.5 * angle_rad), 0.0, 0.0, math.cos(0.5 * angle_rad)


# The per-tick outputs as a prototype (strings and array lengths, set once) and the values of its
# varying fields (`ros.packed.PackedMessage` packs them into the prototype's serialised bytes).
ODOMETRY_FIELDS = (
    'pose.pose.position.x', 'pose.pose.position.y', 'pose.pose.position.z',
    'pose.pose.orientation.x', 'pose.pose.orientation.y', 'pose.pose.orientation.z',
    'pose.pose.orientation.w',
    'twist.twist.linear.x', 'twist.twist.linear.y', 'twist.twist.linear.z',
    'twist.twist.angular.x', 'twist.twist.angular.y', 'twist.twist.angular.z',
)
ACCELERATION_FIELDS = (
    'accel.linear.x', 'accel.linear.y', 'accel.linear.z',
    'accel.angular.x', 'accel.angular.y', 'accel.angular.z',
)
POINT_FIELDS = ('point.x', 'point.y', 'point.z')
FORCES_FIELDS = (('effort', len(FORCE_NAMES)),)
LOAD_TRANSFER_NAMES = ('load_transfer_ratio', 'warning_threshold', 'rollover_warning',
                       'tyre_lift_off')
LOAD_TRANSFER_FIELDS = (('position', len(LOAD_TRANSFER_NAMES)),)


def odometry_prototype(frame_id: str, child_frame_id: str) -> Odometry:
    """Return one body's Odometry in the road frame (covariances unknown: zero)."""
    msg = Odometry()
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    return msg


def odometry_values(y, prefix):
    """ODOMETRY_FIELDS of one body: pose in the road frame, twist in the body frame."""
    roll = y[f'{prefix}_roll_rad']
    qx, _, _, qw = quaternion_about_x(roll)
    vy, vz = y[f'{prefix}_vy_m_per_s'], y[f'{prefix}_vz_m_per_s']
    c, s = math.cos(roll), math.sin(roll)
    return (0.0, y[f'{prefix}_y_m'], y[f'{prefix}_z_m'], qx, 0.0, 0.0, qw,
            0.0, c * vy + s * vz, -s * vy + c * vz, y[f'{prefix}_vroll_rate_rad_per_s'], 0.0, 0.0)


def acceleration_prototype(frame_id: str) -> AccelStamped:
    """Return a body cg's AccelStamped in the road frame's axes."""
    msg = AccelStamped()
    msg.header.frame_id = frame_id
    return msg


def acceleration_values(y, prefix):
    """ACCELERATION_FIELDS: inertial acceleration of a body's cg and its roll acceleration."""
    return (0.0, y[f'{prefix}_ay_m_per_s2'], y[f'{prefix}_az_m_per_s2'],
            y[f'{prefix}_aroll_rad_per_s2'], 0.0, 0.0)


def point_prototype(frame_id: str) -> PointStamped:
    """Return a PointStamped in the road frame."""
    msg = PointStamped()
    msg.header.frame_id = frame_id
    return msg


def point_values(y_m: float, z_m: float):
    """POINT_FIELDS of a point in the road's y-z plane."""
    return (0.0, float(y_m), float(z_m))


def forces_prototype() -> JointState:
    """Return the `forces` JointState: names FORCE_NAMES, effort in N."""
    msg = JointState()
    msg.name = list(FORCE_NAMES)
    return msg


def forces_values(y):
    """FORCES_FIELDS: the FORCE_NAMES outputs, N."""
    return [float(y[name]) for name in FORCE_NAMES]


def load_transfer_prototype() -> JointState:
    """Return `load_transfer`: position = [LTR, threshold, warning 0/1, tyre lift-off 0/1]."""
    msg = JointState()
    msg.name = list(LOAD_TRANSFER_NAMES)
    return msg


def load_transfer_values(ltr: float, threshold: float, lift_off: bool):
    """LOAD_TRANSFER_FIELDS: LTR, its warning threshold, the warning and tyre lift-off (0/1)."""
    return (float(ltr), float(threshold), 1.0 if abs(ltr) > threshold else 0.0,
            1.0 if lift_off else 0.0)


def diagnostic_status(name, hardware_id, level, message, values):
    """Build a DiagnosticStatus with key/values formatted as strings."""
    status = DiagnosticStatus()
    status.name = name
    status.hardware_id = hardware_id
    status.level = level
    status.message = message
    status.values = [
        KeyValue(key=k, value=(f'{v:.6g}' if isinstance(v, float) else str(v))) for k, v in values
    ]
    return status


def _line(points, marker_id, ns, frame_id, rgba, width, stamp_s):
    m = Marker()
    s_to_stamp(stamp_s, m.header.stamp)
    m.header.frame_id = frame_id
    m.ns = ns
    m.id = marker_id
    m.type = Marker.LINE_STRIP
    m.action = Marker.ADD
    m.pose.orientation.w = 1.0
    m.scale.x = width
    m.color.r, m.color.g, m.color.b, m.color.a = rgba
    m.points = [Point(x=0.0, y=float(p[0]), z=float(p[1])) for p in points]
    return m


def roll_plane_markers(frame_id, stamp_s, body, axle, springs, rod, roll_centre, road):
    """
    Build the roll-plane MarkerArray (x = 0): bodies, springs, rod, roll centre, road.

    Each argument is a list of (y, z) points in the road frame (roll_centre one point).
    """
    arr = MarkerArray()
    arr.markers.append(
        _line(body, 0, 'sprung_mass', frame_id, (0.2, 0.4, 0.9, 1.0), 0.03, stamp_s)
    )
    arr.markers.append(
        _line(axle, 1, 'unsprung_mass', frame_id, (0.3, 0.3, 0.3, 1.0), 0.05, stamp_s)
    )
    for i, spring in enumerate(springs):
        arr.markers.append(
            _line(spring, 2 + i, 'springs', frame_id, (0.1, 0.7, 0.2, 1.0), 0.04, stamp_s)
        )
    arr.markers.append(_line(rod, 4, 'panhard_rod', frame_id, (0.9, 0.5, 0.1, 1.0), 0.04, stamp_s))
    arr.markers.append(_line(road, 5, 'road', frame_id, (0.5, 0.35, 0.2, 1.0), 0.02, stamp_s))
    rc = Marker()
    s_to_stamp(stamp_s, rc.header.stamp)
    rc.header.frame_id = frame_id
    rc.ns = 'roll_centre'
    rc.id = 6
    rc.type = Marker.SPHERE
    rc.action = Marker.ADD
    rc.pose.position.y, rc.pose.position.z = float(roll_centre[0]), float(roll_centre[1])
    rc.pose.orientation.w = 1.0
    rc.scale.x = rc.scale.y = rc.scale.z = 0.08
    rc.color.r, rc.color.g, rc.color.b, rc.color.a = 0.9, 0.1, 0.1, 1.0
    arr.markers.append(rc)
    return arr


def body_outline(centre_y, centre_z, roll, half_width, below, above):
    """Return a rolled rectangle about (centre_y, centre_z) as closed (y, z) points."""
    c, s = np.cos(roll), np.sin(roll)
    corners = [
        (-half_width, -below),
        (half_width, -below),
        (half_width, above),
        (-half_width, above),
        (-half_width, -below),
    ]
    return [(centre_y + c * dy - s * dz, centre_z + s * dy + c * dz) for dy, dz in corners]
