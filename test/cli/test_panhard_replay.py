"""
panhard-replay on sim_node recordings: re-simulation, figures, torn and foreign files.

The recordings are the node's own (a live sim_node, marked ros) where what is tested is the
node's run; elsewhere they are written by the node's session and recorder without a node
(`ros.offline_recording`), so these tests run without a ROS process.
"""

import json
from pathlib import Path
import sys

import numpy as np
from panhard_ros.cli import replay
from panhard_ros.excitation.scenarios import Samples
from panhard_ros.replay_engine.decoding import recorded_topics
from panhard_ros.replay_engine.engines import ImuDeviation
from panhard_ros.ros.offline_recording import record_offline
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'ros'))
from harness import Harness  # noqa: E402, I100

G = 9.80665


def record(context, path, namespace='', seconds=6.0, start_s=100.0, overrides=()):
    rig = Harness(context, overrides=[('recording.path', str(path)), *overrides],
                  namespace=namespace)
    try:
        t0 = rig.start(start_s)
        for k in range(1, int(seconds / 0.02) + 1):
            t = t0 + 0.02 * k
            left = 0.01 * np.sin(2 * np.pi * 1.1 * (t - t0))
            right = 0.006 * np.sin(2 * np.pi * 1.7 * (t - t0))
            rig.deliver(lambda: rig.road(t, left, right), 'road_profile')
            rig.deliver(lambda: rig.lateral(t, 0.3 * G * np.sin(2 * np.pi * 0.5 * (t - t0))),
                        'lateral_acceleration')
            rig.advance(t)
    finally:
        rig.close()


def record_without_node(path, seconds=6.0, start_s=100.0, overrides=(), namespace=''):
    """Record the inputs of `record` through sim_node's session and recorder, without a node."""
    t = 0.02 * np.arange(1, int(seconds / 0.02) + 1)
    samples = Samples(t, 0.01 * np.sin(2 * np.pi * 1.1 * t), 0.006 * np.sin(2 * np.pi * 1.7 * t),
                      None, None, 0.3 * G * np.sin(2 * np.pi * 0.5 * t))
    return record_offline(path, samples, seconds, overrides=overrides, tick_period_s=0.02,
                          start_s=start_s, namespace=namespace)


@pytest.fixture(scope='module')
def recording(tmp_path_factory):
    path = tmp_path_factory.mktemp('rec') / 'drive.mcap'
    record_without_node(path)
    return path


@pytest.mark.ros
def test_replay_reproduces_a_live_node_recording(ros_context, tmp_path):
    path = tmp_path / 'live.mcap'
    record(ros_context, path, seconds=3.0)
    assert replay.main([str(path), '--out', str(tmp_path / 'out')]) == 0
    summary = json.loads((tmp_path / 'out' / 'summary.json').read_text())
    assert summary['replayed'] == 'as_run' and summary['tick_mismatches_as_run'] == 0
    dev = summary['max_deviation_as_run']
    assert dev['sprung_y_m'] == 0.0 and dev['sprung_z_m'] == 0.0, dev
    assert dev['sprung_roll_rad_relative'] < 1e-14 and dev['states_compared'] > 140, dev


def test_replay_reproduces_the_recording(recording, tmp_path, capsys):
    assert replay.main([str(recording), '--out', str(tmp_path)]) == 0
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['parameters_from'] == 'recording' and not summary['torn']
    dev = summary['max_deviation_from_recorded']
    assert dev['sprung_roll_rad'] < 1e-9 and dev['sprung_y_m'] < 1e-9
    assert summary['simulated_duration_s'] == pytest.approx(6.0, abs=0.05)
    assert 3.0 < summary['sprung_roll_peak_deg'] < 12.0   # 0.3 g near the roll resonance
    assert summary['iso2631_lateral_Wd_rms_m_per_s2'] > 0.1
    assert summary['iso2631_vertical_Wk_vdv_m_per_s1_75'] > 0
    assert 0 < summary['peak_abs_load_transfer_ratio'] <= 1
    assert summary['roll_centre_y_range_m'][0] < summary['roll_centre_y_range_m'][1]
    for name in ('timeseries.csv', 'psd.csv', 'timeseries.png', 'psd.png'):
        assert (tmp_path / name).is_file(), name
    assert 'largest deviation from recorded' in capsys.readouterr().out


