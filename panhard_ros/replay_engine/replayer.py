"""
A recording re-simulated: `replay(path)` for a `ReplayResult`, `Replay` for the chunked form.

The recording is read as a stream (complete or torn), a chunk at a time. Its inputs (road
profile, lateral acceleration, the actuators' commands) are checked by the node's own rule and
re-simulated with the recorded parameters (or others): as run (`engines.AsRun`: the node's own
session at the recorded clock readings, with the recorded events) where the recording allows
it, and as stamped (`engines.AsStamped`: every sample at its stamp) always; both are compared
with the recorded sprung odometry, the IMU as run with the recorded IMU. The chosen one's steps
become the figures (`analysis.metrics`), the spectra and the `Run`.
"""

import json
import math
from pathlib import Path
import shutil
import tempfile

from mcap.records import Metadata

from .decoding import recorded_parameters, recorded_topics, RecordingDecoder, resolve_topics
from .engines import AsRun, AsStamped, replay_block
from .report import (Chunk, Collector, Discard, plot_psd, plot_timeseries, predicted_psd,
                     read_timeseries, roll_centres, TimeseriesCsv, write_psd_csv)
from ..analysis.metrics import OUTPUTS
from ..engine.clocked import ns_to_s
from ..engine.session import session_from_parameters, setting
from ..physics.full_vehicle_parameters import load_vehicle_file, vehicle_from_flat
from ..physics.stepping import TeeStepper
from ..recording import metadata as keys
from ..recording.reader import check_mcap, iter_records, MessageBlock, ReadReport

PROGRESS_MIN_BYTES = 20_000_000   # progress lines for files that take more than a second


class ReplayError(Exception):
    """The input cannot be replayed: the message says why."""


