"""
Acceptance of input samples: the checks, in their order, and the reasons a sample is refused.

ROS-free and vectorised: samples of one topic come as a `SampleBatch` (stamps and values as
arrays, one row per sample), built from messages (objects with the message's attribute names: a
ROS message, or what `recording.cdr` decodes) or straight from decoded arrays. `check_batch` is the
one rule sim_node and panhard-replay both apply, a batch of one sample or a chunk of thousands.
`InputRejected.reason` is one of REJECT_REASONS, what /diagnostics counts.
"""

from dataclasses import dataclass
from functools import lru_cache
import math
from typing import Dict, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from .actuators import ACTUATOR_PARAMETERS, COMMAND_LIMITS, COMMAND_TOPICS
from .clocked import NS_PER_S
from ..physics.parameters import ParameterSpec as P
from ..physics.parameters import STANDARD_GRAVITY_M_PER_S2

REJECT_REASONS = ('malformed', 'non_finite', 'out_of_range', 'out_of_order', 'stale', 'future')
_CODE = {reason: code for code, reason in enumerate(REJECT_REASONS)}
# The order of the checks: a sample is counted under the first it fails.
REJECT_ORDER = ('malformed', 'non_finite', 'out_of_range', 'stale', 'future', 'out_of_order')
ACCEPTED = -1   # the reason code of an accepted sample


class InputRejected(ValueError):
    """An input sample the simulation does not use; `reason` names the class of fault."""

    def __init__(self, reason: str, detail: str):
        super().__init__(f'{reason}: {detail}')
        self.reason = reason
        self.detail = detail


# The limits as the node declares them (`input.<field of InputLimits>`), changeable at run time.
INPUT_PARAMETERS = (
    P('input.max_age_s', 0.5,
      'samples older (or further ahead) than this versus the clock are rejected', 's',
      1e-3, 3600.0),
    P('input.max_road_elevation_m', 0.5, 'largest |road elevation| accepted', 'm', 1e-3, 10.0),
    P('input.max_road_rate_m_per_s', 10.0, 'largest |road elevation rate| accepted', 'm/s',
      1e-3, 1000.0),
    P('input.max_lateral_acceleration_m_per_s2', 2 * STANDARD_GRAVITY_M_PER_S2,
      'largest |lateral acceleration| accepted', 'm/s^2', 0.1, 100.0),
)


_DEFAULTS = {spec.name.split('.', 1)[1]: spec.default for spec in INPUT_PARAMETERS}
_COMMAND_LIMIT_SPECS = [spec for spec in ACTUATOR_PARAMETERS
                        if spec.name in COMMAND_LIMITS.values()]


@dataclass(frozen=True)
class InputLimits:
    """What an input may be: its age against the clock and the size of its values (SI)."""

    max_age_s: float = _DEFAULTS['max_age_s']
    max_road_elevation_m: float = _DEFAULTS['max_road_elevation_m']
    max_road_rate_m_per_s: float = _DEFAULTS['max_road_rate_m_per_s']
    max_lateral_acceleration_m_per_s2: float = _DEFAULTS['max_lateral_acceleration_m_per_s2']
    # The actuators' command limits: (parameter, bound) pairs, as a session's actuators have
    # them (engine.actuators.ActuatorSettings.command_limits).
    commands: tuple = tuple((spec.name, spec.default) for spec in _COMMAND_LIMIT_SPECS)

    @classmethod
    def from_parameters(cls, values) -> 'InputLimits':
        """Take the limits from node parameters (name -> value); the defaults where absent."""
        return cls(**{spec.name.split('.', 1)[1]: float(values.get(spec.name, spec.default))
                      for spec in INPUT_PARAMETERS})

    def bound(self, parameter: str) -> float:
        """Return the limit that `parameter` (input.* or an actuator's command limit) sets."""
        if parameter.startswith('input.'):
            return getattr(self, parameter[len('input.'):])
        return dict(self.commands)[parameter]


class Column(NamedTuple):
    """One value of a sample: its field in messages, its unit and the limit on its size."""

    field: str
    unit: str
    limit: str   # the parameter that bounds it (InputLimits.bound)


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
ACTUATOR_OF_TOPIC = {topic: actuator for actuator, topic in COMMAND_TOPICS.items()}

# Where a lateral_acceleration message of each accepted type holds a_y (m/s^2, + to the left).
LATERAL_FIELDS = {
    'geometry_msgs/msg/AccelStamped': 'accel.linear.y',
    'sensor_msgs/msg/Imu': 'linear_acceleration.y',
}