@pytest.mark.ros
def test_replay_remakes_the_recorded_imu_samples_to_the_bit(ros_context, tmp_path, capsys):
    """A noisy, biased IMU off the cg, in a namespace: every recorded sample re-made as run."""
    path = tmp_path / 'imu.mcap'
    record(ros_context, path, namespace='bus', seconds=2.0, overrides=[
        ('imu.rate_hz', 200.0), ('imu.mount_y_m', 0.5), ('imu.mount_z_m', 0.8),
        ('imu.accelerometer_noise_m_per_s2', 0.05), ('imu.gyroscope_bias_rad_per_s', 0.01),
        ('imu.seed', 11)])
    out = tmp_path / 'out'
    assert replay.main([str(path), '--out', str(out)]) == 0   # its topics from the recording
    imu = json.loads((out / 'summary.json').read_text())['imu_deviation_as_run']
    assert imu['samples_compared'] == pytest.approx(2.0 * 200, abs=2), imu
    assert imu['angular_velocity_rad_per_s'] == 0.0 and imu['specific_force_m_per_s2'] == 0.0
    assert imu['remade_unmatched'] == 0 and imu['recorded_unmatched'] == 0, imu
    assert 'imu re-made as run, largest deviation' in capsys.readouterr().out


def test_imu_samples_are_matched_by_stamp_and_the_strays_counted():
    check = ImuDeviation()
    check.add(0, [10, 20, 30], [(0.1, 1.0, 9.8), (0.2, 1.1, 9.7), (0.3, 1.2, 9.6)])
    check.add(1, [20, 30, 40], [(0.2, 1.1, 9.7), (0.35, 1.2, 9.4), (0.4, 1.3, 9.5)])
    check.add(0, [50], [(0.5, 1.4, 9.4)])
    summary = check.summary()
    assert summary['samples_compared'] == 2
    assert summary['angular_velocity_rad_per_s'] == pytest.approx(0.05)
    assert summary['specific_force_m_per_s2'] == pytest.approx(0.2)
    # 10 was never recorded (older than the recorded 40); 40 was never re-made; 50 waits.
    assert summary['remade_unmatched'] == 2 and summary['recorded_unmatched'] == 1


@pytest.mark.ros
def test_replay_reproduces_a_recording_at_wall_clock_times(ros_context, tmp_path):
    """Stamps of 1.8e9 s (float resolution 0.24 us) through the recording and the replay."""
    path = tmp_path / 'wall.mcap'
    record(ros_context, path, seconds=2.0, start_s=1.797e9 + 0.3333333)
    assert replay.main([str(path), '--out', str(tmp_path / 'out')]) == 0
    summary = json.loads((tmp_path / 'out' / 'summary.json').read_text())
    dev = summary['max_deviation_from_recorded']
    assert dev['sprung_roll_rad'] < 1e-9 and dev['sprung_y_m'] < 1e-9, dev
    assert summary['simulated_duration_s'] == pytest.approx(2.0, abs=0.05)


def test_torn_file_is_read_up_to_the_tear(recording, tmp_path, capsys):
    data = recording.read_bytes()
    torn = tmp_path / 'torn.mcap'
    torn.write_bytes(data[:int(len(data) * 0.6)])
    assert replay.main([str(torn), '--out', str(tmp_path / 'out')]) == 0
    summary = json.loads((tmp_path / 'out' / 'summary.json').read_text())
    assert summary['torn'] and summary['bytes_skipped'] > 0
    assert 0.5 < summary['simulated_duration_s'] < 5.0
    assert 'torn file' in capsys.readouterr().out


