"""
Conversions between the model's SI/REP 103 numbers and ROS messages (the outputs).

The inputs' checks are the library's (`engine.acceptance`), so the replay needs no message package.
Nothing here imports rclpy: only message types.
"""

import math

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import AccelStamped, Point, PointStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, JointState
from visualization_msgs.msg import Marker, MarkerArray

from .robot_model import JOINT_NAMES
from ..engine.actuators import ACTUATORS
from ..engine.clocked import NS_PER_S, s_to_ns
from ..physics.roll_plane import ANTI_ROLL_MOMENT, FORCE_NAMES, ROD_EXTENSION, ROD_EXTENSION_RATE
from ..physics.roll_plane import ROD_FORCE


def type_name(msg_type) -> str:
    """ROS name of a message class, pkg/msg/Type (as schemas and the graph spell it)."""
    package, kind = msg_type.__module__.split('.')[:2]
    return f'{package}/{kind}/{msg_type.__name__}'


def s_to_stamp(time_s: float, stamp) -> None:
    """Write seconds into a builtin_interfaces/Time (in place), to the nanosecond."""
    ns_to_stamp(s_to_ns(time_s), stamp)


def ns_to_stamp(time_ns: int, stamp) -> None:
    """Write integer nanoseconds into a builtin_interfaces/Time (in place)."""
    stamp.sec, stamp.nanosec = divmod(time_ns, NS_PER_S)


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
# The look-ahead (`analysis.rollover_preview`, `rollover.preview_*`), after them: the largest
# |LTR| predicted over the horizon (signed) and the time to the first wheel's lift (s; inf: none
# within the horizon; NaN both: no look-ahead, it is off or the model is nonlinear).
PREVIEW_NAMES = ('predicted_load_transfer_ratio', 'time_to_lift_s')
LOAD_TRANSFER_FIELDS = (('position', len(LOAD_TRANSFER_NAMES) + len(PREVIEW_NAMES)),)
# The tyre contacts (`tyre_contact`): on the road now (0/1), the lift-offs and landings counted
# and the time off the road summed since the node started (the nonlinear model's located by its
# integrator, the linear model's force sign at the ticks), and whether the vehicle has rolled
# over (0/1: the nonlinear model's, terminal until ~/reset).
TYRE_CONTACT_NAMES = ('left_in_contact', 'right_in_contact', 'left_lift_offs',
                      'right_lift_offs', 'left_landings', 'right_landings', 'left_airborne_s',
                      'right_airborne_s', 'rolled_over')
TYRE_CONTACT_FIELDS = (('position', len(TYRE_CONTACT_NAMES)),)


# `imu`: a strapdown IMU's readings (engine.imu), body axes: angular rate (rad/s), specific force
# (m/s^2); no orientation estimate (REP 145: orientation_covariance[0] = -1).
IMU_FIELDS = (
    'angular_velocity.x', 'angular_velocity.y', 'angular_velocity.z',
    'linear_acceleration.x', 'linear_acceleration.y', 'linear_acceleration.z',
)


def imu_prototype(frame_id: str, rate_variance: float, force_variance: float) -> Imu:
    """Return `imu` in `frame_id`: diagonal covariances of its errors, no orientation."""
    msg = Imu()
    msg.header.frame_id = frame_id
    msg.orientation.w = 1.0
    msg.orientation_covariance[0] = -1.0
    for i in (0, 4, 8):
        msg.angular_velocity_covariance[i] = rate_variance
        msg.linear_acceleration_covariance[i] = force_variance
    return msg


# `actuators`: the actuators' applied values (engine.actuators), named ACTUATORS: position the
# rod's extension (m; 0 for the moment), velocity its rate (m/s), effort the rod's force (N) and
# the anti-roll moment (N m).
ACTUATOR_FIELDS = (('position', len(ACTUATORS)), ('velocity', len(ACTUATORS)),
                   ('effort', len(ACTUATORS)))


def actuators_prototype() -> JointState:
    """Return `actuators`: names engine.actuators.ACTUATORS, their applied values."""
    msg = JointState()
    msg.name = list(ACTUATORS)
    return msg


def actuators_values(u):
    """ACTUATOR_FIELDS from the model inputs now (the applied values, physics.roll_plane)."""
    return (float(u[ROD_EXTENSION]), 0.0, float(u[ROD_EXTENSION_RATE]), 0.0,
            float(u[ROD_FORCE]), float(u[ANTI_ROLL_MOMENT]))


# `suspension`: what ride-height sensors read, named left and right: each spring's compression
# from rest (m, + compressed), in position.
SUSPENSION_NAMES = ('left', 'right')
SUSPENSION_FIELDS = (('position', len(SUSPENSION_NAMES)),)


def suspension_prototype() -> JointState:
    """Return `suspension`: names SUSPENSION_NAMES, spring compressions from rest (m)."""
    msg = JointState()
    msg.name = list(SUSPENSION_NAMES)
    return msg


# `joint_states`: the robot model's moving joints (ros.robot_model), positions in m and rad.
JOINT_STATE_FIELDS = (('position', len(JOINT_NAMES)),)


