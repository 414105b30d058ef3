"""
The input messages as the engine takes them: ROS message fields to sample batches, and back.

What a road_profile JointState, a lateral_acceleration AccelStamped or Imu and an actuator's
command JointState hold, field by field, becomes an `engine.acceptance.SampleBatch` here (its
columns named by the fields, so that a rejection names the field and the value); a message
whose form is wrong is marked `malformed` with its detail. Messages are any objects with the
message's attribute names: a ROS message, or what `recording.cdr` decodes; the batches of a
recording's columns come from the arrays directly. No rclpy: the replay reads recordings with
it where no ROS is installed. Also the IMU message's roll-plane reading, and a session's
messages offered (`session_batch`, `offer_message`).
"""

import math
from typing import NamedTuple, Optional, Sequence, Tuple

import numpy as np

from ..engine.acceptance import ACTUATOR_OF_TOPIC, Column, InputRejected, SampleBatch
from ..engine.actuators import COMMAND_LIMITS, COMMAND_TOPICS
from ..engine.clocked import NS_PER_S
from ..engine.imu import compared_reading

# Where an input message's stamp is (the std_msgs/Header of every input type).
STAMP_FIELD = 'header.stamp'

# The values of a sample of each topic, in the order they are checked. Road: elevation (m, up)
# and its rate (m/s) under each tyre; a road sample without rates has zeros there and
# `has_rate` False (the track's slope stands in). Lateral acceleration: a_y (m/s^2, + left).
ROAD_COLUMNS = (
    Column('road_profile.position[left]', 'm', 'input.max_road_elevation_m'),
    Column('road_profile.position[right]', 'm', 'input.max_road_elevation_m'),
    Column('road_profile.velocity[left]', 'm/s', 'input.max_road_rate_m_per_s'),
    Column('road_profile.velocity[right]', 'm/s', 'input.max_road_rate_m_per_s'),
)
# An actuator's command (engine.actuators), a JointState named after it: the field its value is
# in and the unit, by what the command gives.
COMMAND_FIELDS = {'force': ('effort', 'N'), 'length': ('position', 'm'),
                  'moment': ('effort', 'N m')}

# Where a lateral_acceleration message of each accepted type holds a_y (m/s^2, + to the left).
LATERAL_FIELDS = {
    'geometry_msgs/msg/AccelStamped': 'accel.linear.y',
    'sensor_msgs/msg/Imu': 'linear_acceleration.y',
}
# And a longitudinal_acceleration message a_x (m/s^2, + forward: a full vehicle's).
LONGITUDINAL_FIELDS = {
    'geometry_msgs/msg/AccelStamped': 'accel.linear.x',
    'sensor_msgs/msg/Imu': 'linear_acceleration.x',
}
# And a road_speed message the vehicle's speed (m/s, forward, >= 0: a full vehicle's, its road
# under the front wheels).
SPEED_FIELDS = {'geometry_msgs/msg/TwistStamped': 'twist.linear.x'}


class ScalarTopic(NamedTuple):
    """An input of one value: where each message type holds it, its limit, unit and least."""

    fields: dict
    limit: str
    unit: str = 'm/s^2'
    low: Optional[float] = None


SCALAR_TOPICS = {
    'lateral_acceleration': ScalarTopic(LATERAL_FIELDS, 'input.max_lateral_acceleration_m_per_s2'),
    'longitudinal_acceleration': ScalarTopic(LONGITUDINAL_FIELDS,
                                             'input.max_longitudinal_acceleration_m_per_s2'),
    'road_speed': ScalarTopic(SPEED_FIELDS, 'input.max_road_speed_m_per_s', 'm/s', 0.0),
}


def road_columns(wheels: Sequence[str]) -> Tuple[Column]:
    """Return a road sample's columns for a JointState naming `wheels`: elevations, rates."""
    return tuple(Column(f'road_profile.position[{w}]', 'm', 'input.max_road_elevation_m')
                 for w in wheels) + tuple(
        Column(f'road_profile.velocity[{w}]', 'm/s', 'input.max_road_rate_m_per_s')
        for w in wheels)


def lateral_columns(type_name: str, topic: str = 'lateral_acceleration') -> Tuple[Column]:
    """Return the one column of a one-value topic's sample of `type_name` (SCALAR_TOPICS)."""
    spec = SCALAR_TOPICS[topic]
    return (Column(f'{topic}.{spec.fields[type_name]}', spec.unit, spec.limit, spec.low),)


def command_column(actuator: str, kind: str) -> Column:
    """Return the one column of `actuator`'s command that gives `kind` (COMMAND_FIELDS)."""
    field, unit = COMMAND_FIELDS[kind]
    return Column(f'{COMMAND_TOPICS[actuator]}.{field}[{actuator}]', unit,
                  COMMAND_LIMITS[(actuator, kind)])


def lateral_value(msg, type_name: str, topic: str = 'lateral_acceleration') -> float:
    """Return the value of a one-value topic's message of `type_name` (a_y, a_x, speed)."""
    value = msg
    for name in SCALAR_TOPICS[topic].fields[type_name].split('.'):
        value = getattr(value, name)
    return value