@pytest.mark.ros
def test_a_namespaced_recording_is_replayed_on_its_own_topics_and_options_override(
        ros_context, tmp_path, capsys):
    path = tmp_path / 'ns.mcap'
    record(ros_context, path, namespace='veh', seconds=1.0)
    # The recording names the node's topics as it resolved them (/veh/...): no options needed.
    assert replay.main([str(path), '--out', str(tmp_path / 'a')]) == 0
    summary = json.loads((tmp_path / 'a' / 'summary.json').read_text())
    assert summary['replayed'] == 'as_run'
    # As run, through the recorded quaternion (its conversion rounds within a few ulp).
    assert summary['max_deviation_from_recorded']['sprung_roll_rad'] < 1e-16
    assert summary['sprung_roll_rms_rad'] > 0
    # An option still overrides: without the node's own odometry there is nothing to compare.
    capsys.readouterr()
    assert replay.main([str(path), '--out', str(tmp_path / 'b'), '--odometry-topic',
                        '/sprung/odometry']) == 2
    assert 'no recorded sim_node ticks on /sprung/odometry' in capsys.readouterr().err
    # A recording that names only its node (before the topics were recorded): the outputs in
    # the node's namespace.
    assert recorded_topics({'node': '/veh/sim_node'}) == {
        'sprung_odom': '/veh/sprung/odometry', 'imu': '/veh/imu'}


def test_missing_file(tmp_path, capsys):
    assert replay.main([str(tmp_path / 'none.mcap')]) == 2
    assert 'no file' in capsys.readouterr().err


def test_given_parameters_override_the_recorded_ones(recording, tmp_path):
    soft = tmp_path / 'soft.yaml'
    soft.write_text('vehicle:\n  spring_rate_n_per_m: 350000.0\n')
    assert replay.main([str(recording), '--out', str(tmp_path / 'soft'), '--params',
                        str(soft)]) == 0
    summary = json.loads((tmp_path / 'soft' / 'summary.json').read_text())
    assert summary['parameters_from'] == str(soft)
    # A softer vehicle than the one recorded: the re-simulation departs from the recording.
    assert summary['max_deviation_from_recorded']['sprung_roll_rad'] > 1e-3
    bad = tmp_path / 'bad.yaml'
    bad.write_text('vehicle:\n  sprung_mass_kg: -1.0\n')
    assert replay.main([str(recording), '--out', str(tmp_path / 'bad'), '--params',
                        str(bad)]) == 2


@pytest.mark.parametrize('content', [b'', b'# panhard_ros\n\nnot a recording\n'],
                         ids=['empty', 'text'])
def test_a_file_that_is_not_mcap_is_refused_and_leaves_no_folder(tmp_path, capsys, content):
    path = tmp_path / 'notes.mcap'
    path.write_bytes(content)
    out = tmp_path / 'report'
    assert replay.main([str(path), '--out', str(out)]) == 2
    err = capsys.readouterr().err
    assert 'is not an MCAP file' in err and str(path) in err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ['notes.mcap']


def test_a_recording_without_the_input_topics_is_refused(recording, tmp_path, capsys):
    out = tmp_path / 'report'
    code = replay.main([str(recording), '--out', str(out), '--road-topic', '/nope',
                        '--lateral-topic', '/nothing'])
    assert code == 2
    err = capsys.readouterr().err
    assert 'no input samples on /nope or /nothing' in err and '/road_profile' in err
    assert not out.exists()


@pytest.mark.parametrize('option,value', [('--window', '0'), ('--window', '-5'),
                                          ('--step', '0'), ('--window', 'nan')])
def test_bad_arguments_are_refused(recording, tmp_path, capsys, option, value):
    with pytest.raises(SystemExit) as exit_info:
        replay.main([str(recording), '--out', str(tmp_path / 'r'), option, value])
    assert exit_info.value.code == 2
    assert option in capsys.readouterr().err
    assert not (tmp_path / 'r').exists()


