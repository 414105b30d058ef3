"""sim_node with a full vehicle (the seeds' three-axle truck) on real rclpy, driven on /clock."""

from dataclasses import replace
from pathlib import Path

from geometry_msgs.msg import AccelStamped, PointStamped
from harness import Harness
from nav_msgs.msg import Odometry
import numpy as np
from panhard_ros.engine.session import build_model
from panhard_ros.physics.full_vehicle import FullVehicleModel
from panhard_ros.physics.full_vehicle_parameters import (
    flat_parameters, flat_specs, load_full_vehicle, ros_parameters,
)
from panhard_ros.physics.parameters import ModelOptions, ParameterError
from panhard_ros.ros import messages
from panhard_ros.ros.full_vehicle_messages import quaternion_of_attitude
from panhard_ros.ros.sim_node import SimNode
import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Imu, JointState
import yaml

pytestmark = pytest.mark.ros
CONFIG = Path(__file__).resolve().parents[2] / 'config'
TRUCK = CONFIG / 'three_axle_truck_load_b.yaml'
DT = 0.001
WHEELS = ('front_left', 'front_right', 'rear1_left', 'rear1_right', 'rear2_left', 'rear2_right')


def file_parameters(path):
    """Return a params file's values as flat node parameters (name -> value)."""
    return flat_parameters(ros_parameters(yaml.safe_load(Path(path).read_text())))


def truck_overrides(**extra):
    return [*file_parameters(TRUCK).items(), *extra.items()]


class TruckHarness(Harness):
    """The harness with the truck's inputs: the road per wheel, a_y and a_x."""

    def __init__(self, context, overrides=()):
        super().__init__(context, overrides=truck_overrides(**dict(overrides)))
        self.ax_pub = self.driver.create_publisher(AccelStamped, 'longitudinal_acceleration',
                                                   qos_profile_sensor_data)

    def wheels(self, t, elevations, names=WHEELS):
        msg = JointState()
        messages.s_to_stamp(t, msg.header.stamp)
        msg.name = list(names)
        msg.position = [float(v) for v in elevations]
        self.road_pub.publish(msg)

    def longitudinal(self, t, a_x):
        msg = AccelStamped()
        msg.accel.linear.x = float(a_x)
        messages.s_to_stamp(t, msg.header.stamp)
        self.ax_pub.publish(msg)

    def wait_for_discovery(self):
        super().wait_for_discovery()
        assert self.spin_until(lambda: self.ax_pub.get_subscription_count() > 0)


@pytest.fixture
def truck(ros_context):
    h = TruckHarness(ros_context)
    yield h
    h.close()


def road_at(t):
    """Each wheel's elevation at t, m: a different sine under each."""
    return [0.01 * np.sin(2 * np.pi * (1.1 + 0.4 * k) * t + 0.3 * k) for k in range(6)]


