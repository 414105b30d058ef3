"""
excitation_node: publishes sim_node's inputs for a named scenario, on the node clock.

Topics (sensor-data QoS, the sim_node input contract): `road_profile` (sensor_msgs/JointState,
names left/right, position m, velocity m/s, or empty for a CSV record without rates) and
`lateral_acceleration` (geometry_msgs/AccelStamped, accel.linear.y m/s^2, + to the left). Sample k
is stamped start + t_k, where start is LOOKAHEAD_S after the tick that starts the scenario (the
first, or the first match_settle_s after both topics have a subscriber) and t_k the scenario time
(k / rate, or the CSV's times), so the stream is the same however the timer jitters. Each tick
(100 Hz, or the sample rate if lower) publishes the samples stamped up to LOOKAHEAD_S ahead of the
clock: a scenario knows its future, and sim_node then always holds the sample after its step time
and interpolates to it, as the offline replay does, instead of holding the last value until a
late sample arrives (a timer tick can be several ms late on a loaded host). The scenarios and
their parameters are in `excitation.scenarios`; `excitation_node --help` lists them. With
`axles` (a full vehicle's, as its vehicle.axles lists them) the pothole's seeds' patterns
(`pothole.wheels` I, III, V) come wheel by wheel: road_profile names every wheel. With `vehicle`
(a full vehicle's file) every scenario does: each axle meets the two tracks its wheelbase over
the scenario's speed later, for a sim_node that takes the road under every wheel.
"""

import sys

from geometry_msgs.msg import AccelStamped
import numpy as np
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState

from . import messages
from .message_batches import ROAD_WHEELS
from .node_main import run_node
from .parameter_descriptors import declare, help_lines, refuse_undeclared
from ..excitation.potholes import pattern_wheels
from ..excitation.scenarios import (
    ExcitationSource,
    from_ros_names,
    SCENARIOS,
    settings_schema,
)
from ..physics.full_vehicle_parameters import FullVehicleParameters, load_vehicle_file
from ..physics.full_vehicle_parameters import NAME_PATTERN, wheel_names_of
from ..physics.parameters import ParameterError
from ..physics.parameters import ParameterSpec as P
from ..resources import vehicle_config

# The node's own settings beside the scenario's (PARAMETERS has both); all read-only.
FRAME_PARAMETERS = (
    P('road_frame_id', 'road', 'header.frame_id of road_profile', read_only=True),
    P('acceleration_frame_id', 'base_link', 'header.frame_id of lateral_acceleration',
      read_only=True),
)
LOOKAHEAD_S = 0.3      # samples go out this far ahead of their stamps (sim_node accepts 0.5 s)
NODE_PARAMETERS = (
    *FRAME_PARAMETERS,
    P('wait_for_subscribers', True,
      'start the scenario once both topics have a subscriber (else at once): samples sent '
      'before DDS has matched a subscriber are lost to it', read_only=True),
    P('min_subscribers', 1,
      'with wait_for_subscribers, the number of subscribers each topic must have matched '
      '(several simulations fed the same inputs: each would lose the samples sent before it '
      'matched)', '', 1, 1000, read_only=True),
    P('start_time_s', 0.0,
      'with > 0: sample 0 is stamped at this node-clock time and the samples go out from '
      f'{LOOKAHEAD_S:g} s before it, whatever the subscribers (a sim_node in lockstep with '
      'lockstep.inputs_start_s the same waits for them); 0: start as wait_for_subscribers says',
      's', 0.0, 1e9, read_only=True),
    P('axles', (), "a full vehicle's axles, front to back (its file's vehicle.axles): "
      'road_profile then names every wheel (<axle>_left, <axle>_right) and the pothole meets '
      'the wheels of pothole.wheels at once; empty: the two tracks, left and right (a roll '
      "plane, or a full vehicle's front tracks with sim_node's input.road_speed_m_per_s)",
      read_only=True, names=True),
    P('vehicle', '',
      "a full vehicle's params file (a name in config/, .yaml optional, or a path) for a "
      'sim_node with input.road_speed_m_per_s 0: road_profile then names every wheel, each '
      "axle meeting the scenario's two tracks its distance behind the front axle over the "
      "scenario's speed later (pothole.speed_m_per_s, or road.speed_m_per_s), and a pothole "
      'pattern (pothole.wheels) meets its axles; empty: as axles says', read_only=True),
    P('match_settle_s', 0.25,
      'with wait_for_subscribers, wait this long on the node clock between the match and the '
      'first sample: a subscriber can match the publisher a few ms after the publisher matched '
      'it, and drops the best-effort samples sent in between', 's', 0.0, 10.0, read_only=True),
)
PARAMETERS = (*(P.from_row(row['ros_name'], row, read_only=True) for row in settings_schema()),
              *NODE_PARAMETERS)
TICK_RATE_HZ = 100.0   # timer rate; faster sample rates are published in batches per tick
MAX_BATCH_S = 1.0      # at most this much scenario time is published in one tick


