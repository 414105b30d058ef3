"""Read every message of a recording with the three readers users have: rosbags, mcap, rclpy."""

import importlib

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader


def message_class(type_name):
    """Return the rclpy message class of pkg/msg/Type."""
    package, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), name)


def decode_everything(path):
    """
    Deserialise every message with rosbags, mcap-ros2-support and rclpy; return counts per topic.

    Each reader raises on a message it cannot read; the three must agree on the counts.
    """
    counts = {}
    with AnyReader([path]) as reader:
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    mcap_counts, rclpy_counts = {}, {}
    with open(path, 'rb') as f:
        summary = make_reader(f).get_summary()
        schemas = {cid: summary.schemas[c.schema_id].name for cid, c in summary.channels.items()}
    with open(path, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, _ in reader.iter_decoded_messages():
            mcap_counts[channel.topic] = mcap_counts.get(channel.topic, 0) + 1
            deserialize_message(message.data, message_class(schemas[channel.id]))
            rclpy_counts[channel.topic] = rclpy_counts.get(channel.topic, 0) + 1
    assert counts == mcap_counts == rclpy_counts, (counts, mcap_counts, rclpy_counts)
    return counts
