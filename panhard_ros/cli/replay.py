"""
panhard-replay: re-simulate an MCAP recording offline and report ride and handling figures.

Reads the recording as a stream (complete or torn), takes its road profile and lateral acceleration
(the topics and message types are options, so any MCAP with these inputs will do) and re-simulates
them with the recorded parameters (or --params): as run (`AsRun`: through the node's own
simulation session, at the recorded clock readings, with the recorded events) where the recording
allows it, and as stamped (`AsStamped`: every sample at its stamp) always; both are compared with
the recorded sprung odometry. The report (`Report`) follows the chosen one: DIR/summary.json
(figures, units in the key names), DIR/timeseries.csv (100 Hz), DIR/psd.csv and PNG plots, and a
summary table on stdout.
"""

import argparse
from collections import Counter
import csv
import json
import math
from pathlib import Path
import shutil
import sys
import tempfile
from typing import NamedTuple

from mcap.records import Channel, Metadata, Schema
import numpy as np
import yaml

from ..analysis.compare import lift_offs
from ..analysis.frequency_response import transfer_matrix
from ..analysis.ride import SignalFigures, StreamingWelch, WeightedSignal
from ..engine.acceptance import (
    ACTUATOR_OF_TOPIC,
    batch_from_messages,
    command_batch,
    COMMAND_FIELDS,
    InputLimits,
    lateral_batch,
    LATERAL_FIELDS,
    road_batch,
    RoadSample,
    SampleBatch,
    stamp_to_ns,
)
from ..engine.actuators import Actuation, ActuatorSettings
from ..engine.clocked import inputs_on_grid, NS_PER_S, ns_to_s, s_to_ns, SampleHistory
from ..engine.imu import ImuSettings, message_reading, roll_plane_reading, StrapdownImu
from ..engine.session import build_model, LOG_TIMES, setting, SimulationSession
from ..physics import parameters
from ..physics.nonlinear import small_motion_limit
from ..physics.roll_plane import load_transfer_ratio, N_EXCITATION_INPUTS, N_INPUTS
from ..physics.stepping import ModalFilter, TeeStepper
from ..recording.cdr import decode_block
from ..recording.reader import check_mcap, iter_records, MessageBlock, NotMcapError, ReadReport

PROGRESS_MIN_BYTES = 20_000_000   # progress lines for files that take more than a second
FIGURE_SIGNALS = (
    ('sprung_roll_rad', 'sprung_roll'),
    ('sprung_ay_m_per_s2', 'sprung_lateral_acceleration'),
    ('sprung_az_m_per_s2', 'sprung_vertical_acceleration'),
    ('sprung_aroll_rad_per_s2', 'sprung_roll_acceleration'),
)
PSD_SIGNALS = ('sprung_roll_rad', 'sprung_ay_m_per_s2', 'sprung_az_m_per_s2')
CSV_COLUMNS = ('time_s', 'road_left_m', 'road_right_m', 'lateral_acceleration_m_per_s2',
               'sprung_roll_rad', 'sprung_y_m', 'sprung_ay_m_per_s2', 'sprung_az_m_per_s2',
               'load_transfer_ratio', 'roll_centre_y_m', 'roll_centre_z_m', 'stamp_s')
CSV_ROW = '%.6f' + ',%.9g' * (len(CSV_COLUMNS) - 2) + ',%.6f\r\n'


