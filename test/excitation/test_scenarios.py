"""Scenarios: what each one publishes, determinism, the random road's spectra, CSV playback."""

import math

import numpy as np
from panhard_ros.excitation import road
from panhard_ros.excitation.scenarios import (
    ExcitationSource,
    from_ros_names,
    ros_name,
    SCENARIOS,
    ScenarioSettings,
    settings_schema,
)
from panhard_ros.physics.parameters import ParameterError
import pytest
from scipy.signal import coherence, welch

G = 9.80665


def source(**settings):
    return ExcitationSource(ScenarioSettings(**settings))


def band_mean(f, p, lo, hi):
    sel = (f >= lo) & (f < hi)
    return np.mean(p[sel])


def write_csv(path, rows, header='time_s,left_m,right_m,lateral_acceleration_m_per_s2'):
    path.write_text(header + '\n' + '\n'.join(','.join(str(v) for v in r) for r in rows) + '\n')
    return path


@pytest.mark.parametrize('name', [n for n in SCENARIOS if n != 'csv'])
def test_every_scenario_gives_finite_samples_and_says_what_it_is(name):
    src = source(scenario=name)
    s = src.samples(0, 2000)
    for values in (s.left_m, s.right_m, s.left_rate_m_per_s, s.right_rate_m_per_s,
                   s.lateral_acceleration_m_per_s2):
        assert values.shape == (2000,) and np.all(np.isfinite(values))
    np.testing.assert_array_equal(s.time_s, np.arange(2000) / src.rate_hz)
    assert src.describe().startswith(name)


def test_lane_change_is_the_thesis_harmonic_on_a_flat_road():
    src = source(scenario='lane_change')
    s = src.samples(0, 1000)
    np.testing.assert_allclose(s.lateral_acceleration_m_per_s2,
                               0.3 * G * np.sin(2 * np.pi * 0.3 * s.time_s), rtol=0, atol=1e-12)
    assert not s.left_m.any() and not s.right_m.any()


def test_steady_turn_ramps_to_its_level_and_holds():
    src = source(scenario='steady_turn', turn_level_m_per_s2=-4.0, turn_ramp_s=2.0,
                 turn_start_s=1.0)
    t = src.times(0, 2000)
    a = src.samples(0, 2000).lateral_acceleration_m_per_s2
    assert np.all(a[t <= 1.0] == 0.0)
    assert a[np.argmin(np.abs(t - 2.0))] == pytest.approx(-2.0)
    assert np.all(a[t >= 3.0] == -4.0)


@pytest.mark.parametrize('phase, sign', [('in_phase', 1.0), ('out_of_phase', -1.0)])
def test_harmonic_road_in_and_out_of_phase(phase, sign):
    src = source(scenario='harmonic_road', road_phase=phase, road_amplitude_m=0.02,
                 road_frequency_hz=2.0)
    s = src.samples(0, 400)
    np.testing.assert_allclose(s.left_m, 0.02 * np.sin(4 * np.pi * s.time_s), atol=1e-15)
    np.testing.assert_array_equal(s.right_m, sign * s.left_m)
    np.testing.assert_array_equal(s.right_rate_m_per_s, sign * s.left_rate_m_per_s)


@pytest.mark.parametrize('depth, length, speed_kmh', [(0.025, 0.2, 60), (0.025, 0.2, 80),
                                                      (0.05, 0.5, 60)])
def test_pothole_is_a_half_sine_of_length_over_speed_under_one_side(depth, length, speed_kmh):
    src = source(scenario='pothole', pothole_depth_m=depth, pothole_length_m=length,
                 pothole_speed_m_per_s=speed_kmh / 3.6, pothole_side='left', pothole_start_s=0.5)
    n = src.count_until(1.0)
    s = src.samples(0, n)
    duration = length / (speed_kmh / 3.6)
    inside = s.left_m < 0
    # The rate is chosen so that the dip holds at least 10 samples.
    assert inside.sum() >= 10
    assert inside.sum() / src.rate_hz == pytest.approx(duration, abs=2 / src.rate_hz)
    assert s.left_m.min() == pytest.approx(-depth, rel=0.02)
    assert not s.right_m.any()
    t_in = s.time_s[inside]
    assert t_in.min() >= 0.5 and t_in.max() <= 0.5 + duration


def test_repeated_potholes_and_both_sides():
    src = source(scenario='pothole', pothole_side='both', pothole_repeat_s=2.0,
                 pothole_start_s=1.0)
    s = src.samples(0, src.count_until(8.0))
    starts = s.time_s[1:][(s.left_m[1:] < 0) & (s.left_m[:-1] == 0)]
    np.testing.assert_allclose(starts, [1.0, 3.0, 5.0, 7.0], atol=1.5 / src.rate_hz)
    np.testing.assert_array_equal(s.left_m, s.right_m)


