"""control.roll_lqr: the example controller's design, its estimate, and the loop it closes."""

import numpy as np
from panhard_ros.control.closed_loop import run
from panhard_ros.control.roll_lqr import RollController
from panhard_ros.engine.imu import SPRUNG_KINEMATICS, strapdown_reading
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters
from panhard_ros.physics.roll_plane import (
    ANTI_ROLL_MOMENT,
    LATERAL_ACCELERATION,
    N_INPUTS,
    RollPlaneModel,
)
from panhard_ros.physics.stepping import discrete_model, Stepper
import pytest

BUS = VehicleParameters()
MOUNT_M = (1.5, 0.8, 0.9)   # ahead of, to the left of and above the sprung cg


@pytest.fixture(scope='module')
def controller():
    return RollController(BUS, 0.01, 0.02, 60000.0)


def test_the_design_is_stable_and_opposes_the_roll(controller):
    assert np.abs(controller.closed_loop_eigenvalues).max() < 1.0
    observer = controller.a_d - controller.kalman_gain @ controller.c @ controller.a_d
    assert np.abs(np.linalg.eigvals(observer)).max() < 1.0
    roll = controller.model.coordinate_names.index('sprung_roll_rad')
    assert controller.gain[0, roll] > 0.0   # moment = -K x: a roll to the left, a moment right


def test_the_estimate_follows_the_linear_vehicle_from_its_sensors_alone(controller):
    """Exact sensor readings of the design model in a steady turn: the state and a_y come out."""
    model = RollPlaneModel(BUS, ModelOptions(dof=5, overturning_moment=True))
    stepper = Stepper(discrete_model(model, 0.01, 'zoh'), model.static_state())
    u = np.zeros(N_INPUTS)
    u[LATERAL_ACCELERATION] = 2.0
    controller.reset()
    for _ in range(1500):
        z = np.concatenate([stepper.x, [0.0, u[LATERAL_ACCELERATION]]])
        measurement = controller.c @ z
        moment = controller.command(measurement)
        u[ANTI_ROLL_MOMENT] = 0.0   # open loop: the estimate alone is under test
        stepper.step(u)
        controller.last_command_n_m = 0.0
    z = np.concatenate([stepper.x, [0.0, 2.0]])
    assert controller.estimate[-1] == pytest.approx(2.0, rel=1e-3)
    np.testing.assert_allclose(controller.estimate[:-2], z[:-2], atol=1e-4 * np.abs(z).max())
    assert moment < 0.0   # it would lean against the turn's roll


def _sensor_errors(amplitude):
    """
    Return the largest |c z - strapdown_reading| of each IMU reading, and its range, off the cg.

    The design model's own motion under a random a_y (0.1 m/s^2 x amplitude) and moment
    (1 kN m x amplitude); c of a controller designed for MOUNT_M and of one for the cg.
    """
    model = RollPlaneModel(BUS, ModelOptions(dof=5, overturning_moment=True))
    system = model.system
    stepper = Stepper(discrete_model(model, 0.001, 'zoh'), model.static_state())
    g = BUS.gravity_m_per_s2
    at_cg, mounted = (RollController(BUS, 0.01, 0.02, 60000.0, imu_mount_m=m)
                      for m in ((0.0, 0.0, 0.0), MOUNT_M))
    rng = np.random.default_rng(4)
    u = np.zeros(N_INPUTS)
    rows = [system.index(name) for name in SPRUNG_KINEMATICS]
    linear, strapdown, cg = [], [], []
    for k in range(3000):
        if k % 50 == 0:
            u[LATERAL_ACCELERATION] = rng.normal(0.0, 0.1 * amplitude)
            u[ANTI_ROLL_MOMENT] = rng.normal(0.0, 1000.0 * amplitude)
        stepper.step(u)
        y = system.c @ stepper.x + system.d @ u
        rate, force = strapdown_reading(y[rows], np.array(MOUNT_M), g)
        strapdown.append([rate[0], force[1], force[2] - g])
        z = np.concatenate([stepper.x, [u[ANTI_ROLL_MOMENT], u[LATERAL_ACCELERATION]]])
        linear.append((mounted.c @ z)[:3])
        cg.append((at_cg.c @ z)[:3])
    linear, strapdown, cg = np.array(linear), np.array(strapdown), np.array(cg)
    return (np.abs(linear - strapdown).max(axis=0), np.abs(cg - strapdown).max(axis=0),
            np.abs(strapdown).max(axis=0))


def test_its_sensor_model_is_the_strapdown_imu_at_its_mount_linearised():
    """What is left of c z against the strapdown IMU off the cg is second order in the motion."""
    error, at_cg, scale = _sensor_errors(1.0)
    small, _, small_scale = _sensor_errors(0.1)
    assert np.all(error <= 5e-3 * scale)
    # A tenth of the motion: a tenth of the relative error (second order), not the same.
    assert np.all(small / small_scale <= 0.12 * error / scale + 1e-12)
    # The lever matters: read as if at the cg, the specific forces are off by far more.
    assert np.all(at_cg[1:] > 0.05 * scale[1:])


def test_a_controller_designed_for_its_imu_mount_does_as_well_as_one_at_the_cg():
    at_cg = run(BUS, 'lane_change', 6.0, True)
    mounted = run(BUS, 'lane_change', 6.0, True, imu_mount_m=MOUNT_M)
    passive = run(BUS, 'lane_change', 6.0, False)
    assert mounted.peak_roll_deg == pytest.approx(at_cg.peak_roll_deg, rel=0.05)
    assert mounted.rms_roll_deg < 0.7 * passive.rms_roll_deg


@pytest.mark.parametrize('scenario', ['lane_change', 'random_road'])
def test_the_controller_in_the_loop_takes_the_roll_out_within_its_limit(scenario):
    passive = run(BUS, scenario, 6.0, False)
    active = run(BUS, scenario, 6.0, True)
    assert active.peak_roll_deg < 0.7 * passive.peak_roll_deg
    assert active.rms_roll_deg < 0.7 * passive.rms_roll_deg
    assert active.iso2631_lateral_wd_rms_m_per_s2 < passive.iso2631_lateral_wd_rms_m_per_s2
    assert 0.0 < active.peak_moment_kn_m <= 60.0 and passive.peak_moment_kn_m == 0.0
    if scenario == 'lane_change':
        assert active.peak_abs_ltr < passive.peak_abs_ltr
    assert run(BUS, scenario, 6.0, True) == active   # deterministic
