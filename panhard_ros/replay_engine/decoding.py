"""
A recording's messages decoded for the replay: inputs as sample batches, ticks, IMU samples.

The reader gives a chunk's messages as one block (`recording.reader.MessageBlock`); the channels
play roles (road_profile, lateral_acceleration, an actuator's command topic, odometry, imu) by
their topic, and each block's messages of a role come out as one `SampleBatch` (inputs) or as
arrays (the recorded sprung odometry as `Ticks`, the recorded IMU), columns decoded at once
(`recording.cdr.decode_block`). What the recording's first parameters record says (the node's
parameters and topics) is read here too.
"""

from typing import NamedTuple

from mcap.records import Channel, Schema
import numpy as np
import yaml

from ..engine.acceptance import ACTUATOR_OF_TOPIC, SampleBatch
from ..engine.clocked import NS_PER_S
from ..recording import metadata as keys
from ..recording.cdr import decode_block
from ..ros.message_batches import (
    batch_from_messages,
    command_batch,
    COMMAND_FIELDS,
    FULL_VEHICLE_READING_FIELDS,
    lateral_batch,
    message_reading,
    READING_FIELDS,
    road_batch,
    ROAD_WHEELS,
    SCALAR_TOPICS,
    stamp_to_ns,
)

DEFAULT_TOPICS = {'road_profile': '/road_profile', 'lateral_acceleration': '/lateral_acceleration',
                  'longitudinal_acceleration': '/longitudinal_acceleration',
                  'road_speed': '/road_speed'}


def recorded_parameters(report) -> dict:
    """All recorded node parameters (name -> value) from the first parameters record, or {}."""
    records = report.metadata.get(keys.PARAMETERS_RECORD)
    return yaml.safe_load(records[0][keys.PARAMETERS_YAML]) if records else {}


def recorded_topics(first_record) -> dict:
    """
    Return the recording node's topics (sim_node's key -> resolved name) from its first record.

    A recording that lists them gives them as the node resolved them (namespace and remaps); an
    older one gives its node's name: its outputs are taken in that namespace, its inputs at the
    root.
    """
    if keys.TOPICS_YAML in first_record:
        return yaml.safe_load(first_record[keys.TOPICS_YAML])
    namespace = first_record.get(keys.NODE, '').rpartition('/')[0]
    return {'sprung_odom': f'{namespace}/sprung/odometry', 'imu': f'{namespace}/imu'}


def resolve_topics(topics, road=None, lateral=None, odometry=None, imu=None) -> dict:
    """
    Return the replay's topics by role: as given, else the recording's, else the defaults.

    `topics` are the recording's (`recorded_topics`).
    Roles: road_profile, lateral_acceleration, longitudinal_acceleration and road_speed (a full
    vehicle's), odometry, imu. The IMU defaults to `imu` beside the odometry (its namespace).
    """
    odometry = odometry or topics.get('sprung_odom', '/sprung/odometry')
    if not imu:
        namespace, sprung, _ = odometry.rpartition('/sprung/')
        imu = topics.get('imu', f'{namespace if sprung else ""}/imu')
    return {'road_profile': road or topics.get('road_profile', DEFAULT_TOPICS['road_profile']),
            'lateral_acceleration': lateral or topics.get('lateral_acceleration',
                                                          DEFAULT_TOPICS['lateral_acceleration']),
            **{topic: topics.get(topic, DEFAULT_TOPICS[topic])
               for topic in ('longitudinal_acceleration', 'road_speed')},
            'odometry': odometry, 'imu': imu}


class Ticks(NamedTuple):
    """The recorded sprung odometry of a block: rows, log times (ns), stamps (ns), states."""

    rows: np.ndarray
    log_ns: np.ndarray
    stamp_ns: np.ndarray
    states: np.ndarray   # (n, 3): y (m), z (m), roll (rad); a full vehicle's pitch (rad) too