class ExcitationNode(Node):
    """Publishes road_profile and lateral_acceleration for one scenario (read-only settings)."""

    def __init__(self, **kwargs):
        super().__init__('excitation_node', **kwargs)
        declare(self, PARAMETERS)
        refuse_undeclared(self)
        self._wait_for_subscribers = self.get_parameter('wait_for_subscribers').value
        self._min_subscribers = self.get_parameter('min_subscribers').value
        self._match_settle_s = self.get_parameter('match_settle_s').value
        self._fixed_start_s = self.get_parameter('start_time_s').value
        self.matched_time_s = None
        self._said_waiting = False   # the wait for subscribers is logged once
        self.settings = from_ros_names(
            {row['ros_name']: self.get_parameter(row['ros_name']).value
             for row in settings_schema()})
        try:
            self.source = ExcitationSource(self.settings)
        except ValueError as exc:
            raise ParameterError(f'csv.path: {exc}') from exc
        axles = self.get_parameter('axles').value
        self.vehicle = wheel_vehicle(self.get_parameter('vehicle').value, axles)
        self.axles = wheel_axles(axles or (self.vehicle.axle_names if self.vehicle is not None
                                           else ()), self.settings,
                                 delayed=self.vehicle is not None)
        # The track scenarios under every wheel: each axle's delay behind the front one, s.
        self.delays_s = (self.vehicle.axle_delays_s(self.settings.track_speed_m_per_s)
                         if self.vehicle is not None and self.settings.pothole_wheels == 'track'
                         else None)
        self._frames = {spec.name: self.get_parameter(spec.name).value
                        for spec in FRAME_PARAMETERS}
        self._road_pub = self.create_publisher(JointState, 'road_profile',
                                               qos_profile_sensor_data)
        self._lateral_pub = self.create_publisher(AccelStamped, 'lateral_acceleration',
                                                  qos_profile_sensor_data)
        self.start_time_s = None
        self.published = 0
        self.skipped = 0
        self.finished = False
        self._total = self.source.sample_count
        self._road_msg, self._lateral_msg = JointState(), AccelStamped()
        self._road_msg.name = list(wheel_names_of(self.axles) if self.axles else ROAD_WHEELS)
        self._road_msg.header.frame_id = self._frames['road_frame_id']
        self._lateral_msg.header.frame_id = self._frames['acceleration_frame_id']
        self.tick_period_s = 1.0 / min(self.source.rate_hz, TICK_RATE_HZ)
        self.create_timer(self.tick_period_s, self._on_tick)
        wheels = f', wheel by wheel on axles {", ".join(self.axles)}' if self.axles else ''
        if self.delays_s is not None:
            wheels += (f' at {self.settings.track_speed_m_per_s:g} m/s (each axle the front '
                       'tracks its distance behind them later)')
        self.get_logger().info(f'scenario {self.source.describe()}{wheels}')

    def _on_tick(self):
        if self.finished:
            return
        now = self.get_clock().now().nanoseconds * 1e-9
        if now <= 0.0:
            return   # sim time not yet received
        if self.start_time_s is None and self._fixed_start_s > 0.0:
            if now < self._fixed_start_s - LOOKAHEAD_S:
                return
            self.start_time_s = self._fixed_start_s
        if self.start_time_s is None:
            if self._wait_for_subscribers:
                if self.matched_time_s is None:
                    if min(self._road_pub.get_subscription_count(),
                           self._lateral_pub.get_subscription_count()) < self._min_subscribers:
                        if not self._said_waiting:
                            self._said_waiting = True
                            self.get_logger().info(
                                f'waiting for {self._min_subscribers} subscriber(s) on each of '
                                f'{self._road_pub.topic_name} and '
                                f'{self._lateral_pub.topic_name} before the scenario starts '
                                '(wait_for_subscribers)')
                        return
                    self.matched_time_s = now
                if now < self.matched_time_s + self._match_settle_s:
                    return
            # Start ahead too, so that even the first sample arrives before it is due.
            self.start_time_s = now + LOOKAHEAD_S
        due = self.source.count_until(now - self.start_time_s + LOOKAHEAD_S)
        oldest = self.source.count_until(now - self.start_time_s - MAX_BATCH_S)
        if oldest > self.published:
            # The clock jumped or the process was starved: publish the last MAX_BATCH_S only.
            self.skipped += oldest - self.published
            self.get_logger().warning(
                f'{oldest - self.published} samples more than {MAX_BATCH_S:g} s late skipped '
                f'({self.skipped} so far)')
            self.published = oldest
        if due > self.published:
            self._publish(self.published, due)
            self.published = due
        if self._total is not None and self.published >= self._total:
            # Done once the clock has reached the last sample's stamp: the samples sent ahead
            # have had that long to arrive before the process exits.
            last_s = float(self.source.times(self._total - 1, self._total)[0])
            if now >= self.start_time_s + last_s:
                self.finished = True
                self.get_logger().info(
                    f'scenario finished: {self.published} samples over {last_s:g} s')

    def _publish(self, k0, k1):
        if self.axles:
            if self.delays_s is not None:
                s, _, heights, wheel_rates = self.source.delayed_wheel_samples(
                    k0, k1, self.axles, self.delays_s)
            else:
                s, _, heights, wheel_rates = self.source.wheel_samples(k0, k1, self.axles)
            positions = heights.tolist()
            velocities = (wheel_rates.tolist() if wheel_rates is not None
                          else [[]] * (k1 - k0))
        else:
            s = self.source.samples(k0, k1)
            positions = np.column_stack([s.left_m, s.right_m]).tolist()
            velocities = (np.column_stack([s.left_rate_m_per_s, s.right_rate_m_per_s]).tolist()
                          if s.left_rate_m_per_s is not None else [[]] * (k1 - k0))
        road, lateral = self._road_msg, self._lateral_msg
        for i in range(k1 - k0):
            stamp = self.start_time_s + float(s.time_s[i])
            messages.s_to_stamp(stamp, road.header.stamp)
            road.position = positions[i]
            road.velocity = velocities[i]
            self._road_pub.publish(road)
            lateral.header.stamp = road.header.stamp
            lateral.accel.linear.y = float(s.lateral_acceleration_m_per_s2[i])
            self._lateral_pub.publish(lateral)


