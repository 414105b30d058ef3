"""Study files: their cases and validation, one case's metrics, the shipped section 4.5 study."""

import math
from pathlib import Path

from panhard_ros.analysis import thesis
from panhard_ros.analysis.study import (
    cases,
    FREQUENCY_METRICS,
    load_study,
    parse_study,
    run_case,
    StudyError,
)
import pytest

ROOT = Path(__file__).resolve().parents[2]
THESIS_STUDY = ROOT / 'studies' / 'thesis_4_5.yaml'


def study(**overrides):
    data = {'name': 't', 'vehicle': 'highway_bus',
            'vary': {'vehicle.spring_rate_n_per_m': [350e3, 480e3, 1050e3],
                     'scenario.road.class': ['smooth', 'rough']},
            'scenario': {'scenario': 'random_road'}, 'seeds': [0, 1], 'duration_s': 5.0,
            'metrics': ['sprung_roll_frequency_hz', 'sim_sprung_roll_rms_deg']}
    data.update(overrides)
    return parse_study(data)


def test_one_at_a_time_cases_are_the_nominal_and_each_other_value_per_seed():
    s = study()
    c = cases(s)
    # nominal + 2 spring rates (480 kN/m is the nominal) + 1 class (rough is nominal), 2 seeds
    assert len(c) == (1 + 2 + 1) * 2
    assert c[0]['changes'] == {} and {x['seed'] for x in c} == {0, 1}
    assert len({x['id'] for x in c}) == len(c)
    assert [x['id'] for x in cases(study())] == [x['id'] for x in c]   # stable ids


def test_grid_design_and_frequency_only_metrics_need_one_seed():
    s = study(design='grid', metrics=['sprung_roll_frequency_hz'])
    c = cases(s)
    assert len(c) == 3 * 2 and {x['seed'] for x in c} == {0}
    # What defines a case defines its id: another duration is another set of cases.
    longer = {x['id'] for x in cases(study(duration_s=6.0))}
    assert longer.isdisjoint(x['id'] for x in cases(study()))


@pytest.mark.parametrize('overrides, fragment', [
    ({'colour': 'red'}, 'unknown key(s) colour'),
    ({'design': 'random'}, "design = 'random'"),
    ({'vary': {'vehicle.spring_rate': [1.0]}}, "no vehicle parameter 'spring_rate'"),
    ({'vary': {'vehicle.sprung_mass_kg': {'range': [1, 2]}}}, 'expected [start, stop, count'),
    ({'vary': {'model.dof': [9]}}, 'vary vehicle.<name>, scenario.<setting> or control.active'),
    ({'vary': {'scenario.road.colour': ['grey']}}, 'unknown scenario setting(s) road.colour'),
    ({'metrics': ['comfort']}, 'metrics: unknown comfort'),
    ({'seeds': [-1]}, 'seeds = [-1]'),
    ({'vehicle': 'no_such_bus'}, "vehicle = 'no_such_bus'"),
    ({'scenario': {'scenario': 'random_road', 'road.class': 'C'}}, 'the nominal case is invalid'),
])
def test_bad_study_files_are_refused_naming_the_key(overrides, fragment):
    with pytest.raises(StudyError) as exc:
        study(**overrides)
    assert fragment in str(exc.value)


def test_a_bad_value_is_a_failed_case_not_an_error():
    s = study(vary={'vehicle.spring_rate_n_per_m': [-1.0]}, metrics=['sprung_roll_frequency_hz'])
    bad = cases(s)[1]
    row = run_case(bad)
    assert row['status'] == 'failed' and 'spring_rate_n_per_m = -1.0' in row['error']
    assert row['vehicle.spring_rate_n_per_m'] == -1.0 and row['compute_s'] >= 0


def test_the_shipped_study_reproduces_the_roll_frequency_against_spring_rate():
    s = load_study(THESIS_STUDY)
    assert set(s.metrics) <= set(FREQUENCY_METRICS) | {m for m in s.metrics if m.startswith('sim')}
    by_rate = {c['changes'].get('vehicle.spring_rate_n_per_m'): c for c in cases(s)
               if set(c['changes']) <= {'vehicle.spring_rate_n_per_m'} and c['seed'] == 0}
    for k_s, expected_hz in thesis.ROLL_FREQUENCY_VS_SPRING_RATE_HZ.items():
        case = dict(by_rate[k_s], metrics=['sprung_roll_frequency_hz'])
        row = run_case(case)
        assert row['status'] == 'ok', row['error']
        assert row['sprung_roll_frequency_hz'] == pytest.approx(expected_hz, rel=0.03)


