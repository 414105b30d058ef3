"""panhard_ros.replay: the library's replay on recordings of the node's session, without ROS."""

import json

import numpy as np
import panhard_ros
from panhard_ros.cli import replay as replay_cli
from panhard_ros.excitation.scenarios import ExcitationSource, ScenarioSettings
from panhard_ros.replay_engine import Replay, ReplayError
from panhard_ros.ros.offline_recording import record_offline
import pytest


def scenario_samples(name='lane_change_rough_road', duration_s=8.0, rate_hz=100.0):
    source = ExcitationSource(ScenarioSettings(scenario=name, duration_s=duration_s,
                                               sample_rate_hz=rate_hz))
    return source.samples(0, source.count_until(duration_s))


@pytest.fixture(scope='module')
def recordings(tmp_path_factory):
    folder = tmp_path_factory.mktemp('recordings')
    samples = scenario_samples()
    made = {}
    for kind, overrides in (('linear', [('imu.rate_hz', 200.0),
                                        ('imu.accelerometer_noise_m_per_s2', 0.05),
                                        ('imu.seed', 3)]),
                            ('nonlinear', [('model.kind', 'nonlinear')]),
                            ('nonlinear_rk4', [('model.kind', 'nonlinear'),
                                               ('integration.method', 'rk4')])):
        made[kind] = folder / f'{kind}.mcap'
        record_offline(made[kind], samples, 8.0, overrides=overrides)
    return made


@pytest.mark.parametrize('kind', ['linear', 'nonlinear'])
def test_the_summary_is_the_commands_summary_json_value_for_value(recordings, replayed, kind,
                                                                  tmp_path):
    result = replayed(kind)
    assert replay_cli.main([str(recordings[kind]), '--out', str(tmp_path / 'cli')]) == 0
    assert result.summary() == json.loads((tmp_path / 'cli' / 'summary.json').read_text())
    result.write(tmp_path / 'api')
    for name in ('timeseries.csv', 'psd.csv'):
        assert ((tmp_path / 'api' / name).read_bytes()
                == (tmp_path / 'cli' / name).read_bytes()), name
    assert (tmp_path / 'api' / 'timeseries.png').is_file()


@pytest.mark.parametrize('kind', ['linear', 'nonlinear'])
def test_as_run_reproduces_the_sessions_states_to_the_bit(replayed, kind):
    result = replayed(kind)
    dev = result.deviation_as_run
    assert dev['sprung_y_m'] == 0.0 and dev['sprung_z_m'] == 0.0, dev
    # The roll comes back through the recorded quaternion: within an ulp of the angle.
    assert dev['sprung_roll_rad_relative'] < 1e-15 and dev['states_compared'] == 801, dev
    assert result.deviation_as_stamped['sprung_roll_rad_relative'] < 1e-9
    assert result.summary()['replayed'] == 'as_run' and result.run.kind == kind
    if kind == 'linear':
        imu = result.imu_deviation
        assert imu['samples_compared'] == 1601 and imu['angular_velocity_rad_per_s'] == 0.0
        assert imu['specific_force_m_per_s2'] == 0.0, imu
    else:
        assert result.summary()['tyre_contact_events']['switches_unresolved'] == 0


def test_an_rk4_run_replays_as_run_to_the_bit_by_rk4(replayed):
    """integration.method is recorded with the node's parameters, and the replay steps by it."""
    fast, accurate = replayed('nonlinear_rk4'), replayed('nonlinear')
    assert fast.deviation_as_run['sprung_y_m'] == 0.0 and fast.deviation_as_run[
        'sprung_z_m'] == 0.0, fast.deviation_as_run
    assert fast.deviation_as_run['sprung_roll_rad_relative'] < 1e-15
    assert fast.summary()['tyre_contact_events']['switches_unresolved'] == 0
    # The other method's run: near it (1e-6 of the roll's range), not the same bits.
    roll = fast.run.to_pandas(['sprung_roll_rad'])['sprung_roll_rad'].to_numpy()
    other = accurate.run.to_pandas(['sprung_roll_rad'])['sprung_roll_rad'].to_numpy()
    assert 0.0 < np.abs(roll - other).max() <= 1e-5 * np.ptp(other)


