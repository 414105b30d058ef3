"""
Streaming reading of MCAP files, complete or torn (no footer after a crash), a chunk at a time.

The records are read in file order; a chunk's messages come as one `MessageBlock` (arrays of their
channels, times and payload offsets into the decompressed chunk), so a reader can decode a
chunk's fixed-layout messages with numpy instead of one Python object per message, and memory
does not grow with the file. Schemas, channels and metadata are parsed by the `mcap` package's
record classes; the message index, chunk index and summary records are skipped (a stream in file
order does not need them). A torn end stops the iteration; `ReadReport` then says how many bytes
were read and how many skipped.
"""

from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
import struct
from typing import Dict, NamedTuple

from mcap.data_stream import ReadDataStream
from mcap.records import Channel, Metadata, Schema
import numpy as np

MCAP_MAGIC = b'\x89MCAP0\r\n'
# Record opcodes (MCAP specification, "Records").
_FOOTER, _SCHEMA, _CHANNEL, _MESSAGE, _CHUNK, _MESSAGE_INDEX, _METADATA = (
    0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x0C)
_RECORD = struct.Struct('<BQ')            # opcode, content length
_CHUNK_HEAD = struct.Struct('<QQQI')      # start, end time, uncompressed size, crc
_MESSAGE_HEAD = 2 + 4 + 8 + 8             # channel id, sequence, log time, publish time


class NotMcapError(ValueError):
    """A file that does not start with the MCAP magic."""


class TornError(ValueError):
    """The file ends inside a record, or without its footer."""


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


class MessageBlock(NamedTuple):
    """
    Messages in file order (a chunk's, or one outside chunks) as arrays into `data`.

    Message i is on channel `channel[i]`, logged at `log_time_ns[i]`, published at
    `publish_time_ns[i]`; its payload is data[start[i]:start[i] + length[i]].
    """

    data: bytes
    channel: np.ndarray
    log_time_ns: np.ndarray
    publish_time_ns: np.ndarray
    start: np.ndarray
    length: np.ndarray

    def __len__(self):
        return len(self.channel)

    def payload(self, i: int) -> bytes:
        """Return message i's payload."""
        start = int(self.start[i])
        return self.data[start:start + int(self.length[i])]

    @classmethod
    def join(cls, blocks) -> 'MessageBlock':
        """Return consecutive blocks as one (their payloads copied into one buffer)."""
        if len(blocks) == 1:
            return blocks[0]
        offsets = np.cumsum([0] + [len(b.data) for b in blocks[:-1]])
        return cls(b''.join(b.data for b in blocks),
                   *(np.concatenate([getattr(b, name) for b in blocks])
                     for name in ('channel', 'log_time_ns', 'publish_time_ns')),
                   np.concatenate([b.start + offset for b, offset in zip(blocks, offsets)]),
                   np.concatenate([b.length for b in blocks]))

    def rows(self, i: np.ndarray) -> 'MessageBlock':
        """Return the messages at indices (or mask) `i`."""
        return MessageBlock(self.data, self.channel[i], self.log_time_ns[i],
                            self.publish_time_ns[i], self.start[i], self.length[i])


def rows_of(view: np.ndarray, starts: np.ndarray, size: int) -> np.ndarray:
    """Return the bytes view[start:start + size] for each of `starts`, as rows of a copy."""
    if size <= 16:   # a record's field: an index per byte costs less than a window view's setup
        return view[np.asarray(starts)[:, None] + np.arange(size)]
    return np.lib.stride_tricks.sliding_window_view(view, size)[starts]


def _message_block(data: bytes, positions) -> MessageBlock:
    """Return the messages whose records start at `positions` of `data` (opcode first)."""
    view = np.frombuffer(data, np.uint8)
    positions = np.asarray(positions, dtype=np.int64)

    def field_at(offset, dtype):
        return rows_of(view, positions + offset, np.dtype(dtype).itemsize).view(dtype)[:, 0]

    length = field_at(1, '<u8').astype(np.int64) - _MESSAGE_HEAD
    return MessageBlock(data, field_at(9, '<u2').astype(np.int64),
                        field_at(15, '<u8').astype(np.int64),
                        field_at(23, '<u8').astype(np.int64),
                        positions + 9 + _MESSAGE_HEAD, length)


def _parse(record_class, content: bytes):
    return record_class.read(ReadDataStream(BytesIO(content)))


def _decompress(compression: str, data: bytes, size: int) -> bytes:
    if compression == 'zstd':
        import zstandard
        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    if compression == 'lz4':
        import lz4.frame
        return lz4.frame.decompress(data)
    if compression == '':
        return data
    raise ValueError(f'chunk compression {compression!r} is not supported')


def _scan(data: bytes, start: int, end: int, messages: list):
    """Yield the schemas and channels of data[start:end]; note where its messages start."""
    unpack, pos = _RECORD.unpack_from, start
    while pos < end:
        opcode, length = unpack(data, pos)
        if opcode == _MESSAGE:
            messages.append(pos)
        elif opcode == _SCHEMA:
            yield _parse(Schema, data[pos + 9:pos + 9 + length])
        elif opcode == _CHANNEL:
            yield _parse(Channel, data[pos + 9:pos + 9 + length])
        pos += 9 + length
    if pos != end:
        raise TornError('a chunk whose last record runs past its end')


