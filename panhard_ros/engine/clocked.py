"""
Fixed-step integration up to a clock, from timestamped input samples.

The node calls `ClockedSimulation.advance_to(now)` on every timer tick: it takes as many fixed
steps as fit before `now` (at most `max_substeps`; the rest is skipped and counted, so the
simulation keeps the clock instead of counting ticks). Inputs at each step time come from
`SampleTrack`s: linear interpolation between the accepted samples that bracket the step time, the
last sample held after it, and the vehicle's rest (zero) before the first. A road track without
rates uses the slope of its interpolant. The same code replays a recorded sample sequence offline,
so the two agree to rounding.

Step times are kept as integer nanoseconds (origin + k dt, the stamps the node publishes) and
turned into seconds by `ns_to_s`, the formula of a stamp's seconds: a wall-clock time of 1.8e9 s
has a float resolution of 0.24 us, and a grid summed in float seconds from a different origin
(the replay's first recorded state) lands on other floats, up to that far off.
"""

from bisect import bisect_right
from collections import deque
import math

import numpy as np

from ..physics.roll_plane import (
    LATERAL_ACCELERATION,
    N_EXCITATION_INPUTS,
    N_INPUTS,
    RATE_LEFT,
    RATE_RIGHT,
    ROAD_LEFT,
    ROAD_RIGHT,
)
from ..physics.stepping import Stepper


NS_PER_S = 1_000_000_000
PASSIVE = (0.0,) * (N_INPUTS - N_EXCITATION_INPUTS)   # the actuators' inputs when there are none


def ns_to_s(ns):
    """
    Seconds from integer nanoseconds (an int or an int64 array), as sec + nanosec 1e-9.

    That is how a stamp's seconds are computed (`ros.message_batches.stamp_to_s`), so a step time
    and a sample stamped at it are the same float, in the node and in the replay alike.
    """
    return ns // NS_PER_S + (ns % NS_PER_S) * 1e-9


def whole_steps(period_s: float, step_s: float) -> int:
    """Return `period_s` in steps of `step_s`, or 0 unless it is a whole number of them (>= 1)."""
    steps = period_s / step_s
    whole = round(steps)
    return whole if whole >= 1 and abs(steps - whole) <= 1e-6 * steps else 0


def steps_due(now_s, time_s, dt_s):
    """
    Return the whole steps of `dt_s` from `time_s` that fit before `now_s` (<= 0: none).

    The clock's rule (`ClockedSimulation.advance_to`); floats, or arrays element by element.
    """
    steps = (now_s - time_s) / dt_s + 1e-9
    return math.floor(steps) if isinstance(steps, float) else np.floor(steps).astype(np.int64)


def s_to_ns(time_s: float) -> int:
    """Integer nanoseconds of a time in seconds (`ns_to_s` gives the same float back)."""
    sec = math.floor(time_s)
    return sec * NS_PER_S + int(round((time_s - sec) * NS_PER_S))


def last_at_each_time(times_s, values, width: int):
    """
    Return samples in time order with each run of equal times cut to its last sample.

    That is the rule of a track: a later sample at the same stamp replaces the earlier. Raise
    if the times are out of order.
    """
    times_s = np.asarray(times_s, dtype=float).reshape(-1)
    values = np.asarray(values, dtype=float).reshape(len(times_s), -1)
    if values.shape[1] != width:
        raise ValueError(f'sample has {values.shape[1]} values: expected {width}')
    if len(times_s) < 2:
        return times_s, values
    if np.any(times_s[1:] < times_s[:-1]):
        raise ValueError('samples out of time order')
    last = np.append(times_s[1:] != times_s[:-1], True)
    return times_s[last], values[last]


def _replaces_latest(latest_s, first_s) -> bool:
    """Whether samples from `first_s` on replace the latest (same time); raise if they precede."""
    if latest_s is None:
        return False
    if first_s < latest_s:
        raise ValueError(f'sample at {first_s} s precedes the latest one at {latest_s} s')
    return first_s == latest_s


