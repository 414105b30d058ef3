"""
sim_node's recording: what it takes and publishes, its parameters and its events, to MCAP.

Each input is logged at the clock reading the session accepted it at, each output at the reading
of the tick that made it, and parameter changes and events (reset, pause, resume) in their place
among the messages (`recording.metadata.LOG_TIMES`): what panhard-replay needs to re-run the
session as it ran. A write error stops the recording, never the simulation.
"""

import array
import math
import threading
import time

import yaml

from . import messages
from .message_batches import stamp_to_ns
from ..physics.parameters import ParameterError
from ..recording import metadata as keys
from ..recording.definitions import message_definition, type_hash
from ..recording.writer import McapRecorder, publish_time_ns, RecordingError, Topic
from ..resources import definition_prefixes


class SessionRecorder:
    """A McapRecorder with sim_node's topics; `state` is 'recording', 'off' or 'error: ...'."""

    def __init__(self, settings, topics, logger):
        """
        Open the recording that `settings` (the node's recording.* parameters) ask for.

        `topics`: (key, resolved topic name, message type, offered-QoS YAML) of every input and
        output; ParameterError if the path cannot be recorded to.
        """
        self._logger = logger
        self._recorder = None
        self._writer_thread = None
        self._deferred = []
        self.state = 'off'
        self._flush_period_s = settings['recording.flush_period_s']
        self._last_flush_s = -math.inf
        if not settings['recording.path']:
            return
        try:
            self._recorder = McapRecorder(
                settings['recording.path'],
                split_size_bytes=int(settings['recording.split_size_mb'] * 1e6),
                split_duration_s=settings['recording.split_duration_s'],
                compression=settings['recording.compression'],
                stamp=time.strftime('panhard_ros_%Y%m%d_%H%M%S'))
        except ValueError as exc:
            raise ParameterError(f'recording: {exc}') from exc
        prefixes = definition_prefixes()
        self._topics = {}
        for key, topic, msg_type, qos in topics:
            name = messages.type_name(msg_type)
            self._recorder.add_topic(
                Topic(topic, name, message_definition(name, prefixes), qos,
                      type_hash(name, prefixes)))
            self._topics[key] = topic
        self.state = 'recording'

    @property
    def active(self) -> bool:
        """Return True while recording."""
        return self._recorder is not None

    def summary(self) -> str:
        """Say what is recorded where, or why not (for /diagnostics)."""
        if self._recorder is not None:
            return (f'recording to {self._recorder.current_path} '
                    f'({self._recorder.message_count} messages)')
        return self.state

    def write_from(self, thread: threading.Thread):
        """
        Write on `thread` only (the node's stepping thread) while it runs.

        A write asked for on another thread (the executor's timers, services and parameter
        callbacks, on the main thread, where a Ctrl-C's KeyboardInterrupt can cut a record in
        half and leave a chunk that no reader can read) waits, in order, and goes first with
        the next write on `thread`, or at close. The node holds one lock around every write, so
        the file's order is the order they were asked in.
        """
        self._writer_thread = thread

    def _call(self, action):
        if self._recorder is None:
            return
        writer = self._writer_thread
        if (writer is not None and writer.is_alive()
                and threading.current_thread() is not writer):
            self._deferred.append(action)
            return
        self._write_deferred()
        self._write(action)

    def _write_deferred(self):
        deferred, self._deferred = self._deferred, []
        for action in deferred:
            self._write(action)

    def _write(self, action):
        if self._recorder is None:
            return
        try:
            action()
        except RecordingError as exc:
            self.state = f'error: {exc}'
            self._recorder = None
            self._logger.error(f'recording stopped, the simulation goes on: {exc}')

    def received(self, key, msg, data, now_ns):
        """Record an input's bytes as they came, logged at the clock reading `now_ns`."""
        if self._recorder is not None:
            sent = publish_time_ns(stamp_to_ns(msg.header.stamp), now_ns)
            self._call(lambda: self._recorder.write(self._topics[key], data, now_ns, sent))

    def published(self, key, data, now_ns):
        """Record an output's bytes, logged at the clock reading it was made at."""
        if self._recorder is not None:
            self._call(lambda: self._recorder.write(self._topics[key], data, now_ns, now_ns))

    def parameters(self, node_name, clock_ns, values):
        """
        Record the node's parameter values (name -> value), at start and on every change.

        With them, the node's fully qualified name and its topics as resolved (key -> name): the
        replay finds a namespaced or remapped node's inputs and outputs from the file.
        """
        # A list parameter's value may be an array.array (rclpy takes one): YAML takes a list.
        values = {name: list(v) if isinstance(v, (tuple, array.array)) else v
                  for name, v in values.items()}
        self._call(lambda: self._recorder.add_metadata(keys.PARAMETERS_RECORD, {
            keys.NODE: node_name, keys.TIME_NS: str(clock_ns), keys.LOG_TIMES_KEY: keys.LOG_TIMES,
            keys.PARAMETERS_YAML: yaml.safe_dump(values, sort_keys=True),
            keys.TOPICS_YAML: yaml.safe_dump(self._topics, sort_keys=True)}))

    def event(self, kind, clock_ns, simulation_time_ns):
        """Record a reset, pause or resume, in its place among the messages."""
        self._call(lambda: self._recorder.add_metadata(keys.EVENT_RECORD, {
            keys.EVENT_KIND: kind, keys.CLOCK_NS: str(clock_ns),
            keys.SIMULATION_TIME_NS: str(simulation_time_ns)}, repeat=False))

    def flush_if_due(self, stamp_s):
        """Close the open chunk every recording.flush_period_s of simulation time."""
        if self._recorder is not None and stamp_s - self._last_flush_s >= self._flush_period_s:
            self._last_flush_s = stamp_s
            self._call(self._recorder.flush)

    def close(self):
        """Write what waits, then finish the file (idempotent; on any thread)."""
        if self._recorder is not None:
            self._write_deferred()
            self._write(self._recorder.close)
            self._recorder = None
            if self.state == 'recording':
                self.state = 'closed'
