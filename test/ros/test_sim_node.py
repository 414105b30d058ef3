"""sim_node on real rclpy with a test-driven /clock: determinism, physics, bad inputs."""

import ctypes
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PointStamped
from harness import Harness
from nav_msgs.msg import Odometry
import numpy as np
from panhard_ros.engine.clocked import inputs_on_grid
from panhard_ros.physics.kinetostatics import KinetostaticModel
from panhard_ros.physics.nonlinear import NonlinearRollPlaneModel, ROLL_S
from panhard_ros.physics.parameters import VehicleParameters
from panhard_ros.physics.roll_plane import RollPlaneModel
from panhard_ros.physics.stepping import outputs, simulate
from panhard_ros.ros.sim_node import SimNode, tighten_timer_slack
import pytest
from rcl_interfaces.msg import ParameterType
import rclpy
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger

pytestmark = pytest.mark.ros
G = 9.80665
DT = 0.001


def road_at(t):
    return 0.01 * np.sin(2 * np.pi * 1.3 * t), 0.006 * np.sin(2 * np.pi * 2.1 * t + 0.4)


def ay_at(t):
    return 2.5 * np.sin(2 * np.pi * 0.6 * t)


def test_node_matches_offline_library(rig):
    """The same input samples through the node and through simulate() agree within 1e-9."""
    t0 = rig.start()
    samples = np.round(t0 + 0.02 * np.arange(1, 101), 9)
    for k, t in enumerate(samples):
        left, right = road_at(t - t0)
        rig.deliver(lambda: rig.road(t, left, right), 'road_profile')
        rig.deliver(lambda: rig.lateral(t, ay_at(t - t0)), 'lateral_acceleration')
        # Advance the clock in uneven strides: ticks must not matter, only the clock.
        rig.advance(t - (0.007 if k % 3 else 0.0))
    end = samples[-1]
    rig.advance(end)
    node = rig.node
    assert node.session.sim.overruns == 0

    # Offline: the inputs the node saw, interpolated to the step grid, through the modal filter.
    n = int(round((node.session.sim.time_s - t0) / DT))
    grid = t0 + DT * np.arange(n + 1)
    road = np.array([road_at(t - t0) for t in samples])
    u = np.zeros((n + 1, 5))
    for col, values in ((0, road[:, 0]), (1, road[:, 1])):
        u[:, col] = np.interp(grid, samples, values, left=0.0)
        slope = np.diff(values) / np.diff(samples)
        idx = np.clip(np.searchsorted(samples, grid, side='right') - 1, -1, len(samples) - 1)
        rate = np.where((idx >= 0) & (idx < len(samples) - 1),
                        slope[np.clip(idx, 0, len(slope) - 1)], 0.0)
        u[:, col + 2] = rate
    u[:, 4] = np.interp(grid, samples, [ay_at(t - t0) for t in samples], left=0.0)
    model = RollPlaneModel(VehicleParameters())
    x = simulate(model, u, DT, model.static_state())
    scale = np.abs(x).max(axis=0) + 1e-12
    np.testing.assert_array_less(np.abs(node.session.sim.stepper.x - x[-1]) / scale, 1e-9)
    assert np.max(np.abs(x[:, 1])) > 0.01   # it did roll


def test_published_messages_carry_the_state(rig):
    got = {}
    rig.driver.create_subscription(Odometry, 'sprung/odometry', lambda m: got.update(odom=m), 10)
    rig.driver.create_subscription(JointState, 'forces', lambda m: got.update(forces=m), 10)
    rig.driver.create_subscription(JointState, 'load_transfer', lambda m: got.update(ltr=m), 10)
    t0 = rig.start()
    rig.deliver(lambda: rig.lateral(t0 + 0.01, 0.3 * G), 'lateral_acceleration')
    for k in range(1, 60):
        rig.advance(t0 + 0.5 * k)
    assert rig.spin_until(lambda: {'odom', 'forces', 'ltr'} <= set(got))
    y = rig.node.outputs()
    odom = got['odom']
    assert odom.header.frame_id == 'road' and odom.child_frame_id == 'sprung_mass'
    roll = 2 * np.arctan2(odom.pose.pose.orientation.x, odom.pose.pose.orientation.w)
    assert roll == pytest.approx(y['sprung_roll_rad'], rel=1e-6) and roll > 0
    assert odom.pose.pose.position.z == pytest.approx(y['sprung_z_m'], rel=1e-9)
    forces = dict(zip(got['forces'].name, got['forces'].effort))
    assert list(forces) == ['spring_left', 'spring_right', 'damper_left', 'damper_right',
                            'tyre_left', 'tyre_right', 'tyre_lateral', 'panhard_rod']
    assert forces['tyre_right'] > forces['tyre_left'] > 0
    ltr = dict(zip(got['ltr'].name, got['ltr'].position))
    expected = (forces['tyre_right'] - forces['tyre_left']) / (forces['tyre_right']
                                                               + forces['tyre_left'])
    assert ltr['load_transfer_ratio'] == pytest.approx(expected, rel=1e-6)
    assert ltr['rollover_warning'] == 0.0