def test_the_node_steps_the_truck_as_the_library_does(truck):
    """Samples of every input through the node and through the library's modal filter, 1e-9."""
    t0 = truck.start()
    samples = np.round(t0 + 0.02 * np.arange(1, 81), 9)
    for k, t in enumerate(samples):
        truck.deliver(lambda: truck.wheels(t, road_at(t - t0)), 'road_profile')
        truck.deliver(lambda: truck.lateral(t, 2.0 * np.sin(3.0 * (t - t0))),
                      'lateral_acceleration')
        truck.deliver(lambda: truck.longitudinal(t, -1.5 * np.sin(2.0 * (t - t0))),
                      'longitudinal_acceleration')
        # Uneven strides, each short of the latest sample: no step uses a track's last sample
        # before the next one comes (its rate would be held at zero: a late sample).
        truck.advance(t - (0.007 if k % 3 else 0.003))
    truck.advance(samples[-1])
    session = truck.node.session
    assert session.sim.overruns == 0 and not any(sum(c.values())
                                                 for c in session.rejected.values())
    assert not sum(session.late.values())
    n = int(round((session.sim.time_s - t0) / DT))
    grid = t0 + DT * np.arange(n + 1)
    road = np.array([road_at(t - t0) for t in samples])
    u = np.zeros((n + 1, 14))
    idx = np.searchsorted(samples, grid, side='right') - 1
    inside = (idx >= 0) & (idx < len(samples) - 1)
    for col in range(6):
        u[:, col] = np.interp(grid, samples, road[:, col], left=0.0)
        slope = np.diff(road[:, col]) / np.diff(samples)
        u[:, 6 + col] = np.where(inside, slope[np.clip(idx, 0, len(slope) - 1)], 0.0)
    u[:, 12] = np.interp(grid, samples, 2.0 * np.sin(3.0 * (samples - t0)), left=0.0)
    u[:, 13] = np.interp(grid, samples, -1.5 * np.sin(2.0 * (samples - t0)), left=0.0)
    vehicle, _ = load_full_vehicle(TRUCK)
    built = build_model(vehicle, ModelOptions(), DT, 'foh', 0.0)
    x = built.record_runner().run(built.model.static_state(u[0]), u)
    scale = np.abs(x).max(axis=0) + 1e-12
    np.testing.assert_array_less(np.abs(session.sim.stepper.x - x[-1]) / scale, 1e-9)
    names = built.model.system.state_names
    assert np.abs(x[:, names.index('sprung_pitch_rad')]).max() > 1e-4   # it did pitch