class RecordingDecoder:
    """
    A recording's message blocks decoded for the replay, one block at a time.

    The inputs come as a SampleBatch each (with their rows and log times), the recorded sprung
    odometry as Ticks. A road sample names `road_wheels` (the session's); a `full_vehicle`'s
    odometry gives the pitch too and its IMU every axis.
    """

    def __init__(self, roles, factory, command_kinds, road_wheels=ROAD_WHEELS,
                 full_vehicle=False):
        self.roles, self.factory, self.command_kinds = roles, factory, command_kinds
        self.road_wheels, self.full_vehicle = tuple(road_wheels), full_vehicle
        self.states = len(ODOMETRY_FIELDS) if full_vehicle else 3
        self.readings = len(FULL_VEHICLE_READING_FIELDS if full_vehicle else READING_FIELDS)
        self.schemas, self.channels = {}, {}
        self.topics = {}
        self.topics_seen = set()

    def add_record(self, record):
        """Take a Schema or Channel record."""
        if isinstance(record, Schema):
            self.schemas[record.id] = record
        elif isinstance(record, Channel):
            self.topics[record.id] = record.topic
            schema = self.schemas.get(record.schema_id)
            role = self.roles.get(record.topic)
            if role is not None and schema is not None and record.message_encoding == 'cdr':
                self.channels[record.id] = (role, schema.name,
                                            self.factory.decoder_for('cdr', schema))

    def has_role(self, role) -> bool:
        """Return whether a channel of the recording so far plays `role`."""
        return any(r == role for r, _, _ in self.channels.values())

    def decode(self, block):
        """
        Return ({topic: (rows, log_ns, SampleBatch)}, Ticks, IMU) of a MessageBlock.

        IMU: the recorded `imu` samples' stamps (ns) and (rate x, specific force y, z) rows.
        """
        ids = np.unique(block.channel)
        self.topics_seen.update(self.topics.get(int(c), '?') for c in ids)
        inputs, ticks = {}, Ticks(np.empty(0, np.int64), np.empty(0, np.int64),
                                  np.empty(0, np.int64), np.empty((0, self.states)))
        imu = (np.empty(0, np.int64), np.empty((0, self.readings)))
        by_role = {}
        for channel in ids:
            if int(channel) in self.channels:
                role, type_name, generic = self.channels[int(channel)]
                by_role.setdefault(role, []).append((type_name, generic, channel))
        for role, channels in by_role.items():
            rows = np.flatnonzero(np.isin(block.channel, [c for _, _, c in channels]))
            parts = []
            for type_name, generic, channel in channels:
                mine = np.flatnonzero(block.channel[rows] == channel)
                decoded = decode_block(block, rows[mine], type_name, generic)
                parts.extend(_parts(role, type_name, decoded, rows,
                                    self.command_kinds.get(role), self.road_wheels,
                                    self.full_vehicle))
            if role in ('odometry', 'imu'):
                order = np.argsort(np.concatenate([p[0] for p in parts]), kind='stable')
                stamp_ns = np.concatenate([p[1] for p in parts])[order]
                states = np.concatenate([p[2] for p in parts])[order]
                if role == 'imu':
                    imu = (stamp_ns, states)
                else:
                    ticks = Ticks(rows, block.log_time_ns[rows], stamp_ns, states)
            else:
                inputs[role] = (rows, block.log_time_ns[rows], SampleBatch.merge(parts))
        return inputs, ticks, imu


# The fields of the recorded sprung odometry the replay compares with (of pose.pose).
ODOMETRY_FIELDS = ('position.y', 'position.z', 'orientation.x', 'orientation.w',
                   'orientation.y')


def _pose_field(msg, name):
    part, axis = name.split('.')
    return getattr(getattr(msg.pose.pose, part), axis)


def _recorded_states(y, z, qx, qw, qy=None):
    """
    Return recorded (y, z, roll[, pitch]) rows from the odometry's position and quaternion.

    The roll plane's rotation about x; a full vehicle's Ry(pitch) Rx(roll), whose quaternion
    (cos(p/2) sin(r/2), sin(p/2) cos(r/2), ., cos(p/2) cos(r/2)) gives both as half-angles.
    """
    states = [y, z, 2 * np.arctan2(qx, qw)]
    if qy is not None:
        states.append(2 * np.arctan2(qy, qw))
    return np.column_stack(states)


def _parts(role, type_name, decoded, rows, command_kind=None, road_wheels=ROAD_WHEELS,
           full_vehicle=False):
    """
    Pieces of a role's batch: (positions among `rows`, SampleBatch or stamps and states).

    An actuator's command topic gives commands of `command_kind`; a road sample names
    `road_wheels`; a `full_vehicle`'s odometry and IMU give every angle and axis.
    """
    pose_fields = ODOMETRY_FIELDS if full_vehicle else ODOMETRY_FIELDS[:4]
    reading_fields = FULL_VEHICLE_READING_FIELDS if full_vehicle else READING_FIELDS
    parts = []
    for group in decoded.groups:
        where = np.searchsorted(rows, group.rows)
        if role == 'road_profile':
            batch = road_batch(group.sec, group.nanosec, group.template.name,
                               group.runs['position'], group.runs['velocity'], road_wheels)
        elif role in ACTUATOR_OF_TOPIC:
            field = COMMAND_FIELDS[command_kind][0]
            batch = command_batch(role, command_kind, group.sec, group.nanosec,
                                  group.template.name, group.runs[field])
        elif role in SCALAR_TOPICS and type_name in SCALAR_TOPICS[role].fields:
            batch = lateral_batch(group.sec, group.nanosec,
                                  group.field(SCALAR_TOPICS[role].fields[type_name]),
                                  type_name, role)
        elif role == 'imu':
            parts.append((where, group.sec * NS_PER_S + group.nanosec, np.column_stack(
                [group.field(name) for name in reading_fields])))
            continue
        else:
            parts.append((where, group.sec * NS_PER_S + group.nanosec, _recorded_states(
                *(group.field(f'pose.pose.{name}') for name in pose_fields))))
            continue
        parts.append((where, batch))
    if decoded.singles:
        where = np.searchsorted(rows, [row for row, _ in decoded.singles])
        msgs = [msg for _, msg in decoded.singles]
        if role == 'imu':
            stamp_ns = np.array([stamp_to_ns(m.header.stamp) for m in msgs], np.int64)
            readings = np.array([message_reading(m, full_vehicle) for m in msgs]).reshape(
                -1, len(reading_fields))
            parts.append((where, stamp_ns, readings))
        elif role == 'odometry':
            stamp_ns = np.array([stamp_to_ns(m.header.stamp) for m in msgs], np.int64)
            fields = np.array([[_pose_field(m, name) for name in pose_fields] for m in msgs])
            parts.append((where, stamp_ns, _recorded_states(*fields.T)))
        else:
            parts.append((where, batch_from_messages(role, msgs, type_name, command_kind,
                                                     road_wheels)))
    return parts