class Report:
    """
    The figures, CSV rows and PSD input of a re-simulation, from the first input sample on.

    `add(grid_s, u, y)` takes consecutive steps (times, input rows, rows of the OUTPUTS); what
    comes before `origin_s` (the idle time before the excitation) is left out.
    """

    # The outputs a report reads (and a deviation compares), evaluated only these.
    OUTPUTS = ('sprung_roll_rad', 'sprung_y_m', 'sprung_z_m', 'sprung_ay_m_per_s2',
               'sprung_az_m_per_s2', 'sprung_aroll_rad_per_s2', 'tyre_left', 'tyre_right')

    def __init__(self, out, dt, vehicle, table, threshold):
        fs = 1.0 / dt
        self.dt, self.threshold, self.table, self.vehicle = dt, threshold, table, vehicle
        self.index = {n: i for i, n in enumerate(self.OUTPUTS)}
        self.figures = {key: SignalFigures(fs) for _, key in FIGURE_SIGNALS}
        self.weighted = {'lateral_Wd': WeightedSignal('Wd', fs),
                         'vertical_Wk': WeightedSignal('Wk', fs)}
        self.welch = StreamingWelch(N_INPUTS + len(PSD_SIGNALS), fs,
                                    segment=int(round(8.0 * fs)))
        self.ltr_peak = self.ltr_above_s = self.lift_off_s = 0.0
        self.min_tyre_force_n = math.inf
        self.lift_offs = 0
        self._off = np.zeros(2, bool)   # each side off the road at the last step
        self.rc_min, self.rc_max = np.full(2, np.inf), np.full(2, -np.inf)
        self.origin_s = None
        self.steps = 0
        self.decimate = max(1, int(round(0.01 / dt)))
        self._file = open(out / 'timeseries.csv', 'w', newline='')
        csv.writer(self._file).writerow(CSV_COLUMNS)

    def add(self, grid_s, u, y):
        """Take consecutive steps: their times (s), input rows and output rows (of OUTPUTS)."""
        if self.origin_s is None:
            return
        first = int(np.searchsorted(grid_s, self.origin_s - 1e-9))
        grid_s, u, y = grid_s[first:], u[first:], y[first:]
        if not len(grid_s):
            return
        index = self.index
        for name, key in FIGURE_SIGNALS:
            self.figures[key].add(y[:, index[name]])
        self.weighted['lateral_Wd'].add(y[:, index['sprung_ay_m_per_s2']])
        self.weighted['vertical_Wk'].add(y[:, index['sprung_az_m_per_s2']])
        self.welch.add(np.hstack([u, y[:, [index[n] for n in PSD_SIGNALS]]]))
        left, right = y[:, index['tyre_left']], y[:, index['tyre_right']]
        ltr = load_transfer_ratio(left, right)
        self.ltr_peak = max(self.ltr_peak, float(np.abs(ltr).max()))
        self.ltr_above_s += float(np.count_nonzero(np.abs(ltr) > self.threshold)) * self.dt
        # Off the road: the linear model's force below zero, the nonlinear model's zero.
        off = np.column_stack([left <= 0, right <= 0])
        self.lift_off_s += float(np.count_nonzero(off.any(axis=1))) * self.dt
        self.lift_offs += lift_offs(off, self._off)
        self._off = off[-1]
        self.min_tyre_force_n = min(self.min_tyre_force_n, float(left.min()), float(right.min()))
        rc = self.table.centres(-self.vehicle.sprung_mass_kg * y[:, index['sprung_ay_m_per_s2']])
        self.rc_min = np.minimum(self.rc_min, rc.min(axis=0))
        self.rc_max = np.maximum(self.rc_max, rc.max(axis=0))
        start = (self.decimate - self.steps % self.decimate) % self.decimate
        self.steps += len(grid_s)
        j = slice(start, None, self.decimate)
        table = np.column_stack([
            grid_s[j] - self.origin_s, u[j, 0], u[j, 1], u[j, 4],
            y[j, index['sprung_roll_rad']], y[j, index['sprung_y_m']],
            y[j, index['sprung_ay_m_per_s2']], y[j, index['sprung_az_m_per_s2']], ltr[j],
            rc[j, 0], rc[j, 1], grid_s[j]])
        self._file.write(''.join(CSV_ROW % tuple(row) for row in table.tolist()))

    def close(self):
        """Finish the CSV file."""
        self._file.close()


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
        out = dict(self.largest)
        out.update({f'{k}_relative': (self.largest[k] / self.peak[k] if self.peak[k] else 0.0)
                    for k in self.KEYS})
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
    step by step for `report`. With the recorded IMU on, its samples are re-made (`imu`, against
    the recorded ones once `imu_recorded` is set).
    """

    def __init__(self, built, limits, max_substeps, step_s, hold, report, actuators,
                 imu_settings):
        self.session = SimulationSession(built, limits, max_substeps,
                                         stepper_class=TeeStepper, keep_states=True,
                                         actuators=actuators)
        self.imu = ImuDeviation()
        self.imu_recorded = False
        if imu_settings.rate_hz > 0.0:
            self.session.set_imu(StrapdownImu(imu_settings))
        self.step_s, self.hold, self.report = step_s, hold, report
        self.deviation = Deviation()
        self.tick_mismatches = 0
        self.applied = Counter()   # the recorded events applied, by kind
        # closed: [x0 (None: go on from the last), u0, rows, times, states (nonlinear)]
        self._segments = []
        self._open = None
        self._x_last = None
        self._modal = built.record_runner()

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
        if name == 'panhard_ros/event':
            kind = values.get('kind')
            if kind == 'reset':
                session.reset()
            elif kind in ('pause', 'resume'):
                session.paused = kind == 'pause'
            self.applied[kind] += 1
            self._take_stepper_notes()
        elif name == 'panhard_ros/parameters':
            params = yaml.safe_load(values['parameters_yaml'])
            vehicle, options = vehicle_from_recorded(params)
            limits = InputLimits.from_parameters(params)
            built = build_model(vehicle, options, self.step_s, self.hold,
                                limits.max_lateral_acceleration_m_per_s2, session.actuators)
            self.run(final=True)   # what came before, with the model it ran on
            session.limits = limits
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
        Run the noted inputs through the modal filter into the report (all if final).

        A nonlinear stepper noted its states: they go to the report as they are.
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
            self.report.add(ns_to_s(times), rows,
                            built.system.output(x, rows, outputs=Report.OUTPUTS))
        self._segments = []


class AsStamped:
    """
    The recording re-simulated as an ideal run would have gone: every sample at its stamp.

    The samples are those the session accepted (the same checks); the step grid is the node's
    (its first state's stamp plus k steps, in integer ns).
    """

    def __init__(self, model, modal, dt, report, actuators):
        self.model, self.modal, self.dt, self.report = model, modal, dt, report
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
        """Simulate the grid up to `until_s`, into the report."""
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
        y = self.model.system.output(x, u, outputs=Report.OUTPUTS)
        for j, k in enumerate(range(k0 + 1, k_end + 1)):
            if k in self.recorded:
                self.deviation.add(self.recorded.pop(k), y[j], Report.OUTPUTS)
        self.report.add(grid, u, y)
        for history in self.samples.values():   # keep what grid times >= grid[-1] need
            history.forget_before(grid[-1])


def recorded_parameters(report):
    """All recorded node parameters (name -> value) from the first parameters record, or {}."""
    records = report.metadata.get('panhard_ros/parameters')
    return yaml.safe_load(records[0]['parameters_yaml']) if records else {}


def vehicle_from_recorded(values):
    """(VehicleParameters, ModelOptions) from recorded node parameters."""
    nested = {'vehicle': {}, 'model': {}}
    for name, value in values.items():
        section, _, key = name.partition('.')
        if section in nested:
            nested[section][key] = value
    return parameters.from_mapping(nested)


def _positive(text):
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f'{text}: must be a number > 0')
    return value


class ReplayError(Exception):
    """The input cannot be replayed: the message says why; exit code 2."""


def main(argv=None):
    """Entry point of `panhard-replay` / `lib/panhard_ros/replay`: 0, or 2 with one line why."""
    ap = _arguments()
    args = ap.parse_args(argv)
    out = args.out or args.file.with_name(args.file.stem + '_replay')
    try:
        if not args.file.is_file():
            raise ReplayError(f'no file {args.file}')
        if args.params and not args.params.is_file():
            raise ReplayError(f'--params {args.params}: no such file')
        check_mcap(args.file)
        # Everything is written to a folder beside `out` and moved there at the end: an error
        # leaves no empty or half-written report.
        out.parent.mkdir(parents=True, exist_ok=True)
        work = Path(tempfile.mkdtemp(prefix=f'.{out.name}.', dir=out.parent))
        try:
            summary = _replay(args, work)
            out.mkdir(exist_ok=True)
            for item in work.iterdir():
                item.replace(out / item.name)
        finally:
            shutil.rmtree(work, ignore_errors=True)
    except (ReplayError, NotMcapError, parameters.ParameterError) as exc:
        print(f'panhard-replay: {exc}', file=sys.stderr)
        return 2
    _print_summary(args, summary, out)
    return 0


def _arguments():
    ap = argparse.ArgumentParser(prog='panhard-replay', description=__doc__.split('\n')[1])
    ap.add_argument('file', type=Path, help='MCAP recording')
    ap.add_argument('--params', type=Path, help='parameters YAML (default: those recorded)')
    ap.add_argument('--out', type=Path, help='output folder (default: <file stem>_replay)')
    recorded = ' (default: as the recording names it, else %s)'
    ap.add_argument('--road-topic', help='the road profile' + recorded % '/road_profile')
    ap.add_argument('--lateral-topic',
                    help='the lateral acceleration' + recorded % '/lateral_acceleration')
    ap.add_argument('--odometry-topic', help='the sprung odometry, compared with'
                    + recorded % "/sprung/odometry in the recording node's namespace")
    ap.add_argument('--imu-topic', help='the recorded IMU, re-made as run and compared'
                    + recorded % 'beside --odometry-topic')
    ap.add_argument('--step', type=_positive,
                    help='integration step, s (default: recorded, or 1 ms)')
    ap.add_argument('--window', type=_positive, default=20.0,
                    help='seconds simulated per chunk')
    ap.add_argument('--as-stamped', action='store_true',
                    help='re-simulate each sample at its stamp (an ideal run) instead of as the '
                         'node ran it; both deviations are reported either way')
    return ap


def recorded_topics(first_record) -> dict:
    """
    Return the recording node's topics (sim_node's key -> resolved name) from its first record.

    A recording that lists them gives them as the node resolved them (namespace and remaps); an
    older one gives its node's name: its outputs are taken in that namespace, its inputs at the
    root.
    """
    if 'topics_yaml' in first_record:
        return yaml.safe_load(first_record['topics_yaml'])
    namespace = first_record.get('node', '').rpartition('/')[0]
    return {'sprung_odom': f'{namespace}/sprung/odometry', 'imu': f'{namespace}/imu'}


def resolve_topics(args, topics):
    """Fill the topic options not given from the recording's `topics` (see recorded_topics)."""
    args.road_topic = args.road_topic or topics.get('road_profile', '/road_profile')
    args.lateral_topic = args.lateral_topic or topics.get('lateral_acceleration',
                                                          '/lateral_acceleration')
    args.odometry_topic = args.odometry_topic or topics.get('sprung_odom', '/sprung/odometry')
    if not args.imu_topic:
        namespace, sprung, _ = args.odometry_topic.rpartition('/sprung/')
        args.imu_topic = topics.get('imu', f'{namespace if sprung else ""}/imu')


