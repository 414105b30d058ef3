"""The demo: sim_node and excitation_node as processes, recorded, replayed, reported."""

import json
import os
from pathlib import Path
import re
import subprocess
import sys

import pytest
from view_layouts import check_foxglove, check_plotjuggler, last_messages

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.ros
@pytest.mark.parametrize('args, samples', [
    (['--duration', '3'], 3 * 200 + 1),
    (['--duration', '2', '--vehicle', 'heavy_truck_offset_payload', '--scenario', 'pothole',
      '-p', 'pothole.side:=right'], 2 * 900 + 1),
], ids=['default-bus-lane-change-rough-road', 'truck-offset-pothole'])
def test_demo_runs_records_replays_and_reports(tmp_path, args, samples):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    result = subprocess.run([sys.executable, '-m', 'panhard_ros.cli.demo', *args,
                             '--out', str(tmp_path)],
                            env=env, capture_output=True, text=True, timeout=120, cwd=ROOT)
    out = result.stdout
    printed = out + result.stderr   # shown in full when an assertion fails
    assert result.returncode == 0, printed
    assert 'sim_node linear exit code 0' in out and 'rejected inputs: none' in out, printed
    # Both simulations (the excitation waits for both to match) take every sample.
    assert out.count(f'road_profile.accepted {samples},') == 2, printed
    assert out.count(f'lateral_acceleration.accepted {samples},') == 2, printed
    assert 'road_profile.queue_full 0,' in out, printed
    assert 'lateral_acceleration.queue_full 0\n' in out, printed
    rtf = float(out.split('real_time_factor ')[1].split(',')[0])
    assert 0.9 < rtf < 1.1, printed
    recordings = list((tmp_path / 'recording').glob('*.mcap'))
    assert len(recordings) == 1 and f'recording (linear): {recordings[0]}' in out
    # The shipped Foxglove and PlotJuggler layouts: every series is in the demo's recording.
    last = last_messages(recordings[0])
    assert check_foxglove(last) >= 15 and check_plotjuggler(last) >= 12
    # The nonlinear vehicle beside it, on the same inputs, and the two compared.
    recordings = list((tmp_path / 'nonlinear' / 'recording').glob('*.mcap'))
    assert len(recordings) == 1 and f'recording (nonlinear): {recordings[0]}' in out
    nonlinear = json.loads((tmp_path / 'nonlinear' / 'report' / 'summary.json').read_text())
    assert nonlinear['model_kind'] == 'nonlinear' and nonlinear['replayed'] == 'as_run'
    assert max(nonlinear['max_deviation_as_run'][key] for key in (
        'sprung_y_m', 'sprung_z_m', 'sprung_roll_rad')) <= 1e-9, nonlinear
    assert 'sim_node nonlinear exit code 0' in out, printed
    # Its IMU (under /nonlinear, beside its odometry) re-made as run, sample for sample.
    imu = nonlinear['imu_deviation_as_run']
    assert imu['samples_compared'] > 100 and imu['recorded_unmatched'] == 0, imu
    assert imu['angular_velocity_rad_per_s'] == 0.0 and imu['specific_force_m_per_s2'] == 0.0
    # The table's nonlinear lift-offs are the node's own count; counted at the steps' ends, a
    # bounce within a step is missed, and nothing else is counted.
    events = nonlinear['tyre_contact_events']
    located = events['lift_offs_left'] + events['lift_offs_right']
    assert nonlinear['tyre_lift_offs'] <= located
    lift_offs = [int(n) for n in re.search(r'\| lift-offs \| (\d+) \| (\d+) \|', out).groups()]
    assert lift_offs[1] == located, printed
    assert '| smallest tyre force (kN) |' in out and (tmp_path / 'comparison.png').is_file()
    summary = json.loads((tmp_path / 'report' / 'summary.json').read_text())
    assert summary['rejected_inputs'] == {} or not any(summary['rejected_inputs'].values())
    # Samples go out LOOKAHEAD_S ahead of their stamps: each node has nearly all of them before
    # it needs them. Replayed as run, the live states come back whatever came late.
    for late in re.findall(r'road_profile\.late (\d+), lateral_acceleration\.late (\d+)', out):
        assert sum(map(int, late)) <= 0.02 * samples, printed
    assert summary['replayed'] == 'as_run' and summary['tick_mismatches_as_run'] == 0, summary
    deviation = summary['max_deviation_from_recorded']
    assert deviation['states_compared'] > 100, deviation
    for key in ('sprung_y_m', 'sprung_z_m', 'sprung_roll_rad'):
        assert deviation[f'{key}_relative'] <= 1e-12, deviation
    assert (tmp_path / 'report' / 'timeseries.png').is_file()
    assert 'sprung roll rms / peak' in out