def _indexed(data: bytes, indexes):
    """
    Return a chunk's message positions from its message index records, and the gaps.

    The gaps between the messages hold its schemas and channels. None if the index does not
    fit the chunk.
    """
    offsets = np.sort(np.concatenate([
        np.frombuffer(content, '<u8', offset=6, count=(len(content) - 6) // 8)[1::2]
        for content in indexes]).astype(np.int64))
    view = np.frombuffer(data, np.uint8)
    if not len(offsets) or offsets[-1] + 9 + _MESSAGE_HEAD > len(data) or offsets[0] < 0:
        return None
    if np.any(view[offsets] != _MESSAGE):
        return None
    ends = offsets + 9 + rows_of(view, offsets + 1, 8).view('<u8')[:, 0].astype(np.int64)
    if np.any(ends[:-1] > offsets[1:]) or ends[-1] > len(data):
        return None
    starts = np.concatenate([[0], ends])
    stops = np.concatenate([offsets, [len(data)]])
    gap = stops > starts
    return offsets, list(zip(starts[gap].tolist(), stops[gap].tolist()))


def _chunk(content: bytes, indexes=()):
    """Yield a chunk's schemas, channels and its messages (one MessageBlock)."""
    _, _, size, _ = _CHUNK_HEAD.unpack_from(content, 0)
    pos = _CHUNK_HEAD.size
    (n,) = struct.unpack_from('<I', content, pos)
    compression = content[pos + 4:pos + 4 + n].decode()
    pos += 4 + n
    (n,) = struct.unpack_from('<Q', content, pos)
    data = _decompress(compression, content[pos + 8:pos + 8 + n], size)
    # The message index (written after the chunk) gives the messages' places without a walk
    # through every record; without it (a torn end, another writer), the records are walked.
    found = _indexed(data, indexes) if indexes else None
    messages = []
    if found is None:
        yield from _scan(data, 0, len(data), messages)
    else:
        for start, stop in found[1]:   # messages found here are ones the index does not list
            yield from _scan(data, start, stop, messages)
        messages = np.sort(np.concatenate([found[0], np.asarray(messages, np.int64)]))
    if len(messages):
        yield _message_block(data, messages)


def _raw_records(f):
    """Yield (opcode, head bytes, content) of each record; raise TornError at a torn end."""
    while True:
        head = f.read(_RECORD.size)
        if len(head) < _RECORD.size:
            raise TornError('the file ends without its footer')
        opcode, length = _RECORD.unpack(head)
        content = f.read(length)
        if len(content) < length:
            raise TornError(f'the file ends inside a record of {length} bytes')
        yield opcode, head, content
        if opcode == _FOOTER:
            return


def iter_records(path, report: ReadReport):
    """
    Yield a file's Schema, Channel and Metadata records and its MessageBlocks, in file order.

    `report` counts the bytes and messages read and collects the metadata; a torn end (or any
    record that cannot be parsed) stops the iteration with `report.torn` set.
    """
    path = Path(path)
    report.file_bytes = path.stat().st_size
    with open(path, 'rb') as f:
        try:
            if f.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
                raise NotMcapError(f'{path} is not an MCAP file')
            report.bytes_read = len(MCAP_MAGIC)
            raw = _raw_records(f)
            torn = []

            def following():
                # The next record; at a torn end, None (the records before it are still used).
                try:
                    return next(raw)
                except StopIteration:
                    return None
                except Exception as exc:   # noqa: B902 - the torn end, raised below
                    torn.append(exc)
                    return None

            record = following()
            while record is not None:
                opcode, head, content = record
                report.bytes_read += len(head) + len(content)
                record = following()
                if opcode == _CHUNK:
                    # Its message index records follow it (if the writer wrote them).
                    indexes = []
                    while record is not None and record[0] == _MESSAGE_INDEX:
                        indexes.append(record[2])
                        report.bytes_read += len(record[1]) + len(record[2])
                        record = following()
                    items = _chunk(content, indexes)
                elif opcode == _MESSAGE:
                    items = [_message_block(head + content, [0])]
                elif opcode == _SCHEMA:
                    items = [_parse(Schema, content)]
                elif opcode == _CHANNEL:
                    items = [_parse(Channel, content)]
                elif opcode == _METADATA:
                    metadata = _parse(Metadata, content)
                    report.metadata.setdefault(metadata.name, []).append(
                        dict(metadata.metadata))
                    items = [metadata]
                else:
                    items = []
                for item in items:
                    if isinstance(item, MessageBlock):
                        report.messages += len(item)
                    yield item
                if opcode == _FOOTER:
                    report.bytes_read = report.file_bytes
            if torn:
                raise torn[0]
        except Exception as exc:   # noqa: B902 - any decoding error marks the torn end
            report.torn = True
            report.error = f'{type(exc).__name__}: {exc}'