def _replay(args, out):
    """Re-simulate args.file, write the report files into `out`; return the summary."""
    from mcap_ros2.decoder import DecoderFactory

    # The parameters record comes first in our files: read up to the first messages for it.
    report = ReadReport()
    records = iter_records(args.file, report)
    head = []
    for item in records:
        head.append(item)
        if isinstance(item, MessageBlock):
            break
    recorded = recorded_parameters(report)
    if args.params:
        vehicle, options = parameters.load(args.params)
    elif recorded:
        vehicle, options = vehicle_from_recorded(recorded)
    else:
        vehicle, options = parameters.VehicleParameters(), parameters.ModelOptions()
    limits = InputLimits.from_parameters(recorded)
    dt = args.step or setting(recorded, 'integration.step_s')
    hold = setting(recorded, 'integration.hold')
    actuators = ActuatorSettings.from_parameters(recorded)
    built = build_model(vehicle, options, dt, hold, limits.max_lateral_acceleration_m_per_s2,
                        actuators)
    # As run needs the node's clock readings (recordings that log them) and its step.
    first_record = (report.metadata.get('panhard_ros/parameters') or [{}])[0]
    topics = recorded_topics(first_record)
    resolve_topics(args, topics)
    as_run_possible = (first_record.get('log_times') == LOG_TIMES and not args.params
                       and args.step is None)
    mode = 'as_stamped' if args.as_stamped or not as_run_possible else 'as_run'
    out_report = Report(out, dt, vehicle, built.table,
                        setting(recorded, 'rollover.ltr_warning_threshold'))
    as_run = (AsRun(built, limits, setting(recorded, 'integration.max_substeps_per_tick'), dt,
                    hold, out_report if mode == 'as_run' else _NoReport, actuators,
                    ImuSettings.from_parameters(recorded))
              if as_run_possible else None)
    # The session that accepts the samples: the as-run one, or one of its own.
    session = (as_run.session if as_run is not None
               else SimulationSession(built, limits, actuators=actuators))
    as_stamped = AsStamped(built.model, built.record_runner(), dt,
                           out_report if mode == 'as_stamped' else _NoReport, actuators)
    roles = {args.road_topic: 'road_profile', args.lateral_topic: 'lateral_acceleration',
             args.odometry_topic: 'odometry', args.imu_topic: 'imu'}
    roles.update({topics.get(topic, f'/{topic}'): topic for topic in session.command_topics})
    kinds = {topic: actuators.command_kind(actuator)
             for topic, actuator in session.command_topics.items()}
    reading = _Blocks(roles, DecoderFactory(), kinds)
    parameter_records = 0
    progress_next = 0.1
    for item in _chain(head, records):
        if isinstance(item, Metadata):   # in its place among the messages
            parameter_records += item.name == 'panhard_ros/parameters'
            if as_run is not None and (item.name != 'panhard_ros/parameters'
                                       or parameter_records > 1):
                as_run.metadata(item.name, dict(item.metadata))
            continue
        if not isinstance(item, MessageBlock):
            reading.add_record(item)
            continue
        if as_run is not None:
            as_run.imu_recorded = as_run.imu_recorded or reading.has_role('imu')
        _replay_block(session, as_run, as_stamped, out_report, *reading.decode(item))
        if as_stamped.t0_ns is not None and (as_stamped.latest_s - ns_to_s(as_stamped.t0_ns)
                                             - as_stamped.k * dt) > args.window:
            as_stamped.advance(as_stamped.latest_s)
            if as_run is not None:
                as_run.run()
        if (report.file_bytes >= PROGRESS_MIN_BYTES
                and report.bytes_read / report.file_bytes >= progress_next):
            print(f'  {100 * report.bytes_read / report.file_bytes:3.0f} % read, '
                  f'{as_stamped.k * dt:.1f} s simulated', file=sys.stderr)
            while progress_next <= report.bytes_read / report.file_bytes:
                progress_next += 0.1
    if mode == 'as_run' and as_run.deviation.compared == 0:
        out_report.close()
        seen = ', '.join(sorted(reading.topics_seen)) or 'none'
        raise ReplayError(f'{args.file}: no recorded sim_node ticks on {args.odometry_topic} to '
                          f'replay as run (topics in the file: {seen}; --odometry-topic names '
                          'another, --as-stamped re-simulates without them)')
    if out_report.origin_s is None:
        out_report.close()
        seen = ', '.join(sorted(reading.topics_seen)) or 'none'
        rejected = sum(sum(c.values()) for c in session.rejected.values())
        detail = (f'; all {rejected} input samples rejected '
                  f'({ {k: dict(v) for k, v in session.rejected.items() if v} })'
                  if rejected else '')
        raise ReplayError(f'{args.file}: no input samples on {args.road_topic} or '
                          f'{args.lateral_topic}{detail} (topics in the file: {seen}; '
                          f'--road-topic and --lateral-topic choose others)')
    last = max([as_stamped.latest_s] + [ns_to_s(as_stamped.t0_ns) + k * dt
                                        for k in as_stamped.recorded])
    as_stamped.advance(last)
    if as_run is not None:
        as_run.run(final=True)
    out_report.close()
    return _finish(args, out, report, recorded, options, dt, mode, session, out_report,
                   as_run, as_stamped)


