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

from ..analysis.metrics import OUTPUTS
from ..engine.acceptance import ACTUATOR_OF_TOPIC, InputLimits, RoadSample
from ..engine.actuators import Actuation
from ..engine.clocked import inputs_on_grid, NS_PER_S, ns_to_s, s_to_ns, SampleHistory
from ..engine.imu import roll_plane_reading
from ..engine.session import model_from_parameters, setting
from ..physics.parameters import from_flat
from ..physics.roll_plane import N_EXCITATION_INPUTS
from ..physics.stepping import ModalFilter
from ..recording import metadata as keys


class Deviation:
    """The largest differences of a re-simulation from the recorded sprung odometry."""

    KEYS = ('sprung_y_m', 'sprung_z_m', 'sprung_roll_rad')

    def __init__(self):
        self.largest = dict.fromkeys(self.KEYS, 0.0)
        self.peak = dict.fromkeys(self.KEYS, 0.0)
        self.compared = 0

    def add(self, recorded, y, names):
        """Compare one recorded (y, z, roll) with the re-simulated outputs `y` (of `names`)."""
        for key, r in zip(self.KEYS, recorded):
            self.largest[key] = max(self.largest[key], abs(r - y[names.index(key)]))
            self.peak[key] = max(self.peak[key], abs(r))
        self.compared += 1

    def summary(self):
        """Return the largest deviations, absolute and relative to the recorded peaks."""
        out = {k: float(v) for k, v in self.largest.items()}
        out.update({f'{k}_relative': float(self.largest[k] / self.peak[k]) if self.peak[k]
                    else 0.0 for k in self.KEYS})
        out['states_compared'] = self.compared
        return out


class ImuDeviation:
    """
    The re-made IMU samples against the recorded `imu` messages, matched by stamp.

    Each side's samples come in stamp order; one older than the other side's newest that found
    no match never will, and is counted as unmatched.
    """

    def __init__(self):
        self.pending = ({}, {})   # re-made, recorded: stamp ns -> (rate x, force y, force z)
        self.unmatched = [0, 0]
        self.compared = 0
        self.rate_rad_per_s = self.force_m_per_s2 = 0.0

    def add(self, side, stamps_ns, readings):
        """Take samples of one side (0: re-made, 1: recorded): stamps (ns), rows of 3."""
        mine, other = self.pending[side], self.pending[1 - side]
        for stamp, reading in zip(stamps_ns, readings):
            match = other.pop(stamp, None)
            if match is None:
                mine[stamp] = reading
                continue
            self.compared += 1
            self.rate_rad_per_s = max(self.rate_rad_per_s, abs(reading[0] - match[0]))
            self.force_m_per_s2 = max(self.force_m_per_s2, abs(reading[1] - match[1]),
                                      abs(reading[2] - match[2]))
        if len(stamps_ns):
            newest = stamps_ns[-1]
            for stamp in [t for t in other if t < newest]:
                del other[stamp]
                self.unmatched[1 - side] += 1

    def summary(self):
        """Return the largest differences and the counts."""
        return {'angular_velocity_rad_per_s': self.rate_rad_per_s,
                'specific_force_m_per_s2': self.force_m_per_s2,
                'samples_compared': self.compared,
                'remade_unmatched': self.unmatched[0] + len(self.pending[0]),
                'recorded_unmatched': self.unmatched[1] + len(self.pending[1])}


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
        self.imu = ImuDeviation()
        self.imu_recorded = False
        self.step_s, self.sink = step_s, sink
        self.deviation = Deviation()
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
        samples = session.take_imu_samples()
        if samples and self.imu_recorded:
            self.imu.add(0, [t for t, _, _ in samples],
                         [roll_plane_reading(rate, force) for _, rate, force in samples])
        self.deviation.add(recorded, session.output_vector(), session.built.names)
        self._take_stepper_notes()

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
            vehicle, options = from_flat(params)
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
        built = self.session.built
        nx = built.model.n_states
        for x0, u0, rows, times, states in self._segments:
            rows, times = np.vstack(rows), np.concatenate(times)
            if states:
                x = np.vstack(states)
            else:
                if x0 is None and len(self._x_last) != nx:
                    x0 = built.model.static_state(u0)   # a new model of another order
                x = self._modal.run(self._x_last if x0 is None else x0,
                                    np.vstack([u0, rows]))[1:]
            self._x_last = x[-1]
            self.sink.add(ns_to_s(times), rows, x, built.system.output(x, rows, outputs=OUTPUTS),
                          built)
        self._segments = []


class AsStamped:
    """
    The recording re-simulated as an ideal run would have gone: every sample at its stamp.

    The samples are those the session accepted (the same checks); the step grid is the node's
    (its first state's stamp plus k steps, in integer ns).
    """

    def __init__(self, built, dt, sink, actuators):
        self.built, self.dt, self.sink = built, dt, sink
        self.model, self.modal = built.model, built.record_runner()
        self.dt_ns = int(round(dt * NS_PER_S))
        self.samples = {'road_profile': SampleHistory(len(RoadSample._fields)),
                        'lateral_acceleration': SampleHistory(1)}
        # The actuators follow their commands along the grid, each step from its start.
        self.actuation = (Actuation(actuators, dt) if actuators.enabled
                          else None)
        self.deviation = Deviation()
        self.t0_ns = None
        self.k = 0
        self.x = None
        self.recorded = {}   # grid index -> recorded (y, z, roll)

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
        self.recorded.update(zip(k.tolist(), map(tuple, np.asarray(states).tolist())))

    def start_at(self, time_s):
        """Start the grid at a sample's stamp, unless a recorded state has started it."""
        if self.t0_ns is None:
            self.t0_ns = s_to_ns(time_s)

    @property
    def latest_s(self):
        """Return the latest stamp on both inputs (the grid can be filled up to it)."""
        ends = [h.last_time for h in self.samples.values() if len(h)]
        return min(ends) if len(ends) == 2 else (ends[0] if ends else -math.inf)

    def advance(self, until_s):
        """Simulate the grid up to `until_s`, into the sink."""
        if self.t0_ns is None:
            return
        t0 = ns_to_s(self.t0_ns)
        k_end = int(math.floor((until_s - t0) / self.dt + 1e-9))
        k0 = self.k
        if k_end <= k0:
            return
        grid = ns_to_s(self.t0_ns + self.dt_ns * np.arange(k0, k_end + 1, dtype=np.int64))
        road, lateral = self.samples['road_profile'], self.samples['lateral_acceleration']
        u = inputs_on_grid(grid, road.times_s, road.values, lateral.times_s, lateral.values)
        if self.actuation is not None:
            u[0, N_EXCITATION_INPUTS:] = self.actuation.applied
            for j in range(1, len(grid)):
                u[j, N_EXCITATION_INPUTS:] = self.actuation.step(grid[j - 1])
        if self.x is None:
            self.x = self.model.static_state(u[0])
        x = self.modal.run(self.x, u)
        self.x, self.k = x[-1], k_end
        x, u, grid = x[1:], u[1:], grid[1:]
        y = self.model.system.output(x, u, outputs=OUTPUTS)
        for j, k in enumerate(range(k0 + 1, k_end + 1)):
            if k in self.recorded:
                self.deviation.add(self.recorded.pop(k), y[j], OUTPUTS)
        self.sink.add(grid, u, x, y, self.built)
        for history in self.samples.values():   # keep what grid times >= grid[-1] need
            history.forget_before(grid[-1])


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
    as_run.imu.add(1, imu[0].tolist(), imu[1].tolist())
