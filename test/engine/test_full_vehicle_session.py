"""engine.session with a full vehicle: its road under every wheel or the front, its outputs."""

from types import SimpleNamespace

import numpy as np
from panhard_ros.engine.acceptance import InputLimits
from panhard_ros.engine.clocked import track_on_grid
from panhard_ros.engine.imu import ImuSettings, StrapdownImu
from panhard_ros.engine.session import build_model, SimulationSession
from panhard_ros.physics.full_vehicle_parameters import load_full_vehicle
from panhard_ros.physics.parameters import ModelOptions
from panhard_ros.physics.stepping import ModalFilter, TeeStepper
from panhard_ros.resources import config_path
from panhard_ros.ros.message_batches import offer_message
import pytest

STEP_S = 0.001
ACCEL = 'geometry_msgs/msg/AccelStamped'


def stamp(t):
    sec = int(t)
    return SimpleNamespace(sec=sec, nanosec=int(round((t - sec) * 1e9)))


def joint_state(t, names, position, velocity=()):
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp(t)), name=list(names),
                           position=list(position), velocity=list(velocity))


def accel(t, x=0.0, y=0.0):
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp(t)),
                           accel=SimpleNamespace(linear=SimpleNamespace(x=x, y=y)))


@pytest.fixture(scope='module')
def truck():
    vehicle = load_full_vehicle(config_path('three_axle_truck_load_b.yaml'))[0]
    return vehicle, build_model(vehicle, ModelOptions(), STEP_S, 'foh', 0.0)


def drive(session, wheels, seconds, t0=100.0, heights=None):
    """Offer 100 Hz road and accelerations and tick at each sample; return the samples."""
    times = t0 + 0.01 * np.arange(int(round(seconds / 0.01)) + 1)
    phase = np.linspace(0.0, 2.0, len(wheels))
    rows = 0.01 * np.sin(6.0 * (times[:, None] - t0) + phase) if heights is None else heights
    rates = 0.06 * np.cos(6.0 * (times[:, None] - t0) + phase)
    for t, row, rate in zip(times, rows, rates):
        message = joint_state(t, wheels, row, rate)
        assert offer_message(session, 'road_profile', message, None, t) is None
        assert offer_message(session, 'lateral_acceleration', accel(t, y=1.0), ACCEL, t) is None
        assert offer_message(session, 'longitudinal_acceleration', accel(t, x=-2.0), ACCEL,
                             t) is None
        session.tick(t)
    return times, rows


def test_a_full_vehicle_session_steps_the_road_under_every_wheel(truck):
    vehicle, built = truck
    session = SimulationSession(built, InputLimits())
    assert session.topics == ('road_profile', 'lateral_acceleration',
                              'longitudinal_acceleration')
    assert session.road_wheels == vehicle.wheel_names
    times, rows = drive(session, vehicle.wheel_names, 2.0)
    assert session.accepted['road_profile'] == len(times)
    # The same states as the exact discretisation over the tracks' interpolant (the rates
    # given, interpolated too), from rest under the first sample's inputs.
    grid = times[0] + STEP_S * np.arange(int(round((times[-1] - times[0]) / STEP_S)) + 1)
    phase = np.linspace(0.0, 2.0, len(vehicle.wheel_names))
    rates = 0.06 * np.cos(6.0 * (times[:, None] - times[0]) + phase)
    value, _ = track_on_grid(grid, times, np.hstack([rows, rates]))
    u = np.column_stack([value, np.full(len(grid), 1.0), np.full(len(grid), -2.0)])
    x = ModalFilter(built.discrete).run(built.model.static_state(u[0]), u)
    k = int(round((session.sim.time_ns - session.start_time_s * 1e9) / 1e6))
    assert k >= len(grid) - 2   # the last tick's steps: as many as fit before its reading
    assert np.abs(session.sim.stepper.x - x[k]).max() <= 1e-9 * np.abs(x).max()
    y = session.outputs()
    for axle in vehicle.axle_names:
        assert -1.0 <= y[f'{axle}_load_transfer_ratio'] <= 1.0
    assert y['front_left_in_contact'] == 1.0 and y['tyre_lift_off'] is False
    left = sum(y[f'{a}_tyre_left'] for a in vehicle.axle_names)
    right = sum(y[f'{a}_tyre_right'] for a in vehicle.axle_names)
    assert y['load_transfer_ratio'] == pytest.approx((right - left) / (right + left))