def lateral_columns(type_name: str) -> Tuple[Column]:
    """Return the one column of a lateral_acceleration sample of `type_name`."""
    return (Column(f'lateral_acceleration.{LATERAL_FIELDS[type_name]}', 'm/s^2',
                   'input.max_lateral_acceleration_m_per_s2'),)


def command_column(actuator: str, kind: str) -> Column:
    """Return the one column of `actuator`'s command that gives `kind` (COMMAND_FIELDS)."""
    field, unit = COMMAND_FIELDS[kind]
    return Column(f'{COMMAND_TOPICS[actuator]}.{field}[{actuator}]', unit,
                  COMMAND_LIMITS[(actuator, kind)])


def lateral_value(msg, type_name: str) -> float:
    """Return a_y of a lateral_acceleration message of `type_name` (see LATERAL_FIELDS)."""
    value = msg
    for name in LATERAL_FIELDS[type_name].split('.'):
        value = getattr(value, name)
    return value


def stamp_to_s(stamp) -> float:
    """builtin_interfaces/Time to seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def stamp_to_ns(stamp) -> int:
    """builtin_interfaces/Time to integer nanoseconds (negative before the epoch)."""
    return stamp.sec * NS_PER_S + stamp.nanosec


class RoadSample(NamedTuple):
    """A road track's row: elevation under each tyre (m, up), its rate (m/s), rates given."""

    left_m: float
    right_m: float
    left_rate_m_per_s: float
    right_rate_m_per_s: float
    has_rate: bool   # False: the sender gave no rates (the track's slope stands in)


class SampleBatch(NamedTuple):
    """
    Samples of one topic in arrival order: header stamps, values (one row each) and faults.

    `faults` maps a row to the detail of a fault in its form (`malformed`), found when the row
    was read; its values are then NaN and not looked at.
    """

    topic: str
    columns: Tuple[Column]
    sec: np.ndarray        # int64
    nanosec: np.ndarray    # int64
    values: np.ndarray     # (n, len(columns)) float
    has_rate: np.ndarray   # bool: road rates given (road_profile only)
    faults: Dict[int, str]

    def __len__(self):
        return len(self.sec)

    def track_rows(self, rows) -> np.ndarray:
        """Return the values of `rows` as a track keeps them (road: RoadSample's columns)."""
        if self.topic == 'road_profile':
            return np.column_stack([self.values[rows], self.has_rate[rows]])
        return self.values[rows]

    @staticmethod
    def merge(parts) -> 'SampleBatch':
        """
        Return one batch made of `parts`.

        `parts` are (rows, batch) pairs; their rows (positions in the merged batch) cover
        0..n-1 once between them.
        """
        parts = [(np.asarray(rows, dtype=np.int64), batch) for rows, batch in parts]
        if len(parts) == 1:
            return parts[0][1]
        n = sum(len(rows) for rows, _ in parts)
        first = parts[0][1]
        sec, nanosec = np.empty(n, np.int64), np.empty(n, np.int64)
        values = np.empty((n, first.values.shape[1]))
        has_rate, faults = np.empty(n, bool), {}
        for rows, batch in parts:
            sec[rows], nanosec[rows] = batch.sec, batch.nanosec
            values[rows], has_rate[rows] = batch.values, batch.has_rate
            faults.update({int(rows[k]): detail for k, detail in batch.faults.items()})
        return SampleBatch(first.topic, first.columns, sec, nanosec, values, has_rate, faults)


def road_layout(names: Sequence[str], n_position: int, n_velocity: int):
    """
    Return (left index, right index, rates given) of a road_profile JointState's arrays.

    Raise `malformed` unless the names are left and right (any order), with two positions and
    zero or two velocities.
    """
    names = list(names)
    if sorted(names) != ['left', 'right']:
        raise InputRejected(
            'malformed', f'road_profile.name = {names!r}: expected ["left", "right"] in any order'
        )
    if n_position != 2:
        raise InputRejected(
            'malformed', f'road_profile.position has {n_position} values: expected 2')
    if n_velocity not in (0, 2):
        raise InputRejected(
            'malformed', f'road_profile.velocity has {n_velocity} values: expected 0 or 2')
    return names.index('left'), names.index('right'), n_velocity == 2


