"""
Streaming reading of MCAP files, complete or torn (no footer after a crash).

Records are read in file order with mcap's StreamReader, chunk by chunk, so memory does not grow
with the file. A torn end stops the iteration; `ReadReport` then says how many bytes were read and
how many skipped.
"""

from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict

from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

MCAP_MAGIC = b'\x89MCAP0\r\n'


class NotMcapError(ValueError):
    """A file that does not start with the MCAP magic."""


def check_mcap(path) -> None:
    """Raise NotMcapError naming `path` unless it starts with the MCAP magic bytes."""
    with open(path, 'rb') as f:
        head = f.read(len(MCAP_MAGIC))
    if head != MCAP_MAGIC:
        what = 'it is empty' if not head else 'it does not start with the MCAP magic'
        raise NotMcapError(f'{path} is not an MCAP file: {what}')


@dataclass
class ReadReport:
    """What a streaming read got through."""

    file_bytes: int = 0
    bytes_read: int = 0
    messages: int = 0
    torn: bool = False
    error: str = ''
    metadata: Dict[str, list] = field(default_factory=dict)

    @property
    def bytes_skipped(self) -> int:
        """Return how many bytes at the end could not be read."""
        return max(self.file_bytes - self.bytes_read, 0)


class _Counting:
    """A read-only file wrapper that counts the bytes read."""

    def __init__(self, f):
        self._f = f
        self.position = 0

    def read(self, n=-1):
        data = self._f.read(n)
        self.position += len(data)
        return data


def iter_messages(path, report: ReadReport, metadata: bool = False):
    """
    Yield (topic, schema_name, log_time_ns, publish_time_ns, data) in file order.

    With `metadata`, each metadata record is yielded too, in its place, as
    (None, name, 0, 0, {key: value}); either way `report.metadata` collects them.
    """
    path = Path(path)
    report.file_bytes = path.stat().st_size
    schemas: Dict[int, Schema] = {}
    channels: Dict[int, Channel] = {}
    with open(path, 'rb') as f:
        counting = _Counting(f)
        try:
            for record in StreamReader(counting, skip_magic=False).records:
                report.bytes_read = counting.position
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Metadata):
                    report.metadata.setdefault(record.name, []).append(dict(record.metadata))
                    if metadata:
                        yield None, record.name, 0, 0, dict(record.metadata)
                elif isinstance(record, Message):
                    channel = channels[record.channel_id]
                    schema = schemas.get(channel.schema_id)
                    report.messages += 1
                    yield (channel.topic, schema.name if schema else '', record.log_time,
                           record.publish_time, record.data)
        except Exception as exc:   # noqa: B902 - any decoding error marks the torn end
            report.torn = True
            report.error = f'{type(exc).__name__}: {exc}'
        else:
            report.bytes_read = counting.position


def schemas_of(path):
    """Schemas by name (for decoders), read from the start of a file (complete or torn)."""
    found = {}
    with open(path, 'rb') as f:
        try:
            for record in StreamReader(f, skip_magic=False).records:
                if isinstance(record, Schema):
                    found[record.name] = record
                elif isinstance(record, Message):
                    break
        except Exception:   # noqa: B902 - a torn file: what was read is what there is
            pass
    return found