def test_a_road_sample_of_other_wheels_is_malformed_and_counted(truck):
    vehicle, built = truck
    session = SimulationSession(built, InputLimits())
    session.tick(10.0)
    fault = offer_message(session, 'road_profile', joint_state(10.0, ['left', 'right'],
                                                               [0.0, 0.0]), None, 10.0)
    assert fault.reason == 'malformed'
    assert '"front_left", "front_right", "rear1_left"' in fault.detail
    assert session.rejected['road_profile']['malformed'] == 1
    bad = offer_message(session, 'longitudinal_acceleration', accel(10.0, x=50.0), ACCEL, 10.0)
    assert bad.reason == 'out_of_range'
    assert 'longitudinal_acceleration.accel.linear.x = 50.0' in bad.detail
    assert 'input.max_longitudinal_acceleration_m_per_s2' in bad.detail


def test_the_front_road_reaches_the_axles_behind_at_the_speed(truck):
    vehicle, built = truck
    speed = 12.0
    session = SimulationSession(built, InputLimits(), road_speed_m_per_s=speed,
                                stepper_class=TeeStepper)
    assert session.road_wheels == ('left', 'right')
    heights = np.zeros((151, 2))
    heights[50:53, 0] = -0.02   # a dip under the left track at 100.5 s
    drive(session, ('left', 'right'), 1.5, heights=heights)
    rows = np.vstack([e[1] for e in session.sim.stepper.events if e[0] == 'rows'])
    names = built.model.input_names
    first = {axle: int(np.flatnonzero(rows[:, names.index(f'road_{axle}_left_m')])[0])
             for axle in vehicle.axle_names}
    for axle, delay in zip(vehicle.axle_names, vehicle.axle_delays_s(speed)):
        assert first[axle] - first['front'] == pytest.approx(delay / STEP_S, abs=1.0), axle
        assert rows[:, names.index(f'road_{axle}_left_m')].min() == pytest.approx(-0.02)
        assert not rows[:, names.index(f'road_{axle}_right_m')].any()


def test_the_imu_reads_the_full_vehicles_body(truck):
    vehicle, built = truck
    session = SimulationSession(built, InputLimits())
    session.set_imu(StrapdownImu(ImuSettings.from_parameters({})))
    drive(session, vehicle.wheel_names, 0.5)
    samples = session.take_imu_samples()
    assert len(samples) == 51   # 100 Hz from the first tick on
    _, rate, force = samples[0]
    # At rest in a braking turn (a_y = 1, a_x = -2 m/s^2): the specific force is gravity's
    # reaction, the turn's and the braking's, in the body's axes (pitched and rolled).
    assert np.linalg.norm(force) == pytest.approx(
        np.linalg.norm([-2.0, 1.0, vehicle.gravity_m_per_s2]), rel=1e-9)
    assert not np.any(np.abs(rate) > 1e-12)
    # Then the road moves the body: the gyroscopes read its pitch rate (about y) too.
    assert np.abs(np.array([s[1][1] for s in samples])).max() > 1e-4


def test_the_session_from_node_parameters_is_the_files(truck):
    import yaml
    from panhard_ros.engine.session import session_from_parameters
    from panhard_ros.physics.full_vehicle_parameters import flat_parameters, ros_parameters
    vehicle, built = truck
    text = config_path('three_axle_truck_load_b.yaml').read_text()
    values = flat_parameters(ros_parameters(yaml.safe_load(text)))
    assert values['axle.rear2.x_m'] == -3.091 and values['vehicle.axles'][0] == 'front'
    session = session_from_parameters({**values, 'imu.rate_hz': 0.0})
    assert session.model.vehicle == vehicle
    assert session.road_wheels == vehicle.wheel_names
    front = session_from_parameters({**values, 'imu.rate_hz': 0.0,
                                     'input.road_speed_m_per_s': 16.7})
    assert front.road_wheels == ('left', 'right') and front.road_speed_m_per_s == 16.7
    direct = SimulationSession(built, InputLimits())
    for each in (session, direct):
        drive(each, each.road_wheels, 0.3)
    assert np.array_equal(session.sim.stepper.x, direct.sim.stepper.x)


