"""
panhard-replay: re-simulate an MCAP recording offline and report ride and handling figures.

Reads the recording as a stream (complete or torn), takes its road profile and lateral acceleration
(the topics and message types are options, so any MCAP with these inputs will do), re-simulates
them on the recorded step grid with the recorded parameters (or --params), and compares the result
with the recorded sprung odometry where there is one. Writes DIR/summary.json (figures, units in
the key names), DIR/timeseries.csv (100 Hz), DIR/psd.csv and PNG plots, and prints a summary table.
"""

import argparse
import csv
import json
import math
from pathlib import Path
import shutil
import sys
import tempfile

import numpy as np
import yaml

from ..analysis.frequency_response import transfer_matrix
from ..analysis.ride import load_transfer_ratio, SignalFigures, StreamingWelch, WeightedSignal
from ..model import parameters
from ..model.kinetostatics import KinetostaticModel, RollCentreTable
from ..model.realtime import inputs_on_grid, NS_PER_S, ns_to_s, s_to_ns
from ..model.roll_plane import N_INPUTS, RollPlaneModel
from ..model.simulate import discrete_model, ModalFilter
from ..recording.cdr import decoder
from ..recording.reader import check_mcap, iter_messages, NotMcapError, ReadReport, schemas_of
from ..ros import messages

G = 9.80665
PROGRESS_MIN_BYTES = 20_000_000   # progress lines for files that take more than a second
FIGURE_SIGNALS = (
    ('sprung_roll_rad', 'sprung_roll'),
    ('sprung_ay_m_per_s2', 'sprung_lateral_acceleration'),
    ('sprung_az_m_per_s2', 'sprung_vertical_acceleration'),
    ('sprung_aroll_rad_per_s2', 'sprung_roll_acceleration'),
)
PSD_SIGNALS = ('sprung_roll_rad', 'sprung_ay_m_per_s2', 'sprung_az_m_per_s2')


class InputSamples:
    """Accepted samples of both inputs, with the node's checks and its interpolation."""

    def __init__(self, max_age_s, max_road_m, max_rate_m_per_s, max_ay_m_per_s2):
        self.limits = (max_age_s, max_road_m, max_rate_m_per_s, max_ay_m_per_s2)
        self.road_t, self.road_v = [], []
        self.ay_t, self.ay_v = [], []
        self.rejected = {}

    def _accept(self, times, values, t, receive_s, value, topic):
        try:
            messages.check_stamp(t, times[-1] if times else None, receive_s, self.limits[0], topic)
        except messages.InputRejected as exc:
            self.rejected[exc.reason] = self.rejected.get(exc.reason, 0) + 1
            return
        if times and t == times[-1]:
            values[-1] = value
        else:
            times.append(t)
            values.append(value)

    def add_road(self, msg, receive_s):
        try:
            t = messages.parse_stamp(msg.header.stamp, 'road_profile') or receive_s
            v = messages.parse_road_profile(msg, self.limits[1], self.limits[2])
        except messages.InputRejected as exc:
            self.rejected[exc.reason] = self.rejected.get(exc.reason, 0) + 1
            return
        self._accept(self.road_t, self.road_v, t, receive_s, v, 'road_profile')

    def add_lateral(self, value, field, stamp, receive_s):
        try:
            t = messages.parse_stamp(stamp, 'lateral_acceleration') or receive_s
            a = messages.parse_lateral_acceleration(value, field, self.limits[3])
        except messages.InputRejected as exc:
            self.rejected[exc.reason] = self.rejected.get(exc.reason, 0) + 1
            return
        self._accept(self.ay_t, self.ay_v, t, receive_s, a, 'lateral_acceleration')

    @property
    def latest_s(self):
        """Latest stamp seen on both inputs (the grid may be filled up to it)."""
        ends = [ts[-1] for ts in (self.road_t, self.ay_t) if ts]
        return min(ends) if len(ends) == 2 else (ends[0] if ends else -math.inf)

    def inputs(self, grid):
        """Input matrix on a time grid, interpolated as the node does."""
        return inputs_on_grid(grid, self.road_t, self.road_v, self.ay_t, self.ay_v)

    def drop_before(self, t):
        """Forget samples no longer needed for grid times >= t (keep one before t)."""
        for times, values in ((self.road_t, self.road_v), (self.ay_t, self.ay_v)):
            k = max(np.searchsorted(times, t, side='right') - 1, 0)
            del times[:k]
            del values[:k]


