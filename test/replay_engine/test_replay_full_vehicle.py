"""A full vehicle's recordings replayed (the three-axle truck), without ROS."""

import numpy as np
import panhard_ros
from panhard_ros.excitation.scenarios import Samples
from panhard_ros.physics.full_vehicle_parameters import flat_parameters, ros_parameters
from panhard_ros.resources import config_path
from panhard_ros.ros.offline_recording import record_offline
import pytest
import yaml

WHEELS = ('front_left', 'front_right', 'rear1_left', 'rear1_right', 'rear2_left', 'rear2_right')


def truck_overrides(**extra):
    text = config_path('three_axle_truck_load_b.yaml').read_text()
    return [*flat_parameters(ros_parameters(yaml.safe_load(text))).items(), *extra.items()]


def truck_samples(duration_s=6.0, rate_hz=100.0):
    """Return a lane change at 0.2 g on a road of two sines (each track its own, with rates)."""
    t = np.arange(1, int(round(duration_s * rate_hz)) + 1) / rate_hz
    left, right = 0.01 * np.sin(2 * np.pi * 1.3 * t), 0.008 * np.sin(2 * np.pi * 2.1 * t + 0.5)
    lateral = 0.2 * 9.81 * np.sin(2 * np.pi * 0.4 * t) * (t < 2.5)
    return Samples(t, left, right, 0.01 * 2 * np.pi * 1.3 * np.cos(2 * np.pi * 1.3 * t),
                   0.008 * 2 * np.pi * 2.1 * np.cos(2 * np.pi * 2.1 * t + 0.5), lateral)


@pytest.fixture(scope='module')
def recordings(tmp_path_factory):
    folder = tmp_path_factory.mktemp('truck')
    samples = truck_samples()
    braking = -2.0 * np.clip(samples.time_s - 2.0, 0.0, 1.0)   # a braking ramp from 2 s
    made = {}
    for kind, extra in (('wheels', {'imu.rate_hz': 200.0, 'imu.mount_x_m': 1.5,
                                    'imu.gyroscope_noise_rad_per_s': 0.01}),
                        ('front', {'input.road_speed_m_per_s': 60 / 3.6})):
        made[kind] = folder / f'{kind}.mcap'
        made[f'{kind}_session'] = record_offline(
            made[kind], samples, 6.0, overrides=truck_overrides(**extra), lag_s=0.015,
            longitudinal_m_per_s2=braking)
    return made


@pytest.mark.parametrize('kind', ['wheels', 'front'])
def test_a_full_vehicle_recording_replays_as_run_to_the_bit(recordings, replayed, kind):
    session = recordings[f'{kind}_session']
    result = replayed(kind)
    dev = result.deviation_as_run
    assert dev['sprung_y_m'] == 0.0 and dev['sprung_z_m'] == 0.0, dev
    # Roll and pitch come back through the recorded quaternion: within an ulp of the angles.
    assert dev['sprung_roll_rad_relative'] < 1e-15 and dev['sprung_pitch_rad_relative'] < 1e-15
    assert dev['states_compared'] == 601 and result.summary()['tick_mismatches_as_run'] == 0
    # The node's own counts: late samples (the lag) and none rejected.
    assert result.summary()['late_inputs'] == dict(session.late) and sum(session.late.values())
    assert set(session.accepted) == {'road_profile', 'lateral_acceleration',
                                     'longitudinal_acceleration'}
    # The Run: the modal filter over the inputs the session stepped with, to its end state.
    x = session.sim.stepper.x
    assert np.abs(result.run.states[-1] - x).max() < 1e-9 * np.abs(x).max()
    assert isinstance(result.run, panhard_ros.FullVehicleRun)
    pitch = result.run['sprung_pitch_rad']
    assert pitch.max() - pitch.min() > 1e-3   # the braking pitched it
    stamped = result.deviation_as_stamped
    assert stamped['states_compared'] == 600   # (the first: the grid's origin, at rest)
    # As stamped departs where the samples came 15 ms late (the node held the last ones).
    assert 1e-3 < stamped['sprung_roll_rad_relative'] < 0.25, stamped