def test_steady_lateral_acceleration_gives_library_static_roll_and_roll_centre(rig):
    got = {}
    rig.driver.create_subscription(PointStamped, 'roll_centre', lambda m: got.update(rc=m), 10)
    t0 = rig.start()
    a_y = 0.3 * G
    rig.deliver(lambda: rig.lateral(t0 + 0.001, a_y), 'lateral_acceleration')
    for k in range(1, 61):
        rig.advance(t0 + 0.5 * k)
    model = RollPlaneModel(VehicleParameters())
    static = outputs(model, model.static_state([0, 0, 0, 0, a_y]), np.array([0, 0, 0, 0, a_y]))
    y = rig.node.outputs()
    assert y['sprung_roll_rad'] == pytest.approx(static['sprung_roll_rad'], rel=1e-6)
    assert y['unsprung_y_m'] == pytest.approx(static['unsprung_y_m'], rel=1e-6)
    # Roll centre from the kinetostatic model at the sprung mass's lateral load.
    got.clear()
    rig.advance(t0 + 30.5)
    assert rig.spin_until(lambda: 'rc' in got)
    ks = KinetostaticModel(VehicleParameters()).solve(-VehicleParameters().sprung_mass_kg * a_y)
    rc = got['rc'].point
    c, s = np.cos(y['unsprung_roll_rad']), np.sin(y['unsprung_roll_rad'])
    expected_y = y['unsprung_y_m'] + c * ks.roll_centre_y_m - s * ks.roll_centre_z_m
    expected_z = y['unsprung_z_m'] + s * ks.roll_centre_y_m + c * ks.roll_centre_z_m
    assert rc.y == pytest.approx(expected_y, abs=1e-3)
    assert rc.z == pytest.approx(expected_z, abs=1e-3)
    # It moved: at rest the roll centre is on the centreline at the rod's height.
    assert rc.y < -0.05


def test_out_of_phase_road_rolls_without_bounce(rig):
    t0 = rig.start()
    z_rest = VehicleParameters().sprung_cg_height_m
    zs, rolls = [], []
    for k in range(1, 80):
        t = t0 + 0.02 * k
        a = 0.01 * np.sin(2 * np.pi * 1.0 * (t - t0))
        rig.deliver(lambda: rig.road(t, a, -a), 'road_profile')
        rig.advance(t)
        y = rig.node.outputs()
        zs.append(y['sprung_z_m'])
        rolls.append(y['sprung_roll_rad'])
    assert np.max(np.abs(np.array(zs) - z_rest)) < 1e-12
    assert np.max(np.abs(rolls)) > 1e-3


def run_lateral(context, a_y, road):
    h = Harness(context)
    try:
        t0 = h.start()
        h.deliver(lambda: h.lateral(t0 + 0.001, a_y), 'lateral_acceleration')
        h.deliver(lambda: h.road(t0 + 0.001, *road), 'road_profile')
        for k in range(1, 9):
            h.advance(t0 + 0.25 * k)
        return h.node.outputs()
    finally:
        h.close()


def test_mirrored_inputs_give_mirrored_outputs(ros_context):
    a = run_lateral(ros_context, 2.0, (0.01, -0.004))
    b = run_lateral(ros_context, -2.0, (-0.004, 0.01))
    for key in ('sprung_roll_rad', 'sprung_y_m', 'unsprung_roll_rad', 'sprung_ay_m_per_s2',
                'tyre_lateral'):
        assert b[key] == pytest.approx(-a[key], rel=1e-9, abs=1e-12), key
    assert b['sprung_z_m'] == pytest.approx(a['sprung_z_m'], rel=1e-12)
    assert b['tyre_left'] == pytest.approx(a['tyre_right'], rel=1e-9)


BAD = [
    ('road_profile', 'malformed', lambda h, t: h.road(t, 0.0, 0.0, names=('left', 'centre'))),
    ('road_profile', 'malformed', lambda h, t: h.road(t, 0.0, 0.0, rates=[1.0])),
    ('road_profile', 'non_finite', lambda h, t: h.road(t, float('nan'), 0.0)),
    ('road_profile', 'out_of_range', lambda h, t: h.road(t, 0.0, 0.7)),
    ('road_profile', 'out_of_range', lambda h, t: h.road(t, 0.0, 0.0, rates=[0.0, 50.0])),
    ('road_profile', 'stale', lambda h, t: h.road(t - 5.0, 0.0, 0.0)),
    ('road_profile', 'future', lambda h, t: h.road(t + 5.0, 0.0, 0.0)),
    ('road_profile', 'out_of_order', lambda h, t: h.road(t - 0.2, 0.0, 0.0)),
    ('lateral_acceleration', 'non_finite', lambda h, t: h.lateral(t, float('inf'))),
    ('lateral_acceleration', 'out_of_range', lambda h, t: h.lateral(t, 3 * G)),
    ('lateral_acceleration', 'out_of_order', lambda h, t: h.lateral(t - 0.2, 0.0)),
]


def test_bad_inputs_are_rejected_counted_and_reported(rig):
    diagnostics = []
    rig.driver.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
    t0 = rig.start()
    rig.advance(t0 + 1.0)
    now = rig.now
    rig.deliver(lambda: rig.road(now, 0.001, 0.002), 'road_profile')
    rig.deliver(lambda: rig.lateral(now, 0.5), 'lateral_acceleration')
    expected = {'road_profile': {}, 'lateral_acceleration': {}}
    for topic, reason, send in BAD:
        rig.deliver(lambda: send(rig, now), topic)
        expected[topic][reason] = expected[topic].get(reason, 0) + 1
    for topic, reasons in expected.items():
        assert dict(rig.node.session.rejected[topic]) == reasons
    # The last good values are still the ones in use, and the node keeps stepping.
    rig.advance(now + 2.0)
    assert rig.node.session.sim.inputs_at(rig.node.session.sim.time_s)[[0, 1, 4]] == pytest.approx(
        [0.001, 0.002, 0.5])
    steps_at_bad_inputs = 1000

    def reported():
        for d in diagnostics:
            for s in d.status:
                values = {kv.key: kv.value for kv in s.values}
                if (s.name.endswith('simulation')
                        and values.get('road_profile.rejected.out_of_range') == '2'
                        and int(values['steps_total']) > steps_at_bad_inputs + 500):
                    return values
        return None

    rig.set_clock(now + 3.0)
    assert rig.spin_until(lambda: reported() is not None, 15.0)
    values = reported()
    assert values['lateral_acceleration.rejected.non_finite'] == '1'
    assert values['road_profile.accepted'] == '1'