def test_report_time_starts_at_the_first_input_sample(recording, tmp_path):
    """Figures and time_s count from the excitation's start, not from the node's start."""
    assert replay.main([str(recording), '--out', str(tmp_path)]) == 0
    summary = json.loads((tmp_path / 'summary.json').read_text())
    with open(tmp_path / 'timeseries.csv') as f:
        header = f.readline().strip().split(',')
        first = dict(zip(header, f.readline().strip().split(',')))
    assert header[0] == 'time_s' and header[-1] == 'stamp_s'
    assert 0.0 <= float(first['time_s']) < 0.011
    origin = summary['time_origin_stamp_s']
    assert float(first['stamp_s']) == pytest.approx(origin + float(first['time_s']), abs=1e-6)
    # The recording's first samples are stamped 0.02 s after the node's first state.
    assert summary['reported_duration_s'] == pytest.approx(
        summary['simulated_duration_s'] - 0.02, abs=0.0015)


@pytest.mark.ros
def test_replay_as_run_reproduces_a_run_with_samples_that_came_too_late(ros_context, tmp_path):
    """
    Samples that came too late: as run the live states come back to the bit, as stamped not.

    Each sample arrives after the simulation passed the sample before it: the node held that
    one instead of interpolating, so the run is not the ideal one. The samples are counted
    late, live and in the replay alike.
    """
    path = tmp_path / 'late.mcap'
    rig = Harness(ros_context, overrides=[('recording.path', str(path))])
    try:
        t0 = rig.start()
        for k in range(1, 40):
            t = t0 + 0.02 * k
            rig.deliver(lambda: rig.road(t, 0.01 * (k % 3), 0.0), 'road_profile')
            rig.deliver(lambda: rig.lateral(t, 0.5 * (k % 2)), 'lateral_acceleration')
            rig.advance(t + 0.015)   # past this sample before the next one arrives
        live_late = dict(rig.node.session.late)
    finally:
        rig.close()
    assert live_late['road_profile'] >= 35 and live_late['lateral_acceleration'] >= 35
    assert replay.main([str(path), '--out', str(tmp_path / 'run')]) == 0
    summary = json.loads((tmp_path / 'run' / 'summary.json').read_text())
    assert summary['replayed'] == 'as_run' and summary['late_inputs'] == live_late
    as_run, as_stamped = summary['max_deviation_as_run'], summary['max_deviation_as_stamped']
    assert as_run['states_compared'] > 60 and summary['tick_mismatches_as_run'] == 0
    # Positions to the bit; the roll as the odometry's quaternion rounds it (a few 1e-18 rad).
    assert as_run['sprung_y_m'] == 0.0 and as_run['sprung_z_m'] == 0.0, as_run
    assert as_run['sprung_roll_rad_relative'] < 1e-14, as_run
    assert as_stamped['sprung_roll_rad_relative'] > 1e-3
    assert summary['max_deviation_from_recorded'] == as_run
    assert replay.main([str(path), '--out', str(tmp_path / 'ideal'), '--as-stamped']) == 0
    ideal = json.loads((tmp_path / 'ideal' / 'summary.json').read_text())
    assert ideal['replayed'] == 'as_stamped'
    assert ideal['max_deviation_from_recorded'] == ideal['max_deviation_as_stamped']
    assert ideal['sprung_roll_rms_rad'] != summary['sprung_roll_rms_rad']


