"""panhard-study on a local Dask cluster of worker processes: table, failures, resume, plots."""

import json
import os
from pathlib import Path
import subprocess
import sys

import pyarrow.parquet as pq
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
STUDY = {
    'name': 'small',
    'vehicle': 'highway_bus',
    'vary': {'vehicle.spring_rate_n_per_m': [350000.0, 1050000.0, -1.0],
             'scenario.road.class': ['smooth', 'rough']},
    'scenario': {'scenario': 'random_road', 'road.record_s': 8.0},
    'seeds': [0, 1],
    'duration_s': 5.0,
    'metrics': ['sprung_roll_frequency_hz', 'random_sprung_roll_rms_deg',
                'sim_sprung_roll_rms_deg', 'sim_peak_abs_ltr'],
}


def run(*args, env_extra=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT), **(env_extra or {}))
    return subprocess.run([sys.executable, '-m', 'panhard_ros.cli.study', *map(str, args)],
                          env=env, capture_output=True, text=True, timeout=300, cwd=ROOT)


@pytest.fixture
def study_file(tmp_path):
    path = tmp_path / 'small.yaml'
    path.write_text(yaml.safe_dump(STUDY))
    return path


@pytest.mark.slow
def test_study_runs_reports_failures_and_resumes(study_file, tmp_path):
    out = tmp_path / 'out'
    first = run(study_file, '--out', out, '--workers', '2', '--csv')
    # nominal + 3 spring rates + 1 road class, two seeds each; the negative spring rate fails
    assert first.returncode == 1, first.stdout + first.stderr
    assert 'small: 10 cases, 0 done before, 10 to run' in first.stdout
    assert 'local Dask cluster of 2 worker process(es)' in first.stdout
    assert 'vehicle.spring_rate_n_per_m = -1.0, seed 0): ParameterError' in first.stdout
    assert '8 cases ok, 2 failed' in first.stdout
    table = pq.read_table(out / 'results.parquet').to_pylist()
    assert len(table) == 10 and (out / 'results.csv').is_file()
    ok = [r for r in table if r['status'] == 'ok']
    assert len(ok) == 8 and all(r['sim_sprung_roll_rms_deg'] > 0 for r in ok)
    # Tidy: every row carries every varied parameter, nominal where the case leaves it.
    nominal = next(r for r in table if r['vehicle.spring_rate_n_per_m'] == 480e3
                   and r['scenario.road.class'] == 'rough' and r['seed'] == 0)
    stiff = next(r for r in table if r['vehicle.spring_rate_n_per_m'] == 1050e3
                 and r['seed'] == 0)
    assert stiff['scenario.road.class'] == 'rough'
    assert stiff['sprung_roll_frequency_hz'] > nominal['sprung_roll_frequency_hz']
    smooth = next(r for r in table if r['scenario.road.class'] == 'smooth' and r['seed'] == 0)
    assert smooth['random_sprung_roll_rms_deg'] < nominal['random_sprung_roll_rms_deg']
    assert len(list((out / 'plots').glob('*.png'))) == 2 * 4

    # Again: the 8 done are skipped, the 2 failed run again; a deleted result runs again too.
    (out / 'cases' / f'{stiff["case_id"]}.json').unlink()
    second = run(study_file, '--out', out, '--workers', '2', '--no-plots')
    assert second.returncode == 1
    assert 'small: 10 cases, 7 done before, 3 to run' in second.stdout
    again = {r['case_id']: r for r in pq.read_table(out / 'results.parquet').to_pylist()}
    assert again[stiff['case_id']]['sim_sprung_roll_rms_deg'] == stiff['sim_sprung_roll_rms_deg']
    assert json.loads((out / 'cases' / f'{stiff["case_id"]}.json').read_text())['status'] == 'ok'


@pytest.mark.slow
def test_same_study_on_an_existing_cluster_by_its_scheduler_address(
        study_file, tmp_path, monkeypatch):
    from dask.distributed import LocalCluster
    monkeypatch.setenv('PYTHONPATH', str(ROOT))   # the workers import this checkout
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        result = run(study_file, '--out', tmp_path / 'out', '--scheduler',
                     cluster.scheduler_address)
    assert result.returncode == 1, result.stdout + result.stderr
    assert f'on the Dask cluster at {cluster.scheduler_address}' in result.stdout
    assert '8 cases ok, 2 failed' in result.stdout