class Ticks(NamedTuple):
    """The recorded sprung odometry of a block: rows, log times (ns), stamps (ns), states."""

    rows: np.ndarray
    log_ns: np.ndarray
    stamp_ns: np.ndarray
    states: np.ndarray   # (n, 3): y (m), z (m), roll (rad)


class _Blocks:
    """
    A recording's message blocks decoded for the replay, one block at a time.

    The inputs come as a SampleBatch each (with their rows and log times), the recorded sprung
    odometry as Ticks.
    """

    def __init__(self, roles, factory, command_kinds):
        self.roles, self.factory, self.command_kinds = roles, factory, command_kinds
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
                                  np.empty(0, np.int64), np.empty((0, 3)))
        imu = (np.empty(0, np.int64), np.empty((0, 3)))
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
                                    self.command_kinds.get(role)))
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
ODOMETRY_FIELDS = ('position.y', 'position.z', 'orientation.x', 'orientation.w')


def _pose_field(msg, name):
    part, axis = name.split('.')
    return getattr(getattr(msg.pose.pose, part), axis)


def _recorded_states(y, z, qx, qw):
    """Return recorded (y, z, roll) rows from the odometry's position and quaternion (roll)."""
    return np.column_stack([y, z, 2 * np.arctan2(qx, qw)])