def _stamp(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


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
    ap.add_argument('--road-topic', default='/road_profile')
    ap.add_argument('--lateral-topic', default='/lateral_acceleration')
    ap.add_argument('--odometry-topic', default='/sprung/odometry')
    ap.add_argument('--step', type=_positive,
                    help='integration step, s (default: recorded, or 1 ms)')
    ap.add_argument('--window', type=_positive, default=20.0,
                    help='seconds simulated per chunk')
    return ap


def _replay(args, out):
    """Re-simulate args.file, write the report files into `out`; return the summary."""
    from mcap_ros2.decoder import DecoderFactory
    factory = DecoderFactory()
    decoders = {}
    for name, schema in schemas_of(args.file).items():
        decoders[name] = decoder(name, factory.decoder_for('cdr', schema))

    # The parameters record comes first in our files; read up to the first message to get it.
    report = ReadReport()
    stream = iter_messages(args.file, report)
    first = next(stream, None)
    recorded = recorded_parameters(report)
    if args.params:
        vehicle, options = parameters.load(args.params)
    elif recorded:
        vehicle, options = vehicle_from_recorded(recorded)
    else:
        vehicle, options = parameters.VehicleParameters(), parameters.ModelOptions()
    dt = args.step or float(recorded.get('integration.step_s', 0.001))
    hold = recorded.get('integration.hold', 'foh')
    model = RollPlaneModel(vehicle, options)
    names, c_out, d_out, e_out = model.output_maps()
    index = {n: i for i, n in enumerate(names)}
    modal = ModalFilter(discrete_model(model, dt, hold))
    threshold = float(recorded.get('rollover.ltr_warning_threshold', 0.8))
    samples = InputSamples(float(recorded.get('input.max_age_s', 0.5)),
                           float(recorded.get('input.max_road_elevation_m', 0.5)),
                           float(recorded.get('input.max_road_rate_m_per_s', 10.0)),
                           float(recorded.get('input.max_lateral_acceleration_m_per_s2', 2 * G)))
    table = RollCentreTable(KinetostaticModel(vehicle), vehicle.sprung_mass_kg * samples.limits[3])
    fs = 1.0 / dt
    figures = {key: SignalFigures(fs) for _, key in FIGURE_SIGNALS}
    weighted = {'lateral_Wd': WeightedSignal('Wd', fs), 'vertical_Wk': WeightedSignal('Wk', fs)}
    welch = StreamingWelch(N_INPUTS + len(PSD_SIGNALS), fs, segment=int(round(8.0 * fs)))
    ltr_peak, ltr_above_s, lift_off_s = 0.0, 0.0, 0.0
    rc_min, rc_max = np.full(2, np.inf), np.full(2, -np.inf)
    recorded_odom = {}   # grid index -> (y, z, roll)
    deviation = {'sprung_y_m': 0.0, 'sprung_z_m': 0.0, 'sprung_roll_rad': 0.0}
    # The grid: the node's first state t0 (its stamp, in integer ns) + k dt, in seconds as the
    # node computes its step times (`ns_to_s`), so the two interpolate at the same floats.
    state = {'t0': None, 't0_ns': None, 'x': None, 'u_last': None, 'k': 0, 'origin': None,
             'reported_steps': 0}
    dt_ns = int(round(dt * NS_PER_S))
    csv_file = open(out / 'timeseries.csv', 'w', newline='')
    writer = csv.writer(csv_file)
    writer.writerow(['time_s', 'road_left_m', 'road_right_m', 'lateral_acceleration_m_per_s2',
                     'sprung_roll_rad', 'sprung_y_m', 'sprung_ay_m_per_s2', 'sprung_az_m_per_s2',
                     'load_transfer_ratio', 'roll_centre_y_m', 'roll_centre_z_m', 'stamp_s'])
    decimate = max(1, int(round(0.01 / dt)))

    def advance(until_s):
        nonlocal ltr_peak, ltr_above_s, lift_off_s, rc_min, rc_max
        t0 = state['t0']
        k_end = int(math.floor((until_s - t0) / dt + 1e-9))
        k0 = state['k']
        if k_end <= k0:
            return
        grid = ns_to_s(state['t0_ns'] + dt_ns * np.arange(k0, k_end + 1, dtype=np.int64))
        u = samples.inputs(grid)
        if state['x'] is None:
            state['x'] = model.static_state(u[0])
        x = modal.run(state['x'], u)
        state['x'], state['k'] = x[-1], k_end
        x, u, grid = x[1:], u[1:], grid[1:]
        y_all = x @ c_out.T + u @ d_out.T + e_out
        for j, k in enumerate(range(k0 + 1, k_end + 1)):
            if k in recorded_odom:
                ry, rz, rroll = recorded_odom.pop(k)
                deviation['sprung_y_m'] = max(deviation['sprung_y_m'],
                                              abs(ry - y_all[j, index['sprung_y_m']]))
                deviation['sprung_z_m'] = max(deviation['sprung_z_m'],
                                              abs(rz - y_all[j, index['sprung_z_m']]))
                deviation['sprung_roll_rad'] = max(
                    deviation['sprung_roll_rad'], abs(rroll - y_all[j, index['sprung_roll_rad']]))
        # The report covers the excitation: from the first input sample's stamp (time 0) on.
        first = int(np.searchsorted(grid, state['origin'] - 1e-9))
        samples.drop_before(grid[-1])
        if first == len(grid):
            return
        k_first = k0 + 1 + first
        y, u, grid = y_all[first:], u[first:], grid[first:]
        for name, key in FIGURE_SIGNALS:
            figures[key].add(y[:, index[name]])
        weighted['lateral_Wd'].add(y[:, index['sprung_ay_m_per_s2']])
        weighted['vertical_Wk'].add(y[:, index['sprung_az_m_per_s2']])
        welch.add(np.hstack([u, y[:, [index[n] for n in PSD_SIGNALS]]]))
        ltr = load_transfer_ratio(y[:, index['tyre_left']], y[:, index['tyre_right']])
        ltr_peak = max(ltr_peak, float(np.abs(ltr).max()))
        ltr_above_s += float(np.count_nonzero(np.abs(ltr) > threshold)) * dt
        lift_off_s += float(np.count_nonzero((y[:, index['tyre_left']] < 0)
                                             | (y[:, index['tyre_right']] < 0))) * dt
        force = -vehicle.sprung_mass_kg * y[:, index['sprung_ay_m_per_s2']]
        rc = table.centres(force)
        rc_min = np.minimum(rc_min, rc.min(axis=0))
        rc_max = np.maximum(rc_max, rc.max(axis=0))
        state['reported_steps'] += len(grid)
        sel = slice((decimate - k_first % decimate) % decimate, None, decimate)
        for j in range(len(grid))[sel]:
            writer.writerow([f'{grid[j] - state["origin"]:.6f}'] + [f'{v:.9g}' for v in (
                u[j, 0], u[j, 1], u[j, 4], y[j, index['sprung_roll_rad']],
                y[j, index['sprung_y_m']], y[j, index['sprung_ay_m_per_s2']],
                y[j, index['sprung_az_m_per_s2']], ltr[j], rc[j, 0], rc[j, 1])]
                + [f'{grid[j]:.6f}'])

    progress_next = 0.1
    messages_seen = 0
    records = [first] if first is not None else []
    topics_seen = set()
    for topic, schema, log_ns, _, data in _chain(records, stream):
        messages_seen += 1
        topics_seen.add(topic)
        decode = decoders.get(schema)
        if decode is None or topic not in (args.road_topic, args.lateral_topic,
                                           args.odometry_topic):
            continue
        msg = decode(data)
        receive_s = log_ns * 1e-9
        if topic == args.odometry_topic:
            t = _stamp(msg.header.stamp)
            if state['t0'] is None:
                state['t0'] = t   # the node's first state
                state['t0_ns'] = msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
            q = msg.pose.pose.orientation
            k = int(round((t - state['t0']) / dt))
            recorded_odom[k] = (msg.pose.pose.position.y, msg.pose.pose.position.z,
                                2 * math.atan2(q.x, q.w))
        elif topic == args.road_topic:
            samples.add_road(msg, receive_s)
        elif schema.endswith('Imu'):
            samples.add_lateral(msg.linear_acceleration.y, f'{topic}.linear_acceleration.y',
                                msg.header.stamp, receive_s)
        else:
            samples.add_lateral(msg.accel.linear.y, f'{topic}.accel.linear.y', msg.header.stamp,
                                receive_s)
        if state['origin'] is None and (samples.road_t or samples.ay_t):
            state['origin'] = min(samples.road_t[:1] + samples.ay_t[:1])
        if state['t0'] is None and samples.latest_s > -math.inf:
            state['t0'] = min(samples.road_t[:1] + samples.ay_t[:1])
            state['t0_ns'] = s_to_ns(state['t0'])
        behind = samples.latest_s - (state['t0'] or 0.0) - state['k'] * dt
        if state['t0'] is not None and behind > args.window:
            advance(samples.latest_s)
        if (report.file_bytes >= PROGRESS_MIN_BYTES
                and report.bytes_read / report.file_bytes >= progress_next):
            print(f'  {100 * report.bytes_read / report.file_bytes:3.0f} % read, '
                  f'{state["k"] * dt:.1f} s simulated', file=sys.stderr)
            while progress_next <= report.bytes_read / report.file_bytes:
                progress_next += 0.1
    if state['origin'] is None:
        csv_file.close()
        seen = ', '.join(sorted(topics_seen)) or 'none'
        rejected = (f'; all {sum(samples.rejected.values())} input samples rejected '
                    f'({samples.rejected})' if samples.rejected else '')
        raise ReplayError(f'{args.file}: no input samples on {args.road_topic} or '
                          f'{args.lateral_topic}{rejected} (topics in the file: {seen}; '
                          f'--road-topic and --lateral-topic choose others)')
    last = max([samples.latest_s] + [state['t0'] + k * dt for k in recorded_odom])
    advance(last)
    csv_file.close()

    # Predicted PSDs: the model's H with the recorded inputs' cross-spectral matrix.
    s = welch.csd()
    freq = welch.frequency_hz
    keep = (freq > 0) & (freq <= 30)
    h, hnames = transfer_matrix(model, freq[keep])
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

    duration = state['k'] * dt
    reported_s = state['reported_steps'] * dt
    summary = {
        'file': str(args.file), 'messages_read': report.messages, 'torn': report.torn,
        'bytes_read': report.bytes_read, 'bytes_skipped': report.bytes_skipped,
        'read_error': report.error, 'rejected_inputs': samples.rejected,
        'simulated_duration_s': duration, 'step_s': dt, 'model_dof': options.dof,
        'parameters_from': str(args.params) if args.params else (
            'recording' if recorded else 'built-in defaults'),
        'time_origin_stamp_s': state['origin'],
        'time_origin': 'the first input sample: timeseries.csv time_s and every figure below '
                       'count from it (the idle time before the excitation is left out)',
        'reported_duration_s': reported_s,
        'max_deviation_from_recorded': {f'{k}': v for k, v in deviation.items()},
        'peak_abs_load_transfer_ratio': ltr_peak,
        'time_above_ltr_threshold_s': ltr_above_s, 'ltr_threshold': threshold,
        'time_with_tyre_lift_off_s': lift_off_s,
        'roll_centre_y_range_m': [float(rc_min[0]), float(rc_max[0])],
        'roll_centre_z_range_m': [float(rc_min[1]), float(rc_max[1])],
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
    _plots(out, psd_rows, rows_written=int(reported_s / (dt * decimate)) + 1,
           threshold=threshold)
    return summary


def _print_summary(args, summary, out):
    """Print the summary table of a replay."""
    print(f'{args.file}: {summary["messages_read"]} messages, '
          f'{summary["simulated_duration_s"]:.1f} s re-simulated '
          f'({summary["parameters_from"]} parameters)')
    if summary['torn']:
        print(f'  torn file: {summary["bytes_skipped"]} bytes at the end skipped '
              f'({summary["read_error"]})')
    print(f'  figures over the excitation: {summary["reported_duration_s"]:.2f} s from the first '
          f'input sample (stamp {summary["time_origin_stamp_s"]:.6f} s = time 0)')

    def four(prefix):
        return (f'{summary[f"{prefix}_rms_m_per_s2"]:.3f} m/s^2, '
                f'{summary[f"{prefix}_crest_factor"]:.2f}, '
                f'{summary[f"{prefix}_vdv_m_per_s1_75"]:.3f} m/s^1.75, '
                f'{summary[f"{prefix}_mtvv_m_per_s2"]:.3f} m/s^2')
    rc_y, rc_z = summary['roll_centre_y_range_m'], summary['roll_centre_z_range_m']
    dev = summary['max_deviation_from_recorded']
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
        ('largest deviation from recorded', f'y {dev["sprung_y_m"]:.3g} m, z '
         f'{dev["sprung_z_m"]:.3g} m, roll {dev["sprung_roll_rad"]:.3g} rad'),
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
