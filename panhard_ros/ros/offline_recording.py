"""
A sim_node recording made without a node: its session on a clock of its own, recorded alike.

`record_offline` runs the session sim_node runs (`engine.session.session_from_parameters`, the
node's parameters with their defaults) on a clock that ticks every `tick_period_s`: before each
tick the input samples stamped since the last one are offered at the tick's reading (what the
node takes from its queues), and the recording holds what sim_node's recorder writes: the
parameters and topics first, each input's bytes at the clock reading it was accepted at, the
sprung odometry at each tick and the IMU's samples (on with `imu.rate_hz`). The bytes are the
node's own (`ros.packed`, `ros.messages`); no ROS process, executor or DDS is involved, so the
replay's tests and benchmarks make their recordings here in a fraction of the node's time.
"""

import dataclasses
import logging

import numpy as np

from . import messages
from .full_vehicle_messages import body_odometry_values
from .message_batches import session_batch
from .packed import PackedMessage, serialize
from .session_recorder import SessionRecorder
from ..engine.imu import ImuSettings
from ..engine.session import session_from_parameters
from ..recording.writer import qos_yaml

ROAD_TOPIC, LATERAL_TOPIC = '/road_profile', '/lateral_acceleration'
LONGITUDINAL_TOPIC = '/longitudinal_acceleration'
SPEED_TOPIC = '/road_speed'


def node_parameters(overrides=(), vehicle=None) -> dict:
    """
    Return sim_node's parameters (name -> value): every declared default, then `overrides`.

    `vehicle` (a VehicleParameters) sets every `vehicle.*` value. Overrides that list
    `vehicle.axles` (a full vehicle's file, `flat_parameters`) declare a full vehicle's.
    """
    from .sim_node import full_vehicle_parameters, PARAMETERS
    overrides = dict(overrides)
    specs = (full_vehicle_parameters(overrides) if 'vehicle.axles' in overrides
             else PARAMETERS)
    values = {spec.name: list(spec.default) if spec.names else spec.default for spec in specs}
    if vehicle is not None:
        values.update({f'vehicle.{k}': v for k, v in dataclasses.asdict(vehicle).items()})
    values.update(overrides)
    return values