def _parts(role, type_name, decoded, rows, command_kind=None):
    """
    Pieces of a role's batch: (positions among `rows`, SampleBatch or stamps and states).

    An actuator's command topic gives commands of `command_kind`.
    """
    parts = []
    for group in decoded.groups:
        where = np.searchsorted(rows, group.rows)
        if role == 'road_profile':
            batch = road_batch(group.sec, group.nanosec, group.template.name,
                               group.runs['position'], group.runs['velocity'])
        elif role in ACTUATOR_OF_TOPIC:
            field = COMMAND_FIELDS[command_kind][0]
            batch = command_batch(role, command_kind, group.sec, group.nanosec,
                                  group.template.name, group.runs[field])
        elif role == 'lateral_acceleration' and type_name in LATERAL_FIELDS:
            batch = lateral_batch(group.sec, group.nanosec,
                                  group.field(LATERAL_FIELDS[type_name]), type_name)
        else:
            parts.append((where, group.sec * NS_PER_S + group.nanosec, _recorded_states(
                *(group.field(f'pose.pose.{name}') for name in ODOMETRY_FIELDS))))
            continue
        parts.append((where, batch))
    if decoded.singles:
        where = np.searchsorted(rows, [row for row, _ in decoded.singles])
        msgs = [msg for _, msg in decoded.singles]
        if role == 'imu':
            stamp_ns = np.array([stamp_to_ns(m.header.stamp) for m in msgs], np.int64)
            readings = np.array([message_reading(m) for m in msgs]).reshape(-1, 3)
            parts.append((where, stamp_ns, readings))
        elif role == 'odometry':
            stamp_ns = np.array([stamp_to_ns(m.header.stamp) for m in msgs], np.int64)
            fields = np.array([[_pose_field(m, name) for name in ODOMETRY_FIELDS] for m in msgs])
            parts.append((where, stamp_ns, _recorded_states(*fields.T)))
        else:
            parts.append((where, batch_from_messages(role, msgs, type_name, command_kind)))
    return parts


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


