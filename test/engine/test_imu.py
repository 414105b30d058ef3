"""engine.imu: the strapdown IMU's kinematics, errors from a seed, sampling in a session."""

import math

import numpy as np
from panhard_ros.engine.acceptance import InputLimits
from panhard_ros.engine.imu import IMU_PARAMETERS, ImuSettings, NOISE_BLOCK, StrapdownImu
from panhard_ros.engine.session import build_model, SimulationSession
from panhard_ros.physics.parameters import ModelOptions, ParameterError, VehicleParameters
from panhard_ros.ros.message_batches import offer_message
import pytest
from scipy.spatial.transform import Rotation
from session_driving import accel, road, run_to

STEP_S = 0.001
G = VehicleParameters().gravity_m_per_s2


def settings(**changes):
    values = {spec.name: spec.default for spec in IMU_PARAMETERS}
    values.update({f'imu.{k}': v for k, v in changes.items()})
    return ImuSettings.from_parameters(values)


@pytest.fixture(scope='module', params=['linear', 'nonlinear'])
def built(request):
    return build_model(VehicleParameters(), ModelOptions(kind=request.param), STEP_S, 'foh',
                       2 * 9.80665)


def session_with(built, imu_settings, start_s=10.0):
    session = SimulationSession(built, InputLimits(max_age_s=100.0))
    session.set_imu(StrapdownImu(imu_settings))
    session.tick(start_s)
    return session


def drive(session, start_s, duration_s):
    """Offer a swerve (a_y) and a rolling road under both tyres, 100 Hz samples, all at once."""
    t = start_s + np.arange(0.0, duration_s + 0.01, 0.01)
    for ti in t:
        s = ti - start_s
        offer_message(session, 'lateral_acceleration',
                      accel(ti, 3.0 * math.sin(2 * math.pi * 0.8 * s)),
                      'geometry_msgs/msg/AccelStamped', start_s)
        offer_message(session, 'road_profile',
                      road(ti, 0.01 * math.sin(2 * math.pi * 3.0 * s),
                           0.008 * math.sin(2 * math.pi * 4.3 * s + 1.0)), None, start_s)


def test_at_rest_it_reads_gravity_up_and_no_rate_wherever_it_is_mounted(built):
    session = session_with(built, settings(mount_x_m=1.5, mount_y_m=-0.7, mount_z_m=0.9))
    run_to(session, 10.5)
    samples = session.take_imu_samples()
    assert len(samples) == 51   # 100 Hz for 0.5 s, and the first state
    for _, rate, force in samples:
        np.testing.assert_allclose(rate, 0.0, atol=1e-12)
        np.testing.assert_allclose(force, [0.0, 0.0, G], atol=1e-9)
    assert session.take_imu_samples() == []


def test_samples_fall_on_the_step_grid_every_period(built):
    session = session_with(built, settings(rate_hz=250.0))
    session.tick(10.1)
    stamps = [stamp_ns for stamp_ns, _, _ in session.take_imu_samples()]
    assert stamps == [10_000_000_000 + k * 4_000_000 for k in range(0, 26)]
    session.tick(10.2)   # on across ticks whose readings are not on the IMU's grid
    stamps = [stamp_ns for stamp_ns, _, _ in session.take_imu_samples()]
    assert stamps == [10_000_000_000 + k * 4_000_000 for k in range(26, 51)]


def test_a_period_of_a_fraction_of_a_step_is_refused_naming_the_rate(built):
    session = SimulationSession(built, InputLimits())
    with pytest.raises(ParameterError, match=r'imu.rate_hz = 300: .*whole number of '
                                             r'integration.step_s = 0.001 s steps'):
        session.set_imu(StrapdownImu(settings(rate_hz=300.0)))
    with pytest.raises(ParameterError, match='imu.rate_hz'):
        settings(rate_hz=-1.0)


def test_in_a_steady_turn_it_feels_the_turn_and_gravity_as_one_vector(built):
    session = SimulationSession(built, InputLimits())
    session.set_imu(StrapdownImu(settings(mount_y_m=0.5, mount_z_m=1.0)))
    offer_message(session, 'lateral_acceleration', accel(10.0, 2.5),
                  'geometry_msgs/msg/AccelStamped', 10.0)
    session.tick(10.0)   # starts at the static equilibrium under the turn's a_y
    session.tick(10.01)
    _, rate, force = session.take_imu_samples()[-1]
    roll = session.outputs()['sprung_roll_rad']
    assert roll > 0.01   # leaning out of a left turn: the left side up
    np.testing.assert_allclose(rate, 0.0, atol=1e-9)
    # Settled: the body's specific force is the road frame's (0, a_y, g), seen in body axes.
    expected = Rotation.from_euler('x', roll).inv().apply([0.0, 2.5, G])
    np.testing.assert_allclose(force, expected, atol=1e-8)
    assert math.isclose(np.linalg.norm(force), math.hypot(2.5, G), rel_tol=1e-10)


