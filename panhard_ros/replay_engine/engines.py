"""
The replay's engines: the recording re-run as the node ran it, and as an ideal run stamped it.

`AsRun` re-runs the node's own session at the recorded clock readings (the samples it took, the
steps it took, its overruns, resets and parameter changes: its state to the bit); `AsStamped`
re-simulates every accepted sample at its stamp on the node's step grid. Each compares its
states with the recorded sprung odometry (`Deviation`), the as-run one its IMU samples with the
recorded ones (`ImuDeviation`), and gives its steps to a sink (`sink.add(grid_s, u, x, y,
built)`, y the `analysis.metrics.OUTPUTS`). `replay_block` feeds one decoded block to both.
"""

from collections import Counter
import math

import numpy as np
import yaml

from ..engine.acceptance import ACTUATOR_OF_TOPIC, InputLimits, RoadSample
from ..engine.actuators import Actuation
from ..engine.clocked import (
    inputs_on_grid, NS_PER_S, ns_to_s, s_to_ns, SampleHistory, steps_due)
from ..engine.imu import compared_reading
from ..engine.session import model_from_parameters, setting
from ..engine.wheel_tracks import road_memory_s, wheel_inputs_on_grid
from ..physics.full_vehicle_parameters import vehicle_from_flat
from ..physics.roll_plane import N_EXCITATION_INPUTS, N_INPUTS
from ..physics.stepping import ModalFilter
from ..recording import metadata as keys


class Deviation:
    """
    The largest differences of a re-simulation from the recorded sprung odometry.

    The body's y, z and roll (KEYS); a full vehicle's pitch too (`full_vehicle`).
    """

    KEYS = ('sprung_y_m', 'sprung_z_m', 'sprung_roll_rad')
    FULL_VEHICLE_KEYS = KEYS + ('sprung_pitch_rad',)

    def __init__(self, full_vehicle=False):
        self.keys = self.FULL_VEHICLE_KEYS if full_vehicle else self.KEYS
        self.largest = dict.fromkeys(self.keys, 0.0)
        self.peak = dict.fromkeys(self.keys, 0.0)
        self.compared = 0

    def add(self, recorded, y, names):
        """Compare one recorded state (`keys`) with the re-simulated outputs `y` (`names`)."""
        for key, r in zip(self.keys, recorded):
            self.largest[key] = max(self.largest[key], abs(r - y[names.index(key)]))
            self.peak[key] = max(self.peak[key], abs(r))
        self.compared += 1

    def add_rows(self, recorded, y, names):
        """Compare recorded rows (`keys`) with rows of re-simulated outputs (of `names`)."""
        if not len(recorded):
            return
        for i, key in enumerate(self.keys):
            r = recorded[:, i]
            self.largest[key] = max(self.largest[key],
                                    float(np.abs(r - y[:, names.index(key)]).max()))
            self.peak[key] = max(self.peak[key], float(np.abs(r).max()))
        self.compared += len(recorded)

    def summary(self):
        """Return the largest deviations, absolute and relative to the recorded peaks."""
        out = {k: float(v) for k, v in self.largest.items()}
        out.update({f'{k}_relative': float(self.largest[k] / self.peak[k]) if self.peak[k]
                    else 0.0 for k in self.keys})
        out['states_compared'] = self.compared
        return out