def _replay_block(session, as_run, as_stamped, out_report, inputs, ticks, imu):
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
    if first is not None and out_report.origin_s is None:
        out_report.origin_s = first[1]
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


class _NoReport:
    """Where a re-simulation's steps go when the report is another's."""

    @staticmethod
    def add(grid_s, u, y):
        """Drop them."""


def _finish(args, out, report, recorded, options, dt, mode, session, out_report, as_run,
            as_stamped):
    """Predicted PSDs, summary.json and the plots; return the summary."""
    s = out_report.welch.csd()
    freq = out_report.welch.frequency_hz
    keep = (freq > 0) & (freq <= 30)
    # The nonlinear model has no transfer function: its small-motion limit predicts instead.
    linear = (small_motion_limit(session.model.params) if session.built.nonlinear
              else session.model)
    h, hnames = transfer_matrix(linear, freq[keep])
    psd_rows = []
    predicted = {}
    for i, name in enumerate(PSD_SIGNALS):
        hi = h[:, hnames.index(name), :]
        predicted[name] = np.einsum('fi,fij,fj->f', hi, s[keep][:, :N_INPUTS, :N_INPUTS],
                                    np.conj(hi)).real
    for j, f in enumerate(freq[keep]):
        row = {'frequency_hz': f}
        for i, name in enumerate(PSD_SIGNALS):
            row[f'{name}_measured_psd'] = s[keep][j, N_INPUTS + i, N_INPUTS + i].real
            row[f'{name}_predicted_psd'] = predicted[name][j]
        psd_rows.append(row)
    if psd_rows:
        with open(out / 'psd.csv', 'w', newline='') as f:
            w = csv.DictWriter(f, fieldnames=list(psd_rows[0]))
            w.writeheader()
            w.writerows(psd_rows)

    figures, weighted = out_report.figures, out_report.weighted
    reported_s = out_report.steps * dt
    deviation = (as_run if mode == 'as_run' else as_stamped).deviation.summary()
    summary = {
        'file': str(args.file), 'messages_read': report.messages, 'torn': report.torn,
        'bytes_read': report.bytes_read, 'bytes_skipped': report.bytes_skipped,
        'read_error': report.error,
        'rejected_inputs': {k: dict(v) for k, v in session.rejected.items() if v},
        'late_inputs': dict(session.late),
        'simulated_duration_s': as_stamped.k * dt, 'step_s': dt, 'model_dof': options.dof,
        'model_kind': options.kind,
        'psd_predicted_by': (
            "the linear 5-DOF model with the overturning moment (the nonlinear model's "
            'small-motion limit)' if options.kind == 'nonlinear' else 'the model replayed'),
        'parameters_from': str(args.params) if args.params else (
            'recording' if recorded else 'built-in defaults'),
        'replayed': mode,
        'replayed_note': (
            'as run: each sample applied when the node applied it, each tick at its clock'
            if mode == 'as_run' else
            'as stamped: each sample applied at its stamp (what an ideal run would give)'),
        'time_origin_stamp_s': out_report.origin_s,
        'time_origin': 'the first input sample: timeseries.csv time_s and every figure below '
                       'count from it (the idle time before the excitation is left out)',
        'reported_duration_s': reported_s,
        'max_deviation_from_recorded': deviation,
        'max_deviation_as_stamped': as_stamped.deviation.summary(),
        'max_deviation_as_run': as_run.deviation.summary() if as_run is not None else None,
        'tick_mismatches_as_run': as_run.tick_mismatches if as_run is not None else None,
        # The IMU samples re-made as run against the recorded `imu` (None: not recorded).
        'imu_deviation_as_run': (as_run.imu.summary() if as_run is not None
                                 and as_run.imu_recorded else None),
        'events_as_run': dict(as_run.applied) if as_run is not None else None,
        'peak_abs_load_transfer_ratio': out_report.ltr_peak,
        'time_above_ltr_threshold_s': out_report.ltr_above_s,
        'ltr_threshold': out_report.threshold,
        'time_with_tyre_lift_off_s': out_report.lift_off_s,
        'tyre_lift_offs': out_report.lift_offs,
        'min_tyre_force_n': out_report.min_tyre_force_n if out_report.steps else None,
        # The nonlinear model's lift-offs, landings and time off the road, per tyre.
        'tyre_contact_events': (
            (session.contact_counts() if mode == 'as_run' else as_stamped.modal.counts())
            if options.kind == 'nonlinear' else None),
        'roll_centre_y_range_m': [float(out_report.rc_min[0]), float(out_report.rc_max[0])],
        'roll_centre_z_range_m': [float(out_report.rc_min[1]), float(out_report.rc_max[1])],
    }
    units = {'sprung_roll': 'rad', 'sprung_lateral_acceleration': 'm_per_s2',
             'sprung_vertical_acceleration': 'm_per_s2', 'sprung_roll_acceleration': 'rad_per_s2'}
    for key, fig in figures.items():
        summary[f'{key}_rms_{units[key]}'] = fig.rms
        summary[f'{key}_peak_{units[key]}'] = fig.peak
    summary['sprung_roll_peak_deg'] = math.degrees(figures['sprung_roll'].peak)
    summary['sprung_roll_rms_deg'] = math.degrees(figures['sprung_roll'].rms)
    for key, ws in weighted.items():
        fig = ws.figures
        summary[f'iso2631_{key}_rms_m_per_s2'] = fig.rms
        summary[f'iso2631_{key}_crest_factor'] = fig.crest_factor
        summary[f'iso2631_{key}_vdv_m_per_s1_75'] = fig.vdv
        summary[f'iso2631_{key}_mtvv_m_per_s2'] = fig.mtvv
    (out / 'summary.json').write_text(json.dumps(summary, indent=2))
    _plots(out, psd_rows, rows_written=int(reported_s / (dt * out_report.decimate)) + 1,
           threshold=out_report.threshold)
    return summary


