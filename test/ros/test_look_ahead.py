"""sim_node's look-ahead rollover warning on real rclpy: published, warned on, switched off."""

import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from harness import Harness
import numpy as np
from panhard_ros.analysis.rollover_preview import RolloverPreview
from panhard_ros.physics.parameters import VehicleParameters
from panhard_ros.physics.roll_plane import RollPlaneModel
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

pytestmark = pytest.mark.ros
RAMP_M_PER_S3 = 2.0   # a_y rising from rest: 2 m/s^2 a second


def ramp_lift_s():
    """When the linear bus lifts its left wheel under the ramp from rest (the library's)."""
    model = RollPlaneModel(VehicleParameters())
    u, du = np.zeros(10), np.zeros(10)
    du[4] = RAMP_M_PER_S3
    return RolloverPreview(model.system, 6.0, 6000)(model.static_state(u), u, du).time_to_lift_s


def test_a_ramp_predicts_the_lift_that_then_happens_and_warns_before_it(ros_context):
    rig = Harness(ros_context)
    try:
        published, diagnostics = [], []
        rig.driver.create_subscription(JointState, 'load_transfer', published.append, 1000)
        rig.driver.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 100)
        t0 = rig.start()
        lift_s = ramp_lift_s()
        for k in range(1, 501):
            t = t0 + 0.01 * k
            rig.deliver(lambda: rig.lateral(t, RAMP_M_PER_S3 * (t - t0)), 'lateral_acceleration')
            rig.advance(t)
        assert rig.spin_until(lambda: len(published) >= 490)
        rows = []
        for msg in published:
            values = dict(zip(msg.name, msg.position))
            stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9 - t0
            rows.append((stamp, values['time_to_lift_s'], values['tyre_lift_off'],
                         values['predicted_load_transfer_ratio']))
        rows = np.array(rows)
        ahead = rows[(rows[:, 1] > 0) & np.isfinite(rows[:, 1])]
        # Within the 2 s horizon from 2.7 s on, each tick predicts the same lift: the ramp is
        # linear in time, and so is the look-ahead's extrapolation (50 ms points).
        assert ahead[0, 0] == pytest.approx(lift_s - 2.0, abs=0.02)
        np.testing.assert_allclose(ahead[:, 0] + ahead[:, 1], lift_s, atol=2e-3)
        assert np.all(rows[rows[:, 0] < ahead[0, 0] - 0.015, 1] == math.inf)
        assert np.all(ahead[:, 3] == 1.0)
        # The linear tyre then pulls at the predicted time (the first tick after it).
        first_off = rows[rows[:, 2] == 1.0, 0][0]
        assert lift_s <= first_off < lift_s + 0.0101

        rig.set_clock(t0 + 5.0 + 1.0)   # a /diagnostics period on
        assert rig.spin_until(lambda: any(s.name.endswith('rollover') for d in diagnostics
                                          for s in d.status), 15.0)
        warned = [s for d in diagnostics for s in d.status if s.name.endswith('rollover')
                  and 'wheel lift predicted' in s.message]
        assert warned, [s.message for d in diagnostics for s in d.status]
        status = warned[-1]
        values = {kv.key: kv.value for kv in status.values}
        assert status.level == DiagnosticStatus.WARN
        assert values['first_wheel_to_lift'] == 'tyre_left'
        assert values['time_to_lift_warning_s'] == '1'
    finally:
        rig.close()


def test_the_look_ahead_can_be_switched_off_and_held(ros_context):
    rig = Harness(ros_context, overrides=[('rollover.preview_horizon_s', 0.0)])
    try:
        published = []
        rig.driver.create_subscription(JointState, 'load_transfer', published.append, 100)
        t0 = rig.start()
        rig.deliver(lambda: rig.lateral(t0 + 0.01, 3.0), 'lateral_acceleration')
        rig.advance(t0 + 0.1)
        assert rig.spin_until(lambda: published)
        values = dict(zip(published[-1].name, published[-1].position))
        assert math.isnan(values['time_to_lift_s'])
        assert math.isnan(values['predicted_load_transfer_ratio'])
        # On, inputs held: a steady 3 m/s^2 turn predicts no lift, the overshoot's peak LTR.
        node = rig.node
        assert node.set_parameters([Parameter('rollover.preview_horizon_s', value=1.5),
                                    Parameter('rollover.preview_inputs', value='held')])
        published.clear()
        rig.advance(t0 + 0.2)
        assert rig.spin_until(lambda: published)
        values = dict(zip(published[-1].name, published[-1].position))
        assert values['time_to_lift_s'] == math.inf
        assert 0 < values['predicted_load_transfer_ratio'] < 1
        refused = node.set_parameters([Parameter('rollover.preview_inputs', value='guess')])[0]
        assert not refused.successful and 'rollover.preview_inputs' in refused.reason
    finally:
        rig.close()


def test_without_a_load_transfer_subscriber_it_still_warns_on_diagnostics(ros_context):
    """Nothing takes `load_transfer`: the look-ahead runs once a diagnostics period, and warns."""
    rig = Harness(ros_context, overrides=[('diagnostics_period_s', 0.5)])
    try:
        diagnostics = []
        rig.driver.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 100)
        t0 = rig.start()
        lift_s = ramp_lift_s()
        calls = []
        session = rig.node.session
        preview = session.preview
        session.preview = lambda *args: calls.append(args[-1]) or preview(*args)
        for k in range(1, 421):
            t = t0 + 0.01 * k
            rig.deliver(lambda: rig.lateral(t, RAMP_M_PER_S3 * (t - t0)), 'lateral_acceleration')
            rig.advance(t)
        assert calls and set(calls) == {0.5}   # the diagnostics period, not every tick
        rig.set_clock(t0 + 4.2 + 0.6)
        assert rig.spin_until(lambda: any('wheel lift predicted' in s.message
                                          for d in diagnostics for s in d.status), 15.0)
        warned = [s for d in diagnostics for s in d.status if 'wheel lift predicted' in s.message]
        values = {kv.key: kv.value for kv in warned[-1].values}
        # Counted down from its last run: the lift it predicts is still the ramp's.
        assert float(values['time_to_lift_s']) < lift_s - 3.2 + 1e-9
    finally:
        rig.close()