def joint_states_prototype() -> JointState:
    """Return `joint_states`: names ros.robot_model.JOINT_NAMES, their positions."""
    msg = JointState()
    msg.name = list(JOINT_NAMES)
    return msg


def odometry_prototype(frame_id: str, child_frame_id: str) -> Odometry:
    """Return one body's Odometry in the road frame (covariances unknown: zero)."""
    msg = Odometry()
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    return msg


def odometry_values(y, prefix, x_m=0.0):
    """ODOMETRY_FIELDS of one body (cg at `x_m`): pose in the road frame, twist in body axes."""
    roll = y[f'{prefix}_roll_rad']
    qx, _, _, qw = quaternion_about_x(roll)
    vy, vz = y[f'{prefix}_vy_m_per_s'], y[f'{prefix}_vz_m_per_s']
    c, s = math.cos(roll), math.sin(roll)
    return (x_m, y[f'{prefix}_y_m'], y[f'{prefix}_z_m'], qx, 0.0, 0.0, qw,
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


def point_values(y_m: float, z_m: float, x_m: float = 0.0):
    """POINT_FIELDS of a point in the road frame (the roll plane's at x = 0)."""
    return (float(x_m), float(y_m), float(z_m))


def forces_prototype() -> JointState:
    """Return the `forces` JointState: names FORCE_NAMES, effort in N."""
    msg = JointState()
    msg.name = list(FORCE_NAMES)
    return msg


def forces_values(y):
    """FORCES_FIELDS: the FORCE_NAMES outputs, N."""
    return [float(y[name]) for name in FORCE_NAMES]


def load_transfer_prototype() -> JointState:
    """Return `load_transfer`: LOAD_TRANSFER_NAMES, then PREVIEW_NAMES, values in position."""
    msg = JointState()
    msg.name = list(LOAD_TRANSFER_NAMES + PREVIEW_NAMES)
    return msg


def warning_values(ltr: float, threshold: float, lift_off: bool):
    """LOAD_TRANSFER_NAMES' values: LTR, its warning threshold, the warning, lift-off (0/1)."""
    return (float(ltr), float(threshold), 1.0 if abs(ltr) > threshold else 0.0,
            1.0 if lift_off else 0.0)


def preview_values(preview, axles: int = 1):
    """Return the look-ahead's values: each axle's predicted LTR, the time to lift (NaN: None)."""
    if preview is None:
        return (math.nan,) * (axles + 1)
    return (*preview.predicted_ltr, preview.time_to_lift_s)


def load_transfer_values(ltr: float, threshold: float, lift_off: bool, preview=None):
    """LOAD_TRANSFER_FIELDS: `warning_values`, then the look-ahead's (`preview_values`)."""
    return (*warning_values(ltr, threshold, lift_off), *preview_values(preview))


def tyre_contact_prototype() -> JointState:
    """Return `tyre_contact`: names TYRE_CONTACT_NAMES, their values in position."""
    msg = JointState()
    msg.name = list(TYRE_CONTACT_NAMES)
    return msg


def tyre_contact_values(y, counts):
    """TYRE_CONTACT_FIELDS from the session's outputs and its `contact_counts`."""
    return (float(y['tyre_left_in_contact']), float(y['tyre_right_in_contact']),
            float(counts['lift_offs_left']), float(counts['lift_offs_right']),
            float(counts['landings_left']), float(counts['landings_right']),
            counts['airborne_left_s'], counts['airborne_right_s'],
            1.0 if y['rolled_over'] else 0.0)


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


def roll_plane_markers(frame_id, stamp_s, drawing):
    """
    Build the roll-plane MarkerArray (x = 0) of a `physics.drawing.roll_plane_drawing`.

    Line strips for the bodies, springs, rod and road, a sphere at the roll centre.
    """
    arr = MarkerArray()
    lines = [(drawing['body'], 0, 'sprung_mass', (0.2, 0.4, 0.9, 1.0), 0.03),
             (drawing['axle'], 1, 'unsprung_mass', (0.3, 0.3, 0.3, 1.0), 0.05)]
    lines += [(spring, 2 + i, 'springs', (0.1, 0.7, 0.2, 1.0), 0.04)
              for i, spring in enumerate(drawing['springs'])]
    lines += [(drawing['rod'], 4, 'panhard_rod', (0.9, 0.5, 0.1, 1.0), 0.04),
              (drawing['road'], 5, 'road', (0.5, 0.35, 0.2, 1.0), 0.02)]
    for points, marker_id, ns, rgba, width in lines:
        arr.markers.append(_line(points, marker_id, ns, frame_id, rgba, width, stamp_s))
    rc = Marker()
    s_to_stamp(stamp_s, rc.header.stamp)
    rc.header.frame_id = frame_id
    rc.ns = 'roll_centre'
    rc.id = 6
    rc.type = Marker.SPHERE
    rc.action = Marker.ADD
    rc.pose.position.y, rc.pose.position.z = (float(v) for v in drawing['roll_centre'])
    rc.pose.orientation.w = 1.0
    rc.scale.x = rc.scale.y = rc.scale.z = 0.08
    rc.color.r, rc.color.g, rc.color.b, rc.color.a = 0.9, 0.1, 0.1, 1.0
    arr.markers.append(rc)
    return arr
