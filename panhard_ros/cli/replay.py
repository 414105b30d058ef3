"""
panhard-replay: re-simulate an MCAP recording offline and report ride and handling figures.

Reads the recording as a stream (complete or torn), takes its road profile and lateral acceleration
(the topics and message types are options, so any MCAP with these inputs will do) and re-simulates
them with the recorded parameters (or --params): as run (the node's own session at the recorded
clock readings, with the recorded events) where the recording allows it, and as stamped (every
sample at its stamp) always; both are compared with the recorded sprung odometry. The report
follows the chosen one: DIR/summary.json (figures, units in the key names), DIR/timeseries.csv
(100 Hz), DIR/psd.csv and PNG plots, and a summary table on stdout. The engine is the library's
(`panhard_ros.replay_engine`); this is its command line.
"""

import argparse
import math
from pathlib import Path
import shutil
import sys
import tempfile

from ..physics.parameters import ParameterError
from ..recording.reader import NotMcapError
from ..replay_engine import Replay, ReplayError
from ..replay_engine.report import TimeseriesCsv


def main(argv=None):
    """Entry point of `panhard-replay` / `lib/panhard_ros/replay`: 0, or 2 with one line why."""
    args = _arguments().parse_args(argv)
    out = args.out or args.file.with_name(args.file.stem + '_replay')
    try:
        replay = Replay(args.file, as_stamped=args.as_stamped, params=args.params,
                        step_s=args.step, road_topic=args.road_topic,
                        lateral_topic=args.lateral_topic, odometry_topic=args.odometry_topic,
                        imu_topic=args.imu_topic, window_s=args.window, progress=sys.stderr)
        # The time series is streamed beside `out` (memory flat in the recording's length) and
        # moved in with the rest: an error leaves no empty or half-written report.
        out.parent.mkdir(parents=True, exist_ok=True)
        work = Path(tempfile.mkdtemp(prefix=f'.{out.name}.csv.', dir=out.parent))
        try:
            series = None
            for chunk in replay.chunks():
                if series is None:
                    series = TimeseriesCsv(work / 'timeseries.csv', chunk.run.step_s)
                series.add(chunk)
            if series is None:
                series = TimeseriesCsv(work / 'timeseries.csv', 1.0)
            series.close()
            replay.result.write(out, timeseries_csv=work / 'timeseries.csv')
        finally:
            shutil.rmtree(work, ignore_errors=True)
    except (ReplayError, NotMcapError, ParameterError) as exc:
        print(f'panhard-replay: {exc}', file=sys.stderr)
        return 2
    _print_summary(args, replay.result.summary(), out)
    return 0


def _positive(text):
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f'{text}: must be a number > 0')
    return value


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
    rc_y, rc_z = summary.get('roll_centre_y_range_m'), summary.get('roll_centre_z_range_m')
    peak = '_peak_abs_load_transfer_ratio'   # a full vehicle's, per axle
    axles = [key[:-len(peak)] for key in summary
             if key.endswith(peak) and key != peak.lstrip('_')]
    wheels = [key[len('min_tyre_force_'):-len('_n')] for key in summary
              if key.startswith('min_tyre_force_') and key != 'min_tyre_force_n']

    def deviation(dev):
        if dev is None:
            return 'not possible (the recording does not log the clock readings the node ran at)'
        pitch = (f', pitch {dev["sprung_pitch_rad"]:.3g} rad' if 'sprung_pitch_rad' in dev
                 else '')
        return (f'y {dev["sprung_y_m"]:.3g} m, z {dev["sprung_z_m"]:.3g} m, roll '
                f'{dev["sprung_roll_rad"]:.3g} rad{pitch} ({dev["states_compared"]} states)')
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
        *([] if rc_y is None else [
            ('roll centre y / z range', f'{rc_y[0]:.3f}..{rc_y[1]:.3f} / '
             f'{rc_z[0]:.3f}..{rc_z[1]:.3f} m (from the axle cg)')]),
        *([] if not axles else [
            ('peak |LTR| per axle', ', '.join(
                f'{axle} {summary[f"{axle}_peak_abs_load_transfer_ratio"]:.3f}'
                for axle in axles)),
            ('least tyre force per wheel', ', '.join(
                f'{wheel} {summary[f"min_tyre_force_{wheel}_n"] / 1e3:.1f} kN'
                for wheel in wheels))]),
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


if __name__ == '__main__':
    sys.exit(main())