@pytest.mark.ros
@pytest.mark.parametrize('args, names', [
    (['--scenario', 'random_road'], ['left', 'right']),
    (['--scenario', 'pothole', '-p', 'pothole.wheels:=V', '-p', 'pothole.length_m:=2.0'],
     ['front_left', 'front_right', 'rear1_left', 'rear1_right', 'rear2_left', 'rear2_right']),
], ids=['front-tracks-with-the-wheelbase-delay', 'seeds-pattern-v'])
def test_demo_runs_the_three_axle_truck(tmp_path, args, names):
    """--vehicle three_axle_truck_load_b: sim_node's full vehicle, recorded and replayed."""
    from panhard_ros.replay_engine.decoding import recorded_parameters
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    result = subprocess.run([sys.executable, '-m', 'panhard_ros.cli.demo', '--duration', '2',
                             '--vehicle', 'three_axle_truck_load_b', *args,
                             '--out', str(tmp_path)],
                            env=env, capture_output=True, text=True, timeout=120, cwd=ROOT)
    out = result.stdout
    printed = out + result.stderr
    assert result.returncode == 0, printed
    assert 'pitch deg' in out and 'front tyres L/R kN' in out, printed
    assert 'sim_node linear exit code 0' in out and 'rejected inputs: none' in out, printed
    assert 'nonlinear' not in {p.name for p in tmp_path.iterdir()}
    recordings = list((tmp_path / 'recording').glob('*.mcap'))
    assert len(recordings) == 1
    last = last_messages(recordings[0])
    assert list(last['/road_profile'].name) == names
    summary = json.loads((tmp_path / 'report' / 'summary.json').read_text())
    assert summary['replayed'] == 'as_run' and summary['model_dof'] == 14, summary
    deviation = summary['max_deviation_as_run']
    assert deviation['sprung_y_m'] == 0.0 and deviation['sprung_pitch_rad_relative'] <= 1e-12
    assert 'rear2_peak_abs_load_transfer_ratio' in summary
    # The front tracks at the random road's speed (110 km/h), or the pattern wheel by wheel.
    recorded = recorded_parameters(_report(recordings[0]))
    assert recorded['input.road_speed_m_per_s'] == (0.0 if len(names) == 6 else 110 / 3.6)


def _report(path):
    """Return the recording's read report (its metadata), read through."""
    from panhard_ros.recording.reader import iter_records, ReadReport
    report = ReadReport()
    for _ in iter_records(path, report):
        pass
    return report


@pytest.mark.ros
def test_demo_replayed_as_run_is_exact_under_load(tmp_path):
    """
    Three demo runs beside two busy processes: the replay as run is exact in every one.

    A loaded host stalls the nodes, samples come late, ticks overrun; the replay as run
    reproduces every recorded state all the same.
    """
    busy = [subprocess.Popen([sys.executable, '-c',
                              'import time\nend = time.monotonic() + 120\n'
                              'while time.monotonic() < end: pass'])
            for _ in range(2)]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    try:
        for run in range(3):
            out = tmp_path / f'run{run}'
            result = subprocess.run([sys.executable, '-m', 'panhard_ros.cli.demo',
                                     '--duration', '3', '--models', 'linear', '--out', str(out)],
                                    env=env, capture_output=True, text=True, timeout=120,
                                    cwd=ROOT)
            printed = result.stdout + result.stderr
            assert result.returncode == 0, printed
            summary = json.loads((out / 'report' / 'summary.json').read_text())
            deviation = summary['max_deviation_as_run']
            assert summary['tick_mismatches_as_run'] == 0, summary
            assert deviation['states_compared'] > 250, deviation
            for key in ('sprung_y_m', 'sprung_z_m', 'sprung_roll_rad'):
                assert deviation[f'{key}_relative'] <= 1e-12, (run, deviation, printed)
    finally:
        for proc in busy:
            proc.kill()
            proc.wait()