def test_random_road_is_deterministic_for_a_seed_and_differs_between_seeds():
    a = source(scenario='random_road', seed=7).samples(1000, 3000)
    b = source(scenario='random_road', seed=7).samples(1000, 3000)
    c = source(scenario='random_road', seed=8).samples(1000, 3000)
    np.testing.assert_array_equal(a.left_m, b.left_m)
    np.testing.assert_array_equal(a.right_rate_m_per_s, b.right_rate_m_per_s)
    assert np.max(np.abs(a.left_m - c.left_m)) > 1e-3


def test_random_road_repeats_its_record_without_a_seam():
    src = source(scenario='random_road', road_record_s=10.0)
    n = int(10.0 * src.rate_hz)
    s = src.samples(0, 3 * n)
    np.testing.assert_array_equal(s.left_m[:n], s.left_m[n:2 * n])
    steps = np.abs(np.diff(s.left_m))
    assert steps[n - 1] < 5 * np.median(steps)   # the wrap is as smooth as any other step


@pytest.mark.parametrize('spectrum, road_class', [('thesis', 'rough'), ('iso8608', 'C')])
def test_published_random_road_has_its_target_psd_within_10_percent(spectrum, road_class):
    """
    Welch estimate of each published track against the target PSD, per third-octave band.

    Tolerance 10 % in every band from 0.2 Hz to 0.4 x the sample rate (600 s at 200 Hz; segments
    of 4096 samples with half overlap). Amplitudes are exact per line (deterministic-amplitude
    synthesis), so the residual is the estimator's own scatter.
    """
    src = source(scenario='random_road', road_spectrum=spectrum, road_class=road_class,
                 road_record_s=600.0, seed=11)
    s = src.samples(0, int(600.0 * src.rate_hz))
    target = src.spectrum
    lo = 0.2
    checked = 0
    while lo * 2 ** (1 / 3) <= 0.4 * src.rate_hz:
        hi = lo * 2 ** (1 / 3)
        for track in (s.left_m, s.right_m):
            f, p = welch(track, fs=src.rate_hz, nperseg=4096)
            expected = band_mean(f, target.psd(np.where(f > 0, f, 1.0)), lo, hi)
            assert band_mean(f, p, lo, hi) == pytest.approx(expected, rel=0.10), (lo, hi)
        lo, checked = hi, checked + 1
    assert checked >= 25


def test_published_iso_road_has_the_coherency_of_the_model():
    """Estimated left/right coherence within 0.1 of the model's gamma^2, 0.2 Hz to 20 Hz."""
    src = source(scenario='random_road', road_spectrum='iso8608', road_class='C',
                 road_record_s=600.0, road_speed_m_per_s=20.0, seed=5)
    s = src.samples(0, int(600.0 * src.rate_hz))
    f, c = coherence(s.left_m, s.right_m, fs=src.rate_hz, nperseg=4096)
    gamma2 = src.spectrum.coherency(f) ** 2
    sel = (f >= 0.2) & (f <= 20.0)
    for lo in (0.2, 0.5, 1, 2, 5, 10):
        band = sel & (f >= lo) & (f < 2 * lo)
        assert np.mean(c[band]) == pytest.approx(np.mean(gamma2[band]), abs=0.1), lo


def test_thesis_random_road_right_track_is_the_left_with_the_cross_slope_phase():
    src = source(scenario='random_road', road_record_s=20.0, seed=2)
    s = src.samples(0, int(20.0 * src.rate_hz))
    left, right = np.fft.rfft(s.left_m), np.fft.rfft(s.right_m)
    lines = np.abs(left) > 1e-9 * np.abs(left).max()
    np.testing.assert_allclose(np.abs(right[lines]), np.abs(left[lines]), rtol=1e-9)
    record = road.synthesize(src.spectrum, 20.0, 1 / src.rate_hz)
    phase = np.angle(right[lines] / left[lines])
    np.testing.assert_allclose(np.exp(1j * phase), np.exp(1j * record.phase_rad), atol=1e-6)


def test_csv_playback_keeps_the_files_times_and_values(tmp_path):
    rows = [(10.0, 0.0, 0.0, 0.0), (10.01, 0.001, -0.001, 0.5), (10.03, 0.002, 0.0, 1.0),
            (10.04, 0.0, 0.003, -1.0)]
    path = write_csv(tmp_path / 'r.csv', rows)
    src = source(scenario='csv', csv_path=str(path))
    assert src.sample_count == 4
    s = src.samples(0, 4)
    np.testing.assert_allclose(s.time_s, [0.0, 0.01, 0.03, 0.04], atol=1e-12)
    np.testing.assert_array_equal(s.left_m, [r[1] for r in rows])
    np.testing.assert_array_equal(s.lateral_acceleration_m_per_s2, [r[3] for r in rows])
    assert s.left_rate_m_per_s is None   # no rates in the file: sim_node takes the slope
    assert src.count_until(0.02) == 2 and src.count_until(100.0) == 4


