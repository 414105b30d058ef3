"""
MCAP files as rosbag2 writes them, from serialised (CDR) messages.

Profile `ros2`; schemas `pkg/msg/Type` in `ros2msg` with their dependencies concatenated; channels
with message encoding `cdr` and the metadata rosbag2 reads (`offered_qos_profiles` as a YAML list
with integer enums, which is what a reader assumes when a torn file has no metadata record, and
`topic_type_hash`); on close, the `rosbag2` metadata record with `serialized_metadata`. Files split
by size and by duration; `flush()` closes the open chunk, so a crash loses at most what came after
the last flush. Nothing here imports rclpy.
"""

from dataclasses import dataclass, field
import os
from pathlib import Path
from typing import Dict, List, Optional

from mcap.writer import CompressionType, Writer
import yaml

INFINITE = {'sec': 2147483647, 'nsec': 4294967295}
COMPRESSION = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
               'none': CompressionType.NONE}


MCAP_TIME_END_NS = 2**64   # MCAP times are uint64 nanoseconds


def publish_time_ns(stamp_ns: int, log_time_ns: int) -> int:
    """
    MCAP publish time of a message stamped `stamp_ns`: the stamp, as rosbag2's send time.

    A zero stamp, or one MCAP cannot hold (before the epoch, or past uint64), gives the log
    time: the message's own bytes still carry the stamp it was sent with.
    """
    return stamp_ns if 0 < stamp_ns < MCAP_TIME_END_NS else log_time_ns


class RecordingError(OSError):
    """A file could not be opened or written; the recording has stopped."""


def qos_yaml(reliable: bool, depth: int, transient_local: bool = False) -> str:
    """rosbag2's offered_qos_profiles YAML (metadata version 8: integer enums)."""
    profile = {
        'history': 1, 'depth': depth, 'reliability': 1 if reliable else 2,
        'durability': 1 if transient_local else 2, 'deadline': dict(INFINITE),
        'lifespan': dict(INFINITE), 'liveliness': 1,
        'liveliness_lease_duration': dict(INFINITE), 'avoid_ros_namespace_conventions': False,
    }
    return yaml.safe_dump([profile], sort_keys=False)


@dataclass
class Topic:
    """A topic to record: name, type, schema text, QoS YAML and type hash."""

    name: str
    type_name: str
    definition: str
    qos: str
    type_hash: Optional[str] = None
    count: int = 0


@dataclass
class _File:
    path: Path
    stream: object
    writer: Writer
    channels: Dict[str, int] = field(default_factory=dict)
    start_ns: Optional[int] = None
    end_ns: Optional[int] = None
    count: int = 0
    counts: Dict[str, int] = field(default_factory=dict)


