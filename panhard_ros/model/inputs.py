"""
Acceptance of input samples: the checks, in their order, and the reasons a sample is refused.

ROS-free: the samples are objects with the message's attribute names (a ROS message, or the
plain objects `recording.cdr` decodes), so sim_node and panhard-replay apply the same checks.
`InputRejected.reason` is one of REJECT_REASONS, what /diagnostics counts.
"""

from dataclasses import dataclass
import math
from typing import NamedTuple

from .parameters import ParameterSpec as P
from .parameters import STANDARD_GRAVITY_M_PER_S2
from .realtime import NS_PER_S

REJECT_REASONS = ('malformed', 'non_finite', 'out_of_range', 'out_of_order', 'stale', 'future')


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


@dataclass(frozen=True)
class InputLimits:
    """What an input may be: its age against the clock and the size of its values (SI)."""

    max_age_s: float = _DEFAULTS['max_age_s']
    max_road_elevation_m: float = _DEFAULTS['max_road_elevation_m']
    max_road_rate_m_per_s: float = _DEFAULTS['max_road_rate_m_per_s']
    max_lateral_acceleration_m_per_s2: float = _DEFAULTS['max_lateral_acceleration_m_per_s2']

    @classmethod
    def from_parameters(cls, values) -> 'InputLimits':
        """Take the limits from node parameters (name -> value); the defaults where absent."""
        return cls(**{spec.name.split('.', 1)[1]: float(values.get(spec.name, spec.default))
                      for spec in INPUT_PARAMETERS})


class RoadSample(NamedTuple):
    """One road_profile sample: elevation under each tyre (m, up) and its rate (m/s)."""

    left_m: float
    right_m: float
    left_rate_m_per_s: float
    right_rate_m_per_s: float
    has_rate: bool   # False: the sender gave no rates (the track's slope stands in)


# Where a lateral_acceleration message of each accepted type holds a_y (m/s^2, + to the left).
LATERAL_FIELDS = {
    'geometry_msgs/msg/AccelStamped': 'accel.linear.y',
    'sensor_msgs/msg/Imu': 'linear_acceleration.y',
}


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


def parse_stamp(stamp, topic: str) -> float:
    """Return an input's header stamp in seconds; `malformed` if nanosec is not below 1e9."""
    if not 0 <= stamp.nanosec < NS_PER_S:
        raise InputRejected(
            'malformed',
            f'{topic}.header.stamp.nanosec = {stamp.nanosec}: must be below {NS_PER_S}')
    return stamp_to_s(stamp)


def parse_road_profile(msg, limits: InputLimits) -> RoadSample:
    """Check a road_profile JointState (names left/right, position m, velocity m/s or empty)."""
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
    bounds = (('position', pos, 'm', 'input.max_road_elevation_m', limits.max_road_elevation_m),
              ('velocity', vel, 'm/s', 'input.max_road_rate_m_per_s',
               limits.max_road_rate_m_per_s))
    for field, values, unit, parameter, limit in bounds:
        for side, v in zip(('left', 'right'), values):
            if abs(v) > limit:
                raise InputRejected(
                    'out_of_range',
                    f'road_profile.{field}[{side}] = {v!r} {unit}: |value| > '
                    f'{parameter} = {limit}')
    return RoadSample(pos[0], pos[1], vel[0], vel[1], bool(len(msg.velocity)))


def parse_lateral_acceleration(value: float, field: str, limits: InputLimits) -> float:
    """Check one lateral-acceleration value (m/s^2, + to the left)."""
    value = float(value)
    if not math.isfinite(value):
        raise InputRejected('non_finite', f'{field} = {value!r}')
    limit = limits.max_lateral_acceleration_m_per_s2
    if abs(value) > limit:
        raise InputRejected(
            'out_of_range',
            f'{field} = {value!r} m/s^2: |value| > input.max_lateral_acceleration_m_per_s2 = '
            f'{limit}',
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
