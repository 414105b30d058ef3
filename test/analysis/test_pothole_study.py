"""A full vehicle's pothole study: its file, its cases and the physics of their rows."""

import math

import numpy as np
from panhard_ros.analysis.pothole_study import (
    BODY_METRICS, case_metrics, parse_pothole_study, PotholeStudyError, run_case,
    spectral_peaks_hz,
)
from panhard_ros.analysis.study import load_study
from panhard_ros.cli.full_vehicle import truck
from panhard_ros.resources import study_path
import pytest


def test_the_shipped_study_is_the_seeds_matrix():
    study = load_study(study_path('seeds_potholes'))
    cases = study.cases()
    assert len(cases) == 27 and len({c['id'] for c in cases}) == 27
    assert [c['id'] for c in load_study(study_path('seeds_potholes')).cases()] == [
        c['id'] for c in cases]   # stable ids: a re-run skips what is done
    assert study.vary['pattern'] == ['I', 'III', 'V']
    assert set(study.metrics) >= set(BODY_METRICS)
    assert 'tyre_force_min_rear2_left_kn' in study.metrics


@pytest.mark.parametrize('data, message', [
    ({'vehicles': ['three_axle_truck'], 'speed': 3}, r'unknown key\(s\) speed'),
    ({'vehicles': []}, 'vehicles = \\[\\]'),
    ({'vehicles': ['highway_bus']}, r'vehicle.axles|roll|full'),
    ({'vehicles': ['three_axle_truck'], 'patterns': ['II']}, "patterns = \\['II'\\]"),
    ({'vehicles': ['three_axle_truck'], 'potholes': ['w10_60']}, 'potholes'),
    ({'vehicles': ['three_axle_truck'], 'duration_s': 12.0}, 'duration_s = 12.0'),
])
def test_a_bad_file_is_named(data, message):
    with pytest.raises((PotholeStudyError, ValueError), match=message):
        parse_pothole_study({'kind': 'full_vehicle_potholes', **data})


def test_a_symmetric_truck_under_a_symmetric_pothole_does_not_roll():
    m = case_metrics(truck('a'), 'I', 'w25_60', 16.0)
    # Nothing but the modal filter's rounding (its modes are complex).
    assert m['cg_lateral_peak_mm'] < 1e-9 and m['roll_peak_deg'] < 1e-9
    assert math.isnan(m['lateral_frequency_hz'])
    assert m['cg_vertical_peak_mm'] > 10.0
    for axle in ('front', 'rear1', 'rear2'):
        assert m[f'tyre_force_peak_{axle}_left_kn'] == pytest.approx(
            m[f'tyre_force_peak_{axle}_right_kn'], rel=1e-12)


def test_one_sided_potholes_sway_the_body_and_offset_loads_couple_heave_to_roll():
    av = case_metrics(truck('a'), 'V', 'w25_60', 16.0)
    bi = case_metrics(truck('b'), 'I', 'w25_60', 16.0)
    assert av['cg_lateral_peak_mm'] > 10.0 and av['roll_peak_deg'] > 0.5
    assert 0.0 < bi['cg_lateral_peak_mm'] < av['cg_lateral_peak_mm']
    # Deeper is more: the linear model scales with the depth.
    deep = case_metrics(truck('a'), 'V', 'w50_60', 18.0)
    assert deep['cg_lateral_peak_mm'] > av['cg_lateral_peak_mm']


def test_a_case_row_carries_its_metrics_and_a_failure_is_data():
    study = load_study(study_path('seeds_potholes'))
    case = dict(study.cases()[0], duration_s=16.0)
    row = run_case(case)
    assert row['status'] == 'ok' and row['case_id'] == case['id']
    assert row['cg_vertical_peak_mm'] == case_metrics(truck('a'), 'I', 'w25_60',
                                                      16.0)['cg_vertical_peak_mm']
    broken = run_case(dict(case, vehicle_file='/nonexistent.yaml'))
    assert broken['status'] == 'failed' and 'ParameterError' in broken['error']


def test_spectral_peaks_find_two_tones():
    t = np.arange(20000) * 1e-3
    signal = np.sin(2 * np.pi * 1.3 * t) + 0.5 * np.sin(2 * np.pi * 3.0 * t)
    first, second = spectral_peaks_hz(signal, 1e-3)
    assert first == pytest.approx(1.3, abs=0.02) and second == pytest.approx(3.0, abs=0.02)


def test_a_study_may_run_the_nonlinear_full_vehicle():
    """`model: nonlinear`: its cases' ids are its own; its metrics the nonlinear truck's."""
    linear = parse_pothole_study({'vehicles': ['three_axle_truck_load_a'], 'patterns': ['V'],
                                  'potholes': ['w50_60']})
    nonlinear = parse_pothole_study({'vehicles': ['three_axle_truck_load_a'], 'patterns': ['V'],
                                     'potholes': ['w50_60'], 'model': 'nonlinear'})
    case = nonlinear.cases()[0]
    assert case['model'] == 'nonlinear' and 'model' not in linear.cases()[0]
    assert case['id'] != linear.cases()[0]['id']
    row = run_case(case)
    assert row['status'] == 'ok', row['error']
    reference = run_case(linear.cases()[0])
    # Near the linear truck's, and larger: the weight's overturning moment, which the linear
    # full vehicle leaves out, softens it in roll (measured: 2.50 against 2.25 deg).
    assert reference['roll_peak_deg'] < row['roll_peak_deg'] < 1.2 * reference['roll_peak_deg']
    assert min(row[f'tyre_force_min_{w}_kn'] for w in ('front_left', 'rear1_left')) > 0.0
    with pytest.raises(PotholeStudyError, match="model: .*'quadratic'"):
        parse_pothole_study({'vehicles': ['three_axle_truck_load_a'], 'model': 'quadratic'})


def test_a_nonlinear_study_may_step_by_rk4_in_cases_of_their_own():
    """`method: rk4`: its own case ids, the same figures to 1e-6; refused where meaningless."""
    spec = {'vehicles': ['three_axle_truck_load_a'], 'patterns': ['V'], 'potholes': ['w50_60'],
            'model': 'nonlinear'}
    accurate = parse_pothole_study(spec).cases()[0]
    fast = parse_pothole_study({**spec, 'method': 'rk4'}).cases()[0]
    assert 'method' not in accurate and fast['method'] == 'rk4' and fast['id'] != accurate['id']
    assert parse_pothole_study({**spec, 'method': 'dop853'}).cases()[0]['id'] == accurate['id']
    rows = run_case(accurate), run_case(fast)
    assert all(row['status'] == 'ok' for row in rows), [row['error'] for row in rows]
    assert rows[1]['roll_peak_deg'] == pytest.approx(rows[0]['roll_peak_deg'], rel=1e-6)
    with pytest.raises(PotholeStudyError, match="method = 'euler': one of dop853, rk4"):
        parse_pothole_study({**spec, 'method': 'euler'})
    with pytest.raises(PotholeStudyError, match="method = 'rk4': a nonlinear model's"):
        parse_pothole_study({**spec, 'model': 'linear', 'method': 'rk4'})