def test_the_topics_carry_every_axle_and_the_urdf_puts_them_where_the_odometry_is(truck):
    """Odometry of the body (roll and pitch) and of each axle, at joint_states, 1e-9."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String
    from urdf_kinematics import Kinematics
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    bodies = ('sprung', 'front', 'rear1', 'rear2')
    got = {key: {} for key in (*bodies, 'joints', 'forces', 'ltr', 'contact', 'imu', 'rc')}
    got['urdf'] = []

    def keep(key):
        return lambda m: got[key].update({(m.header.stamp.sec, m.header.stamp.nanosec): m})
    driver = truck.driver
    for body in bodies:
        driver.create_subscription(Odometry, f'{body}/odometry', keep(body), 100)
    driver.create_subscription(JointState, 'joint_states', keep('joints'), 100)
    driver.create_subscription(JointState, 'forces', keep('forces'), 100)
    driver.create_subscription(JointState, 'load_transfer', keep('ltr'), 100)
    driver.create_subscription(JointState, 'tyre_contact', keep('contact'), 100)
    driver.create_subscription(Imu, 'imu', keep('imu'), 100)
    driver.create_subscription(PointStamped, 'rear1/roll_centre', keep('rc'), 100)
    driver.create_subscription(String, 'robot_description',
                               lambda m: got['urdf'].append(m.data), latched)
    t0 = truck.start()
    truck.deliver(lambda: truck.wheels(t0 + 0.001, [0.0, 0.0, 0.01, 0.0, 0.0, -0.005]),
                  'road_profile')
    truck.deliver(lambda: truck.lateral(t0 + 0.001, 1.5), 'lateral_acceleration')
    truck.deliver(lambda: truck.longitudinal(t0 + 0.001, -2.5), 'longitudinal_acceleration')
    for k in range(1, 41):
        truck.advance(t0 + 0.05 * k)
    keys = (*bodies, 'joints', 'forces', 'ltr', 'contact', 'imu', 'rc')
    assert truck.spin_until(lambda: got['urdf'] and len(set.intersection(
        *(set(got[key]) for key in keys))) >= 20)
    kinematics = Kinematics(got['urdf'][0])
    common = sorted(set.intersection(*(set(got[key]) for key in keys)))
    largest_pitch = 0.0
    for stamp in common:
        joints = got['joints'][stamp]
        positions = dict(zip(joints.name, joints.position))
        for body in bodies:
            odometry = got[body][stamp]
            link = 'sprung_mass' if body == 'sprung' else f'{body}_axle'
            assert odometry.child_frame_id == link and odometry.header.frame_id == 'road'
            pose = kinematics.pose(link, positions)
            p = odometry.pose.pose
            np.testing.assert_allclose(pose[:3, 3], [p.position.x, p.position.y, p.position.z],
                                       atol=1e-9)
            q = p.orientation
            np.testing.assert_allclose(pose[:3, :3], Rotation.from_quat(
                [q.x, q.y, q.z, q.w]).as_matrix(), atol=1e-9)
        body = got['sprung'][stamp].pose.pose.orientation
        largest_pitch = max(largest_pitch, abs(Rotation.from_quat(
            [body.x, body.y, body.z, body.w]).as_euler('YXZ')[0]))
        # The IMU (noise free, at the cg by default) reads the odometry's body rates.
        twist = got['sprung'][stamp].twist.twist.angular
        rate = got['imu'][stamp].angular_velocity
        np.testing.assert_allclose([rate.x, rate.y, rate.z], [twist.x, twist.y, twist.z],
                                   atol=1e-12)
    assert largest_pitch > 1e-3
    last = common[-1]
    forces = dict(zip(got['forces'][last].name, got['forces'][last].effort))
    assert list(forces)[:8] == ['front_spring_left', 'front_damper_left', 'front_tyre_left',
                                'front_spring_right', 'front_damper_right', 'front_tyre_right',
                                'front_tyre_lateral', 'front_lateral_link']
    assert len(forces) == 24
    ltr = dict(zip(got['ltr'][last].name, got['ltr'][last].position))
    assert list(ltr) == ['load_transfer_ratio', 'warning_threshold', 'rollover_warning',
                         'tyre_lift_off', 'front_load_transfer_ratio',
                         'rear1_load_transfer_ratio', 'rear2_load_transfer_ratio',
                         'front_predicted_load_transfer_ratio',
                         'rear1_predicted_load_transfer_ratio',
                         'rear2_predicted_load_transfer_ratio', 'time_to_lift_s']
    for axle in ('front', 'rear1', 'rear2'):
        left, right = forces[f'{axle}_tyre_left'], forces[f'{axle}_tyre_right']
        assert ltr[f'{axle}_load_transfer_ratio'] == pytest.approx(
            (right - left) / (right + left), rel=1e-9)
        # The look-ahead starts from this tick's state: its peak |LTR| is at least today's.
        assert abs(ltr[f'{axle}_predicted_load_transfer_ratio']) >= abs(
            ltr[f'{axle}_load_transfer_ratio']) - 1e-9
    assert ltr['time_to_lift_s'] > 0
    left = sum(forces[f'{a}_tyre_left'] for a in ('front', 'rear1', 'rear2'))
    right = sum(forces[f'{a}_tyre_right'] for a in ('front', 'rear1', 'rear2'))
    assert ltr['load_transfer_ratio'] == pytest.approx((right - left) / (right + left), rel=1e-9)
    contact = dict(zip(got['contact'][last].name, got['contact'][last].position))
    assert [f'{w}_in_contact' for w in WHEELS] == list(contact)[:6]
    assert all(contact[f'{w}_in_contact'] == 1.0 for w in WHEELS)
    assert list(contact)[-1] == 'rolled_over' and len(contact) == 25
    # The roll centre: the lateral spring's height on the axle, moving with it.
    rc, axle = got['rc'][last].point, got['rear1'][last].pose.pose
    roll = 2 * np.arctan2(axle.orientation.x, axle.orientation.w)
    dy, dz = truck.node.session.model.vehicle.axle['rear1'].roll_centre_offset_m
    assert (dy, dz) == (0.0, 0.15)
    np.testing.assert_allclose([rc.x, rc.y, rc.z], [
        -1.791, axle.position.y + np.cos(roll) * dy - np.sin(roll) * dz,
        axle.position.z + np.sin(roll) * dy + np.cos(roll) * dz], atol=1e-12)


def test_braking_pitches_the_body_nose_down_and_loads_the_front(truck):
    """a_x < 0 (braking): pitch > 0 about +y (REP 103, nose down); the front tyres load up."""
    t0 = truck.start()
    truck.advance(t0 + 0.1)
    rest = truck.node.outputs()
    truck.deliver(lambda: truck.longitudinal(t0 + 0.101, -4.0), 'longitudinal_acceleration')
    truck.deliver(lambda: truck.longitudinal(t0 + 5.0, -4.0), 'longitudinal_acceleration')
    truck.advance(t0 + 5.0)
    y = truck.node.outputs()
    assert y['sprung_pitch_rad'] > 1e-3
    for side in ('left', 'right'):
        assert y[f'front_tyre_{side}'] > rest[f'front_tyre_{side}'] + 1000.0
        assert y[f'rear2_tyre_{side}'] < rest[f'rear2_tyre_{side}'] - 500.0
    qx, qy, qz, qw = quaternion_of_attitude(y['sprung_roll_rad'], y['sprung_pitch_rad'])
    assert qy > 0


def test_the_front_tracks_at_a_speed_reach_each_axle_its_wheelbase_later(ros_context):
    """input.road_speed_m_per_s: left/right under the front; a wheel-by-wheel sample: refused."""
    h = TruckHarness(ros_context, overrides={'input.road_speed_m_per_s': 10.0})
    try:
        t0 = h.start()
        h.advance(t0 + 0.05)
        rest = h.node.outputs()
        h.deliver(lambda: h.road(t0 + 0.1, 0.0, 0.0), 'road_profile')
        h.deliver(lambda: h.road(t0 + 0.11, 0.02, 0.02), 'road_profile')
        h.deliver(lambda: h.road(t0 + 1.0, 0.02, 0.02), 'road_profile')
        h.deliver(lambda: h.wheels(t0 + 1.0, [0.0] * 6), 'road_profile')
        assert h.node.session.rejected['road_profile']['malformed'] == 1
        delay = (3.757 + 1.791) / 10.0   # front to rear1, s
        names = h.node.session.model.input_names
        front, rear1 = names.index('road_front_left_m'), names.index('road_rear1_left_m')
        h.advance(t0 + 0.1 + delay - 0.01)
        u = h.node.session.sim.stepper.u
        assert (u[front], u[rear1]) == (0.02, 0.0)
        assert h.node.outputs()['front_z_m'] - rest['front_z_m'] > 0.01
        h.advance(t0 + 0.11 + delay + 0.01)
        assert h.node.session.sim.stepper.u[rear1] == pytest.approx(0.02, abs=1e-12)
    finally:
        h.close()


def test_the_full_vehicles_parameters_are_declared_checked_and_rebuild_at_run_time(truck):
    node = truck.node
    names = set(node._parameters)
    expected = {spec.name for spec in flat_specs(dict(truck_overrides()))}
    assert expected <= names
    assert 'axle.front.rod_axle_half_track_m' not in names   # a lateral-spring axle
    assert 'vehicle.half_tyre_track_m' not in names   # the roll plane's
    axles = node.describe_parameter('vehicle.axles')
    assert axles.read_only and axles.type == ParameterType.PARAMETER_STRING_ARRAY
    assert node.get_parameter('vehicle.axles').value == ['front', 'rear1', 'rear2']
    stiffness = node.describe_parameter('axle.front.lateral_stiffness_n_per_m')
    assert stiffness.floating_point_range[0].from_value == 0.0
    t0 = truck.start()
    truck.advance(t0 + 0.05)
    before = node.outputs()['sprung_roll_rad']
    result = node.set_parameters([Parameter('payload.mb.mass_kg', value=2000.0)])[0]
    assert result.successful, result.reason
    node.session.reset()
    truck.advance(t0 + 0.1)
    vehicle, _ = load_full_vehicle(TRUCK)
    heavier = vehicle.with_payloads(vehicle.payload_names, (
        vehicle.payloads[0], replace(vehicle.payloads[1], mass_kg=2000.0)))
    model = FullVehicleModel(heavier)
    static = model.static_state()[model.system.state_names.index('sprung_roll_rad')]
    roll = node.outputs()['sprung_roll_rad']
    assert roll == pytest.approx(static, rel=1e-9) and abs(roll) > 1.2 * abs(before)
    refused = node.set_parameters([Parameter('axle.rear1.x_m', value=5.0)])[0]
    assert not refused.successful and 'axle' in refused.reason
    assert not node.set_parameters([Parameter('vehicle.axles', value=['front'])])[0].successful


def test_a_field_of_the_other_lateral_location_is_refused_naming_it(ros_context):
    with pytest.raises(ParameterError, match='axle.front.rod_axle_half_track_m'):
        SimNode(context=ros_context, parameter_overrides=[
            Parameter(k, value=v) for k, v in truck_overrides(
                **{'axle.front.rod_axle_half_track_m': 0.4})])


@pytest.mark.parametrize('kind', ['linear', 'nonlinear'])
def test_a_recording_of_the_truck_replays_as_run_to_the_bit(ros_context, tmp_path, kind):
    """Road per wheel, a_y, a_x and the IMU recorded by sim_node: the replay's state is its."""
    import panhard_ros
    path = tmp_path / 'truck.mcap'
    h = TruckHarness(ros_context, overrides={'recording.path': str(path), 'imu.rate_hz': 200.0,
                                             'imu.mount_x_m': 2.0, 'model.kind': kind})
    try:
        t0 = h.start()
        samples = np.round(t0 + 0.02 * np.arange(1, 101), 9)
        for k, t in enumerate(samples):
            h.deliver(lambda: h.wheels(t, road_at(t - t0)), 'road_profile')
            h.deliver(lambda: h.lateral(t, 1.5 * np.sin(3.0 * (t - t0))), 'lateral_acceleration')
            h.deliver(lambda: h.longitudinal(t, -1.0 * np.sin(2.0 * (t - t0))),
                      'longitudinal_acceleration')
            h.advance(t - (0.007 if k % 3 else 0.0))
        h.advance(samples[-1])
    finally:
        h.close()   # closes the recording
    ticks = h.node._tick_count   # (after the close: the last tick may still be publishing)
    result = panhard_ros.replay(path)
    summary = result.summary()
    assert summary['replayed'] == 'as_run' and summary['tick_mismatches_as_run'] == 0
    dev = result.deviation_as_run
    assert dev['states_compared'] == ticks
    assert dev['sprung_y_m'] == 0.0 and dev['sprung_z_m'] == 0.0, dev
    assert dev['sprung_roll_rad_relative'] < 1e-15 and dev['sprung_pitch_rad_relative'] < 1e-15
    imu = result.imu_deviation
    assert imu['samples_compared'] > 300 and imu['remade_unmatched'] == 0
    assert imu['angular_velocity_rad_per_s'] == 0.0 and imu['specific_force_m_per_s2'] == 0.0
    assert set(summary) >= {f'min_tyre_force_{w}_n' for w in WHEELS}


