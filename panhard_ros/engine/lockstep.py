"""
Lockstep: the simulation advances one control period only when that period's inputs are in.

In lockstep sim_node drives the clock itself (it publishes /clock; its own clock is the
simulation time) and steps period by period, each as soon as the gate opens: the commands of
every enabled actuator stamped at the period's start have come (a controller answers the outputs
stamped then), and, from `lockstep.inputs_start_s` on, the excitation's samples reach the
period's end. A controller in another process that answers each state with its command then
closes the loop deterministically: the same run twice gives the same messages. A gate that does
not open within `lockstep.timeout_s` of wall time is passed anyway, and counted by the topic that
was missing: the loop never hangs, and a lost message is not silent.

The gate also holds what comes early: each message is offered to the simulation (and recorded)
at the start of the period that needs it, whenever it arrived: a command stamped at or before
the period's start, the excitation's samples up to the first one at or after its end. What the
simulation sees, and the recording holds, depends on the stamps alone.
"""

import math

from .clocked import whole_steps
from .session import TOPICS as EXCITATION_TOPICS
from ..physics.parameters import ParameterError
from ..physics.parameters import ParameterSpec as P

LOCKSTEP_PARAMETERS = (
    P('lockstep.enabled', False,
      'drive /clock and advance one control period at a time, when its commands (and, from '
      'lockstep.inputs_start_s, its excitation samples) are in, as fast as they come; '
      'use_sim_time must be false', read_only=True),
    P('lockstep.period_s', 0.01, 'the control period: a whole number of integration steps',
      's', 1e-4, 1.0, read_only=True),
    P('lockstep.start_time_s', 1.0, 'the simulation time of the first state', 's', 1e-3, 1e9,
      read_only=True),
    P('lockstep.inputs_start_s', 0.0,
      'from this simulation time on, each period waits for road_profile and '
      'lateral_acceleration samples up to its end (an excitation_node with the same '
      'start_time_s); 0: only the commands are waited for', 's', 0.0, 1e9, read_only=True),
    P('lockstep.end_time_s', 0.0,
      'stop at this simulation time: the recording is closed and sim_node exits 0 (0: run '
      'until stopped)', 's', 0.0, 1e9, read_only=True),
    P('lockstep.timeout_s', 1.0,
      'wall time a period waits for its inputs before it goes on without them (counted)', 's',
      1e-3, 3600.0, read_only=True),
    P('lockstep.settle_s', 0.5,
      'wall time between the awaited topics having publishers and the first period, for DDS to '
      'match both ways', 's', 0.0, 60.0, read_only=True),
)
# Stamps and period starts are the same ns; as floats they may differ by this much.
TOLERANCE_S = 1e-9


def period_steps(period_s: float, step_s: float, max_substeps: int) -> int:
    """
    Return the control period in integration steps.

    ParameterError unless it is a whole number of steps, at most the steps a tick may take.
    """
    whole = whole_steps(period_s, step_s)
    if not whole:
        raise ParameterError(f'lockstep.period_s = {period_s:g}: must be a whole number of '
                             f'integration.step_s = {step_s:g} s steps')
    if whole > max_substeps:
        raise ParameterError(f'lockstep.period_s = {period_s:g}: {whole} steps, more than '
                             f'integration.max_substeps_per_tick = {max_substeps}')
    return whole


class LockstepGate:
    """
    Which inputs a period still waits for, and the messages held until their period.

    `command_topics` must have a message stamped at or after the period's start; the
    excitation's topics (from `inputs_start_s` > 0 on) one stamped at or after its end. A sample
    counts as seen whether it will be accepted or refused: a refused command is there, and
    counted.
    """

    def __init__(self, command_topics, period_s: float, inputs_start_s: float = 0.0):
        self.period_s = float(period_s)
        self.inputs_start_s = float(inputs_start_s)
        self.command_topics = tuple(command_topics)
        self.topics = self.command_topics + (EXCITATION_TOPICS if inputs_start_s > 0 else ())
        self.latest_s = dict.fromkeys(self.topics, -math.inf)
        self.timeouts = dict.fromkeys(self.topics, 0)
        self.periods = 0
        self._held = {}   # topic -> [(stamp s, item)] in arrival order

    def hold(self, topic: str, stamps_s, items) -> None:
        """Keep `items` (messages of `topic`, stamped `stamps_s`) until their period."""
        stamps_s = [float(t) for t in stamps_s]
        if topic in self.latest_s and stamps_s:
            self.latest_s[topic] = max(self.latest_s[topic], max(stamps_s))
        self._held.setdefault(topic, []).extend(zip(stamps_s, items))

    def release(self, start_s: float) -> dict:
        """
        Return {topic: items} the period from `start_s` needs, in arrival order, and forget them.

        A command topic's, while stamped at or before the start; an awaited excitation topic's,
        up to and including the first stamped at or after the end (the gate has seen it come);
        another topic's, while stamped before the end. A zero stamp ("now") is the start.
        """
        end_s = start_s + self.period_s
        awaited = self._awaits_excitation(end_s)
        released = {}
        for topic, held in self._held.items():
            count = 0
            for stamp_s, _ in held:
                stamp_s = start_s if stamp_s == 0.0 else stamp_s
                if topic in self.command_topics:
                    if stamp_s > start_s + TOLERANCE_S:
                        break
                    count += 1
                elif awaited and topic in EXCITATION_TOPICS:
                    count += 1
                    if stamp_s >= end_s - TOLERANCE_S:
                        break
                else:
                    if stamp_s >= end_s - TOLERANCE_S:
                        break
                    count += 1
            if count:
                released[topic] = [item for _, item in held[:count]]
                del held[:count]
        return released

    def missing(self, start_s: float) -> list:
        """Return the topics the period from `start_s` still waits for ([]: it may go)."""
        end_s = start_s + self.period_s
        waiting = [topic for topic in self.command_topics
                   if self.latest_s[topic] < start_s - TOLERANCE_S]
        if self._awaits_excitation(end_s):
            waiting += [topic for topic in EXCITATION_TOPICS
                        if self.latest_s[topic] < end_s - TOLERANCE_S]
        return waiting

    def _awaits_excitation(self, end_s: float) -> bool:
        """Return whether a period ending at `end_s` waits for the excitation's samples."""
        return self.inputs_start_s > 0 and end_s > self.inputs_start_s + TOLERANCE_S

    def timed_out(self, topics) -> None:
        """Count a period that went on without `topics`."""
        for topic in topics:
            self.timeouts[topic] += 1