def test_the_front_tracks_take_a_speed_topic_refusing_a_negative_speed(truck):
    vehicle, built = truck
    session = SimulationSession(built, InputLimits(), time_s=100.0, road_speed_m_per_s=16.7)
    assert session.topics == ('road_profile', 'lateral_acceleration',
                              'longitudinal_acceleration', 'road_speed')
    assert 'road_speed' not in SimulationSession(built, InputLimits()).topics
    session.tick(100.0)

    def speed(t, v):
        return SimpleNamespace(header=SimpleNamespace(stamp=stamp(t)),
                               twist=SimpleNamespace(linear=SimpleNamespace(x=v)))
    kind = 'geometry_msgs/msg/TwistStamped'
    assert offer_message(session, 'road_speed', speed(100.01, 12.0), kind, 100.01) is None
    refused = offer_message(session, 'road_speed', speed(100.02, -1.0), kind, 100.02)
    assert refused.reason == 'out_of_range' and 'road_speed.twist.linear.x = -1.0' in str(
        refused) and 'below 0' in str(refused)
    too_fast = offer_message(session, 'road_speed', speed(100.03, 70.0), kind, 100.03)
    assert too_fast.reason == 'out_of_range' and 'input.max_road_speed_m_per_s' in str(too_fast)
    assert session.accepted['road_speed'] == 1 and session.sim.speed.last_time == 100.01


@pytest.fixture(scope='module')
def nonlinear_truck():
    vehicle = load_full_vehicle(config_path('three_axle_truck_load_b.yaml'))[0]
    return vehicle, build_model(vehicle, ModelOptions(kind='nonlinear'), STEP_S, 'foh', 0.0)


def test_a_nonlinear_full_vehicle_session_steps_the_nonlinear_model(nonlinear_truck):
    vehicle, built = nonlinear_truck
    assert built.nonlinear and built.full_vehicle and built.options.kind == 'nonlinear'
    session = SimulationSession(built, InputLimits())
    times, rows = drive(session, vehicle.wheel_names, 2.0)
    grid = times[0] + STEP_S * np.arange(int(round((times[-1] - times[0]) / STEP_S)) + 1)
    phase = np.linspace(0.0, 2.0, len(vehicle.wheel_names))
    rates = 0.06 * np.cos(6.0 * (times[:, None] - times[0]) + phase)
    value, _ = track_on_grid(grid, times, np.hstack([rows, rates]))
    u = np.column_stack([value, np.full(len(grid), 1.0), np.full(len(grid), -2.0)])
    x = built.record_runner().run(built.model.static_state(u[0]), u)
    k = int(round((session.sim.time_ns - session.start_time_s * 1e9) / 1e6))
    assert np.abs(session.sim.stepper.x - x[k]).max() <= 1e-9 * np.abs(x).max()
    y = session.outputs()
    assert y['front_left_in_contact'] == 1.0 and y['tyre_lift_off'] is False
    assert y['rolled_over'] is False
    assert session.contact_counts()['lift_offs_front_left'] == 0