def record_offline(path, samples, duration_s, *, overrides=(), vehicle=None,
                   tick_period_s=0.01, start_s=100.0, namespace='', node='sim_node', lag_s=0.0,
                   longitudinal_m_per_s2=None, speed_m_per_s=None):
    """
    Record `samples` through sim_node's session, as the node would, to the MCAP file `path`.

    Parameters
    ----------
    path : path-like
        The recording (a file: `recording.path`).
    samples : excitation.scenarios.Samples
        The input samples, stamped from 0 (`start_s` is added): road and lateral acceleration.
    duration_s : float
        Clock time run after the start, s.
    overrides : iterable of (name, value), optional
        sim_node parameters other than their defaults (`imu.rate_hz`, `model.kind`, ...).
    vehicle : VehicleParameters, optional
        The vehicle (default: the parameters' defaults, the highway bus).
    tick_period_s : float, optional
        The clock's period, s (the node's timer).
    start_s : float, optional
        The clock reading of the first tick, s.
    namespace, node : str, optional
        The node's namespace and name, as the recording names them.
    lag_s : float, optional
        How long after its stamp a sample arrives, s: a lag longer than the tick period makes
        late samples (the steps before them held the previous one).
    longitudinal_m_per_s2 : array_like, optional
        A full vehicle's longitudinal acceleration at the samples' times (m/s^2), recorded on
        `/longitudinal_acceleration`. A full vehicle's road is the samples' left and right
        track under the front wheels (with `input.road_speed_m_per_s`) or under every axle's.
    speed_m_per_s : array_like, optional
        With the road under the front wheels, the vehicle's speed at the samples' times (m/s),
        recorded on `/road_speed` (geometry_msgs/TwistStamped).

    Returns
    -------
    SimulationSession
        The session after the run (its counters, its state).

    """
    values = node_parameters([*overrides, ('recording.path', str(path))], vehicle)
    session = session_from_parameters(values)
    imu = ImuSettings.from_parameters(values)
    frame = values['frame_id']
    prefix = namespace.rstrip('/')
    reliable = qos_yaml(reliable=True, depth=10)
    sensor = qos_yaml(reliable=False, depth=values['input.queue_depth'])
    from geometry_msgs.msg import AccelStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Imu, JointState
    topics = [('sprung_odom', f'{prefix}/sprung/odometry', Odometry, reliable),
              ('imu', f'{prefix}/imu', Imu, reliable),
              ('road_profile', ROAD_TOPIC, JointState, sensor),
              ('lateral_acceleration', LATERAL_TOPIC, AccelStamped, sensor)]
    full_vehicle = session.built.full_vehicle
    from geometry_msgs.msg import TwistStamped
    if full_vehicle and longitudinal_m_per_s2 is not None:
        topics.append(('longitudinal_acceleration', LONGITUDINAL_TOPIC, AccelStamped, sensor))
    if 'road_speed' in session.topics and speed_m_per_s is not None:
        topics.append(('road_speed', SPEED_TOPIC, TwistStamped, sensor))
    recorder = SessionRecorder(values, topics, logging.getLogger(__name__))
    odometry = PackedMessage(messages.odometry_prototype(frame, 'sprung_mass'),
                             messages.ODOMETRY_FIELDS)
    if full_vehicle:
        body_x_m = float(session.model.body.cg_m[0])

        def odometry_values(y):
            return body_odometry_values(y, body_x_m)
    else:
        def odometry_values(y):
            return messages.odometry_values(y, 'sprung')
    imu_packed = PackedMessage(messages.imu_prototype(imu.frame_id, *imu.covariances()),
                               messages.IMU_FIELDS)
    start_ns = int(round(start_s * 1e9))
    recorder.parameters(f'{prefix}/{node}', start_ns, values)
    stamps_ns = start_ns + np.rint(np.asarray(samples.time_s) * 1e9).astype(np.int64)
    road = _road_messages(samples, stamps_ns, JointState, session.road_wheels)
    lateral = _acceleration_messages(samples.lateral_acceleration_m_per_s2, stamps_ns,
                                     AccelStamped, 'y')
    inputs = [('road_profile', road, None),
              ('lateral_acceleration', lateral, 'geometry_msgs/msg/AccelStamped')]
    recorded = {key for key, *_ in topics}
    if 'longitudinal_acceleration' in recorded:
        inputs.append(('longitudinal_acceleration', _acceleration_messages(
            longitudinal_m_per_s2, stamps_ns, AccelStamped, 'x'),
            'geometry_msgs/msg/AccelStamped'))
    if 'road_speed' in recorded:
        inputs.append(('road_speed', _speed_messages(speed_m_per_s, stamps_ns, TwistStamped),
                       'geometry_msgs/msg/TwistStamped'))
    period_ns = int(round(tick_period_s * 1e9))
    lag_ns = int(round(lag_s * 1e9))
    ticks = int(round(duration_s / tick_period_s))
    taken = 0
    try:
        for k in range(ticks + 1):
            now_ns = start_ns + k * period_ns
            due = int(np.searchsorted(stamps_ns, now_ns - lag_ns, side='right'))
            for key, msgs, type_name in inputs:
                batch = msgs[taken:due]
                if not batch:
                    continue
                session.offer_batch(session_batch(session, key, [m for m, _ in batch],
                                                  type_name), now_ns * 1e-9)
                for msg, data in batch:
                    recorder.received(key, msg, data, now_ns)
            taken = due
            session.tick(now_ns * 1e-9)
            y = session.outputs()
            recorder.published('sprung_odom', odometry.pack(session.sim.time_ns,
                                                            odometry_values(y)), now_ns)
            for sample_ns, rate, force in session.take_imu_samples():
                recorder.published('imu', imu_packed.pack(
                    sample_ns, (*rate.tolist(), *force.tolist())), now_ns)
            recorder.flush_if_due(session.sim.time_ns * 1e-9)
    finally:
        recorder.close()
    return session


def _road_messages(samples, stamps_ns, joint_state, wheels):
    """Return the road messages: a wheel `..._left` gets the left track, the others the right."""
    out = []
    rates = samples.left_rate_m_per_s is not None
    left = [w.endswith('left') for w in wheels]
    for i, stamp in enumerate(stamps_ns.tolist()):
        heights = (float(samples.left_m[i]), float(samples.right_m[i]))
        msg = joint_state(name=list(wheels), position=[heights[not on] for on in left])
        if rates:
            given = (float(samples.left_rate_m_per_s[i]), float(samples.right_rate_m_per_s[i]))
            msg.velocity = [given[not on] for on in left]
        messages.ns_to_stamp(stamp, msg.header.stamp)
        out.append((msg, serialize(msg)))
    return out


def _speed_messages(values, stamps_ns, twist_stamped):
    out = []
    for i, stamp in enumerate(stamps_ns.tolist()):
        msg = twist_stamped()
        msg.twist.linear.x = float(values[i])
        messages.ns_to_stamp(stamp, msg.header.stamp)
        out.append((msg, serialize(msg)))
    return out


def _acceleration_messages(values, stamps_ns, accel_stamped, axis):
    out = []
    for i, stamp in enumerate(stamps_ns.tolist()):
        msg = accel_stamped()
        setattr(msg.accel.linear, axis, float(values[i]))
        messages.ns_to_stamp(stamp, msg.header.stamp)
        out.append((msg, serialize(msg)))
    return out