def test_its_readings_are_the_second_derivative_of_where_it_is(built):
    """
    Specific force and rate against finite differences of the mounting point's path.

    One step per tick, the IMU at every step: the mounting point's position from the sprung
    outputs, differenced twice, plus the vehicle's a_y, less gravity, in body axes.
    """
    mount = np.array([2.0, 0.6, 0.9])
    session = session_with(built, settings(rate_hz=1000.0, mount_x_m=mount[0],
                                           mount_y_m=mount[1], mount_z_m=mount[2]))
    drive(session, 10.0, 2.0)
    session.take_imu_samples()   # the first state's
    points, rolls, lateral, readings = [], [], [], []
    for k in range(1, 2001):
        t = 10.0 + k * STEP_S
        session.tick(t)
        y = session.outputs()
        roll = y['sprung_roll_rad']
        c, s = math.cos(roll), math.sin(roll)
        points.append((y['sprung_y_m'] + c * mount[1] - s * mount[2],
                       y['sprung_z_m'] + s * mount[1] + c * mount[2]))
        rolls.append(roll)
        lateral.append(session.sim.inputs_at(session.sim.time_s)[4])
        readings.extend(session.take_imu_samples())
    assert len(readings) == 2000
    if built.nonlinear:
        assert not session.contact_counts()['lift_offs_left']
    points, rolls = np.array(points), np.array(rolls)
    rate = np.array([r for _, r, _ in readings])
    force = np.array([f for _, _, f in readings])
    accel_road = (points[2:] - 2 * points[1:-1] + points[:-2]) / STEP_S ** 2
    f_road = np.column_stack([np.zeros(len(accel_road)),
                              accel_road[:, 0] + np.array(lateral[1:-1]), accel_road[:, 1] + G])
    f_body = Rotation.from_euler('x', rolls[1:-1, None]).inv().apply(f_road)
    peak = np.abs(force[:, 1]).max()
    assert peak > 1.0 and np.ptp(force[:, 2]) > 0.5   # a real workout
    np.testing.assert_allclose(force[1:-1], f_body, atol=2e-3 * peak)
    roll_rate = (rolls[2:] - rolls[:-2]) / (2 * STEP_S)
    np.testing.assert_allclose(rate[1:-1, 0], roll_rate, atol=1e-3 * np.abs(roll_rate).max())
    np.testing.assert_array_equal(rate[:, 1:], 0.0)


def test_its_errors_come_from_the_seed_and_the_sample_index_alone():
    noisy = settings(accelerometer_noise_m_per_s2=0.05, gyroscope_noise_rad_per_s=0.002,
                     accelerometer_bias_m_per_s2=0.1, gyroscope_bias_rad_per_s=0.01, seed=7)
    still = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    first, second = StrapdownImu(noisy), StrapdownImu(noisy)
    a = [first.read(still, G) for _ in range(3000)]
    b = [second.read(still, G) for _ in range(3000)]
    np.testing.assert_array_equal(np.array(a), np.array(b))
    # The n-th sample's draws are the same whichever were drawn before.
    late = StrapdownImu(noisy)
    index = 2 * NOISE_BLOCK + 5
    np.testing.assert_array_equal(late.noise(index), first.noise(index))
    other = StrapdownImu(noisy._replace(seed=8))
    assert not np.array_equal(other.read(still, G)[1], a[0][1])
    rates = np.array([r for r, _ in a])
    forces = np.array([f for _, f in a])
    # The bias is one draw held; the noise about it has the standard deviation asked for.
    np.testing.assert_allclose(rates.mean(axis=0), first.gyroscope_bias_rad_per_s,
                               atol=4 * 0.002 / math.sqrt(3000))
    np.testing.assert_allclose(forces.mean(axis=0) - [0.0, 0.0, G],
                               first.accelerometer_bias_m_per_s2, atol=4 * 0.05 / math.sqrt(3000))
    np.testing.assert_allclose(rates.std(axis=0), 0.002, rtol=0.06)
    np.testing.assert_allclose(forces.std(axis=0), 0.05, rtol=0.06)
    assert np.all(np.abs(first.accelerometer_bias_m_per_s2) > 0.0)
    assert noisy.covariances() == pytest.approx((0.002 ** 2 + 0.01 ** 2, 0.05 ** 2 + 0.1 ** 2))