def _print_summary(args, summary, out):
    """Print the summary table of a replay."""
    print(f'{args.file}: {summary["messages_read"]} messages, '
          f'{summary["simulated_duration_s"]:.1f} s re-simulated '
          f'({summary["parameters_from"]} parameters)')
    if summary['torn']:
        print(f'  torn file: {summary["bytes_skipped"]} bytes at the end skipped '
              f'({summary["read_error"]})')
    print(f'  figures over the excitation, re-simulated {summary["replayed"].replace("_", " ")}: '
          f'{summary["reported_duration_s"]:.2f} s from the first input sample (stamp '
          f'{summary["time_origin_stamp_s"]:.6f} s = time 0); late inputs: '
          f'{summary["late_inputs"] or "none"}')

    def four(prefix):
        return (f'{summary[f"{prefix}_rms_m_per_s2"]:.3f} m/s^2, '
                f'{summary[f"{prefix}_crest_factor"]:.2f}, '
                f'{summary[f"{prefix}_vdv_m_per_s1_75"]:.3f} m/s^1.75, '
                f'{summary[f"{prefix}_mtvv_m_per_s2"]:.3f} m/s^2')
    rc_y, rc_z = summary['roll_centre_y_range_m'], summary['roll_centre_z_range_m']

    def deviation(dev):
        if dev is None:
            return 'not possible (the recording does not log the clock readings the node ran at)'
        return (f'y {dev["sprung_y_m"]:.3g} m, z {dev["sprung_z_m"]:.3g} m, roll '
                f'{dev["sprung_roll_rad"]:.3g} rad ({dev["states_compared"]} states)')
    rows = [
        ('sprung roll rms / peak', f'{summary["sprung_roll_rms_deg"]:.3f} / '
         f'{summary["sprung_roll_peak_deg"]:.3f} deg'),
        ('lateral acceleration rms / peak',
         f'{summary["sprung_lateral_acceleration_rms_m_per_s2"]:.3f} / '
         f'{summary["sprung_lateral_acceleration_peak_m_per_s2"]:.3f} m/s^2'),
        ('vertical acceleration rms / peak',
         f'{summary["sprung_vertical_acceleration_rms_m_per_s2"]:.3f} / '
         f'{summary["sprung_vertical_acceleration_peak_m_per_s2"]:.3f} m/s^2'),
        ('ISO 2631 Wd lateral: rms, CF, VDV, MTVV', four('iso2631_lateral_Wd')),
        ('ISO 2631 Wk vertical: rms, CF, VDV, MTVV', four('iso2631_vertical_Wk')),
        ('peak |LTR|, time above threshold',
         f'{summary["peak_abs_load_transfer_ratio"]:.3f}, '
         f'{summary["time_above_ltr_threshold_s"]:.2f} s (> {summary["ltr_threshold"]:g})'),
        ('roll centre y / z range', f'{rc_y[0]:.3f}..{rc_y[1]:.3f} / '
         f'{rc_z[0]:.3f}..{rc_z[1]:.3f} m (from the axle cg)'),
        *([] if summary['tyre_contact_events'] is None else [
            ('tyre lift-offs left / right, time off the road',
             f'{events["lift_offs_left"]} / {events["lift_offs_right"]}, '
             f'{events["airborne_left_s"]:.3f} / {events["airborne_right_s"]:.3f} s')
            for events in [summary['tyre_contact_events']]]),
        ('largest deviation from recorded, as run', deviation(summary['max_deviation_as_run'])),
        ('largest deviation, as stamped (ideal)',
         deviation(summary['max_deviation_as_stamped'])),
        *([] if summary['imu_deviation_as_run'] is None else [
            ('imu re-made as run, largest deviation',
             f'rate {imu["angular_velocity_rad_per_s"]:.3g} rad/s, specific force '
             f'{imu["specific_force_m_per_s2"]:.3g} m/s^2 ({imu["samples_compared"]} samples'
             + (f'; unmatched: {imu["remade_unmatched"]} re-made, '
                f'{imu["recorded_unmatched"]} recorded)'
                if imu['remade_unmatched'] or imu['recorded_unmatched'] else ')'))
            for imu in [summary['imu_deviation_as_run']]]),
    ]
    width = max(len(r[0]) for r in rows)
    for name, value in rows:
        print(f'  {name:<{width}}  {value}')
    print(f'  wrote {out}/summary.json, timeseries.csv, psd.csv and plots')


