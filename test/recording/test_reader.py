"""recording.reader: chunks read as message blocks, with or without their index, and torn ends."""

from geometry_msgs.msg import AccelStamped
from mcap.writer import CompressionType, IndexType, Writer
import numpy as np
from panhard_ros.recording.reader import iter_records, MessageBlock, ReadReport
import pytest
from rclpy.serialization import serialize_message


def write(path, index_types, compression=CompressionType.ZSTD, messages=3000):
    """Write an MCAP with two channels (one schema) and metadata between its messages."""
    with open(path, 'wb') as f:
        writer = Writer(f, chunk_size=20_000, compression=compression, index_types=index_types)
        writer.start('ros2', 'test')
        schema = writer.register_schema('geometry_msgs/msg/AccelStamped', 'ros2msg', b'')
        channels = [writer.register_channel(f'/a{k}', 'cdr', schema) for k in range(2)]
        msg = AccelStamped()
        for k in range(messages):
            msg.accel.linear.y = float(k)
            writer.add_message(channels[k % 2], 10 * k, serialize_message(msg), 10 * k + 1)
            if k == messages // 2:
                writer.add_metadata('half', {'k': str(k)})
        writer.finish()


def read(path):
    report, blocks, other = ReadReport(), [], []
    for item in iter_records(path, report):
        (blocks if isinstance(item, MessageBlock) else other).append(item)
    return report, blocks, other


@pytest.mark.parametrize('index_types', [IndexType.ALL, IndexType.NONE])
@pytest.mark.parametrize('compression', [CompressionType.ZSTD, CompressionType.LZ4,
                                         CompressionType.NONE])
def test_every_message_in_file_order(tmp_path, index_types, compression):
    path = tmp_path / 'x.mcap'
    write(path, index_types, compression)
    report, blocks, other = read(path)
    assert not report.torn and report.messages == 3000 and report.bytes_skipped == 0
    log = np.concatenate([b.log_time_ns for b in blocks])
    np.testing.assert_array_equal(log, 10 * np.arange(3000))
    np.testing.assert_array_equal(np.concatenate([b.publish_time_ns for b in blocks]), log + 1)
    assert len(blocks) > 5   # chunk by chunk
    ids = [c.id for c in other if type(c).__name__ == 'Channel']
    assert np.concatenate([b.channel for b in blocks]).tolist() == [ids[k % 2]
                                                                    for k in range(3000)]
    payload = blocks[-1].payload(len(blocks[-1]) - 1)
    assert payload[:4] == serialize_message(AccelStamped())[:4] and len(payload) == 68
    assert report.metadata['half'] == [{'k': '1500'}]
    names = [type(r).__name__ for r in other]
    assert names.index('Metadata') > names.index('Channel')


def test_a_torn_file_gives_what_came_before_the_tear(tmp_path):
    path = tmp_path / 'x.mcap'
    write(path, IndexType.ALL)
    data = path.read_bytes()
    torn = tmp_path / 'torn.mcap'
    torn.write_bytes(data[:len(data) // 2])
    report, blocks, _ = read(torn)
    assert report.torn and 0 < report.messages < 3000 and report.bytes_skipped > 0
    log = np.concatenate([b.log_time_ns for b in blocks])
    np.testing.assert_array_equal(log, 10 * np.arange(len(log)))
