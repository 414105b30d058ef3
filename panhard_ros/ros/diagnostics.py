"""
sim_node's /diagnostics: the session's health since the last report, as a DiagnosticArray.

`<node>: simulation` (real-time factor, steps, overruns, the inputs' ages, counts by reason,
queue overflows, publishers of another type, recording, a failure; WARN or ERROR with the
reasons) and `<node>: rollover` (WARN while |LTR| is above the threshold, or while the look-ahead
predicts a wheel lift within rollover.time_to_lift_warning_s).
"""

import math
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from . import messages
from ..engine.acceptance import REJECT_REASONS
from ..engine.session import APPLIED_OUTPUTS


# Lockstep waiting this long (wall s) for its inputs' publishers is a WARN: a node that was to
# publish them is likely gone.
PUBLISHER_WAIT_WARN_S = 10.0


class SimulationDiagnostics:
    """The counters at the last report, so that each report says what happened since."""

    def __init__(self):
        self.wall_s = time.monotonic()
        self.clock_s = None   # set when the simulation starts
        self.steps = 0
        self.overruns = 0
        self.rejected = 0
        self.queue_full = {}
        self.lockstep_timeouts = 0

    def report(self, node, session, inputs, settings, recording, now_s, outputs, lift_offs,
               failure, lockstep=None, awaiting=None, held='', preview=None):
        """
        Build the DiagnosticArray of `node` at clock `now_s`; note the counters.

        `inputs` are the node's DirectInputs, `settings` its parameters, `recording` its
        SessionRecorder; `outputs` the session's last outputs, `lift_offs` the ticks published
        with a tyre off the road, `failure` the stepping thread's error or None, `lockstep` its
        engine.lockstep.LockstepGate (None: real time), `awaiting` (topics, wall seconds) while
        lockstep waits for their publishers before its first period, `held` why a table pair
        set one list at a time is not applied yet (WARN), `preview` the look-ahead at the last
        published tick (`analysis.rollover_preview.Preview`; WARN under
        rollover.time_to_lift_warning_s).

        The status message says what is wrong, then what the node is doing when it is not
        running (paused; waiting for publishers, WARN past PUBLISHER_WAIT_WARN_S), else
        'running'.
        """
        sim = session.sim
        wall = time.monotonic()
        dwall = max(wall - self.wall_s, 1e-9)
        steps = sim.steps_total - self.steps
        sim_advance = steps * sim.dt_s
        clock_advance = (now_s - self.clock_s) if self.clock_s is not None else 0.0
        overruns = sim.overruns - self.overruns
        rejected_total = sum(sum(c.values()) for c in session.rejected.values())
        new_rejections = rejected_total - self.rejected
        values = [
            ('real_time_factor', sim_advance / dwall),
            ('sim_time_per_clock_time', sim_advance / clock_advance if clock_advance > 0 else 0.0),
            ('step_rate_hz', steps / dwall),
            ('steps_total', sim.steps_total),
            ('step_overruns', sim.overruns),
            ('steps_skipped', sim.steps_skipped),
            ('paused', session.paused),
            ('model_kind', 'nonlinear' if session.built.nonlinear else 'linear'),
            ('model_dof', model_dof(session)),
            ('recording', recording.summary()),
            ('imu.samples', session.imu.samples if session.imu is not None else 0),
        ]
        stale, problems = [], []
        for topic in session.topics:
            entry = inputs[topic]
            last = session.last_sample_s(topic)
            age = now_s - last if last is not None else math.inf
            values.append((f'{topic}.age_s', age if last is not None else 'never received'))
            values.append((f'{topic}.accepted', session.accepted[topic]))
            values.append((f'{topic}.late', session.late[topic]))
            values.append((f'{topic}.queue_full', entry.queue_full))
            if entry.queue_full > self.queue_full.get(topic, 0):
                problems.append(f'{topic}: input queue found full (input.queue_depth '
                                f'{entry.depth}), older samples may be lost')
                node.get_logger().warning(problems[-1])
            self.queue_full[topic] = entry.queue_full
            publishers, wrong = publishers_of(node, entry)
            values.append((f'{topic}.publishers', publishers))
            values.append((f'{topic}.wrong_type_publishers', '; '.join(wrong)))
            if wrong:
                problems.append(f'{topic}: publisher of another type ({"; ".join(wrong)}), '
                                f'expected {entry.type_name}')
            # Paused, the inputs are not in use: their age is reported, not a fault. A held
            # input (SimulationSession.streamed_topics) is never stale.
            if (last is not None and age > settings['input.max_age_s'] and not session.paused
                    and topic in session.streamed_topics):
                stale.append(topic)
            for reason in REJECT_REASONS:
                values.append((f'{topic}.rejected.{reason}', session.rejected[topic][reason]))
        ltr = outputs['load_transfer_ratio']
        threshold = settings['rollover.ltr_warning_threshold']
        values += [
            ('load_transfer_ratio', ltr),
            ('rollover_warning', abs(ltr) > threshold),
            ('roll_centre_table_clipped', outputs['roll_centre_table_clipped']),
            ('tyre_lift_off_publishes', lift_offs),
            ('rolled_over', outputs['rolled_over']),
        ]
        # The nonlinear model's tyre events: lift-offs, landings, time off the road.
        values += list(session.contact_counts().items())
        # The actuators: applied values, time-outs to the safe value.
        actuation = sim.actuation
        for name in session.actuators.enabled:
            holding = actuation.timed_out(name)
            values += [(f'actuator.{name}.timeouts', actuation.timeouts[name]),
                       (f'actuator.{name}.holding_safe_value', holding)]
            if holding:
                problems.append(f'actuator {name}: no command in effect for over '
                                f'actuator.command_timeout_s = '
                                f'{session.actuators.command_timeout_s:g} s, holding zero')
        if actuation is not None:
            values += [(name, outputs[name]) for name, _ in APPLIED_OUTPUTS]
        if lockstep is not None:
            values.append(('lockstep.periods', lockstep.periods))
            values += [(f'lockstep.timeouts.{topic}', count)
                       for topic, count in lockstep.timeouts.items()]
            timeouts = sum(lockstep.timeouts.values())
            if timeouts > self.lockstep_timeouts:
                problems.append(f'lockstep: {timeouts - self.lockstep_timeouts} periods went on '
                                f'without their inputs (lockstep.timeout_s)')
            self.lockstep_timeouts = timeouts
        if held:
            problems.append(f'a table is held from the model until its pair is whole: {held}')
        if new_rejections:
            problems.append(f'{new_rejections} input samples rejected')
        if overruns:
            problems.append(f'{overruns} ticks over integration.max_substeps_per_tick')
        if stale:
            problems.append('stale input: ' + ', '.join(stale) + ' (last value held)')
        doing = []
        if awaiting is not None:
            topics, waited_s = awaiting
            doing.append(f'lockstep: waiting {waited_s:.0f} s for publishers on '
                         f'{", ".join(topics)} before the first period')
            if waited_s > PUBLISHER_WAIT_WARN_S:
                problems.append(doing.pop())
        if session.paused:
            doing.append('paused (~/pause)')
        level = DiagnosticStatus.WARN if problems else DiagnosticStatus.OK
        if recording.state.startswith('error'):
            problems.append(f'recording stopped: {recording.state}')
            level = DiagnosticStatus.ERROR
        if outputs['rolled_over']:
            problems.insert(0, 'the vehicle has rolled over: its state stays there until '
                               '~/reset')
            level = DiagnosticStatus.ERROR
        values.append(('failure', failure or ''))
        if failure:
            problems.insert(0, f'simulation stopped on an unexpected error: {failure}')
            level = DiagnosticStatus.ERROR
        hw = node.get_fully_qualified_name()
        arr = simulation_report(node, now_s, level, '; '.join(problems + doing) or 'running',
                                values)
        rollover = abs(ltr) > threshold
        axles = session.model.vehicle.axle_names if session.built.full_vehicle else ()
        predicted = messages.preview_values(preview, max(len(axles), 1))
        lift_s, lift_warning = predicted[-1], settings['rollover.time_to_lift_warning_s']
        warnings = []
        if rollover:
            warnings.append(f'|LTR| = {abs(ltr):.3f} > {threshold:g}: rollover warning')
        if lift_s < lift_warning:
            warnings.append(f'wheel lift predicted in {lift_s:.2f} s ({preview.first_wheel}), '
                            f'within rollover.time_to_lift_warning_s = {lift_warning:g} s')
        if outputs['rolled_over']:
            level, message = DiagnosticStatus.ERROR, 'rolled over (until ~/reset)'
        elif warnings:
            level, message = DiagnosticStatus.WARN, '; '.join(warnings)
        else:
            level, message = DiagnosticStatus.OK, f'|LTR| = {abs(ltr):.3f}'
        names = ([f'{axle}_{messages.PREVIEW_NAMES[0]}' for axle in axles]
                 or [messages.PREVIEW_NAMES[0]])
        arr.status.append(messages.diagnostic_status(
            f'{hw}: rollover', hw, level, message,
            [('load_transfer_ratio', ltr), ('warning_threshold', threshold),
             ('rolled_over', outputs['rolled_over'])]
            + [(f'{axle}_load_transfer_ratio', outputs[f'{axle}_load_transfer_ratio'])
               for axle in axles]
            + list(zip(names, predicted[:-1]))
            + [('time_to_lift_s', lift_s), ('time_to_lift_warning_s', lift_warning),
               ('first_wheel_to_lift', (preview.first_wheel or '') if preview else '')]))
        self.wall_s, self.clock_s = wall, now_s
        self.steps, self.overruns, self.rejected = sim.steps_total, sim.overruns, rejected_total
        return arr


def simulation_report(node, now_s, level, message, values) -> DiagnosticArray:
    """Return a DiagnosticArray stamped `now_s` with `node`'s `<node>: simulation` status."""
    hw = node.get_fully_qualified_name()
    report = DiagnosticArray()
    messages.s_to_stamp(now_s, report.header.stamp)
    report.status.append(messages.diagnostic_status(f'{hw}: simulation', hw, level, message,
                                                    values))
    return report


def model_dof(session) -> int:
    """Return the degrees of freedom of the session's model (the roll plane's options')."""
    if session.built.full_vehicle:
        return session.model.n_coordinates
    return 5 if session.built.nonlinear else session.model.options.dof


def publishers_of(node, entry):
    """Count an input's publishers and name those of another type (from the ROS graph)."""
    matching, wrong = 0, []
    for info in node.get_publishers_info_by_topic(entry.topic_name):
        if info.topic_type == entry.type_name:
            matching += 1
        else:
            name = f'{info.node_namespace.rstrip("/")}/{info.node_name}'
            if info.node_name.startswith('_NODE_NAME_UNKNOWN'):
                name = 'a node not yet discovered'   # the DDS reader is known first
            wrong.append(f'{name} publishes {info.topic_type}')
    return matching, wrong
