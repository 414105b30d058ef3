"""The demo: sim_node and excitation_node as processes, recorded, replayed, reported."""

import json
import os
from pathlib import Path
import subprocess
import sys

import pytest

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
    assert 'sim_node exit code 0' in out and 'rejected inputs: none' in out, printed
    assert f'road_profile.accepted {samples},' in out, printed
    assert f'lateral_acceleration.accepted {samples}' in out, printed
    assert 'road_profile.queue_full 0,' in out, printed
    assert 'lateral_acceleration.queue_full 0\n' in out, printed
    rtf = float(out.split('real_time_factor ')[1].split(',')[0])
    assert 0.9 < rtf < 1.1, printed
    recordings = list((tmp_path / 'recording').glob('*.mcap'))
    assert len(recordings) == 1 and f'recording: {recordings[0]}' in out
    summary = json.loads((tmp_path / 'report' / 'summary.json').read_text())
    assert summary['rejected_inputs'] == {} or not any(summary['rejected_inputs'].values())
    # Samples go out 50 ms ahead of their stamps: the node has nearly all of them before it
    # steps past their stamps, and when it has all, the offline replay agrees with it.
    late = sum(int(out.split(f'{topic}.late ')[1].split(',')[0].split()[0])
               for topic in ('road_profile', 'lateral_acceleration'))
    assert late <= 0.02 * samples, printed
    deviation = summary['max_deviation_from_recorded']
    if late == 0:
        assert deviation['sprung_roll_rad'] < 1e-4 and deviation['sprung_y_m'] < 1e-4, deviation
    assert (tmp_path / 'report' / 'timeseries.png').is_file()
    assert 'sprung roll rms / peak' in out