def road_batch(sec, nanosec, names, position, velocity) -> SampleBatch:
    """Road samples that share one layout: `names` for all, position and velocity (n, k)."""
    sec, nanosec = _ints(sec), _ints(nanosec)
    n = len(sec)
    position, velocity = np.asarray(position, float), np.asarray(velocity, float)
    values = np.zeros((n, 4))
    try:
        il, ir, rates = road_layout(names, position.shape[1] if position.ndim == 2 else 0,
                                    velocity.shape[1] if velocity.ndim == 2 else 0)
    except InputRejected as exc:
        values[:] = math.nan
        return SampleBatch('road_profile', ROAD_COLUMNS, sec, nanosec, values,
                           np.zeros(n, bool), dict.fromkeys(range(n), exc.detail))
    values[:, 0], values[:, 1] = position[:, il], position[:, ir]
    if rates:
        values[:, 2], values[:, 3] = velocity[:, il], velocity[:, ir]
    return SampleBatch('road_profile', ROAD_COLUMNS, sec, nanosec, values,
                       np.full(n, rates), {})


def road_batch_from_messages(msgs) -> SampleBatch:
    """Road samples from JointState messages (or objects with their attributes)."""
    rows, faults, has_rate = [], {}, []
    for i, msg in enumerate(msgs):
        try:
            il, ir, rates = road_layout(msg.name, len(msg.position), len(msg.velocity))
        except InputRejected as exc:
            faults[i] = exc.detail
            rows.append((math.nan,) * 4)
            has_rate.append(False)
            continue
        p, v = msg.position, msg.velocity
        rows.append((p[il], p[ir], v[il], v[ir]) if rates else (p[il], p[ir], 0.0, 0.0))
        has_rate.append(rates)
    return SampleBatch('road_profile', ROAD_COLUMNS, *_stamps(msgs),
                       np.array(rows, float).reshape(len(rows), 4), np.array(has_rate, bool),
                       faults)


def lateral_batch(sec, nanosec, values, type_name: str) -> SampleBatch:
    """Lateral accelerations (m/s^2) of messages of `type_name`, with their stamps."""
    sec = _ints(sec)
    return SampleBatch('lateral_acceleration', lateral_columns(type_name), sec, _ints(nanosec),
                       np.asarray(values, float).reshape(len(sec), 1),
                       np.zeros(len(sec), bool), {})


def lateral_batch_from_messages(msgs, type_name: str) -> SampleBatch:
    """Lateral-acceleration samples from messages of `type_name` (see LATERAL_FIELDS)."""
    sec, nanosec = _stamps(msgs)
    return lateral_batch(sec, nanosec, [lateral_value(m, type_name) for m in msgs], type_name)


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
                       column, np.zeros(len(sec), bool), faults)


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
                       np.zeros(len(values), bool), faults)


def batch_from_messages(topic: str, msgs, type_name: Optional[str] = None,
                        command_kind: Optional[str] = None) -> SampleBatch:
    """
    Return a batch of `topic`'s messages.

    Road_profile, lateral_acceleration of `type_name`, or an actuator's command topic giving
    `command_kind` (force, length or moment).
    """
    if topic == 'road_profile':
        return road_batch_from_messages(msgs)
    if topic in ACTUATOR_OF_TOPIC:
        return command_batch_from_messages(topic, msgs, command_kind)
    return lateral_batch_from_messages(msgs, type_name)


def _ints(values):
    return np.asarray(values, dtype=np.int64).reshape(-1)


def _stamps(msgs):
    return (_ints([m.header.stamp.sec for m in msgs]),
            _ints([m.header.stamp.nanosec for m in msgs]))


