"""
Output messages as CDR bytes packed into a template: a tick publishes without message objects.

rclpy converts a Python message to C and serialises it on every publish, which at 100 Hz costs
more than the simulation (about 0.15 ms a message, with the caches cold between ticks). Once its
strings and array lengths are fixed (frame ids, joint names), a message's bytes change from tick
to tick only in the stamp and the numbers. `PackedMessage` has rclpy serialise a prototype once
with a sentinel in every varying field, finds each field's offset from its sentinel, and packs
new values into a copy of those bytes with one `struct` call per contiguous run of fields. The
bytes are the message rclpy would serialise (the tests read them back with rclpy);
`Publisher.publish` sends bytes as they are, and the recorder stores them.

`serialize` is rclpy's `serialize_message` cut to the message's content: for a message with an
empty sequence of 8-byte elements (a JointState with effort only) rclpy's buffer has 8 bytes
of uninitialised memory after the content, which strict CDR readers (rosbags) refuse. It also
zeroes the alignment padding between fields, which rclpy's serialiser leaves as it finds it in
memory: the same message then always has the same bytes (a lockstep run repeats exactly).
"""

from functools import reduce
import struct

import numpy as np
from rclpy._rclpy_pybind11 import RMWError
from rclpy.serialization import deserialize_message, serialize_message

# Sentinels: a stamp no real clock gives and doubles whose bit patterns are unlikely elsewhere;
# the constructor checks that each occurs exactly once.
_SENTINEL_SEC = 0x5A5A5A5A
_SENTINEL_NANOSEC = 0x3C3C3C3C
_SENTINEL_BASE = struct.unpack('<d', bytes.fromhex('a55a0f0ff0f05aa5'))[0]
_STAMP = struct.Struct('<iI')
_DOUBLE = struct.Struct('<d')


# CDR sizes (and alignments) of the primitive types, as rosidl names them.
_PRIMITIVE_SIZES = {'boolean': 1, 'octet': 1, 'byte': 1, 'char': 1, 'uint8': 1, 'int8': 1,
                    'uint16': 2, 'int16': 2, 'uint32': 4, 'int32': 4, 'float': 4, 'uint64': 8,
                    'int64': 8, 'double': 8}
_ENCAPSULATION = 4   # the CDR header; alignment counts from its end


def _content_mask(msg, length: int):
    """
    Return (mask, end): which of `msg`'s serialised bytes carry data (1), not padding (0).

    `end` is where its content ends (rclpy's buffer may hold bytes past it).

    Walks the message's fields in CDR order: primitives aligned to their size, strings and
    sequences as a 4-byte length and their elements, fixed arrays element by element.
    """
    mask = bytearray(length)
    mask[:_ENCAPSULATION] = b'\x01' * _ENCAPSULATION
    position = _ENCAPSULATION

    def take(size, count=1):
        nonlocal position
        position = _ENCAPSULATION + -(-(position - _ENCAPSULATION) // size) * size
        end = min(position + size * count, length)
        mask[position:end] = b'\x01' * (end - position)
        position += size * count

    def walk(value, kind):
        nonlocal position
        base = kind.split('<=')[0]
        if base in _PRIMITIVE_SIZES:
            take(_PRIMITIVE_SIZES[base])
        elif base == 'string':
            take(4)
            size = len(value.encode()) + 1
            mask[position:position + size] = b'\x01' * size
            position += size
        elif kind.startswith('sequence<') or kind.endswith(']'):
            inner = (kind[len('sequence<'):-1].split(',')[0] if kind.startswith('sequence<')
                     else kind[:kind.index('[')])
            if kind.startswith('sequence<'):
                take(4)
            if inner in _PRIMITIVE_SIZES:
                if len(value):
                    take(_PRIMITIVE_SIZES[inner], len(value))
            else:
                for item in value:
                    walk(item, inner)
        else:
            for name, field_kind in type(value).get_fields_and_field_types().items():
                walk(getattr(value, name), field_kind)

    walk(msg, type(msg).__name__)
    return mask, position


def serialize(msg) -> bytes:
    """
    Serialise `msg` as rclpy does, without bytes past its content and with its padding zeroed.

    The content's end is the fields' walk's (`_content_mask`), checked by one decode: Fast CDR
    refuses a buffer that ends inside a field.
    """
    data = serialize_message(msg)
    mask, end = _content_mask(msg, len(data))
    data = data[:end]
    try:
        deserialize_message(data, type(msg))
    except RMWError as exc:
        raise ValueError(f'{type(msg).__name__}: its serialised content is not {end} bytes '
                         'long') from exc
    content = np.frombuffer(data, np.uint8) * np.frombuffer(mask[:end], np.uint8)
    return content.tobytes()


def _sentinel(index):
    return _SENTINEL_BASE * (1.0 + index * 2.0 ** -20)


def _set(msg, path, value):
    *parents, leaf = path.split('.')
    target = reduce(getattr, parents, msg)
    setattr(target, leaf, value)


class PackedMessage:
    """A message's serialised bytes with its stamp and float64 fields packed in per call."""

    def __init__(self, prototype, fields):
        """
        Lay out `prototype` (a message with its strings and fixed arrays set).

        `fields`: attribute paths of float64 fields ('pose.pose.position.y') or (path, n) for a
        float64 array of n elements, in any order; `pack` takes their values in that order. The
        message's `header.stamp` is always packed.
        """
        slots = []   # (field name, index into pack's values)
        index = 0
        for field in fields:
            path, count = (field, None) if isinstance(field, str) else field
            if count is None:
                _set(prototype, path, _sentinel(index))
                slots.append((path, index))
                index += 1
            else:
                _set(prototype, path, [_sentinel(index + i) for i in range(count)])
                slots += [(f'{path}[{i}]', index + i) for i in range(count)]
                index += count
        self.value_count = index
        prototype.header.stamp.sec = _SENTINEL_SEC
        prototype.header.stamp.nanosec = _SENTINEL_NANOSEC
        template = serialize(prototype)
        self._stamp_offset = self._find(template, _STAMP.pack(_SENTINEL_SEC, _SENTINEL_NANOSEC),
                                        'header.stamp')
        located = sorted((self._find(template, _DOUBLE.pack(_sentinel(i)), name), i)
                         for name, i in slots)
        # Runs of fields adjacent both in the bytes and in the order of pack's values: one
        # Struct.pack_into each.
        runs = []   # [offset, count, first value index]
        for offset, i in located:
            last = runs[-1] if runs else None
            if last and last[0] + 8 * last[1] == offset and last[2] + last[1] == i:
                last[1] += 1
            else:
                runs.append([offset, 1, i])
        self._runs = [(offset, struct.Struct(f'<{count}d'), first, first + count)
                      for offset, count, first in runs]
        self._template = bytes(template)

    @staticmethod
    def _find(template, pattern, name):
        first = template.find(pattern)
        if first < 0 or template.find(pattern, first + 1) >= 0:
            raise ValueError(f'cannot locate {name} in the serialised message')
        return first

    def pack(self, stamp_ns: int, values) -> bytes:
        """Return the serialised message stamped `stamp_ns` (ns) with `values` in field order."""
        if len(values) != self.value_count:
            raise ValueError(f'{self.value_count} values expected, got {len(values)}')
        buf = bytearray(self._template)
        _STAMP.pack_into(buf, self._stamp_offset, *divmod(stamp_ns, 1_000_000_000))
        for offset, packer, first, stop in self._runs:
            packer.pack_into(buf, offset, *values[first:stop])
        return bytes(buf)