def test_a_batch_of_samples_reads_as_the_samples_one_at_a_time():
    """`read_rows` (the replay's block of ticks) gives `read`'s bits, noise blocks crossed."""
    noisy = settings(accelerometer_noise_m_per_s2=0.05, gyroscope_noise_rad_per_s=0.002,
                     accelerometer_bias_m_per_s2=0.1, gyroscope_bias_rad_per_s=0.01, seed=3,
                     mount_y_m=0.4, mount_z_m=-0.7)
    rng = np.random.default_rng(5)
    kinematics = rng.normal(size=(NOISE_BLOCK + 300, 5)) * [0.1, 0.5, 3.0, 2.0, 4.0]
    one, many = StrapdownImu(noisy), StrapdownImu(noisy)
    singles = [one.read(row, G) for row in kinematics]
    rates, forces = [], []
    for start, stop in ((0, 1), (1, 1000), (1000, len(kinematics))):
        rate, force = many.read_rows(kinematics[start:stop], G)
        rates.append(rate)
        forces.append(force)
    np.testing.assert_array_equal(np.vstack(rates), np.array([r for r, _ in singles]))
    np.testing.assert_array_equal(np.vstack(forces), np.array([f for _, f in singles]))
    assert one.samples == many.samples == len(kinematics)


def test_a_session_keeps_its_imu_through_a_rebuild():
    built = build_model(VehicleParameters(), ModelOptions(), STEP_S, 'foh', 2 * 9.80665)
    session = session_with(built, settings())
    session.tick(10.05)
    heavier = build_model(VehicleParameters(sprung_mass_kg=9000.0), ModelOptions(kind='nonlinear'),
                          STEP_S, 'foh', 2 * 9.80665)
    session.install(heavier, keep_state=False)
    session.tick(10.1)
    stamps = [stamp_ns for stamp_ns, _, _ in session.take_imu_samples()]
    assert stamps == [10_000_000_000 + k * 10_000_000 for k in range(0, 11)]


def test_sampling_the_imu_leaves_the_trajectory_to_the_bit(built):
    """The same inputs with and without the IMU (at every step): the same states, bit for bit."""
    finals = []
    for rate_hz in (0.0, 1000.0, 250.0):
        session = session_with(built, settings(rate_hz=rate_hz))
        drive(session, 10.0, 1.0)
        run_to(session, 11.0)
        finals.append(np.array(session.sim.stepper.x))
        assert len(session.take_imu_samples()) == (int(rate_hz) + 1 if rate_hz else 0)
    np.testing.assert_array_equal(finals[0], finals[1])
    np.testing.assert_array_equal(finals[0], finals[2])


def test_a_body_in_roll_and_pitch_reads_as_the_roll_plane_without_pitch():
    from panhard_ros.engine.imu import body_reading, strapdown_reading
    mount = np.array([0.3, 0.4, -0.5])
    roll_plane = strapdown_reading((0.05, 0.3, 1.2, 9.0, 0.7), mount, 9.81)
    body = body_reading((0.05, 0.0, 0.3, 0.0, 1.2, 9.0, 0.7, 0.0), 0.0, mount, 9.81)
    assert np.array_equal(np.array(roll_plane), np.array(body))


def test_a_pitched_body_at_rest_reads_gravity_and_braking_in_its_axes():
    from panhard_ros.engine.imu import body_reading
    g, pitch = 9.81, 0.02
    rate, force = body_reading((0.0, pitch, 0, 0, 0, 0, 0, 0), -3.0, np.zeros(3), g)
    # Nose down (+ pitch): gravity's reaction tips back along x; braking (-3) reads -3 on x.
    assert force == pytest.approx([-3.0 * np.cos(pitch) - g * np.sin(pitch), 0.0,
                                   -3.0 * np.sin(pitch) + g * np.cos(pitch)])
    assert not rate.any()
    # A pitch rate on a rolled body: its body-axis components.
    rate, _ = body_reading((0.1, 0.0, 0.0, 0.5, 0, 0, 0, 0), 0.0, np.zeros(3), g)
    assert rate == pytest.approx([0.0, 0.5 * np.cos(0.1), -0.5 * np.sin(0.1)])
    # An IMU ahead of the cg on a pitching body: the centripetal and the tangential terms.
    rate, force = body_reading((0.0, 0.0, 0.0, 2.0, 0, 0, 0, 4.0), 0.0, np.array([1.5, 0, 0]), g)
    assert force == pytest.approx([-2.0 ** 2 * 1.5, 0.0, g - 4.0 * 1.5])