@pytest.mark.ros
def test_replay_as_run_follows_pauses_resets_and_parameter_changes(ros_context, tmp_path):
    """The recording has them in their places; the replay as run applies them there."""
    from rclpy.parameter import Parameter
    from std_srvs.srv import SetBool, Trigger
    path = tmp_path / 'events.mcap'
    rig = Harness(ros_context, overrides=[('recording.path', str(path))])
    try:
        pause = rig.driver.create_client(SetBool, 'sim_node/pause')
        reset = rig.driver.create_client(Trigger, 'sim_node/reset')
        t0 = rig.start()
        assert rig.spin_until(lambda: pause.service_is_ready() and reset.service_is_ready())

        def call(client, request):
            future = client.call_async(request)
            assert rig.spin_until(future.done)
            return future.result()

        def drive(k0, k1):
            for k in range(k0, k1):
                t = t0 + 0.02 * k
                rig.deliver(lambda: rig.road(t, 0.01 * np.sin(0.7 * k), 0.0), 'road_profile')
                rig.deliver(lambda: rig.lateral(t, 2.0 * np.sin(0.3 * k)),
                            'lateral_acceleration')
                rig.advance(t - 0.005)
        drive(1, 30)
        assert call(pause, SetBool.Request(data=True)).success
        drive(30, 40)
        assert call(pause, SetBool.Request(data=False)).success
        drive(40, 60)
        assert call(reset, Trigger.Request()).success
        drive(60, 80)
        result = rig.node.set_parameters([Parameter('vehicle.spring_rate_n_per_m',
                                                    value=350e3)])[0]
        assert result.successful
        drive(80, 120)
    finally:
        rig.close()
    assert replay.main([str(path), '--out', str(tmp_path / 'run')]) == 0
    summary = json.loads((tmp_path / 'run' / 'summary.json').read_text())
    assert summary['events_as_run'] == {'pause': 1, 'resume': 1, 'reset': 1, 'parameters': 1}
    as_run = summary['max_deviation_as_run']
    assert summary['tick_mismatches_as_run'] == 0 and as_run['states_compared'] > 200
    assert as_run['sprung_y_m'] == 0.0 and as_run['sprung_z_m'] == 0.0, as_run
    assert as_run['sprung_roll_rad_relative'] < 1e-14, as_run
    # As stamped knows nothing of them: it departs from the recording.
    assert summary['max_deviation_as_stamped']['sprung_roll_rad_relative'] > 1e-3


def test_replay_needs_neither_rclpy_nor_message_packages(recording, tmp_path):
    """The replay is the library and the recording: it runs with every ROS package blocked."""
    import subprocess
    block = (
        'import sys\n'
        'class Block:\n'
        '    def find_spec(self, name, path=None, target=None):\n'
        '        top = name.split(".")[0]\n'
        '        if top in ("rclpy", "rosidl_runtime_py") or top.endswith(("_msgs", "_srvs")):\n'
        '            raise ImportError(f"blocked: {name}")\n'
        'sys.meta_path.insert(0, Block())\n'
        'from panhard_ros.cli import replay\n'
        f'sys.exit(replay.main([{str(recording)!r}, "--out", {str(tmp_path / "out")!r}]))\n')
    root = Path(__file__).resolve().parents[2]
    result = subprocess.run([sys.executable, '-c', block], capture_output=True, text=True,
                            timeout=120, env={**__import__('os').environ, 'PYTHONPATH': str(root)})
    assert result.returncode == 0, result.stderr[-2000:]
    summary = json.loads((tmp_path / 'out' / 'summary.json').read_text())
    assert summary['replayed'] == 'as_run'
    assert summary['max_deviation_as_run']['sprung_y_m'] == 0.0


TABLES = [('vehicle.spring_table_compression_m', [-0.1, 0.0, 0.05, 0.1]),
          ('vehicle.spring_table_force_n', [-40e3, 0.0, 26e3, 70e3]),
          ('vehicle.damper_table_velocity_m_per_s', [-1.0, 0.0, 1.0]),
          ('vehicle.damper_table_force_n', [-45e3, 0.0, 15e3])]


