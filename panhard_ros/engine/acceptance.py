"""
Acceptance of input samples: the checks, in their order, and the reasons a sample is refused.

ROS-free and vectorised: samples of one input come as a `SampleBatch` (stamps and values as
arrays, one row per sample, each value's column named as a rejection names it), built from
messages by `ros.message_batches` or straight from a recording's decoded arrays. `check_batch`
is the one rule sim_node and panhard-replay both apply, a batch of one sample or a chunk of
thousands. `InputRejected.reason` is one of REJECT_REASONS, what /diagnostics counts.
"""

from dataclasses import dataclass
from functools import lru_cache
from typing import Dict, NamedTuple, Optional, Tuple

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
    P('input.max_longitudinal_acceleration_m_per_s2', 2 * STANDARD_GRAVITY_M_PER_S2,
      'largest |longitudinal acceleration| accepted (a full vehicle)', 'm/s^2', 0.1, 100.0),
    P('input.max_road_speed_m_per_s', 60.0,
      "largest speed accepted on road_speed (a full vehicle's, >= 0)", 'm/s', 0.1, 1000.0),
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
    max_longitudinal_acceleration_m_per_s2: float = _DEFAULTS[
        'max_longitudinal_acceleration_m_per_s2']
    max_road_speed_m_per_s: float = _DEFAULTS['max_road_speed_m_per_s']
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
    """One value of a sample: its field in messages, its unit and the limits on its size."""

    field: str
    unit: str
    limit: str   # the parameter that bounds |value| (InputLimits.bound)
    low: Optional[float] = None   # the least value, if the sign matters (a speed: 0)


# The actuator of each command input.
ACTUATOR_OF_TOPIC = {topic: actuator for actuator, topic in COMMAND_TOPICS.items()}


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
    stamp_field: str = 'stamp'   # where the samples' stamps are, as a rejection names it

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
        return SampleBatch(first.topic, first.columns, sec, nanosec, values, has_rate, faults,
                           first.stamp_field)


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
                return InputRejected('malformed',
                                     f'{topic}.{batch.stamp_field}.nanosec = {nanosec}: '
                                     f'must be below {NS_PER_S}')
            return InputRejected('malformed', batch.faults[i])
        if reason in ('non_finite', 'out_of_range'):
            column = batch.columns[self.column[i]]
            v = float(batch.values[i, self.column[i]])
            if reason == 'non_finite':
                return InputRejected(reason, f'{column.field} = {v!r}')
            if column.low is not None and v < column.low:
                return InputRejected(reason, f'{column.field} = {v!r} {column.unit}: below '
                                             f'{column.low:g}')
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


@lru_cache(maxsize=64)
def _lows(columns):
    """Return the least value of each column (-inf: any), or None if no column has one."""
    if all(column.low is None for column in columns):
        return None
    return np.array([-np.inf if column.low is None else column.low for column in columns])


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
    lows = _lows(batch.columns)
    if lows is not None:
        within &= values >= lows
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