def test_imu_input_gives_the_same_states_as_accel_stamped(ros_context):
    """With input.lateral_acceleration_type imu, Imu.linear_acceleration.y is a_y."""
    states = []
    for imu in (False, True):
        rig = Harness(ros_context, imu=imu)
        try:
            t0 = rig.start()
            for k in range(1, 51):
                t = t0 + 0.02 * k
                rig.deliver(lambda: rig.lateral(t, ay_at(t)), 'lateral_acceleration')
                rig.advance(t)
            assert rig.node.session.accepted['lateral_acceleration'] == 50
            states.append(rig.node.session.sim.stepper.x.copy())
        finally:
            rig.close()
    assert np.abs(states[0]).max() > 1e-3
    np.testing.assert_array_equal(states[1], states[0])


def test_clock_stepped_at_the_publish_period_ticks_on_every_step(rig):
    """0.01 s /clock steps: each one is a tick, whatever the rounding of t0 + k * 0.01."""
    t0 = rig.start()
    for k in range(1, 60):
        t = t0 + 0.01 * k
        rig.set_clock(t)
        assert rig.spin_until(lambda: rig.node.session.sim.time_s >= t - 1e-6, 2.0), (
            k, t, rig.node.session.sim.time_s)


def test_publisher_of_another_type_is_counted_and_reported(rig):
    """A Float64 on lateral_acceleration never reaches the node: /diagnostics names it."""
    diagnostics = []
    rig.driver.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
    # A participant of its own: DDS refuses a second type for a topic within one participant.
    other = rclpy.Context()
    rclpy.init(context=other)
    try:
        node = rclpy.create_node('wrong_type', context=other)
        wrong = node.create_publisher(Float64, 'lateral_acceleration', qos_profile_sensor_data)
        t0 = rig.start()
        wrong.publish(Float64(data=1.0))
        rig.deliver(lambda: rig.lateral(rig.now, 0.5), 'lateral_acceleration')
        diagnostics.clear()   # only reports from after the delivery

        def reported():
            for d in diagnostics:
                for s in d.status:
                    values = {kv.key: kv.value for kv in s.values}
                    if s.name.endswith('simulation') and '/wrong_type publishes' in s.message:
                        return s, values
            return None

        for k in range(1, 40):
            rig.set_clock(t0 + 0.5 * k)
            if rig.spin_until(lambda: reported() is not None, 0.5):
                break
        assert reported() is not None, 'no diagnostics about the Float64 publisher'
    finally:
        rclpy.shutdown(context=other)
    status, values = reported()
    assert status.level == DiagnosticStatus.WARN
    assert values['lateral_acceleration.wrong_type_publishers'] == (
        '/wrong_type publishes std_msgs/msg/Float64')
    assert 'expected geometry_msgs/msg/AccelStamped' in status.message
    assert values['lateral_acceleration.publishers'] == '1'
    assert values['road_profile.wrong_type_publishers'] == ''
    assert values['lateral_acceleration.accepted'] == '1'


def test_invalid_parameter_at_run_time_is_refused_and_valid_one_rebuilds(rig):
    t0 = rig.start()
    node = rig.node
    result = node.set_parameters([Parameter('vehicle.spring_rate_n_per_m', value=-5.0)])[0]
    assert not result.successful and 'vehicle.spring_rate_n_per_m' in result.reason
    result = node.set_parameters([Parameter('vehicle.sprung_cg_above_base_m', value=0.9)])[0]
    assert not result.successful and 'sprung_cg_above_base_m (0.9)' in result.reason
    result = node.set_parameters([Parameter('integration.step_s', value=0.002)])[0]
    assert not result.successful   # read-only
    assert node.session.model.params.spring_rate_n_per_m == 480e3
    result = node.set_parameters([Parameter('vehicle.spring_rate_n_per_m', value=350e3)])[0]
    assert result.successful
    assert node.session.model.params.spring_rate_n_per_m == 350e3
    rig.deliver(lambda: rig.lateral(t0 + 0.01, 0.2 * G), 'lateral_acceleration')
    for k in range(1, 61):
        rig.advance(t0 + 0.5 * k)
    soft = RollPlaneModel(VehicleParameters(spring_rate_n_per_m=350e3))
    expected = soft.static_coordinates([0, 0, 0, 0, 0.2 * G])[1]
    assert node.outputs()['sprung_roll_rad'] == pytest.approx(expected, rel=1e-6)
    result = node.set_parameters([Parameter('model.dof', value=9)])[0]
    assert result.successful and node.session.model.n_coordinates == 9
    rig.advance(t0 + 31.0)
    assert node.outputs()['sprung_roll_rad'] == pytest.approx(expected, rel=1e-3)
    # The nonlinear model is the 5-DOF one: with model.dof 9 it is refused, with 5 it runs,
    # from its own static equilibrium under the inputs (which rolls 27 % further than the
    # thesis's linear model on these soft springs: the overturning moment and the preloads).
    result = node.set_parameters([Parameter('model.kind', value='nonlinear')])[0]
    assert not result.successful and 'model.dof' in result.reason
    results = node.set_parameters([Parameter('model.dof', value=5),
                                   Parameter('model.kind', value='nonlinear')])
    assert all(r.successful for r in results) and node.session.built.nonlinear
    rig.advance(t0 + 32.0)
    nonlinear = NonlinearRollPlaneModel(VehicleParameters(spring_rate_n_per_m=350e3))
    static = nonlinear.static_coordinates(np.array([0, 0, 0, 0, 0.2 * G]))[ROLL_S]
    assert node.outputs()['sprung_roll_rad'] == pytest.approx(static, rel=1e-9)
    assert static == pytest.approx(1.27 * expected, rel=0.01)