class Replay:
    """
    A recording's re-simulation, step by step: `chunks()` yields it, `result` sums it up.

    Parameters
    ----------
    path : str or path-like
        The MCAP recording (sim_node's, or any with a road profile and a lateral acceleration),
        or a recording folder holding one (sim_node's `recording.path`).
    as_stamped : bool, optional
        Report the re-simulation with every sample at its stamp (an ideal run) instead of as
        the node ran it; both deviations are measured either way.
    params : str or path-like, optional
        A parameters file to re-simulate with instead of the recorded parameters (then only
        as stamped).
    step_s : float, optional
        The integration step, s (default: the recorded one; another: only as stamped).
    road_topic, lateral_topic, odometry_topic, imu_topic : str, optional
        The topics (default: as the recording names them, else `/road_profile`,
        `/lateral_acceleration`, `/sprung/odometry` in the node's namespace and `imu` beside it).
    window_s : float, optional
        Seconds simulated per chunk as stamped (memory is flat in the recording's length).
    progress : file, optional
        Where progress lines go for large files (None: nowhere).

    Raises
    ------
    ReplayError
        No such file, no such parameters file, or nothing to replay (the message names the
        topics in the file and the options that choose others).
    NotMcapError
        Not an MCAP file.
    ParameterError
        The parameters (recorded or given) are not valid.

    """

    def __init__(self, path, *, as_stamped=False, params=None, step_s=None, road_topic=None,
                 lateral_topic=None, odometry_topic=None, imu_topic=None, window_s=20.0,
                 progress=None):
        self.path = _recording_file(Path(path))
        self.params = Path(params) if params else None
        if self.params and not self.params.is_file():
            raise ReplayError(f'--params {self.params}: no such file')
        if step_s is not None and not (math.isfinite(step_s) and step_s > 0):
            raise ReplayError(f'step_s = {step_s!r}: must be a number > 0')
        if not (math.isfinite(window_s) and window_s > 0):
            raise ReplayError(f'window_s = {window_s!r}: must be a number > 0')
        check_mcap(self.path)
        self.as_stamped, self.step_s, self.window_s = as_stamped, step_s, window_s
        self._topic_options = (road_topic, lateral_topic, odometry_topic, imu_topic)
        self.progress = progress
        self._result = None

    @property
    def result(self) -> 'ReplayResult':
        """Return what the replay found, once `chunks` has been gone through."""
        if self._result is None:
            raise RuntimeError('the replay has not run yet: go through chunks() first')
        return self._result

    def chunks(self, keep=True):
        """
        Re-simulate the recording, yielding its reported steps as they are made.

        Yields
        ------
        report.Chunk
            Consecutive steps from the time origin on: `.run` (a `Run`), their stamps, the
            figures' outputs, LTR and roll centres. With `keep` False, none (figures only).

        """
        from mcap_ros2.decoder import DecoderFactory

        # The parameters record comes first in our files: read up to the first messages for it.
        report = ReadReport()
        records = iter_records(self.path, report)
        head = []
        for item in records:
            head.append(item)
            if isinstance(item, MessageBlock):
                break
        recorded = recorded_parameters(report)
        if self.params:
            vehicle, options = load_vehicle_file(self.params)
        else:
            vehicle, options = vehicle_from_flat(recorded)
        dt = self.step_s or setting(recorded, 'integration.step_s')
        first_record = (report.metadata.get(keys.PARAMETERS_RECORD) or [{}])[0]
        topics = recorded_topics(first_record)
        road, lateral, odometry, imu = self._topic_options
        self.topics = resolve_topics(topics, road, lateral, odometry, imu)
        # As run needs the node's clock readings (recordings that log them) and its step.
        as_run_possible = (first_record.get(keys.LOG_TIMES_KEY) == keys.LOG_TIMES
                           and not self.params and self.step_s is None)
        mode = 'as_stamped' if self.as_stamped or not as_run_possible else 'as_run'
        # The session that accepts the samples: the as-run one, or one of its own.
        session = session_from_parameters(recorded, vehicle, options, step_s=dt,
                                          stepper_class=TeeStepper, keep_states=True)
        threshold = setting(recorded, 'rollover.ltr_warning_threshold')
        sink = Collector(dt, session.built, threshold, keep)
        as_run = (AsRun(session, dt, sink if mode == 'as_run' else Discard)
                  if as_run_possible else None)
        as_stamped = AsStamped(session.built, dt, sink if mode == 'as_stamped' else Discard,
                               session.actuators, session.road_speed_m_per_s, session.topics)
        roles = {self.topics[topic]: topic for topic in session.topics
                 if topic not in session.command_topics}
        roles.update({self.topics['odometry']: 'odometry', self.topics['imu']: 'imu'})
        roles.update({topics.get(topic, f'/{topic}'): topic for topic in session.command_topics})
        kinds = {topic: session.actuators.command_kind(actuator)
                 for topic, actuator in session.command_topics.items()}
        reading = RecordingDecoder(roles, DecoderFactory(), kinds, session.road_wheels,
                                   session.built.full_vehicle)
        parameter_records = 0
        progress_next = 0.1
        # Blocks are joined once the session has started (its first tick goes tick by tick,
        # and takes its block with it).
        for item in _joined(_chain(head, records), lambda: session.started,
                            self.window_s):
            if isinstance(item, Metadata):   # in its place among the messages
                parameter_records += item.name == keys.PARAMETERS_RECORD
                if as_run is not None and (item.name != keys.PARAMETERS_RECORD
                                           or parameter_records > 1):
                    as_run.metadata(item.name, dict(item.metadata))
                continue
            if not isinstance(item, MessageBlock):
                reading.add_record(item)
                continue
            if as_run is not None:
                as_run.imu_recorded = as_run.imu_recorded or reading.has_role('imu')
            replay_block(session, as_run, as_stamped, sink, *reading.decode(item))
            if as_stamped.t0_ns is not None and (as_stamped.latest_s - ns_to_s(as_stamped.t0_ns)
                                                 - as_stamped.k * dt) > self.window_s:
                as_stamped.advance(as_stamped.latest_s)
                if as_run is not None:
                    as_run.run()
            yield from sink.take()
            if (self.progress is not None and report.file_bytes >= PROGRESS_MIN_BYTES
                    and report.bytes_read / report.file_bytes >= progress_next):
                print(f'  {100 * report.bytes_read / report.file_bytes:3.0f} % read, '
                      f'{as_stamped.k * dt:.1f} s simulated', file=self.progress)
                while progress_next <= report.bytes_read / report.file_bytes:
                    progress_next += 0.1
        if mode == 'as_run' and as_run.deviation.compared == 0:
            seen = ', '.join(sorted(reading.topics_seen)) or 'none'
            raise ReplayError(
                f'{self.path}: no recorded sim_node ticks on {self.topics["odometry"]} to '
                f'replay as run (topics in the file: {seen}; --odometry-topic names another, '
                '--as-stamped re-simulates without them)')
        if sink.origin_s is None:
            seen = ', '.join(sorted(reading.topics_seen)) or 'none'
            rejected = sum(sum(c.values()) for c in session.rejected.values())
            detail = (f'; all {rejected} input samples rejected '
                      f'({ {k: dict(v) for k, v in session.rejected.items() if v} })'
                      if rejected else '')
            raise ReplayError(
                f'{self.path}: no input samples on {self.topics["road_profile"]} or '
                f'{self.topics["lateral_acceleration"]}{detail} (topics in the file: {seen}; '
                '--road-topic and --lateral-topic choose others)')
        last = as_stamped.latest_s
        if as_stamped.last_recorded_k is not None:
            last = max(last, ns_to_s(as_stamped.t0_ns) + as_stamped.last_recorded_k * dt)
        as_stamped.advance(last)
        if as_run is not None:
            as_run.run(final=True)
        yield from sink.take()
        self._result = ReplayResult(self._summary(report, recorded, options, dt, mode, session,
                                                  sink, as_run, as_stamped),
                                    predicted_psd(sink.welch, session.built),
                                    as_run, as_stamped, threshold)

    def _summary(self, report, recorded, options, dt, mode, session, sink, as_run, as_stamped):
        """Return summary.json's figures and facts (units in the key names)."""
        figures = sink.figures()
        deviation = (as_run if mode == 'as_run' else as_stamped).deviation.summary()
        summary = {
            'file': str(self.path), 'messages_read': report.messages, 'torn': report.torn,
            'bytes_read': report.bytes_read, 'bytes_skipped': report.bytes_skipped,
            'read_error': report.error,
            'rejected_inputs': {k: dict(v) for k, v in session.rejected.items() if v},
            'late_inputs': dict(session.late),
            'simulated_duration_s': as_stamped.k * dt, 'step_s': dt,
            'model_dof': (session.model.n_coordinates if session.built.full_vehicle
                          else options.dof),
            'model_kind': options.kind,
            'psd_predicted_by': (
                "the linear 5-DOF model with the overturning moment (the nonlinear model's "
                'small-motion limit)' if options.kind == 'nonlinear' else 'the model replayed'),
            'parameters_from': str(self.params) if self.params else (
                'recording' if recorded else 'built-in defaults'),
            'replayed': mode,
            'replayed_note': (
                'as run: each sample applied when the node applied it, each tick at its clock'
                if mode == 'as_run' else
                'as stamped: each sample applied at its stamp (what an ideal run would give)'),
            'time_origin_stamp_s': sink.origin_s,
            'time_origin': 'the first input sample: timeseries.csv time_s and every figure '
                           'below count from it (the idle time before the excitation is left '
                           'out)',
            'reported_duration_s': sink.steps * dt,
            'max_deviation_from_recorded': deviation,
            'max_deviation_as_stamped': as_stamped.deviation.summary(),
            'max_deviation_as_run': as_run.deviation.summary() if as_run is not None else None,
            'tick_mismatches_as_run': as_run.tick_mismatches if as_run is not None else None,
            # The IMU samples re-made as run against the recorded `imu` (None: not recorded).
            'imu_deviation_as_run': (as_run.imu.summary() if as_run is not None
                                     and as_run.imu_recorded else None),
            'events_as_run': dict(as_run.applied) if as_run is not None else None,
        }
        for key in ('peak_abs_load_transfer_ratio', 'time_above_ltr_threshold_s',
                    'ltr_threshold', 'time_with_tyre_lift_off_s', 'tyre_lift_offs',
                    'min_tyre_force_n'):
            summary[key] = figures.pop(key)
        # The nonlinear model's lift-offs, landings and time off the road, per tyre.
        summary['tyre_contact_events'] = (
            (session.contact_counts() if mode == 'as_run' else as_stamped.modal.counts())
            if options.kind == 'nonlinear' else None)
        summary.update(figures)
        return summary