class McapRecorder:
    """Write messages to `base` (a .mcap file, or a folder that gets timestamped files)."""

    def __init__(self, base, split_size_bytes: int = 0, split_duration_s: float = 0.0,
                 compression: str = 'zstd', chunk_size: int = 256 * 1024, stamp: str = 'run'):
        if compression not in COMPRESSION:
            raise ValueError(f'compression = {compression!r}: must be one of '
                             f'{", ".join(COMPRESSION)}')
        base = Path(base)
        self._folder = base if base.suffix != '.mcap' else None
        self._base = base
        self._stamp = stamp
        self.split_size_bytes = int(split_size_bytes)
        self.split_duration_ns = int(split_duration_s * 1e9)
        self._compression = COMPRESSION[compression]
        self._chunk_size = chunk_size
        self._topics: Dict[str, Topic] = {}
        self._metadata: List[tuple] = []
        self._file: Optional[_File] = None
        self.paths: List[Path] = []
        self.message_count = 0
        self.closed = False

    # --- files ----------------------------------------------------------------------------------
    def _next_path(self) -> Path:
        n = len(self.paths)
        if self._folder is not None:
            return self._folder / f'{self._stamp}_{n}.mcap'
        if self.split_size_bytes or self.split_duration_ns:
            return self._base.with_name(f'{self._base.stem}_{n}.mcap')
        return self._base

    def _open(self):
        path = self._next_path()
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            stream = open(path, 'wb')
            writer = Writer(stream, chunk_size=self._chunk_size, compression=self._compression)
            writer.start(profile='ros2', library='panhard_ros')
        except OSError as exc:
            raise RecordingError(exc.errno, f'cannot open {path}: {exc.strerror or exc}') from exc
        self._file = _File(path, stream, writer)
        self.paths.append(path)

        def head():
            # The metadata and the channels: a file's head can fill the stream's buffer, and so
            # meet a full disk here as well as at a message.
            for name, meta in self._metadata:
                writer.add_metadata(name, meta)
            for topic in self._topics.values():
                self._register(topic)
        self._guard(head)

    def _register(self, topic: Topic):
        f = self._file
        schema = f.writer.register_schema(name=topic.type_name, encoding='ros2msg',
                                          data=topic.definition.encode())
        metadata = {'offered_qos_profiles': topic.qos}
        if topic.type_hash:
            metadata['topic_type_hash'] = topic.type_hash
        f.channels[topic.name] = f.writer.register_channel(
            topic=topic.name, message_encoding='cdr', schema_id=schema, metadata=metadata)

    def _close_file(self):
        f = self._file
        if f is None:
            return
        self._file = None
        try:
            f.writer.add_metadata('rosbag2', {'serialized_metadata': self._bag_metadata(f)})
            f.writer.finish()
            f.stream.close()
        except OSError as exc:
            raise RecordingError(exc.errno, f'cannot finish {f.path}: {exc}') from exc

    def _bag_metadata(self, f: _File) -> str:
        start = f.start_ns or 0
        duration = (f.end_ns or start) - start
        topics = [{
            'topic_metadata': {'name': t.name, 'type': t.type_name, 'serialization_format': 'cdr',
                               'offered_qos_profiles': t.qos,
                               'type_description_hash': t.type_hash or ''},
            'message_count': f.counts.get(t.name, 0),
        } for t in self._topics.values()]
        info = {
            'version': 8, 'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': f.count, 'topics_with_message_count': topics,
            'compression_format': '', 'compression_mode': '',
            'relative_file_paths': [f.path.name],
            'files': [{'path': f.path.name, 'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': duration}, 'message_count': f.count}],
            'custom_data': {}, 'ros_distro': os.environ.get('ROS_DISTRO', 'kilted'),
        }
        return yaml.safe_dump({'rosbag2_bagfile_information': info}, sort_keys=False)

    # --- recording ------------------------------------------------------------------------------
    def add_topic(self, topic: Topic):
        """Declare a topic; it is registered in the current and every later file."""
        self._topics[topic.name] = topic
        if self._file is not None:
            self._guard(lambda: self._register(topic))

    def add_metadata(self, name: str, values: Dict[str, str], repeat: bool = True):
        """
        Write a metadata record now, in its place among the messages (closing the open chunk).

        With `repeat`, it is written again at the start of every later file (parameters); an
        event is written once.
        """
        if repeat:
            self._metadata.append((name, dict(values)))
        if self._file is not None:
            writer = self._file.writer
            self._guard(lambda: (writer.flush(), writer.add_metadata(name, dict(values))))

    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int):
        """Write one serialised message (log time = receive time, publish time = send time)."""
        if self.closed:
            return
        for name, value in (('log time', log_time_ns), ('publish time', publish_time_ns)):
            if not 0 <= value < MCAP_TIME_END_NS:
                raise ValueError(f'{topic}: {name} {value} ns is not an MCAP time '
                                 f'(0 .. 2^64 - 1 ns)')
        if self._file is None:
            self._open()
        f = self._file
        if f.start_ns is not None and (
                (self.split_duration_ns and log_time_ns - f.start_ns >= self.split_duration_ns)
                or (self.split_size_bytes and f.stream.tell() >= self.split_size_bytes)):
            self._close_file()
            self._open()
            f = self._file
        self._guard(lambda: f.writer.add_message(
            channel_id=f.channels[topic], log_time=log_time_ns, publish_time=publish_time_ns,
            data=data))
        f.start_ns = log_time_ns if f.start_ns is None else min(f.start_ns, log_time_ns)
        f.end_ns = log_time_ns if f.end_ns is None else max(f.end_ns, log_time_ns)
        f.count += 1
        f.counts[topic] = f.counts.get(topic, 0) + 1
        self._topics[topic].count += 1
        self.message_count += 1

    def _guard(self, action):
        try:
            action()
        except OSError as exc:
            self.closed = True
            raise RecordingError(exc.errno, f'cannot write {self._file.path}: '
                                 f'{exc.strerror or exc}') from exc

    def flush(self):
        """Close the open chunk and flush the file, bounding what a crash can lose."""
        if self._file is not None and not self.closed:
            self._guard(self._file.writer.flush)

    def close(self):
        """Finish the current file (summary, footer, rosbag2 metadata); idempotent."""
        if self.closed and self._file is None:
            return
        self.closed = True
        self._close_file()

    @property
    def current_path(self) -> Optional[Path]:
        """Return the file being written, or None."""
        return self._file.path if self._file is not None else None
