"""
Subscriptions that a node's own thread waits on and takes, instead of an executor.

rclpy's Python executor costs about 0.4-0.6 ms per callback on these machines (it rebuilds its wait
set and walks every entity of every node for each message), which at 200 input messages per
second is more CPU than the simulation itself. `DirectInputs` holds rcl subscriptions that belong
to the node (same names, remapping, namespace and graph entries as `Node.create_subscription`) but
are not handed to an executor: the node's stepping thread waits on them through one rcl wait set
and takes each message as serialised bytes, which the recorder can store as received; the two
common input types are decoded by `recording.cdr` (three times faster than rclpy's conversion to a
message object), others by rclpy.

No QoS event handlers: the inputs are best effort and volatile, which every publisher's QoS
matches, and an event handler left to an executor would wake it on every message (the reader's
DDS status condition is shared). A publisher of another type is found from the graph instead
(`Node.get_publishers_info_by_topic`).
"""

from rclpy.guard_condition import GuardCondition
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.serialization import deserialize_message
from rclpy.type_support import check_is_valid_msg_type

from . import messages
from ..recording.cdr import decoder


class DirectInput:
    """
    One subscription: its key, resolved topic name, message type and queue depth.

    `queue_full` counts the takes that found a full queue (depth messages or more waiting): DDS
    drops the oldest of a full keep-last queue without a trace (the message-lost status counts
    transport gaps only), so this is the only sign that samples may have been lost there.
    """

    def __init__(self, node, key, msg_type, topic, qos_profile):
        self.key = key
        self.depth = qos_profile.depth
        self.queue_full = 0
        self.msg_type = msg_type
        self.type_name = messages.type_name(msg_type)
        self.decode = decoder(self.type_name, lambda data: deserialize_message(data, msg_type))
        self.topic_name = node.resolve_topic_name(topic)
        check_is_valid_msg_type(msg_type)   # also loads the type support
        with node.handle:
            self.handle = _rclpy.Subscription(
                node.handle, msg_type, topic, qos_profile.get_c_qos_profile(), None)


class DirectInputs:
    """A set of `DirectInput`s and a guard condition, waited on by one thread."""

    def __init__(self, node, specs):
        """Subscribe to each (key, msg_type, topic, qos_profile) of `specs` on `node`."""
        self.inputs = [DirectInput(node, *spec) for spec in specs]
        self._guard = GuardCondition(None, None, context=node.context)
        self._wait_set = _rclpy.WaitSet(len(self.inputs), 1, 0, 0, 0, 0, node.context.handle)

    def __iter__(self):
        return iter(self.inputs)

    def __getitem__(self, key):
        return next(entry for entry in self.inputs if entry.key == key)

    def wake(self):
        """Wake a thread blocked in `wait` (thread safe)."""
        self._guard.trigger()

    def wait(self, timeout_s):
        """Block until a message arrives, `wake` is called or `timeout_s` passes."""
        wait_set = self._wait_set
        wait_set.clear_entities()
        for entry in self.inputs:
            wait_set.add_subscription(entry.handle)
        wait_set.add_guard_condition(self._guard.handle)
        wait_set.wait(max(int(timeout_s * 1e9), 0))

    def take(self):
        """
        Yield (input, message, serialised bytes) for every message waiting, oldest first.

        The message is a ROS message or, for JointState and AccelStamped, an object with the same
        attribute names (see `recording.cdr`).
        """
        for entry in self.inputs:
            count = 0
            while True:
                with entry.handle:
                    taken = entry.handle.take_message(entry.msg_type, True)
                if taken is None:
                    break
                count += 1
                data = taken[0]
                yield entry, entry.decode(data), data
            if count >= entry.depth:
                entry.queue_full += 1

    def destroy(self):
        """Release the rcl entities; call after the waiting thread has stopped."""
        for entry in self.inputs:
            entry.handle.destroy_when_not_in_use()
        self._guard.destroy()
        self._wait_set = None
