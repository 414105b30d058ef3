"""engine.session: acceptance and its counters, ticks on a clock, late samples, outputs."""

import dataclasses

import numpy as np
from panhard_ros.engine.acceptance import InputLimits
from panhard_ros.engine.session import build_model, SimulationSession
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters
from panhard_ros.ros.message_batches import offer_message
import pytest
from session_driving import accel, road

STEP_S = 0.001


@pytest.fixture(scope='module')
def built():
    return build_model(VehicleParameters(), ModelOptions(), STEP_S, 'foh', 2 * 9.80665)


def test_ticks_start_at_rest_and_step_to_the_clock(built):
    session = SimulationSession(built, InputLimits())
    session.tick(10.0)
    assert session.started and session.start_time_s == 10.0
    np.testing.assert_array_equal(session.sim.stepper.x, built.model.static_state())
    session.tick(10.1)
    assert session.sim.steps_total == 100 and session.sim.time_ns == 10_100_000_000
    # More than max_substeps (200) due: 200 taken, the rest skipped, the clock kept.
    session.tick(10.5)
    assert (session.sim.steps_total, session.sim.steps_skipped, session.sim.overruns) == (
        300, 200, 1)
    assert session.sim.time_ns == 10_500_000_000


def test_acceptance_counts_by_reason_and_late_samples(built):
    session = SimulationSession(built, InputLimits())
    session.tick(10.0)
    assert offer_message(session, 'road_profile', road(10.02, 0.01), None, 10.0) is None
    rejected = offer_message(session, 'road_profile', road(10.01, 0.01), None, 10.0)
    assert rejected.reason == 'out_of_order'
    assert offer_message(session, 'lateral_acceleration', accel(9.0, 1.0),
                         'geometry_msgs/msg/AccelStamped', 10.0).reason == 'stale'
    assert offer_message(session, 'road_profile', road(10.1, 0.02), None, 10.0) is None
    session.tick(10.15)   # past the sample at 10.1 before the next one is known
    assert offer_message(session, 'road_profile', road(10.2, 0.0), None, 10.15) is None
    assert dict(session.late) == {'road_profile': 1}
    assert session.accepted['road_profile'] == 3
    assert dict(session.rejected['road_profile']) == {'out_of_order': 1}
    assert dict(session.rejected['lateral_acceleration']) == {'stale': 1}


def test_outputs_carry_the_load_transfer_and_the_roll_centre(built):
    session = SimulationSession(built, InputLimits())
    offer_message(session, 'lateral_acceleration', accel(10.0, 3.0),
                  'geometry_msgs/msg/AccelStamped', 10.0)
    session.tick(10.0)
    session.tick(25.0)   # settled under a steady 3 m/s^2 to the left: load to the right
    y = session.outputs()
    assert 0.0 < y['load_transfer_ratio'] < 1.0 and not y['tyre_lift_off']
    assert y['sprung_roll_rad'] > 0.0
    assert 0.0 < y['roll_centre_z_m'] < 1.5 and not y['roll_centre_table_clipped']
    session.reset()
    np.testing.assert_allclose(session.sim.stepper.x,
                               built.model.static_state(session.sim.inputs_at(25.0)))


def test_a_model_that_cannot_be_built_is_refused():
    with pytest.raises(Exception) as info:
        build_model(VehicleParameters(spring_rate_n_per_m=1e12), ModelOptions(), STEP_S, 'foh',
                    2 * 9.80665)
    assert 'equilibrium' in str(info.value)


def test_a_session_that_only_checks_keeps_one_sample_a_track_and_checks_the_same(built):
    # The replay as stamped checks every sample through a session that never steps: it keeps
    # the latest alone (memory flat in the recording's length), and the order rule still holds.
    session = SimulationSession(built, InputLimits())
    for k in range(1000):
        t = 10.0 + 0.001 * k
        assert offer_message(session, 'road_profile', road(t, 0.01), None, t) is None
        session.keep_latest_only()
    track = session.sim.road
    assert track.last_time == pytest.approx(10.999) and len(track._times) == 1
    late = offer_message(session, 'road_profile', road(10.9, 0.0), None, 11.0)
    assert late.reason == 'out_of_order'
    assert offer_message(session, 'road_profile', road(11.0, 0.0), None, 11.0) is None


def test_the_look_ahead_extrapolates_the_lateral_acceleration_as_it_comes(built):
    session = SimulationSession(built, InputLimits())
    assert session.preview(2.0, 40, True) is None   # not started
    session.tick(10.0)
    for k in range(1, 301):   # a_y from rest at 2 m/s^2 a second, 100 Hz samples
        t = 10.0 + 0.01 * k
        assert offer_message(session, 'lateral_acceleration', accel(t, 2.0 * (t - 10.0)),
                             'geometry_msgs/msg/AccelStamped', t) is None
        session.tick(t)
    extrapolated = session.preview(2.0, 400, True)
    # The bus's linear model lifts its left wheel 4.713 s into this ramp (the library's
    # RolloverPreview from rest, test_rollover_preview): 1.713 s ahead of 13.0 s.
    assert extrapolated.first_wheel == 'tyre_left'
    assert extrapolated.time_to_lift_s == pytest.approx(1.713, abs=2e-3)
    held = session.preview(2.0, 400, False)
    assert held.time_to_lift_s == np.inf and 0 < held.predicted_ltr[0] < 1


def test_the_look_ahead_follows_a_rebuilt_model():
    soft = build_model(VehicleParameters(), ModelOptions(), STEP_S, 'foh', 2 * 9.80665)
    session = SimulationSession(soft, InputLimits())
    session.tick(10.0)
    assert offer_message(session, 'lateral_acceleration', accel(10.01, 3.0),
                         'geometry_msgs/msg/AccelStamped', 10.0) is None
    session.tick(10.5)
    session.preview(2.0, 40, True)
    stiff = build_model(dataclasses.replace(VehicleParameters(), spring_rate_n_per_m=6e5),
                        ModelOptions(), STEP_S, 'foh', 2 * 9.80665)
    session.install(stiff, keep_state=True)
    session.tick(10.6)
    now = session.preview(2.0, 40, True).tyre_force_n[0]   # its first point: the state now
    y = session.outputs()
    np.testing.assert_allclose(now, [y['tyre_left'], y['tyre_right']], rtol=1e-12)