def test_looped_csv_repeats_after_its_span_plus_one_step(tmp_path):
    path = write_csv(tmp_path / 'r.csv', [(0.0, 0.0, 0.0), (0.1, 0.01, 0.0), (0.2, 0.0, 0.0)],
                     header='time_s,left_m,right_m')
    src = source(scenario='csv', csv_path=str(path), csv_loop=True, duration_s=1.0)
    np.testing.assert_allclose(src.times(0, 7), [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6], atol=1e-12)
    assert not src.samples(0, 7).lateral_acceleration_m_per_s2.any()
    assert src.sample_count == 11   # t = 0 .. 1.0 s


def test_csv_errors_name_the_file_row_and_column(tmp_path):
    bad = write_csv(tmp_path / 'bad.csv', [(0.0, 0.0, 0.0), (0.1, 'x', 0.0)],
                    header='time_s,left_m,right_m')
    with pytest.raises(ValueError, match=r'bad.csv:3: left_m'):
        source(scenario='csv', csv_path=str(bad))
    with pytest.raises(ParameterError, match='csv scenario needs a file'):
        ScenarioSettings(scenario='csv')


def test_duration_bounds_the_sample_count():
    src = source(scenario='lane_change', duration_s=2.0, sample_rate_hz=100.0)
    assert src.sample_count == 201
    assert src.count_until(5.0) == 201 and src.count_until(-0.1) == 0
    assert source(scenario='lane_change').sample_count is None


def test_settings_are_validated_and_named_as_ros_parameters():
    with pytest.raises(ParameterError, match=r"road\.class = 'C' is not a class of road\."):
        from_ros_names({'scenario': 'random_road', 'road.class': 'C'})
    with pytest.raises(ParameterError, match=r'pothole\.repeat_s = 0\.001 s is shorter'):
        from_ros_names({'scenario': 'pothole', 'pothole.repeat_s': 0.001})
    with pytest.raises(ParameterError, match=r'unknown scenario setting\(s\) road\.colour'):
        from_ros_names({'road.colour': 'grey'})
    with pytest.raises(ParameterError, match=r'seed = 1\.5: expected an integer'):
        from_ros_names({'seed': 1.5})
    assert from_ros_names({'duration_s': 30}).duration_s == 30.0   # an integer for a float
    assert ros_name('road_speed_m_per_s') == 'road.speed_m_per_s'
    assert ros_name('speed_limit') == 'speed_limit'
    names = [row['ros_name'] for row in settings_schema()]
    assert len(names) == len(set(names)) and 'pothole.depth_m' in names


def test_pothole_rate_follows_the_dip_unless_set():
    assert source(scenario='pothole').rate_hz == 900.0   # 0.2 m at 60 km/h: 12 ms, 10 samples
    assert source(scenario='pothole', sample_rate_hz=250.0).rate_hz == 250.0
    assert source(scenario='random_road').rate_hz == 200.0
    assert math.isclose(source(scenario='lane_change', sample_rate_hz=50.0).rate_hz, 50.0)


def test_a_seeds_pattern_dips_its_wheels_at_once():
    """pothole.wheels V: the front left and the left wheels behind it; the others level."""
    settings = ScenarioSettings(scenario='pothole', pothole_wheels='V', pothole_start_s=0.2)
    source = ExcitationSource(settings)
    n = source.count_until(0.5)
    samples, wheels, heights, rates = source.wheel_samples(0, n, ('front', 'rear1', 'rear2'))
    assert wheels == ('front_left', 'front_right', 'rear1_left', 'rear1_right', 'rear2_left',
                      'rear2_right')
    both = ExcitationSource(ScenarioSettings(scenario='pothole', pothole_side='both',
                                             pothole_start_s=0.2)).samples(0, n)
    for j, wheel in enumerate(wheels):
        expected = both.left_m if wheel.endswith('left') else np.zeros(n)
        np.testing.assert_array_equal(heights[:, j], expected)
        np.testing.assert_array_equal(rates[:, j], both.left_rate_m_per_s
                                      if wheel.endswith('left') else np.zeros(n))
    assert heights.min() == pytest.approx(-settings.pothole_depth_m, rel=0.01)   # sampled
    assert 'pattern V' in source.describe()
    with pytest.raises(ParameterError, match="pothole_wheels = 'III'"):
        ScenarioSettings(scenario='lane_change', pothole_wheels='III')