def _chain(first, rest):
    yield from first
    yield from rest


# Titles and units of the PSD plots: (title, PSD unit).
PSD_LABELS = {
    'sprung_roll_rad': ('sprung roll angle', 'rad^2/Hz'),
    'sprung_ay_m_per_s2': ('sprung lateral acceleration', '(m/s^2)^2/Hz'),
    'sprung_az_m_per_s2': ('sprung vertical acceleration', '(m/s^2)^2/Hz'),
}


def _plots(out, psd_rows, rows_written, threshold, max_points=20000):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    # Read the time series back thinned to at most max_points rows: memory stays bounded.
    stride = max(1, rows_written // max_points)
    with open(out / 'timeseries.csv', newline='') as f:
        rows = [r for i, r in enumerate(csv.DictReader(f)) if i % stride == 0]
    if rows:
        t = np.array([float(r['time_s']) for r in rows])
        fig, ax = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
        fig.suptitle('Re-simulated response over the excitation (time 0: first input sample)')
        ax[0].plot(t, np.degrees([float(r['sprung_roll_rad']) for r in rows]))
        ax[0].set(ylabel='sprung roll (deg)', title='sprung mass roll angle')
        ax[1].plot(t, [float(r['sprung_ay_m_per_s2']) for r in rows])
        ax[1].set(ylabel='lateral acc. (m/s^2)', title='sprung mass lateral acceleration')
        ax[2].plot(t, [float(r['load_transfer_ratio']) for r in rows], label='LTR')
        for sign in (1, -1):
            ax[2].axhline(sign * threshold, color='tab:red', linestyle='--', linewidth=1,
                          label=f'warning threshold |LTR| = {threshold:g}' if sign > 0 else None)
        ax[2].set(ylabel='LTR (-)', xlabel='time from the first input sample (s)',
                  title='lateral load transfer ratio (F_right - F_left) / (F_right + F_left)')
        ax[2].legend(loc='upper right')
        for a in ax:
            a.grid(True, alpha=0.3)
        fig.tight_layout()
        fig.savefig(out / 'timeseries.png', dpi=100)
        plt.close(fig)
    if psd_rows:
        f = np.array([r['frequency_hz'] for r in psd_rows])
        fig, ax = plt.subplots(1, len(PSD_SIGNALS), figsize=(13, 3.8))
        for a, name in zip(ax, PSD_SIGNALS):
            title, unit = PSD_LABELS[name]
            measured = [r[f'{name}_measured_psd'] for r in psd_rows]
            predicted = [r[f'{name}_predicted_psd'] for r in psd_rows]
            # Log scale where there is something to show (a signal the inputs do not excite
            # has a PSD of zero).
            plot = a.semilogy if max(measured + predicted) > 0 else a.plot
            plot(f, measured, label='re-simulated')
            plot(f, predicted, '--', label='model H S H^T')
            a.set(xlabel='frequency (Hz)', ylabel=f'PSD ({unit})', title=title)
            a.grid(True, which='both', alpha=0.3)
        ax[0].legend()
        fig.suptitle('Power spectral densities over the excitation (Welch, 8 s segments)')
        fig.tight_layout()
        fig.savefig(out / 'psd.png', dpi=100)
        plt.close(fig)


if __name__ == '__main__':
    sys.exit(main())