def test_declared_parameters_have_descriptors_and_ranges(rig):
    node = rig.node
    d = node.describe_parameter('vehicle.sprung_mass_kg')
    assert 'sprung mass' in d.description and d.type == ParameterType.PARAMETER_DOUBLE
    assert d.floating_point_range[0].from_value == 0.0
    assert node.describe_parameter('integration.step_s').read_only
    assert node.describe_parameter('model.dof').integer_range[0].step == 4


def test_reset_and_pause_services(rig):
    t0 = rig.start()
    rig.deliver(lambda: rig.lateral(t0 + 0.001, 0.3 * G), 'lateral_acceleration')
    rig.advance(t0 + 0.3)
    pause = rig.driver.create_client(SetBool, 'sim_node/pause')
    reset = rig.driver.create_client(Trigger, 'sim_node/reset')
    assert rig.spin_until(lambda: pause.service_is_ready() and reset.service_is_ready())

    def call(client, request):
        future = client.call_async(request)
        assert rig.spin_until(future.done)
        return future.result()

    statuses = []
    rig.driver.create_subscription(DiagnosticArray, '/diagnostics', lambda m: statuses.extend(
        s for s in m.status if s.name.endswith('simulation')), 10)
    assert call(pause, SetBool.Request(data=True)).success
    frozen = rig.node.session.sim.stepper.x.copy()
    rig.set_clock(t0 + 1.0)
    rig.spin_until(lambda: False, 0.3)
    np.testing.assert_array_equal(rig.node.session.sim.stepper.x, frozen)
    # /diagnostics says so, OK: a pause is no fault, nor are the inputs' ages while paused.
    for k in range(1, 4):
        rig.set_clock(t0 + 1.0 + 1.1 * k)   # the report's period is on the node clock
        if rig.spin_until(lambda: any('paused' in s.message for s in statuses), 1.0):
            break
    paused = [s for s in statuses if 'paused' in s.message]
    assert paused and paused[-1].level == DiagnosticStatus.OK, [s.message for s in statuses]
    assert call(pause, SetBool.Request(data=False)).success
    response = call(reset, Trigger.Request())
    assert response.success and 'static equilibrium' in response.message
    model = RollPlaneModel(VehicleParameters())
    # (stepped on from there to the clock, it stays at rest to round-off)
    np.testing.assert_allclose(rig.node.session.sim.stepper.x,
                               model.static_state([0, 0, 0, 0, 0.3 * G]), atol=1e-12)


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='prctl timer slack is Linux')
def test_the_stepping_thread_asks_for_a_1_us_timer_slack():
    """The slack is the calling thread's: set in a thread, read back there, not elsewhere."""
    prctl = ctypes.CDLL(None, use_errno=True).prctl
    pr_get_timerslack = 30
    before = prctl(pr_get_timerslack, 0, 0, 0, 0)
    seen = []

    def thread():
        seen.append(tighten_timer_slack(1000))
        seen.append(prctl(pr_get_timerslack, 0, 0, 0, 0))

    worker = threading.Thread(target=thread)
    worker.start()
    worker.join()
    assert seen == [True, 1000]
    assert prctl(pr_get_timerslack, 0, 0, 0, 0) == before


def test_node_time_is_the_ros_clock_in_real_time_and_under_sim_time(ros_context):
    """_now_s reads the system clock as rcl does without /clock, and /clock with use_sim_time."""
    node = SimNode(context=ros_context)
    try:
        before = node.get_clock().now().nanoseconds * 1e-9
        now = node._now_s()
        after = node.get_clock().now().nanoseconds * 1e-9
        assert before <= now <= after
    finally:
        node.destroy_node()
    rig = Harness(ros_context)
    try:
        rig.start(t0=123.0)
        assert rig.node._now_s() == pytest.approx(rig.now, abs=1e-9) and rig.now >= 123.0
    finally:
        rig.close()


def test_the_stepping_loop_ends_with_its_context():
    """Shutting the context down (nodes not destroyed first) stops the loop at once."""
    from rclpy.context import Context
    context = Context()
    rclpy.init(context=context)
    node = SimNode(context=context)
    time.sleep(0.2)
    assert node._loop.is_alive()
    started = time.monotonic()
    rclpy.shutdown(context=context)
    node._loop.join(timeout=2.0)
    assert not node._loop.is_alive()
    assert time.monotonic() - started < 1.0