class ImuDeviation:
    """
    The re-made IMU samples against the recorded `imu` messages, matched by stamp.

    Each side's samples come in stamp order; one older than the other side's newest that found
    no match never will, and is counted as unmatched. A reading is `compared_reading`'s: its
    first `rates` values angular rates, the rest specific forces.
    """

    def __init__(self, rates=1):
        self.rates = rates
        # Re-made, recorded: (stamps ns, readings (rates..., forces...)) waiting for a match.
        self.pending = [(np.empty(0, np.int64), None), (np.empty(0, np.int64), None)]
        self.unmatched = [0, 0]
        self.compared = 0
        self.rate_rad_per_s = self.force_m_per_s2 = 0.0

    def add(self, side, stamps_ns, readings):
        """Take samples of one side (0: re-made, 1: recorded): stamps (ns), reading rows."""
        stamps = np.asarray(stamps_ns, np.int64).reshape(-1)
        if not len(stamps):
            return
        readings = np.asarray(readings, float).reshape(len(stamps), -1)
        mine, other = self.pending[side], self.pending[1 - side]
        _, new, old = np.intersect1d(stamps, other[0], return_indices=True)
        if len(new):
            gaps = np.abs(readings[new] - other[1][old])
            self.compared += len(new)
            self.rate_rad_per_s = max(self.rate_rad_per_s, float(gaps[:, :self.rates].max()))
            self.force_m_per_s2 = max(self.force_m_per_s2, float(gaps[:, self.rates:].max()))
        waiting = np.ones(len(other[0]), bool)
        waiting[old] = False
        stale = waiting & (other[0] < stamps[-1])   # older than this side's newest: never
        self.unmatched[1 - side] += int(np.count_nonzero(stale))
        waiting &= ~stale
        self.pending[1 - side] = (other[0][waiting],
                                  None if other[1] is None else other[1][waiting])
        left = np.ones(len(stamps), bool)
        left[new] = False
        self.pending[side] = (np.concatenate([mine[0], stamps[left]]), readings[left] if
                              mine[1] is None else np.vstack([mine[1], readings[left]]))

    def summary(self):
        """Return the largest differences and the counts."""
        return {'angular_velocity_rad_per_s': self.rate_rad_per_s,
                'specific_force_m_per_s2': self.force_m_per_s2,
                'samples_compared': self.compared,
                'remade_unmatched': self.unmatched[0] + len(self.pending[0][0]),
                'recorded_unmatched': self.unmatched[1] + len(self.pending[1][0])}