@pytest.mark.parametrize('elements', [[], TABLES], ids=['linear_elements', 'force_tables'])
@pytest.mark.ros
def test_replay_of_a_nonlinear_recording_counts_the_lift_offs(ros_context, tmp_path, elements):
    """model.kind nonlinear: a pothole in a turn bounces the inner wheel; replayed to 1e-9."""
    path = tmp_path / 'nonlinear.mcap'
    rig = Harness(ros_context, overrides=[('recording.path', str(path)),
                                          ('model.kind', 'nonlinear'), *elements])
    try:
        t0 = rig.start()
        for k in range(1, 201):
            t = t0 + 0.01 * k
            s = t - t0
            left = -0.05 * np.sin(np.pi * (s - 0.5) / 0.1) if 0.5 < s < 0.6 else 0.0
            rig.deliver(lambda: rig.road(t, left, 0.0), 'road_profile')
            rig.deliver(lambda: rig.lateral(t, 0.3 * G), 'lateral_acceleration')
            rig.advance(t)
        live = rig.node.session.contact_counts()
    finally:
        rig.close()
    assert live['lift_offs_left'] >= 1
    out = tmp_path / 'report'
    assert replay.main([str(path), '--out', str(out)]) == 0
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['model_kind'] == 'nonlinear' and summary['replayed'] == 'as_run'
    for deviation in (summary['max_deviation_as_run'], summary['max_deviation_as_stamped']):
        assert max(deviation[k] for k in ('sprung_y_m', 'sprung_z_m', 'sprung_roll_rad')) < 1e-9
    assert summary['tyre_contact_events'] == live
    assert summary['time_with_tyre_lift_off_s'] == pytest.approx(live['airborne_left_s'],
                                                                 abs=0.0011)
    # Counted at every step of the report (from the first input sample): the same lift-offs.
    assert summary['tyre_lift_offs'] == live['lift_offs_left'] + live['lift_offs_right']
    assert summary['min_tyre_force_n'] == 0.0


@pytest.mark.parametrize('model,rod', [(('model.kind', 'nonlinear'), 'length'),
                                       (('model.dof', 9), 'force')],
                         ids=['nonlinear_length', 'dof9_force'])
@pytest.mark.ros
def test_replay_of_an_actuated_recording_applies_the_recorded_commands(ros_context, tmp_path,
                                                                       model, rod):
    """Commands recorded with the inputs: replayed as run and as stamped to 1e-9."""
    path = tmp_path / 'actuated.mcap'
    rig = Harness(ros_context, overrides=[
        ('recording.path', str(path)), model, ('actuator.panhard_rod_mode', rod),
        ('actuator.anti_roll_enabled', True)])
    value = {'length': {'position': 0.02}, 'force': {'effort': 8000.0}}[rod]
    try:
        t0 = rig.start()
        for k in range(1, 151):
            t = t0 + 0.01 * k
            s = t - t0
            rig.deliver(lambda: rig.lateral(t, 0.3 * G * np.sin(2 * np.pi * 0.5 * s)),
                        'lateral_acceleration')
            rig.deliver(lambda: rig.road(t, 0.0, 0.0), 'road_profile')
            rig.deliver(lambda: rig.command(t - 0.01, 'anti_roll',
                                            effort=-8000.0 * np.sin(2 * np.pi * 0.5 * s)),
                        'anti_roll_command')
            if k % 50 < 25:   # a square wave on the rod
                rig.deliver(lambda: rig.command(t - 0.01, 'panhard_rod', **value),
                            'panhard_rod_command')
            else:
                rig.deliver(lambda: rig.command(t - 0.01, 'panhard_rod',
                                                **dict.fromkeys(value, 0.0)),
                            'panhard_rod_command')
            rig.advance(t)
        live = rig.node.outputs()
    finally:
        rig.close()
    assert abs(live['anti_roll_moment_n_m']) > 1000.0
    out = tmp_path / 'report'
    assert replay.main([str(path), '--out', str(out)]) == 0
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['replayed'] == 'as_run'
    as_run = summary['max_deviation_as_run']
    assert as_run['sprung_y_m'] == 0.0 and as_run['sprung_z_m'] == 0.0   # to the bit
    for deviation in (summary['max_deviation_as_run'], summary['max_deviation_as_stamped']):
        assert max(deviation[k] for k in ('sprung_y_m', 'sprung_z_m', 'sprung_roll_rad')) < 1e-9
    assert summary['simulated_duration_s'] == pytest.approx(1.5, abs=0.05)