def test_the_run_holds_every_step_from_the_first_input_sample(replayed):
    result = replayed('linear')
    run = result.run
    assert len(run) == round(result.summary()['reported_duration_s'] / run.step_s)
    assert run.origin_s == result.summary()['time_origin_stamp_s']
    np.testing.assert_allclose(np.diff(run.time_s), run.step_s, rtol=1e-6)
    figures = run.figures(result.summary()['ltr_threshold'])
    for key, value in figures.items():
        assert value == pytest.approx(result.summary()[key], rel=1e-12), key
    frame = run.to_pandas(['sprung_roll_rad', 'tyre_left', 'road_left_m'])
    assert frame.shape == (len(run), 3) and frame.index.name == 'time_s'


def test_the_chunked_form_gives_the_same_steps_and_figures(recordings, replayed):
    whole = replayed('nonlinear')
    replay = Replay(recordings['nonlinear'], window_s=1.0)
    chunks = list(replay.chunks())
    assert len(chunks) >= 2   # as run: 4096 steps at most a chunk
    states = np.vstack([chunk.run.states for chunk in chunks])
    assert states.tobytes() == whole.run.states.tobytes()
    # The figures summed in other blocks: the same to rounding (MTVV's running sums).
    chunked, summary = replay.result.summary(), whole.summary()
    assert chunked.keys() == summary.keys()
    for key, value in summary.items():
        if isinstance(value, float):
            assert chunked[key] == pytest.approx(value, rel=1e-12, abs=1e-15), key
        else:
            assert chunked[key] == value, key
    bare = panhard_ros.replay(recordings['nonlinear'], keep=False)
    assert bare.run is None and bare.summary() == whole.summary()


def test_as_stamped_on_request_and_bad_requests_named(recordings, tmp_path):
    stamped = panhard_ros.replay(recordings['linear'], as_stamped=True)
    assert stamped.summary()['replayed'] == 'as_stamped'
    assert stamped.summary()['max_deviation_from_recorded'] == stamped.deviation_as_stamped
    with pytest.raises(ReplayError, match='no file'):
        panhard_ros.replay(tmp_path / 'none.mcap')
    with pytest.raises(ReplayError, match='step_s'):
        panhard_ros.replay(recordings['linear'], step_s=-1.0)
    with pytest.raises(ReplayError, match='no input samples on /nope'):
        panhard_ros.replay(recordings['linear'], road_topic='/nope', lateral_topic='/nada',
                           as_stamped=True)


def test_a_session_started_at_clock_zero_replays_as_run(tmp_path):
    path = tmp_path / 'zero.mcap'
    record_offline(path, scenario_samples('lane_change', 2.0), 2.0, start_s=0.0)
    result = panhard_ros.replay(path)
    assert result.summary()['replayed'] == 'as_run'
    assert result.deviation_as_run['sprung_y_m'] == 0.0
    assert result.deviation_as_run['states_compared'] == 201


def test_a_block_stepped_at_once_is_the_blocks_ticks_one_by_one(tmp_path, monkeypatch):
    """Late samples, rejected ones and the IMU: the at-once path gives the same bits."""
    from panhard_ros.replay_engine.engines import AsRun
    samples = scenario_samples('lane_change_rough_road', 6.0, 137.0)
    samples.left_m[::97] = 5.0   # beyond input.max_road_elevation_m: rejected
    path = tmp_path / 'late.mcap'
    session = record_offline(path, samples, 6.0, lag_s=0.035, overrides=[
        ('imu.rate_hz', 500.0), ('imu.gyroscope_noise_rad_per_s', 0.01)])
    assert session.late['road_profile'] > 100 and session.rejected['road_profile']['out_of_range']
    taken = []
    at_once = AsRun.ticks_at_once
    monkeypatch.setattr(AsRun, 'ticks_at_once',
                        lambda self, c, t: taken.append(at_once(self, c, t)) or taken[-1])
    fast = panhard_ros.replay(path, window_s=0.5)   # blocks of half a second
    assert sum(taken) >= len(taken) - 1 > 5   # all but the first block
    monkeypatch.setattr(AsRun, 'ticks_at_once', lambda self, c, t: False)
    slow = panhard_ros.replay(path, window_s=0.5)
    assert fast.summary() == slow.summary()
    assert fast.run.states.tobytes() == slow.run.states.tobytes()
    assert fast.deviation_as_run['sprung_y_m'] == 0.0 and fast.imu_deviation[
        'specific_force_m_per_s2'] == 0.0
    assert fast.summary()['late_inputs'] == dict(session.late)
    assert fast.summary()['rejected_inputs'] == {
        topic: dict(counts) for topic, counts in session.rejected.items() if counts}