def test_a_sample_that_changes_an_input_already_used_is_counted_late(rig):
    """
    Accepted (not stale, in order) but after the simulation passed the previous sample: `late`.

    A sample shapes the inputs from the previous sample's stamp on (the interpolation towards
    it), the first one from its own stamp: arriving later, it changes steps already taken.
    """
    t0 = rig.start()
    rig.advance(t0 + 1.0)
    now = rig.now
    rig.deliver(lambda: rig.road(now + 0.02, 0.001, 0.0), 'road_profile')       # ahead: on time
    rig.deliver(lambda: rig.lateral(now + 0.05, 0.5), 'lateral_acceleration')
    rig.deliver(lambda: rig.road(now + 0.1, 0.002, 0.0), 'road_profile')        # on time
    rig.advance(now + 0.15)
    # Stamped ahead of the simulation, but the steps since the previous sample (now + 0.1) held
    # that one instead of interpolating towards this one.
    rig.deliver(lambda: rig.road(now + 0.2, 0.003, 0.0), 'road_profile')
    assert dict(rig.node.session.late) == {'road_profile': 1}
    rig.deliver(lambda: rig.road(now + 0.3, 0.004, 0.0), 'road_profile')        # on time
    assert dict(rig.node.session.late) == {'road_profile': 1}
    assert rig.node.session.accepted['road_profile'] == 4 and not any(
        rig.node.session.rejected['road_profile'].values())


def test_a_full_input_queue_is_counted_and_reported(ros_context):
    """DDS drops the oldest of a full keep-last queue unseen: the node counts finding it full."""
    rig = Harness(ros_context, overrides=[('input.queue_depth', 5)])
    diagnostics = []
    rig.driver.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
    try:
        t0 = rig.start()
        rig.advance(t0 + 1.0)
        now = rig.now
        with rig.node._lock:   # the stepping thread takes nothing while the test holds its lock
            for k in range(50):
                rig.road(now + 0.001 * k, 0.001, 0.0)
            time.sleep(0.3)
        assert rig.spin_until(lambda: rig.node._inputs['road_profile'].queue_full == 1)
        # At most the one taken before the lock blocked and the five the queue held.
        assert rig.node.session.accepted['road_profile'] <= 1 + 5
        assert rig.node._inputs['lateral_acceleration'].queue_full == 0

        def reported():
            for d in diagnostics:
                for s in d.status:
                    values = {kv.key: kv.value for kv in s.values}
                    if s.name.endswith('simulation') and values['road_profile.queue_full'] == '1':
                        return s
            return None

        # The diagnostics come every simulated second; one published before the driver's
        # subscription was matched (a loaded host) is lost, so the clock goes on until one is
        # seen.
        t = now + 2.0
        for _ in range(30):
            rig.advance(t)
            if rig.spin_until(lambda: reported() is not None, 1.0):
                break
            t += 1.0
        status = reported()
        assert status is not None
        assert status.level == DiagnosticStatus.WARN
        assert 'road_profile: input queue found full (input.queue_depth 5)' in status.message
    finally:
        rig.close()


NONLINEAR = (('model.kind', 'nonlinear'),)


def test_the_linear_model_publishes_its_tyre_contacts_as_its_force_signs(ros_context):
    """tyre_contact is published whatever the model: the linear one's tyres pull."""
    h = Harness(ros_context)
    contact = []
    h.driver.create_subscription(JointState, 'tyre_contact', contact.append, 100)
    try:
        t0 = h.start()
        # 1.2 g, then none: the linear bus's inner tyre force goes below zero, then back.
        for k in range(1, 201):
            a_y = 1.2 * G if k <= 100 else 0.0
            h.deliver(lambda: h.lateral(t0 + 0.01 * k, a_y), 'lateral_acceleration')
            h.advance(t0 + 0.01 * k)
        counts = h.node.session.contact_counts()
        assert counts['lift_offs_left'] >= 1 and counts['landings_left'] >= 1, counts
        assert counts['lift_offs_right'] == 0 and counts['airborne_left_s'] > 0.1, counts
        assert h.spin_until(lambda: contact and contact[-1].header.stamp.sec == int(t0 + 2.0))
        last = dict(zip(contact[-1].name, contact[-1].position))
        assert last['left_in_contact'] == 1.0 and last['rolled_over'] == 0.0
        assert last['left_lift_offs'] == counts['lift_offs_left']
        assert any(dict(zip(m.name, m.position))['left_in_contact'] == 0.0 for m in contact)
    finally:
        h.close()


def test_nonlinear_node_lifts_a_wheel_and_matches_the_offline_runner(ros_context):
    """model.kind nonlinear: a pothole in a 0.3 g turn bounces the inner wheel; node == runner."""
    h = Harness(ros_context, overrides=NONLINEAR)
    contact = []
    h.driver.create_subscription(JointState, 'tyre_contact', contact.append, 100)
    try:
        t0 = h.start()
        samples = np.round(t0 + 0.01 * np.arange(1, 301), 9)
        t = samples - t0
        # A 50 mm deep pothole 0.1 s long under the left track, in a steady 0.3 g left turn.
        left = np.where((t > 0.5) & (t < 0.6), -0.05 * np.sin(np.pi * (t - 0.5) / 0.1), 0.0)
        lateral = np.full(len(samples), 0.3 * G)
        for time_s, road, a_y in zip(samples, left, lateral):
            h.deliver(lambda: h.lateral(time_s, a_y), 'lateral_acceleration')
            h.deliver(lambda: h.road(time_s, road, 0.0), 'road_profile')
            h.advance(time_s)
        session = h.node.session
        assert session.built.nonlinear and session.sim.overruns == 0
        counts = session.contact_counts()
        assert counts['lift_offs_left'] >= 1 and counts['landings_left'] >= 1
        assert counts['airborne_left_s'] > 0.05
        n = int(round((session.sim.time_s - t0) / DT))
        grid = t0 + DT * np.arange(n + 1)
        road = np.column_stack([left, np.zeros((len(left), 4))])
        u = inputs_on_grid(grid, samples, road, samples, lateral[:, None])
        runner = session.built.record_runner()
        x = runner.run(session.built.model.static_state(u[0]), u)
        scale = np.abs(x).max(axis=0) + 1e-12
        np.testing.assert_array_less(np.abs(session.sim.stepper.x - x[-1]) / scale, 1e-12)
        y = session.built.system.output(x, u, ['tyre_left', 'tyre_right'])
        assert y.min() == 0.0   # off the road: no force, and never a negative one
        assert h.spin_until(lambda: contact and contact[-1].position[2] == counts[
            'lift_offs_left'])
        names = list(contact[-1].name)
        assert names[:3] == ['left_in_contact', 'right_in_contact', 'left_lift_offs']
        assert names[-1] == 'rolled_over' and contact[-1].position[-1] == 0.0
    finally:
        h.close()