def test_a_speed_on_road_speed_sets_when_each_axle_meets_the_front_tracks(ros_context):
    """road_speed (TwistStamped) at 5 m/s: the rear1 axle meets a step 5548 mm / 5 m/s later."""
    from geometry_msgs.msg import TwistStamped
    h = TruckHarness(ros_context, overrides={'input.road_speed_m_per_s': 10.0})
    speed_pub = h.driver.create_publisher(TwistStamped, 'road_speed', qos_profile_sensor_data)

    def speed(t, v):
        msg = TwistStamped()
        msg.twist.linear.x = float(v)
        messages.s_to_stamp(t, msg.header.stamp)
        speed_pub.publish(msg)
    try:
        assert h.spin_until(lambda: speed_pub.get_subscription_count() > 0)
        t0 = h.start()
        h.advance(t0 + 0.05)
        for t in (t0 + 0.06, t0 + 3.0):
            h.deliver(lambda: speed(t, 5.0), 'road_speed')
        h.deliver(lambda: speed(t0 + 3.01, -2.0), 'road_speed')   # refused: below 0
        assert h.node.session.rejected['road_speed']['out_of_range'] == 1
        h.deliver(lambda: h.road(t0 + 0.1, 0.0, 0.0), 'road_profile')
        h.deliver(lambda: h.road(t0 + 0.11, 0.02, 0.02), 'road_profile')
        h.deliver(lambda: h.road(t0 + 3.0, 0.02, 0.02), 'road_profile')
        rear1 = h.node.session.model.input_names.index('road_rear1_left_m')
        delay = (3.757 + 1.791) / 5.0
        h.advance(t0 + 0.1 + delay - 0.01)
        assert h.node.session.sim.stepper.u[rear1] == 0.0
        h.advance(t0 + 0.11 + delay + 0.01)
        assert h.node.session.sim.stepper.u[rear1] == pytest.approx(0.02, abs=1e-9)
    finally:
        h.close()