class AsRun:
    """
    The recording re-run through the node's own session, in the recorded order and clock.

    Each input is offered at the clock reading the node accepted it at (its log time), and each
    tick (a sprung odometry message) is stepped at the clock reading the node ticked at (its log
    time); resets, pauses and parameter changes are applied where the recording has them. The
    samples the node knew, the steps it took, its overruns and skipped steps are reproduced, and
    so is its state, to the bit. The session's stepper notes its inputs; a modal filter runs them
    step by step for the sink. With the recorded IMU on, its samples are re-made (`imu`, against
    the recorded ones once `imu_recorded` is set).
    """

    def __init__(self, session, step_s, sink):
        self.session = session
        self.full_vehicle = session.built.full_vehicle
        self.imu = ImuDeviation(3 if self.full_vehicle else 1)
        self.imu_recorded = False
        self.step_s, self.sink = step_s, sink
        self.deviation = Deviation(self.full_vehicle)
        self.tick_mismatches = 0
        self.applied = Counter()   # the recorded events applied, by kind
        # closed: [x0 (None: go on from the last), u0, rows, times, states (nonlinear)]
        self._segments = []
        self._open = None
        self._x_last = None
        self._modal = session.built.record_runner()

    def tick(self, now_s, stamp_ns, recorded):
        """Step to a recorded tick; compare the state with the recorded (y, z, roll)."""
        session = self.session
        session.tick(now_s)
        if session.sim.time_ns != stamp_ns:
            self.tick_mismatches += 1
        self._compare_imu()
        self.deviation.add(recorded, session.output_vector(), session.built.names)
        self._take_stepper_notes()

    def ticks_at_once(self, checked, ticks) -> bool:
        """
        Step a block's ticks as `tick` would, the inputs of all of them at once; False: cannot.

        The same arithmetic in the same order, arranged for a block: each step's input is the
        tracks' interpolant over the samples applied before its tick (the node's `SampleTrack`
        rule, evaluated as arrays), the stepper takes each tick's rows as the node's did, and
        the counters, the tracks, the IMU's samples and the stepper's notes end as the tick by
        tick path leaves them. It declines (and the caller goes tick by tick) where a block
        holds what only the session's own path handles: the first tick, a pause, the actuators,
        an overrun, a sample that replaces one of the same stamp, a full vehicle's tracks.
        """
        session = self.session
        sim = session.sim
        n = len(ticks.rows)
        if (not n or not session.started or session.paused or sim.actuation is not None
                or self.full_vehicle
                or set(checked) - {'road_profile', 'lateral_acceleration'}):
            return False
        origin, dt_ns = sim._origin_ns, sim.dt_ns
        before = _steps_before_ticks(sim, ticks.log_ns.astype(float) * 1e-9)
        if before is None:
            return False
        tracks = {'road_profile': sim.road, 'lateral_acceleration': sim.lateral}
        known = {}
        for topic, track in tracks.items():
            if topic in checked:
                rows, c = checked[topic]
                ok = np.flatnonzero(c.accepted)
                times, values = c.time_s[ok], c.batch.track_rows(ok)
                applied_before = np.searchsorted(ticks.rows, rows[ok])   # the tick it precedes
            else:
                times, values = np.empty(0), np.empty((0, track.width))
                applied_before = np.empty(0, np.int64)
            carried = np.array(track._times, float)
            joined = np.concatenate([carried, times])
            if np.any(np.diff(joined) <= 0):
                return False   # a stamp repeated: the later sample replaces (tick by tick)
            old = np.array(track._values, float).reshape(len(carried), track.width)
            known[topic] = (joined, np.vstack([old, values]), len(carried) + np.searchsorted(
                applied_before, np.arange(n + 1), side='right'), times, values, applied_before)
        # The steps: their start and end times, their tick.
        steps = np.arange(before[0] + 1, before[n] + 1, dtype=np.int64)
        tick_of = np.repeat(np.arange(n), np.diff(before))
        ends_s = ns_to_s(origin + steps * dt_ns)
        u = np.zeros((len(steps), N_INPUTS))
        for topic, (joined, values, count, *_) in known.items():
            value, slope = _known_interpolant(joined, values, count[tick_of], ends_s)
            if topic == 'road_profile':
                u[:, :2] = value[:, :2]
                u[:, 2:4] = np.where(value[:, 4:5] == 1.0, value[:, 2:4], slope[:, :2])
            else:
                u[:, N_EXCITATION_INPUTS - 1] = value[:, 0]
        # Counted as `apply` counts them: late where the simulation had used the input already.
        times_after = ns_to_s(origin + before * dt_ns)   # the time before each tick, and after
        for topic in checked:
            rows, c = checked[topic]
            for reason, count in c.counts().items():
                session.rejected[topic][reason] += count
            *_, times, values, applied_before = known[topic]
            if len(times):
                session.accepted[topic] += len(times)
            previous = c.latest_s[c.accepted]
            previous = np.where(previous > -np.inf, previous, times)
            late = int(np.count_nonzero(times_after[applied_before] >= previous))
            if late:
                session.late[topic] += late
        # The ticks, each as the node stepped it.
        y = self._step_ticks(before, u)
        stamps = origin + before[1:] * dt_ns
        self.tick_mismatches += int(np.count_nonzero(stamps != ticks.stamp_ns))
        self._compare_imu()
        self.deviation.add_rows(ticks.states, y, session.built.names)
        # The tracks as the ticks leave them: the samples applied before the last tick, the used
        # ones forgotten, then those after it.
        for topic, (*_, times, values, applied_before) in known.items():
            track = tracks[topic]
            inside = applied_before < n
            track.extend(times[inside], values[inside])
            track.forget_before(sim.time_s)
            track.extend(times[~inside], values[~inside])
        self._take_stepper_notes()
        return True

    def _compare_imu(self):
        """Compare the IMU samples the session made since the last call with the recorded."""
        samples = self.session.take_imu_samples()
        if samples and self.imu_recorded:
            rates = np.array([rate for _, rate, _ in samples]).T
            forces = np.array([force for _, _, force in samples]).T
            self.imu.add(0, [stamp for stamp, _, _ in samples], np.column_stack(
                compared_reading(rates, forces, self.full_vehicle)))

    def _step_ticks(self, before, u):
        """
        Take each tick's steps, the IMU's samples on the way; return the outputs at each tick.

        `before` are the steps since the origin before each tick, and after the last; `u` the
        steps' inputs. A linear stepper whose IMU samples fall at tick ends (or that has none)
        takes the block in one call, the IMU read for all its samples together.
        """
        session = self.session
        sim = session.sim
        stepper, every = sim.stepper, sim.sample_every
        on_sample = sim.on_sample if every else None
        counts = np.diff(before)
        sampled = None
        if on_sample is not None:
            # A tick samples at its end alone where the multiples of `every` it steps over are
            # just its end (or none).
            over = before[1:] // every - before[:-1] // every
            at_end = (before[1:] % every == 0) & (counts > 0)
            if np.array_equal(over, at_end.astype(over.dtype)):
                sampled = np.flatnonzero(at_end)
        if hasattr(stepper, 'advance_ticks') and (on_sample is None or sampled is not None):
            _, y = stepper.advance_ticks(u, counts, session.built.system)
            if on_sample is not None and len(sampled):
                session.read_imu_rows((sim._origin_ns + before[1:][sampled] * sim.dt_ns).tolist(),
                                      y[sampled])
        else:
            y = np.empty((len(counts), len(session.built.names)))
            first_row, origin, dt_ns = 0, sim._origin_ns, sim.dt_ns
            for j in range(len(counts)):
                first, taken = int(before[j]) + 1, int(counts[j])
                rows_j = u[first_row:first_row + taken]
                first_row += taken
                if taken:
                    steps = (range(-(-first // every) * every, first + taken, every)
                             if on_sample is not None else ())
                    if steps:
                        states = stepper.advance_sampled(rows_j, [s - first for s in steps])
                        for s, state in zip(steps, states):
                            on_sample(origin + s * dt_ns, state)
                    else:
                        stepper.advance(rows_j)
                y[j] = stepper.output_vector(session.built.system)
        sim.steps_total += int(before[-1] - before[0])
        sim._steps_since_origin = int(before[-1])
        return y

    def metadata(self, name, values):
        """Apply a recorded event (reset, pause, resume) or a parameter change, in its place."""
        session = self.session
        if name == keys.EVENT_RECORD:
            kind = values.get(keys.EVENT_KIND)
            if kind == 'reset':
                session.reset()
            elif kind in ('pause', 'resume'):
                session.paused = kind == 'pause'
            self.applied[kind] += 1
            self._take_stepper_notes()
        elif name == keys.PARAMETERS_RECORD:
            params = yaml.safe_load(values[keys.PARAMETERS_YAML])
            vehicle, options = vehicle_from_flat(params)
            built = model_from_parameters(params, vehicle, options, self.step_s,
                                          session.actuators)
            self.run(final=True)   # what came before, with the model it ran on
            session.limits = InputLimits.from_parameters(params)
            session.max_substeps = setting(params, 'integration.max_substeps_per_tick')
            session.install(built, keep_state=True)
            self._modal = built.record_runner()
            self.applied['parameters'] += 1
            self._take_stepper_notes()

    def _take_stepper_notes(self):
        sim = self.session.sim
        events, sim.stepper.events = sim.stepper.events, []
        # This tick's rows end at the simulation time, one step apart (a jump comes first).
        end_ns = sim.time_ns - sim.dt_ns * sum(len(e[1]) for e in events if e[0] == 'rows')
        for event in events:
            if event[0] == 'reset':
                self._close()
                self._open = [event[1], event[2], [], [], []]
            else:
                rows = event[1]
                self._open[2].append(rows)
                self._open[3].append(end_ns + sim.dt_ns * np.arange(1, len(rows) + 1))
                if len(event) > 2:
                    self._open[4].append(event[2])   # the nonlinear stepper's own states
                end_ns = int(self._open[3][-1][-1])

    def _close(self):
        if self._open is not None and self._open[2]:
            self._segments.append(self._open)
            last_row = self._open[2][-1][-1]
            self._open = [None, last_row, [], [], []]

    def run(self, final=False):
        """
        Run the noted inputs through the modal filter into the sink (all if final).

        A nonlinear stepper noted its states: they go to the sink as they are.
        """
        if self._open is not None and (final or sum(map(len, self._open[2]))
                                       >= ModalFilter.CHUNK):
            self._close()
        segments, self._segments = self._segments, []
        if not self.sink.reports:
            return
        built = self.session.built
        nx = built.model.n_states
        for x0, u0, rows, times, states in segments:
            rows, times = np.vstack(rows), np.concatenate(times)
            if states:
                x = np.vstack(states)
            else:
                if x0 is None and len(self._x_last) != nx:
                    x0 = built.model.static_state(u0)   # a new model of another order
                x = self._modal.run(self._x_last if x0 is None else x0,
                                    np.vstack([u0, rows]))[1:]
            self._x_last = x[-1]
            self.sink.add(ns_to_s(times), rows, x, built.metric_outputs(x, rows), built)


class AsStamped:
    """
    The recording re-simulated as an ideal run would have gone: every sample at its stamp.

    The samples are those the session accepted (the same checks); the step grid is the node's
    (its first state's stamp plus k steps, in integer ns). A full vehicle's road is under every
    wheel, or with `road_speed_m_per_s` under the front (`engine.wheel_tracks`).
    """

    def __init__(self, built, dt, sink, actuators, road_speed_m_per_s=None, topics=None):
        self.built, self.dt, self.sink = built, dt, sink
        self.model, self.modal = built.model, built.record_runner()
        self.dt_ns = int(round(dt * NS_PER_S))
        self.road_speed_m_per_s = road_speed_m_per_s
        road_width = len(RoadSample._fields)
        if built.full_vehicle and road_speed_m_per_s is None:
            road_width = 2 * len(built.model.vehicle.wheel_names) + 1
        self.samples = {topic: SampleHistory(road_width if topic == 'road_profile' else 1)
                        for topic in (topics or built.topics) if topic not in ACTUATOR_OF_TOPIC}
        # The actuators follow their commands along the grid, each step from its start.
        self.actuation = (Actuation(actuators, dt) if actuators.enabled
                          else None)
        self.deviation = Deviation(built.full_vehicle)
        self.t0_ns = None
        self.k = 0
        self.x = None
        # The recorded states not yet compared: their grid indices and (y, z, roll) rows.
        self.recorded_k = np.empty(0, np.int64)
        self._recorded = np.empty((0, len(self.deviation.keys)))
        self.last_recorded_k = None   # the latest grid index a recorded state has had

    def add(self, checked):
        """Take the samples a session accepted (of a CheckedBatch)."""
        ok = checked.accepted
        if not ok.any():
            return
        topic = checked.batch.topic
        if topic in ACTUATOR_OF_TOPIC:
            self.actuation.commands[ACTUATOR_OF_TOPIC[topic]].extend(
                checked.time_s[ok], checked.batch.track_rows(ok))
        else:
            self.samples[topic].extend(checked.time_s[ok], checked.batch.track_rows(ok))

    def add_recorded(self, stamps_ns, states):
        """Note recorded states to compare with (stamps, int ns); the first fixes the grid."""
        if not len(stamps_ns):
            return
        if self.t0_ns is None:
            self.t0_ns = int(stamps_ns[0])
        k = np.rint((np.asarray(stamps_ns) - self.t0_ns) / self.dt_ns).astype(np.int64)
        self.recorded_k = np.concatenate([self.recorded_k, k])
        self._recorded = np.vstack([self._recorded, np.asarray(states, float)])
        latest = int(k.max())
        self.last_recorded_k = (latest if self.last_recorded_k is None
                                else max(latest, self.last_recorded_k))

    def start_at(self, time_s):
        """Start the grid at a sample's stamp, unless a recorded state has started it."""
        if self.t0_ns is None:
            self.t0_ns = s_to_ns(time_s)

    @property
    def latest_s(self):
        """Return the latest stamp every input given so far has (the grid is known to it)."""
        ends = [h.last_time for h in self.samples.values() if len(h)]
        return min(ends) if ends else -math.inf

    def advance(self, until_s):
        """Simulate the grid up to `until_s`, into the sink."""
        if self.t0_ns is None:
            return
        t0 = ns_to_s(self.t0_ns)
        k_end = steps_due(float(until_s), t0, self.dt)
        k0 = self.k
        if k_end <= k0:
            return
        grid = ns_to_s(self.t0_ns + self.dt_ns * np.arange(k0, k_end + 1, dtype=np.int64))
        tracks = {topic: (h.times_s, h.values) for topic, h in self.samples.items()}
        if self.built.full_vehicle:
            u = wheel_inputs_on_grid(grid, self.model.vehicle, self.road_speed_m_per_s,
                                     *(tracks[topic] for topic in self.built.topics),
                                     speed=tracks.get('road_speed'))
        else:
            u = inputs_on_grid(grid, *tracks['road_profile'], *tracks['lateral_acceleration'])
        if self.actuation is not None:
            u[0, N_EXCITATION_INPUTS:] = self.actuation.applied
            for j in range(1, len(grid)):
                u[j, N_EXCITATION_INPUTS:] = self.actuation.step(grid[j - 1])
        if self.x is None:
            self.x = self.model.static_state(u[0])
        x = self.modal.run(self.x, u)
        self.x, self.k = x[-1], k_end
        x, u, grid = x[1:], u[1:], grid[1:]
        # The recorded states on this stretch of grid (of one index, the latest recorded).
        inside = (self.recorded_k > k0) & (self.recorded_k <= k_end)
        if inside.any():
            matched = np.flatnonzero(inside)
            k = self.recorded_k[matched]
            _, last = np.unique(k[::-1], return_index=True)
            matched = matched[len(k) - 1 - last]
            keys = self.deviation.keys
            rows = self.recorded_k[matched] - (k0 + 1)
            self.deviation.add_rows(self._recorded[matched],
                                    self.model.system.output(x[rows], u[rows], outputs=keys),
                                    keys)
        ahead = self.recorded_k > k_end   # those behind the grid's start are never compared
        self.recorded_k, self._recorded = self.recorded_k[ahead], self._recorded[ahead]
        if self.sink.reports:
            self.sink.add(grid, u, x, self.built.metric_outputs(x, u), self.built)
        # Keep what grid times >= grid[-1] need: a full vehicle's road (and speed) under its
        # front wheels as far back as its rear axle meets them.
        memory = 0.0
        if self.built.full_vehicle and self.road_speed_m_per_s is not None:
            memory = road_memory_s(self.model.vehicle, self.road_speed_m_per_s,
                                   tracks.get('road_speed'), float(grid[-1]))
        for topic, history in self.samples.items():
            history.forget_before(grid[-1] - (memory if topic in ('road_profile', 'road_speed')
                                              else 0.0))


def _steps_before_ticks(sim, now_s):
    """
    Return the steps since the grid's origin before each tick at `now_s`, and after the last.

    `ClockedSimulation.advance_to`'s recurrence k' = k + max(due(now, t(k)), 0), solved for all
    ticks at once: from a guess, each pass settles at least the next tick, and the ticks of a
    block settle in a pass or two. None where a tick would overrun (more than max_substeps).
    """
    origin, dt_ns, dt, k0 = sim._origin_ns, sim.dt_ns, sim.dt_s, sim._steps_since_origin
    before = np.full(len(now_s) + 1, k0, np.int64)
    before[1:] += np.maximum.accumulate(np.maximum(steps_due(now_s, ns_to_s(origin + k0 * dt_ns),
                                                             dt), 0))
    for _ in range(len(now_s) + 2):
        due = steps_due(now_s, ns_to_s(origin + before[:-1] * dt_ns), dt)
        settled = np.concatenate([[k0], k0 + np.cumsum(np.maximum(due, 0))])
        if np.array_equal(settled, before):
            break
        before = settled
    return None if np.any(due > sim.max_substeps) else before


def _known_interpolant(times, values, known, at_s):
    """
    Return (value, slope) rows of a track at each time of `at_s`, knowing its first `known`.

    The rule of `engine.clocked.SampleTrack.along` with the same arithmetic: zero before the
    first sample, the last known one held from its time on (slope zero), else the segment's
    value a + k (t - t0) with k = (b - a) / (t1 - t0).
    """
    value = np.zeros((len(at_s), values.shape[1]))
    slope = np.zeros_like(value)
    if not len(times):
        return value, slope
    last = np.maximum(known - 1, 0)
    held = (known > 0) & (at_s >= times[last])
    i = np.searchsorted(times, at_s, side='right') - 1
    inside = (known > 0) & ~held & (i >= 0)
    value[held] = values[last[held]]
    j = i[inside]
    k = (values[j + 1] - values[j]) / (times[j + 1] - times[j])[:, None]
    slope[inside] = k
    value[inside] = values[j] + k * (at_s[inside] - times[j])[:, None]
    return value, slope


def _first_accepted(checked_by_topic):
    """Return the first accepted sample's (row, stamp) of {topic: (rows, CheckedBatch)}."""
    # (The first in file order: the report's time 0, and the as-stamped grid's origin unless
    # a recorded state comes before it.)
    first = None
    for rows, checked in checked_by_topic.values():
        ok = np.flatnonzero(checked.accepted)
        if len(ok) and (first is None or rows[ok[0]] < first[0]):
            first = (int(rows[ok[0]]), float(checked.time_s[ok[0]]))
    return first


def replay_block(session, as_run, as_stamped, sink, inputs, ticks, imu):
    """
    Replay one block of a recording.

    Its inputs are checked at once, and applied as run (those between two ticks before the
    later tick) or all at once (as stamped only, without as run).
    """
    checked = {topic: (rows, session.check(batch, log_ns * 1e-9))
               for topic, (rows, log_ns, batch) in inputs.items()}
    for _, c in checked.values():
        as_stamped.add(c)
    first = _first_accepted(checked)
    if first is not None and sink.origin_s is None:
        sink.origin_s = first[1]
    if first is not None and (not len(ticks.rows) or first[0] < ticks.rows[0]):
        as_stamped.start_at(first[1])
    as_stamped.add_recorded(ticks.stamp_ns, ticks.states)
    if as_run is None:
        for _, c in checked.values():
            session.apply(c)
        session.keep_latest_only()   # it never steps: memory flat in the file's length
        return
    if not as_run.ticks_at_once(checked, ticks):
        _tick_by_tick(session, as_run, checked, ticks)
    as_run.imu.add(1, *imu)


def _tick_by_tick(session, as_run, checked, ticks):
    """Apply a block's samples between its ticks and step each tick, as the node did."""
    bounds = {topic: np.searchsorted(rows, ticks.rows) for topic, (rows, _) in checked.items()}
    start = dict.fromkeys(checked, 0)
    for j in range(len(ticks.rows) + 1):
        for topic, (rows, c) in checked.items():
            end = int(bounds[topic][j]) if j < len(ticks.rows) else len(rows)
            if end > start[topic]:
                session.apply(c, slice(start[topic], end))
                start[topic] = end
        if j < len(ticks.rows):
            as_run.tick(int(ticks.log_ns[j]) * 1e-9, int(ticks.stamp_ns[j]),
                        tuple(ticks.states[j].tolist()))