class ReplayResult:
    """
    What a replay found: the figures, the deviations, the spectra and (if kept) the `Run`.

    Attributes
    ----------
    run : Run or None
        The re-simulated steps from the time origin. None with `replay(..., keep=False)`, and
        where a recorded parameter change installed another model: then `runs` has one Run
        per model, in order.
    runs : list of Run
        The re-simulated steps, one Run per model that ran.
    deviation_as_run, deviation_as_stamped : dict or None
        The largest differences from the recorded sprung odometry (y, z, roll; absolute and
        relative to the recorded peaks; states compared). As run: None where the recording
        does not log the node's clock readings.
    imu_deviation : dict or None
        The IMU samples re-made as run against the recorded ones (None: none recorded).
    events : dict or None
        The recorded events applied as run, by kind (reset, pause, resume, parameters).
    psd_rows : list of dict
        psd.csv's rows: measured and predicted spectra per frequency.

    """

    def __init__(self, summary, psd_rows, as_run, as_stamped, ltr_threshold, run=None):
        self._summary = summary
        self.psd_rows = psd_rows
        self.ltr_threshold = ltr_threshold
        self.run = run
        self.runs = [] if run is None else [run]
        self.deviation_as_run = summary['max_deviation_as_run']
        self.deviation_as_stamped = summary['max_deviation_as_stamped']
        self.imu_deviation = summary['imu_deviation_as_run']
        self.events = summary['events_as_run']

    def summary(self) -> dict:
        """Return summary.json's content: figures and facts by name, units in the names."""
        return json.loads(json.dumps(self._summary))

    def write(self, folder, *, timeseries_csv=None):
        """
        Write the report into `folder`: summary.json, timeseries.csv, psd.csv and the plots.

        timeseries.csv comes from the kept `run`, or is `timeseries_csv` (a file a caller wrote
        from `Replay.chunks` with `report.TimeseriesCsv`, moved in). All of it is written beside
        `folder` first and moved there at the end: an error leaves no half-written report.
        """
        folder = Path(folder)
        if timeseries_csv is None and self.run is None:
            raise ValueError('no Run kept to write timeseries.csv from (replay(keep=True)), '
                             'and no timeseries_csv given')
        folder.parent.mkdir(parents=True, exist_ok=True)
        work = Path(tempfile.mkdtemp(prefix=f'.{folder.name}.', dir=folder.parent))
        try:
            series = work / 'timeseries.csv'
            if timeseries_csv is not None:
                shutil.move(str(timeseries_csv), series)
                with open(series) as f:
                    rows = sum(1 for _ in f) - 1
            else:
                csv_file = TimeseriesCsv(series, self.run.step_s)
                csv_file.add(_whole_chunk(self.run))
                csv_file.close()
                rows = csv_file.rows
            (work / 'summary.json').write_text(json.dumps(self._summary, indent=2))
            write_psd_csv(work / 'psd.csv', self.psd_rows)
            columns = read_timeseries(series, rows)
            if columns is not None:
                plot_timeseries(columns, self.ltr_threshold).savefig(work / 'timeseries.png',
                                                                     dpi=100)
            if self.psd_rows:
                plot_psd(self.psd_rows).savefig(work / 'psd.png', dpi=100)
            folder.mkdir(exist_ok=True)
            for item in work.iterdir():
                item.replace(folder / item.name)
        finally:
            shutil.rmtree(work, ignore_errors=True)


