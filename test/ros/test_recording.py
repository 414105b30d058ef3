"""sim_node's MCAP recording, read back with mcap-ros2-support and, independently, rosbags."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from harness import Harness
from mcap.reader import make_reader, NonSeekingReader
from mcap_ros2.decoder import DecoderFactory
import numpy as np
import pytest
from readers import decode_everything
from rosbags.highlevel import AnyReader
import yaml

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[2]
G = 9.80665


def drive(rig, seconds=3.0):
    t0 = rig.start()
    for k in range(1, int(seconds / 0.05) + 1):
        t = t0 + 0.05 * k
        rig.deliver(lambda: rig.road(t, 0.005 * np.sin(3 * k * 0.05), 0.0), 'road_profile')
        rig.deliver(lambda: rig.lateral(t, 0.2 * G), 'lateral_acceleration')
        rig.advance(t)
    return t0


def test_recording_opens_in_both_readers_with_rosbag2_conventions(ros_context, tmp_path):
    path = tmp_path / 'run.mcap'
    rig = Harness(ros_context, overrides=[('recording.path', str(path))])
    try:
        drive(rig)
        final = rig.node.outputs()
    finally:
        rig.close()
    with open(path, 'rb') as f:
        reader = make_reader(f)
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        for channel in summary.channels.values():
            assert channel.message_encoding == 'cdr'
            qos = yaml.safe_load(channel.metadata['offered_qos_profiles'])
            assert qos[0]['history'] == 1 and qos[0]['reliability'] in (1, 2)
            assert channel.metadata['topic_type_hash'].startswith('RIHS01_')
            schema = summary.schemas[channel.schema_id]
            assert schema.encoding == 'ros2msg' and schema.name.count('/msg/') == 1
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    bag = yaml.safe_load(metadata['rosbag2']['serialized_metadata'])['rosbag2_bagfile_information']
    assert bag['storage_identifier'] == 'mcap' and bag['message_count'] > 500
    params = yaml.safe_load(metadata['panhard_ros/parameters']['parameters_yaml'])
    assert params['vehicle.sprung_mass_kg'] == 14111.0 and params['use_sim_time'] is True

    # mcap-ros2-support: decode everything; the last sprung odometry is the node's final state.
    topics, last_odom = {}, None
    with open(path, 'rb') as f:
        decoded = make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages()
        for _, channel, _, ros_msg in decoded:
            topics[channel.topic] = topics.get(channel.topic, 0) + 1
            if channel.topic == '/sprung/odometry':
                last_odom = ros_msg
    assert {'/road_profile', '/lateral_acceleration', '/forces', '/roll_centre',
            '/diagnostics', '/load_transfer', '/markers'} <= set(topics)
    assert topics['/road_profile'] == 60 and topics['/lateral_acceleration'] == 60
    assert last_odom.pose.pose.position.y == pytest.approx(final['sprung_y_m'], rel=1e-9)

    # Every message of every topic deserialises with rosbags, mcap-ros2-support and rclpy.
    assert decode_everything(path) == topics
    # rosbags, independently: same counts, log times on the node clock (sim time here).
    with AnyReader([path]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        # Every output has its channel and its messages (tyre_contact too, the linear model's).
        assert counts == topics and topics['/tyre_contact'] > 0
        stamps = [t for c, t, _ in reader.messages() if c.topic == '/forces']
        assert np.all(np.diff(stamps) > 0) and 100e9 <= stamps[0] < 110e9


def record_split(context, overrides, seconds, pattern, folder, topic):
    """Record a drive with splitting overrides; return the files and the count of topic in all."""
    rig = Harness(context, overrides=overrides)
    try:
        drive(rig, seconds)
    finally:
        rig.close()
    files = sorted(folder.glob(pattern))
    total = 0
    for f in files:
        with AnyReader([f]) as reader:
            total += sum(c.msgcount for c in reader.connections if c.topic == topic)
    return files, total


def test_splitting_by_duration_gives_readable_files(ros_context, tmp_path):
    files, total = record_split(
        ros_context, [('recording.path', str(tmp_path)), ('recording.split_duration_s', 1.0)],
        3.2, 'panhard_ros_*.mcap', tmp_path, '/forces')
    assert len(files) >= 3
    # One tick per 50 ms /clock step here: every tick's forces message is in one of the files.
    assert total >= 64


def test_full_disk_is_reported_and_the_simulation_goes_on(ros_context, tmp_path):
    full = tmp_path / 'full.mcap'
    full.symlink_to('/dev/full')   # every write fails with ENOSPC, as on a full disk
    rig = Harness(ros_context, overrides=[('recording.path', str(full)),
                                          ('recording.flush_period_s', 0.05)])
    try:
        t0 = drive(rig, 1.0)
        assert rig.node.recording.state.startswith('error')
        assert 'No space left' in rig.node.recording.state
        rig.advance(t0 + 2.0)
        assert rig.node.session.sim.steps_total >= 1900
    finally:
        rig.close()


def test_unwritable_path_is_reported(ros_context, tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('x')
    rig = Harness(ros_context, overrides=[('recording.path', str(blocker / 'run.mcap'))])
    try:
        drive(rig, 0.5)
        assert rig.node.recording.state.startswith('error')
        assert rig.node.recording.summary().startswith('error: ')
    finally:
        rig.close()


def recording_process(path, namespace, min_bytes):
    """Start sim_node recording to path in its own process; return once the file has min_bytes."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, '-m', 'panhard_ros.ros.sim_node', '--ros-args',
                             '-p', f'recording.path:={path}', '-r', f'__ns:={namespace}',
                             '--log-level', 'warn'], env=env)
    deadline = time.monotonic() + 30
    while (not path.exists() or path.stat().st_size < min_bytes) and time.monotonic() < deadline:
        time.sleep(0.1)
    return proc


def test_sigkill_loses_at_most_the_last_second(tmp_path):
    path = tmp_path / 'killed.mcap'
    proc = recording_process(path, '/kill_test', 200_000)
    try:
        killed_at = time.time()
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()
    last = None
    with open(path, 'rb') as f:
        try:
            for _, channel, message in NonSeekingReader(f).iter_messages(log_time_order=False):
                if channel.topic == '/kill_test/forces':
                    last = message.log_time
        except Exception:   # the torn end: everything before it was read
            pass
    assert last is not None
    assert killed_at - last * 1e-9 < 1.0


def test_splitting_by_size(ros_context, tmp_path):
    overrides = [('recording.path', str(tmp_path / 'sized.mcap')),
                 ('recording.split_size_mb', 0.05), ('recording.flush_period_s', 0.05)]
    files, total = record_split(ros_context, overrides, 3.0, 'sized_*.mcap', tmp_path,
                                '/road_profile')
    assert len(files) >= 2
    for f in files[:-1]:
        assert f.stat().st_size < 0.05e6 + 300_000   # one chunk past the limit at most
    assert total == 60


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_closes_the_recording_completely(tmp_path, sig):
    path = tmp_path / 'signalled.mcap'
    proc = recording_process(path, '/sig_rec', 100_000)
    try:
        proc.send_signal(sig)
        assert proc.wait(timeout=5) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
    # A complete file: summary and footer (the seeking reader needs them), the rosbag2 record,
    # and every message up to the stop.
    with open(path, 'rb') as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics.message_count > 100
        names = {m.name for m in reader.iter_metadata()}
    assert {'rosbag2', 'panhard_ros/parameters'} <= names
    with AnyReader([path]) as reader:
        assert sum(c.msgcount for c in reader.connections) == summary.statistics.message_count