def test_bad_study_file_exits_2_naming_the_key(tmp_path):
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump({**STUDY, 'metrics': ['comfort']}))
    result = run(path)
    assert result.returncode == 2 and 'metrics: unknown comfort' in result.stderr


def test_plots_take_seeds_whose_mean_rounds_below_their_minimum(tmp_path):
    """Equal values over three seeds can average a rounding below themselves: still a plot."""
    import numpy as np
    from panhard_ros.analysis.study import parse_study
    from panhard_ros.cli.study import plots
    value = 0.6841841841841843
    assert np.mean([value] * 3) < value
    s = parse_study({**STUDY, 'vary': {'vehicle.spring_rate_n_per_m': [350000.0]},
                     'metrics': ['sprung_roll_frequency_hz']})
    rows = [{'status': 'ok', 'seed': k, 'vehicle.spring_rate_n_per_m': rate,
             'scenario.road.class': 'rough', 'sprung_roll_frequency_hz': value}
            for rate in (350000.0, 480000.0) for k in range(3)]
    assert len(plots(s, tmp_path, rows)) == 1


def test_a_study_name_that_is_not_shipped_lists_the_shipped_ones(capsys):
    from panhard_ros.cli import study as study_cli
    assert study_cli.main(['thesis_45']) == 2
    err = capsys.readouterr().err
    assert 'no study file thesis_45' in err and 'did you mean thesis_4_5' in err


def test_every_metric_has_an_axis_label_with_its_unit():
    from panhard_ros.analysis.study import METRICS, quantity_label
    for metric in METRICS:
        label = quantity_label(metric)
        assert label != metric and label.endswith(')'), metric
    assert quantity_label('vehicle.spring_rate_n_per_m') == (
        'suspension spring rate, each side (N/m)')


def test_road_classes_are_plotted_in_the_study_order():
    from panhard_ros.analysis.study import parse_study
    from panhard_ros.cli.study import plotted_values
    s = parse_study({**STUDY, 'vary': {'scenario.road.class': ['smooth', 'medium', 'rough'],
                                       'vehicle.spring_rate_n_per_m': [480000.0, 350000.0]},
                     'metrics': ['sprung_roll_frequency_hz']})
    rows = [{'scenario.road.class': c, 'vehicle.spring_rate_n_per_m': r}
            for c in ('rough', 'medium', 'smooth') for r in (480000.0, 350000.0)]
    classes = plotted_values(s, 'scenario.road.class', rows)
    assert classes == (['smooth', 'medium', 'rough'], False)
    rates = plotted_values(s, 'vehicle.spring_rate_n_per_m', rows)
    assert rates == ([350000.0, 480000.0], True)


@pytest.mark.slow
def test_a_full_vehicles_pothole_study_runs_on_dask(tmp_path):
    path = tmp_path / 'potholes.yaml'
    path.write_text(yaml.safe_dump({
        'name': 'two_potholes', 'kind': 'full_vehicle_potholes',
        'vehicles': ['three_axle_truck_load_a', 'three_axle_truck_load_b'],
        'patterns': ['V'], 'potholes': ['w25_60'], 'duration_s': 15.0}))
    out = tmp_path / 'out'
    done = run(path, '--out', out, '--workers', '2')
    assert done.returncode == 0, done.stdout + done.stderr
    assert 'two_potholes: 2 cases, 0 done before, 2 to run' in done.stdout
    table = pq.read_table(out / 'results.parquet').to_pylist()
    assert [r['vehicle'] for r in table] == ['three_axle_truck_load_a',
                                             'three_axle_truck_load_b']
    assert all(r['status'] == 'ok' and r['cg_lateral_peak_mm'] > 10.0 for r in table)
    assert (out / 'plots' / 'roll_peak_deg__vehicle.png').is_file()