@pytest.mark.parametrize('speed', [0.0, 60 / 3.6])
def test_samples_taken_at_their_stamps_replay_as_stamped_as_run(tmp_path, speed):
    samples = truck_samples(3.0)
    path = tmp_path / 'prompt.mcap'
    record_offline(path, samples, 3.0, lag_s=0.0,
                   overrides=truck_overrides(**{'input.road_speed_m_per_s': speed}),
                   longitudinal_m_per_s2=-0.5 * np.ones_like(samples.time_s))
    result = panhard_ros.replay(path)
    assert result.deviation_as_stamped['states_compared'] == 300
    for key in ('sprung_y_m', 'sprung_z_m', 'sprung_roll_rad', 'sprung_pitch_rad'):
        assert result.deviation_as_stamped[f'{key}_relative'] < 1e-9, key


def test_the_imu_of_a_full_vehicle_is_remade_on_every_axis_to_the_bit(replayed):
    imu = replayed('wheels').imu_deviation
    assert imu['samples_compared'] == 1201, imu
    assert imu['angular_velocity_rad_per_s'] == 0.0 and imu['specific_force_m_per_s2'] == 0.0
    assert imu['remade_unmatched'] == imu['recorded_unmatched'] == 0


def test_the_summary_has_each_axle_and_wheel_and_the_report_writes(replayed, tmp_path):
    result = replayed('front')
    summary = result.summary()
    assert summary['model_dof'] == 14 and summary['replayed'] == 'as_run'
    for axle in ('front', 'rear1', 'rear2'):
        assert 0.0 < summary[f'{axle}_peak_abs_load_transfer_ratio'] < 1.0
    for wheel in WHEELS:
        assert summary[f'min_tyre_force_{wheel}_n'] > 0.0
        assert summary[f'tyre_lift_offs_{wheel}'] == 0
    figures = result.run.figures(summary['ltr_threshold'])
    for key in ('peak_abs_load_transfer_ratio', 'rear1_peak_abs_load_transfer_ratio',
                'min_tyre_force_front_left_n', 'sprung_roll_rms_rad'):
        assert figures[key] == pytest.approx(summary[key], rel=1e-12), key
    result.write(tmp_path / 'report')
    header = (tmp_path / 'report' / 'timeseries.csv').read_text().splitlines()[0]
    assert header.startswith('time_s,road_left_m,road_right_m,lateral_acceleration_m_per_s2')
    assert (tmp_path / 'report' / 'psd.csv').is_file()
    rows = result.psd_rows
    assert rows and all(np.isfinite(r['sprung_roll_rad_predicted_psd']) for r in rows)


def test_a_speed_that_changes_replays_as_run_to_the_bit_and_as_stamped(tmp_path):
    """road_speed samples (braking from 60 to 30 km/h): both ways, the distance's delays."""
    samples = truck_samples(3.0)
    speed = 60 / 3.6 * (1.0 - 0.5 * samples.time_s / 3.0)
    path = tmp_path / 'braking.mcap'
    session = record_offline(path, samples, 3.0, lag_s=0.0, speed_m_per_s=speed,
                             overrides=truck_overrides(**{'input.road_speed_m_per_s': 60 / 3.6}))
    assert session.accepted['road_speed'] == len(samples.time_s)
    result = panhard_ros.replay(path)
    dev = result.deviation_as_run
    assert dev['sprung_y_m'] == 0.0 and dev['sprung_z_m'] == 0.0, dev
    for key in ('sprung_y_m', 'sprung_z_m', 'sprung_roll_rad', 'sprung_pitch_rad'):
        assert result.deviation_as_stamped[f'{key}_relative'] < 1e-9, key
    # The rear axle met the road later than at a constant 60 km/h: the runs differ.
    constant = tmp_path / 'constant.mcap'
    record_offline(constant, samples, 3.0, lag_s=0.0,
                   overrides=truck_overrides(**{'input.road_speed_m_per_s': 60 / 3.6}))
    other = panhard_ros.replay(constant).run
    rear = 'road_rear2_left_m'
    assert np.abs(result.run[rear] - other[rear]).max() > 1e-3
    assert np.array_equal(result.run['road_front_left_m'], other['road_front_left_m'])