class CheckedBatch(NamedTuple):
    """
    What `check_batch` found: each row's time and reason code (ACCEPTED or a REJECT_REASONS index).

    `latest_s` is the latest stamp accepted before each row (-inf: none yet); `rejection(i)` is
    the fault of row i with its detail, named by field and value.
    """

    batch: SampleBatch
    time_s: np.ndarray
    reason: np.ndarray
    column: Optional[np.ndarray]   # the value a non_finite or out_of_range row failed on
    now_s: np.ndarray       # one reading, or one per row
    latest_s: np.ndarray    # -inf: nothing accepted before
    limits: 'InputLimits'

    @property
    def accepted(self) -> np.ndarray:
        """Return the mask of the accepted rows."""
        return self.reason == ACCEPTED

    def counts(self, rows=slice(None)) -> Dict[str, int]:
        """Return the rejected rows' count by reason (of `rows`: a slice or indices)."""
        reason = self.reason[rows]
        if reason.max(initial=ACCEPTED) == ACCEPTED:
            return {}
        counts = np.bincount(reason + 1, minlength=len(REJECT_REASONS) + 1)[1:]
        return {REJECT_REASONS[c]: int(k) for c, k in enumerate(counts) if k}

    def reason_name(self, i: int) -> Optional[str]:
        """Return the REJECT_REASONS name of row i's fault (None if it was accepted)."""
        code = int(self.reason[i])
        return None if code == ACCEPTED else REJECT_REASONS[code]

    def rejection(self, i: int) -> Optional[InputRejected]:
        """Return row i's fault (None if it was accepted)."""
        code = int(self.reason[i])
        if code == ACCEPTED:
            return None
        reason, batch, topic = REJECT_REASONS[code], self.batch, self.batch.topic
        t, max_age = float(self.time_s[i]), self.limits.max_age_s
        now = float(np.broadcast_to(self.now_s, self.time_s.shape)[i])
        if reason == 'malformed':
            nanosec = int(batch.nanosec[i])
            if not 0 <= nanosec < NS_PER_S:
                return InputRejected('malformed', f'{topic}.header.stamp.nanosec = {nanosec}: '
                                                  f'must be below {NS_PER_S}')
            return InputRejected('malformed', batch.faults[i])
        if reason in ('non_finite', 'out_of_range'):
            column = batch.columns[self.column[i]]
            v = float(batch.values[i, self.column[i]])
            if reason == 'non_finite':
                return InputRejected(reason, f'{column.field} = {v!r}')
            limit = self.limits.bound(column.limit)
            return InputRejected(reason, f'{column.field} = {v!r} {column.unit}: |value| > '
                                         f'{column.limit} = {limit}')
        if reason == 'stale':
            return InputRejected(reason, f'{topic} stamp {t:.6f} s is {now - t:.3f} s old: > '
                                         f'input.max_age_s = {max_age}')
        if reason == 'future':
            return InputRejected(reason, f'{topic} stamp {t:.6f} s is {t - now:.3f} s ahead of '
                                         f'the clock: > input.max_age_s = {max_age}')
        return InputRejected(reason, f'{topic} stamp {t:.6f} s precedes the latest accepted '
                                     f'{float(self.latest_s[i]):.6f} s')


@lru_cache(maxsize=64)
def _bounds(columns, limits) -> np.ndarray:
    """Return the limit on |value| of each column."""
    return np.array([limits.bound(column.limit) for column in columns])


def check_batch(batch: SampleBatch, now_s, latest_s: Optional[float],
                limits: InputLimits) -> CheckedBatch:
    """
    Check each sample of a batch in arrival order, after the latest accepted stamp `latest_s`.

    A sample is counted under the first check it fails, in this order: the stamp's form (nanosec
    below 1e9) and the message's (`batch.faults`): malformed; every value finite: non_finite;
    |value| within its limit: out_of_range; the stamp within max_age_s of the clock `now_s` (one
    reading, or one per row): stale, future; not before the latest stamp accepted so far:
    out_of_order. A zero stamp means "now".
    """
    now_s = np.asarray(now_s, dtype=float)
    time_s = batch.sec + batch.nanosec * 1e-9
    if not time_s.all():
        time_s = np.where(time_s == 0.0, now_s, time_s)
    values = batch.values
    within = np.abs(values) <= _bounds(batch.columns, limits)   # NaN: False
    stamp_ok = batch.nanosec.astype(np.uint64) < NS_PER_S
    oldest, newest = now_s - limits.max_age_s, now_s + limits.max_age_s
    passed = stamp_ok & within.all(axis=1) & (time_s >= oldest) & (time_s <= newest)
    if batch.faults:
        passed[list(batch.faults)] = False
    column = None
    if passed.all():
        reason = np.full(len(batch), ACCEPTED, dtype=np.int8)
        candidates = time_s
    else:
        not_finite = ~np.isfinite(values)
        checks = [~stamp_ok, not_finite.any(axis=1), ~within.all(axis=1), time_s < oldest,
                  time_s > newest]
        checks[0][list(batch.faults)] = True
        reason = np.select(checks, [_CODE[r] for r in REJECT_ORDER[:5]], ACCEPTED)
        reason = reason.astype(np.int8)
        column = np.where(checks[1], not_finite.argmax(axis=1), (~within).argmax(axis=1))
        candidates = np.where(passed, time_s, -np.inf)
    # The latest stamp accepted before each row: the running maximum of the stamps that passed
    # the checks above (one that fails the order check is below it, so it changes nothing).
    first = -np.inf if latest_s is None else latest_s
    if len(batch) == 1:
        before = np.array([first])
    else:
        before = np.maximum.accumulate(np.concatenate(([first], candidates[:-1])))
    out_of_order = time_s < before
    if out_of_order.any():
        reason[out_of_order & (reason == ACCEPTED)] = _CODE['out_of_order']
    return CheckedBatch(batch, time_s, reason, column, now_s, before, limits)