def wheel_vehicle(name, axles):
    """
    Return the `vehicle` parameter's full vehicle, or None; ParameterError says why not.

    A roll plane's file is refused (its road is the two tracks), and so are `axles` that are
    not its own.
    """
    if not name:
        return None
    try:
        vehicle, _ = load_vehicle_file(vehicle_config(name))
    except FileNotFoundError as exc:
        raise ParameterError(f'vehicle = {name!r}: {exc}') from exc
    if not isinstance(vehicle, FullVehicleParameters):
        raise ParameterError(f'vehicle = {name!r} is a roll plane (no vehicle.axles): its '
                             'road is the two tracks, left and right; leave vehicle empty')
    if axles and tuple(axles) != vehicle.axle_names:
        raise ParameterError(f'axles = {list(axles)} are not those of vehicle = {name!r}, '
                             f'{list(vehicle.axle_names)}: give one of them')
    return vehicle


def wheel_axles(axles, settings, delayed=False) -> tuple:
    """
    Return the `axles` parameter checked against the scenario; ParameterError says why not.

    Axles go with a pothole's pattern (`pothole.wheels` I, III, V) and a pattern with axles; a
    road that every axle travels goes wheel by wheel only `delayed` (with the vehicle's axle
    positions: the `vehicle` parameter), else it is the front tracks' (sim_node delays it to the
    axles behind).
    """
    axles = tuple(axles or ())
    pattern = settings.pothole_wheels
    for name in axles:
        if not NAME_PATTERN.match(name) or axles.count(name) > 1:
            raise ParameterError(f'axles = {list(axles)}: {name!r} is not a name (lower case, '
                                 'digits and _, from a letter) or is repeated')
    if axles and pattern == 'track' and not delayed:
        raise ParameterError(
            f'axles = {list(axles)}: a road wheel by wheel is a pothole pattern (scenario '
            "pothole, pothole.wheels I, III or V) or a vehicle's (vehicle: its file); for a "
            'road every axle travels, give vehicle, or leave axles empty and give sim_node '
            'input.road_speed_m_per_s (it delays the front tracks)')
    if pattern != 'track' and not axles:
        raise ParameterError(f"pothole.wheels = {pattern!r}: name the full vehicle's axles "
                             '(axles, as its vehicle.axles, or vehicle: its file)')
    if axles and pattern != 'track':
        try:
            pattern_wheels(axles, pattern)
        except ValueError as exc:
            raise ParameterError(f'pothole.wheels = {pattern!r} on axles = {list(axles)}: '
                                 f'{exc}') from exc
    return axles


def help_text() -> str:
    """Compose --help: usage, scenarios and every parameter with default, unit and range."""
    lines = [
        'usage: ros2 run panhard_ros excitation_node [--ros-args -p NAME:=VALUE ...]',
        '',
        'Publishes road_profile (sensor_msgs/JointState) and lateral_acceleration',
        '(geometry_msgs/AccelStamped) for a scenario, on the node clock (use_sim_time respected),',
        'deterministic for a seed. Parameters are read-only: set them at start.',
        '',
        'scenarios (parameter scenario):',
    ]
    lines += [f'  {name:24s} {text}' for name, (_, _, text) in SCENARIOS.items()]
    lines += ['', 'parameters (default unit, range or choices: description):']
    lines += help_lines(PARAMETERS)
    return '\n'.join(lines)


def main(args=None):
    """Run `ros2 run panhard_ros excitation_node`: 0 when done or stopped, 2 on bad parameters."""
    return run_node('excitation_node', ExcitationNode, args, done=lambda node: node.finished,
                    help_text=help_text, restore_signals=False)


if __name__ == '__main__':
    sys.exit(main())