def test_a_nonlinear_rollover_is_terminal_until_reset(ros_context):
    diagnostics = []
    h = Harness(ros_context, overrides=NONLINEAR)
    h.driver.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
    try:
        t0 = h.start()
        # 1.2 g held: past the bus's tip-over (about 0.85 g, README), it goes over.
        h.deliver(lambda: h.lateral(t0 + 0.001, 1.2 * G), 'lateral_acceleration')
        for k in range(1, 41):
            h.advance(t0 + 0.1 * k)
        session = h.node.session
        y = h.node.outputs()
        assert y['rolled_over'] and y['tyre_left'] == 0.0
        frozen = session.sim.stepper.x.copy()
        assert abs(frozen[4]) > 0.3   # well past the static roll
        h.advance(t0 + 5.0)
        np.testing.assert_array_equal(session.sim.stepper.x, frozen)
        h.advance(t0 + 6.5)   # the clock stays here: no tick comes between the calls below
        assert h.spin_until(lambda: any(
            s.level == DiagnosticStatus.ERROR and 'rolled over' in s.message
            for d in diagnostics for s in d.status))
        reset = h.driver.create_client(Trigger, 'sim_node/reset')
        assert h.spin_until(reset.service_is_ready)

        def call_reset():
            future = reset.call_async(Trigger.Request())
            assert h.spin_until(future.done) and future.result().success
            return future.result().message
        # Still at 1.2 g there is no equilibrium to reset to: it starts from rest and says so.
        assert 'no static equilibrium' in call_reset()
        assert not h.node.outputs()['rolled_over']
        h.deliver(lambda: h.lateral(h.now, 0.0), 'lateral_acceleration')
        assert 'static equilibrium for the inputs' in call_reset()
        assert not h.node.outputs()['rolled_over']
        np.testing.assert_allclose(session.sim.stepper.x[:10],
                                   session.built.model.static_state()[:10], atol=1e-9)
    finally:
        h.close()


AIR_SPRING = (('model.kind', 'nonlinear'),
              ('vehicle.spring_table_compression_m', [-0.1, 0.0, 0.1]),
              ('vehicle.spring_table_force_n', [-40000, 0, 60000]))   # an integer array too


def test_force_tables_are_double_arrays_set_at_start_or_at_run_time(ros_context):
    """A table from the overrides runs the nonlinear model; a bad one is refused, named."""
    h = Harness(ros_context, overrides=AIR_SPRING)
    try:
        t0 = h.start()
        node = h.node
        d = node.describe_parameter('vehicle.damper_table_force_n')
        assert d.dynamic_typing and 'damper table' in d.description
        assert 'double array' in d.additional_constraints
        assert node.get_parameter('vehicle.damper_table_force_n').value == []
        params = node.session.model.params
        assert params.spring_table_compression_m == (-0.1, 0.0, 0.1)
        assert params.spring_table_force_n == (-40e3, 0.0, 60e3)
        assert node.session.built.nonlinear
        # One list alone is taken and held from the model until the other pairs it.
        result = node.set_parameters([Parameter('vehicle.damper_table_force_n',
                                                value=[-30e3, 0.0, 10e3])])[0]
        assert result.successful and node.session.model.params.damper_table_force_n == ()
        assert 'damper_table_velocity_m_per_s = [] and damper_table_force_n = [-30000.0, 0.0, ' \
            '10000.0]' in node.held_tables
        # The two lists of a table change together.
        result = node.set_parameters_atomically([
            Parameter('vehicle.damper_table_velocity_m_per_s', value=[-1.0, 0.0, 1.0]),
            Parameter('vehicle.damper_table_force_n', value=[-30e3, 0.0, 10e3])])
        assert result.successful, result.reason
        assert node.session.model.params.damper_table_force_n == (-30e3, 0.0, 10e3)
        assert (node.describe_parameter('vehicle.damper_table_force_n').type
                == ParameterType.PARAMETER_DOUBLE_ARRAY)
        result = node.set_parameters([Parameter('vehicle.spring_table_force_n', value='soft')])[0]
        assert not result.successful and "spring_table_force_n = 'soft'" in result.reason
        # Under a steady 0.2 g the vehicle settles where the offline model with the same tables
        # rests (to its lateral ringing on undamped tyres, 1e-5 after 30 s). The table, softer
        # in rebound than in bump, lets the inner spring extend further than the outer one
        # compresses: the body rides up, and rolls 1.4 % further than on the linear spring.
        h.deliver(lambda: h.lateral(t0 + 0.01, 0.2 * G), 'lateral_acceleration')
        for k in range(1, 61):
            h.advance(t0 + 0.5 * k)
        model = NonlinearRollPlaneModel(node.session.model.params)
        static = model.static_coordinates(np.array([0, 0, 0, 0, 0.2 * G]))[ROLL_S]
        assert node.outputs()['sprung_roll_rad'] == pytest.approx(static, rel=1e-4)
        linear_spring = NonlinearRollPlaneModel(VehicleParameters())
        assert static == pytest.approx(1.014 * linear_spring.static_coordinates(
            np.array([0, 0, 0, 0, 0.2 * G]))[ROLL_S], rel=1e-3)
    finally:
        h.close()