def stamp_to_s(stamp) -> float:
    """builtin_interfaces/Time to seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def stamp_to_ns(stamp) -> int:
    """builtin_interfaces/Time to integer nanoseconds (negative before the epoch)."""
    return stamp.sec * NS_PER_S + stamp.nanosec


ROAD_WHEELS = ('left', 'right')   # a roll plane's road, and a full vehicle's front tracks


def road_layout(names: Sequence[str], n_position: int, n_velocity: int, wheels=ROAD_WHEELS):
    """
    Return (index of each of `wheels`..., rates given) of a road_profile JointState's arrays.

    Raise `malformed` unless the names are `wheels` (any order: left and right, or a full
    vehicle's wheels), with one position each and no velocity or one each.
    """
    names, n = list(names), len(wheels)
    if sorted(names) != sorted(wheels):
        expected = ', '.join(f'"{w}"' for w in wheels)
        raise InputRejected(
            'malformed', f'road_profile.name = {names!r}: expected [{expected}] in any order'
                         f'{_road_fix(names, wheels)}')
    if n_position != n:
        raise InputRejected(
            'malformed', f'road_profile.position has {n_position} values: expected {n}')
    if n_velocity not in (0, n):
        raise InputRejected(
            'malformed', f'road_profile.velocity has {n_velocity} values: expected 0 or {n}')
    return (*(names.index(w) for w in wheels), n_velocity == n)


def _road_fix(names, wheels) -> str:
    """Say how to feed a full vehicle the road it takes, when the names suggest the other one."""
    if tuple(wheels) != ROAD_WHEELS:
        return ('. This full vehicle takes the road under every wheel (input.road_speed_m_per_s '
                '= 0). Either publish every wheel (excitation_node: vehicle:=<its file>, or '
                'axles:=[...] with pothole.wheels), or give sim_node input.road_speed_m_per_s > 0 '
                '(the speed) to take the front tracks "left", "right", each axle behind meeting '
                'them its wheelbase later')
    if len(names) > len(ROAD_WHEELS):
        return ('. A full vehicle takes the road under every wheel with input.road_speed_m_per_s'
                ' = 0; with a speed above 0 it takes the front tracks "left", "right"')
    return ''


def road_batch(sec, nanosec, names, position, velocity, wheels=ROAD_WHEELS) -> SampleBatch:
    """Road samples that share one layout: `names` for all, position and velocity (n, k)."""
    sec, nanosec = _ints(sec), _ints(nanosec)
    n, k = len(sec), len(wheels)
    columns = ROAD_COLUMNS if tuple(wheels) == ROAD_WHEELS else road_columns(wheels)
    position, velocity = np.asarray(position, float), np.asarray(velocity, float)
    values = np.zeros((n, 2 * k))
    try:
        *index, rates = road_layout(names, position.shape[1] if position.ndim == 2 else 0,
                                    velocity.shape[1] if velocity.ndim == 2 else 0, wheels)
    except InputRejected as exc:
        values[:] = math.nan
        return SampleBatch('road_profile', columns, sec, nanosec, values,
                           np.zeros(n, bool), dict.fromkeys(range(n), exc.detail),
                           STAMP_FIELD)
    values[:, :k] = position[:, index]
    if rates:
        values[:, k:] = velocity[:, index]
    return SampleBatch('road_profile', columns, sec, nanosec, values,
                       np.full(n, rates), {}, STAMP_FIELD)


def road_batch_from_messages(msgs, wheels=ROAD_WHEELS) -> SampleBatch:
    """Road samples from JointState messages (or objects with their attributes) naming `wheels`."""
    rows, faults, has_rate = [], {}, []
    k = len(wheels)
    columns = ROAD_COLUMNS if tuple(wheels) == ROAD_WHEELS else road_columns(wheels)
    for i, msg in enumerate(msgs):
        try:
            *index, rates = road_layout(msg.name, len(msg.position), len(msg.velocity), wheels)
        except InputRejected as exc:
            faults[i] = exc.detail
            rows.append((math.nan,) * (2 * k))
            has_rate.append(False)
            continue
        p, v = msg.position, msg.velocity
        rows.append(tuple(p[j] for j in index)
                    + (tuple(v[j] for j in index) if rates else (0.0,) * k))
        has_rate.append(rates)
    return SampleBatch('road_profile', columns, *_stamps(msgs),
                       np.array(rows, float).reshape(len(rows), 2 * k), np.array(has_rate, bool),
                       faults, STAMP_FIELD)


def lateral_batch(sec, nanosec, values, type_name: str,
                  topic: str = 'lateral_acceleration') -> SampleBatch:
    """Return a one-value topic's samples of `type_name` (SCALAR_TOPICS) from stamps, values."""
    sec = _ints(sec)
    return SampleBatch(topic, lateral_columns(type_name, topic), sec, _ints(nanosec),
                       np.asarray(values, float).reshape(len(sec), 1),
                       np.zeros(len(sec), bool), {}, STAMP_FIELD)


def lateral_batch_from_messages(msgs, type_name: str,
                                topic: str = 'lateral_acceleration') -> SampleBatch:
    """Return a one-value topic's samples from messages of `type_name` (SCALAR_TOPICS)."""
    sec, nanosec = _stamps(msgs)
    return lateral_batch(sec, nanosec, [lateral_value(m, type_name, topic) for m in msgs],
                         type_name, topic)


def _command_fault(topic: str, names, count: int, field: str, kind: str) -> Optional[str]:
    """Return what is wrong with a command message's form (names, values), or None."""
    actuator = ACTUATOR_OF_TOPIC[topic]
    if list(names) != [actuator]:
        return f'{topic}.name = {list(names)!r}: expected ["{actuator}"]'
    if count != 1:
        return f'{topic}.{field} has {count} values: expected 1 ({kind})'
    return None


def command_batch(topic: str, kind: str, sec, nanosec, names, values) -> SampleBatch:
    """Commands of one layout: `names` for all, `values` (n, k) the kind's field (a replay)."""
    sec, nanosec = _ints(sec), _ints(nanosec)
    values = np.asarray(values, float).reshape(len(sec), -1)
    fault = _command_fault(topic, names, values.shape[1], COMMAND_FIELDS[kind][0], kind)
    column = values[:, :1] if fault is None else np.full((len(sec), 1), math.nan)
    faults = {} if fault is None else dict.fromkeys(range(len(sec)), fault)
    return SampleBatch(topic, (command_column(ACTUATOR_OF_TOPIC[topic], kind),), sec, nanosec,
                       column, np.zeros(len(sec), bool), faults, STAMP_FIELD)


def command_batch_from_messages(topic: str, msgs, kind: str) -> SampleBatch:
    """
    Commands of the actuator of `topic` from JointState messages: its `kind` (COMMAND_FIELDS).

    A message must name exactly the actuator and give one value in the kind's field (malformed
    otherwise).
    """
    field = COMMAND_FIELDS[kind][0]
    values, faults = [], {}
    for i, msg in enumerate(msgs):
        given = getattr(msg, field)
        fault = _command_fault(topic, msg.name, len(given), field, kind)
        if fault is not None:
            faults[i] = fault
        values.append(math.nan if fault is not None else given[0])
    sec, nanosec = _stamps(msgs)
    return SampleBatch(topic, (command_column(ACTUATOR_OF_TOPIC[topic], kind),), sec, nanosec,
                       np.array(values, float).reshape(len(values), 1),
                       np.zeros(len(values), bool), faults, STAMP_FIELD)


def batch_from_messages(topic: str, msgs, type_name: Optional[str] = None,
                        command_kind: Optional[str] = None, wheels=ROAD_WHEELS) -> SampleBatch:
    """
    Return a batch of `topic`'s messages.

    Road_profile (naming `wheels`), lateral or longitudinal_acceleration of `type_name`, or an
    actuator's command topic giving `command_kind` (force, length or moment).
    """
    if topic == 'road_profile':
        return road_batch_from_messages(msgs, wheels)
    if topic in ACTUATOR_OF_TOPIC:
        return command_batch_from_messages(topic, msgs, command_kind)
    return lateral_batch_from_messages(msgs, type_name, topic)


def _ints(values):
    return np.asarray(values, dtype=np.int64).reshape(-1)


def _stamps(msgs):
    return (_ints([m.header.stamp.sec for m in msgs]),
            _ints([m.header.stamp.nanosec for m in msgs]))


# The fields of a sensor_msgs/Imu message that a roll-plane reading holds (roll_plane_reading).
READING_FIELDS = ('angular_velocity.x', 'linear_acceleration.y', 'linear_acceleration.z')
# A full vehicle's: every axis (`engine.imu.compared_reading`).
FULL_VEHICLE_READING_FIELDS = ('angular_velocity.x', 'angular_velocity.y', 'angular_velocity.z',
                               'linear_acceleration.x', 'linear_acceleration.y',
                               'linear_acceleration.z')


def message_reading(msg, full_vehicle=False) -> tuple:
    """Return a sensor_msgs/Imu message's `compared_reading` (any object of its fields)."""
    rate, force = msg.angular_velocity, msg.linear_acceleration
    return compared_reading((rate.x, rate.y, rate.z), (force.x, force.y, force.z), full_vehicle)


def session_batch(session, topic: str, msgs, type_name: Optional[str] = None) -> SampleBatch:
    """Return the batch of `topic`'s messages (lateral: of `type_name`) as `session` reads it."""
    actuator = session.command_topics.get(topic)
    kind = session.actuators.command_kind(actuator) if actuator is not None else None
    return batch_from_messages(topic, msgs, type_name, kind, session.road_wheels)


def offer_message(session, topic: str, msg, type_name: Optional[str], now_s: float):
    """Offer one message of `topic` to `session` at `now_s`; its InputRejected, or None."""
    return session.offer_batch(session_batch(session, topic, [msg], type_name),
                               now_s).rejection(0)