class SampleHistory:
    """
    All samples of an input from some time on, as arrays.

    The offline grid's `inputs_on_grid` reads them; the same-time rule is `SampleTrack`'s.
    """

    def __init__(self, width: int):
        self.width = width
        self.times_s = np.empty(0)
        self.values = np.empty((0, width))

    def __len__(self):
        return len(self.times_s)

    @property
    def last_time(self):
        """Stamp of the latest sample, or None."""
        return float(self.times_s[-1]) if len(self.times_s) else None

    def extend(self, times_s, values) -> None:
        """Append samples in time order (see `SampleTrack.extend`)."""
        if not len(times_s):
            return
        times_s, values = last_at_each_time(times_s, values, self.width)
        if _replaces_latest(self.last_time, times_s[0]):
            self.times_s, self.values = self.times_s[:-1], self.values[:-1]
        self.times_s = np.concatenate([self.times_s, times_s])
        self.values = np.concatenate([self.values, values])

    def forget_before(self, time_s: float) -> None:
        """Drop the samples no longer needed from `time_s` on (one before it is kept)."""
        keep = max(int(np.searchsorted(self.times_s, time_s, side='right')) - 1, 0)
        self.times_s, self.values = self.times_s[keep:], self.values[keep:]


class SampleTrack:
    """
    Time-ordered samples of a vector input.

    Every sample is kept until `forget_before` drops those no later evaluation can reach: a
    stream sent ahead of its stamps (as far as the input checks accept) loses none.

    Values are kept and interpolated as tuples of floats: the node evaluates a track at every
    step, and for a handful of numbers plain float arithmetic is several times faster than numpy
    (and rounds the same, so it agrees with `track_on_grid`).
    """

    def __init__(self, width: int):
        self.width = width
        self._times = deque()
        self._values = deque()
        self._rest = (0.0,) * width
        self._tail = []

    def __len__(self):
        return len(self._times)

    @property
    def last_time(self):
        """Stamp of the latest sample, or None."""
        return self._times[-1] if self._times else None

    def add(self, time_s: float, values) -> None:
        """Append a sample (see `extend`)."""
        self.extend([time_s], [values])

    def extend(self, times_s, values) -> None:
        """
        Append samples in time order (one row of `values` each).

        A later one at the same time replaces the earlier. Their times must not precede the
        latest one (the caller rejects those).
        """
        if not len(times_s):
            return
        times_s, values = last_at_each_time(times_s, values, self.width)
        replaces = _replaces_latest(self.last_time, times_s[0])
        rows = [tuple(row) for row in values.tolist()]
        times = times_s.tolist()
        tail = self._tail   # the last two samples taken, a later one at a time replacing
        if len(times) >= 2:
            self._tail = list(zip(times[-2:], rows[-2:]))
        else:
            kept = tail[:-1] if tail and tail[-1][0] == times[0] else tail
            self._tail = kept[-1:] + [(times[0], rows[0])]
        if replaces and times[0] == self._times[-1]:
            self._values[-1] = rows.pop(0)
            times.pop(0)
        self._times.extend(times)
        self._values.extend(rows)

    def clear(self):
        """Forget all samples."""
        self._times.clear()
        self._values.clear()
        self._tail = []

    def forget_before(self, time_s: float) -> None:
        """
        Drop the samples that shape no time at or after `time_s`.

        The latest sample at or before `time_s` stays (it starts the segment there, or is held
        from there on), so `along`, `value` and `held` answer the same for every time from
        `time_s` on.
        """
        times, values = self._times, self._values
        while len(times) > 1 and times[1] <= time_s:
            times.popleft()
            values.popleft()

    def latest_slope(self):
        """
        Return the slope between the last two samples taken (zeros before two).

        They are noted as they come: `forget_before` may have dropped the one before the last.
        """
        tail = self._tail
        if len(tail) < 2:
            return self._rest
        (t0, v0), (t1, v1) = tail
        return tuple((b - a) / (t1 - t0) for a, b in zip(v0, v1))

    def held(self, time_s: float):
        """Return (stamp, value) of the latest sample at or before `time_s`, or None."""
        times = self._times
        if not times or time_s < times[0]:
            return None
        if time_s >= times[-1]:
            return times[-1], self._values[-1]
        i = bisect_right(times, time_s) - 1
        return times[i], self._values[i]

    def value(self, time_s: float):
        """(value, slope) tuples: the piecewise-linear interpolant and its slope at `time_s`."""
        return self.along((time_s,))[0]

    def along(self, times_s):
        """
        (value, slope) at each of the ascending `times_s`, as `value` gives them one at a time.

        Before the first sample, the rest value (zero); from the last on, the last value held
        (slope zero); between, the segment's interpolant, its slope found once per segment.
        """
        times, values, rest = self._times, self._values, self._rest
        if not times:
            return [(rest, rest)] * len(times_s)
        first, last = times[0], times[-1]
        out = []
        t0 = t1 = None
        for time_s in times_s:
            if time_s < first:
                out.append((rest, rest))
            elif time_s >= last:
                out.append((values[-1], rest))
            else:
                if t0 is None or not t0 <= time_s < t1:
                    i = bisect_right(times, time_s) - 1
                    t0, t1 = times[i], times[i + 1]
                    v0 = values[i]
                    span = t1 - t0
                    slope = tuple((b - a) / span for a, b in zip(v0, values[i + 1]))
                offset = time_s - t0
                out.append((tuple(a + k * offset for a, k in zip(v0, slope)), slope))
        return out