def test_a_slow_ramp_lifts_each_axle_at_its_static_figure_then_rolls_the_truck_over(
        nonlinear_truck):
    """Issue 25 item 4: within 1 % of analysis.full_vehicle_rollover's; a rollover is terminal."""
    from panhard_ros.analysis.full_vehicle_rollover import rollover
    vehicle, built = nonlinear_truck
    static = rollover(built.model)
    session = SimulationSession(built, InputLimits(max_lateral_acceleration_m_per_s2=20.0))
    ramp = 0.1   # m/s^2 per s
    lifted, t0 = {}, 100.0
    level = [0.0] * len(vehicle.wheel_names)
    for t in t0 + 0.01 * np.arange(int(round(1.1 * static.tip_over_m_per_s2 / ramp / 0.01))):
        offer_message(session, 'road_profile', joint_state(t, vehicle.wheel_names, level),
                      None, t)
        offer_message(session, 'lateral_acceleration', accel(t, y=ramp * (t - t0)), ACCEL, t)
        offer_message(session, 'longitudinal_acceleration', accel(t), ACCEL, t)
        session.tick(t)
        y = session.outputs()
        for wheel in vehicle.wheel_names:
            if not y[f'{wheel}_in_contact'] and wheel not in lifted:
                lifted[wheel] = ramp * (t - t0)
        if y['rolled_over']:
            break
    for lift in static.lifts:
        assert lifted[lift.wheel] == pytest.approx(lift.value, rel=0.01), lift.wheel
    assert y['rolled_over'] is True
    assert all(not lifted.get(w) for w in vehicle.wheel_names if w.endswith('_right'))
    # Terminal: the state stays where it went over, whatever the inputs do.
    x = session.sim.stepper.x.copy()
    for t in t + 0.01 * np.arange(1, 50):
        offer_message(session, 'lateral_acceleration', accel(t, y=0.0), ACCEL, t)
        session.tick(t)
    assert np.array_equal(session.sim.stepper.x, x)


def test_the_nonlinear_look_ahead_runs_every_period_and_counts_down_between(nonlinear_truck):
    """Issue 25 item 5: a ramp from rest; the lift it predicts is the one that comes."""
    vehicle, built = nonlinear_truck
    session = SimulationSession(built, InputLimits(max_lateral_acceleration_m_per_s2=20.0))
    ramp, t0 = 1.0, 100.0
    level = [0.0] * len(vehicle.wheel_names)
    predicted, lifted = [], None
    for t in t0 + 0.01 * np.arange(1, 600):
        offer_message(session, 'road_profile', joint_state(t, vehicle.wheel_names, level),
                      None, t)
        offer_message(session, 'lateral_acceleration', accel(t, y=ramp * (t - t0)), ACCEL, t)
        offer_message(session, 'longitudinal_acceleration', accel(t), ACCEL, t)
        session.tick(t)
        p = session.preview(2.0, 40, True, 0.1)
        predicted.append((session.sim.time_s, p.time_to_lift_s, p.first_wheel))
        y = session.outputs()
        if lifted is None and not all(y[f'{w}_in_contact'] for w in vehicle.wheel_names):
            lifted = session.sim.time_s
    assert lifted is not None
    ahead = [(now, now + ttl, wheel) for now, ttl, wheel in predicted
             if np.isfinite(ttl) and now < lifted - 0.05]
    assert ahead and ahead[0][0] < lifted - 1.5   # seen coming within its 2 s horizon
    # The ramp is linear in time, as the extrapolation: every prediction puts the lift at the
    # time it came, within the look-ahead's 10 ms step and the session's 10 ms ticks.
    assert max(abs(at - lifted) for _, at, _ in ahead) < 0.015
    assert {wheel for _, _, wheel in ahead} <= {'rear1_tyre_left', 'rear2_tyre_left'}
    # Between its runs (every 0.1 s) the last prediction counts down: the same lift time.
    runs = sorted({round(at, 9) for _, at, _ in ahead})
    assert len(runs) < len(ahead) / 5


def test_a_nonlinear_truck_rebuilt_at_run_time_keeps_its_state_and_events(nonlinear_truck):
    """A parameter change installs the new model where the state is: the events run on."""
    from dataclasses import replace
    vehicle, built = nonlinear_truck
    session = SimulationSession(built, InputLimits())
    drive(session, vehicle.wheel_names, 1.0)
    x = session.sim.stepper.x.copy()
    counters = session.sim.stepper.counters.copy()
    stiffer = replace(vehicle, axles=tuple(
        replace(a, spring_rate_n_per_m=1.2 * a.spring_rate_n_per_m) for a in vehicle.axles))
    rebuilt = build_model(stiffer, ModelOptions(kind='nonlinear'), STEP_S, 'foh', 0.0)
    session.install(rebuilt, keep_state=True)
    assert session.built is rebuilt and session.sim.stepper.model is rebuilt.model
    assert np.array_equal(session.sim.stepper.x, x)
    assert np.array_equal(session.sim.stepper.counters, counters)
    drive(session, vehicle.wheel_names, 0.5, t0=101.02)
    assert not np.array_equal(session.sim.stepper.x, x)