def test_one_road_speed_sample_is_held_not_stale_while_the_streams_go_on(ros_context):
    """road_speed is held by design: /diagnostics stays OK; a stream that stops goes stale."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from geometry_msgs.msg import TwistStamped
    h = TruckHarness(ros_context, overrides={'input.road_speed_m_per_s': 10.0,
                                             'diagnostics_period_s': 0.2})
    speed_pub = h.driver.create_publisher(TwistStamped, 'road_speed', qos_profile_sensor_data)
    reports = []
    h.driver.create_subscription(
        DiagnosticArray, '/diagnostics',
        lambda m: reports.extend((h.now, s) for s in m.status if s.name.endswith(': simulation')),
        100)
    try:
        assert h.spin_until(lambda: speed_pub.get_subscription_count() > 0)
        t0 = h.start()
        msg = TwistStamped()
        msg.twist.linear.x = 12.0
        messages.s_to_stamp(t0 + 0.01, msg.header.stamp)
        h.deliver(lambda: speed_pub.publish(msg), 'road_speed')

        def stream(start_s, end_s, lateral=True):
            for k in range(round((end_s - start_s) / 0.02)):
                t = start_s + 0.02 * (k + 1)
                h.deliver(lambda: h.road(t, 0.0, 0.0), 'road_profile')
                if lateral:
                    h.deliver(lambda: h.lateral(t, 0.5), 'lateral_acceleration')
                h.advance(t)
        stream(t0, t0 + 2.0)   # 2 s: the speed sample is far older than input.max_age_s
        assert h.spin_until(lambda: any(at > t0 + 1.2 for at, _ in reports))
        late = [status for at, status in reports if at > t0 + 1.2]
        assert all(s.level == DiagnosticStatus.OK and 'stale' not in s.message
                   for s in late), [s.message for s in late]
        ages = {kv.key: kv.value for kv in late[-1].values}
        assert float(ages['road_speed.age_s']) > 1.0   # still reported, as held
        stream(t0 + 2.0, t0 + 3.0, lateral=False)   # a stream that stops is stale
        assert h.spin_until(lambda: any(
            'stale input: lateral_acceleration' in s.message and 'road_speed' not in s.message
            for at, s in reports if at > t0 + 2.7))
    finally:
        h.close()


def test_a_one_axle_full_vehicle_runs_without_pitch(ros_context):
    """vehicle.axles:=[solo] and every default: no pitch coordinate, the IMU and odometry level."""
    h = Harness(ros_context, overrides=[('vehicle.axles', ['solo']), ('imu.rate_hz', 100.0)])
    got = []
    h.driver.create_subscription(Imu, 'imu', got.append, 100)
    try:
        t0 = h.start()
        h.deliver(lambda: h.road(t0 + 0.001, 0.0, 0.0, names=('solo_left', 'solo_right')),
                  'road_profile')
        h.deliver(lambda: h.lateral(t0 + 0.001, 2.0), 'lateral_acceleration')
        for k in range(1, 11):
            h.advance(t0 + 0.1 * k)
        y = h.node.outputs()
        assert 'sprung_pitch_rad' not in h.node.session.built.names
        assert y['sprung_pitch_rad'] == 0.0 and y['sprung_roll_rad'] > 0.001
        assert h.spin_until(lambda: len(got) > 20)
        assert all(m.angular_velocity.y == 0.0 for m in got)
    finally:
        h.close()


def test_a_slow_ramp_lifts_the_nonlinear_trucks_wheels_at_the_static_figures(ros_context):
    """
    Issue 25 item 4: `model.kind: nonlinear`, a_y ramped at 0.2 m/s^2 a second on /clock.

    Each axle's inner wheel lifts (`tyre_contact`) within 1 % of the static figure
    (`analysis.full_vehicle_rollover`); the truck then rolls over and stays rolled over. Its
    look-ahead (`load_transfer`, issue 25 item 5) sees the first lift coming 1.5 s ahead and
    puts it within 50 ms of when it comes.
    """
    from panhard_ros.analysis.full_vehicle_rollover import rollover
    from panhard_ros.physics.full_vehicle_nonlinear import NonlinearFullVehicleModel
    static = rollover(NonlinearFullVehicleModel(load_full_vehicle(TRUCK)[0]))
    rig = TruckHarness(ros_context, overrides=[('model.kind', 'nonlinear'),
                                               ('input.max_lateral_acceleration_m_per_s2',
                                                20.0)])
    try:
        contacts, transfers = [], []
        rig.driver.create_subscription(JointState, 'tyre_contact', contacts.append, 10000)
        rig.driver.create_subscription(JointState, 'load_transfer', transfers.append, 10000)
        t0 = rig.start()
        ramp = 0.2
        end = 1.1 * static.tip_over_m_per_s2 / ramp
        for k in range(1, int(end / 0.05) + 1):
            t = t0 + 0.05 * k
            rig.deliver(lambda: rig.wheels(t, [0.0] * 6), 'road_profile')
            rig.deliver(lambda: rig.lateral(t, ramp * (t - t0)), 'lateral_acceleration')
            rig.deliver(lambda: rig.longitudinal(t, 0.0), 'longitudinal_acceleration')
            rig.advance(t)
        assert rig.spin_until(lambda: contacts and dict(zip(
            contacts[-1].name, contacts[-1].position))['rolled_over'] == 1.0)
        lifted = {}
        for msg in contacts:
            values = dict(zip(msg.name, msg.position))
            stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9 - t0
            for wheel in WHEELS:
                if values[f'{wheel}_in_contact'] == 0.0 and wheel not in lifted:
                    lifted[wheel] = ramp * stamp
        for lift in static.lifts:
            assert lifted[lift.wheel] == pytest.approx(lift.value, rel=0.01), lift.wheel
        assert not any(w.endswith('_right') for w in lifted)
        first_lift_s = min(lifted.values()) / ramp
        ahead = []
        for msg in transfers:
            values = dict(zip(msg.name, msg.position))
            stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9 - t0
            if np.isfinite(values['time_to_lift_s']) and stamp < first_lift_s - 0.1:
                ahead.append((stamp, stamp + values['time_to_lift_s']))
        assert ahead and ahead[0][0] < first_lift_s - 1.5
        assert max(abs(at - first_lift_s) for _, at in ahead) < 0.05
        session = rig.node.session
        assert session.rolled_over
        counts = session.contact_counts()
        assert all(counts[f'lift_offs_{lift.wheel}'] >= 1 for lift in static.lifts)
    finally:
        rig.close()