def track_on_grid(grid, times, values):
    """
    (values, slopes) of a track at many times, as SampleTrack.value gives them one at a time.

    Linear interpolation between samples and the segment's slope; the last sample held (slope 0)
    from its time on; rest (zero) before the first sample.
    """
    grid = np.asarray(grid, dtype=float)
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float).reshape(len(times), -1)
    idx = np.searchsorted(times, grid, side='right') - 1
    out = np.zeros((len(grid), values.shape[1]))
    slope = np.zeros_like(out)
    inside = (idx >= 0) & (idx < len(times) - 1)
    i = idx[inside]
    slope[inside] = (values[i + 1] - values[i]) / (times[i + 1] - times[i])[:, None]
    out[inside] = values[i] + slope[inside] * (grid[inside] - times[i])[:, None]
    out[idx >= len(times) - 1] = values[-1]
    return out, slope


def inputs_on_grid(grid, road_times, road_values, lateral_times, lateral_values):
    """Model input matrix at many times from road and lateral samples, as inputs_at does."""
    u = np.zeros((len(grid), N_INPUTS))
    if len(road_times):
        road, slope = track_on_grid(grid, road_times, road_values)
        u[:, [ROAD_LEFT, ROAD_RIGHT]] = road[:, :2]
        given = road[:, 4:5] == 1.0   # see ClockedSimulation._input_rows
        u[:, [RATE_LEFT, RATE_RIGHT]] = np.where(given, road[:, 2:4], slope[:, :2])
    if len(lateral_times):
        u[:, LATERAL_ACCELERATION] = track_on_grid(grid, lateral_times, lateral_values)[0][:, 0]
    return u