def test_time_domain_metrics_agree_with_the_random_response():
    """60 s of the rough road: simulated rms roll and vertical acceleration near H S H's."""
    s = load_study(THESIS_STUDY)
    nominal = dict(cases(s)[0], metrics=['random_sprung_roll_rms_deg', 'sim_sprung_roll_rms_deg',
                                         'random_sprung_az_rms_m_per_s2',
                                         'sim_sprung_az_rms_m_per_s2', 'sim_peak_abs_ltr'])
    row = run_case(nominal)
    assert row['status'] == 'ok', row['error']
    assert row['sim_sprung_roll_rms_deg'] == pytest.approx(row['random_sprung_roll_rms_deg'],
                                                           rel=0.25)
    assert row['sim_sprung_az_rms_m_per_s2'] == pytest.approx(
        row['random_sprung_az_rms_m_per_s2'], rel=0.15)
    assert 0 < row['sim_peak_abs_ltr'] <= 1.0
    assert not math.isnan(row['sim_sprung_roll_rms_deg'])


@pytest.mark.parametrize('key, nominal, metric, rising', [
    ('vehicle.spring_rate_n_per_m', 480e3, 'sprung_roll_frequency_hz', True),
    ('vehicle.damping_n_s_per_m', 32920.0, 'lateral_0_3g_peak_sprung_roll_deg', False),
    ('vehicle.sprung_mass_kg', 14111.0, 'sprung_roll_frequency_hz', False),
])
def test_section_4_5_trends(key, nominal, metric, rising):
    """Stiffer springs raise the roll frequency, damping lowers the 0.3 g peak, mass lowers f."""
    s = load_study(THESIS_STUDY)
    rows = {}
    for c in cases(s):
        if set(c['changes']) <= {key} and c['seed'] == 0:
            rows[c['changes'].get(key, nominal)] = run_case(dict(c, metrics=[metric]))[metric]
    values = [rows[k] for k in sorted(rows)]
    assert len(values) >= 3 and values == sorted(values, reverse=not rising)


def test_a_nonlinear_study_counts_lift_offs_and_gives_the_rollover_thresholds():
    """model.kind nonlinear: a seed-002 pothole (after the 2 s settling) bounces the wheel."""
    metrics = ['sim_time_wheel_off_s', 'sim_lift_offs', 'sim_peak_abs_ltr',
               'rollover_first_lift_g', 'rollover_tilt_lift_deg', 'sprung_roll_frequency_hz']
    rows = {}
    for kind in ('linear', 'nonlinear'):
        s = parse_study({'name': kind, 'vehicle': 'heavy_truck_offset_payload',
                         'model': {'kind': kind}, 'vary': {},
                         'scenario': {'scenario': 'pothole', 'pothole.depth_m': 0.05,
                                      'pothole.length_m': 0.5, 'pothole.start_s': 3.0},
                         'seeds': [0], 'duration_s': 3.0, 'metrics': metrics})
        rows[kind] = run_case(cases(s)[0])
        assert rows[kind]['status'] == 'ok', rows[kind]['error']
    linear, nonlinear = rows['linear'], rows['nonlinear']
    assert nonlinear['sim_lift_offs'] >= 1 and nonlinear['sim_time_wheel_off_s'] > 0.0
    # The linear model's tyre force goes below zero for longer and more often.
    assert linear['sim_time_wheel_off_s'] > nonlinear['sim_time_wheel_off_s']
    assert linear['sim_lift_offs'] > nonlinear['sim_lift_offs']
    assert nonlinear['sim_peak_abs_ltr'] == 1.0
    # The static thresholds are the vehicle's (README table), whichever kind the study runs.
    for row in rows.values():
        assert row['rollover_first_lift_g'] == pytest.approx(0.7521, abs=1e-4)
        assert row['rollover_tilt_lift_deg'] == pytest.approx(37.12, abs=0.01)
    # The frequency domain of a nonlinear study is its small-motion limit, with overturning.
    assert nonlinear['sprung_roll_frequency_hz'] < linear['sprung_roll_frequency_hz']


def test_a_study_compares_the_passive_and_the_controlled_vehicle():
    """Vary control.active: the controller in the loop rolls less and says what it cost."""
    from panhard_ros.analysis.study import cases, parse_study, run_case
    study = parse_study({
        'vehicle': 'highway_bus', 'model': {'kind': 'nonlinear'}, 'design': 'grid',
        'vary': {'control.active': [False, True]},
        'scenario': {'scenario': 'lane_change'}, 'duration_s': 4.0,
        'metrics': ['sim_sprung_roll_peak_deg', 'sim_anti_roll_peak_moment_kn_m',
                    'sim_anti_roll_mean_power_kw']})
    rows = {row.get('control.active', False): row for row in map(run_case, cases(study))}
    passive, active = rows[False], rows[True]
    assert passive['status'] == active['status'] == 'ok', (passive, active)
    assert active['sim_sprung_roll_peak_deg'] < 0.5 * passive['sim_sprung_roll_peak_deg']
    assert passive['sim_anti_roll_peak_moment_kn_m'] == 0.0
    assert 0.0 < active['sim_anti_roll_peak_moment_kn_m'] <= 60.0
    assert active['sim_anti_roll_mean_power_kw'] > 0.0
    with pytest.raises(StudyError, match='control.active'):
        parse_study({'vary': {'control.gain': [1.0]}})