def test_robot_description_and_joint_states_put_the_urdf_where_the_odometry_is(ros_context):
    """A late subscriber gets the URDF; its kinematics at joint_states is the odometry, 1e-9."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String
    from urdf_kinematics import Kinematics, roll_of
    h = Harness(ros_context, overrides=NONLINEAR)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    got = {'joints': {}, 'sprung': {}, 'unsprung': {}, 'urdf': []}

    def stamp(msg):
        return msg.header.stamp.sec, msg.header.stamp.nanosec
    try:
        t0 = h.start()
        h.driver.create_subscription(JointState, 'joint_states',
                                     lambda m: got['joints'].update({stamp(m): m}), 100)
        for prefix in ('sprung', 'unsprung'):
            h.driver.create_subscription(
                Odometry, f'{prefix}/odometry',
                lambda m, prefix=prefix: got[prefix].update({stamp(m): m}), 100)
        # Subscribed after the node published it: transient local delivers it all the same.
        h.driver.create_subscription(String, 'robot_description',
                                     lambda m: got['urdf'].append(m.data), latched)
        assert h.spin_until(lambda: got['urdf'])
        kinematics = Kinematics(got['urdf'][0])
        h.deliver(lambda: h.lateral(t0 + 0.001, 0.7 * G), 'lateral_acceleration')
        for k in range(1, 61):
            h.advance(t0 + 0.05 * k)   # a tick each: each publishes once
        assert h.spin_until(lambda: len(set(got['joints']) & set(got['sprung'])
                                        & set(got['unsprung'])) >= 40)
        common = sorted(set(got['joints']) & set(got['sprung']) & set(got['unsprung']))
        largest = 0.0
        for key in common:
            joints = got['joints'][key]
            positions = dict(zip(joints.name, joints.position))
            for link, prefix in (('sprung_mass', 'sprung'), ('unsprung_mass', 'unsprung')):
                odometry = got[prefix][key]
                pose = kinematics.pose(link, positions)
                p = odometry.pose.pose
                np.testing.assert_allclose(pose[:3, 3], [p.position.x, p.position.y,
                                                         p.position.z], atol=1e-9)
                roll = 2 * np.arctan2(p.orientation.x, p.orientation.w)
                assert roll_of(pose) == pytest.approx(roll, abs=1e-9)
                assert odometry.child_frame_id == link
                largest = max(largest, abs(roll))
        assert largest > np.radians(5)   # a large roll
        # A rebuild republishes the URDF with the new geometry.
        assert h.node.set_parameters([Parameter('vehicle.half_tyre_track_m', value=0.95)])[
            0].successful
        assert h.spin_until(lambda: len(got['urdf']) == 2)
        wheel = Kinematics(got['urdf'][1]).parent_joint['wheel_left'].origin.xyz
        assert wheel == pytest.approx([0.0, 0.95, 0.0])
    finally:
        h.close()


def test_noise_free_imu_is_the_kinematics_of_the_published_odometry(ros_context):
    """
    The IMU at 200 Hz on a lever arm: every sample arrives, on the step grid.

    Where a sample shares its stamp with the odometry, its specific force and rate are the
    published odometry's and acceleration's kinematics at the mounting point, to 1e-9.
    """
    from geometry_msgs.msg import AccelStamped
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from scipy.spatial.transform import Rotation
    from sensor_msgs.msg import Imu
    from std_msgs.msg import String
    from urdf_kinematics import Kinematics
    mount = (1.2, -0.4, 0.8)
    h = Harness(ros_context, overrides=[*NONLINEAR, ('imu.rate_hz', 200.0),
                                        ('imu.mount_x_m', mount[0]), ('imu.mount_y_m', mount[1]),
                                        ('imu.mount_z_m', mount[2])])
    got = {'imu': {}, 'odometry': {}, 'acceleration': {}, 'urdf': []}

    def stamp(msg):
        return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
    try:
        t0 = h.start()
        for key, kind, topic in (('imu', Imu, 'imu'), ('odometry', Odometry, 'sprung/odometry'),
                                 ('acceleration', AccelStamped, 'sprung/acceleration')):
            h.driver.create_subscription(
                kind, topic, lambda m, key=key: got[key].update({stamp(m): m}), 1000)
        h.driver.create_subscription(
            String, 'robot_description', lambda m: got['urdf'].append(m.data),
            QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL))
        assert h.spin_until(lambda: got['urdf'] and all(
            h.node._pub[key].get_subscription_count() for key in ('imu', 'sprung_odom',
                                                                  'sprung_accel')))
        h.deliver(lambda: h.lateral(t0 + 0.001, 0.5 * G), 'lateral_acceleration')
        h.deliver(lambda: h.road(t0 + 0.3, 0.03, -0.02), 'road_profile')
        for k in range(1, 41):
            h.advance(t0 + 0.05 * k)
        end_ns = h.node.session.sim.time_ns
        assert h.spin_until(lambda: got['imu'] and max(got['imu']) == end_ns
                            and end_ns in got['odometry'] and end_ns in got['acceleration'])
        stamps = sorted(got['imu'])
        # Every sample from the first published on, 5 ms apart, on the node's step grid.
        assert len(stamps) >= 300 and np.all(np.diff(stamps) == 5_000_000)
        common = sorted(set(stamps) & set(got['odometry']) & set(got['acceleration']))
        assert len(common) >= 30
        gravity = VehicleParameters().gravity_m_per_s2
        lever = np.array(mount)
        largest = 0.0
        for key in common:
            imu, odometry, acc = got['imu'][key], got['odometry'][key], got['acceleration'][key]
            q = odometry.pose.pose.orientation
            body = Rotation.from_quat([q.x, q.y, q.z, q.w])
            rate = odometry.twist.twist.angular.x   # body axes; about x = the road's x
            alpha = acc.accel.angular.x
            r = body.apply(lever)   # the lever in road axes
            omega = np.array([rate, 0.0, 0.0])
            point = (np.array([acc.accel.linear.x, acc.accel.linear.y, acc.accel.linear.z])
                     + np.cross([alpha, 0.0, 0.0], r) + np.cross(omega, np.cross(omega, r)))
            expected = body.inv().apply(point + [0.0, 0.0, gravity])
            a = imu.linear_acceleration
            np.testing.assert_allclose([a.x, a.y, a.z], expected, atol=1e-9)
            w = imu.angular_velocity
            np.testing.assert_allclose([w.x, w.y, w.z], [rate, 0.0, 0.0], atol=1e-9)
            largest = max(largest, abs(rate))
        assert largest > 0.05   # rolling, not at rest
        sample = got['imu'][common[0]]
        assert sample.header.frame_id == 'imu_link'
        assert sample.orientation_covariance[0] == -1.0   # no orientation estimate (REP 145)
        # The URDF places imu_link on the sprung mass at the mounting point.
        kinematics = Kinematics(got['urdf'][-1])
        assert kinematics.parent_joint['imu_link'].parent == 'sprung_mass'
        assert kinematics.parent_joint['imu_link'].origin.xyz == pytest.approx(list(mount))
    finally:
        h.close()


ACTUATED = (('actuator.anti_roll_enabled', True), ('actuator.anti_roll_time_constant_s', 0.01),
            ('actuator.anti_roll_moment_limit_n_m', 20000.0),
            ('actuator.panhard_rod_mode', 'length'))


def test_actuator_commands_are_applied_published_refused_and_timed_out(ros_context):
    """
    Apply, publish, refuse and time out the actuators' commands.

    Commands go through the lag into the model and onto `actuators`; bad ones are counted by
    reason on /diagnostics; without commands the actuators go to zero, counted and reported.
    """
    h = Harness(ros_context, overrides=ACTUATED)
    applied, diagnostics = [], []
    try:
        t0 = h.start()
        h.driver.create_subscription(JointState, 'actuators', applied.append, 100)
        h.driver.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
        assert h.spin_until(lambda: h.node._pub['actuators'].get_subscription_count() > 0)
        for k in range(1, 21):
            t = t0 + 0.01 * k
            h.deliver(lambda: h.command(t - 0.01, 'anti_roll', effort=15000.0),
                      'anti_roll_command')
            h.deliver(lambda: h.command(t - 0.01, 'panhard_rod', position=0.01),
                      'panhard_rod_command')
            h.advance(t)
        y = h.node.outputs()
        assert y['anti_roll_moment_n_m'] == pytest.approx(15000.0, rel=1e-6)   # 20 lags
        assert y['panhard_rod_extension_m'] == pytest.approx(0.01, rel=1e-3)
        assert y['sprung_roll_rad'] > 0.0   # + about x on the body
        assert h.spin_until(lambda: applied and applied[-1].effort[1] == y['anti_roll_moment_n_m'])
        last = applied[-1]
        assert list(last.name) == ['panhard_rod', 'anti_roll']
        assert last.position[0] == y['panhard_rod_extension_m'] and last.effort[0] == 0.0
        # Refused: NaN, beyond the limit, another name; the last good command stays in effect.
        now = h.now
        h.deliver(lambda: h.command(now, 'anti_roll', effort=float('nan')), 'anti_roll_command')
        h.deliver(lambda: h.command(now, 'anti_roll', effort=25000.0), 'anti_roll_command')
        h.deliver(lambda: h.command(now, 'anti_roll', effort=1.0, name='bar'),
                  'anti_roll_command')
        rejected = h.node.session.rejected['anti_roll_command']
        assert dict(rejected) == {'non_finite': 1, 'out_of_range': 1, 'malformed': 1}
        # No command for longer than the time-out: zero, counted once, WARN on /diagnostics.
        for k in range(1, 31):
            h.advance(now + 0.01 * k)
        y = h.node.outputs()
        assert abs(y['anti_roll_moment_n_m']) < 1e-3   # the lag's decay to zero
        assert h.node.session.sim.actuation.timeouts == {'panhard_rod': 1, 'anti_roll': 1}
        h.node._publish_diagnostics()

        def reported():
            for arr in diagnostics:
                for status in arr.status:
                    values = {kv.key: kv.value for kv in status.values}
                    if (values.get('actuator.anti_roll.timeouts') == '1'
                            and values.get('anti_roll_command.rejected.out_of_range') == '1'):
                        return status
            return None
        assert h.spin_until(lambda: reported() is not None)
        status = reported()
        assert status.level == DiagnosticStatus.WARN
        assert 'actuator anti_roll: no command in effect' in status.message
    finally:
        h.close()