class ClockedSimulation:
    """
    A Stepper driven by a clock and sample tracks: road, lateral acceleration, the actuators.

    `actuation` (engine.actuators.Actuation, or None: a passive vehicle) keeps the actuators'
    command tracks and lags; each step takes its applied values.
    """

    def __init__(self, stepper: Stepper, start_time_s: float, max_substeps: int = 200,
                 actuation=None):
        self.stepper = stepper
        self.time_s = float(start_time_s)   # the grid's origin; steps land on origin + k dt
        self.max_substeps = int(max_substeps)
        # Road: [left, right, left_rate, right_rate, has_rate]; lateral acceleration: [a_y].
        self.road = SampleTrack(5)
        self.lateral = SampleTrack(1)
        self.actuation = actuation
        self.steps_total = 0
        self.steps_skipped = 0
        self.overruns = 0
        # A sampled output (the IMU): `on_sample(time_ns, state)` for every step whose index from
        # the grid's origin is a multiple of `sample_every` (0: none), with the stepper's state
        # after it (`advance_sampled`: [x, u] of a linear stepper, (x, u) of a nonlinear one).
        self.sample_every = 0
        self.on_sample = None

    @property
    def time_ns(self) -> int:
        """Return the simulation time, integer ns: the last step's, origin + k dt."""
        return self._origin_ns + self._steps_since_origin * self.dt_ns

    @property
    def time_s(self) -> float:
        """Return the simulation time, s (`ns_to_s` of `time_ns`)."""
        return ns_to_s(self.time_ns)

    @time_s.setter
    def time_s(self, value: float):
        # Setting the time starts a new grid there, to the nanosecond.
        self._origin_ns = s_to_ns(float(value))
        self._steps_since_origin = 0

    @property
    def dt_ns(self) -> int:
        """Return the fixed step, integer ns (the grid's spacing)."""
        return int(round(self.dt_s * NS_PER_S))

    @property
    def dt_s(self) -> float:
        """Return the fixed step, s."""
        return self.stepper.discrete.dt_s

    def inputs_at(self, time_s: float) -> np.ndarray:
        """Model input vector at a time, from the tracks, the actuators as they are now."""
        actuation = self.actuation
        now = PASSIVE if actuation is None else actuation.applied
        return np.array(self._input_rows((time_s,))[0][:N_EXCITATION_INPUTS] + now)

    def _input_rows(self, times_s, starts_s=None):
        """
        Model input rows at ascending times, from the tracks (FOH rates: the road's slope).

        With `starts_s` the times are the ends of consecutive steps starting at those times (on
        the grid, as stamps are) and the actuators take those steps; otherwise their columns
        are zero.
        """
        actuation = self.actuation
        if starts_s is not None and actuation is not None:
            applied = [actuation.step(start_s) for start_s in starts_s]
        else:
            applied = [PASSIVE] * len(times_s)
        rows = []
        for (road, slope), (lateral, _), actuators in zip(
                self.road.along(times_s), self.lateral.along(times_s), applied):
            # The road's has_rate column (engine.acceptance.RoadSample) is 1.0 exactly only where
            # the samples on both sides gave rates (1 + 0 t); elsewhere their rates would be
            # blended with the zeros of a sample that had none, so the track's slope stands in.
            rates = road[2:4] if road[4] == 1.0 else slope[:2]
            # In the order ROAD_LEFT, ROAD_RIGHT, RATE_LEFT, RATE_RIGHT, LATERAL_ACCELERATION
            # (0-4; the tests compare these rows with inputs_on_grid), then the actuators'.
            rows.append((road[0], road[1], rates[0], rates[1], lateral[0]) + actuators)
        return rows

    def advance_to(self, now_s: float) -> int:
        """Take the steps that fit before `now_s` (at most max_substeps); return the count."""
        due = steps_due(float(now_s), self.time_s, self.dt_s)
        if due <= 0:
            return 0
        taken = min(due, self.max_substeps)
        if due > taken:
            # Late: skip the excess and jump, rather than fall ever further behind the clock.
            self.overruns += 1
            self.steps_skipped += due - taken
            if self.actuation is not None:   # the actuators go on through the skipped steps
                for k in range(self._steps_since_origin, self._steps_since_origin + due - taken):
                    self.actuation.step(ns_to_s(self._origin_ns + k * self.dt_ns))
            self._steps_since_origin += due - taken
            self.stepper.jump_to_input(self.inputs_at(self.time_s))
        first = self._steps_since_origin + 1
        origin, dt = self._origin_ns, self.dt_ns   # step times as time_s gives them
        times = [ns_to_s(origin + k * dt) for k in range(first - 1, first + taken)]
        rows = self._input_rows(times[1:], times[:-1])
        every = self.sample_every
        sampled = (range(-(-first // every) * every, first + taken, every)
                   if every and self.on_sample is not None else ())
        if sampled:
            states = self.stepper.advance_sampled(rows, [k - first for k in sampled])
            for k, state in zip(sampled, states):
                self.on_sample(origin + k * dt, state)
        else:
            self.stepper.advance(rows)
        # The counts first, the time last: whoever sees the new time (another thread, a test
        # waiting for it) sees the steps that took it there.
        self.steps_total += taken
        self._steps_since_origin += taken
        self.forget_used()
        return taken

    def forget_used(self) -> None:
        """Drop the input samples behind the simulation time (it only moves on)."""
        time_s = self.time_s
        self.road.forget_before(time_s)
        self.lateral.forget_before(time_s)
        if self.actuation is not None:
            for track in self.actuation.commands.values():
                track.forget_before(time_s)