def _whole_chunk(run):
    y = (run.model.metric_outputs(run.states, run.inputs) if run.model.full_vehicle
         else run.outputs(OUTPUTS))
    return Chunk(run, run.time_s + run.origin_s, y, run['load_transfer_ratio'],
                 roll_centres(run.model, y))


def replay(path, *, keep=True, **options) -> ReplayResult:
    """
    Re-simulate an MCAP recording; return what it found.

    Parameters
    ----------
    path : str or path-like
        The recording.
    keep : bool, optional
        Keep the re-simulated steps as `result.run` (False: figures only, for recordings larger
        than memory; or go through `Replay(path).chunks()` yourself).
    **options
        As `Replay`: as_stamped, params, step_s, road_topic, lateral_topic, odometry_topic,
        imu_topic, window_s, progress.

    Returns
    -------
    ReplayResult
        `.summary()` (summary.json's figures), `.run`, the deviations as run and as stamped,
        the IMU's, the events applied; `.write(folder)` writes the report.

    Examples
    --------
    >>> import panhard_ros
    >>> result = panhard_ros.replay('out/demo/recording/run.mcap')   # doctest: +SKIP
    >>> result.deviation_as_run['sprung_roll_rad']                  # doctest: +SKIP
    0.0

    """
    runner = Replay(path, **options)
    segments = []   # consecutive chunks of one model
    for chunk in runner.chunks(keep=keep):
        if not segments or chunk.run.model is not segments[-1][-1].model:
            segments.append([])
        segments[-1].append(chunk.run)
    result = runner.result
    result.runs = [type(segment[0]).concatenate(segment) for segment in segments]
    result.run = result.runs[0] if len(result.runs) == 1 else None
    return result


def _recording_file(path: Path) -> Path:
    """Return the recording: the file, or the one MCAP file in a recording folder."""
    if path.is_dir():
        files = sorted(path.glob('*.mcap'))
        if len(files) == 1:
            return files[0]
        if not files:
            raise ReplayError(f'{path}: a folder without an MCAP file')
        raise ReplayError(f'{path}: {len(files)} MCAP files (a split recording): replay them '
                          f'one at a time ({", ".join(f.name for f in files)})')
    if not path.is_file():
        raise ReplayError(f'no file {path}')
    return path


def _chain(first, rest):
    yield from first
    yield from rest


JOIN_MESSAGES = 20_000   # messages decoded and stepped together (a recorder's chunks are small)


def _joined(items, ready, window_s):
    """
    Yield the records, consecutive message blocks joined once ready().

    A joined block holds about JOIN_MESSAGES messages, or `window_s` of log time: the chunked
    form's chunks come as often as they did a recorder's chunk at a time.
    """
    blocks, count = [], 0
    for item in items:
        joining = isinstance(item, MessageBlock) and ready()
        if joining:
            blocks.append(item)
            count += len(item)
        if blocks and (not joining or count >= JOIN_MESSAGES or (
                blocks[-1].log_time_ns[-1] - blocks[0].log_time_ns[0]) * 1e-9 >= window_s):
            yield MessageBlock.join(blocks)
            blocks, count = [], 0
        if not joining:
            yield item
    if blocks:
        yield MessageBlock.join(blocks)
